import { useLayoutEffect, useRef, useState } from 'preact/hooks';
import { createCase, listCases } from './api';
import type { CaseFields } from './bindings/CaseFields';
import type { CaseFilter } from './bindings/CaseFilter';
import type { CaseStatus } from './bindings/CaseStatus';
import type { CaseSummary } from './bindings/CaseSummary';
import { STATUS_LABEL, TextField, isIsoDate, shortTime } from './common';
import { attempt, clearError } from './errors';

const STATUSES: CaseStatus[] = ['open', 'in_progress', 'closed', 'archived'];

export function CaseList({ onOpen, onLoaded }: { onOpen: (n: string) => void; onLoaded: () => void }) {
  const [search, setSearch] = useState('');
  const [status, setStatus] = useState('');
  const [client, setClient] = useState('');
  const [from, setFrom] = useState('');
  const [to, setTo] = useState('');
  const [rows, setRows] = useState<CaseSummary[] | null>(null);
  const [created, setCreated] = useState<string | null>(null);
  const seq = useRef(0);

  const load = async () => {
    const n = ++seq.current;
    const filter: CaseFilter = {
      search: search.trim() || null,
      status: status && status !== 'all' ? (status as CaseStatus) : null,
      include_archived: status === 'all',
      client: client.trim() || null,
      accident_from: isIsoDate(from.trim()) ? from.trim() : null,
      accident_to: isIsoDate(to.trim()) ? to.trim() : null,
      limit: null,
    };
    const r = await attempt(() => listCases(filter));
    if (n !== seq.current) return;
    if (r) setRows(r);
    onLoaded();
  };

  // A layout effect, so that the first load is asked for before the first paint and the list
  // comes with the page instead of a frame later (about 80 ms of a cold start); a changed filter
  // waits 200 ms for the typing to settle.
  useLayoutEffect(() => {
    if (rows === null) {
      load();
      return;
    }
    const t = setTimeout(load, 200);
    return () => clearTimeout(t);
  }, [search, status, client, from, to]);

  const dateErr = (s: string) => (s.trim() && !isIsoDate(s.trim()) ? 'Date must be YYYY-MM-DD' : null);

  return (
    <div id="screen-cases" class="screen two-col">
      <div class="col-main">
        <div class="toolbar">
          <input id="case-search" type="search" placeholder="Search number, title, client, place, references…" value={search} onInput={(e) => setSearch(e.currentTarget.value)} />
          <select id="case-status-filter" value={status} onChange={(e) => setStatus(e.currentTarget.value)} title="Status">
            <option value="">All but archived</option>
            {STATUSES.map((s) => (
              <option value={s}>{STATUS_LABEL[s]}</option>
            ))}
            <option value="all">All, archived included</option>
          </select>
          <input id="case-client-filter" type="text" placeholder="Client" value={client} onInput={(e) => setClient(e.currentTarget.value)} />
          <label class="inline">
            Accident from
            <input id="case-date-from" type="text" placeholder="YYYY-MM-DD" size={10} value={from} onInput={(e) => setFrom(e.currentTarget.value)} />
          </label>
          <label class="inline">
            to
            <input id="case-date-to" type="text" placeholder="YYYY-MM-DD" size={10} value={to} onInput={(e) => setTo(e.currentTarget.value)} />
          </label>
          <button id="new-case" class="primary" onClick={() => document.getElementById('case-number')?.focus()}>
            New case
          </button>
        </div>
        {(dateErr(from) || dateErr(to)) && <p class="hint warn">{dateErr(from) ?? dateErr(to)} (the date filter is ignored until then)</p>}
        <table id="case-list" class="grid clickable">
          <thead>
            <tr>
              <th>Number</th>
              <th>Title</th>
              <th>Status</th>
              <th>Accident date</th>
              <th>Client</th>
              <th class="num">Vehicles</th>
              <th class="num">Runs</th>
              <th>Updated</th>
            </tr>
          </thead>
          <tbody>
            {(rows ?? []).map((c) => (
              <tr key={c.uuid} data-case={c.case_number} class={c.case_number === created ? 'fresh' : ''} onClick={() => onOpen(c.case_number)}>
                <td class="mono">{c.case_number}</td>
                <td>{c.title}</td>
                <td>
                  <span class={`badge s-${c.status}`}>{STATUS_LABEL[c.status] ?? c.status}</span>
                </td>
                <td>{c.accident_date ?? ''}</td>
                <td>{c.client ?? ''}</td>
                <td class="num">{c.vehicles}</td>
                <td class="num">{c.runs}</td>
                <td>{shortTime(c.updated_at)}</td>
              </tr>
            ))}
          </tbody>
        </table>
        {rows && rows.length === 0 && <p class="hint">No case matches.</p>}
      </div>
      <div class="col-side">
        <NewCaseForm
          onCreated={(n) => {
            setCreated(n);
            load();
          }}
        />
      </div>
    </div>
  );
}

export const emptyFields = (): CaseFields => ({
  title: '',
  status: 'open',
  accident_date: null,
  accident_place: null,
  client: null,
  insurer_ref: null,
  court_ref: null,
  expert: null,
  notes: '',
});

/** Field checks before the store sees the case: number and title required, date YYYY-MM-DD. */
export function caseFieldErrors(number: string | null, f: CaseFields): Record<string, string> {
  const e: Record<string, string> = {};
  if (number !== null) {
    if (number.trim() === '') e.number = 'Case number is required';
    else if (number !== number.trim()) e.number = 'Case number must not start or end with a space';
  }
  if (f.title.trim() === '') e.title = 'Title is required';
  if (f.accident_date && !isIsoDate(f.accident_date)) e.accident_date = 'Accident date must be a date as YYYY-MM-DD, e.g. 2024-03-17';
  return e;
}

/** Case facts form fields (shared by the new-case form and the overview). */
export function CaseFieldInputs({ f, update, errors, ids }: { f: CaseFields; update: (p: Partial<CaseFields>) => void; errors: Record<string, string>; ids: boolean }) {
  const opt = (v: string) => (v === '' ? null : v);
  const id = (s: string) => (ids ? s : undefined);
  return (
    <>
      <TextField id={id('case-title')} label="Title" value={f.title} error={errors.title} onInput={(v) => update({ title: v })} />
      <label class="field">
        <span class="lbl">Status</span>
        <select id={id('case-status')} value={f.status} onChange={(e) => update({ status: e.currentTarget.value as CaseStatus })}>
          {STATUSES.map((s) => (
            <option value={s}>{STATUS_LABEL[s]}</option>
          ))}
        </select>
      </label>
      <TextField id={id('case-date')} label="Accident date" placeholder="YYYY-MM-DD" value={f.accident_date ?? ''} error={errors.accident_date} onInput={(v) => update({ accident_date: opt(v) })} />
      <TextField id={id('case-place')} label="Place" value={f.accident_place ?? ''} onInput={(v) => update({ accident_place: opt(v) })} />
      <TextField id={id('case-client')} label="Client" value={f.client ?? ''} onInput={(v) => update({ client: opt(v) })} />
      <TextField id={id('case-insurer-ref')} label="Insurer reference" value={f.insurer_ref ?? ''} onInput={(v) => update({ insurer_ref: opt(v) })} />
      <TextField id={id('case-court-ref')} label="Court reference" value={f.court_ref ?? ''} onInput={(v) => update({ court_ref: opt(v) })} />
      <TextField id={id('case-expert')} label="Expert" value={f.expert ?? ''} onInput={(v) => update({ expert: opt(v) })} />
      <TextField id={id('case-notes')} label="Notes" multiline value={f.notes} onInput={(v) => update({ notes: v })} />
    </>
  );
}

function NewCaseForm({ onCreated }: { onCreated: (n: string) => void }) {
  const [number, setNumber] = useState('');
  const [f, setF] = useState<CaseFields>(emptyFields());
  const [errors, setErrors] = useState<Record<string, string>>({});
  const [busy, setBusy] = useState(false);
  const [done, setDone] = useState<string | null>(null);

  const save = async (ev: Event) => {
    ev.preventDefault();
    const e = caseFieldErrors(number, f);
    setErrors(e);
    setDone(null);
    if (Object.keys(e).length > 0) return;
    setBusy(true);
    clearError();
    const r = await attempt(() => createCase(number, f));
    setBusy(false);
    if (r) {
      setDone(`Case ${r.case_number} created.`);
      onCreated(r.case_number);
      setNumber('');
      setF(emptyFields());
    }
  };

  return (
    <form class="panel form" onSubmit={save} noValidate>
      <header class="panel-head">
        <h3>New case</h3>
      </header>
      <TextField id="case-number" label="Case number" value={number} error={errors.number} onInput={setNumber} placeholder="e.g. 2024-017" />
      <CaseFieldInputs f={f} update={(p) => setF((x) => ({ ...x, ...p }))} errors={errors} ids />
      <div class="actions">
        <button id="case-save" class="primary" type="submit" disabled={busy}>
          Create case
        </button>
        {done && <span class="ok">{done}</span>}
      </div>
    </form>
  );
}
