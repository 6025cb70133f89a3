import { useEffect, useMemo, useRef, useState } from 'preact/hooks';
import { cancelRun, checkScenario, libraryVehicle, runScenario, scenarioJson, toUiError } from './api';
import type { CaseDetail } from './bindings/CaseDetail';
import type { Obstacle } from './bindings/Obstacle';
import type { Progress } from './bindings/Progress';
import type { RunView } from './bindings/RunView';
import type { VehicleDef } from './bindings/VehicleDef';
import { NumField, Section, readOnly } from './common';
import { COLORS, Grid, ScaleAndAxes, VehicleShape, poseTransform, worldTransform } from './draw';
import { attempt, clearError, showError } from './errors';
import {
  bounds, fitView, pointInPolygon, rectangleOutline, rotateByDrag, screenToWorld, vehicleToWorld, wheelCentres,
  worldToScreen, worldToVehicle, zoomAt, type Pose, type Pt, type View,
} from './geometry';
import {
  SPECS, WHEELS, addCaseVehicle, addObstacle, inlineVehicleOf, libraryIdOf, patchVehicle, patchWheel, removeObstacle,
  removeVehicle, sceneFromCaseVehicles, sceneFromScenario, sceneProblems, scenarioText, type SceneState, type SceneVehicle,
} from './scene';
import { canRedo, canUndo, push, redo, undo, undoOf, type Undo } from './undo';
import { fmt, inputText, wrapDeg } from './units';

export interface Shape {
  outline: Pt[];
  wheels: Pt[];
}

/** A shape from the vehicle's own numbers: its contour if given, else a rectangle. */
export function shapeOfDef(v: VehicleDef): Shape {
  return { outline: v.contour_m && v.contour_m.length >= 3 ? v.contour_m : rectangleOutline(v), wheels: wheelCentres(v) };
}

const FALLBACK: Shape = { outline: rectangleOutline({ length_m: 4.4, width_m: 1.8, cg_to_front_axle_m: 1.1, front_overhang_m: 0.9 }), wheels: [] };
/** Arrow length per km/h, metres: 50 km/h is 5 m. */
const ARROW_M_PER_KMH = 0.1;

export function SceneTab({ detail, active, onRun }: { detail: CaseDetail; active: boolean; onRun: (v: RunView) => void }) {
  const caseNumber = detail.case.case_number;
  const [hist, setHist] = useState<Undo<SceneState> | null>(null);
  const [source, setSource] = useState('');
  const [libShapes, setLibShapes] = useState<Record<string, Shape>>({});
  const [problems, setProblems] = useState<string[] | null>(null);
  const [running, setRunning] = useState(false);
  const [progress, setProgress] = useState<Progress | null>(null);
  const [runNote, setRunNote] = useState('');
  const [selected, setSelected] = useState<string | null>(null);
  const asked = useRef(new Set<string>());

  // Build the scene once: from the newest scenario version, else from the case vehicles.
  useEffect(() => {
    (async () => {
      const versions = [...detail.scenarios].sort((a, b) => b.created_at.localeCompare(a.created_at) || b.version - a.version);
      const newest = versions[0];
      if (newest) {
        const text = await attempt(() => scenarioJson(caseNumber, newest.name, newest.version));
        if (text !== undefined) {
          try {
            setHist(undoOf(sceneFromScenario(text)));
            setSource(`scenario "${newest.name}", version ${newest.version}`);
            return;
          } catch (e) {
            showError(`The stored scenario "${newest.name}" v${newest.version} cannot be read: ${String(e)}`);
          }
        }
      }
      setHist(undoOf(sceneFromCaseVehicles(detail.vehicles)));
      setSource('new scene from the case vehicles');
    })();
  }, [caseNumber]);

  const scene = hist?.present ?? null;

  // Library drawings of the vehicles in the scene.
  useEffect(() => {
    if (!scene) return;
    for (const v of scene.vehicles) {
      const id = libraryIdOf(v);
      if (!id || asked.current.has(id)) continue;
      asked.current.add(id);
      libraryVehicle(id).then(
        (lv) => setLibShapes((m) => ({ ...m, [id]: { outline: lv.drawing.outline_m, wheels: lv.drawing.wheels_m } })),
        () => {},
      );
    }
  }, [scene?.vehicles.map((v) => libraryIdOf(v)).join('|')]);

  const shapeOf = (v: SceneVehicle): Shape => {
    const id = libraryIdOf(v);
    if (id && libShapes[id]) return libShapes[id];
    const inline = inlineVehicleOf(v);
    if (inline) return shapeOfDef(inline);
    const cv = detail.vehicles.find((c) => c.library_id === id || c.label === v.id);
    return cv ? shapeOfDef(cv.vehicle) : FALLBACK;
  };

  const edit = (f: (s: SceneState) => SceneState) => setHist((h) => (h ? push(h, f(h.present)) : h));

  useEffect(() => {
    if (!active) return;
    const onKey = (e: KeyboardEvent) => {
      const t = e.target as HTMLElement;
      if (t && (t.tagName === 'INPUT' || t.tagName === 'TEXTAREA' || t.tagName === 'SELECT')) return;
      if (!(e.ctrlKey || e.metaKey)) return;
      const k = e.key.toLowerCase();
      if (k === 'z' && !e.shiftKey) {
        e.preventDefault();
        setHist((h) => (h ? undo(h) : h));
      } else if (k === 'y' || (k === 'z' && e.shiftKey)) {
        e.preventDefault();
        setHist((h) => (h ? redo(h) : h));
      }
    };
    window.addEventListener('keydown', onKey);
    return () => window.removeEventListener('keydown', onKey);
  }, [active]);

  if (!hist || !scene) return <p class="hint">Loading the scene…</p>;

  const run = async () => {
    clearError();
    setRunNote('');
    const local = sceneProblems(scene);
    if (local.length) {
      setProblems(local);
      return;
    }
    const text = scenarioText(scene);
    const found = await attempt(() => checkScenario(text));
    if (found === undefined) return;
    setProblems(found);
    if (found.length) return;
    setRunning(true);
    setProgress(null);
    try {
      const view = await runScenario(caseNumber, text, setProgress);
      setRunNote(`Run recorded: ${view.run.uuid.slice(0, 8)}…, ${fmt(view.run.duration_ms / 1000, 2, 's')}.`);
      onRun(view);
    } catch (e) {
      const u = toUiError(e);
      if (u.kind === 'cancelled') setRunNote(u.messages.join(' '));
      else showError(u);
    } finally {
      setRunning(false);
    }
  };

  const missing = detail.vehicles.filter((cv) => !scene.vehicles.some((v) => v.id === cv.label));
  const frac = progress ? Math.min(1, progress.t_s / Math.max(progress.max_time_s, 1e-9)) : 0;

  return (
    <div class="scene-layout">
      <div class="scene-main">
        <div class="toolbar">
          <button id="undo" disabled={!canUndo(hist)} onClick={() => setHist(undo(hist))} title="Undo (Ctrl+Z)">
            Undo
          </button>
          <button id="redo" disabled={!canRedo(hist)} onClick={() => setHist(redo(hist))} title="Redo (Ctrl+Y)">
            Redo
          </button>
          <span class="hint">
            Scene “{scene.name}” · {source}
          </span>
          <span class="spacer" />
          <button id="run-button" class="primary" disabled={running || readOnly(detail).locked} title={readOnly(detail).why} onClick={run}>
            Run (RODM)
          </button>
          <progress id="run-progress" max={1} value={frac} title={progress ? `t = ${progress.t_s.toFixed(3)} s` : ''} />
          <span class="mono small run-t">{progress ? `${progress.step_check ? 'time-step check: ' : ''}t = ${progress.t_s.toFixed(3)} / ${progress.max_time_s} s${progress.in_contact ? ' · contact' : ''}` : running ? 'starting…' : ''}</span>
          <button id="cancel-run" disabled={!running} onClick={() => cancelRun().catch(showError)}>
            Cancel
          </button>
        </div>
        {runNote && <p class="hint">{runNote}</p>}
        <div id="scene-errors" class={problems && problems.length ? 'problems' : 'problems empty'}>
          {problems && problems.length > 0 && (
            <>
              <strong>The scenario cannot run yet:</strong>
              <ul>
                {problems.map((p) => (
                  <li>{p}</li>
                ))}
              </ul>
            </>
          )}
          {problems && problems.length === 0 && <span class="ok">Scenario checked: no problems.</span>}
        </div>
        <SceneCanvas
          scene={scene}
          shapeOf={shapeOf}
          selected={selected}
          onSelect={setSelected}
          onPose={(id, p) => edit((s) => patchVehicle(s, id, p))}
        />
        <p class="hint">
          Drag a vehicle to move it; drag its round handle, or shift+drag, or turn the mouse wheel over it to rotate (shift: 5° a notch). Drag the
          background to pan, wheel to zoom. Arrows: velocity, 1 m per 10 km/h. Dashed: measured rest position.
        </p>
        <details class="panel">
          <summary>Scenario JSON (as it will be run)</summary>
          <pre class="json">{scenarioText(scene)}</pre>
        </details>
      </div>
      <div class="scene-side">
        {scene.vehicles.map((v, i) => (
          <VehiclePanel key={v.id} v={v} color={COLORS[i % COLORS.length]} selected={selected === v.id} onSelect={() => setSelected(v.id)} edit={edit} />
        ))}
        {missing.length > 0 && (
          <Section title="Case vehicles not in the scene">
            {missing.map((cv) => (
              <button id={`add-to-scene-${cv.label}`} onClick={() => edit((s) => addCaseVehicle(s, cv))}>Add {cv.label}</button>
            ))}
          </Section>
        )}
        <Section title="Environment and solver">
          <div class="fields">
            <NumField id="road-friction" spec={SPECS.road_friction} value={scene.road_friction} onCommit={(x) => edit((s) => ({ ...s, road_friction: x ?? s.road_friction }))} label="Road friction μ" />
            <NumField id="vehicle-friction" spec={SPECS.vehicle_friction} value={scene.vehicle_friction} placeholder="default" onCommit={(x) => edit((s) => ({ ...s, vehicle_friction: x }))} label="Vehicle–vehicle μ" />
            <NumField id="time-step-ms" spec={SPECS.time_step_ms} value={scene.time_step_ms} placeholder="default" onCommit={(x) => edit((s) => ({ ...s, time_step_ms: x }))} />
            <NumField id="max-time-s" spec={SPECS.max_time_s} value={scene.max_time_s} placeholder="default" onCommit={(x) => edit((s) => ({ ...s, max_time_s: x }))} />
            <NumField id="nodes-per-vehicle" spec={SPECS.nodes_per_vehicle} value={scene.nodes_per_vehicle} placeholder="default" onCommit={(x) => edit((s) => ({ ...s, nodes_per_vehicle: x }))} />
            <label>
              <input type="checkbox" id="step-check" checked={scene.step_check} onChange={(e) => { const on = e.currentTarget.checked; edit((s) => ({ ...s, step_check: on })); }} />{' '}
              Check at half the time step
            </label>
          </div>
          <p class="hint">Empty fields take the engine defaults (listed with each result). The check runs the scene a second time at half the time step and reports how far delta-V and the rest positions move.</p>
        </Section>
        <ObstaclesPanel obstacles={scene.obstacles} edit={edit} />
      </div>
    </div>
  );
}

function VehiclePanel({ v, color, selected, onSelect, edit }: {
  v: SceneVehicle;
  color: string;
  selected: boolean;
  onSelect: () => void;
  edit: (f: (s: SceneState) => SceneState) => void;
}) {
  const set = (patch: Parameters<typeof patchVehicle>[2]) => edit((s) => patchVehicle(s, v.id, patch));
  const num = (k: 'x_m' | 'y_m' | 'heading_deg' | 'speed_kmh') => (x: number | null) => x !== null && set({ [k]: x });
  const rest = v.rest;
  const setRest = (k: keyof Pose) => (x: number | null) => {
    if (x === null) set({ rest: null });
    else set({ rest: { ...(rest ?? { x_m: v.x_m, y_m: v.y_m, heading_deg: v.heading_deg }), [k]: x } });
  };
  const lib = libraryIdOf(v);
  return (
    <div class={selected ? 'panel vehicle-panel selected' : 'panel vehicle-panel'} data-vehicle-panel={v.id} onFocusIn={onSelect}>
      <header class="panel-head">
        <h3>
          <span class="swatch" style={{ background: color }} /> {v.id}
        </h3>
        <span class="hint mono">{lib ?? `inline: ${inlineVehicleOf(v)?.id ?? '?'}`}</span>
        <button class="link small" title="Remove from the scene" onClick={() => edit((s) => removeVehicle(s, v.id))}>
          remove
        </button>
      </header>
      <div class="fields">
        <NumField name="x_m" spec={SPECS.x_m} value={v.x_m} onCommit={num('x_m')} />
        <NumField name="y_m" spec={SPECS.y_m} value={v.y_m} onCommit={num('y_m')} />
        <NumField name="heading_deg" spec={SPECS.heading_deg} value={v.heading_deg} onCommit={num('heading_deg')} />
        <NumField name="speed_kmh" spec={SPECS.speed_kmh} value={v.speed_kmh} onCommit={num('speed_kmh')} />
        <NumField name="direction_deg" spec={SPECS.direction_deg} value={v.direction_deg} placeholder="= heading" onCommit={(x) => set({ direction_deg: x })} />
        <NumField name="yaw_rate_degs" spec={SPECS.yaw_rate_degs} value={v.yaw_rate_degs} placeholder="0" onCommit={(x) => set({ yaw_rate_degs: x })} />
      </div>
      <table class="wheels">
        <thead>
          <tr>
            <th>Wheel</th>
            <th>Braking (0–1)</th>
            <th>Locked</th>
            <th>Locked after impact</th>
          </tr>
        </thead>
        <tbody>
          {WHEELS.map((w) => (
            <tr>
              <td>{w.replace('_', ' ')}</td>
              <td>
                <NumField name={`brake_${w}`} label="" spec={SPECS.brake} value={v.wheels[w].brake} placeholder="free" onCommit={(x) => edit((s) => patchWheel(s, v.id, w, { brake: x }))} />
              </td>
              <td>
                <input type="checkbox" name={`locked_${w}`} checked={v.wheels[w].locked} onChange={(e) => edit((s) => patchWheel(s, v.id, w, { locked: e.currentTarget.checked }))} />
              </td>
              <td>
                <input type="checkbox" name={`locked_after_impact_${w}`} checked={v.wheels[w].locked_after_impact} onChange={(e) => edit((s) => patchWheel(s, v.id, w, { locked_after_impact: e.currentTarget.checked }))} />
              </td>
            </tr>
          ))}
        </tbody>
      </table>
      <div class="fields">
        <NumField name="rest_x_m" spec={SPECS.rest_x_m} value={rest?.x_m ?? null} placeholder="not measured" onCommit={setRest('x_m')} />
        <NumField name="rest_y_m" spec={SPECS.rest_y_m} value={rest?.y_m ?? null} placeholder="not measured" onCommit={setRest('y_m')} />
        <NumField name="rest_heading_deg" spec={SPECS.rest_heading_deg} value={rest?.heading_deg ?? null} placeholder="not measured" onCommit={setRest('heading_deg')} />
        <NumField name="coca_t_s" spec={SPECS.coca_t_s} value={v.coca_t_s} placeholder="peak accel." onCommit={(x) => set({ coca_t_s: x })} />
      </div>
      {(v.raw.control_points || v.raw.coca || v.raw.overrides) && (
        <p class="hint">Kept as loaded: {['overrides', 'control_points', 'coca'].filter((k) => k in v.raw).join(', ')}.</p>
      )}
    </div>
  );
}

function ObstaclesPanel({ obstacles, edit }: { obstacles: Obstacle[]; edit: (f: (s: SceneState) => SceneState) => void }) {
  const [wall, setWall] = useState<(number | null)[]>([5, -3, 5, 3]);
  const [pole, setPole] = useState<(number | null)[]>([4, 0, 0.3]);
  const ready = (a: (number | null)[]) => a.every((x) => x !== null);
  return (
    <Section title="Obstacles">
      <table class="grid small">
        <tbody>
          {obstacles.map((o, i) => (
            <tr data-obstacle={i}>
              <td>{o.kind}</td>
              <td class="mono">
                {o.kind === 'wall'
                  ? `(${inputText(o.from_m[0])}, ${inputText(o.from_m[1])}) → (${inputText(o.to_m[0])}, ${inputText(o.to_m[1])}) m`
                  : `(${inputText(o.x_m)}, ${inputText(o.y_m)}) m, Ø ${inputText(o.diameter_m)} m`}
              </td>
              <td>
                <button class="link small" onClick={() => edit((s) => removeObstacle(s, i))}>
                  remove
                </button>
              </td>
            </tr>
          ))}
        </tbody>
      </table>
      <div class="fields">
        {['From x', 'From y', 'To x', 'To y'].map((l, i) => (
          <NumField name={`wall_${i}`} label={l} spec={SPECS.wall_coord} value={wall[i]} onCommit={(x) => setWall(wall.map((w, k) => (k === i ? x : w)))} />
        ))}
        <button
          id="add-wall"
          disabled={!ready(wall)}
          onClick={() => {
            const [a, b, c, d] = wall as number[];
            if (Math.hypot(c - a, d - b) < 0.01) return showError('A wall needs two distinct end points.');
            edit((s) => addObstacle(s, { kind: 'wall', from_m: [a, b], to_m: [c, d] }));
          }}
        >
          Add wall
        </button>
      </div>
      <div class="fields">
        <NumField name="pole_x" label="Pole x" spec={SPECS.pole_coord} value={pole[0]} onCommit={(x) => setPole([x, pole[1], pole[2]])} />
        <NumField name="pole_y" label="Pole y" spec={SPECS.pole_coord} value={pole[1]} onCommit={(x) => setPole([pole[0], x, pole[2]])} />
        <NumField name="pole_d" label="Diameter" spec={SPECS.pole_diameter} value={pole[2]} onCommit={(x) => setPole([pole[0], pole[1], x])} />
        <button
          id="add-pole"
          disabled={!ready(pole)}
          onClick={() => {
            const [x, y, d] = pole as number[];
            edit((s) => addObstacle(s, { kind: 'pole', x_m: x, y_m: y, diameter_m: d }));
          }}
        >
          Add pole
        </button>
      </div>
    </Section>
  );
}

// ---------------------------------------------------------------------------------------------
// The plan view. Drags move the DOM directly at animation-frame rate and commit one edit on release.

type Drag =
  | { kind: 'move' | 'rotate'; id: string; start: Pose; from: Pt; pose: Pose }
  | { kind: 'pan'; from: Pt; view: View };

const HEIGHT = 560;

function frontOf(outline: Pt[]): number {
  return outline.reduce((m, p) => Math.max(m, p[0]), -Infinity);
}

function SceneCanvas({ scene, shapeOf, selected, onSelect, onPose }: {
  scene: SceneState;
  shapeOf: (v: SceneVehicle) => Shape;
  selected: string | null;
  onSelect: (id: string | null) => void;
  onPose: (id: string, p: Pose) => void;
}) {
  const wrap = useRef<HTMLDivElement>(null);
  const svg = useRef<SVGSVGElement>(null);
  const [width, setWidth] = useState(900);
  const [view, setView] = useState<View | null>(null);
  const drag = useRef<Drag | null>(null);
  const pending = useRef<Pt | null>(null);
  const raf = useRef(0);
  const wheelAcc = useRef<{ id: string; pose: Pose; timer: number } | null>(null);
  const shapes = useMemo(() => new Map(scene.vehicles.map((v) => [v.id, shapeOf(v)])), [scene, shapeOf]);

  useEffect(() => {
    const measure = () => wrap.current && setWidth(Math.max(400, wrap.current.clientWidth));
    measure();
    const ro = new ResizeObserver(measure);
    if (wrap.current) ro.observe(wrap.current);
    return () => ro.disconnect();
  }, []);

  const fit = () => {
    const pts: Pt[] = [];
    for (const v of scene.vehicles) {
      const sh = shapes.get(v.id)!;
      for (const p of sh.outline) pts.push(vehicleToWorld(p, v));
      if (v.rest) for (const p of sh.outline) pts.push(vehicleToWorld(p, v.rest));
    }
    for (const o of scene.obstacles) {
      if (o.kind === 'wall') pts.push(o.from_m, o.to_m);
      else pts.push([o.x_m, o.y_m]);
    }
    if (pts.length === 0) pts.push([-10, -10], [10, 10]);
    const b = bounds(pts);
    const cx = (b.minX + b.maxX) / 2;
    const cy = (b.minY + b.maxY) / 2;
    const half = Math.max(b.maxX - b.minX, b.maxY - b.minY, 16) / 2 + 3;
    setView(fitView({ minX: cx - half, maxX: cx + half, minY: cy - half, maxY: cy + half }, width, HEIGHT, 20));
  };
  useEffect(() => {
    if (!view && width) fit();
  }, [width]);

  const local = (e: { clientX: number; clientY: number }): Pt => {
    const r = svg.current!.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  };

  // Moves a vehicle's drawing without a render.
  const place = (id: string, p: Pose, v: SceneVehicle) => {
    const root = svg.current;
    if (!root || !view) return;
    const body = root.querySelector<SVGGElement>(`[data-body="${CSS.escape(id)}"]`);
    body?.setAttribute('transform', poseTransform(p.x_m, p.y_m, p.heading_deg));
    const arrow = root.querySelector<SVGGElement>(`[data-arrow="${CSS.escape(id)}"]`);
    arrow?.setAttribute('transform', poseTransform(p.x_m, p.y_m, v.direction_deg ?? p.heading_deg));
    const label = root.querySelector<SVGTextElement>(`[data-label="${CSS.escape(id)}"]`);
    const s = worldToScreen([p.x_m, p.y_m], view);
    label?.setAttribute('x', String(s[0] + 10));
    label?.setAttribute('y', String(s[1] - 10));
    const readout = root.querySelector<SVGTextElement>('[data-readout]');
    if (readout) readout.textContent = `${id}: x ${p.x_m.toFixed(2)} m, y ${p.y_m.toFixed(2)} m, heading ${p.heading_deg.toFixed(1)}°`;
  };

  const frame = () => {
    raf.current = 0;
    const d = drag.current;
    const at = pending.current;
    if (!d || !at || !view) return;
    if (d.kind === 'pan') {
      setView({ ...d.view, ox: d.view.ox + at[0] - d.from[0], oy: d.view.oy + at[1] - d.from[1] });
      return;
    }
    const w = screenToWorld(at, view);
    const f = screenToWorld(d.from, view);
    const v = scene.vehicles.find((x) => x.id === d.id)!;
    d.pose =
      d.kind === 'move'
        ? { ...d.start, x_m: round(d.start.x_m + w[0] - f[0], 3), y_m: round(d.start.y_m + w[1] - f[1], 3) }
        : { ...d.start, heading_deg: round(rotateByDrag(d.start.heading_deg, [d.start.x_m, d.start.y_m], f, w), 1) };
    place(d.id, d.pose, v);
  };

  const pick = (s: Pt): { id: string; handle: boolean } | null => {
    if (!view) return null;
    const w = screenToWorld(s, view);
    for (let i = scene.vehicles.length - 1; i >= 0; i--) {
      const v = scene.vehicles[i];
      const h = worldToScreen(vehicleToWorld([frontOf(shapes.get(v.id)!.outline) + 0.8, 0], v), view);
      if (Math.hypot(h[0] - s[0], h[1] - s[1]) <= 9) return { id: v.id, handle: true };
    }
    for (let i = scene.vehicles.length - 1; i >= 0; i--) {
      const v = scene.vehicles[i];
      if (pointInPolygon(worldToVehicle(w, v), shapes.get(v.id)!.outline)) return { id: v.id, handle: false };
    }
    return null;
  };

  const down = (e: PointerEvent) => {
    if (e.button !== 0 || !view) return;
    const s = local(e);
    const hit = pick(s);
    (e.currentTarget as Element).setPointerCapture?.(e.pointerId);
    if (hit) {
      const v = scene.vehicles.find((x) => x.id === hit.id)!;
      const start = { x_m: v.x_m, y_m: v.y_m, heading_deg: v.heading_deg };
      drag.current = { kind: hit.handle || e.shiftKey ? 'rotate' : 'move', id: v.id, start, from: s, pose: start };
      onSelect(v.id);
    } else {
      drag.current = { kind: 'pan', from: s, view };
    }
    e.preventDefault();
  };
  const move = (e: PointerEvent) => {
    if (!drag.current) return;
    pending.current = local(e);
    if (!raf.current) raf.current = requestAnimationFrame(frame);
  };
  const up = () => {
    if (raf.current) {
      cancelAnimationFrame(raf.current);
      frame();
    }
    const d = drag.current;
    drag.current = null;
    pending.current = null;
    if (d && d.kind !== 'pan') {
      const p = d.pose;
      if (p.x_m !== d.start.x_m || p.y_m !== d.start.y_m || p.heading_deg !== d.start.heading_deg) onPose(d.id, p);
    }
  };

  // The wheel: zoom the view, or rotate the vehicle under the cursor (one edit per gesture).
  useEffect(() => {
    const el = svg.current;
    if (!el) return;
    const onWheel = (e: WheelEvent) => {
      if (!view) return;
      e.preventDefault();
      const s = local(e);
      const hit = pick(s);
      if (hit && !hit.handle) {
        const v = scene.vehicles.find((x) => x.id === hit.id)!;
        const acc = wheelAcc.current?.id === v.id ? wheelAcc.current : null;
        const base = acc?.pose ?? { x_m: v.x_m, y_m: v.y_m, heading_deg: v.heading_deg };
        const step = (e.shiftKey ? 5 : 1) * (e.deltaY < 0 ? 1 : -1);
        const pose = { ...base, heading_deg: round(wrapDeg(base.heading_deg + step), 1) };
        if (acc) clearTimeout(acc.timer);
        place(v.id, pose, v);
        const timer = window.setTimeout(() => {
          wheelAcc.current = null;
          onPose(v.id, pose);
        }, 350);
        wheelAcc.current = { id: v.id, pose, timer };
      } else {
        setView(zoomAt(view, s, e.deltaY < 0 ? 1.15 : 1 / 1.15));
      }
    };
    el.addEventListener('wheel', onWheel, { passive: false });
    return () => el.removeEventListener('wheel', onWheel);
  });

  return (
    <div class="scene-canvas" ref={wrap}>
      <div class="canvas-tools">
        <button class="small" onClick={fit}>
          Fit
        </button>
        <button class="small" onClick={() => view && setView(zoomAt(view, [width / 2, HEIGHT / 2], 1.25))}>
          +
        </button>
        <button class="small" onClick={() => view && setView(zoomAt(view, [width / 2, HEIGHT / 2], 0.8))}>
          −
        </button>
      </div>
      <svg
        id="scene-svg"
        ref={svg}
        width={width}
        height={HEIGHT}
        viewBox={`0 0 ${width} ${HEIGHT}`}
        onPointerDown={down}
        onPointerMove={move}
        onPointerUp={up}
        onPointerCancel={up}
      >
        {view && (
          <>
            <g transform={worldTransform(view)}>
              <Grid view={view} w={width} h={HEIGHT} />
              {scene.obstacles.map((o) =>
                o.kind === 'wall' ? (
                  <line x1={o.from_m[0]} y1={o.from_m[1]} x2={o.to_m[0]} y2={o.to_m[1]} class="wall" stroke-width={Math.max(3, (o.thickness_m ?? 0.3) * view.scale)} />
                ) : (
                  <circle cx={o.x_m} cy={o.y_m} r={o.diameter_m / 2} class="pole" vector-effect="non-scaling-stroke" />
                ),
              )}
              {scene.vehicles.map((v, i) => {
                const sh = shapes.get(v.id)!;
                return v.rest ? (
                  <g transform={poseTransform(v.rest.x_m, v.rest.y_m, v.rest.heading_deg)} class="rest" data-rest={v.id}>
                    <VehicleShape outline={sh.outline} color={COLORS[i % COLORS.length]} fill={false} dashed />
                  </g>
                ) : null;
              })}
              {scene.vehicles.map((v, i) => {
                const sh = shapes.get(v.id)!;
                const color = COLORS[i % COLORS.length];
                const front = frontOf(sh.outline);
                const len = v.speed_kmh * ARROW_M_PER_KMH;
                return (
                  <g data-vehicle={v.id} class={selected === v.id ? 'sv selected' : 'sv'}>
                    <g data-body={v.id} transform={poseTransform(v.x_m, v.y_m, v.heading_deg)}>
                      <VehicleShape outline={sh.outline} wheels={sh.wheels} color={color} />
                      <line x1={front} y1={0} x2={front + 0.8} y2={0} class="handle-line" vector-effect="non-scaling-stroke" />
                      <circle cx={front + 0.8} cy={0} r={7 / view.scale} class="handle" fill={color} />
                    </g>
                    <g data-arrow={v.id} transform={poseTransform(v.x_m, v.y_m, v.direction_deg ?? v.heading_deg)}>
                      {len > 0 && (
                        <path
                          d={`M0,0 L${len},0 M${len - 0.5},0.3 L${len},0 L${len - 0.5},-0.3`}
                          class="velocity"
                          stroke={color}
                          vector-effect="non-scaling-stroke"
                        />
                      )}
                    </g>
                  </g>
                );
              })}
            </g>
            {scene.vehicles.map((v) => {
              const s = worldToScreen([v.x_m, v.y_m], view);
              return (
                <text data-label={v.id} x={s[0] + 10} y={s[1] - 10} class="vlabel">
                  {v.id} · {fmt(v.speed_kmh, 0, 'km/h')}
                </text>
              );
            })}
            <ScaleAndAxes view={view} w={width} h={HEIGHT} />
            <text data-readout x={12} y={20} class="readout" />
          </>
        )}
      </svg>
    </div>
  );
}

const round = (x: number, d: number) => Math.round(x * 10 ** d) / 10 ** d;
