// The Uncertainty tab: Monte Carlo studies and backward fits of a stored scenario version, each
// recorded in the case, with progress, cancel, percentiles, histograms and a scatter of rest positions.

import { useEffect, useState } from 'preact/hooks';
import { cancelRun, getStudy, runFit, runMontecarlo, scenarioJson } from './api';
import type { CaseDetail } from './bindings/CaseDetail';
import type { FitResult } from './bindings/FitResult';
import type { McResult } from './bindings/McResult';
import type { Stats } from './bindings/Stats';
import type { StudyProgress } from './bindings/StudyProgress';
import { readOnly, shortTime } from './common';
import { showError } from './errors';
import { colorOf, PlanView } from './draw';
import type { Pt } from './geometry';
import { fitTemplate, histogramBars, interval, measuredRest, montecarloTemplate, pct, restScatter } from './studies';
import { type Quantity, quantities } from './specEditor';
import { ParameterRows, UnknownRows } from './StudySpecs';
import { decimals } from './units';

/** Runs drawn in the scatter (the statistics use every run), as in the report. */
const SCATTER_SAMPLES = 2000;

export function UncertaintyTab({ detail, onChanged }: { detail: CaseDetail; onChanged: () => void }) {
  const number = detail.case.case_number;
  const versions = detail.scenarios;
  const [chosen, setChosen] = useState(versions.length ? versions[versions.length - 1].uuid : '');
  const version = versions.find((v) => v.uuid === chosen) ?? null;
  const [mcSpec, setMcSpec] = useState('');
  const [fitSpec, setFitSpec] = useState('');
  const [samples, setSamples] = useState('500');
  const [seed, setSeed] = useState('1');
  const [busy, setBusy] = useState<'mc' | 'fit' | null>(null);
  const [progress, setProgress] = useState<StudyProgress | null>(null);
  // A study's result with its scenario's measured rest positions (drawn in the scatter).
  const [mc, setMc] = useState<{ r: McResult; measured: (Pt | null)[] } | null>(null);
  const [measured, setMeasured] = useState<(Pt | null)[]>([]);
  const [fit, setFit] = useState<FitResult | null>(null);
  const [note, setNote] = useState('');
  const [offered, setOffered] = useState<Quantity[]>([]);

  // Fresh starting specs whenever another scenario version is chosen.
  useEffect(() => {
    if (!version) return;
    scenarioJson(number, version.name, version.version)
      .then((t) => {
        const s = JSON.parse(t);
        setOffered(quantities(s));
        setMeasured(measuredRest(s));
        setMcSpec(montecarloTemplate(s));
        setFitSpec(fitTemplate(s));
      })
      .catch(showError);
  }, [chosen]);

  const studies = detail.runs.filter((r) => r.model === 'montecarlo' || r.model === 'fit');

  const go = async (kind: 'mc' | 'fit') => {
    if (!version) return;
    setBusy(kind);
    setProgress(null);
    setNote('');
    try {
      if (kind === 'mc') {
        const n = Number.parseInt(samples, 10);
        const sd = Number.parseInt(seed, 10);
        if (!(n >= 1 && n <= 1000000) || !(sd >= 0)) {
          showError({ kind: 'input', messages: ['Samples must be a whole number from 1 to 1,000,000, and the seed a whole number ≥ 0.'] });
          return;
        }
        const st = await runMontecarlo(number, version.name, version.version, mcSpec, n, sd, setProgress);
        setMc({ r: st.result, measured });
        setNote(`Study ${st.run.uuid} recorded in the case (${decimals(st.run.duration_ms, 0)} ms).`);
      } else {
        const st = await runFit(number, version.name, version.version, fitSpec, setProgress);
        setFit(st.result);
        setNote(`Fit ${st.run.uuid} recorded in the case (${decimals(st.run.duration_ms, 0)} ms).`);
      }
      onChanged();
    } catch (e) {
      showError(e);
    } finally {
      setBusy(null);
    }
  };

  const open = async (uuid: string) => {
    try {
      const v = await getStudy(uuid);
      if (v.kind === 'montecarlo') setMc({ r: v.result, measured: measuredRest(v.input.scenario) });
      else setFit(v.result);
    } catch (e) {
      showError(e);
    }
  };

  if (versions.length === 0) return <p class="hint">Save and run a scenario first (Scene tab): studies vary a stored scenario version.</p>;

  return (
    <div class="studies">
      <div class="toolbar">
        <label class="field">
          <span class="lbl">Scenario version</span>
          <select id="study-scenario" class="study-scenario" value={chosen} onChange={(e) => setChosen(e.currentTarget.value)}>
            {versions.map((v) => (
              <option value={v.uuid}>
                {v.name} v{v.version}
              </option>
            ))}
          </select>
        </label>
        <span class="spacer" />
        <progress id="study-progress" max={progress?.total ?? 1} value={progress?.done ?? 0} />
        <span class="mono small" id="study-progress-text">
          {progress ? `${progress.done} / ${progress.total} runs` : busy ? 'starting…' : ''}
        </span>
        <button id="study-cancel" disabled={!busy} onClick={() => cancelRun().catch(showError)}>
          Cancel
        </button>
      </div>
      {note && (
        <p class="hint" id="study-note">
          {note}
        </p>
      )}
      {fit && <FitView r={fit} />}
      {mc && <McView r={mc.r} measured={mc.measured} />}
      <div class="cols">
        <div class="panel col-main">
          <div class="panel-head">
            <strong>Monte Carlo</strong>
            <span class="hint">inputs drawn at random per sample; distributions uniform, normal or triangular (docs/uncertainty.md)</span>
          </div>
          <ParameterRows text={mcSpec} onText={setMcSpec} offered={offered} disabled={busy !== null} />
          <details class="spec-json">
            <summary>The spec as JSON (edits here update the rows)</summary>
            <textarea id="mc-spec" rows={12} class="mono" value={mcSpec} onInput={(e) => setMcSpec(e.currentTarget.value)} />
          </details>
          <div class="toolbar">
            <label class="field">
              <span class="lbl">Samples</span>
              <input id="mc-samples" type="text" inputMode="numeric" value={samples} onInput={(e) => setSamples(e.currentTarget.value)} />
            </label>
            <label class="field">
              <span class="lbl">Seed</span>
              <input id="mc-seed" type="text" inputMode="numeric" value={seed} onInput={(e) => setSeed(e.currentTarget.value)} />
            </label>
            <button id="mc-run" class="primary" disabled={busy !== null || readOnly(detail).locked} title={readOnly(detail).why} onClick={() => go('mc')}>
              Run Monte Carlo
            </button>
          </div>
        </div>
        <div class="panel col-main">
          <div class="panel-head">
            <strong>Backward fit</strong>
            <span class="hint">unknowns with bounds and starts; rest and crush from the scenario's measured values</span>
          </div>
          <UnknownRows text={fitSpec} onText={setFitSpec} offered={offered} disabled={busy !== null} />
          <details class="spec-json">
            <summary>The spec as JSON: measurements such as an EDR delta-V, weights, the evaluation budget</summary>
            <textarea id="fit-spec" rows={12} class="mono" value={fitSpec} onInput={(e) => setFitSpec(e.currentTarget.value)} />
          </details>
          <div class="toolbar">
            <button id="fit-run" class="primary" disabled={busy !== null || readOnly(detail).locked} title={readOnly(detail).why} onClick={() => go('fit')}>
              Fit unknowns
            </button>
          </div>
        </div>
      </div>
      {studies.length > 0 && (
        <div class="panel">
          <div class="panel-head">
            <strong>Recorded studies</strong>
          </div>
          <table class="grid" id="study-list">
            <thead>
              <tr>
                <th>When</th>
                <th>Kind</th>
                <th>Scenario</th>
                <th>Took</th>
                <th />
              </tr>
            </thead>
            <tbody>
              {studies.map((r) => (
                <tr>
                  <td>{shortTime(r.created_at)}</td>
                  <td>{r.model === 'fit' ? 'backward fit' : 'Monte Carlo'}</td>
                  <td>
                    {r.scenario_name} v{r.scenario_version}
                  </td>
                  <td class="mono">{decimals(r.duration_ms / 1000, 1)} s</td>
                  <td>
                    <button type="button" class="small study-open" onClick={() => open(r.uuid)}>
                      Show
                    </button>
                  </td>
                </tr>
              ))}
            </tbody>
          </table>
        </div>
      )}
    </div>
  );
}

function McView({ r, measured }: { r: McResult; measured: (Pt | null)[] }) {
  const rows: [string, string, Stats | null, number, number][] = [];
  for (const v of r.vehicles) {
    rows.push([v.id, 'delta-V (km/h)', v.delta_v_kmh, 1, 1]);
    rows.push([v.id, 'vf (km/h)', v.vf_kmh, 1, 1]);
    rows.push([v.id, 'Ed (kJ)', v.deformation_energy_j, 1e-3, 1]);
    rows.push([v.id, 'rest x (m)', v.rest_x_m, 1, 2]);
    rows.push([v.id, 'rest y (m)', v.rest_y_m, 1, 2]);
    rows.push([v.id, 'rest heading (°)', v.rest_heading_deg, 1, 1]);
  }
  return (
    <div class="panel" id="mc-results">
      <div class="panel-head">
        <strong>
          Monte Carlo: {r.completed} of {r.samples_requested} runs (seed {r.seed})
        </strong>
        {r.failed > 0 && <span class="field-error">{r.failed} samples refused by the engine</span>}
      </div>
      <div class="cols">
        <table class="grid mc-table" id="mc-table">
          <thead>
            <tr>
              <th>Vehicle</th>
              <th>Quantity</th>
              <th>p5</th>
              <th>p50</th>
              <th>p95</th>
              <th title="95 % confidence intervals (CI) of the percentiles from these runs' order statistics: the sampling error alone, no distribution assumed; ≤ or ≥ where too few runs bound the other side">
                CI of p5
              </th>
              <th>CI of p50</th>
              <th>CI of p95</th>
            </tr>
          </thead>
          <tbody>
            {rows
              .filter((x) => x[2] !== null)
              .map(([id, name, s, k, d]) => (
                <tr data-vehicle={id} data-quantity={name}>
                  <td>{id}</td>
                  <td>{name}</td>
                  <td class="mono">{decimals((s as Stats).p5 * k, d)}</td>
                  <td class="mono p50">{decimals((s as Stats).p50 * k, d)}</td>
                  <td class="mono">{decimals((s as Stats).p95 * k, d)}</td>
                  <td class="mono ci-p5">{interval((s as Stats).ci95?.p5, k, d)}</td>
                  <td class="mono ci-p50">{interval((s as Stats).ci95?.p50, k, d)}</td>
                  <td class="mono ci-p95">{interval((s as Stats).ci95?.p95, k, d)}</td>
                </tr>
              ))}
          </tbody>
        </table>
        <div>
          {r.vehicles.map(
            (v, j) =>
              v.delta_v_kmh && (
                <figure class="study-fig">
                  <HistogramSvg s={v.delta_v_kmh} colour={colorOf(j)} />
                  <figcaption>
                    delta-V of {v.id}: {decimals(v.delta_v_kmh.min, 1)}–{decimals(v.delta_v_kmh.max, 1)} km/h
                  </figcaption>
                </figure>
              ),
          )}
        </div>
        <RestScatter r={r} measured={measured} />
      </div>
      <ul class="hint">
        {r.vehicles.map((v) => (
          <li data-vehicle={v.id}>
            {v.id}: {v.within_rest_fraction === null ? 'no rest position measured' : `within the measured rest position in ${pct(v.within_rest_fraction, v.within_rest_fraction_ci95)}`};{' '}
            {v.within_crush_fraction === null ? 'no crush measured' : `within the measured crush in ${pct(v.within_crush_fraction, v.within_crush_fraction_ci95)}`}
            {v.not_at_rest > 0 ? `; still moving at the end of ${v.not_at_rest} runs` : ''}
          </li>
        ))}
        {r.within_all_fraction !== null && <li>within every measurement: {pct(r.within_all_fraction, r.within_all_fraction_ci95)}</li>}
        <li>
          CI: 95 % confidence intervals of the percentiles of all possible runs, from these runs' order statistics (the sampling error
          alone, no distribution assumed); ≤ or ≥ where too few runs bound the other side
        </li>
      </ul>
    </div>
  );
}

function HistogramSvg({ s, colour }: { s: Stats; colour: string }) {
  const [w, h, top] = [260, 90, 12];
  return (
    <svg width={w} height={top + h + 14} class="histogram" role="img">
      <text x={0} y={9} font-size="10">
        tallest bin: {Math.max(0, ...s.histogram.counts)} runs
      </text>
      <g transform={`translate(0 ${top})`}>
        {histogramBars(s.histogram, w, h).map((b) => (
          <rect x={b.x} y={b.y} width={b.w} height={b.h} fill={colour} opacity={0.75}>
            <title>{b.count} runs</title>
          </rect>
        ))}
        <line x1={0} y1={h} x2={w} y2={h} stroke="#888" />
        <text x={0} y={h + 12} font-size="10">
          {decimals(s.histogram.edges[0], 1)}
        </text>
        <text x={w} y={h + 12} font-size="10" text-anchor="end">
          {decimals(s.histogram.edges[s.histogram.edges.length - 1], 1)}
        </text>
      </g>
    </svg>
  );
}

function RestScatter({ r, measured }: { r: McResult; measured: (Pt | null)[] }) {
  const shown = r.samples.slice(0, SCATTER_SAMPLES);
  const radius = r.spec.acceptance?.rest_distance_m ?? null;
  const sc = restScatter(shown, measured, radius);
  return (
    <figure class="study-fig">
      <PlanView
        id="mc-scatter"
        width={420}
        height={300}
        extent={sc.extent}
        legend={
          <g class="legend" transform="translate(10 16)">
            {r.vehicles.map((v, j) => (
              <g transform={`translate(${j * 110} 0)`}>
                <circle cx={4} cy={-4} r={4} fill={colorOf(j)} />
                <text x={12}>{v.id}</text>
              </g>
            ))}
          </g>
        }
      >
        {sc.circles.map((c) => (
          <circle class="measured-rest" cx={c.at[0]} cy={c.at[1]} r={c.radius_m} fill="none" stroke={colorOf(c.vehicle)} stroke-dasharray="5 3" vector-effect="non-scaling-stroke" />
        ))}
        {sc.dots.map((d) => (
          <circle class="rest-dot" cx={d.at[0]} cy={d.at[1]} r={sc.dot_m} fill={colorOf(d.vehicle)} opacity={0.6} />
        ))}
      </PlanView>
      <figcaption>
        Rest positions of the centres of gravity in {shown.length} runs, one dot per run and vehicle, at true scale
        {sc.circles.length > 0 ? `; dashed: the measured rest position and ${radius} m around it (the acceptance distance)` : ''}.
      </figcaption>
    </figure>
  );
}

function FitView({ r }: { r: FitResult }) {
  return (
    <div class="panel" id="fit-results">
      <div class="panel-head">
        <strong>
          Backward fit: {r.converged ? 'converged' : 'not converged'} after {r.evaluations} runs, cost {decimals(r.cost, 4)}
        </strong>
        <span class="hint">{r.termination}</span>
      </div>
      <table class="grid" id="fit-unknowns">
        <thead>
          <tr>
            <th>Unknown</th>
            <th>Start</th>
            <th>Fitted</th>
            <th>± 1 s.e.</th>
            <th>Bounds</th>
          </tr>
        </thead>
        <tbody>
          {r.unknowns.map((u) => (
            <tr data-path={u.path}>
              <td>{u.label}</td>
              <td class="mono">{decimals(u.start, 2)}</td>
              <td class="mono fitted">{decimals(u.value, 2)}</td>
              <td class="mono">{u.standard_error === null ? '—' : decimals(u.standard_error, 2)}</td>
              <td class={u.at_bound ? 'field-error' : ''}>
                [{u.min}, {u.max}]{u.at_bound ? ' at a bound' : ''}
              </td>
            </tr>
          ))}
        </tbody>
      </table>
      <table class="grid" id="fit-residuals">
        <thead>
          <tr>
            <th>Measurement</th>
            <th>Measured</th>
            <th>Computed</th>
            <th>s.d.</th>
            <th>(c − m)/s.d.</th>
          </tr>
        </thead>
        <tbody>
          {r.residuals.map((x) => (
            <tr>
              <td>
                {x.measurement} ({x.unit}){x.note ? ` — ${x.note}` : ''}
              </td>
              <td class="mono">{decimals(x.measured, 3)}</td>
              <td class="mono">{x.computed === null ? '—' : decimals(x.computed, 3)}</td>
              <td class="mono">{decimals(x.sd, 3)}</td>
              <td class="mono">{decimals(x.normalised, 2)}</td>
            </tr>
          ))}
        </tbody>
      </table>
      <p class="hint">{r.sensitivity.note}</p>
      {r.sensitivity.identifiable && r.sensitivity.to_inputs.length > 0 && (
        <table class="grid" id="fit-sensitivity">
          <thead>
            <tr>
              <th>Input changed</th>
              <th>By</th>
              {r.unknowns.map((u) => (
                <th>{u.label}</th>
              ))}
            </tr>
          </thead>
          <tbody>
            {r.sensitivity.to_inputs.map((i) => (
              <tr>
                <td>
                  {i.label} (from {i.nominal})
                </td>
                <td class="mono">{i.step > 0 ? `+${i.step}` : i.step}</td>
                {i.change.map((c) => (
                  <td class="mono">{c >= 0 ? `+${decimals(c, 2)}` : decimals(c, 2)}</td>
                ))}
              </tr>
            ))}
          </tbody>
        </table>
      )}
    </div>
  );
}
