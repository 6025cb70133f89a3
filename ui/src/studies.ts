// Pure helpers of the Uncertainty tab: starting specs built from a scenario, and the geometry of
// the histogram and scatter plots. Tested with Vitest.

import type { Histogram } from './bindings/Histogram';

interface ScenarioLike {
  environment: { road_friction: number };
  vehicles: { id: string; velocity: { speed_kmh: number } }[];
}

const round = (x: number, d: number) => Math.round(x * 10 ** d) / 10 ** d;

/** A Monte Carlo spec to start from: each speed normal with sd 5 % (bounds ±15 %), the road friction uniform ±0.1. */
export function montecarloTemplate(s: ScenarioLike): string {
  const parameters: unknown[] = s.vehicles
    .filter((v) => v.velocity.speed_kmh > 0)
    .map((v) => {
      const i = s.vehicles.indexOf(v);
      const sp = v.velocity.speed_kmh;
      return {
        path: `/vehicles/${i}/velocity/speed_kmh`,
        label: `speed of ${v.id}`,
        distribution: { kind: 'normal', sd: round(0.05 * sp, 2), min: round(0.85 * sp, 2), max: round(1.15 * sp, 2) },
      };
    });
  const mu = s.environment.road_friction;
  if (mu > 0) {
    parameters.push({
      path: '/environment/road_friction',
      label: 'road friction',
      distribution: { kind: 'uniform', min: round(Math.max(0.05, mu - 0.1), 3), max: round(mu + 0.1, 3) },
    });
  }
  return JSON.stringify({ format: 'recontour-montecarlo/1', parameters }, null, 2);
}

/** A fit spec to start from: every vehicle's speed unknown within ±40 km/h of the scenario's (at least 0). */
export function fitTemplate(s: ScenarioLike): string {
  const unknowns = s.vehicles.map((v, i) => ({
    path: `/vehicles/${i}/velocity/speed_kmh`,
    label: `speed of ${v.id}`,
    min: round(Math.max(0, v.velocity.speed_kmh - 40), 1),
    max: round(v.velocity.speed_kmh + 40, 1),
    start: v.velocity.speed_kmh,
  }));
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

/** A uniform map of points (metres, y up) into a `width × height` box (pixels, y down) with a margin. */
export function fitPoints(points: [number, number][], width: number, height: number, margin = 10) {
  if (points.length === 0) return { scale: 1, map: (p: [number, number]) => p };
  const xs = points.map((p) => p[0]);
  const ys = points.map((p) => p[1]);
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  const scale = Math.min((width - 2 * margin) / Math.max(x1 - x0, 0.5), (height - 2 * margin) / Math.max(y1 - y0, 0.5));
  const cx = (x0 + x1) / 2;
  const cy = (y0 + y1) / 2;
  return { scale, map: (p: [number, number]): [number, number] => [width / 2 + (p[0] - cx) * scale, height / 2 - (p[1] - cy) * scale] };
}
