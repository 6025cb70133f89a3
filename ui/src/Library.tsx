import { useEffect, useRef, useState } from 'preact/hooks';
import { importDxf, library, libraryVehicle, saveUserVehicle } from './api';
import type { DxfRequest } from './bindings/DxfRequest';
import type { DxfVehicle } from './bindings/DxfVehicle';
import type { LibraryItem } from './bindings/LibraryItem';
import type { LibraryVehicleView } from './bindings/LibraryVehicleView';
import type { VehicleDef } from './bindings/VehicleDef';
import type { VehicleDrawing } from './bindings/VehicleDrawing';
import type { ZoneStiffness } from './bindings/ZoneStiffness';
import { NumField, Section, TextField, fileBytes } from './common';
import { PlanView, VehicleShape, ZONE_COLORS } from './draw';
import { attempt, clearError } from './errors';
import type { Pt } from './geometry';
import { fmt } from './units';

/** The source of a value: its own key, else the group it belongs to (`stiffness` for zones). */
export function sourceOf(sources: Record<string, string | undefined>, key: string): [string, string] | null {
  const parts = key.split('.');
  for (let n = parts.length; n > 0; n--) {
    const k = parts.slice(0, n).join('.');
    const s = sources[k];
    if (s !== undefined) return [k, s];
  }
  if (['length_m', 'width_m', 'wheelbase_m', 'track_front_m', 'track_rear_m', 'front_overhang_m'].includes(key) && sources.dimensions)
    return ['dimensions', sources.dimensions];
  return null;
}

const NUMBERS: [keyof VehicleDef, string, string][] = [
  ['mass_kg', 'Mass', 'kg'],
  ['yaw_inertia_kgm2', 'Yaw inertia', 'kg·m²'],
  ['length_m', 'Length', 'm'],
  ['width_m', 'Width', 'm'],
  ['wheelbase_m', 'Wheelbase', 'm'],
  ['track_front_m', 'Track front', 'm'],
  ['track_rear_m', 'Track rear', 'm'],
  ['front_overhang_m', 'Front overhang', 'm'],
  ['cg_to_front_axle_m', 'CG to front axle', 'm'],
];
const ZONES = ['front', 'rear', 'side', 'wheel', 'corner'] as const;
const ZONE_KEYS: [keyof ZoneStiffness, string, string][] = [
  ['a_n_per_m', 'A', 'N/m'],
  ['b_n_per_m2', 'B', 'N/m²'],
  ['restitution', 'Restitution', ''],
  ['tangential_ratio', 'Tangential ratio', ''],
  ['unloading_n_per_m2', 'Unloading', 'N/m²'],
];

export function LibraryScreen() {
  const [query, setQuery] = useState('');
  const [items, setItems] = useState<LibraryItem[]>([]);
  const [view, setView] = useState<LibraryVehicleView | null>(null);
  const [cloning, setCloning] = useState(false);

  // Only the answer to the newest request is shown: an older one (say, the reload after a DXF
  // import) may arrive after the answer to what the user has typed since.
  const latest = useRef(0);
  const load = async () => {
    const ticket = ++latest.current;
    const r = await attempt(() => library(query));
    if (r && ticket === latest.current) setItems(r);
  };
  useEffect(() => {
    const t = setTimeout(load, 150);
    return () => clearTimeout(t);
  }, [query]);
  const open = async (id: string) => {
    clearError();
    const v = await attempt(() => libraryVehicle(id));
    if (v) {
      setView(v);
      setCloning(false);
    }
  };

  return (
    <div id="screen-library" class="screen two-col">
      <div class="col-side wide-side">
        <div class="toolbar">
          <input id="library-search" type="search" placeholder="Search id, make, model, years, class…" value={query} onInput={(e) => setQuery(e.currentTarget.value)} />
          <span class="hint">{items.length} vehicles</span>
        </div>
        <table id="library-list" class="grid clickable small">
          <thead>
            <tr>
              <th>Id</th>
              <th>Make / model</th>
              <th>Years</th>
              <th>Class</th>
              <th class="num">Mass (kg)</th>
              <th class="num">L × W (m)</th>
              <th>Origin</th>
            </tr>
          </thead>
          <tbody>
            {items.map((i) => (
              <tr key={i.id} data-vehicle-id={i.id} class={view?.item.id === i.id ? 'current' : ''} onClick={() => open(i.id)}>
                <td class="mono">{i.id}</td>
                <td>
                  {i.make} {i.model}
                </td>
                <td>{i.years}</td>
                <td>{i.class}</td>
                <td class="num">{fmt(i.mass_kg, 0)}</td>
                <td class="num">
                  {fmt(i.length_m, 2)} × {fmt(i.width_m, 2)}
                </td>
                <td>{i.origin}</td>
              </tr>
            ))}
          </tbody>
        </table>
        <DxfPanel
          items={items}
          onSaved={async (id) => {
            await load();
            await open(id);
          }}
        />
      </div>
      <div class="col-main">
        {view ? (
          <div id="vehicle-view">
            <Section
              title={`${view.vehicle.make} ${view.vehicle.model} (${view.vehicle.years})`}
              actions={
                <button id="clone-vehicle" onClick={() => setCloning(true)}>
                  Clone and edit
                </button>
              }
            >
              <p class="hint mono">
                {view.vehicle.id} · {view.vehicle.class} · {view.item.origin}
              </p>
              <DrawingView id="contour-svg" drawing={view.drawing} />
              {cloning && (
                <CloneForm
                  base={view.vehicle}
                  onCancel={() => setCloning(false)}
                  onSaved={async (v) => {
                    setCloning(false);
                    setView(v);
                    await load();
                  }}
                />
              )}
              <VehicleData v={view.vehicle} />
            </Section>
          </div>
        ) : (
          <p class="hint">Choose a vehicle in the list to see its data, sources and plan view.</p>
        )}
      </div>
    </div>
  );
}

/** The plan view of a vehicle drawing at true scale: outline, engine nodes by zone, wheels, CG. */
export function DrawingView({ drawing, id }: { drawing: VehicleDrawing; id: string }) {
  const zones = [...new Set(drawing.zones)];
  return (
    <PlanView
      id={id}
      width={640}
      height={340}
      extent={drawing.outline_m as Pt[]}
      legendHeight={14 * Math.ceil(zones.length / 4)}
      legend={
        <g class="legend" transform="translate(10 16)">
          {zones.map((z, i) => (
            <g transform={`translate(${(i % 4) * 150} ${Math.floor(i / 4) * 14})`}>
              <circle cx={4} cy={-4} r={4} fill={ZONE_COLORS[z] ?? '#333'} />
              <text x={12}>{z.replace(/_/g, ' ')}</text>
            </g>
          ))}
        </g>
      }
    >
      <VehicleShape outline={drawing.outline_m} wheels={drawing.wheels_m} nodes={drawing.nodes_m} zones={drawing.zones} color="#333" />
    </PlanView>
  );
}

function VehicleData({ v }: { v: VehicleDef }) {
  const src = (k: string) => {
    const s = sourceOf(v.sources, k);
    if (!s) return <span class="warn">no source</span>;
    return (
      <>
        {s[0] !== k && <span class="hint">[{s[0]}] </span>}
        {s[1]}
      </>
    );
  };
  const rows: [string, string, string][] = [];
  for (const k of ['id', 'make', 'model', 'years', 'class'] as const) rows.push([k, String(v[k]), k]);
  for (const [k, label, unit] of NUMBERS) rows.push([`${label} (${unit})`, v[k] === undefined ? '—' : String(v[k]), k]);
  if (v.contour_m) rows.push(['Contour', `${v.contour_m.length} points`, 'contour']);
  if (v.contour_dxf) rows.push(['Contour DXF', v.contour_dxf, 'contour']);
  for (const z of ZONES) {
    const zs = v.stiffness[z];
    if (!zs) continue;
    for (const [k, label, unit] of ZONE_KEYS) {
      if (zs[k] === undefined) continue;
      rows.push([`Stiffness ${z}: ${label}${unit ? ` (${unit})` : ''}`, String(zs[k]), `stiffness.${z}.${k}`]);
    }
    if (zs.load_curve) rows.push([`Stiffness ${z}: load curve`, zs.load_curve.map((p) => `${p.crush_m} m: ${p.force_n_per_m} N/m`).join('; '), `stiffness.${z}`]);
  }
  return (
    <table id="vehicle-data" class="grid data small">
      <thead>
        <tr>
          <th>Value</th>
          <th class="num">Given</th>
          <th>Source</th>
        </tr>
      </thead>
      <tbody>
        {rows.map(([label, value, key]) => (
          <tr data-key={key}>
            <th>{label}</th>
            <td class="num mono nowrap">{value}</td>
            <td class="source">{['id', 'make', 'model', 'class'].includes(key) && !v.sources[key] ? '' : src(key)}</td>
          </tr>
        ))}
      </tbody>
    </table>
  );
}

const SPEC = (label: string, unit: string, min: number, max: number, optional = false) => ({ label, unit, min, max, optional });

function CloneForm({ base, onCancel, onSaved }: { base: VehicleDef; onCancel: () => void; onSaved: (v: LibraryVehicleView) => void }) {
  const [d, setD] = useState<VehicleDef>(() => ({ ...structuredClone(base), id: `${base.id}-edited`, format: base.format ?? 'recontour-vehicle/1' }));
  const [errors, setErrors] = useState<string[]>([]);
  const setSource = (k: string, s: string) => setD({ ...d, sources: { ...d.sources, [k]: s } });
  const srcField = (k: string) => (
    <input type="text" class="source-input" name={`source_${k}`} value={sourceOf(d.sources, k)?.[0] === k ? d.sources[k] : (sourceOf(d.sources, k)?.[1] ?? '')} placeholder="where the value comes from" onInput={(e) => setSource(k, e.currentTarget.value)} />
  );
  const setZone = (z: 'front' | 'rear' | 'side', k: 'a_n_per_m' | 'b_n_per_m2', x: number | null) =>
    setD({ ...d, stiffness: { ...d.stiffness, [z]: { ...d.stiffness[z], [k]: x ?? undefined } } });
  const save = async (e: Event) => {
    e.preventDefault();
    const errs: string[] = [];
    if (!d.id.trim()) errs.push('Id is required');
    if (d.id === base.id) errs.push('Give the edited copy an id of its own');
    setErrors(errs);
    if (errs.length) return;
    clearError();
    const r = await attempt(() => saveUserVehicle(d));
    if (r) onSaved(r);
  };
  const specs: Record<string, ReturnType<typeof SPEC>> = {
    mass_kg: SPEC('Mass', 'kg', 50, 60000),
    yaw_inertia_kgm2: SPEC('Yaw inertia', 'kg·m²', 10, 2000000, true),
    length_m: SPEC('Length', 'm', 0.5, 30),
    width_m: SPEC('Width', 'm', 0.3, 4),
    wheelbase_m: SPEC('Wheelbase', 'm', 0.3, 20),
    track_front_m: SPEC('Track front', 'm', 0.2, 4),
    track_rear_m: SPEC('Track rear', 'm', 0.2, 4),
    front_overhang_m: SPEC('Front overhang', 'm', 0, 10),
    cg_to_front_axle_m: SPEC('CG to front axle', 'm', 0, 20),
  };
  return (
    <form id="clone-form" class="panel form" onSubmit={save} noValidate>
      <header class="panel-head">
        <h3>Clone of {base.id}</h3>
        <span class="hint">Every value needs its source (a court asks where it came from).</span>
      </header>
      <div class="fields">
        <TextField id="clone-id" label="Id" value={d.id} onInput={(x) => setD({ ...d, id: x })} />
        <TextField id="clone-make" label="Make" value={d.make} onInput={(x) => setD({ ...d, make: x })} />
        <TextField id="clone-model" label="Model" value={d.model} onInput={(x) => setD({ ...d, model: x })} />
        <TextField id="clone-years" label="Years" value={d.years} onInput={(x) => setD({ ...d, years: x })} />
        <TextField id="clone-class" label="Class" value={d.class} onInput={(x) => setD({ ...d, class: x })} />
      </div>
      <table class="grid small form-table">
        <tbody>
          {NUMBERS.map(([k]) => (
            <tr>
              <td>
                <NumField name={`clone_${k}`} spec={specs[k]} value={(d[k] as number | undefined) ?? null} onCommit={(x) => setD({ ...d, [k]: x ?? undefined })} />
              </td>
              <td>{srcField(k)}</td>
            </tr>
          ))}
          {(['front', 'rear', 'side'] as const).map((z) => (
            <tr>
              <td class="pair">
                <NumField name={`clone_${z}_a`} spec={SPEC(`${z} A`, 'N/m', 0, 1e8)} value={d.stiffness[z].a_n_per_m ?? null} onCommit={(x) => setZone(z, 'a_n_per_m', x)} />
                <NumField name={`clone_${z}_b`} spec={SPEC(`${z} B`, 'N/m²', 0, 1e9)} value={d.stiffness[z].b_n_per_m2 ?? null} onCommit={(x) => setZone(z, 'b_n_per_m2', x)} />
              </td>
              <td>{srcField(`stiffness.${z}`)}</td>
            </tr>
          ))}
          <tr>
            <td>Stiffness (all zones)</td>
            <td>{srcField('stiffness')}</td>
          </tr>
        </tbody>
      </table>
      {errors.length > 0 && (
        <ul class="field-error">
          {errors.map((e) => (
            <li>{e}</li>
          ))}
        </ul>
      )}
      <div class="actions">
        <button id="clone-save" class="primary" type="submit">
          Save to my library
        </button>
        <button type="button" onClick={onCancel}>
          Cancel
        </button>
      </div>
    </form>
  );
}

function DxfPanel({ items, onSaved }: { items: LibraryItem[]; onSaved: (id: string) => void }) {
  const [file, setFile] = useState<File | null>(null);
  const [units, setUnits] = useState('');
  const [layers, setLayers] = useState('');
  const [front, setFront] = useState('+x');
  const [template, setTemplate] = useState('');
  const [id, setId] = useState('');
  const [make, setMake] = useState('');
  const [model, setModel] = useState('');
  const [years, setYears] = useState('');
  const [preview, setPreview] = useState<DxfVehicle | null>(null);
  const [note, setNote] = useState('');
  const [err, setErr] = useState('');

  const request = (): DxfRequest => ({
    layers: layers.split(/[,;\n]/).map((l) => l.trim()).filter(Boolean),
    units: units || null,
    front: front || null,
    join_tolerance_mm: null,
    template: template.trim() || null,
    id: id.trim() || null,
    make: make.trim() || null,
    model: model.trim() || null,
    years: years.trim() || null,
    class: null,
    mass_kg: null, yaw_inertia_kgm2: null,
    wheelbase_m: null,
    track_front_m: null,
    track_rear_m: null,
    front_overhang_m: null,
    cg_to_front_axle_m: null,
    stiffness: null,
    sources: {},
  });
  const go = async (save: boolean) => {
    setNote('');
    if (!file) {
      setErr('Choose a .dxf file first');
      return;
    }
    setErr('');
    clearError();
    const bytes = await fileBytes(file);
    const r = await attempt(() => importDxf(bytes, file.name, request(), save));
    if (!r) return;
    setPreview(r);
    if (save) {
      setNote(`Added ${r.vehicle.id} to the library.`);
      onSaved(r.vehicle.id);
    }
  };
  const rep = preview?.report;
  return (
    <Section title="Import a vehicle from a DXF drawing">
      <div class="fields">
        <label class="field">
          <span class="lbl">Drawing (.dxf)</span>
          <input id="dxf-file" type="file" accept=".dxf" onChange={(e) => setFile(e.currentTarget.files?.[0] ?? null)} />
          {err && <span class="field-error">{err}</span>}
        </label>
        <label class="field">
          <span class="lbl">Units</span>
          <select id="dxf-units" value={units} onChange={(e) => setUnits(e.currentTarget.value)}>
            <option value="">from the drawing ($INSUNITS)</option>
            <option value="mm">mm</option>
            <option value="cm">cm</option>
            <option value="m">m</option>
            <option value="in">in</option>
            <option value="ft">ft</option>
          </select>
        </label>
        <TextField id="dxf-layers" label="Layers (comma-separated; empty: all)" value={layers} onInput={setLayers} />
        <label class="field">
          <span class="lbl">Front points to</span>
          <select id="dxf-front" value={front} onChange={(e) => setFront(e.currentTarget.value)}>
            <option value="+x">+x</option>
            <option value="-x">−x</option>
            <option value="+y">+y</option>
            <option value="-y">−y</option>
          </select>
        </label>
        <label class="field">
          <span class="lbl">Template (mass, axles, CG, stiffness)</span>
          <input id="dxf-template" type="text" list="dxf-template-ids" value={template} onInput={(e) => setTemplate(e.currentTarget.value)} />
          <datalist id="dxf-template-ids">
            {items.map((i) => (
              <option value={i.id}>{`${i.make} ${i.model}`}</option>
            ))}
          </datalist>
        </label>
        <TextField id="dxf-id" label="Id" value={id} onInput={setId} />
        <TextField id="dxf-make" label="Make" value={make} onInput={setMake} />
        <TextField id="dxf-model" label="Model" value={model} onInput={setModel} />
        <TextField id="dxf-years" label="Years" value={years} onInput={setYears} />
      </div>
      <div class="actions">
        <button id="dxf-preview" onClick={() => go(false)}>
          Preview
        </button>
        <button id="dxf-save" class="primary" onClick={() => go(true)}>
          Add to library
        </button>
        {note && <span class="ok">{note}</span>}
      </div>
      {preview && rep && (
        <div class="dxf-result">
          <DrawingView id="dxf-preview-svg" drawing={preview.drawing} />
          <table class="kv small">
            <tbody>
              <tr><th>Layer</th><td>{rep.layer}</td></tr>
              <tr><th>DXF version</th><td>{rep.version}</td></tr>
              <tr><th>Unit</th><td>{rep.units} ({rep.units_from === 'option' ? 'as chosen' : rep.units_from === 'insunits' ? 'from $INSUNITS' : 'assumed: the drawing does not say'})</td></tr>
              <tr><th>Loops</th><td>{rep.loops_found} found, {rep.inner_loops} inside, {rep.other_loops} outside, {rep.open_chains} open chains</td></tr>
              <tr><th>Entities read</th><td>{Object.entries(rep.entities_read).map(([k, n]) => `${k} ${n}`).join(', ')}</td></tr>
              <tr><th>Size</th><td>{fmt(rep.length_m, 3, 'm')} × {fmt(rep.width_m, 3, 'm')}, {fmt(rep.area_m2, 2, 'm²')}</td></tr>
              <tr><th>Vehicle</th><td class="mono">{preview.vehicle.id} · {preview.vehicle.make} {preview.vehicle.model} · {preview.vehicle.mass_kg} kg</td></tr>
            </tbody>
          </table>
        </div>
      )}
      <ul id="dxf-messages" class="messages">
        {(preview?.messages ?? []).map((m) => (
          <li>{m}</li>
        ))}
      </ul>
    </Section>
  );
}
