// Pure helpers of the Uncertainty tab: starting specs built from a scenario, and the geometry of
// the histogram and the scatter of rest positions. Tested with Vitest.

import type { Histogram } from './bindings/Histogram';
import { bounds, type Pt } from './geometry';
import { newParameter, newUnknown, quantities } from './specEditor';
import { decimals } from './units';

/** A Monte Carlo spec to start from: each moving vehicle's speed and the road friction, as new rows start. */
export function montecarloTemplate(s: Parameters<typeof quantities>[0]): string {
  const parameters = quantities(s)
    .filter((q) => (q.path.endsWith('/velocity/speed_kmh') && q.value > 0) || (q.path === '/environment/road_friction' && q.value > 0))
    .map(newParameter);
  return JSON.stringify({ format: 'recontour-montecarlo/1', parameters }, null, 2);
}

/** A fit spec to start from: every vehicle's speed unknown, as new rows start (±40 km/h, at least 0). */
export function fitTemplate(s: Parameters<typeof quantities>[0]): string {
  const unknowns = quantities(s)
    .filter((q) => q.path.endsWith('/velocity/speed_kmh'))
    .map(newUnknown);
  return JSON.stringify({ format: 'recontour-fit/1', unknowns }, null, 2);
}

export interface Bar {
  x: number;
  y: number;
  w: number;
  h: number;
  count: number;
}

/** Bars of a histogram in a `width × height` box (y down), the tallest bar filling the height. */
export function histogramBars(h: Histogram, width: number, height: number): Bar[] {
  const lo = h.edges[0];
  const hi = h.edges[h.edges.length - 1];
  const span = hi - lo || 1;
  const top = Math.max(1, ...h.counts);
  return h.counts.map((count, k) => {
    const x0 = ((h.edges[k] - lo) / span) * width;
    const x1 = h.counts.length === 1 && hi === lo ? width : ((h.edges[k + 1] - lo) / span) * width;
    const bh = (count / top) * height;
    return { x: x0, y: height - bh, w: Math.max(1, x1 - x0), h: bh, count };
  });
}

/** Each vehicle's measured rest position (x, y in metres) from a scenario, or null where none was measured. */
export function measuredRest(s: { vehicles: { measured?: { rest?: { x_m: number; y_m: number } | null } | null }[] }): (Pt | null)[] {
  return s.vehicles.map((v) => (v.measured?.rest ? [v.measured.rest.x_m, v.measured.rest.y_m] : null));
}

/** What the scatter of rest positions draws, in metres (y up): one dot per run and vehicle that came to rest, and
 * each measured rest position with its acceptance circle. A result without its acceptance distance (the engine
 * always states it; a hand-made file may not) draws no circles rather than one of a guessed size. The extent holds them all with half a metre around,
 * so that a tight cluster still shows the grid and a readable scale; dots scale with it. */
export function restScatter(samples: { vehicles: { rest?: { x_m: number; y_m: number } | null }[] }[], measured: (Pt | null)[], radius_m: number | null) {
  const dots: { at: Pt; vehicle: number }[] = [];
  for (const s of samples) s.vehicles.forEach((v, j) => v.rest && dots.push({ at: [v.rest.x_m, v.rest.y_m], vehicle: j }));
  const circles = radius_m == null ? [] : measured.flatMap((m, j) => (m ? [{ at: m, vehicle: j, radius_m }] : []));
  const extent: Pt[] = [...dots.map((d) => d.at), ...circles.flatMap((c) => [[c.at[0] - c.radius_m, c.at[1] - c.radius_m], [c.at[0] + c.radius_m, c.at[1] + c.radius_m]] as Pt[])];
  const b = bounds(extent.length ? extent : [[0, 0]]);
  const pad: Pt[] = [[b.minX - 0.5, b.minY - 0.5], [b.maxX + 0.5, b.maxY + 0.5]];
  const dot_m = Math.max(b.maxX - b.minX + 1, b.maxY - b.minY + 1) / 200;
  return { dots, circles, extent: pad, dot_m };
}

/** A fraction of the runs in per cent, with its interval, as the CLI and the report print it
 * (`recontour_uncertainty::stats::fraction_text`). */
export function pct(x: number | null, ci?: [number, number] | null) {
  if (x === null) return '—';
  const p = (x: number) => decimals(100 * x, 1);
  return ci ? `${p(x)} % (95 % CI ${p(ci[0])}–${p(ci[1])} %)` : `${p(x)} %`;
}

/** A percentile's 95 % confidence interval as the CLI and the report print it
 * (`recontour_uncertainty::stats::interval_text`): an open side reads as a bound. */
export function interval(iv: [number | null, number | null] | undefined, k: number, d: number) {
  if (!iv) return '—';
  const [lo, hi] = iv;
  if (lo !== null && hi !== null) return `${decimals(lo * k, d)} to ${decimals(hi * k, d)}`;
  if (hi !== null) return `≤ ${decimals(hi * k, d)}`;
  if (lo !== null) return `≥ ${decimals(lo * k, d)}`;
  return '—';
}
