//! Builders shared by the cross-crate tests: synthetic test bodies and scenarios.
#![allow(dead_code)]

pub mod cli;
pub mod pair;

use std::collections::BTreeMap;

use recontour_engine::scenario::{
    Environment, Position, Scenario, ScenarioVehicle, Solver, StiffnessSet, VehicleDef, Velocity, ZoneStiffness,
};

#[allow(clippy::too_many_arguments)]
/// A rectangular test body `length × width` with the CG at its centre and the same Campbell law on
/// every face.
pub fn box_body(
    id: &str,
    mass: f64,
    length: f64,
    width: f64,
    a: f64,
    b: f64,
    restitution: f64,
    tangential: f64,
) -> VehicleDef {
    let z = ZoneStiffness {
        a_n_per_m: Some(a),
        b_n_per_m2: Some(b),
        restitution: Some(restitution),
        tangential_ratio: Some(tangential),
        ..Default::default()
    };
    let (hl, hw) = (0.5 * length, 0.5 * width);
    let mut sources = BTreeMap::new();
    sources.insert("all".to_string(), "synthetic test body for a closed-form case".to_string());
    VehicleDef {
        format: None,
        id: id.into(),
        make: "Test".into(),
        model: "Box".into(),
        years: "-".into(),
        class: "test body".into(),
        mass_kg: mass,
        yaw_inertia_kgm2: Some(mass * (length * length + width * width) / 12.0),
        length_m: length,
        width_m: width,
        wheelbase_m: 0.6 * length,
        track_front_m: 0.85 * width,
        track_rear_m: 0.85 * width,
        front_overhang_m: 0.2 * length,
        cg_to_front_axle_m: 0.3 * length,
        contour_m: Some(vec![[hl, -hw], [hl, hw], [-hl, hw], [-hl, -hw]]),
        contour_dxf: None,
        stiffness: StiffnessSet { front: z.clone(), rear: z.clone(), side: z, wheel: None, corner: None },
        sources,
    }
}

/// [`box_body`] whose front and rear faces resist shear (`tangential_ratio` 0.5, which keeps a
/// face from sliding sideways) but whose corners and sides do not: a corner's side half-edge, and
/// side nodes dragged back by the rods once the crush passes them, would otherwise add shear
/// stiffness to a frontal push, and the closed forms need the front to be exactly `B · width`.
pub fn box_body_exact(id: &str, mass: f64, length: f64, width: f64, a: f64, b: f64, restitution: f64) -> VehicleDef {
    let mut d = box_body(id, mass, length, width, a, b, restitution, 0.5);
    let no_shear = ZoneStiffness { tangential_ratio: Some(0.0), ..d.stiffness.front.clone() };
    d.stiffness.corner = Some(no_shear.clone());
    d.stiffness.side = no_shear;
    d
}

pub fn placed(id: &str, def: VehicleDef, x: f64, y: f64, heading_deg: f64, speed_kmh: f64) -> ScenarioVehicle {
    ScenarioVehicle {
        id: id.into(),
        library: None,
        vehicle: Some(def),
        overrides: None,
        position: Position { x_m: x, y_m: y, heading_deg },
        velocity: Velocity { speed_kmh, direction_deg: None, yaw_rate_degs: None },
        wheels: Vec::new(),
        control_points: Vec::new(),
        measured: None,
        coca: None,
    }
}

pub fn scenario(
    name: &str,
    vehicles: Vec<ScenarioVehicle>,
    dt_ms: f64,
    nodes: usize,
    vehicle_friction: f64,
) -> Scenario {
    Scenario {
        format: "recontour-scenario/1".into(),
        name: name.into(),
        environment: Environment { road_friction: 0.0, vehicle_friction: Some(vehicle_friction), gravity_mps2: None },
        solver: Some(Solver { time_step_ms: Some(dt_ms), nodes_per_vehicle: Some(nodes), ..Default::default() }),
        vehicles,
        obstacles: Vec::new(),
    }
}

/// The oblique offset example shipped with the project.
pub fn oblique_example() -> Scenario {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/oblique-offset.json"))
        .expect("example present");
    recontour_engine::json::parse_scenario(&text).expect("example is valid")
}

pub fn run(s: &Scenario) -> recontour_engine::SimResult {
    recontour_engine::simulate(s, &recontour_engine::RunOptions::default(), &mut recontour_engine::NoObserver)
        .expect("simulation runs")
}

pub const KMH: f64 = 3.6;
