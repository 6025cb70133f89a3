// SVG drawing pieces shared by the scene, the animation, the library and the DXF preview.
// World content is drawn inside a group flipped to y up (metres); strokes do not scale; text is
// drawn in screen space so it is not mirrored.

import type { ComponentChildren } from 'preact';
import { bounds, pathOf, scaleBarMetres, screenToWorld, type Pt, type View } from './geometry';

export const COLORS = ['#1f5fbf', '#c0392b', '#1e8449', '#8e44ad', '#b9770e', '#117a8b'];
export const colorOf = (i: number) => COLORS[i % COLORS.length];

export const ZONE_COLORS: Record<string, string> = {
  front: '#c0392b',
  rear: '#1f5fbf',
  left: '#1e8449',
  right: '#1e8449',
  front_left_corner: '#d68910',
  front_right_corner: '#d68910',
  rear_left_corner: '#7d3c98',
  rear_right_corner: '#7d3c98',
  front_left_wheel: '#555',
  front_right_wheel: '#555',
  rear_left_wheel: '#555',
  rear_right_wheel: '#555',
};

/** The SVG transform of the world group for a view. */
export const worldTransform = (v: View) => `matrix(${v.scale} 0 0 ${-v.scale} ${v.ox} ${v.oy})`;
/** The SVG transform that places vehicle-frame content at a pose (inside the world group). */
export const poseTransform = (x: number, y: number, headingDeg: number) => `translate(${x} ${y}) rotate(${headingDeg})`;

/** Grid lines every 1 m (faint) and 5 m, over the visible area. */
export function Grid({ view, w, h }: { view: View; w: number; h: number }) {
  const a = screenToWorld([0, h], view);
  const b = screenToWorld([w, 0], view);
  const lines: preact.JSX.Element[] = [];
  const step = view.scale >= 6 ? 1 : view.scale >= 1.2 ? 5 : 25;
  const x0 = Math.floor(a[0] / step) * step;
  const y0 = Math.floor(a[1] / step) * step;
  if ((b[0] - a[0]) / step < 600 && (b[1] - a[1]) / step < 600) {
    for (let x = x0; x <= b[0]; x += step) {
      const major = Math.round(x) % 5 === 0;
      lines.push(<line x1={x} y1={a[1]} x2={x} y2={b[1]} class={major ? 'grid5' : 'grid1'} vector-effect="non-scaling-stroke" />);
    }
    for (let y = y0; y <= b[1]; y += step) {
      const major = Math.round(y) % 5 === 0;
      lines.push(<line x1={a[0]} y1={y} x2={b[0]} y2={y} class={major ? 'grid5' : 'grid1'} vector-effect="non-scaling-stroke" />);
    }
  }
  return (
    <g class="grid">
      {lines}
      <line x1={a[0]} y1={0} x2={b[0]} y2={0} class="axis" vector-effect="non-scaling-stroke" />
      <line x1={0} y1={a[1]} x2={0} y2={b[1]} class="axis" vector-effect="non-scaling-stroke" />
    </g>
  );
}

/** A scale bar (screen space, bottom left) and the +x / +y arrows (top right). */
export function ScaleAndAxes({ view, w, h }: { view: View; w: number; h: number }) {
  const m = scaleBarMetres(view.scale, Math.min(160, w / 3));
  const px = m * view.scale;
  return (
    <g class="overlay">
      <g transform={`translate(16 ${h - 18})`}>
        <rect x={-6} y={-22} width={px + 60} height={30} class="overlay-bg" />
        <path d={`M0,-6 L0,0 L${px},0 L${px},-6 M${px / 2},0 L${px / 2},-4`} class="scalebar" />
        <text x={px + 6} y={1} class="scale-text">
          {m} m
        </text>
        <text x={0} y={-10} class="scale-text small">
          {view.scale >= 6 ? 'grid 1 m / 5 m' : view.scale >= 1.2 ? 'grid 5 m' : 'grid 25 m'}
        </text>
      </g>
      <g transform={`translate(${w - 56} 60)`} class="axes">
        <path d="M0,0 L36,0 M30,-4 L36,0 L30,4" />
        <path d="M0,0 L0,-36 M-4,-30 L0,-36 L4,-30" />
        <text x={40} y={4}>x</text>
        <text x={-4} y={-40}>y</text>
      </g>
    </g>
  );
}

/** A vehicle in its own frame: outline, wheels as small rectangles, CG cross. */
export function VehicleShape({ outline, wheels, color, fill = true, dashed = false, nodes, zones }: {
  outline: Pt[];
  wheels?: Pt[];
  color: string;
  fill?: boolean;
  dashed?: boolean;
  nodes?: Pt[];
  zones?: string[];
}) {
  return (
    <g>
      <path
        d={pathOf(outline)}
        stroke={color}
        fill={fill ? color : 'none'}
        fill-opacity={fill ? 0.12 : 0}
        stroke-dasharray={dashed ? '6 4' : undefined}
        vector-effect="non-scaling-stroke"
        class="outline"
      />
      {wheels?.map((c, i) => (
        <rect x={c[0] - 0.31} y={c[1] - 0.1} width={0.62} height={0.2} class={`wheel ${i < 2 ? 'front' : 'rear'}`} vector-effect="non-scaling-stroke" />
      ))}
      {nodes?.map((p, i) => (
        <circle cx={p[0]} cy={p[1]} r={0.035} fill={ZONE_COLORS[zones?.[i] ?? ''] ?? '#333'} />
      ))}
      {!dashed && <path d="M-0.2,0 L0.2,0 M0,-0.2 L0,0.2" class="cg" stroke={color} vector-effect="non-scaling-stroke" />}
    </g>
  );
}

/** A fixed drawing of vehicle-frame geometry at true scale, fitted to the box below the top
 * `legendHeight` pixels, which a legend of several rows keeps for itself. */
export function PlanView({ id, width, height, children, extent, legend, legendHeight = 0 }: {
  id?: string;
  width: number;
  height: number;
  children: ComponentChildren;
  extent: Pt[];
  legend?: ComponentChildren;
  legendHeight?: number;
}) {
  const b = bounds(extent.length ? extent : [[-2, -1], [2, 1]]);
  const margin = 40;
  const drawH = height - legendHeight;
  const scale = Math.min((width - 2 * margin) / Math.max(b.maxX - b.minX, 0.1), (drawH - 2 * margin) / Math.max(b.maxY - b.minY, 0.1));
  const view: View = { scale, ox: width / 2 - ((b.minX + b.maxX) / 2) * scale, oy: legendHeight + drawH / 2 + ((b.minY + b.maxY) / 2) * scale };
  return (
    <svg id={id} class="plan" width={width} height={height} viewBox={`0 0 ${width} ${height}`}>
      <g transform={worldTransform(view)}>
        <Grid view={view} w={width} h={height} />
        {children}
      </g>
      <ScaleAndAxes view={view} w={width} h={height} />
      {legend}
    </svg>
  );
}

/** A closed contour path (vehicle frame). */
export const Contour = ({ pts, cls, color }: { pts: Pt[]; cls: string; color?: string }) => (
  <path d={pathOf(pts)} class={cls} stroke={color} vector-effect="non-scaling-stroke" />
);
