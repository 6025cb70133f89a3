// The case's reports: build one from a run, verify a stored one, save it as a file.

import { useState } from 'preact/hooks';
import { buildReport, saveReport, verifyReport } from './api';
import type { CaseDetail } from './bindings/CaseDetail';
import type { Verification } from './bindings/Verification';
import { readOnly, shortTime } from './common';
import { attempt, clearError } from './errors';

export function ReportsPanel({ detail, onChanged }: { detail: CaseDetail; onChanged: () => void }) {
  const case_number = detail.case.case_number;
  const runs = detail.runs.filter((r) => r.model === 'rodm').sort((a, b) => b.created_at.localeCompare(a.created_at));
  const [run, setRun] = useState(runs[0]?.uuid ?? '');
  const [paper, setPaper] = useState('a4');
  const [qualification, setQualification] = useState('');
  const [busy, setBusy] = useState(false);
  const [note, setNote] = useState('');
  const [checked, setChecked] = useState<{ uuid: string; v: Verification } | null>(null);
  const [saving, setSaving] = useState<string | null>(null);
  const [path, setPath] = useState('');

  const build = async () => {
    clearError();
    setBusy(true);
    const r = await attempt(() => buildReport(case_number, run || null, paper, qualification || null));
    setBusy(false);
    if (r) {
      setNote(`${r.title} recorded (${Math.round(r.size_bytes / 1024)} KB).`);
      onChanged();
    }
  };
  const verify = async (uuid: string) => {
    clearError();
    const v = await attempt(() => verifyReport(case_number, uuid));
    if (v) setChecked({ uuid, v });
  };
  const save = async (uuid: string) => {
    clearError();
    const r = await attempt(() => saveReport(case_number, uuid, path));
    if (r !== undefined) {
      setNote(`Saved as ${path}.`);
      setSaving(null);
    }
  };

  return (
    <div id="reports-panel">
      <h4>Reports</h4>
      {detail.reports.length === 0 ? (
        <p class="hint">No report yet.</p>
      ) : (
        <table id="case-reports" class="grid small">
          <thead>
            <tr>
              <th>Time</th>
              <th>Run</th>
              <th>SHA-256</th>
              <th />
            </tr>
          </thead>
          <tbody>
            {detail.reports.map((r) => [
              // The title carries the scenario's name, often a paragraph: a row of its own, two
              // lines at most, the whole on hover.
              <tr key={`${r.uuid}-title`} class="report-title">
                <td colSpan={4}>
                  <div title={r.title}>{r.title}</div>
                </td>
              </tr>,
              <tr key={r.uuid} data-report={r.uuid}>
                <td>{shortTime(r.created_at)}</td>
                <td class="mono">{r.run_uuid ? r.run_uuid.slice(0, 8) : '—'}</td>
                <td class="mono small" title={r.pdf_sha256}>
                  {r.pdf_sha256.slice(0, 16)}…
                </td>
                <td>
                  <button type="button" class="small report-verify" onClick={() => verify(r.uuid)}>
                    Verify
                  </button>{' '}
                  <button type="button" class="small report-save" onClick={() => setSaving(r.uuid)}>
                    Save as…
                  </button>
                </td>
              </tr>,
            ])}
          </tbody>
        </table>
      )}
      {saving && (
        <div class="form">
          <label class="field">
            <span class="lbl">Save the PDF as (full path of a new file)</span>
            <input id="report-path" value={path} placeholder="/home/me/Documents/report.pdf" onInput={(e) => setPath(e.currentTarget.value)} />
          </label>
          <button id="report-save-go" type="button" onClick={() => save(saving)}>
            Save
          </button>{' '}
          <button type="button" onClick={() => setSaving(null)}>
            Cancel
          </button>
        </div>
      )}
      {checked && (
        <div id="report-verification" data-ok={checked.v.checks.every((c) => c.ok) ? 'yes' : 'no'}>
          <p class={checked.v.checks.every((c) => c.ok) ? 'ok' : 'problems'}>
            Report {checked.v.manifest.report_id}: {checked.v.checks.every((c) => c.ok) ? 'verified' : 'does NOT verify'}
          </p>
          <ul class="small">
            {checked.v.checks.map((c) => (
              <li key={c.name} data-ok={c.ok ? 'yes' : 'no'}>
                {c.ok ? '✓' : '✗'} {c.name}
                {c.ok ? '' : `: ${c.detail}`}
              </li>
            ))}
          </ul>
        </div>
      )}
      <div class="form">
        <label class="field">
          <span class="lbl">Run to report</span>
          <select id="report-run" value={run} onChange={(e) => setRun(e.currentTarget.value)}>
            {runs.map((r) => (
              <option key={r.uuid} value={r.uuid}>
                {r.scenario_name.slice(0, 40)} v{r.scenario_version} · {r.uuid.slice(0, 8)}
              </option>
            ))}
          </select>
        </label>
        <label class="field">
          <span class="lbl">Paper</span>
          <select id="report-paper" value={paper} onChange={(e) => setPaper(e.currentTarget.value)}>
            <option value="a4">A4</option>
            <option value="letter">US Letter</option>
          </select>
        </label>
        <label class="field">
          <span class="lbl">Expert's qualification (on the cover)</span>
          <input id="report-qualification" value={qualification} onInput={(e) => setQualification(e.currentTarget.value)} />
        </label>
        <button
          id="report-build"
          class="primary"
          type="button"
          disabled={busy || runs.length === 0 || readOnly(detail).locked}
          title={readOnly(detail).why}
          onClick={build}
        >
          {busy ? 'Building…' : 'Build report'}
        </button>
        {runs.length === 0 && <p class="hint">Run the scene first: a report reports a run.</p>}
        {note && (
          <p id="report-note" class="ok">
            {note}
          </p>
        )}
      </div>
    </div>
  );
}
