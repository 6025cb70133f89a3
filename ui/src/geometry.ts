// Plane geometry of the scene: vehicle frame (CG origin, x forward, y left) to world frame
// (x right, y up, headings in degrees counter-clockwise from +x) to screen (pixels, y down).

import { degToRad, radToDeg, wrapDeg } from './units';

export type Pt = [number, number];

export interface Pose {
  x_m: number;
  y_m: number;
  heading_deg: number;
}

/** A point of the vehicle frame in the world: rotated by the heading, moved to the CG. */
export function vehicleToWorld(p: Pt, pose: Pose): Pt {
  const h = degToRad(pose.heading_deg);
  const c = Math.cos(h);
  const s = Math.sin(h);
  return [pose.x_m + c * p[0] - s * p[1], pose.y_m + s * p[0] + c * p[1]];
}

/** The inverse of `vehicleToWorld`. */
export function worldToVehicle(p: Pt, pose: Pose): Pt {
  const h = degToRad(pose.heading_deg);
  const c = Math.cos(h);
  const s = Math.sin(h);
  const dx = p[0] - pose.x_m;
  const dy = p[1] - pose.y_m;
  return [c * dx + s * dy, -s * dx + c * dy];
}

/** How the world is shown: `scale` pixels per metre, and the screen point of the world origin. */
export interface View {
  scale: number;
  ox: number;
  oy: number;
}

export function worldToScreen(p: Pt, v: View): Pt {
  return [v.ox + p[0] * v.scale, v.oy - p[1] * v.scale];
}

export function screenToWorld(p: Pt, v: View): Pt {
  return [(p[0] - v.ox) / v.scale, (v.oy - p[1]) / v.scale];
}

/** Zooms by `factor` keeping the world point under the screen point `at` fixed. */
export function zoomAt(v: View, at: Pt, factor: number): View {
  const scale = v.scale * factor;
  return { scale, ox: at[0] - (at[0] - v.ox) * factor, oy: at[1] - (at[1] - v.oy) * factor };
}

/** The view that fits the world box into a `w` × `h` pixel area with `margin` pixels around. */
export function fitView(box: Box, w: number, h: number, margin = 30): View {
  const bw = Math.max(box.maxX - box.minX, 1e-6);
  const bh = Math.max(box.maxY - box.minY, 1e-6);
  const scale = Math.min((w - 2 * margin) / bw, (h - 2 * margin) / bh);
  const cx = (box.minX + box.maxX) / 2;
  const cy = (box.minY + box.maxY) / 2;
  return { scale, ox: w / 2 - cx * scale, oy: h / 2 + cy * scale };
}

export interface Box {
  minX: number;
  minY: number;
  maxX: number;
  maxY: number;
}

export function bounds(points: Pt[]): Box {
  const b = { minX: Infinity, minY: Infinity, maxX: -Infinity, maxY: -Infinity };
  for (const [x, y] of points) {
    b.minX = Math.min(b.minX, x);
    b.minY = Math.min(b.minY, y);
    b.maxX = Math.max(b.maxX, x);
    b.maxY = Math.max(b.maxY, y);
  }
  return b;
}

/** Even–odd ray casting; points exactly on an edge may fall either way. */
export function pointInPolygon(p: Pt, poly: Pt[]): boolean {
  let inside = false;
  for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
    const [xi, yi] = poly[i];
    const [xj, yj] = poly[j];
    if (yi > p[1] !== yj > p[1] && p[0] < ((xj - xi) * (p[1] - yi)) / (yj - yi) + xi) inside = !inside;
  }
  return inside;
}

/** Direction from `c` to `p`, degrees counter-clockwise from +x (world frame). */
export function angleDeg(c: Pt, p: Pt): number {
  return radToDeg(Math.atan2(p[1] - c[1], p[0] - c[0]));
}

/** The heading after dragging a rotation handle about `centre` from `from` to `to` (world). */
export function rotateByDrag(startHeading: number, centre: Pt, from: Pt, to: Pt): number {
  return wrapDeg(startHeading + angleDeg(centre, to) - angleDeg(centre, from));
}

/** The largest 1–2–5 × 10^n length in metres that is at most `maxPx` pixels long. */
export function scaleBarMetres(scale: number, maxPx: number): number {
  const raw = maxPx / scale;
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const k of [5, 2, 1]) if (k * p <= raw) return k * p;
  return p;
}

/** SVG path data of a closed polygon. */
export function pathOf(points: Pt[]): string {
  if (points.length === 0) return '';
  return 'M' + points.map((p) => `${round3(p[0])},${round3(p[1])}`).join('L') + 'Z';
}

const round3 = (x: number) => Math.round(x * 1000) / 1000;

/** Plan outline from the dimensions (a rectangle), for vehicles without a drawing. */
export function rectangleOutline(v: {
  length_m: number;
  width_m: number;
  cg_to_front_axle_m: number;
  front_overhang_m: number;
}): Pt[] {
  const front = v.cg_to_front_axle_m + v.front_overhang_m;
  const rear = front - v.length_m;
  const w = v.width_m / 2;
  return [
    [front, -w],
    [front, w],
    [rear, w],
    [rear, -w],
  ];
}

/** Wheel centres from the dimensions, order front left, front right, rear left, rear right. */
export function wheelCentres(v: {
  wheelbase_m: number;
  track_front_m: number;
  track_rear_m: number;
  cg_to_front_axle_m: number;
}): Pt[] {
  const f = v.cg_to_front_axle_m;
  const r = f - v.wheelbase_m;
  return [
    [f, v.track_front_m / 2],
    [f, -v.track_front_m / 2],
    [r, v.track_rear_m / 2],
    [r, -v.track_rear_m / 2],
  ];
}
