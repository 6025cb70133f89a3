import { describe, expect, it } from 'vitest';
import { fitPoints, fitTemplate, histogramBars, montecarloTemplate } from './studies';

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
  it('maps points uniformly with y up', () => {
    const { map, scale } = fitPoints([[0, 0], [10, 5]], 220, 120, 10);
    expect(scale).toBeCloseTo(20);
    expect(map([0, 0])).toEqual([10, 110]);
    expect(map([10, 5])).toEqual([210, 10]);
  });
});
