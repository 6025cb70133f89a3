// Pure helpers of the Uncertainty tab: starting specs built from a scenario, and the geometry of
// the histogram and scatter plots. Tested with Vitest.

import type { Histogram } from './bindings/Histogram';
import { newParameter, newUnknown, quantities } from './specEditor';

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
