// The photo overlay page: click control points on a case photo, type their coordinates, and lay
// a run's contours over the true-scale top view and over the photo itself.

import { useEffect, useRef, useState } from 'preact/hooks';
import { getRun, photoImage, photoOverlay } from './api';
import type { CaseDetail } from './bindings/CaseDetail';
import type { CaseOverlay } from './bindings/CaseOverlay';
import type { CasePhoto } from './bindings/CasePhoto';
import type { PhotoImage } from './bindings/PhotoImage';
import type { Plane } from './bindings/Plane';
import type { RunView } from './bindings/RunView';
import { NumField, readOnly } from './common';
import { attempt, clearError } from './errors';
import { type ClickPoint, type CrushInput, buildSpec, clickToPixel, pixelToShown, pointProblems, topViewToPlane } from './overlay';
import { fmt } from './units';

const M = { label: 'Coordinate', min: -100, max: 100, optional: true };
const RES = { label: 'Resolution', min: 5, max: 500, unit: 'px/m' };
const CRUSH = { label: 'Crush', min: 0, max: 3, unit: 'm', optional: true };

export function OverlayPanel({ detail, photo, onClose, onSaved }: { detail: CaseDetail; photo: CasePhoto; onClose: () => void; onSaved: () => void }) {
  const case_number = detail.case.case_number;
  const rodmRuns = detail.runs.filter((r) => r.model === 'rodm').sort((a, b) => b.created_at.localeCompare(a.created_at));
  const [img, setImg] = useState<PhotoImage | null>(null);
  const [points, setPoints] = useState<ClickPoint[]>([]);
  const [plane, setPlane] = useState<Plane>('vehicle');
  const [runUuid, setRunUuid] = useState(rodmRuns[0]?.uuid ?? '');
  const [run, setRun] = useState<RunView | null>(null);
  const [vehicle, setVehicle] = useState(photo.vehicle_label ?? '');
  const [pxPerM, setPxPerM] = useState(100);
  const [opacity, setOpacity] = useState(0.9);
  const [crush, setCrush] = useState<CrushInput>({ mode: 'none' });
  const [result, setResult] = useState<CaseOverlay | null>(null);
  const [note, setNote] = useState('');
  const [busy, setBusy] = useState(false);
  const photoRef = useRef<HTMLImageElement>(null);
  const [shown, setShown] = useState<[number, number]>([0, 0]);

  useEffect(() => {
    attempt(() => photoImage(case_number, photo.uuid, 1600)).then((i) => i && setImg(i));
  }, [photo.uuid]);
  useEffect(() => {
    if (!runUuid) return;
    attempt(() => getRun(runUuid)).then((r) => {
      if (!r) return;
      setRun(r);
      const ids = r.result.vehicles.map((v) => v.id);
      if (!ids.includes(vehicle)) setVehicle(ids[0] ?? '');
    });
  }, [runUuid]);

  const measure = () => {
    const el = photoRef.current;
    if (el) setShown([el.clientWidth, el.clientHeight]);
  };
  useEffect(() => {
    window.addEventListener('resize', measure);
    return () => window.removeEventListener('resize', measure);
  }, []);

  const onPhotoClick = (e: MouseEvent) => {
    if (!img) return;
    const el = e.currentTarget as HTMLImageElement;
    const px = clickToPixel(e.offsetX, e.offsetY, el.clientWidth, el.clientHeight, img.width_px, img.height_px);
    setPoints((p) => [...p, { name: `P${p.length + 1}`, px, x_m: null, y_m: null }]);
  };
  const onTopClick = (e: MouseEvent) => {
    if (crush.mode !== 'digitised' || !result) return;
    const el = e.currentTarget as HTMLImageElement;
    const p = topViewToPlane(e.offsetX, e.offsetY, el.clientWidth, el.naturalWidth, result.record.bounds_m, result.record.spec.view.px_per_m);
    if (p) setCrush({ mode: 'digitised', edge_m: [...crush.edge_m, p] });
  };
  const setPoint = (i: number, f: Partial<ClickPoint>) => setPoints((ps) => ps.map((p, k) => (k === i ? { ...p, ...f } : p)));

  const problems = [...pointProblems(points, crush), ...(runUuid ? [] : ['The case has no RODM run yet: run the scene first.'])];
  const compute = async (save: boolean) => {
    if (problems.length > 0) return;
    clearError();
    setBusy(true);
    const spec = buildSpec(plane, points, pxPerM, opacity, crush);
    const r = await attempt(() => photoOverlay(case_number, photo.uuid, runUuid, vehicle, JSON.stringify(spec), save));
    setBusy(false);
    if (r) {
      setResult(r);
      if (save) {
        setNote(`Saved to the case: ${r.stored.map((p) => p.original_name).join(' and ')}.`);
        onSaved();
      } else setNote('');
    }
  };

  const errs = result?.record.fit.points;
  return (
    <div id="overlay-panel" class="panel">
      <header class="panel-head">
        <h3>Overlay on {photo.original_name}</h3>
        <button id="overlay-close" type="button" onClick={onClose}>
          Close
        </button>
      </header>
      <p class="hint">
        Click four or more points on the photo whose position you know — ground markers or undamaged parts of the vehicle — and type their
        coordinates: in the vehicle frame (origin at the CG, x forward, y left) or on the scene's ground (the vehicle is then drawn at its
        computed rest position). The photo is shown upright (EXIF orientation applied).
      </p>
      <div class="overlay-grid">
        <div class="photo-pick">
          {img ? (
            <div class="photo-wrap">
              <img id="overlay-photo" ref={photoRef} src={img.data_url} alt={photo.caption || photo.original_name} onLoad={measure} onClick={onPhotoClick} />
              <svg class="photo-marks" width={shown[0]} height={shown[1]}>
                {points.map((p, i) => {
                  const [x, y] = pixelToShown(p.px, shown[0], shown[1], img.width_px, img.height_px);
                  return (
                    <g key={i}>
                      <circle cx={x} cy={y} r={7} class="mark" />
                      <text x={x + 9} y={y - 9} class="mark-label">
                        {i + 1}
                      </text>
                    </g>
                  );
                })}
              </svg>
            </div>
          ) : (
            <p class="hint">Loading the photo…</p>
          )}
          {img && (
            <p class="small">
              {img.width_px} × {img.height_px} px{photo.exif_time ? ` · taken ${photo.exif_time}` : ''}
              {photo.camera ? ` · ${photo.camera}` : ''}
            </p>
          )}
        </div>
        <div class="overlay-form form">
          <table id="overlay-points" class="grid">
            <thead>
              <tr>
                <th>#</th>
                <th>Name</th>
                <th class="num">Pixel</th>
                <th>x (m)</th>
                <th>y (m)</th>
                <th class="num">Error (px)</th>
                <th class="num">Error (mm)</th>
                <th />
              </tr>
            </thead>
            <tbody>
              {points.map((p, i) => (
                <tr key={i} data-point={i}>
                  <td>{i + 1}</td>
                  <td>
                    <input name="name" value={p.name} onInput={(e) => setPoint(i, { name: e.currentTarget.value })} />
                  </td>
                  <td class="num small">
                    {p.px[0].toFixed(1)}, {p.px[1].toFixed(1)}
                  </td>
                  <td>
                    <NumField name="x_m" label="" spec={{ ...M, label: 'x' }} value={p.x_m} onCommit={(v) => setPoint(i, { x_m: v })} />
                  </td>
                  <td>
                    <NumField name="y_m" label="" spec={{ ...M, label: 'y' }} value={p.y_m} onCommit={(v) => setPoint(i, { y_m: v })} />
                  </td>
                  <td class="num" data-col="error_px">
                    {errs && errs[i] ? fmt(errs[i].error_px, 2) : ''}
                  </td>
                  <td class="num" data-col="error_mm">
                    {errs && errs[i] ? fmt(errs[i].error_m * 1000, 1) : ''}
                  </td>
                  <td>
                    <button type="button" class="small" onClick={() => setPoints((ps) => ps.filter((_, k) => k !== i))}>
                      Remove
                    </button>
                  </td>
                </tr>
              ))}
            </tbody>
          </table>
          <div class="row">
            <label class="field">
              <span class="lbl">Coordinates on</span>
              <select id="overlay-plane" value={plane} onChange={(e) => setPlane(e.currentTarget.value as Plane)}>
                <option value="vehicle">the vehicle frame</option>
                <option value="ground">the ground (scene)</option>
              </select>
            </label>
            <label class="field">
              <span class="lbl">Run</span>
              <select id="overlay-run" value={runUuid} onChange={(e) => setRunUuid(e.currentTarget.value)}>
                {rodmRuns.map((r) => (
                  <option key={r.uuid} value={r.uuid}>
                    {r.scenario_name} v{r.scenario_version} · {r.created_at.slice(0, 16).replace('T', ' ')} · {r.uuid.slice(0, 8)}
                  </option>
                ))}
              </select>
            </label>
            <label class="field">
              <span class="lbl">Vehicle</span>
              <select id="overlay-vehicle" value={vehicle} onChange={(e) => setVehicle(e.currentTarget.value)}>
                {(run?.result.vehicles ?? []).map((v) => (
                  <option key={v.id} value={v.id}>
                    {v.id}
                  </option>
                ))}
              </select>
            </label>
          </div>
          <div class="row">
            <NumField id="overlay-res" spec={RES} value={pxPerM} onCommit={(v) => v !== null && setPxPerM(v)} />
            <label class="field">
              <span class="lbl">Contour opacity ({Math.round(opacity * 100)} %)</span>
              <input
                id="overlay-opacity"
                type="range"
                min={0}
                max={1}
                step={0.05}
                value={opacity}
                onChange={(e) => setOpacity(Number(e.currentTarget.value))}
              />
            </label>
            <label class="field">
              <span class="lbl">Measured crush</span>
              <select
                id="overlay-crush-mode"
                value={crush.mode}
                onChange={(e) => {
                  const m = e.currentTarget.value;
                  setCrush(m === 'typed' ? { mode: 'typed', crush_m: [null, null, null, null, null, null] } : m === 'digitised' ? { mode: 'digitised', edge_m: [] } : { mode: 'none' });
                }}
              >
                <option value="none">none</option>
                <option value="typed">typed in (C1…C6)</option>
                <option value="digitised">clicked on the top view</option>
              </select>
            </label>
          </div>
          {crush.mode === 'typed' && (
            <div class="row" id="overlay-crush-typed">
              {crush.crush_m.map((c, k) => (
                <NumField
                  key={k}
                  name={`c${k + 1}`}
                  spec={{ ...CRUSH, label: `C${k + 1}` }}
                  value={c}
                  onCommit={(v) => setCrush({ mode: 'typed', crush_m: crush.crush_m.map((x, j) => (j === k ? v : x)) })}
                />
              ))}
            </div>
          )}
          {crush.mode === 'digitised' && (
            <p class="hint" id="overlay-crush-edge">
              {result ? 'Click along the damaged edge on the top view below' : 'Compute the overlay first, then click along the damaged edge on the top view'}
              {` (${crush.edge_m.length} point${crush.edge_m.length === 1 ? '' : 's'}). `}
              {crush.edge_m.length > 0 && (
                <button type="button" class="small" onClick={() => setCrush({ mode: 'digitised', edge_m: [] })}>
                  Clear edge
                </button>
              )}
            </p>
          )}
          {problems.length > 0 && (
            <ul id="overlay-problems" class="problems">
              {problems.map((p) => (
                <li key={p}>{p}</li>
              ))}
            </ul>
          )}
          <div class="actions">
            <button id="overlay-preview" class="primary" type="button" disabled={busy || problems.length > 0} onClick={() => compute(false)}>
              Compute overlay
            </button>
            <button
              id="overlay-save"
              type="button"
              disabled={busy || problems.length > 0 || readOnly(detail).locked}
              title={readOnly(detail).why}
              onClick={() => compute(true)}
            >
              Save overlay to case
            </button>
            {note && (
              <span id="overlay-note" class="ok">
                {note}
              </span>
            )}
          </div>
          {result && (
            <p id="overlay-fit" class="small">
              Homography from {result.record.fit.points.length} points: RMS {fmt(result.record.fit.rms_error_px, 2)} px, max{' '}
              {fmt(result.record.fit.max_error_px, 2)} px.
              {result.record.fit.points.length === 4 && ' Four points always fit exactly: click a fifth to see how well the points agree.'}
            </p>
          )}
        </div>
      </div>
      {result && (
        <div class="overlay-grid">
          <figure>
            <img id="overlay-top" src={result.top_view_url} alt="true-scale top view with contours" onClick={onTopClick} class={crush.mode === 'digitised' ? 'digitise' : ''} />
            <figcaption>True-scale top view ({fmt(1000 / result.record.spec.view.px_per_m, 1)} mm per pixel)</figcaption>
          </figure>
          <figure>
            <img id="overlay-on-photo" src={result.on_photo_url} alt="contours projected on the photo" />
            <figcaption>Contours projected back onto the photo</figcaption>
          </figure>
        </div>
      )}
      {result?.record.crush && (
        <table id="crush-table" class="grid">
          <caption>
            Crush on the {result.record.crush.face} face ({result.record.crush.source}), width {fmt(result.record.crush.width_m, 2)} m: RMS{' '}
            <span data-col="rms_m" data-value={result.record.crush.rms_m}>
              {fmt(result.record.crush.rms_m * 1000, 0)} mm
            </span>
            , largest {fmt(result.record.crush.max_abs_m * 1000, 0)} mm
          </caption>
          <thead>
            <tr>
              <th>Station</th>
              <th class="num">At (m)</th>
              <th class="num">Measured (mm)</th>
              <th class="num">Reconstructed (mm)</th>
              <th class="num">Difference (mm)</th>
            </tr>
          </thead>
          <tbody>
            {result.record.crush.stations.map((s) => (
              <tr key={s.station}>
                <td>{s.station}</td>
                <td class="num">{fmt(s.position_m, 2)}</td>
                <td class="num">{s.measured_m === null ? '—' : fmt(s.measured_m * 1000, 0)}</td>
                <td class="num">{fmt(s.reconstructed_m * 1000, 0)}</td>
                <td class="num">{s.difference_m === null ? '—' : fmt(s.difference_m * 1000, 0)}</td>
              </tr>
            ))}
          </tbody>
        </table>
      )}
    </div>
  );
}
