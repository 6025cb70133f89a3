//! The `recontour-scenario/1` and `recontour-vehicle/1` contracts (docs/formats.md), as Rust types.
//!
//! Unknown keys are errors (a typo must not become a default), every optional key has its default
//! in [`crate::defaults`], and [`validate`] checks the values that the JSON types cannot express
//! (positive masses, friction in range, ...), naming the JSON path of each offence.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::InputError;

/// The scenario format this engine reads.
pub const SCENARIO_FORMAT: &str = "recontour-scenario/1";
/// The vehicle format this engine reads.
pub const VEHICLE_FORMAT: &str = "recontour-vehicle/1";

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub format: String,
    pub name: String,
    pub environment: Environment,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<Solver>,
    pub vehicles: Vec<ScenarioVehicle>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<Obstacle>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Environment {
    pub road_friction: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle_friction: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_mps2: Option<f64>,
}

/// Solver settings; every key is optional (defaults in [`crate::defaults`]).
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Solver {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_step_ms: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_time_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nodes_per_vehicle: Option<usize>,
    /// Extension: vertices whose outline turns by at least this angle are kept as nodes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner_angle_deg: Option<f64>,
    /// Extension: allowed stretch of a rod beyond its rest length (the paper's ε).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rod_tolerance_m: Option<f64>,
    /// Extension: tolerance on closing each intrusion (the paper's ε_δ).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closure_tolerance_m: Option<f64>,
    /// Extension: run the scenario again at half the time step and report how far the results
    /// move (`step_check` in the result; see `crate::stepcheck`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_check: Option<bool>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct ScenarioVehicle {
    pub id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub library: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<VehicleDef>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overrides: Option<Overrides>,
    pub position: Position,
    pub velocity: Velocity,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub wheels: Vec<WheelSetting>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub control_points: Vec<ControlPoint>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured: Option<Measured>,
    /// Extension: when and at which levels to draw the circles of constant acceleration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coca: Option<CocaRequest>,
}

/// COCA options: the instant (default: the vehicle's peak acceleration in its first impact) and
/// the acceleration levels of the circles (default 5, 10, 20, 30, 40, 60 g).
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct CocaRequest {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub levels_g: Option<Vec<f64>>,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Position {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_deg: f64,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Velocity {
    pub speed_kmh: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_rate_degs: Option<f64>,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, PartialOrd, Ord)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "snake_case")]
pub enum WheelId {
    FrontLeft,
    FrontRight,
    RearLeft,
    RearRight,
}

impl WheelId {
    pub const ALL: [WheelId; 4] = [WheelId::FrontLeft, WheelId::FrontRight, WheelId::RearLeft, WheelId::RearRight];

    /// The wheel on the other side (for mirror images).
    pub fn mirrored(self) -> WheelId {
        match self {
            WheelId::FrontLeft => WheelId::FrontRight,
            WheelId::FrontRight => WheelId::FrontLeft,
            WheelId::RearLeft => WheelId::RearRight,
            WheelId::RearRight => WheelId::RearLeft,
        }
    }
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct WheelSetting {
    pub wheel: WheelId,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steer_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub brake: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub locked: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub locked_after_impact: Option<bool>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct ControlPoint {
    pub name: String,
    pub x_m: f64,
    pub y_m: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Measured {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest: Option<Position>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crush_m: Option<Vec<f64>>,
}

/// An obstacle: rigid, of infinite mass, never deformed.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Obstacle {
    /// A wall along the segment `from → to`; the solid lies to the right of that direction.
    Wall {
        from_m: [f64; 2],
        to_m: [f64; 2],
        /// Extension: thickness of the solid behind the face (default 1 m).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        thickness_m: Option<f64>,
        /// Extension: friction between the wall and vehicles (default: `vehicle_friction`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        friction: Option<f64>,
    },
    /// A round pole, polygonised.
    Pole {
        x_m: f64,
        y_m: f64,
        diameter_m: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        friction: Option<f64>,
    },
}

/// `recontour-vehicle/1`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct VehicleDef {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<String>,
    pub id: String,
    pub make: String,
    pub model: String,
    pub years: String,
    pub class: String,
    pub mass_kg: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_inertia_kgm2: Option<f64>,
    pub length_m: f64,
    pub width_m: f64,
    pub wheelbase_m: f64,
    pub track_front_m: f64,
    pub track_rear_m: f64,
    pub front_overhang_m: f64,
    pub cg_to_front_axle_m: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contour_m: Option<Vec<[f64; 2]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contour_dxf: Option<String>,
    pub stiffness: StiffnessSet,
    pub sources: BTreeMap<String, String>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct StiffnessSet {
    pub front: ZoneStiffness,
    pub rear: ZoneStiffness,
    pub side: ZoneStiffness,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel: Option<ZoneStiffness>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner: Option<ZoneStiffness>,
}

/// Stiffness of one zone. `a_n_per_m` and `b_n_per_m2` are the Campbell coefficients; a zone may
/// instead give a measured `load_curve` (extension), and may give its unloading slope directly
/// (`unloading_n_per_m2`, extension) instead of a restitution.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct ZoneStiffness {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a_n_per_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_n_per_m2: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restitution: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tangential_ratio: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load_curve: Option<Vec<CurvePoint>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unloading_n_per_m2: Option<f64>,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct CurvePoint {
    pub crush_m: f64,
    pub force_n_per_m: f64,
}

/// Per-vehicle overrides on top of a library or inline vehicle; every key optional.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Overrides {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yaw_inertia_kgm2: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cg_to_front_axle_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<StiffnessOverrides>,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct StiffnessOverrides {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front: Option<ZoneStiffness>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rear: Option<ZoneStiffness>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub side: Option<ZoneStiffness>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel: Option<ZoneStiffness>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner: Option<ZoneStiffness>,
}

impl ZoneStiffness {
    /// This zone with every key that `o` sets replaced.
    pub fn overlaid(&self, o: &ZoneStiffness) -> ZoneStiffness {
        ZoneStiffness {
            a_n_per_m: o.a_n_per_m.or(self.a_n_per_m),
            b_n_per_m2: o.b_n_per_m2.or(self.b_n_per_m2),
            restitution: o.restitution.or(self.restitution),
            tangential_ratio: o.tangential_ratio.or(self.tangential_ratio),
            load_curve: o.load_curve.clone().or_else(|| self.load_curve.clone()),
            unloading_n_per_m2: o.unloading_n_per_m2.or(self.unloading_n_per_m2),
        }
    }
}

impl VehicleDef {
    /// The vehicle with the scenario's overrides applied.
    pub fn with_overrides(&self, o: &Overrides) -> VehicleDef {
        let mut v = self.clone();
        if let Some(m) = o.mass_kg {
            v.mass_kg = m;
        }
        if let Some(j) = o.yaw_inertia_kgm2 {
            v.yaw_inertia_kgm2 = Some(j);
        }
        if let Some(a) = o.cg_to_front_axle_m {
            v.cg_to_front_axle_m = a;
        }
        if let Some(s) = &o.stiffness {
            let lay = |base: &ZoneStiffness, o: &Option<ZoneStiffness>| match o {
                Some(o) => base.overlaid(o),
                None => base.clone(),
            };
            v.stiffness.front = lay(&v.stiffness.front, &s.front);
            v.stiffness.rear = lay(&v.stiffness.rear, &s.rear);
            v.stiffness.side = lay(&v.stiffness.side, &s.side);
            if s.wheel.is_some() {
                v.stiffness.wheel = Some(lay(&v.stiffness.wheel.clone().unwrap_or_default(), &s.wheel));
            }
            if s.corner.is_some() {
                v.stiffness.corner = Some(lay(&v.stiffness.corner.clone().unwrap_or_default(), &s.corner));
            }
        }
        v
    }
}

/// Accepts `name/1` and `name/1.<minor>`; refuses other majors with a clear message.
pub fn check_format(found: &str, expected: &str, path: &str) -> Result<(), InputError> {
    let (name, major) = expected.rsplit_once('/').unwrap_or((expected, "1"));
    let ok = match found.strip_prefix(name).and_then(|r| r.strip_prefix('/')) {
        Some(v) => v == major || v.strip_prefix(major).is_some_and(|r| r.starts_with('.')),
        None => false,
    };
    if ok {
        Ok(())
    } else {
        Err(InputError::new(path, format!("unsupported format \"{found}\"; this version reads \"{expected}\"")))
    }
}

/// The checks of an input document, collecting every problem with its path; the scenario's, the
/// impulse model's and CRASH3's inputs share them. A path is anything displayable, so that a
/// caller on a hot path (the impulse model's solve checks its input every call) can pass
/// `format_args!`, formatted only when the check fails.
pub(crate) struct Check {
    pub(crate) errors: Vec<InputError>,
}

/// The most time steps a run may take (see `validate`).
pub const MAX_STEPS: f64 = 2e6;

/// Magnitudes past which an input is refused as no road vehicle's or scene's: a thousand times
/// and more beyond any real one, so that no real case meets them, while values such as a mass
/// of 1e-300 kg or a stiffness of 1e300 N/m², which the model turns into infinities and NaN
/// (a result with `null`s, a stored run no report can read), are refused with their path.
pub(crate) mod limits {
    /// 1 kg to 1000 t.
    pub const MASS_KG: (f64, f64) = (1.0, 1e6);
    pub const YAW_INERTIA_KGM2: (f64, f64) = (0.1, 1e9);
    /// Any dimension of a vehicle, and a contour point's distance from its CG.
    pub const SIZE_M: f64 = 100.0;
    /// Where anything in a scene can be: 100,000 km from its origin, so that scenes surveyed in
    /// national-grid or UTM coordinates (northings of some 5,000 km) are read as they are.
    pub const SCENE_M: f64 = 1e8;
    pub const A_N_PER_M: f64 = 1e9;
    /// B, a load curve's slope, and (steeper by `e²` and more) an unloading slope.
    pub const B_N_PER_M2: f64 = 1e11;
    pub const UNLOADING_N_PER_M2: f64 = 1e13;
    pub const CURVE_FORCE_N_PER_M: f64 = 1e10;
    pub const CRUSH_M: f64 = 10.0;
    pub const GRAVITY_MPS2: f64 = 100.0;
}

impl Check {
    pub(crate) fn new() -> Self {
        Check { errors: Vec::new() }
    }
    pub(crate) fn finite(&mut self, path: impl std::fmt::Display, v: f64) {
        if !v.is_finite() {
            self.errors.push(InputError::new(path.to_string(), format!("expected a finite number, got {v}")));
        }
    }
    pub(crate) fn positive(&mut self, path: impl std::fmt::Display, v: f64) {
        if !(v > 0.0 && v.is_finite()) {
            self.errors.push(InputError::new(path.to_string(), format!("expected a number > 0, got {v}")));
        }
    }
    pub(crate) fn range(&mut self, path: impl std::fmt::Display, v: f64, lo: f64, hi: f64) {
        if !(v >= lo && v <= hi) {
            self.errors.push(InputError::new(path.to_string(), format!("expected a number in [{lo}, {hi}], got {v}")));
        }
    }
    pub(crate) fn positive_up_to(&mut self, path: impl std::fmt::Display, v: f64, hi: f64) {
        if !(v > 0.0 && v <= hi) {
            self.errors
                .push(InputError::new(path.to_string(), format!("expected a number > 0 and at most {hi}, got {v}")));
        }
    }
    /// A coordinate within `limit` of the origin.
    pub(crate) fn coordinate(&mut self, path: impl std::fmt::Display, v: f64, limit: f64) {
        if !(v.abs() <= limit) {
            self.errors.push(InputError::new(
                path.to_string(),
                format!("expected a coordinate within ±{limit} m of the scene's origin, got {v}"),
            ));
        }
    }
    pub(crate) fn fail(&mut self, path: impl std::fmt::Display, msg: impl Into<String>) {
        self.errors.push(InputError::new(path.to_string(), msg));
    }
}

/// Checks a vehicle definition; `path` is where it sits in its document (e.g. `vehicles[0].vehicle`).
pub fn validate_vehicle(v: &VehicleDef, path: &str) -> Vec<InputError> {
    let mut c = Check { errors: Vec::new() };
    if let Some(f) = &v.format
        && let Err(e) = check_format(f, VEHICLE_FORMAT, &format!("{path}.format"))
    {
        c.errors.push(e);
    }
    if v.id.trim().is_empty() {
        c.fail(format!("{path}.id"), "expected a non-empty vehicle id");
    }
    c.range(format!("{path}.mass_kg"), v.mass_kg, limits::MASS_KG.0, limits::MASS_KG.1);
    if let Some(j) = v.yaw_inertia_kgm2 {
        c.range(format!("{path}.yaw_inertia_kgm2"), j, limits::YAW_INERTIA_KGM2.0, limits::YAW_INERTIA_KGM2.1);
    }
    for (k, x) in [
        ("length_m", v.length_m),
        ("width_m", v.width_m),
        ("wheelbase_m", v.wheelbase_m),
        ("track_front_m", v.track_front_m),
        ("track_rear_m", v.track_rear_m),
    ] {
        c.positive_up_to(format!("{path}.{k}"), x, limits::SIZE_M);
    }
    c.finite(format!("{path}.front_overhang_m"), v.front_overhang_m);
    c.finite(format!("{path}.cg_to_front_axle_m"), v.cg_to_front_axle_m);
    if v.wheelbase_m.is_finite() && v.length_m.is_finite() && v.wheelbase_m >= v.length_m {
        c.fail(
            format!("{path}.wheelbase_m"),
            format!("wheelbase {} m must be shorter than the length {} m", v.wheelbase_m, v.length_m),
        );
    }
    if v.front_overhang_m < 0.0 || v.front_overhang_m + v.wheelbase_m > v.length_m {
        c.fail(
            format!("{path}.front_overhang_m"),
            format!(
                "front overhang {} m does not fit: overhang + wheelbase must not exceed the length",
                v.front_overhang_m
            ),
        );
    }
    if !(v.cg_to_front_axle_m >= 0.0 && v.cg_to_front_axle_m <= v.wheelbase_m) {
        c.fail(
            format!("{path}.cg_to_front_axle_m"),
            format!("expected a value between 0 and the wheelbase, got {}", v.cg_to_front_axle_m),
        );
    }
    if let Some(pts) = &v.contour_m {
        if pts.len() < 3 {
            c.fail(format!("{path}.contour_m"), format!("expected at least 3 points, got {}", pts.len()));
        }
        for (i, p) in pts.iter().enumerate() {
            if !(p[0].abs() <= limits::SIZE_M && p[1].abs() <= limits::SIZE_M) {
                c.fail(
                    format!("{path}.contour_m[{i}]"),
                    format!("expected coordinates within ±{} m of the CG", limits::SIZE_M),
                );
            }
        }
        let ring: Vec<crate::geometry::V2> = pts.iter().map(|p| crate::geometry::V2::new(p[0], p[1])).collect();
        if c.errors.is_empty()
            && ring.len() >= 3
            && !crate::geometry::point_in_polygon(crate::geometry::V2::zeros(), &ring)
        {
            c.fail(
                format!("{path}.contour_m"),
                "the contour must enclose the centre of gravity, the origin of the vehicle frame",
            );
        }
    }
    let zones: [(&str, Option<&ZoneStiffness>); 5] = [
        ("front", Some(&v.stiffness.front)),
        ("rear", Some(&v.stiffness.rear)),
        ("side", Some(&v.stiffness.side)),
        ("wheel", v.stiffness.wheel.as_ref()),
        ("corner", v.stiffness.corner.as_ref()),
    ];
    for (name, z) in zones {
        if let Some(z) = z {
            validate_zone(&mut c, z, &format!("{path}.stiffness.{name}"));
        }
    }
    c.errors
}

fn validate_zone(c: &mut Check, z: &ZoneStiffness, path: &str) {
    match &z.load_curve {
        Some(pts) => {
            if pts.len() < 2 {
                c.fail(format!("{path}.load_curve"), "expected at least two points");
            }
            if pts.first().is_some_and(|p| p.crush_m != 0.0) {
                c.fail(format!("{path}.load_curve[0].crush_m"), "the first point must be at zero crush");
            }
            for (i, w) in pts.windows(2).enumerate() {
                if !(w[1].crush_m > w[0].crush_m) {
                    c.fail(format!("{path}.load_curve[{}].crush_m", i + 1), "crush must increase from point to point");
                }
                if !(w[1].force_n_per_m >= w[0].force_n_per_m) {
                    c.fail(
                        format!("{path}.load_curve[{}].force_n_per_m", i + 1),
                        "force must not decrease with crush (a softening curve has no unique equilibrium)",
                    );
                }
            }
            for (i, p) in pts.iter().enumerate() {
                if !(p.force_n_per_m >= 0.0 && p.force_n_per_m <= limits::CURVE_FORCE_N_PER_M) {
                    c.fail(
                        format!("{path}.load_curve[{i}].force_n_per_m"),
                        format!("expected a force >= 0 and at most {} N/m", limits::CURVE_FORCE_N_PER_M),
                    );
                }
                if !(p.crush_m <= limits::CRUSH_M) {
                    c.fail(
                        format!("{path}.load_curve[{i}].crush_m"),
                        format!("expected a crush of at most {} m", limits::CRUSH_M),
                    );
                }
            }
            for (i, w) in pts.windows(2).enumerate() {
                let slope = (w[1].force_n_per_m - w[0].force_n_per_m) / (w[1].crush_m - w[0].crush_m);
                if slope > limits::B_N_PER_M2 {
                    c.fail(
                        format!("{path}.load_curve[{}]", i + 1),
                        format!("the curve rises by {slope:e} N/m² here; at most {} N/m² expected", limits::B_N_PER_M2),
                    );
                }
            }
        }
        None => {
            match z.b_n_per_m2 {
                Some(b) => {
                    c.range(format!("{path}.b_n_per_m2"), b, 0.0, limits::B_N_PER_M2);
                }
                None => c.fail(format!("{path}.b_n_per_m2"), "missing: give b_n_per_m2 (or a load_curve)"),
            }
            match z.a_n_per_m {
                Some(a) => {
                    c.range(format!("{path}.a_n_per_m"), a, 0.0, limits::A_N_PER_M);
                }
                None => c.fail(format!("{path}.a_n_per_m"), "missing: give a_n_per_m (or a load_curve)"),
            }
            if z.a_n_per_m == Some(0.0) && z.b_n_per_m2 == Some(0.0) {
                c.fail(format!("{path}.b_n_per_m2"), "a zone with A = 0 and B = 0 has no stiffness");
            }
        }
    }
    if let Some(e) = z.restitution {
        c.range(format!("{path}.restitution"), e, 0.0, 1.0);
    }
    if let Some(r) = z.tangential_ratio {
        c.range(format!("{path}.tangential_ratio"), r, 0.0, 10.0);
    }
    if let Some(k) = z.unloading_n_per_m2 {
        c.positive_up_to(format!("{path}.unloading_n_per_m2"), k, limits::UNLOADING_N_PER_M2);
    }
}

/// Checks everything about a scenario that its types cannot say.
pub fn validate(s: &Scenario) -> Result<(), Vec<InputError>> {
    let mut c = Check { errors: Vec::new() };
    if let Err(e) = check_format(&s.format, SCENARIO_FORMAT, "format") {
        c.errors.push(e);
    }
    c.range("environment.road_friction", s.environment.road_friction, 0.0, 3.0);
    if let Some(mu) = s.environment.vehicle_friction {
        c.range("environment.vehicle_friction", mu, 0.0, 3.0);
    }
    if let Some(g) = s.environment.gravity_mps2 {
        c.positive_up_to("environment.gravity_mps2", g, limits::GRAVITY_MPS2);
    }
    if let Some(sol) = &s.solver {
        if let Some(dt) = sol.time_step_ms {
            c.range("solver.time_step_ms", dt, 0.01, 50.0);
            // The check runs at half the step, which must be a step of its own (before the run,
            // not after it).
            if sol.step_check == Some(true) && (0.01..0.02).contains(&dt) {
                c.fail(
                    "solver.step_check",
                    format!(
                        "the check runs at half the time step, {} ms, below the smallest step of 0.01 ms",
                        dt / 2.0
                    ),
                );
            }
        }
        if let Some(t) = sol.max_time_s {
            c.range("solver.max_time_s", t, 0.001, 600.0);
        }
        // A bound on the run's length (and on its history's memory: 600 s at 0.01 ms would be
        // 60 million steps, some 50 GB of history), far above any real run-out at any real step.
        let dt = sol.time_step_ms.unwrap_or(crate::defaults::TIME_STEP_MS);
        let t = sol.max_time_s.unwrap_or(crate::defaults::MAX_TIME_S);
        let steps = t * 1000.0 / dt * if sol.step_check == Some(true) { 2.0 } else { 1.0 };
        if steps > MAX_STEPS {
            c.fail(
                "solver.max_time_s",
                format!(
                    "{t} s at {dt} ms{} are {steps:.0} steps, more than {MAX_STEPS:.0}: shorten max_time_s or \
                     lengthen time_step_ms",
                    if sol.step_check == Some(true) { " (halved by the step check)" } else { "" }
                ),
            );
        }
        if let Some(n) = sol.nodes_per_vehicle
            && !(8..=2000).contains(&n)
        {
            c.fail("solver.nodes_per_vehicle", format!("expected an integer in [8, 2000], got {n}"));
        }
        if let Some(a) = sol.corner_angle_deg {
            c.range("solver.corner_angle_deg", a, 1.0, 179.0);
        }
        if let Some(e) = sol.rod_tolerance_m {
            c.range("solver.rod_tolerance_m", e, 1e-9, 0.1);
        }
        if let Some(e) = sol.closure_tolerance_m {
            c.range("solver.closure_tolerance_m", e, 1e-12, 0.01);
        }
    }
    if s.vehicles.is_empty() {
        c.fail("vehicles", "expected at least one vehicle");
    }
    let mut seen = std::collections::BTreeSet::new();
    for (i, v) in s.vehicles.iter().enumerate() {
        let p = format!("vehicles[{i}]");
        if v.id.trim().is_empty() {
            c.fail(format!("{p}.id"), "expected a non-empty id");
        } else if !seen.insert(v.id.clone()) {
            c.fail(format!("{p}.id"), format!("duplicate vehicle id \"{}\"", v.id));
        }
        match (&v.library, &v.vehicle) {
            (Some(_), Some(_)) => c.fail(&p, "give exactly one of \"library\" and \"vehicle\", not both"),
            (None, None) => c.fail(&p, "give exactly one of \"library\" and \"vehicle\""),
            (None, Some(def)) => c.errors.extend(validate_vehicle(def, &format!("{p}.vehicle"))),
            (Some(_), None) => {}
        }
        if let Some(o) = &v.overrides {
            if let Some(m) = o.mass_kg {
                c.range(format!("{p}.overrides.mass_kg"), m, limits::MASS_KG.0, limits::MASS_KG.1);
            }
            if let Some(j) = o.yaw_inertia_kgm2 {
                let (lo, hi) = limits::YAW_INERTIA_KGM2;
                c.range(format!("{p}.overrides.yaw_inertia_kgm2"), j, lo, hi);
            }
        }
        c.coordinate(format!("{p}.position.x_m"), v.position.x_m, limits::SCENE_M);
        c.coordinate(format!("{p}.position.y_m"), v.position.y_m, limits::SCENE_M);
        c.finite(format!("{p}.position.heading_deg"), v.position.heading_deg);
        c.range(format!("{p}.velocity.speed_kmh"), v.velocity.speed_kmh, 0.0, 500.0);
        if let Some(d) = v.velocity.direction_deg {
            c.finite(format!("{p}.velocity.direction_deg"), d);
        }
        if let Some(w) = v.velocity.yaw_rate_degs {
            c.range(format!("{p}.velocity.yaw_rate_degs"), w, -2000.0, 2000.0);
        }
        let mut wheels = std::collections::BTreeSet::new();
        for (k, w) in v.wheels.iter().enumerate() {
            let wp = format!("{p}.wheels[{k}]");
            if !wheels.insert(w.wheel) {
                c.fail(format!("{wp}.wheel"), "this wheel is listed twice");
            }
            if let Some(st) = w.steer_deg {
                c.range(format!("{wp}.steer_deg"), st, -60.0, 60.0);
            }
            if let Some(b) = w.brake {
                c.range(format!("{wp}.brake"), b, 0.0, 1.0);
            }
        }
        for (k, cp) in v.control_points.iter().enumerate() {
            c.coordinate(format!("{p}.control_points[{k}].x_m"), cp.x_m, limits::SCENE_M);
            c.coordinate(format!("{p}.control_points[{k}].y_m"), cp.y_m, limits::SCENE_M);
        }
        if let Some(cr) = &v.coca {
            if let Some(t) = cr.t_s {
                c.range(format!("{p}.coca.t_s"), t, 0.0, 600.0);
            }
            for (k, l) in cr.levels_g.iter().flatten().enumerate() {
                c.positive(format!("{p}.coca.levels_g[{k}]"), *l);
            }
        }
        if let Some(m) = &v.measured
            && let Some(cr) = &m.crush_m
            && ![2usize, 4, 6].contains(&cr.len())
        {
            c.fail(format!("{p}.measured.crush_m"), format!("expected 2, 4 or 6 stations, got {}", cr.len()));
        }
        if let Some(cr) = v.measured.as_ref().and_then(|m| m.crush_m.as_ref()) {
            for (k, x) in cr.iter().enumerate() {
                c.range(format!("{p}.measured.crush_m[{k}]"), *x, 0.0, limits::CRUSH_M);
            }
        }
    }
    for (i, o) in s.obstacles.iter().enumerate() {
        let p = format!("obstacles[{i}]");
        match o {
            Obstacle::Wall { from_m, to_m, thickness_m, friction } => {
                for (name, end) in [("from_m", from_m), ("to_m", to_m)] {
                    for (k, x) in end.iter().enumerate() {
                        c.coordinate(format!("{p}.{name}[{k}]"), *x, limits::SCENE_M);
                    }
                }
                let len = ((to_m[0] - from_m[0]).powi(2) + (to_m[1] - from_m[1]).powi(2)).sqrt();
                if !(len > 1e-3) {
                    c.fail(format!("{p}.to_m"), "a wall needs two distinct end points");
                }
                if let Some(t) = thickness_m {
                    c.positive_up_to(format!("{p}.thickness_m"), *t, limits::SIZE_M);
                }
                if let Some(mu) = friction {
                    c.range(format!("{p}.friction"), *mu, 0.0, 3.0);
                }
            }
            Obstacle::Pole { x_m, y_m, diameter_m, friction } => {
                c.coordinate(format!("{p}.x_m"), *x_m, limits::SCENE_M);
                c.coordinate(format!("{p}.y_m"), *y_m, limits::SCENE_M);
                c.range(format!("{p}.diameter_m"), *diameter_m, 0.01, 20.0);
                if let Some(mu) = friction {
                    c.range(format!("{p}.friction"), *mu, 0.0, 3.0);
                }
            }
        }
    }
    if c.errors.is_empty() { Ok(()) } else { Err(c.errors) }
}
