import { describe, expect, it } from 'vitest';
import {
  angleDeg, bounds, fitView, pointInPolygon, rectangleOutline, rotateByDrag, scaleBarMetres, screenToWorld,
  vehicleToWorld, wheelCentres, worldToScreen, worldToVehicle, zoomAt, type Pt,
} from './geometry';

const EPS = 1e-9;
const close = (a: Pt, b: Pt, eps = EPS) => {
  expect(Math.abs(a[0] - b[0])).toBeLessThan(eps);
  expect(Math.abs(a[1] - b[1])).toBeLessThan(eps);
};

describe('vehicle frame to world', () => {
  it('rotates counter-clockwise by the heading, then translates', () => {
    // Heading 90°: the vehicle's front (+x) points along world +y, its left (+y) along world -x.
    close(vehicleToWorld([2, 0], { x_m: 10, y_m: 5, heading_deg: 90 }), [10, 7]);
    close(vehicleToWorld([0, 1], { x_m: 10, y_m: 5, heading_deg: 90 }), [9, 5]);
    close(vehicleToWorld([1, 1], { x_m: 0, y_m: 0, heading_deg: 45 }), [0, Math.SQRT2]);
    close(vehicleToWorld([3, -2], { x_m: 0, y_m: 0, heading_deg: 180 }), [-3, 2]);
  });
  it('round-trips', () => {
    const pose = { x_m: -3.2, y_m: 7.9, heading_deg: 137.5 };
    for (const p of [[0, 0], [2.1, -0.8], [-1.7, 0.9]] as Pt[]) close(worldToVehicle(vehicleToWorld(p, pose), pose), p);
  });
});

describe('world to screen', () => {
  const view = { scale: 20, ox: 400, oy: 300 };
  it('flips y: world up is screen up', () => {
    close(worldToScreen([0, 0], view), [400, 300]);
    close(worldToScreen([1, 2], view), [420, 260]);
    close(worldToScreen([-1, -1], view), [380, 320]);
  });
  it('round-trips', () => {
    close(screenToWorld(worldToScreen([3.3, -4.4], view), view), [3.3, -4.4]);
  });
  it('zoom keeps the point under the cursor', () => {
    const at: Pt = [123, 456];
    const w = screenToWorld(at, view);
    close(screenToWorld(at, zoomAt(view, at, 1.7)), w);
    expect(zoomAt(view, at, 2).scale).toBe(40);
  });
  it('fit puts the box centre in the middle and the box inside', () => {
    const v = fitView({ minX: 0, minY: 0, maxX: 10, maxY: 5 }, 800, 600, 50);
    expect(v.scale).toBeCloseTo(70, 9); // min(700/10, 500/5)
    close(worldToScreen([5, 2.5], v), [400, 300]);
  });
});

describe('picking and rotating', () => {
  const square: Pt[] = [[-1, -1], [1, -1], [1, 1], [-1, 1]];
  it('point in polygon', () => {
    expect(pointInPolygon([0, 0], square)).toBe(true);
    expect(pointInPolygon([0.99, -0.99], square)).toBe(true);
    expect(pointInPolygon([1.01, 0], square)).toBe(false);
    expect(pointInPolygon([0, 5], square)).toBe(false);
    // A concave L: the notch is outside.
    const l: Pt[] = [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]];
    expect(pointInPolygon([1.5, 1.5], l)).toBe(false);
    expect(pointInPolygon([0.5, 1.5], l)).toBe(true);
  });
  it('picks through the vehicle transform', () => {
    const outline = rectangleOutline({ length_m: 4, width_m: 2, cg_to_front_axle_m: 1, front_overhang_m: 1 });
    const pose = { x_m: 10, y_m: 0, heading_deg: 90 };
    // The front (x = 2 ahead of the CG) is at world (10, 2) when heading north.
    expect(pointInPolygon(worldToVehicle([10, 1.9], pose), outline)).toBe(true);
    expect(pointInPolygon(worldToVehicle([11.9, 0], pose), outline)).toBe(false);
  });
  it('rotation by a drag angle', () => {
    expect(angleDeg([0, 0], [0, 1])).toBeCloseTo(90, 12);
    expect(rotateByDrag(10, [0, 0], [1, 0], [0, 1])).toBeCloseTo(100, 9);
    expect(rotateByDrag(170, [5, 5], [6, 5], [5, 6])).toBeCloseTo(-100, 9);
    expect(rotateByDrag(0, [0, 0], [0, 1], [1, 0])).toBeCloseTo(-90, 9);
  });
});

describe('drawing helpers', () => {
  it('scale bar is a 1-2-5 length that fits', () => {
    expect(scaleBarMetres(20, 120)).toBe(5); // 6 m fit: 5
    expect(scaleBarMetres(20, 250)).toBe(10); // 12.5 m fit: 10
    expect(scaleBarMetres(100, 150)).toBe(1);
    expect(scaleBarMetres(5, 120)).toBe(20);
  });
  it('rectangle and wheels from dimensions', () => {
    const v = { length_m: 4.6, width_m: 1.8, cg_to_front_axle_m: 1.15, front_overhang_m: 0.95, wheelbase_m: 2.7, track_front_m: 1.55, track_rear_m: 1.5 };
    const b = bounds(rectangleOutline(v));
    expect(b.maxX).toBeCloseTo(2.1, 12);
    expect(b.minX).toBeCloseTo(-2.5, 12);
    expect(b.maxY - b.minY).toBeCloseTo(1.8, 12);
    const w = wheelCentres(v);
    close(w[0], [1.15, 0.775]);
    close(w[3], [-1.55, -0.75]);
  });
});
