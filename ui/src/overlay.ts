// The pure parts of the photo overlay page: where a click lands in photo pixels or on the plane,
// and the `recontour-photo-points/1` document the page sends (docs/photos.md).

import type { Plane } from './bindings/Plane';
import type { PointsSpec } from './bindings/PointsSpec';

/** A clicked control point: its pixel on the upright photo and, once typed, its plane metres. */
export interface ClickPoint {
  name: string;
  px: [number, number];
  x_m: number | null;
  y_m: number | null;
}

/**
 * A click at (`offsetX`, `offsetY`) CSS pixels on an image shown `shownW` × `shownH` CSS pixels
 * large, whose full upright size is `fullW` × `fullH`: the full-size pixel coordinate, with pixel
 * centres at whole numbers (pixel 0 spans -0.5 to 0.5), as the homography code expects.
 */
export function clickToPixel(
  offsetX: number,
  offsetY: number,
  shownW: number,
  shownH: number,
  fullW: number,
  fullH: number,
): [number, number] {
  const u = (offsetX / shownW) * fullW - 0.5;
  const v = (offsetY / shownH) * fullH - 0.5;
  const clamp = (x: number, hi: number) => Math.min(Math.max(x, -0.5), hi - 0.5);
  return [round2(clamp(u, fullW)), round2(clamp(v, fullH))];
}

/** Where a full-size photo pixel is drawn, in CSS pixels (the inverse of `clickToPixel`). */
export function pixelToShown(px: [number, number], shownW: number, shownH: number, fullW: number, fullH: number): [number, number] {
  return [((px[0] + 0.5) / fullW) * shownW, ((px[1] + 0.5) / fullH) * shownH];
}

/**
 * A click on the top view (x to the right, y up; `bounds` its plane extent, `pxPerM` its
 * resolution) in plane metres; `null` in the legend band below the view.
 */
export function topViewToPlane(
  offsetX: number,
  offsetY: number,
  shownW: number,
  imageW: number,
  bounds: [[number, number], [number, number]],
  pxPerM: number,
): [number, number] | null {
  const k = imageW / shownW;
  const u = offsetX * k;
  const v = offsetY * k;
  const viewH = (bounds[1][1] - bounds[0][1]) * pxPerM;
  if (v > viewH) return null;
  return [round3(bounds[0][0] + u / pxPerM), round3(bounds[1][1] - v / pxPerM)];
}

const round2 = (x: number) => Math.round(x * 100) / 100;
const round3 = (x: number) => Math.round(x * 1000) / 1000;

export type CrushInput = { mode: 'none' } | { mode: 'typed'; crush_m: (number | null)[] } | { mode: 'digitised'; edge_m: [number, number][] };

/** What is still missing before the points can be sent, as messages; empty when complete. */
export function pointProblems(points: ClickPoint[], crush: CrushInput): string[] {
  const out: string[] = [];
  if (points.length < 4) out.push(`Click at least 4 control points on the photo (${points.length} so far).`);
  points.forEach((p, i) => {
    if (p.x_m === null || p.y_m === null) out.push(`Point ${i + 1} (${p.name}): type its x and y in metres.`);
  });
  if (crush.mode === 'typed' && crush.crush_m.some((c) => c === null)) out.push('Type all six crush depths C1…C6, or choose no crush.');
  if (crush.mode === 'digitised' && crush.edge_m.length < 2) out.push('Click at least two points along the damaged edge on the top view.');
  return out;
}

/** The points document for the page's state (call after `pointProblems` is empty). */
export function buildSpec(plane: Plane, points: ClickPoint[], pxPerM: number, opacity: number, crush: CrushInput): PointsSpec {
  return {
    format: 'recontour-photo-points/1',
    plane,
    points: points.map((p) => ({ name: p.name, px: p.px, m: [p.x_m ?? 0, p.y_m ?? 0] })),
    view: { px_per_m: pxPerM, margin_m: 0.5 },
    opacity,
    crush:
      crush.mode === 'typed'
        ? { crush_m: crush.crush_m.map((c) => c ?? 0) }
        : crush.mode === 'digitised'
          ? { edge_m: crush.edge_m }
          : null,
  };
}
