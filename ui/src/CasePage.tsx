import { useEffect, useState } from 'preact/hooks';
import { addCaseVehicle, addPhoto, archiveCase, getCase, getRun, library, photoImage, updateCase } from './api';
import type { CaseDetail } from './bindings/CaseDetail';
import type { CasePhoto } from './bindings/CasePhoto';
import type { CaseFields } from './bindings/CaseFields';
import type { LibraryItem } from './bindings/LibraryItem';
import type { RunView } from './bindings/RunView';
import { CaseFieldInputs, caseFieldErrors } from './CaseList';
import { STATUS_LABEL, TextField, fileBytes, readOnly, shortTime } from './common';
import { attempt, clearError } from './errors';
import { OverlayPanel } from './Overlay';
import { ReportsPanel } from './Reports';
import { ResultsTab } from './Results';
import { SceneTab } from './Scene';
import { UncertaintyTab } from './Studies';
import { fmt } from './units';

const TABS = [
  ['overview', 'Overview'],
  ['vehicles', 'Vehicles'],
  ['scene', 'Scene'],
  ['results', 'Results'],
  ['photos', 'Photos'],
  ['uncertainty', 'Uncertainty'],
  ['audit', 'Audit'],
] as const;
type Tab = (typeof TABS)[number][0];

export function CasePage({ number, onBack }: { number: string; onBack: () => void }) {
  const [detail, setDetail] = useState<CaseDetail | null>(null);
  const [tab, setTab] = useState<Tab>('overview');
  const [run, setRun] = useState<RunView | null>(null);

  const reload = async () => {
    const d = await attempt(() => getCase(number));
    if (d) setDetail(d);
    return d;
  };
  useEffect(() => {
    reload();
  }, [number]);

  const openRun = async (uuid: string) => {
    const r = await attempt(() => getRun(uuid));
    if (r) setRun(r);
  };

  // The results tab opens on the newest run when none is chosen yet.
  useEffect(() => {
    if (tab === 'results' && !run && detail && detail.runs.length > 0) {
      const newest = [...detail.runs].filter((r) => r.model === 'rodm').sort((a, b) => b.created_at.localeCompare(a.created_at))[0];
      if (newest) openRun(newest.uuid);
    }
  }, [tab, detail]);

  if (!detail) {
    return (
      <div id="case-page" data-case={number} class="screen">
        <p class="hint">Loading case {number}…</p>
      </div>
    );
  }
  const c = detail.case;
  return (
    <div id="case-page" data-case={number} class="screen">
      <div class="case-head">
        <button class="link" onClick={onBack}>
          ← Cases
        </button>
        <h2>
          <span class="mono">{c.case_number}</span> {c.title}
        </h2>
        <span class={`badge s-${c.status}`}>{STATUS_LABEL[c.status] ?? c.status}</span>
        <span class="hint">
          {c.accident_date ?? ''} {c.accident_place ?? ''}
        </span>
      </div>
      {c.status === 'archived' && (
        <div id="archived-notice" class="warnings" role="status">
          This case is archived and read-only: nothing in it can be added or changed until it is reopened
          (Overview, Reopen…).
        </div>
      )}
      <div class="tabs" role="tablist">
        {TABS.map(([id, label]) => (
          <button
            id={`tab-${id}`}
            role="tab"
            aria-selected={tab === id}
            class={tab === id ? 'active' : ''}
            onClick={() => {
              clearError();
              setTab(id);
            }}
          >
            {label}
            {id === 'vehicles' ? ` (${detail.vehicles.length})` : id === 'results' ? ` (${detail.runs.length})` : id === 'photos' ? ` (${detail.photos.length})` : ''}
          </button>
        ))}
      </div>
      <div class="tab-body">
        {tab === 'overview' && <Overview detail={detail} onSaved={reload} />}
        {tab === 'vehicles' && <VehiclesTab detail={detail} onChanged={reload} />}
        {/* The scene stays mounted so that unsaved edits survive a look at another tab. */}
        <div style={{ display: tab === 'scene' ? 'block' : 'none' }}>
          <SceneTab
            detail={detail}
            active={tab === 'scene'}
            onRun={async (v) => {
              setRun(v);
              setTab('results');
              await reload();
            }}
          />
        </div>
        {tab === 'results' && <ResultsTab detail={detail} run={run} onOpen={openRun} onChanged={reload} />}
        {tab === 'photos' && <PhotosTab detail={detail} onChanged={reload} />}
        {tab === 'uncertainty' && <UncertaintyTab detail={detail} onChanged={reload} />}
        {tab === 'audit' && <AuditTab detail={detail} />}
      </div>
    </div>
  );
}

/** A button whose action asks first: `id` is the button's, `${id}-confirm` the answer's. */
function Confirmed(props: {
  id: string;
  label: string;
  question: string;
  yes: string;
  danger?: boolean;
  act: () => Promise<unknown>;
  done: () => void;
}) {
  const [asking, setAsking] = useState(false);
  if (!asking) {
    return (
      <button id={props.id} type="button" onClick={() => setAsking(true)}>
        {props.label}
      </button>
    );
  }
  return (
    <>
      <span>{props.question}</span>
      <button
        id={`${props.id}-confirm`}
        type="button"
        class={props.danger ? 'danger' : undefined}
        onClick={async () => {
          setAsking(false);
          if (await props.act()) props.done();
        }}
      >
        {props.yes}
      </button>
      <button type="button" onClick={() => setAsking(false)}>
        No
      </button>
    </>
  );
}

function Overview({ detail, onSaved }: { detail: CaseDetail; onSaved: () => void }) {
  const c = detail.case;
  const pick = (): CaseFields => ({
    title: c.title,
    status: c.status,
    accident_date: c.accident_date,
    accident_place: c.accident_place,
    client: c.client,
    insurer_ref: c.insurer_ref,
    court_ref: c.court_ref,
    expert: c.expert,
    notes: c.notes,
  });
  const [f, setF] = useState<CaseFields>(pick);
  const [errors, setErrors] = useState<Record<string, string>>({});
  const [saved, setSaved] = useState('');
  // Reset when the stored facts change, not on every change of the case: a run or a photo
  // recorded meanwhile (a study finishing in another tab) must not wipe what is being typed here.
  useEffect(() => setF(pick()), [JSON.stringify(pick())]);
  const archived = c.status === 'archived';

  const save = async (e: Event) => {
    e.preventDefault();
    const errs = caseFieldErrors(null, f);
    setErrors(errs);
    if (Object.keys(errs).length) return;
    clearError();
    if (await attempt(() => updateCase(c.case_number, f))) {
      setSaved('Saved.');
      onSaved();
    }
  };
  return (
    <div class="two-col">
      <form id="case-overview" class="panel form col-main" onSubmit={save} noValidate>
        <header class="panel-head">
          <h3>Facts</h3>
          {archived && <span class="hint">Archived cases are read-only.</span>}
        </header>
        <fieldset disabled={archived}>
          <CaseFieldInputs f={f} update={(p) => { setF((x) => ({ ...x, ...p })); setSaved(''); }} errors={errors} ids={false} />
        </fieldset>
        <div class="actions">
          <button id="case-update" class="primary" type="submit" disabled={archived}>
            Save
          </button>
          {saved && <span class="ok">{saved}</span>}
          <span class="spacer" />
          {archived ? (
            <Confirmed
              id="case-reopen"
              label="Reopen…"
              question="Reopen this case? Its status becomes Open, and it can be changed again."
              yes="Yes, reopen"
              act={() => attempt(() => updateCase(c.case_number, { ...pick(), status: 'open' }))}
              done={onSaved}
            />
          ) : (
            <Confirmed
              id="case-archive"
              label="Archive…"
              question="Archive this case? It becomes read-only."
              yes="Yes, archive"
              danger
              act={() => attempt(() => archiveCase(c.case_number))}
              done={onSaved}
            />
          )}
        </div>
      </form>
      <div class="col-side panel">
        <header class="panel-head">
          <h3>Record</h3>
        </header>
        <table class="kv">
          <tbody>
            <tr><th>UUID</th><td class="mono small">{c.uuid}</td></tr>
            <tr><th>Created</th><td>{shortTime(c.created_at)}</td></tr>
            <tr><th>Updated</th><td>{shortTime(c.updated_at)}</td></tr>
            <tr><th>Vehicles</th><td>{detail.vehicles.length}</td></tr>
            <tr><th>Scenario versions</th><td>{detail.scenarios.length}</td></tr>
            <tr><th>Runs</th><td>{detail.runs.length}</td></tr>
            <tr><th>Photos</th><td>{detail.photos.length}</td></tr>
            <tr><th>Reports</th><td>{detail.reports.length}</td></tr>
          </tbody>
        </table>
        <ReportsPanel detail={detail} onChanged={onSaved} />
      </div>
    </div>
  );
}

function VehiclesTab({ detail, onChanged }: { detail: CaseDetail; onChanged: () => void }) {
  const [items, setItems] = useState<LibraryItem[]>([]);
  const [id, setId] = useState('');
  const [label, setLabel] = useState('');
  const [party, setParty] = useState('');
  const [plate, setPlate] = useState('');
  const [errors, setErrors] = useState<Record<string, string>>({});
  useEffect(() => {
    attempt(() => library('')).then((r) => r && setItems(r));
  }, []);
  const nextLabel = String.fromCharCode(65 + detail.vehicles.length);

  const add = async (e: Event) => {
    e.preventDefault();
    const errs: Record<string, string> = {};
    const lab = label.trim() || (label === '' ? nextLabel : '');
    if (!id.trim()) errs.id = 'Choose a library vehicle';
    if (!lab) errs.label = 'Label is required';
    else if (detail.vehicles.some((v) => v.label === lab)) errs.label = `Label ${lab} is already used in this case`;
    setErrors(errs);
    if (Object.keys(errs).length) return;
    clearError();
    const r = await attempt(() =>
      addCaseVehicle(detail.case.case_number, {
        label: lab,
        library_id: id.trim(),
        overrides: null,
        plate: plate.trim() || null,
        vin: null,
        party: party.trim() || null,
      }),
    );
    if (r) {
      setId('');
      setLabel('');
      setParty('');
      setPlate('');
      onChanged();
    }
  };
  const chosen = items.find((i) => i.id === id.trim());
  return (
    <div>
      <table id="case-vehicles" class="grid">
        <thead>
          <tr>
            <th>Label</th>
            <th>Library id</th>
            <th>Make / model</th>
            <th>Years</th>
            <th class="num">Mass (kg)</th>
            <th class="num">Length (m)</th>
            <th class="num">Width (m)</th>
            <th>Party</th>
            <th>Plate</th>
            <th>Overrides</th>
          </tr>
        </thead>
        <tbody>
          {detail.vehicles.map((v) => (
            <tr key={v.uuid} data-vehicle={v.label}>
              <td class="mono">{v.label}</td>
              <td class="mono">{v.library_id ?? '(inline)'}</td>
              <td>
                {v.vehicle.make} {v.vehicle.model}
              </td>
              <td>{v.vehicle.years}</td>
              <td class="num">{fmt(v.overrides?.mass_kg ?? v.vehicle.mass_kg, 0)}</td>
              <td class="num">{fmt(v.vehicle.length_m, 2)}</td>
              <td class="num">{fmt(v.vehicle.width_m, 2)}</td>
              <td>{v.party ?? ''}</td>
              <td>{v.plate ?? ''}</td>
              <td class="mono small">{v.overrides ? JSON.stringify(v.overrides) : ''}</td>
            </tr>
          ))}
        </tbody>
      </table>
      {detail.vehicles.length === 0 && <p class="hint">No vehicle yet: add one from the library.</p>}
      <form class="panel form inline-form" onSubmit={add} noValidate>
        <header class="panel-head">
          <h3>Add from library</h3>
        </header>
        <label class="field">
          <span class="lbl">Library vehicle</span>
          <input id="add-vehicle-id" type="text" list="library-ids" value={id} placeholder="type to search ids" class={errors.id ? 'invalid' : undefined} onInput={(e) => setId(e.currentTarget.value)} />
          {errors.id && <span class="field-error">{errors.id}</span>}
          <datalist id="library-ids">
            {items.map((i) => (
              <option value={i.id}>{`${i.make} ${i.model} ${i.years} (${i.mass_kg} kg)`}</option>
            ))}
          </datalist>
        </label>
        <TextField id="add-vehicle-label" label="Label" value={label} placeholder={nextLabel} error={errors.label} onInput={setLabel} />
        <TextField id="add-vehicle-party" label="Party" value={party} onInput={setParty} />
        <TextField id="add-vehicle-plate" label="Plate" value={plate} onInput={setPlate} />
        <div class="actions">
          <button id="add-vehicle-submit" class="primary" type="submit" disabled={readOnly(detail).locked} title={readOnly(detail).why}>
            Add vehicle
          </button>
          {chosen && (
            <span class="hint">
              {chosen.make} {chosen.model} {chosen.years}, {chosen.mass_kg} kg, {chosen.length_m} × {chosen.width_m} m
            </span>
          )}
        </div>
      </form>
    </div>
  );
}

/** A photo's upright thumbnail, loaded on demand. */
function Thumb({ case_number, uuid }: { case_number: string; uuid: string }) {
  const [url, setUrl] = useState('');
  useEffect(() => {
    photoImage(case_number, uuid, 160).then((i) => setUrl(i.data_url), () => setUrl(''));
  }, [uuid]);
  return url ? <img class="thumb" src={url} alt="" /> : <span class="thumb" />;
}

function PhotosTab({ detail, onChanged }: { detail: CaseDetail; onChanged: () => void }) {
  const [open, setOpen] = useState<string | null>(null);
  const [file, setFile] = useState<File | null>(null);
  const [caption, setCaption] = useState('');
  const [note, setNote] = useState('');
  const add = async (e: Event) => {
    e.preventDefault();
    if (!file) {
      setNote('Choose a photo file first.');
      return;
    }
    clearError();
    const bytes = await fileBytes(file);
    const r = await attempt(() => addPhoto(detail.case.case_number, bytes, file.name, caption));
    if (r) {
      setNote(r.already_in_case ? `${file.name}: these bytes were already in the case.` : `${file.name} added.`);
      setCaption('');
      onChanged();
    }
  };
  return (
    <div>
      <table id="case-photos" class="grid">
        <thead>
          <tr>
            <th />
            <th>File</th>
            <th>Caption</th>
            <th>Type</th>
            <th class="num">Size (px)</th>
            <th class="num">Bytes</th>
            <th>Taken (EXIF)</th>
            <th>Camera</th>
            <th>Vehicle</th>
            <th>SHA-256</th>
            <th>Added</th>
            <th />
          </tr>
        </thead>
        <tbody>
          {detail.photos.map((p) => (
            <tr key={p.uuid} data-photo={p.uuid} data-tags={p.tags.join(' ')}>
              <td>
                <Thumb case_number={detail.case.case_number} uuid={p.uuid} />
              </td>
              <td>{p.original_name}</td>
              <td>{p.caption}</td>
              <td>{p.mime}</td>
              <td class="num">
                {p.width_px} × {p.height_px}
              </td>
              <td class="num">{p.size_bytes}</td>
              <td>{p.exif_time ?? ''}</td>
              <td>{p.camera ?? ''}</td>
              <td>{p.vehicle_label ?? ''}</td>
              <td class="mono small" title={p.sha256}>
                {p.sha256.slice(0, 12)}…
              </td>
              <td>{shortTime(p.added_at)}</td>
              <td>
                {!p.tags.includes('overlay') && (
                  <button type="button" class="small overlay-open" onClick={() => setOpen(p.uuid)}>
                    Rectify &amp; overlay…
                  </button>
                )}
              </td>
            </tr>
          ))}
        </tbody>
      </table>
      {open && detail.photos.some((p) => p.uuid === open) && (
        <OverlayPanel
          detail={detail}
          photo={detail.photos.find((p) => p.uuid === open) as CasePhoto}
          onClose={() => setOpen(null)}
          onSaved={onChanged}
        />
      )}
      <form class="panel form inline-form" onSubmit={add}>
        <header class="panel-head">
          <h3>Add photo</h3>
        </header>
        <label class="field">
          <span class="lbl">Photo file</span>
          <input id="photo-file" type="file" accept="image/*,.jpg,.jpeg,.png,.tif,.tiff,.heic" onChange={(e) => setFile(e.currentTarget.files?.[0] ?? null)} />
        </label>
        <TextField id="photo-caption" label="Caption" value={caption} onInput={setCaption} />
        <div class="actions">
          <button id="photo-add" class="primary" type="submit" disabled={readOnly(detail).locked} title={readOnly(detail).why}>
            Add photo
          </button>
          {note && <span class="ok">{note}</span>}
        </div>
      </form>
    </div>
  );
}

function AuditTab({ detail }: { detail: CaseDetail }) {
  return (
    <table id="audit-log" class="grid">
      <thead>
        <tr>
          <th class="num">Seq</th>
          <th>Time</th>
          <th>Actor</th>
          <th>Action</th>
          <th>Entity</th>
          <th>Detail</th>
          <th>Hash</th>
        </tr>
      </thead>
      <tbody>
        {detail.audit.map((a) => (
          <tr key={`${a.source}-${a.seq}`}>
            <td class="num">{a.seq}</td>
            <td>{shortTime(a.at)}</td>
            <td>{a.actor}</td>
            <td>{a.action}</td>
            <td>{a.entity}</td>
            <td class="mono small detail">{JSON.stringify(a.detail)}</td>
            <td class="mono small" title={a.hash}>
              {a.hash.slice(0, 10)}…
            </td>
          </tr>
        ))}
      </tbody>
    </table>
  );
}
