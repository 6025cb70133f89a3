//! The `recontour-result/1` contract (docs/formats.md) as Rust types.
//!
//! Keys beyond the published contract are extensions, documented in docs/formats.md; none changes
//! the meaning of a published key.

use serde::{Deserialize, Serialize};

pub const RESULT_FORMAT: &str = "recontour-result/1";

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct SimResult {
    pub format: String,
    pub engine: EngineInfo,
    pub scenario_sha256: String,
    pub settings: Settings,
    /// The first impact (first contact to the first step without any contact); `null` if the
    /// bodies never touched.
    pub impact: Option<ImpactSummary>,
    pub vehicles: Vec<VehicleResult>,
    pub total_deformation_energy_j: f64,
    pub balances: Balances,
    /// Extension: every contact episode, the first included.
    pub impacts: Vec<ImpactSummary>,
    /// Extension: how the numerics went.
    pub diagnostics: Diagnostics,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub history: Option<History>,
    /// Extension: the same scenario at half the time step, when `solver.step_check` asked for it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step_check: Option<StepCheck>,
}

/// Extension: how far the results move at half the time step ([`crate::stepcheck`]).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct StepCheck {
    /// The check run's time step.
    pub time_step_ms: f64,
    pub vehicles: Vec<StepCheckVehicle>,
    /// Largest absolute changes over the vehicles (rest: over those that stopped in both runs).
    pub max_delta_v_change_kmh: f64,
    pub max_rest_shift_m: f64,
    pub max_rest_heading_change_deg: f64,
    pub limits: StepCheckLimits,
    /// Every change within its limit, and every vehicle at rest in both runs or in neither.
    pub within_limits: bool,
}

/// One vehicle at half the time step, and its changes (check run minus this run).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct StepCheckVehicle {
    pub id: String,
    pub delta_v_kmh: f64,
    pub delta_v_change_kmh: f64,
    pub vf_change_kmh: f64,
    pub deformation_energy_change_j: f64,
    pub max_crush_change_m: f64,
    /// Rest at half the time step.
    pub rest: Option<Rest>,
    /// Distance between the two rest positions, and the change of rest heading (wrapped to
    /// (-180, 180]); `null` unless the vehicle came to rest in both runs.
    pub rest_shift_m: Option<f64>,
    pub rest_heading_change_deg: Option<f64>,
    /// Whether the vehicle came to rest in both runs or in neither.
    pub rest_state_agrees: bool,
}

/// The largest changes that still count as converged (see `crate::defaults`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct StepCheckLimits {
    pub delta_v_kmh: f64,
    pub rest_m: f64,
    pub rest_heading_deg: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct EngineInfo {
    pub name: String,
    pub version: String,
}

/// Every setting that shaped the run, given or defaulted.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Settings {
    pub time_step_ms: f64,
    pub max_time_s: f64,
    pub nodes_per_vehicle: usize,
    pub road_friction: f64,
    pub vehicle_friction: f64,
    pub gravity_mps2: f64,
    pub corner_angle_deg: f64,
    pub rod_tolerance_m: f64,
    pub closure_tolerance_m: f64,
    pub default_restitution: f64,
    pub default_tangential_ratio: f64,
    pub threshold_ramp_m: f64,
    pub min_restitution: f64,
    pub friction_regularisation_mps: f64,
    pub cornering_coefficient_per_rad: f64,
    pub rolling_resistance: f64,
    pub tyre_slip_regularisation_mps: f64,
    pub rest_speed_mps: f64,
    pub rest_yaw_rate_degs: f64,
    pub impact_centre: String,
    pub impact_plane: String,
    pub integrator: String,
    /// Whether the run was checked at half its time step (`solver.step_check`; absent, false, in
    /// results written before it existed).
    #[serde(default)]
    pub step_check: bool,
    /// Per vehicle: the mass and yaw inertia used, and whether the inertia was estimated.
    pub vehicles: Vec<VehicleSettings>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct VehicleSettings {
    pub id: String,
    pub mass_kg: f64,
    pub yaw_inertia_kgm2: f64,
    pub yaw_inertia_source: String,
    pub contour_source: String,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct ImpactSummary {
    pub start_s: f64,
    pub end_s: f64,
    pub max_intrusion_s: f64,
    /// Extension: ids of the bodies in contact during the episode (obstacles as `obstacle:<index>`).
    pub bodies: Vec<String>,
    /// Extension: the impulse-weighted impact centre (global) and contact plane (its tangent,
    /// degrees from +X) over the episode: what an impulse–momentum model needs as its point of
    /// impact and contact plane.
    pub point_m: Option<[f64; 2]>,
    pub plane_deg: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct VehicleResult {
    pub id: String,
    pub vs_kmh: f64,
    pub vf_kmh: f64,
    pub delta_v_kmh: f64,
    pub delta_v_x_kmh: f64,
    pub delta_v_y_kmh: f64,
    /// Direction the impact force came from, degrees counter-clockwise from the vehicle's +x at
    /// impact start (0 = from ahead, 90 = from the left); `null` if the vehicle was not hit.
    pub pdof_deg: Option<f64>,
    pub pdof_clock: Option<u8>,
    pub yaw_rate_before_degs: f64,
    pub yaw_rate_after_degs: f64,
    pub deformation_energy_j: f64,
    pub ees_kmh: f64,
    pub peak_accel_g: f64,
    pub mean_accel_g: f64,
    pub max_crush_m: f64,
    pub residual_crush_m: f64,
    pub crush_profile_m: Vec<f64>,
    /// Extension: the face the crush profile was taken on and the span it covers.
    pub crush_face: Option<String>,
    pub crush_width_m: f64,
    pub crush_offset_m: f64,
    pub contour_max_intrusion_m: Vec<[f64; 2]>,
    pub contour_final_m: Vec<[f64; 2]>,
    /// Extension: the undeformed (resampled) contour and each node's zone.
    pub contour_undeformed_m: Vec<[f64; 2]>,
    pub zones: Vec<String>,
    /// Where the vehicle came to rest; `null` if it was still moving at `max_time_s` (or the road
    /// has no friction, so there is no run-out).
    pub rest: Option<Rest>,
    /// Extension: where the vehicle is when the run ends: its rest position if it stopped, else
    /// where it was at the last step (`t_s`). A backward fit uses it to tell how far off a run
    /// that did not stop is. `null` only in results written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<Rest>,
    /// Extension: computed rest minus measured rest (`measured.rest`), when both exist.
    pub rest_error: Option<RestError>,
    pub control_points: Vec<ControlPointResult>,
    /// Extension: circles of constant acceleration (see `crate::kinematics`); `null` if the
    /// vehicle was never hit and no instant was asked for.
    pub coca: Option<crate::kinematics::Coca>,
    /// Extension: the vehicle's first contact episode, `null` if it had none.
    pub impact_start_s: Option<f64>,
    pub impact_end_s: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Rest {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_deg: f64,
    pub t_s: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct RestError {
    pub distance_m: f64,
    pub dx_m: f64,
    pub dy_m: f64,
    /// Computed minus measured heading, wrapped to (-180, 180].
    pub heading_deg: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct ControlPointResult {
    pub name: String,
    /// Over the vehicle's first impact (from its first contact to its separation).
    pub delta_v_kmh: f64,
    pub peak_accel_g: f64,
    /// Extension: delta-V over the impact's duration, and the time of the peak.
    pub mean_accel_g: f64,
    pub peak_accel_t_s: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Balances {
    /// Largest change of the vehicles' total linear momentum not explained by external (tyre,
    /// obstacle) impulses, over all steps, relative to `Σ m|v|` at the start.
    pub momentum_residual_rel: f64,
    /// `(KE0 - KE - Ed - W_friction - W_tyre) / KE0` at the end of the run.
    pub energy_residual_rel: f64,
    /// Extension: the same for angular momentum about the origin, relative to `Σ (m|r||v| + J|ω|)`.
    pub angular_momentum_residual_rel: f64,
    /// Extension: the terms of the energy balance.
    pub kinetic_initial_j: f64,
    pub kinetic_final_j: f64,
    pub deformation_j: f64,
    pub friction_j: f64,
    pub tyre_j: f64,
    pub residual_j: f64,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Diagnostics {
    pub steps: usize,
    pub contact_steps: usize,
    pub sliding_contact_steps: usize,
    pub max_links: usize,
    pub max_force_iterations: usize,
    pub unconverged_steps: usize,
    pub max_closure_residual_m: f64,
    pub max_rod_stretch_m: f64,
    /// Steps repeated shorter to end where a contact's closing speed crosses zero.
    pub shortened_steps: usize,
    /// Always 0. It counted extra force solves for nodes left inside a deformed outline, which
    /// the engine no longer takes (see [`crate::contact`]); kept so that scripts reading it go on
    /// working.
    pub contact_rounds: usize,
    /// Newton iterations and line-search energy evaluations of all force solves.
    pub newton_iterations: usize,
    pub line_search_evaluations: usize,
    /// Steps shortened while a contact unloads.
    pub unloading_substeps: usize,
    pub warnings: Vec<String>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct History {
    pub t_s: Vec<f64>,
    pub vehicles: Vec<VehicleHistory>,
    /// Extension: deformed contours (vehicle frame) at every step where a contour changed.
    pub frames: Vec<Frame>,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct VehicleHistory {
    pub x_m: Vec<f64>,
    pub y_m: Vec<f64>,
    pub heading_deg: Vec<f64>,
    pub speed_kmh: Vec<f64>,
    pub yaw_rate_degs: Vec<f64>,
    pub accel_g: Vec<f64>,
    /// Extension: the time histories of the vehicle's control points.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub control_points: Vec<ControlPointHistory>,
}

/// Speed, acceleration and delta-V (from the vehicle's first contact; zero before it) of a
/// control point at every step.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct ControlPointHistory {
    pub name: String,
    pub speed_kmh: Vec<f64>,
    pub accel_g: Vec<f64>,
    pub delta_v_kmh: Vec<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Frame {
    pub t_s: f64,
    pub contours_m: Vec<Vec<[f64; 2]>>,
}
