// The scene editor's state and its mapping to and from `recontour-scenario/1` JSON.
//
// Every object read from a scenario keeps its original JSON (`raw`); writing back starts from
// that object and overwrites only the keys the editor owns, so keys it does not know
// (control_points, coca, measured.crush_m, overrides, gravity_mps2, solver tolerances, keys of a
// later format minor version, ...) come back unchanged and in their original order.

import type { CaseVehicle } from './bindings/CaseVehicle';
import type { Obstacle } from './bindings/Obstacle';
import type { VehicleDef } from './bindings/VehicleDef';
import type { WheelId } from './bindings/WheelId';
import type { Pose } from './geometry';
import { parseNumber, type NumberSpec } from './units';

export const SCENARIO_FORMAT = 'recontour-scenario/1';
export const DEFAULT_SCENE_NAME = 'scene';
export const DEFAULT_ROAD_FRICTION = 0.8;
export const WHEELS: WheelId[] = ['front_left', 'front_right', 'rear_left', 'rear_right'];

type Json = Record<string, unknown>;

export interface SceneWheel {
  /** Braking fraction of the friction limit; `null` = not given (rolls freely). */
  brake: number | null;
  locked: boolean;
  locked_after_impact: boolean;
}

export interface SceneVehicle {
  id: string;
  x_m: number;
  y_m: number;
  heading_deg: number;
  speed_kmh: number;
  /** `null` = not given (the engine takes the heading). */
  direction_deg: number | null;
  /** `null` = not given (0). */
  yaw_rate_degs: number | null;
  wheels: Record<WheelId, SceneWheel>;
  /** Measured rest position, if any. */
  rest: Pose | null;
  /** When to draw the circles of constant acceleration; `null` = the engine's default (peak). */
  coca_t_s: number | null;
  /** The scenario vehicle as loaded (holds `library` or `vehicle`, overrides, ...). */
  raw: Json;
}

export interface SceneState {
  name: string;
  road_friction: number;
  vehicle_friction: number | null;
  time_step_ms: number | null;
  max_time_s: number | null;
  nodes_per_vehicle: number | null;
  /** Run again at half the time step and report how far the results move (`solver.step_check`). */
  step_check: boolean;
  vehicles: SceneVehicle[];
  obstacles: Obstacle[];
  raw: Json;
}

/** The field specs the inputs and `sceneProblems` check against. */
export const SPECS = {
  x_m: { label: 'X', min: -10000, max: 10000, unit: 'm' },
  y_m: { label: 'Y', min: -10000, max: 10000, unit: 'm' },
  heading_deg: { label: 'Heading', min: -360, max: 360, unit: 'deg' },
  speed_kmh: { label: 'Speed', min: 0, max: 300, unit: 'km/h' },
  direction_deg: { label: 'Direction', min: -360, max: 360, unit: 'deg', optional: true },
  yaw_rate_degs: { label: 'Yaw rate', min: -2000, max: 2000, unit: 'deg/s', optional: true },
  brake: { label: 'Braking fraction', min: 0, max: 1, optional: true },
  rest_x_m: { label: 'Rest X', min: -10000, max: 10000, unit: 'm', optional: true },
  rest_y_m: { label: 'Rest Y', min: -10000, max: 10000, unit: 'm', optional: true },
  rest_heading_deg: { label: 'Rest heading', min: -360, max: 360, unit: 'deg', optional: true },
  coca_t_s: { label: 'COCA instant', min: 0, max: 120, unit: 's', optional: true },
  road_friction: { label: 'Road friction', min: 0, max: 3 },
  vehicle_friction: { label: 'Vehicle friction', min: 0, max: 3, optional: true },
  time_step_ms: { label: 'Time step', min: 0.01, max: 50, unit: 'ms', optional: true },
  max_time_s: { label: 'Max time', min: 0.001, max: 600, unit: 's', optional: true },
  nodes_per_vehicle: { label: 'Nodes per vehicle', min: 8, max: 2000, integer: true, optional: true },
  wall_coord: { label: 'Wall end', min: -10000, max: 10000, unit: 'm' },
  pole_coord: { label: 'Pole position', min: -10000, max: 10000, unit: 'm' },
  pole_diameter: { label: 'Pole diameter', min: 0.01, max: 20, unit: 'm' },
} satisfies Record<string, NumberSpec>;

const obj = (x: unknown): Json => (x && typeof x === 'object' && !Array.isArray(x) ? (x as Json) : {});
const num = (x: unknown, d: number): number => (typeof x === 'number' && Number.isFinite(x) ? x : d);
const optNum = (x: unknown): number | null => (typeof x === 'number' && Number.isFinite(x) ? x : null);

function freeWheels(): Record<WheelId, SceneWheel> {
  const w = {} as Record<WheelId, SceneWheel>;
  for (const id of WHEELS) w[id] = { brake: null, locked: false, locked_after_impact: false };
  return w;
}

function vehicleFromJson(rawV: unknown, i: number): SceneVehicle {
  const raw = obj(rawV);
  const pos = obj(raw.position);
  const vel = obj(raw.velocity);
  const wheels = freeWheels();
  if (Array.isArray(raw.wheels)) {
    for (const e of raw.wheels) {
      const w = obj(e);
      const id = w.wheel as WheelId;
      if (!WHEELS.includes(id)) continue;
      wheels[id] = { brake: optNum(w.brake), locked: w.locked === true, locked_after_impact: w.locked_after_impact === true };
    }
  }
  const rest = obj(obj(raw.measured).rest);
  return {
    id: typeof raw.id === 'string' ? raw.id : `V${i + 1}`,
    x_m: num(pos.x_m, 0),
    y_m: num(pos.y_m, 0),
    heading_deg: num(pos.heading_deg, 0),
    speed_kmh: num(vel.speed_kmh, 0),
    direction_deg: optNum(vel.direction_deg),
    yaw_rate_degs: optNum(vel.yaw_rate_degs),
    wheels,
    rest: 'x_m' in rest ? { x_m: num(rest.x_m, 0), y_m: num(rest.y_m, 0), heading_deg: num(rest.heading_deg, 0) } : null,
    coca_t_s: optNum(obj(raw.coca).t_s),
    raw,
  };
}

/** The scene of a scenario (JSON text or parsed). Throws on text that is not a JSON object. */
export function sceneFromScenario(scenario: string | Json): SceneState {
  const raw = typeof scenario === 'string' ? (JSON.parse(scenario) as unknown) : scenario;
  if (!raw || typeof raw !== 'object' || Array.isArray(raw)) throw new Error('the scenario is not a JSON object');
  const r = raw as Json;
  const env = obj(r.environment);
  const sol = obj(r.solver);
  return {
    name: typeof r.name === 'string' && r.name !== '' ? r.name : DEFAULT_SCENE_NAME,
    road_friction: num(env.road_friction, DEFAULT_ROAD_FRICTION),
    vehicle_friction: optNum(env.vehicle_friction),
    time_step_ms: optNum(sol.time_step_ms),
    max_time_s: optNum(sol.max_time_s),
    nodes_per_vehicle: optNum(sol.nodes_per_vehicle),
    step_check: sol.step_check === true,
    vehicles: Array.isArray(r.vehicles) ? r.vehicles.map(vehicleFromJson) : [],
    obstacles: Array.isArray(r.obstacles) ? (r.obstacles as Obstacle[]) : [],
    raw: r,
  };
}

/** The scenario vehicle for a case vehicle: by library id (with the case's overrides), or the
 * stored snapshot inline when it has no library id. */
export function scenarioVehicleOf(cv: CaseVehicle): Json {
  if (cv.library_id) {
    const v: Json = { id: cv.label, library: cv.library_id };
    if (cv.overrides) v.overrides = cv.overrides;
    return v;
  }
  return { id: cv.label, vehicle: cv.vehicle };
}

/** Where the i-th vehicle of a new scene stands: in a row along x, 8 m apart, at rest. */
export function defaultPose(i: number): Pose {
  return { x_m: i * 8, y_m: 0, heading_deg: 0 };
}

export function sceneVehicleOf(cv: CaseVehicle, i: number): SceneVehicle {
  const p = defaultPose(i);
  return {
    id: cv.label,
    ...p,
    speed_kmh: 0,
    direction_deg: null,
    yaw_rate_degs: null,
    wheels: freeWheels(),
    rest: null,
    coca_t_s: null,
    raw: scenarioVehicleOf(cv),
  };
}

/** A new scene with the case's vehicles. */
export function sceneFromCaseVehicles(vehicles: CaseVehicle[], name = DEFAULT_SCENE_NAME): SceneState {
  return {
    name,
    road_friction: DEFAULT_ROAD_FRICTION,
    vehicle_friction: null,
    time_step_ms: null,
    max_time_s: null,
    nodes_per_vehicle: null,
    step_check: false,
    vehicles: vehicles.map(sceneVehicleOf),
    obstacles: [],
    raw: { format: SCENARIO_FORMAT, name, environment: { road_friction: DEFAULT_ROAD_FRICTION } },
  };
}

function setOpt(o: Json, key: string, v: number | null) {
  if (v === null) delete o[key];
  else o[key] = v;
}

function wheelsJson(v: SceneVehicle): unknown[] | undefined {
  const rawList = Array.isArray(v.raw.wheels) ? (v.raw.wheels as unknown[]) : null;
  const out: unknown[] = [];
  const seen = new Set<string>();
  const apply = (e: Json, w: SceneWheel) => {
    setOpt(e, 'brake', w.brake);
    for (const k of ['locked', 'locked_after_impact'] as const) {
      if (w[k] || k in e) e[k] = w[k];
    }
    return e;
  };
  for (const entry of rawList ?? []) {
    const e = { ...obj(entry) };
    const id = e.wheel as WheelId;
    if (!WHEELS.includes(id) || seen.has(id)) {
      out.push(entry);
      continue;
    }
    seen.add(id);
    apply(e, v.wheels[id]);
    if (Object.keys(e).length > 1) out.push(e);
  }
  for (const id of WHEELS) {
    if (seen.has(id)) continue;
    const w = v.wheels[id];
    if (w.brake !== null || w.locked || w.locked_after_impact) out.push(apply({ wheel: id }, w));
  }
  return out.length > 0 || rawList ? out : undefined;
}

function vehicleJson(v: SceneVehicle): Json {
  const out: Json = { ...v.raw, id: v.id };
  out.position = { ...obj(v.raw.position), x_m: v.x_m, y_m: v.y_m, heading_deg: v.heading_deg };
  const vel: Json = { ...obj(v.raw.velocity), speed_kmh: v.speed_kmh };
  setOpt(vel, 'direction_deg', v.direction_deg);
  setOpt(vel, 'yaw_rate_degs', v.yaw_rate_degs);
  out.velocity = vel;
  const wheels = wheelsJson(v);
  if (wheels) out.wheels = wheels;
  else delete out.wheels;
  const m: Json = { ...obj(v.raw.measured) };
  if (v.rest) m.rest = { ...obj(m.rest), x_m: v.rest.x_m, y_m: v.rest.y_m, heading_deg: v.rest.heading_deg };
  else delete m.rest;
  if (Object.keys(m).length > 0 || 'measured' in v.raw) out.measured = m;
  else delete out.measured;
  const coca: Json = { ...obj(v.raw.coca) };
  setOpt(coca, 't_s', v.coca_t_s);
  if (Object.keys(coca).length > 0) out.coca = coca;
  else delete out.coca;
  return out;
}

/** The scenario JSON object of a scene. */
export function scenarioOf(s: SceneState): Json {
  const out: Json = { ...s.raw, format: s.raw.format ?? SCENARIO_FORMAT, name: s.name };
  const env: Json = { ...obj(s.raw.environment), road_friction: s.road_friction };
  setOpt(env, 'vehicle_friction', s.vehicle_friction);
  out.environment = env;
  const sol: Json = { ...obj(s.raw.solver) };
  setOpt(sol, 'time_step_ms', s.time_step_ms);
  setOpt(sol, 'max_time_s', s.max_time_s);
  setOpt(sol, 'nodes_per_vehicle', s.nodes_per_vehicle);
  // Written only when on, so that a scenario without the key loads and saves unchanged.
  if (s.step_check) sol.step_check = true;
  else delete sol.step_check;
  if (Object.keys(sol).length > 0 || 'solver' in s.raw) out.solver = sol;
  else delete out.solver;
  out.vehicles = s.vehicles.map(vehicleJson);
  if (s.obstacles.length > 0 || 'obstacles' in s.raw) out.obstacles = s.obstacles;
  else delete out.obstacles;
  return out;
}

export const scenarioText = (s: SceneState): string => JSON.stringify(scenarioOf(s), null, 2);

/** The library id of a scene vehicle, or null for an inline vehicle. */
export const libraryIdOf = (v: SceneVehicle): string | null => (typeof v.raw.library === 'string' ? v.raw.library : null);
/** The inline vehicle definition, if the scene vehicle has one. */
export const inlineVehicleOf = (v: SceneVehicle): VehicleDef | null =>
  v.raw.vehicle && typeof v.raw.vehicle === 'object' ? (v.raw.vehicle as VehicleDef) : null;

// ---- edits (pure) ----

export type VehiclePatch = Partial<Omit<SceneVehicle, 'id' | 'raw' | 'wheels'>>;

export function patchVehicle(s: SceneState, id: string, patch: VehiclePatch): SceneState {
  return { ...s, vehicles: s.vehicles.map((v) => (v.id === id ? { ...v, ...patch } : v)) };
}

export function patchWheel(s: SceneState, id: string, wheel: WheelId, patch: Partial<SceneWheel>): SceneState {
  return {
    ...s,
    vehicles: s.vehicles.map((v) =>
      v.id === id ? { ...v, wheels: { ...v.wheels, [wheel]: { ...v.wheels[wheel], ...patch } } } : v,
    ),
  };
}

export function addCaseVehicle(s: SceneState, cv: CaseVehicle): SceneState {
  if (s.vehicles.some((v) => v.id === cv.label)) return s;
  return { ...s, vehicles: [...s.vehicles, sceneVehicleOf(cv, s.vehicles.length)] };
}

export function removeVehicle(s: SceneState, id: string): SceneState {
  return { ...s, vehicles: s.vehicles.filter((v) => v.id !== id) };
}

export function addObstacle(s: SceneState, o: Obstacle): SceneState {
  return { ...s, obstacles: [...s.obstacles, o] };
}

export function removeObstacle(s: SceneState, index: number): SceneState {
  return { ...s, obstacles: s.obstacles.filter((_, i) => i !== index) };
}

/** Problems the editor can see before asking the engine: each names the field. */
export function sceneProblems(s: SceneState): string[] {
  const out: string[] = [];
  const check = (where: string, spec: NumberSpec, v: number | null) => {
    const r = parseNumber(v === null ? '' : String(v), spec);
    if (!r.ok) out.push(`${where}: ${r.message}`);
  };
  if (s.vehicles.length === 0) out.push('vehicles: the scene has no vehicle');
  check('environment', SPECS.road_friction, s.road_friction);
  check('environment', SPECS.vehicle_friction, s.vehicle_friction);
  check('solver', SPECS.time_step_ms, s.time_step_ms);
  check('solver', SPECS.max_time_s, s.max_time_s);
  check('solver', SPECS.nodes_per_vehicle, s.nodes_per_vehicle);
  const ids = new Set<string>();
  for (const v of s.vehicles) {
    const w = `vehicle ${v.id}`;
    if (v.id.trim() === '') out.push('vehicle: an id is empty');
    else if (ids.has(v.id)) out.push(`${w}: the id is used twice`);
    ids.add(v.id);
    for (const k of ['x_m', 'y_m', 'heading_deg', 'speed_kmh', 'direction_deg', 'yaw_rate_degs'] as const) {
      check(w, SPECS[k], v[k]);
    }
    for (const id of WHEELS) check(`${w}, ${id.replace('_', ' ')} wheel`, SPECS.brake, v.wheels[id].brake);
  }
  return out;
}
