// Row editing of Monte Carlo and fit specs: the quantities a stored scenario offers, and pure edits
// of a spec's `parameters` or `unknowns` that keep every other key as it is. The spec's JSON text
// stays the one source of truth (the tab shows it too); each edit parses it, changes one row and
// writes it back. Tested with Vitest.

/** A number of the stored scenario that a study can vary or fit, addressed by JSON Pointer. */
export interface Quantity {
  path: string;
  label: string;
  unit: string;
  value: number;
}

export type Kind = 'uniform' | 'normal' | 'triangular';

export interface Distribution {
  kind: Kind;
  sd?: number;
  mean?: number;
  mode?: number;
  min?: number;
  max?: number;
}

export interface Parameter {
  path: string;
  label?: string;
  distribution: Distribution;
}

export interface Unknown {
  path: string;
  label?: string;
  min: number;
  max: number;
  start?: number;
}

// The stored scenario as far as these helpers read it.
interface VehicleLike {
  id: string;
  position?: { x_m?: number; y_m?: number; heading_deg?: number };
  velocity?: { speed_kmh?: number; direction_deg?: number; yaw_rate_degs?: number };
  vehicle?: { mass_kg?: number; yaw_inertia_kgm2?: number };
  overrides?: { mass_kg?: number; yaw_inertia_kgm2?: number };
}
interface ScenarioLike {
  environment?: { road_friction?: number; vehicle_friction?: number };
  vehicles?: VehicleLike[];
}

const num = (x: unknown): x is number => typeof x === 'number' && Number.isFinite(x);
const round = (x: number, d: number) => Math.round(x * 10 ** d) / 10 ** d;

/**
 * The numbers of `s` worth varying, in the order an expert thinks of them: per vehicle speed,
 * direction of travel, yaw rate, position and heading, mass and yaw inertia (inline or overridden:
 * a library vehicle's own values are not in the stored scenario), then the frictions. Only numbers
 * present in the scenario are offered: a value must be there to be varied.
 */
export function quantities(s: ScenarioLike): Quantity[] {
  const out: Quantity[] = [];
  const add = (path: string, label: string, unit: string, value: unknown) => {
    if (num(value)) out.push({ path, label, unit, value });
  };
  (s.vehicles ?? []).forEach((v, i) => {
    const p = `/vehicles/${i}`;
    add(`${p}/velocity/speed_kmh`, `speed of ${v.id}`, 'km/h', v.velocity?.speed_kmh);
    add(`${p}/velocity/direction_deg`, `direction of travel of ${v.id}`, '°', v.velocity?.direction_deg);
    add(`${p}/velocity/yaw_rate_degs`, `yaw rate of ${v.id}`, '°/s', v.velocity?.yaw_rate_degs);
    add(`${p}/position/x_m`, `x of ${v.id}`, 'm', v.position?.x_m);
    add(`${p}/position/y_m`, `y of ${v.id}`, 'm', v.position?.y_m);
    add(`${p}/position/heading_deg`, `heading of ${v.id}`, '°', v.position?.heading_deg);
    for (const [key, what, unit] of [
      ['mass_kg', 'mass', 'kg'],
      ['yaw_inertia_kgm2', 'yaw inertia', 'kg·m²'],
    ] as const) {
      if (num(v.overrides?.[key])) add(`${p}/overrides/${key}`, `${what} of ${v.id}`, unit, v.overrides?.[key]);
      else add(`${p}/vehicle/${key}`, `${what} of ${v.id}`, unit, v.vehicle?.[key]);
    }
  });
  add('/environment/road_friction', 'road friction', '', s.environment?.road_friction);
  add('/environment/vehicle_friction', 'friction between the vehicles', '', s.environment?.vehicle_friction);
  return out;
}

export type ParsedSpec = { ok: true; spec: Record<string, unknown> } | { ok: false; message: string };

/** The spec in `text`, or why it cannot be edited as rows. */
export function parseSpec(text: string, list: 'parameters' | 'unknowns'): ParsedSpec {
  let spec: unknown;
  try {
    spec = JSON.parse(text);
  } catch (e) {
    return { ok: false, message: `The JSON below is not valid: ${(e as Error).message}` };
  }
  if (typeof spec !== 'object' || spec === null || Array.isArray(spec)) {
    return { ok: false, message: 'The JSON below must be an object.' };
  }
  const rows = (spec as Record<string, unknown>)[list];
  if (rows !== undefined && !Array.isArray(rows)) return { ok: false, message: `"${list}" must be a list.` };
  return { ok: true, spec: spec as Record<string, unknown> };
}

/** The spec's text as the tab writes it. */
export const specText = (spec: Record<string, unknown>): string => JSON.stringify(spec, null, 2);

function rowsOf<T>(spec: Record<string, unknown>, list: string): T[] {
  return Array.isArray(spec[list]) ? (spec[list] as T[]) : [];
}

/** `spec` with row `i` of `list` replaced (or removed when `row` is null); other keys untouched. */
export function withRow<T>(spec: Record<string, unknown>, list: 'parameters' | 'unknowns', i: number, row: T | null) {
  const rows = rowsOf<T>(spec, list).slice();
  if (row === null) rows.splice(i, 1);
  else rows[i] = row;
  return { ...spec, [list]: rows };
}

/** `spec` with a row appended to `list`. */
export function withAdded<T>(spec: Record<string, unknown>, list: 'parameters' | 'unknowns', row: T) {
  return { ...spec, [list]: [...rowsOf<T>(spec, list), row] };
}

/** The sd a new row starts with: 5 % of the value, but 1° for an angle, 0.1 m for a position, 1°/s for a yaw rate at least. */
function spreadOf(q: Quantity): number {
  if (q.path.endsWith('_deg')) return 1;
  if (q.path.endsWith('/x_m') || q.path.endsWith('/y_m')) return 0.1;
  const rel = 0.05 * Math.abs(q.value);
  if (q.path.endsWith('yaw_rate_degs')) return Math.max(rel, 1);
  if (q.path.endsWith('speed_kmh')) return Math.max(rel, 0.5);
  return Math.max(rel, 0.01);
}

/**
 * A new Monte Carlo row for `q`: a friction uniform ±0.1 (at least 0.05); anything else normal
 * about the scenario's value (see `spreadOf`), bounded at three sd (a speed or a mass never below zero).
 */
export function newParameter(q: Quantity): Parameter {
  if (q.path.endsWith('friction')) {
    const distribution: Distribution = { kind: 'uniform', min: round(Math.max(0.05, q.value - 0.1), 3), max: round(q.value + 0.1, 3) };
    return { path: q.path, label: q.label, distribution };
  }
  const sd = round(spreadOf(q), 3);
  let min = round(q.value - 3 * sd, 3);
  if (q.path.endsWith('mass_kg') || q.path.endsWith('speed_kmh')) min = Math.max(0, min);
  return { path: q.path, label: q.label, distribution: { kind: 'normal', sd, min, max: round(q.value + 3 * sd, 3) } };
}

/** A row for a JSON Pointer the list does not offer: normal with sd 0 (the scenario's value) until edited. */
export function parameterAt(path: string): Parameter {
  return { path, distribution: { kind: 'normal', sd: 0 } };
}

/**
 * The distribution changed to `kind`, keeping what carries over: the bounds (or mean ± 3 sd,
 * or the scenario's value ± 15 %, when there are none), and the sd from a bounded range's sixth.
 */
export function withKind(d: Distribution, kind: Kind, nominal: number | null): Distribution {
  if (kind === d.kind) return d;
  const centre = d.mean ?? d.mode ?? nominal ?? (num(d.min) && num(d.max) ? (d.min + d.max) / 2 : 0);
  const half = num(d.sd) && d.sd > 0 ? 3 * d.sd : Math.max(0.15 * Math.abs(centre), 0.01);
  const min = d.min ?? round(centre - half, 3);
  const max = d.max ?? round(centre + half, 3);
  if (kind === 'uniform') return { kind, min, max };
  if (kind === 'triangular') return { kind, min, max, ...(num(d.mean) ? { mode: d.mean } : {}) };
  return { kind, sd: num(d.sd) ? d.sd : round((max - min) / 6, 4), ...(num(d.mode) ? { mean: d.mode } : {}), min, max };
}

/** The keys a distribution of `kind` takes, and whether each is required. */
export const KIND_KEYS: Record<Kind, { key: keyof Omit<Distribution, 'kind'>; required: boolean }[]> = {
  uniform: [
    { key: 'min', required: true },
    { key: 'max', required: true },
  ],
  normal: [
    { key: 'sd', required: true },
    { key: 'mean', required: false },
    { key: 'min', required: false },
    { key: 'max', required: false },
  ],
  triangular: [
    { key: 'min', required: true },
    { key: 'max', required: true },
    { key: 'mode', required: false },
  ],
};

/** The distribution with `key` set (or removed when `v` is null and the key is optional). */
export function withValue(d: Distribution, key: keyof Omit<Distribution, 'kind'>, v: number | null): Distribution {
  const out = { ...d };
  if (v === null) delete out[key];
  else out[key] = v;
  return out;
}

/** A new fit unknown for `q`: bounds ±40 % of the value (±40 km/h for a speed, at least 0), starting at it. */
export function newUnknown(q: Quantity): Unknown {
  const half = q.path.endsWith('speed_kmh') ? 40 : Math.max(0.4 * Math.abs(q.value), q.path.endsWith('friction') ? 0.3 : 1);
  let min = round(q.value - half, 3);
  if (q.path.endsWith('speed_kmh') || q.path.endsWith('friction') || q.path.endsWith('mass_kg')) min = Math.max(0, min);
  return { path: q.path, label: q.label, min, max: round(q.value + half, 3), start: q.value };
}
