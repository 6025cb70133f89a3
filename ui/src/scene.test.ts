import { describe, expect, it } from 'vitest';
import type { CaseVehicle } from './bindings/CaseVehicle';
import type { VehicleDef } from './bindings/VehicleDef';
import {
  addCaseVehicle, addObstacle, patchVehicle, patchWheel, removeObstacle, sceneFromCaseVehicles, sceneFromScenario,
  sceneProblems, scenarioOf, scenarioText,
} from './scene';

// A scenario with keys the editor does not edit, at every level.
const loaded = {
  format: 'recontour-scenario/1',
  name: 'front-to-front',
  environment: { road_friction: 0.7, vehicle_friction: 0.5, gravity_mps2: 9.81 },
  solver: { time_step_ms: 2, corner_angle_deg: 30 },
  vehicles: [
    {
      id: 'A',
      library: 'seat-ibiza-1993',
      overrides: { mass_kg: 1010, stiffness: { front: { b_n_per_m2: 450000 } } },
      position: { x_m: -2.06, y_m: 0, heading_deg: 0 },
      velocity: { speed_kmh: 54, direction_deg: 3 },
      wheels: [{ wheel: 'front_left', steer_deg: 5, brake: 0.3 }, { wheel: 'rear_right', locked: false }],
      control_points: [{ name: 'driver', x_m: -0.2, y_m: 0.37 }],
      measured: { rest: { x_m: 3.1, y_m: -2, heading_deg: 95 }, crush_m: [0.4, 0.3] },
      coca: { t_s: 0.05, levels_g: [10, 20] },
    },
    { id: 'B', library: 'audi-a4-2001', position: { x_m: 2.4, y_m: -0.75, heading_deg: 150 }, velocity: { speed_kmh: 40 } },
  ],
  obstacles: [{ kind: 'pole', x_m: 4, y_m: 0, diameter_m: 0.3 }],
};

const def = { id: 'x', make: 'M', model: 'N', years: '-', class: 'c', mass_kg: 1000 } as unknown as VehicleDef;
const cv = (label: string, library_id: string | null, overrides: CaseVehicle['overrides'] = null): CaseVehicle => ({
  uuid: 'u-' + label, label, library_id, library_sha256: null, vehicle: def, overrides, plate: null, vin: null, party: null, created_at: '',
});

describe('scenario -> scene -> scenario', () => {
  it('an unedited scenario comes back identical, key order included', () => {
    const text = JSON.stringify(loaded, null, 2);
    const s = sceneFromScenario(text);
    expect(scenarioText(s)).toBe(text);
  });
  it('reads the editable values', () => {
    const s = sceneFromScenario(structuredClone(loaded));
    expect(s.name).toBe('front-to-front');
    expect(s.road_friction).toBe(0.7);
    expect(s.time_step_ms).toBe(2);
    expect(s.max_time_s).toBeNull();
    const a = s.vehicles[0];
    expect([a.x_m, a.speed_kmh, a.direction_deg, a.yaw_rate_degs]).toEqual([-2.06, 54, 3, null]);
    expect(a.wheels.front_left).toEqual({ brake: 0.3, locked: false, locked_after_impact: false });
    expect(a.rest).toEqual({ x_m: 3.1, y_m: -2, heading_deg: 95 });
  });
  it('edits change only their keys; unknown keys survive', () => {
    let s = sceneFromScenario(structuredClone(loaded));
    s = patchVehicle(s, 'A', { x_m: 1.5, speed_kmh: 60, direction_deg: null, yaw_rate_degs: -20, rest: null });
    s = patchWheel(s, 'A', 'front_left', { brake: null, locked_after_impact: true });
    s = patchWheel(s, 'A', 'front_right', { brake: 1 });
    s = { ...s, road_friction: 0.8, vehicle_friction: null, time_step_ms: null, max_time_s: 5 };
    const out = scenarioOf(s) as typeof loaded & Record<string, any>;
    const a = out.vehicles[0] as any;
    expect(a.position).toEqual({ x_m: 1.5, y_m: 0, heading_deg: 0 });
    expect(a.velocity).toEqual({ speed_kmh: 60, yaw_rate_degs: -20 });
    expect(a.wheels).toEqual([
      { wheel: 'front_left', steer_deg: 5, locked_after_impact: true },
      { wheel: 'rear_right', locked: false },
      { wheel: 'front_right', brake: 1 },
    ]);
    expect(a.measured).toEqual({ crush_m: [0.4, 0.3] });
    expect(a.control_points).toEqual(loaded.vehicles[0].control_points);
    expect(a.coca).toEqual(loaded.vehicles[0].coca);
    expect(a.overrides).toEqual(loaded.vehicles[0].overrides);
    expect(a.library).toBe('seat-ibiza-1993');
    expect(out.environment).toEqual({ road_friction: 0.8, gravity_mps2: 9.81 });
    expect(out.solver).toEqual({ corner_angle_deg: 30, max_time_s: 5 });
    expect(out.obstacles).toEqual(loaded.obstacles);
  });
  it('the time-step check is read, written only when on, and removed when turned off', () => {
    const s = sceneFromScenario(structuredClone(loaded));
    expect(s.step_check).toBe(false);
    expect('step_check' in (scenarioOf(s).solver as object)).toBe(false);
    const on = scenarioOf({ ...s, step_check: true });
    expect(on.solver).toEqual({ time_step_ms: 2, corner_angle_deg: 30, step_check: true });
    const back = sceneFromScenario(on);
    expect(back.step_check).toBe(true);
    expect(scenarioOf({ ...back, step_check: false }).solver).toEqual({ time_step_ms: 2, corner_angle_deg: 30 });
  });
  it('removing every obstacle keeps an explicit empty list only if one was loaded', () => {
    const s = removeObstacle(sceneFromScenario(structuredClone(loaded)), 0);
    expect(scenarioOf(s).obstacles).toEqual([]);
    const fresh = sceneFromCaseVehicles([cv('A', 'lib-a')]);
    expect('obstacles' in scenarioOf(fresh)).toBe(false);
    expect(scenarioOf(addObstacle(fresh, { kind: 'wall', from_m: [5, -3], to_m: [5, 3] })).obstacles).toHaveLength(1);
  });
});

describe('COCA instant', () => {
  it('is read from coca.t_s, edited without losing the levels, and removed with the key when cleared', () => {
    let s = sceneFromScenario(structuredClone(loaded));
    expect(s.vehicles[0].coca_t_s).toBe(0.05);
    expect(s.vehicles[1].coca_t_s).toBeNull();
    s = patchVehicle(s, 'A', { coca_t_s: 0.08 });
    s = patchVehicle(s, 'B', { coca_t_s: 0.1 });
    let out = scenarioOf(s) as Record<string, any>;
    expect(out.vehicles[0].coca).toEqual({ t_s: 0.08, levels_g: [10, 20] });
    expect(out.vehicles[1].coca).toEqual({ t_s: 0.1 });
    s = patchVehicle(s, 'A', { coca_t_s: null });
    s = patchVehicle(s, 'B', { coca_t_s: null });
    out = scenarioOf(s) as Record<string, any>;
    expect(out.vehicles[0].coca).toEqual({ levels_g: [10, 20] });
    expect('coca' in out.vehicles[1]).toBe(false);
  });
});

describe('scene from case vehicles', () => {
  it('library vehicles by id with overrides, others inline; default name', () => {
    const s = sceneFromCaseVehicles([cv('A', 'seat-ibiza-1993', { mass_kg: 1000 }), cv('B', null)]);
    const out = scenarioOf(s) as any;
    expect(out.format).toBe('recontour-scenario/1');
    expect(out.name).toBe('scene');
    expect(out.environment).toEqual({ road_friction: 0.8 });
    expect('solver' in out).toBe(false);
    expect(out.vehicles[0]).toEqual({
      id: 'A', library: 'seat-ibiza-1993', overrides: { mass_kg: 1000 },
      position: { x_m: 0, y_m: 0, heading_deg: 0 }, velocity: { speed_kmh: 0 },
    });
    expect(out.vehicles[1].vehicle).toBe(def);
    expect('library' in out.vehicles[1]).toBe(false);
    expect(out.vehicles[1].position.x_m).toBe(8);
  });
  it('adding a case vehicle twice is a no-op', () => {
    const s = sceneFromCaseVehicles([cv('A', 'a')]);
    const t = addCaseVehicle(s, cv('B', 'b'));
    expect(t.vehicles.map((v) => v.id)).toEqual(['A', 'B']);
    expect(addCaseVehicle(t, cv('B', 'b'))).toBe(t);
  });
});

describe('sceneProblems', () => {
  it('flags out-of-range values with the field named', () => {
    let s = sceneFromCaseVehicles([cv('A', 'a')]);
    expect(sceneProblems(s)).toEqual([]);
    s = patchVehicle(s, 'A', { speed_kmh: 400 });
    s = { ...s, road_friction: -0.1 };
    expect(sceneProblems(s)).toEqual([
      'environment: Road friction must be a number between 0 and 3',
      'vehicle A: Speed must be a number between 0 and 300 km/h',
    ]);
    expect(sceneProblems(sceneFromCaseVehicles([]))).toEqual(['vehicles: the scene has no vehicle']);
  });
});
