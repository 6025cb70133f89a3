import { describe, expect, it } from 'vitest';
import {
  newParameter,
  newUnknown,
  parameterAt,
  parseSpec,
  quantities,
  specText,
  withAdded,
  withKind,
  withRow,
  withValue,
} from './specEditor';

const scenario = {
  environment: { road_friction: 0.8, vehicle_friction: 0.5 },
  vehicles: [
    { id: 'A', position: { x_m: 0, y_m: 1.5, heading_deg: 0 }, velocity: { speed_kmh: 50 }, vehicle: { mass_kg: 1200 } },
    { id: 'B', position: { x_m: 6, y_m: 0, heading_deg: 90 }, velocity: { speed_kmh: 0, yaw_rate_degs: 5 }, overrides: { mass_kg: 1500 } },
  ],
};

describe('quantities', () => {
  it('offers the numbers present, with the override where there is one', () => {
    const q = quantities(scenario);
    const paths = q.map((x) => x.path);
    expect(paths).toContain('/vehicles/0/vehicle/mass_kg');
    expect(paths).toContain('/vehicles/1/overrides/mass_kg');
    expect(paths).not.toContain('/vehicles/1/vehicle/mass_kg');
    expect(paths).toContain('/vehicles/1/velocity/yaw_rate_degs');
    // No direction of travel is given, so none is offered.
    expect(paths).not.toContain('/vehicles/0/velocity/direction_deg');
    expect(q.find((x) => x.path === '/vehicles/1/position/heading_deg')).toEqual({
      path: '/vehicles/1/position/heading_deg',
      label: 'heading of B',
      unit: '°',
      value: 90,
    });
    expect(paths.slice(-2)).toEqual(['/environment/road_friction', '/environment/vehicle_friction']);
  });
});

describe('row edits', () => {
  const spec = { format: 'recontour-montecarlo/1', histogram_bins: 30, parameters: [newParameter(quantities(scenario)[0])] };

  it('start new rows about the scenario value', () => {
    expect(spec.parameters[0]).toEqual({
      path: '/vehicles/0/velocity/speed_kmh',
      label: 'speed of A',
      distribution: { kind: 'normal', sd: 2.5, min: 42.5, max: 57.5 },
    });
    const mu = quantities(scenario).find((x) => x.path === '/environment/road_friction');
    expect(mu && newParameter(mu).distribution).toEqual({ kind: 'uniform', min: 0.7, max: 0.9 });
    const speedB = quantities(scenario).find((x) => x.path === '/vehicles/1/velocity/speed_kmh');
    expect(speedB && newParameter(speedB).distribution.min).toBe(0);
    expect(speedB && newUnknown(speedB)).toEqual({ path: '/vehicles/1/velocity/speed_kmh', label: 'speed of B', min: 0, max: 40, start: 0 });
    expect(parameterAt('/vehicles/0/vehicle/stiffness/front/b_n_per_m2').distribution).toEqual({ kind: 'normal', sd: 0 });
    // Angles, positions and yaw rates get spreads of their own kind, not 5 % of a value near 0.
    const at = (path: string) => {
      const q = quantities(scenario).find((x) => x.path === path);
      return q && newParameter(q).distribution;
    };
    expect(at('/vehicles/0/position/heading_deg')).toEqual({ kind: 'normal', sd: 1, min: -3, max: 3 });
    expect(at('/vehicles/0/position/x_m')).toEqual({ kind: 'normal', sd: 0.1, min: -0.3, max: 0.3 });
    expect(at('/vehicles/1/velocity/yaw_rate_degs')).toEqual({ kind: 'normal', sd: 1, min: 2, max: 8 });
    expect(at('/vehicles/0/vehicle/mass_kg')).toEqual({ kind: 'normal', sd: 60, min: 1020, max: 1380 });
  });

  it('change one row and keep every other key of the spec', () => {
    const d = withValue(spec.parameters[0].distribution, 'sd', 1.5);
    const edited = withRow(spec, 'parameters', 0, { ...spec.parameters[0], distribution: d });
    expect(edited.histogram_bins).toBe(30);
    expect(edited.format).toBe('recontour-montecarlo/1');
    expect((edited.parameters as typeof spec.parameters)[0].distribution.sd).toBe(1.5);
    // The original is not touched.
    expect(spec.parameters[0].distribution.sd).toBe(2.5);
    const added = withAdded(edited, 'parameters', parameterAt('/x'));
    expect((added.parameters as unknown[]).length).toBe(2);
    expect((withRow(added, 'parameters', 0, null).parameters as { path: string }[]).map((p) => p.path)).toEqual(['/x']);
    // An optional key set to nothing disappears.
    expect('mean' in withValue({ kind: 'normal', sd: 1, mean: 3 }, 'mean', null)).toBe(false);
  });

  it('carry the bounds over when the distribution changes', () => {
    expect(withKind({ kind: 'normal', sd: 2.5, min: 42.5, max: 57.5 }, 'uniform', 50)).toEqual({ kind: 'uniform', min: 42.5, max: 57.5 });
    expect(withKind({ kind: 'normal', sd: 2, mean: 30 }, 'triangular', 50)).toEqual({ kind: 'triangular', min: 24, max: 36, mode: 30 });
    expect(withKind({ kind: 'uniform', min: 40, max: 60 }, 'normal', 50)).toEqual({ kind: 'normal', sd: 3.3333, min: 40, max: 60 });
    // Without bounds or sd: the scenario value ± 15 %.
    expect(withKind({ kind: 'normal', sd: 0 }, 'uniform', 100)).toEqual({ kind: 'uniform', min: 85, max: 115 });
  });

  it('explain a spec that cannot be shown as rows', () => {
    expect(parseSpec('{', 'parameters').ok).toBe(false);
    expect(parseSpec('[]', 'parameters')).toEqual({ ok: false, message: 'The JSON below must be an object.' });
    expect(parseSpec('{"unknowns": 3}', 'unknowns')).toEqual({ ok: false, message: '"unknowns" must be a list.' });
    const ok = parseSpec(specText(spec), 'parameters');
    expect(ok.ok && ok.spec).toEqual(spec);
  });
});
