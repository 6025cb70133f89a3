import { describe, expect, it } from 'vitest';
import { fitTemplate, histogramBars, interval, measuredRest, montecarloTemplate, pct, restScatter } from './studies';

const scenario = {
  environment: { road_friction: 0.8 },
  vehicles: [
    { id: 'A', velocity: { speed_kmh: 50 } },
    { id: 'B', velocity: { speed_kmh: 0 } },
  ],
};

describe('study templates', () => {
  it('varies the moving vehicles and the friction', () => {
    const spec = JSON.parse(montecarloTemplate(scenario));
    expect(spec.format).toBe('recontour-montecarlo/1');
    expect(spec.parameters.map((p: { path: string }) => p.path)).toEqual(['/vehicles/0/velocity/speed_kmh', '/environment/road_friction']);
    expect(spec.parameters[0].distribution).toEqual({ kind: 'normal', sd: 2.5, min: 42.5, max: 57.5 });
    expect(spec.parameters[1].distribution).toEqual({ kind: 'uniform', min: 0.7, max: 0.9 });
  });
  it('makes every speed an unknown, never below zero', () => {
    const spec = JSON.parse(fitTemplate(scenario));
    expect(spec.unknowns[1]).toEqual({ path: '/vehicles/1/velocity/speed_kmh', label: 'speed of B', min: 0, max: 40, start: 0 });
  });
});

describe('plots', () => {
  it('scales the tallest bar to the height and keeps the bins side by side', () => {
    const bars = histogramBars({ edges: [0, 1, 2, 4], counts: [2, 4, 1] }, 100, 50);
    expect(bars.map((b) => b.h)).toEqual([25, 50, 12.5]);
    expect(bars[1].x).toBeCloseTo(25);
    expect(bars[2].x + bars[2].w).toBeCloseTo(100);
  });
  it('draws a dot per vehicle at rest and a circle per measured rest, all inside the extent', () => {
    const samples = [
      { vehicles: [{ rest: { x_m: 1, y_m: 2 } }, { rest: null }] },
      { vehicles: [{ rest: { x_m: 3, y_m: 2 } }, { rest: { x_m: 10, y_m: -1 } }] },
    ];
    const m = measuredRest({ vehicles: [{ measured: { rest: { x_m: 2, y_m: 2 } } }, { measured: null }] });
    expect(m).toEqual([[2, 2], null]);
    const sc = restScatter(samples, m, 1.5);
    expect(sc.dots).toEqual([
      { at: [1, 2], vehicle: 0 },
      { at: [3, 2], vehicle: 0 },
      { at: [10, -1], vehicle: 1 },
    ]);
    expect(sc.circles).toEqual([{ at: [2, 2], vehicle: 0, radius_m: 1.5 }]);
    // x from 0.5 (the circle) to 10, y from -1 to 3.5 (the circle), each with 0.5 m around.
    expect(sc.extent).toEqual([[0, -1.5], [10.5, 4]]);
    expect(sc.dot_m).toBeCloseTo(10.5 / 200, 12);
    // Without an acceptance distance there is no circle to draw; the extent holds the dots only.
    const bare = restScatter(samples, m, null);
    expect(bare.circles).toEqual([]);
    expect(bare.extent).toEqual([[0.5, -1.5], [10.5, 2.5]]);
  });
});

describe('confidence intervals', () => {
  it('prints an interval as the report does, an open side as a bound', () => {
    expect(interval([1.234, 2], 1, 2)).toBe('1.23 to 2.00');
    expect(interval([-3.581, -0.001], 1, 2)).toBe('-3.58 to 0.00');
    expect(interval([null, 2000], 1e-3, 1)).toBe('≤ 2.0');
    expect(interval([5, null], 1, 0)).toBe('≥ 5');
    expect(interval([null, null], 1, 0)).toBe('—');
    expect(interval(undefined, 1, 0)).toBe('—');
  });
  it('gives a fraction its interval in per cent', () => {
    expect(pct(0.125, [0.071, 0.199])).toBe('12.5 % (95 % CI 7.1–19.9 %)');
    expect(pct(0.125, null)).toBe('12.5 %');
    expect(pct(null)).toBe('—');
    // As the report prints it (stats::fraction_text): 1 of 16 runs is an exact tie.
    expect(pct(0.0625, [0.01, 0.155])).toBe('6.2 % (95 % CI 1.0–15.5 %)');
  });
});
