import { useEffect, useMemo, useRef, useState } from 'preact/hooks';
import { getRun, impulseCheck } from './api';
import type { ImpulseCheck } from './bindings/ImpulseCheck';
import type { CaseDetail } from './bindings/CaseDetail';
import type { Obstacle } from './bindings/Obstacle';
import type { RunView } from './bindings/RunView';
import type { SimResult } from './bindings/SimResult';
import type { VehicleResult } from './bindings/VehicleResult';
import { Section, readOnly, shortTime } from './common';
import { COLORS, Contour, Grid, PlanView, ScaleAndAxes, VehicleShape, poseTransform, worldTransform } from './draw';
import { frameOfStep, stepAt } from './animation';
import { attempt } from './errors';
import { bounds, fitView, pathOf, vehicleToWorld, type Pt } from './geometry';
import { TimePlot, type Series } from './Plot';
import { fixed1, fmt, jToKj } from './units';

export function ResultsTab({
  detail,
  run,
  onOpen,
  onChanged,
}: {
  detail: CaseDetail;
  run: RunView | null;
  onOpen: (uuid: string) => void;
  onChanged: () => void;
}) {
  const runs = [...detail.runs].sort((a, b) => b.created_at.localeCompare(a.created_at));
  const [other, setOther] = useState<RunView | null>(null);
  return (
    <div>
      <Section title="Runs of this case">
        <table id="run-list" class="grid clickable small">
          <thead>
            <tr>
              <th>Run</th>
              <th>Time</th>
              <th>Scenario</th>
              <th class="num">Version</th>
              <th>Model</th>
              <th>Engine</th>
              <th class="num">Duration (s)</th>
              <th>Compare</th>
            </tr>
          </thead>
          <tbody>
            {runs.map((r) => (
              <tr
                key={r.uuid}
                data-run={r.uuid}
                data-model={r.model}
                class={run?.run.uuid === r.uuid ? 'current' : ''}
                // An impulse check is shown with the RODM run it checks, not opened on its own.
                onClick={() => r.model === 'rodm' && onOpen(r.uuid)}
                title={
                  r.model === 'rodm'
                    ? 'Open this run'
                    : r.model === 'impulse'
                      ? 'Impulse-model check: its numbers are shown under the RODM run it checks'
                      : 'A study: open it in the Uncertainty tab'
                }
              >
                <td class="mono">{r.uuid.slice(0, 8)}</td>
                <td>{shortTime(r.created_at)}</td>
                <td>{r.scenario_name}</td>
                <td class="num">{r.scenario_version}</td>
                <td>{r.model}</td>
                <td>{r.engine_version}</td>
                <td class="num">{fmt(r.duration_ms / 1000, 2)}</td>
                <td>
                  {run && run.run.uuid !== r.uuid && r.model === 'rodm' && (
                    <button
                      class="link small"
                      onClick={async (e) => {
                        e.stopPropagation();
                        const v = await attempt(() => getRun(r.uuid));
                        if (v) setOther(v);
                      }}
                    >
                      Compare with…
                    </button>
                  )}
                </td>
              </tr>
            ))}
          </tbody>
        </table>
        {runs.length === 0 && <p class="hint">No run yet: set up the scene and press Run.</p>}
      </Section>
      {run && <RunResults key={run.run.uuid} view={run} caseNumber={detail.case.case_number} ro={readOnly(detail)} onChanged={onChanged} />}
      {run && other && (
        <Section title="Comparison" actions={<button class="small" onClick={() => setOther(null)}>Close</button>}>
          <div class="compare">
            {[run, other].map((v) => (
              <div>
                <h4>
                  Run <span class="mono">{v.run.uuid.slice(0, 8)}</span> · {v.run.scenario_name} v{v.run.scenario_version} · {shortTime(v.run.created_at)}
                </h4>
                <VehicleTable result={v.result} />
                <BalancesTable result={v.result} />
              </div>
            ))}
          </div>
        </Section>
      )}
    </div>
  );
}

// Column, heading, conversion for display, decimals shown (crush in centimetres' precision).
const COLS: [keyof VehicleResult, string, (x: number) => number, number][] = [
  ['vs_kmh', 'vs (km/h)', (x) => x, 1],
  ['vf_kmh', 'vf (km/h)', (x) => x, 1],
  ['delta_v_kmh', 'Δv (km/h)', (x) => x, 1],
  ['pdof_deg', 'PDOF (deg)', (x) => x, 1],
  ['deformation_energy_j', 'Ed (kJ)', jToKj, 1],
  ['ees_kmh', 'EES (km/h)', (x) => x, 1],
  ['peak_accel_g', 'Peak acc. (g)', (x) => x, 1],
  ['mean_accel_g', 'Mean acc. (g)', (x) => x, 1],
  ['max_crush_m', 'Max crush (m)', (x) => x, 2],
  ['yaw_rate_after_degs', 'Yaw rate after (deg/s)', (x) => x, 1],
];

/** The per-vehicle results: each cell shows one decimal, `data-value` the number as computed. */
export /** How far the results moved when the scene was run again at half the time step. */
function StepCheckTable({ result: r }: { result: SimResult }) {
  const c = r.step_check!;
  const opt = (x: number | null, d: number) => (x === null ? '–' : fmt(x, d));
  return (
    <div id="step-check-result">
      <h4>
        Time-step check at {c.time_step_ms} ms (run: {r.settings.time_step_ms} ms) ·{' '}
        <span class={c.within_limits ? 'ok' : 'warn'}>{c.within_limits ? 'converged' : 'not converged'}</span>
      </h4>
      <table class="grid small">
        <thead>
          <tr>
            <th>Vehicle</th>
            <th class="num">Δv change (km/h)</th>
            <th class="num">vf change (km/h)</th>
            <th class="num">Ed change (kJ)</th>
            <th class="num">Rest moves (m)</th>
            <th class="num">Rest heading (deg)</th>
          </tr>
        </thead>
        <tbody>
          {c.vehicles.map((v) => (
            <tr data-vehicle={v.id}>
              <td>{v.id}</td>
              <td class="num" data-col="delta_v_change_kmh" data-value={v.delta_v_change_kmh}>{fmt(v.delta_v_change_kmh, 2)}</td>
              <td class="num">{fmt(v.vf_change_kmh, 2)}</td>
              <td class="num">{fmt(jToKj(v.deformation_energy_change_j), 1)}</td>
              <td class="num" data-col="rest_shift_m" data-value={v.rest_shift_m ?? ''}>{v.rest_state_agrees ? opt(v.rest_shift_m, 2) : 'at rest in one run only'}</td>
              <td class="num">{opt(v.rest_heading_change_deg, 1)}</td>
            </tr>
          ))}
        </tbody>
      </table>
      <p class="hint">
        Limits: {c.limits.delta_v_kmh} km/h of Δv, {c.limits.rest_m} m and {c.limits.rest_heading_deg} deg of rest position. Changes are the half-step run minus this run.
      </p>
    </div>
  );
}

function VehicleTable({ result, id }: { result: SimResult; id?: string }) {
  return (
    <table id={id} class="grid results">
      <thead>
        <tr>
          <th>Vehicle</th>
          {COLS.map(([, h]) => (
            <th class="num">{h}</th>
          ))}
          <th class="num">PDOF clock</th>
          <th>Rest x, y (m), heading (deg)</th>
          <th>Rest error</th>
        </tr>
      </thead>
      <tbody>
        {result.vehicles.map((v) => (
          <tr data-vehicle={v.id}>
            <th class="mono">{v.id}</th>
            {COLS.map(([k, , show, digits]) => {
              const x = v[k] as number | null;
              return (
                <td class="num" data-col={k} data-value={x === null ? '' : String(x)}>
                  {x === null ? '—' : fmt(show(x), digits)}
                </td>
              );
            })}
            <td class="num" data-col="pdof_clock">
              {v.pdof_clock ?? '—'}
            </td>
            <td data-col="rest">{v.rest ? `${fmt(v.rest.x_m, 2)}, ${fmt(v.rest.y_m, 2)}, ${fmt(v.rest.heading_deg, 1)} (t = ${fmt(v.rest.t_s, 2)} s)` : 'still moving'}</td>
            <td data-col="rest_error">
              {v.rest_error ? `${fmt(v.rest_error.distance_m, 2, 'm')} (dx ${fmt(v.rest_error.dx_m, 2)}, dy ${fmt(v.rest_error.dy_m, 2)}), ${fmt(v.rest_error.heading_deg, 1, 'deg')}` : '—'}
            </td>
          </tr>
        ))}
      </tbody>
    </table>
  );
}

function BalancesTable({ result }: { result: SimResult }) {
  const b = result.balances;
  const kj = (j: number) => fmt(jToKj(j), 2, 'kJ');
  const rows: [string, string][] = [
    ['Momentum residual (relative)', b.momentum_residual_rel.toExponential(2)],
    ['Angular momentum residual (relative)', b.angular_momentum_residual_rel.toExponential(2)],
    ['Energy residual (relative)', b.energy_residual_rel.toExponential(2)],
    ['Kinetic energy, initial', kj(b.kinetic_initial_j)],
    ['Kinetic energy, final', kj(b.kinetic_final_j)],
    ['Deformation energy', kj(b.deformation_j)],
    ['Friction between bodies', kj(b.friction_j)],
    ['Tyre energy', kj(b.tyre_j)],
    ['Residual', kj(b.residual_j)],
    ['Total deformation energy', kj(result.total_deformation_energy_j)],
  ];
  return (
    <table class="kv balances">
      <tbody>
        {rows.map(([k, v]) => (
          <tr>
            <th>{k}</th>
            <td class="num">{v}</td>
          </tr>
        ))}
      </tbody>
    </table>
  );
}

type ReadOnly = ReturnType<typeof readOnly>;

function RunResults({ view, caseNumber, ro, onChanged }: { view: RunView; caseNumber: string; ro: ReadOnly; onChanged: () => void }) {
  const r = view.result;
  const imp = r.impact;
  return (
    <>
      <Section title={`Results · run ${view.run.uuid.slice(0, 8)} · ${view.run.scenario_name} v${view.run.scenario_version} · engine ${r.engine.version}`}>
        <VehicleTable result={r} id="results-table" />
        <p class="hint">
          {imp
            ? `First impact ${fmt(imp.start_s, 3)}–${fmt(imp.end_s, 3)} s, maximum intrusion at ${fmt(imp.max_intrusion_s, 3)} s; bodies ${imp.bodies.join(', ')}.`
            : 'The bodies never touched.'}{' '}
          {r.impacts.length > 1 ? `${r.impacts.length} contact episodes.` : ''}
        </p>
        {r.diagnostics.warnings.length > 0 && (
          <div id="result-warnings" class="warnings">
            <strong>Warnings</strong>
            <ul>
              {r.diagnostics.warnings.map((w) => (
                <li>{w}</li>
              ))}
            </ul>
          </div>
        )}
        {r.step_check && <StepCheckTable result={r} />}
        <div class="two-col">
          <div class="col-main">
            <h4>Balances</h4>
            <BalancesTable result={r} />
          </div>
          <div class="col-side">
            <h4>Control points</h4>
            {r.vehicles.every((v) => v.control_points.length === 0) ? (
              <p class="hint">
                None in this scenario (a vehicle's <code>control_points</code> give Δv and accelerations at seats or sensors).
              </p>
            ) : (
              <table class="grid small">
                <thead>
                  <tr>
                    <th>Vehicle</th>
                    <th>Point</th>
                    <th class="num">Δv (km/h)</th>
                    <th class="num">Peak (g)</th>
                    <th class="num">Mean (g)</th>
                  </tr>
                </thead>
                <tbody>
                  {r.vehicles.flatMap((v) =>
                    v.control_points.map((c) => (
                      <tr>
                        <td>{v.id}</td>
                        <td>{c.name}</td>
                        <td class="num">{fixed1(c.delta_v_kmh)}</td>
                        <td class="num">{fixed1(c.peak_accel_g)}</td>
                        <td class="num">{fixed1(c.mean_accel_g)}</td>
                      </tr>
                    )),
                  )}
                </tbody>
              </table>
            )}
            <details>
              <summary>Settings used</summary>
              <pre class="json">{JSON.stringify(r.settings, null, 2)}</pre>
            </details>
          </div>
        </div>
      </Section>
      <Section title="Impulse–momentum check (same impact point, plane, restitution and friction)">
        <ImpulsePanel view={view} caseNumber={caseNumber} ro={ro} onChanged={onChanged} />
      </Section>
      <Section title="Animation (world frame, deformed contours)">
        <Animation view={view} />
      </Section>
      <Section title="Deformation and COCA (vehicle frame)">
        <div class="contours">
          {r.vehicles.map((v, i) => (
            <IntrusionView v={v} color={COLORS[i % COLORS.length]} />
          ))}
        </div>
      </Section>
      <Section title="Time histories">
        <Plots result={r} />
      </Section>
    </>
  );
}

/** The impulse model at this run's impact, beside the RODM's numbers (recomputed on request). */
function ImpulsePanel({ view, caseNumber, ro, onChanged }: { view: RunView; caseNumber: string; ro: ReadOnly; onChanged: () => void }) {
  const [check, setCheck] = useState<ImpulseCheck | null>(null);
  useEffect(() => setCheck(null), [view.run.uuid]);
  const run = async () => {
    const c = await attempt(() => impulseCheck(caseNumber, view.run.uuid));
    if (c) {
      setCheck(c);
      onChanged();
    }
  };
  if (!check)
    return (
      <p>
        <button id="impulse-run" disabled={ro.locked} title={ro.why} onClick={run}>
          Run the impulse model at this impact
        </button>{' '}
        <span class="hint">Kudlich–Slibar, as PC-Crash uses it: vehicles where and as fast as they were when contact began.</span>
      </p>
    );
  const cfg = check.input.impact;
  const res = check.result;
  return (
    <>
      <p class="hint">
        {res.impact_type} impact at ({fmt(cfg.point_m[0], 2)}, {fmt(cfg.point_m[1], 2)}) m, contact plane {fmt(cfg.plane_deg, 1)} deg,
        restitution {fmt(cfg.restitution, 2)}, friction {fmt(cfg.friction, 2)}; energy dissipated {fmt(jToKj(res.energy_dissipated_j), 1, 'kJ')}.
        {check.run ? ` Recorded in the case as run ${check.run.uuid.slice(0, 8)}.` : ''}
      </p>
      <table id="impulse-table" class="grid results">
        <thead>
          <tr>
            <th>Vehicle</th>
            <th class="num">vs at contact (km/h)</th>
            <th class="num">vf (km/h)</th>
            <th class="num">Δv impulse (km/h)</th>
            <th class="num">Δv RODM (km/h)</th>
            <th class="num">difference</th>
            <th class="num">PDOF impulse (deg)</th>
            <th class="num">Yaw rate after (deg/s)</th>
          </tr>
        </thead>
        <tbody>
          {res.vehicles.map((v) => {
            const rodm = view.result.vehicles.find((x) => x.id === v.id);
            const diff = rodm && rodm.delta_v_kmh !== 0 ? (100 * (v.delta_v_kmh - rodm.delta_v_kmh)) / rodm.delta_v_kmh : null;
            return (
              <tr data-vehicle={v.id}>
                <th class="mono">{v.id}</th>
                <td class="num">{fixed1(v.vs_kmh)}</td>
                <td class="num">{fixed1(v.vf_kmh)}</td>
                <td class="num" data-col="delta_v_kmh" data-value={String(v.delta_v_kmh)}>
                  {fixed1(v.delta_v_kmh)}
                </td>
                <td class="num">{rodm ? fixed1(rodm.delta_v_kmh) : '—'}</td>
                <td class="num">{diff === null ? '—' : `${diff >= 0 ? '+' : ''}${fmt(diff, 1)} %`}</td>
                <td class="num">{fixed1(v.pdof_deg)}</td>
                <td class="num">{fixed1(v.yaw_rate_after_degs)}</td>
              </tr>
            );
          })}
        </tbody>
      </table>
    </>
  );
}

const ANIM_W = 900;
const ANIM_H = 480;

function Animation({ view }: { view: RunView }) {
  const h = view.result.history;
  const frames = h?.frames ?? [];
  const [k, setK] = useState(0);
  const [playing, setPlaying] = useState(false);
  const [speed, setSpeed] = useState(0.1);
  const rafRef = useRef(0);

  const times = h?.t_s ?? [];
  // Each vehicle's measured rest position, drawn against the computed one.
  const measured = view.result.vehicles.map((v) => view.scenario.vehicles.find((sv) => sv.id === v.id)?.measured?.rest ?? null);
  const frameOf = useMemo(() => frameOfStep(times, frames.map((f) => f.t_s)), [view]);
  const box = useMemo(() => {
    const pts: Pt[] = measured.flatMap((m) => (m ? [[m.x_m, m.y_m] as Pt] : []));
    if (h) {
      h.vehicles.forEach((vh) => {
        for (let i = 0; i < vh.x_m.length; i += Math.max(1, Math.floor(vh.x_m.length / 200))) pts.push([vh.x_m[i], vh.y_m[i]]);
        pts.push([vh.x_m[vh.x_m.length - 1], vh.y_m[vh.y_m.length - 1]]);
      });
    }
    const b = bounds(pts.length ? pts : [[-10, -10], [10, 10]]);
    return { minX: b.minX - 4, maxX: b.maxX + 4, minY: b.minY - 4, maxY: b.maxY + 4 };
  }, [view]);
  const [w, setW] = useState(ANIM_W);
  const wrap = useRef<HTMLDivElement>(null);
  useEffect(() => {
    if (wrap.current) setW(Math.max(480, Math.min(1400, wrap.current.clientWidth)));
  }, []);
  const pv = fitView(box, w, ANIM_H, 20);

  useEffect(() => {
    if (!playing || times.length === 0) return;
    const first = k >= times.length - 1 ? 0 : k;
    const t0 = times[first];
    const start = performance.now();
    const tick = (now: number) => {
      const idx = stepAt(times, t0 + ((now - start) / 1000) * speed);
      setK(idx);
      if (idx >= times.length - 1) {
        setPlaying(false);
        return;
      }
      rafRef.current = requestAnimationFrame(tick);
    };
    rafRef.current = requestAnimationFrame(tick);
    return () => cancelAnimationFrame(rafRef.current);
  }, [playing, speed]);

  if (!h || times.length === 0) return <p class="hint">This run has no history to animate.</p>;
  const step = Math.min(k, times.length - 1);
  const frame = frameOf[step];
  // Before the first contact the contours are the undeformed ones.
  const contours = frame < 0 ? view.result.vehicles.map((v) => v.contour_undeformed_m) : frames[frame].contours_m;
  const ids = view.result.vehicles.map((v) => v.id);
  const obstacles: Obstacle[] = view.scenario.obstacles ?? [];
  return (
    <div ref={wrap}>
      <div class="toolbar">
        <button id="anim-play" onClick={() => setPlaying(!playing)}>
          {playing ? 'Pause' : 'Play'}
        </button>
        <input
          id="anim-slider"
          type="range"
          min={0}
          max={times.length - 1}
          step={1}
          value={k}
          onInput={(e) => {
            setPlaying(false);
            setK(Number(e.currentTarget.value));
          }}
        />
        <span id="anim-time" class="mono">
          t = {times[step].toFixed(3)} s
        </span>
        <span class="hint" id="anim-step">
          step {step + 1} / {times.length}
          {frame < 0 ? ' · undeformed' : frames[frame].t_s === times[step] ? ' · contour of this step' : ` · contour of t = ${frames[frame].t_s.toFixed(3)} s`}
        </span>
        <label class="inline">
          speed
          <select value={String(speed)} onChange={(e) => setSpeed(Number(e.currentTarget.value))}>
            <option value="0.02">0.02×</option>
            <option value="0.05">0.05×</option>
            <option value="0.1">0.1×</option>
            <option value="0.25">0.25×</option>
            <option value="0.5">0.5×</option>
            <option value="1">1× (real time)</option>
          </select>
        </label>
      </div>
      <svg id="anim-svg" class="plan" width={w} height={ANIM_H} viewBox={`0 0 ${w} ${ANIM_H}`}>
        <g transform={worldTransform(pv)}>
          <Grid view={pv} w={w} h={ANIM_H} />
          {obstacles.map((o) =>
            o.kind === 'wall' ? (
              <line x1={o.from_m[0]} y1={o.from_m[1]} x2={o.to_m[0]} y2={o.to_m[1]} class="wall" stroke-width={Math.max(3, (o.thickness_m ?? 0.3) * pv.scale)} />
            ) : (
              <circle cx={o.x_m} cy={o.y_m} r={o.diameter_m / 2} class="pole" vector-effect="non-scaling-stroke" />
            ),
          )}
          {h.vehicles.map((vh, i) => (
            <path
              d={'M' + vh.x_m.map((x, j) => `${x.toFixed(3)},${vh.y_m[j].toFixed(3)}`).join('L')}
              class="trace"
              stroke={COLORS[i % COLORS.length]}
              vector-effect="non-scaling-stroke"
            />
          ))}
          {view.result.vehicles.map((v, i) =>
            v.rest ? (
              <g transform={poseTransform(v.rest.x_m, v.rest.y_m, v.rest.heading_deg)}>
                <VehicleShape outline={v.contour_final_m} color={COLORS[i % COLORS.length]} fill={false} dashed />
              </g>
            ) : null,
          )}
          {view.result.vehicles.map((v, i) => {
            const m = measured[i];
            return m ? (
              <g class="measured-rest" transform={poseTransform(m.x_m, m.y_m, m.heading_deg)}>
                <path d={pathOf(v.contour_final_m)} fill="none" stroke={COLORS[i % COLORS.length]} stroke-dasharray="1.5 3" stroke-width={1.4} vector-effect="non-scaling-stroke" />
              </g>
            ) : null;
          })}
          {contours.map((c, i) => {
            const vh = h.vehicles[i];
            const pose = { x_m: vh.x_m[step], y_m: vh.y_m[step], heading_deg: vh.heading_deg[step] };
            return (
              <g data-anim-vehicle={ids[i]} transform={poseTransform(pose.x_m, pose.y_m, pose.heading_deg)}>
                <VehicleShape outline={c} color={COLORS[i % COLORS.length]} />
              </g>
            );
          })}
        </g>
        {contours.map((_, i) => {
          const vh = h.vehicles[i];
          const p = vehicleToWorld([0, 0], { x_m: vh.x_m[step], y_m: vh.y_m[step], heading_deg: 0 });
          const s = [pv.ox + p[0] * pv.scale, pv.oy - p[1] * pv.scale];
          return (
            <text x={s[0] + 8} y={s[1] - 8} class="vlabel">
              {ids[i]} {fmt(vh.speed_kmh[step], 1, 'km/h')}
            </text>
          );
        })}
        <ScaleAndAxes view={pv} w={w} h={ANIM_H} />
      </svg>
      <p class="hint">
        The whole run, step by step, from the start through the impact to rest. Contours change only while the vehicles are in contact (and as they
        relax after it); between those steps each keeps its last shape. Thin lines: paths of the centres of gravity; dashed: computed rest positions
        (final contours); dotted: measured rest positions, where the scenario has them.
      </p>
    </div>
  );
}

function IntrusionView({ v, color }: { v: VehicleResult; color: string }) {
  const [coca, setCoca] = useState(true);
  const extent = [...v.contour_undeformed_m, ...v.contour_max_intrusion_m];
  const c = v.coca;
  return (
    <div class="contour-card" data-intrusion={v.id}>
      <h4>
        {v.id}: max crush {fmt(v.max_crush_m, 3, 'm')}, residual {fmt(v.residual_crush_m, 3, 'm')}
        {v.crush_face ? `, ${v.crush_face} face` : ''}
      </h4>
      <PlanView
        width={420}
        height={300}
        extent={extent}
        legend={
          <g class="legend" transform="translate(10 16)">
            <text class="lg-undeformed">— undeformed</text>
            <text y={16} class="lg-max">— max intrusion</text>
            <text y={32} style={{ fill: color }}>— final</text>
            {coca && c?.pole_m && <text y={48} class="lg-coca">○ COCA t = {c.t_s.toFixed(3)} s</text>}
          </g>
        }
      >
        <Contour pts={v.contour_undeformed_m} cls="c-undeformed" />
        <Contour pts={v.contour_max_intrusion_m} cls="c-max" />
        <Contour pts={v.contour_final_m} cls="c-final" color={color} />
        <path d="M-0.2,0 L0.2,0 M0,-0.2 L0,0.2" class="cg" stroke="#000" vector-effect="non-scaling-stroke" />
        {coca && c && c.pole_m && (
          <g class="coca">
            <path d={`M${c.pole_m[0] - 0.15},${c.pole_m[1] - 0.15} L${c.pole_m[0] + 0.15},${c.pole_m[1] + 0.15} M${c.pole_m[0] - 0.15},${c.pole_m[1] + 0.15} L${c.pole_m[0] + 0.15},${c.pole_m[1] - 0.15}`} vector-effect="non-scaling-stroke" />
            {c.radii_m.map((r) => (
              <circle cx={c.pole_m![0]} cy={c.pole_m![1]} r={r} vector-effect="non-scaling-stroke" />
            ))}
          </g>
        )}
      </PlanView>
      {c && (
        <p class="hint">
          <label class="inline">
            <input type="checkbox" checked={coca} onChange={(e) => setCoca(e.currentTarget.checked)} /> COCA
          </label>{' '}
          t = {c.t_s.toFixed(3)} s; CG acceleration ({fmt(c.accel_cg_g[0], 1)}, {fmt(c.accel_cg_g[1], 1)}) g;
          {c.pole_m ? ` pole at (${fmt(c.pole_m[0], 2)}, ${fmt(c.pole_m[1], 2)}) m; circles ${c.levels_g.map((l, i) => `${l} g: r ${fmt(c.radii_m[i], 2)} m`).join(', ')}` : ' pure translation: no pole, no circles'}
        </p>
      )}
      <p class="hint mono small">crush profile (m): {v.crush_profile_m.map((x) => x.toFixed(3)).join(', ')}</p>
    </div>
  );
}

function Plots({ result }: { result: SimResult }) {
  const h = result.history;
  const ids = result.vehicles.map((v) => v.id);
  const sets = useMemo(() => {
    if (!h) return null;
    const per = (k: 'speed_kmh' | 'yaw_rate_degs' | 'accel_g'): Series[] =>
      h.vehicles.map((vh, i) => ({ label: `${ids[i]}`, values: vh[k], color: COLORS[i % COLORS.length] }));
    const cps: Series[] = h.vehicles.flatMap((vh, i) =>
      (vh.control_points ?? []).map((c, j) => ({ label: `${ids[i]} ${c.name}`, values: c.delta_v_kmh, color: COLORS[i % COLORS.length], dash: j ? [6, 3] : undefined })),
    );
    return { speed: per('speed_kmh'), yaw: per('yaw_rate_degs'), acc: per('accel_g'), cps };
  }, [result]);
  if (!h || !sets) return <p class="hint">No time history in this run.</p>;
  return (
    <div class="plots">
      <TimePlot id="plot-speed" title="Speed" t={h.t_s} series={sets.speed} yLabel="km/h" />
      <TimePlot id="plot-yaw" title="Yaw rate" t={h.t_s} series={sets.yaw} yLabel="deg/s" />
      <TimePlot id="plot-accel" title="Acceleration of the CG" t={h.t_s} series={sets.acc} yLabel="g" />
      {sets.cps.length > 0 && <TimePlot id="plot-cp" title="Control points: Δv" t={h.t_s} series={sets.cps} yLabel="km/h" />}
    </div>
  );
}

