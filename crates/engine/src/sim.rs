//! The time loop: move, find contacts, solve forces, update the bodies, account, report.
//!
//! One step of length `dt` (velocity Verlet: the paper's eqs. 10–11 applied as two half kicks around
//! the move, second-order accurate at one force solve per step):
//! 1. every reference body takes half the last step's impulse and moves rigidly;
//! 2. contours that carried load in the previous step relax to their unloaded shape (the springs
//!    unload along their unloading lines, keeping their permanent set); that shape depends on the
//!    spring laws only, so it is solved again only after a spring reached a new largest crush or
//!    shear (in a long sliding contact most steps reuse it);
//! 3. contacts between the relaxed outlines are found ([`crate::contact`]);
//! 4. the pair forces that close every intrusion are solved for, with all contacts of the step in
//!    one problem ([`crate::forces`]);
//! 5. the new forces give the second half kick, each acting at the node where it is applied;
//! 6. each spring's history is updated (its permanent set follows), and the spring work, the
//!    friction work between the bodies and the balances are accounted.
//!
//! Detecting contact on the *relaxed* outlines is what lets an impact rebound: while the bodies
//! separate, the elastic part of the crush keeps the outlines overlapping and the unloading
//! springs push the bodies apart until only the permanent set is left.
//!
//! **Step control.** Loading is slow (a quarter period of tens of milliseconds) but unloading is
//! `1/e` times faster, because the unloading line is steeper. A fixed step would keep the full
//! force of maximum crush on the bodies for whatever remains of the step in which the approach
//! turns round, and for small restitution that alone doubles the rebound. So the step in which a
//! contact's closing speed changes sign is repeated, shortened to end where the speed crosses
//! zero, and while a contact separates the step is cut to a tenth of the estimated unloading
//! quarter period (from the unloading stiffness of the loaded springs and the effective mass at
//! the impact centre). Everything else runs at the given `time_step_ms`.
//!
//! **Rest.** With tyres the run goes on until every vehicle is at rest: below [`REST_SPEED_MPS`]
//! and [`REST_YAW_DEGS`] out of contact, static friction takes the last of the motion. Vehicles
//! that end pressed together (or against an obstacle) come to rest together once every one in
//! contact is below those speeds and its tyres hold its contact force and moment
//! ([`tyres::holds_push`]); their final contours are the permanent shapes, as after the wrecks
//! are parted, and the elastic energy still in the contact (under a force within the grip: 0.5 J
//! in the sample below) is left in the energy residual. Without this the pair crawled on under the
//! regularised tyre forces for seconds of contact steps: one Monte Carlo sample of the example
//! came to rest 2.5 s later and 12 mm further, both cars under 1 mm/s for its last second.
//! By the same grip a vehicle at rest stays at rest while another pushes it with less than its
//! tyres hold (the ground takes the contact's impulse, booked as external like the tyres'), and
//! moves off when the push exceeds it. Before, any touch woke it, and its regularised tyre forces,
//! which fade with the speed, let the other car push it along until it stopped again, from one
//! step to the next: in 29 % of 2,000 Monte Carlo samples of the example a car was woken so, in
//! 3 % ten times or more, and where it happened the rest positions hung on which steps it did.
//! What the tyres hold is the push's force and its moment about the CG together, each wheel
//! within its friction circle: checked against `road_friction · m · g` alone, 135 of those
//! 2,000 samples held a car at some step against a push at its corner beyond its grip.

use crate::contact::{self, BodyView, Contact};
use crate::contour::{Face, Zone};
use crate::defaults;
use crate::equilibrium::{Springs, Workspace, spring_potential};
use crate::error::{InputError, SimError};
use crate::forces::{self, Entry, VehicleSolve};
use crate::geometry::{Aabb, OrientedBox, V2, cross, nearest_edge, perp, point_in_polygon, rotate};
use crate::kinematics;
use crate::law::Branch;
use crate::law::{self, SpringBranches, SpringHistory};
use crate::model::{ModelSettings, ObstacleModel, VehicleModel};
use crate::result::*;
use crate::scenario::{Obstacle, Scenario, VehicleDef, validate, validate_vehicle};
use crate::tyres::{self, Wheel};

/// What the caller wants besides the summary.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Include time histories and deformation frames in the result.
    pub history: bool,
}

/// Where a run is, reported after every step.
#[derive(Clone, Copy, Debug, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Progress {
    pub step: usize,
    pub t_s: f64,
    pub max_time_s: f64,
    pub in_contact: bool,
    /// Whether this is the re-run at half the time step (`solver.step_check`).
    pub step_check: bool,
}

/// Follows a run; returning `false` cancels it.
pub trait Observer {
    fn progress(&mut self, p: &Progress) -> bool;
}

/// An observer that never cancels.
pub struct NoObserver;

impl Observer for NoObserver {
    fn progress(&mut self, _: &Progress) -> bool {
        true
    }
}

impl<F: FnMut(&Progress) -> bool> Observer for F {
    fn progress(&mut self, p: &Progress) -> bool {
        self(p)
    }
}

const KMH: f64 = 3.6;

/// Approach per time step beyond which a run warns: a contact is then met and resolved in a
/// few steps, and at many times this (a vehicle's width per step) bodies can pass through each
/// other between two steps without ever being found in contact.
const COARSE_APPROACH_M: f64 = 0.25;

/// Warnings for pairs of vehicles (and vehicles with obstacles) whose initial closing speed moves
/// them more than [`COARSE_APPROACH_M`] towards each other in one time step.
fn coarse_step_warnings(vr: &[VehicleRun], s: &Scenario, dt: f64, obstacles: bool) -> Vec<String> {
    let mut out = Vec::new();
    let advice = "the contact is resolved in few steps, and bodies can pass through each other within one; \
                  check the run at half the step (solver.step_check) or take a smaller time_step_ms";
    for i in 0..vr.len() {
        for j in i + 1..vr.len() {
            let (d, dv) = (vr[j].pos - vr[i].pos, vr[j].vel - vr[i].vel);
            let closing = if d.norm() > 0.0 { -dv.dot(&d) / d.norm() } else { dv.norm() };
            if closing * dt > COARSE_APPROACH_M {
                out.push(format!(
                    "vehicles \"{}\" and \"{}\" close at {:.0} km/h, {:.2} m per time step of {} ms: {advice}",
                    s.vehicles[i].id,
                    s.vehicles[j].id,
                    closing * KMH,
                    closing * dt,
                    dt * 1000.0
                ));
            }
        }
        if obstacles && vr[i].vel.norm() * dt > COARSE_APPROACH_M {
            out.push(format!(
                "vehicle \"{}\" moves {:.2} m per time step of {} ms in a scene with obstacles: {advice}",
                s.vehicles[i].id,
                vr[i].vel.norm() * dt,
                dt * 1000.0
            ));
        }
    }
    out
}

/// A warning, once per vehicle, when a vehicle within a step's reach of an obstacle closes on it
/// by more than half its depth (wall thickness, pole diameter) in one step: contact is found from the nodes
/// inside an obstacle at the end of a step, so such a step can carry a node through it unseen
/// (a car at 80 km/h passed a 0.1 m wall at 5 ms with a delta-V of 1.4 km/h), and a node caught
/// half-way is pushed out on the wrong side. The initial coarse-step warning cannot see this: it
/// uses the start's speeds and a fixed 0.25 m.
fn tunnelling_warnings(
    vr: &[VehicleRun],
    models: &[VehicleModel],
    ids: &[&str],
    obstacles: &[ObstacleModel],
    h: f64,
    warned: &mut [bool],
) -> Vec<String> {
    let mut out = Vec::new();
    for (i, (v, m)) in vr.iter().zip(models).enumerate() {
        if warned[i] {
            continue;
        }
        // Per obstacle: how fast the contour closes on it (the CG's speed towards the obstacle's
        // nearest point, and the turning at the contour's radius), and whether it can reach it
        // within the step. A car driving away from a wall, or along it, is not warned about; one
        // whose CG is already inside closes at its whole speed.
        let closing = |o: &ObstacleModel| -> Option<f64> {
            let inside = o.bbox.contains(v.pos) && point_in_polygon(v.pos, &o.points);
            let (dist, towards) = if inside {
                (0.0, v.vel.norm())
            } else {
                let n = o.points.len();
                let (k, dist) = nearest_edge(v.pos, &o.points);
                let (a, e) = (o.points[k], o.points[(k + 1) % n] - o.points[k]);
                let q = a + e * ((v.pos - a).dot(&e) / e.norm_squared().max(1e-300)).clamp(0.0, 1.0);
                (dist, if dist > 0.0 { v.vel.dot(&((q - v.pos) / dist)).max(0.0) } else { v.vel.norm() })
            };
            let speed = towards + v.omega.abs() * m.radius_m;
            (dist <= m.radius_m + speed * h && speed * h > 0.5 * o.depth_m).then_some(speed)
        };
        if let Some((o, speed)) = obstacles
            .iter()
            .filter_map(|o| closing(o).map(|c| (o, c)))
            .min_by(|a, b| a.0.depth_m.total_cmp(&b.0.depth_m))
        {
            warned[i] = true;
            // The step that would not warn, rounded down (2.25 ms is "below 2.2 ms").
            let limit_ms = 0.5 * o.depth_m / speed * 1000.0;
            let limit = if limit_ms >= 0.1 {
                format!("{:.1}", (limit_ms * 10.0).floor() / 10.0)
            } else {
                format!("{:.3}", (limit_ms * 1000.0).floor() / 1000.0)
            };
            out.push(format!(
                "vehicle \"{}\" closes {:.2} m on an obstacle {:.2} m deep (a wall's thickness_m, a pole's \
                 diameter_m) in one time step of {} ms: its contour can pass through the obstacle, or be caught in it, \
                 between two steps; take a time_step_ms below {limit} ms, or a thicker wall where its back does not \
                 matter",
                ids[i],
                speed * h,
                o.depth_m,
                h * 1000.0,
            ));
        }
    }
    out
}

/// The first vehicle whose state is no longer finite. The scenario's limits keep every real case
/// far from that, so this is the last guard that a result never carries NaN or infinities (which
/// its JSON would write as `null`, and a stored run with them could not be read back).
fn first_broken(vr: &[VehicleRun]) -> Option<usize> {
    vr.iter().position(|v| {
        ![v.pos.x, v.pos.y, v.heading, v.vel.x, v.vel.y, v.omega, v.energy, v.spring_work].iter().all(|x| x.is_finite())
    })
}

/// A vehicle's physical state during a run (cloned to repeat a step).
#[derive(Clone)]
struct VehicleRun {
    pos: V2,
    heading: f64,
    vel: V2,
    omega: f64,
    /// Displacements at the end of the last step (loaded if it was in contact).
    u: Vec<V2>,
    /// Relaxed displacements used for contact detection in the current step.
    u_rel: Vec<V2>,
    /// The largest of them, metres: every step asks which bodies are near (twice), and taking
    /// the maximum over the contour each time cost 1.3 % of the example's run-out.
    u_rel_max_m: f64,
    /// Whether `u_rel` is already the relaxed shape under the current `branches`. The relaxed
    /// shape is the unique minimiser of the contour's energy with no load, so it depends on the
    /// spring laws only, not on the loaded shape it is reached from: while a contact goes on
    /// without any spring reaching a new largest crush or shear, it need not be solved again.
    relaxed_current: bool,
    history: Vec<SpringHistory>,
    /// Bumped whenever `history` (and so `branches`) changes: a saved state whose version
    /// matches already holds the same two (the largest part of the state) and need not copy them.
    history_version: u64,
    /// The spring laws of the next step, from `history` (kept up to date spring by spring: a
    /// step changes the history of the few springs that reached a new largest crush or shear).
    branches: Vec<SpringBranches>,
    loaded: bool,
    /// Spring energy of `u` under `branches`, kept up to date with both (the spring work of a
    /// step is the difference of two such energies; summing every spring anew cost 4 % of a run).
    energy: f64,
    spring_work: f64,
    max_crush: f64,
    /// Link force carried by each node at the end of the last step (a starting guess).
    node_force: Vec<f64>,
    /// Whether the vehicle has had its first contact (locks `locked_after_impact` wheels).
    impacted: bool,
    /// At rest: no tyre forces are computed and it stays put until something hits it.
    at_rest: bool,
    /// Contact force and moment at the end of the last step (for the next half kick).
    force: V2,
    moment: f64,
}

impl VehicleRun {
    /// `dst = self.clone()` into `dst`'s buffers: most steps of a run-out save the state in case
    /// they must be repeated, and allocating a copy each time cost a tenth of the run.
    /// (Destructured, so that a new field cannot be forgotten here.) All but `branches`: they
    /// follow from `history`, and a saved state is seldom taken back, so [`restore`] derives them
    /// again instead (copying them after every step in contact cost 1 % of the example's run-out).
    fn save_into(&self, dst: &mut VehicleRun) {
        let VehicleRun {
            pos,
            heading,
            vel,
            omega,
            u,
            u_rel,
            u_rel_max_m,
            relaxed_current,
            history,
            history_version,
            branches: _,
            loaded,
            energy,
            spring_work,
            max_crush,
            node_force,
            impacted,
            at_rest,
            force,
            moment,
        } = self;
        (dst.pos, dst.heading, dst.vel, dst.omega) = (*pos, *heading, *vel, *omega);
        dst.u.clone_from(u);
        dst.u_rel.clone_from(u_rel);
        dst.u_rel_max_m = *u_rel_max_m;
        dst.relaxed_current = *relaxed_current;
        if dst.history_version != *history_version || dst.history.len() != history.len() {
            dst.history.clone_from(history);
            dst.history_version = *history_version;
        }
        (dst.loaded, dst.energy, dst.spring_work, dst.max_crush) = (*loaded, *energy, *spring_work, *max_crush);
        dst.node_force.clone_from(node_force);
        (dst.impacted, dst.at_rest, dst.force, dst.moment) = (*impacted, *at_rest, *force, *moment);
    }
}

/// What is reported per vehicle, gathered from accepted steps.
#[derive(Default)]
struct VehicleLog {
    episodes: Vec<Episode>,
    open: Option<Episode>,
    contour_max: Option<Vec<V2>>,
    /// When the vehicle last came to rest (cleared when something moves it again).
    rest_t: Option<f64>,
    /// The step of peak acceleration in the first impact, and the one nearest a requested time.
    peak_sample: Option<Sample>,
    asked_sample: Option<Sample>,
    points: Vec<PointLog>,
}

/// The reference body's motion over one step: CG acceleration (vehicle frame), angular
/// acceleration and yaw rate at its end.
#[derive(Clone, Copy, Debug)]
struct Sample {
    t: f64,
    accel: V2,
    alpha: f64,
    omega: f64,
}

/// A control point over the first impact.
#[derive(Default)]
struct PointLog {
    name: String,
    r: V2,
    v_start: Option<V2>,
    v_end: V2,
    peak: f64,
    peak_t: Option<f64>,
}

#[derive(Clone, Debug)]
struct Episode {
    start_s: f64,
    end_s: f64,
    heading0: f64,
    v0: V2,
    omega0: f64,
    v1: V2,
    omega1: f64,
    impulse: V2,
    peak_accel: f64,
    best_work: f64,
}

/// Takes back the state `saved` ([`State::save_into`]) into `st`, swapping the two.
fn restore(st: &mut State, saved: &mut State, models: &[VehicleModel]) {
    std::mem::swap(st, saved);
    for (v, m) in st.vr.iter_mut().zip(models) {
        v.branches = branches(m, &v.history);
    }
}

fn branches(model: &VehicleModel, history: &[SpringHistory]) -> Vec<SpringBranches> {
    model
        .springs
        .iter()
        .zip(history)
        .map(|(s, h)| SpringBranches::new(&model.laws[s.law], &model.tangential_laws[s.law], h))
        .collect()
}

/// A vehicle's contour in its own frame: anchors plus displacements. One expression for every
/// contour the run reports (history frames, maximum intrusion, final), so they agree to the bit.
fn deformed_contour(model: &VehicleModel, u: &[V2]) -> Vec<V2> {
    model.anchors.iter().zip(u).map(|(a, u)| a + u).collect()
}

fn to_pairs(p: &[V2]) -> Vec<[f64; 2]> {
    p.iter().map(|v| [v.x, v.y]).collect()
}

fn wrap_deg(a: f64) -> f64 {
    let mut x = a % 360.0;
    if x > 180.0 {
        x -= 360.0;
    }
    if x <= -180.0 {
        x += 360.0;
    }
    x
}

/// Clock direction of a PDOF angle (0° = 12 o'clock, 90° from the left = 9 o'clock).
pub fn clock(pdof_deg: f64) -> u8 {
    let h = (12.0 - (pdof_deg / 30.0).round()).rem_euclid(12.0) as u8;
    if h == 0 { 12 } else { h }
}

/// Canonical bytes of a JSON document (keys sorted, no whitespace) and their SHA-256.
pub fn canonical_sha256(value: &serde_json::Value) -> String {
    use sha2::{Digest, Sha256};
    let bytes = serde_json::to_vec(value).unwrap_or_default();
    hex::encode(Sha256::digest(&bytes))
}

/// Resolved inputs of a run.
struct Setup {
    dt: f64,
    max_time: f64,
    nodes: usize,
    corner_angle: f64,
    rod_tol: f64,
    closure_tol: f64,
    mu_vehicles: f64,
    road_mu: f64,
    gravity: f64,
}

/// Simulates a scenario whose vehicles are all given inline (`vehicle`); library references must
/// be resolved by the caller (the `recontour-vehicles` crate does it). With `solver.step_check`
/// the scenario is run a second time at half the time step (reported with
/// [`Progress::step_check`]) and the result says how far its numbers moved ([`crate::stepcheck`]).
pub fn simulate(s: &Scenario, opts: &RunOptions, obs: &mut dyn Observer) -> Result<SimResult, SimError> {
    let mut r = simulate_once(s, opts, obs)?;
    let check = s.solver.as_ref().and_then(|x| x.step_check).unwrap_or(false);
    r.settings.step_check = check;
    if check {
        let mut fine = s.clone();
        let sol = fine.solver.get_or_insert_with(Default::default);
        sol.time_step_ms = Some(r.settings.time_step_ms / 2.0);
        sol.step_check = None;
        let mut inner = |p: &Progress| obs.progress(&Progress { step_check: true, ..*p });
        let f = simulate_once(&fine, &RunOptions { history: false }, &mut inner)?;
        let c = crate::stepcheck::compare(&r, &f);
        r.diagnostics.warnings.extend(crate::stepcheck::warning(&c, r.settings.time_step_ms));
        r.step_check = Some(c);
    } else {
        r.diagnostics.warnings.extend(crate::stepcheck::long_contact_warning(&r.impacts, r.settings.road_friction));
    }
    Ok(r)
}

fn simulate_once(s: &Scenario, opts: &RunOptions, obs: &mut dyn Observer) -> Result<SimResult, SimError> {
    validate(s)?;
    let sol = s.solver.clone().unwrap_or_default();
    let setup = Setup {
        dt: sol.time_step_ms.unwrap_or(defaults::TIME_STEP_MS) / 1000.0,
        max_time: sol.max_time_s.unwrap_or(defaults::MAX_TIME_S),
        nodes: sol.nodes_per_vehicle.unwrap_or(defaults::NODES_PER_VEHICLE),
        corner_angle: sol.corner_angle_deg.unwrap_or(defaults::CORNER_ANGLE_DEG),
        rod_tol: sol.rod_tolerance_m.unwrap_or(defaults::ROD_TOLERANCE_M),
        closure_tol: sol.closure_tolerance_m.unwrap_or(defaults::CLOSURE_TOLERANCE_M),
        mu_vehicles: s.environment.vehicle_friction.unwrap_or(defaults::VEHICLE_FRICTION),
        road_mu: s.environment.road_friction,
        gravity: s.environment.gravity_mps2.unwrap_or(defaults::GRAVITY_MPS2),
    };
    let ms = ModelSettings { nodes: setup.nodes, corner_angle_deg: setup.corner_angle, rod_slack_m: setup.rod_tol };
    let mut defs: Vec<VehicleDef> = Vec::new();
    let mut errors: Vec<InputError> = Vec::new();
    for (i, v) in s.vehicles.iter().enumerate() {
        match &v.vehicle {
            Some(d) => {
                let d = match &v.overrides {
                    Some(o) => d.with_overrides(o),
                    None => d.clone(),
                };
                errors.extend(validate_vehicle(&d, &format!("vehicles[{i}].vehicle (with overrides)")));
                defs.push(d);
            }
            None => errors.push(InputError::new(
                format!("vehicles[{i}].library"),
                "library vehicles must be resolved before simulating (the CLI and the app do this with the vehicle library)",
            )),
        }
    }
    if !errors.is_empty() {
        return Err(SimError::Input(errors));
    }
    let mut models = Vec::new();
    for (i, d) in defs.iter().enumerate() {
        models.push(VehicleModel::build(d, &ms, &format!("vehicles[{i}].vehicle")).map_err(SimError::from)?);
    }
    let obstacles: Vec<ObstacleModel> = s
        .obstacles
        .iter()
        .map(|o| match o {
            Obstacle::Wall { from_m, to_m, thickness_m, friction } => ObstacleModel::wall(
                V2::new(from_m[0], from_m[1]),
                V2::new(to_m[0], to_m[1]),
                thickness_m.unwrap_or(defaults::WALL_THICKNESS_M),
                friction.unwrap_or(setup.mu_vehicles),
            ),
            Obstacle::Pole { x_m, y_m, diameter_m, friction } => {
                ObstacleModel::pole(V2::new(*x_m, *y_m), *diameter_m, friction.unwrap_or(setup.mu_vehicles))
            }
        })
        .collect();
    check_initial_overlap(s, &models, &obstacles)?;
    let scenario_value = serde_json::to_value(s).unwrap_or(serde_json::Value::Null);
    let sha = canonical_sha256(&scenario_value);
    run(s, &setup, &models, &defs, &obstacles, sha, opts, obs)
}

/// Energy residual (relative to the initial kinetic energy) beyond which a run warns: the
/// validated crashes stay below 2 %, glancing high-friction contacts reach about 10 %, corners
/// interlocked with high friction more (tests/interlocked.rs).
pub const ENERGY_WARNING_REL: f64 = 0.05;

/// A vehicle is at rest below this speed and yaw rate (with tyres; in contact only with forces
/// its tyres can hold, see the module docs).
pub const REST_SPEED_MPS: f64 = 0.05;
pub const REST_YAW_DEGS: f64 = 0.5;
/// Shortest step the step control will take, relative to `time_step_ms`.
const MIN_STEP_FRACTION: f64 = 1e-3;
/// Change of closing speed within one step below which a contact turning round is not worth
/// shortening the step for: resting contacts during the run-out turn round every step, gently.
const TURNING_MIN_SPEED_MPS: f64 = 0.2;
/// How long the unloading sub-steps last after a contact turned round, in unloading quarter periods.
const UNLOADING_PERIODS: f64 = 3.0;
/// Steps per unloading quarter period while a contact separates.
const UNLOADING_STEPS: f64 = 10.0;

/// Everything that changes during a step and must be restored to repeat it.
#[derive(Clone)]
struct State {
    t: f64,
    vr: Vec<VehicleRun>,
    friction_work: f64,
    tyre_work: f64,
    external_impulse: V2,
    external_ang_impulse: f64,
    /// Force and moment (about the origin) of the obstacles on the vehicles at the end of the last step.
    external_force: V2,
    external_moment: f64,
}

impl State {
    /// `dst = self.clone()` without allocating (see [`VehicleRun::save_into`]).
    fn save_into(&self, dst: &mut State) {
        let State {
            t,
            vr,
            friction_work,
            tyre_work,
            external_impulse,
            external_ang_impulse,
            external_force,
            external_moment,
        } = self;
        dst.vr.truncate(vr.len());
        for (d, v) in dst.vr.iter_mut().zip(vr) {
            v.save_into(d);
        }
        let have = dst.vr.len();
        dst.vr.extend(vr[have..].iter().cloned());
        (dst.t, dst.friction_work, dst.tyre_work) = (*t, *friction_work, *tyre_work);
        (dst.external_impulse, dst.external_ang_impulse) = (*external_impulse, *external_ang_impulse);
        (dst.external_force, dst.external_moment) = (*external_force, *external_moment);
    }
}

/// What a step found, for the step control and the bookkeeping.
struct StepReport {
    contacts: Vec<Contact>,
    in_contact: Vec<bool>,
    /// Vehicles at rest that the step's contact force did not move (see [`Run::holds`]).
    held: Vec<bool>,
    /// Contact force and moment found in this step (acting at its end).
    force_on: Vec<V2>,
    moment_on: Vec<f64>,
    /// Total link force of each contact.
    contact_force: Vec<f64>,
    /// Tyre force of the step (acting from its start).
    tyre_force: Vec<V2>,
    /// Impulse of the contact forces over the step, and the velocities at its start.
    impulse: Vec<V2>,
    vel_start: Vec<V2>,
    omega_start: Vec<f64>,
    /// A contact's closing speed changed sign within the step: fraction of the step where it did.
    turning: Option<f64>,
    /// Step that resolves the unloading of the contacts that carry force (a tenth of their
    /// unloading quarter period), if any do; the step control takes it after a contact turned round.
    unloading_dt: Option<f64>,
    relaxed: bool,
    links: usize,
    force_iterations: usize,
    newton: usize,
    line_search: usize,
    force_converged: bool,
    closure_residual: f64,
    rod_stretch: f64,
}

impl StepReport {
    /// The force that accelerates vehicle `i` over the step (contact and tyres): none for a
    /// vehicle the ground holds, whose tyres take the contact's push.
    fn accel_force(&self, i: usize) -> V2 {
        if self.held[i] { V2::zeros() } else { self.force_on[i] + self.tyre_force[i] }
    }
}

struct Run<'a> {
    models: &'a [VehicleModel],
    obstacles: &'a [ObstacleModel],
    wheels: &'a [Vec<Wheel>],
    setup: &'a Setup,
    nv: usize,
    nb: usize,
    /// Zero node forces, as many as the largest contour has nodes (a relaxation's load).
    zeros: Vec<V2>,
}

impl Run<'_> {
    /// Each body's relaxed outline placed in the scene, with its box and, for a vehicle, the box
    /// in its own axes (contact detection's two pre-filters), in one pass over its nodes.
    fn outlines(&self, st: &State) -> Vec<(Vec<V2>, Aabb, Option<OrientedBox>)> {
        (0..self.nb)
            .map(|b| {
                if b < self.nv {
                    let v = &st.vr[b];
                    let (c, sn) = (v.heading.cos(), v.heading.sin());
                    let (mut world, mut local) = (Aabb::EMPTY, Aabb::EMPTY);
                    let points = self.models[b]
                        .anchors
                        .iter()
                        .zip(&v.u_rel)
                        .map(|(a, u)| {
                            let p = a + u;
                            local.grow(p);
                            let q = v.pos + rotate(p, c, sn);
                            world.grow(q);
                            q
                        })
                        .collect();
                    (points, world, Some(OrientedBox::of_box(v.pos, c, sn, local)))
                } else {
                    let o = &self.obstacles[b - self.nv];
                    (o.points.clone(), o.bbox, None)
                }
            })
            .collect()
    }

    /// A box that holds body `b`'s whole outline: for a vehicle, round its CG by the contour's
    /// radius and its largest relaxed displacement, grown by `travel(radius)` (metres).
    fn reach(&self, st: &State, b: usize, travel: impl Fn(&VehicleRun, f64) -> f64) -> Aabb {
        if b < self.nv {
            let v = &st.vr[b];
            let r = self.models[b].radius_m + v.u_rel_max_m + 1e-9;
            Aabb { min: v.pos - V2::new(r, r), max: v.pos + V2::new(r, r) }.inflate(travel(v, r))
        } else {
            self.obstacles[b - self.nv].bbox
        }
    }

    /// Whether vehicle `i`'s tyres hold a contact force `f` and moment `m` (about its CG) by
    /// static friction, each wheel within its friction circle ([`tyres::holds_push`]): a
    /// vehicle at rest that another pushes less hard stays put, with the ground taking the push,
    /// and vehicles pressed together come to rest together under such pushes.
    fn holds(&self, i: usize, v: &VehicleRun, f: V2, m: f64) -> bool {
        self.setup.road_mu > 0.0 && tyres::holds_push(&self.wheels[i], self.setup.road_mu, v.heading, f, m)
    }

    /// Whether any pair of bodies' reaches ([`Run::reach`], grown by `travel`) overlap.
    fn bodies_near(&self, st: &State, travel: impl Fn(&VehicleRun, f64) -> f64 + Copy) -> bool {
        let boxes: Vec<Aabb> = (0..self.nb).map(|b| self.reach(st, b, travel)).collect();
        (0..self.nv).any(|a| ((a + 1)..self.nb).any(|b| boxes[a].overlaps(&boxes[b])))
    }

    /// Whether any vehicle could touch another body within a step of `dt` (reaches grown by the
    /// distance travelled): only then is the state saved for a possible repeat.
    fn contact_possible(&self, st: &State, dt: f64) -> bool {
        self.bodies_near(st, |v, r| v.vel.norm() * dt + v.omega.abs() * r * dt + 1e-6)
    }

    /// Advances `st` by `dt`. `ws` are the vehicles' scratch buffers for the relaxation, kept out
    /// of [`State`] so that saving the state for a repeated step does not copy them.
    fn step(&self, st: &mut State, dt: f64, ws: &mut [Workspace]) -> StepReport {
        let (nv, nb, models) = (self.nv, self.nb, self.models);
        st.t += dt;
        let vel_start: Vec<V2> = st.vr.iter().map(|v| v.vel).collect();
        let omega_start: Vec<f64> = st.vr.iter().map(|v| v.omega).collect();
        let force_start: Vec<V2> = st.vr.iter().map(|v| v.force).collect();
        // 0. The tyres' kick over the whole step, from the velocities at its start (linearly
        // implicit, [`tyres::kick`]); its impulse is external, and the kinetic energy it takes
        // is the tyres' work.
        let mut tyre_force = vec![V2::zeros(); nv];
        for (i, v) in st.vr.iter_mut().enumerate() {
            if v.at_rest {
                continue;
            }
            let (m, j) = (models[i].mass_kg, models[i].inertia_kgm2);
            let (dv, dw) =
                tyres::kick(&self.wheels[i], self.setup.road_mu, v.impacted, v.heading, (v.vel, v.omega), (m, j), dt);
            let kinetic = |v: &VehicleRun| 0.5 * m * v.vel.norm_squared() + 0.5 * j * v.omega * v.omega;
            let before = kinetic(v);
            v.vel += dv;
            v.omega += dw;
            st.tyre_work += before - kinetic(v);
            st.external_impulse += dv * m;
            st.external_ang_impulse += m * cross(v.pos, dv) + j * dw;
            tyre_force[i] = dv * (m / dt);
        }
        // 1. Half kick with the contact forces of the end of the last step, then move (velocity Verlet).
        for (i, v) in st.vr.iter_mut().enumerate() {
            if v.at_rest {
                // Held by its tyres (see the rest rule at the end of the step).
                ground_takes(
                    v.pos,
                    v.force,
                    v.moment,
                    0.5 * dt,
                    &mut st.external_impulse,
                    &mut st.external_ang_impulse,
                );
                continue;
            }
            v.vel += v.force * (0.5 * dt / models[i].mass_kg);
            v.omega += v.moment * (0.5 * dt / models[i].inertia_kgm2);
            v.pos += v.vel * dt;
            v.heading += v.omega * dt;
        }
        st.external_impulse += st.external_force * (0.5 * dt);
        st.external_ang_impulse += st.external_moment * 0.5 * dt;
        let mut ext_force = V2::zeros();
        let mut ext_moment = 0.0;
        // 2. Relax contours that carried load.
        // The spring laws of the step are `v.branches`: only the end of a step in contact changes them.
        let mut relaxed = false;
        for (i, v) in st.vr.iter_mut().enumerate() {
            if v.loaded {
                relaxed = true;
                self.relax(i, v, &mut ws[i]);
            }
        }
        // 3. Contacts between the relaxed outlines, once some bodies' reaches overlap: most steps
        // of a run-out have the vehicles apart, and building the outlines rotates every node.
        let near = self.bodies_near(st, |_, _| 0.0);
        let mut contacts: Vec<Contact> = Vec::new();
        let outlines = if near { self.outlines(st) } else { Vec::new() };
        if near {
            let views: Vec<BodyView> = outlines
                .iter()
                .enumerate()
                .map(|(b, (points, bbox, frame))| {
                    let (cg, vel, yaw_rate) = if b < nv {
                        let v = &st.vr[b];
                        (v.pos, v.vel, v.omega)
                    } else {
                        (crate::geometry::centroid(points), V2::zeros(), 0.0)
                    };
                    BodyView { points, bbox: *bbox, frame: *frame, cg, vel, yaw_rate }
                })
                .collect();
            for a in 0..nv {
                for b in (a + 1)..nb {
                    let mu = if b < nv { self.setup.mu_vehicles } else { self.obstacles[b - nv].friction };
                    if let Some(c) = contact::detect(a, &views[a], b, &views[b], mu) {
                        contacts.push(c);
                    }
                }
            }
            drop(views);
        }
        let mut rep = StepReport {
            contacts: Vec::new(),
            in_contact: vec![false; nv],
            held: vec![false; nv],
            force_on: vec![V2::zeros(); nv],
            moment_on: vec![0.0; nv],
            impulse: vec![V2::zeros(); nv],
            contact_force: Vec::new(),
            tyre_force: Vec::new(),
            vel_start: Vec::new(),
            omega_start: Vec::new(),
            turning: None,
            unloading_dt: None,
            relaxed,
            links: 0,
            force_iterations: 0,
            newton: 0,
            line_search: 0,
            force_converged: true,
            closure_residual: 0.0,
            rod_stretch: 0.0,
        };
        if !contacts.is_empty() {
            for c in &contacts {
                for body in [c.a, c.b] {
                    if body < nv {
                        rep.in_contact[body] = true;
                    }
                }
            }
            // 4. Force solve over all links of the step.
            let mut delta = Vec::new();
            let mut entries = Vec::new();
            let mut link_of: Vec<(usize, usize)> = Vec::new();
            let mut slot = vec![usize::MAX; nv];
            let mut solves: Vec<VehicleSolve> = Vec::new();
            for (i, v) in st.vr.iter_mut().enumerate() {
                if rep.in_contact[i] {
                    slot[i] = solves.len();
                    solves.push(VehicleSolve {
                        model: &models[i],
                        // Lent to the solve and handed back before the history update.
                        branches: std::mem::take(&mut v.branches),
                        u0: v.u_rel.clone(),
                        // Newton starts from the loaded shape of the last step: its springs already sit
                        // on their loading curves, where one more load needs one soft Newton step.
                        u: v.u.clone(),
                        f: vec![V2::zeros(); models[i].node_count()],
                        cache: std::mem::take(&mut ws[i].force_cache),
                        scratch: std::mem::take(&mut ws[i].force_scratch),
                    });
                }
            }
            let push_link = |l: &contact::Link, id: usize, entries: &mut Vec<Entry>, vr: &[VehicleRun]| {
                if l.node_body < nv {
                    let h = vr[l.node_body].heading;
                    entries.push(Entry {
                        link: id,
                        veh: slot[l.node_body],
                        node: l.node,
                        g: rotate(l.node_dir, h.cos(), -h.sin()),
                    });
                }
                if l.edge_body < nv {
                    let h = vr[l.edge_body].heading;
                    let g = rotate(-l.node_dir, h.cos(), -h.sin());
                    let n = models[l.edge_body].node_count();
                    entries.push(Entry { link: id, veh: slot[l.edge_body], node: l.edge, g: g * (1.0 - l.s) });
                    entries.push(Entry { link: id, veh: slot[l.edge_body], node: (l.edge + 1) % n, g: g * l.s });
                }
            };
            for (ci, c) in contacts.iter().enumerate() {
                for (li, l) in c.links.iter().enumerate() {
                    let id = delta.len();
                    delta.push(l.delta);
                    link_of.push((ci, li));
                    push_link(l, id, &mut entries, &st.vr);
                }
            }
            // Start from the node forces of the last step, node by node.
            let guess: Vec<f64> = contacts
                .iter()
                .flat_map(|c| c.links.iter())
                .map(|l| if l.node_body < nv { st.vr[l.node_body].node_force[l.node] } else { 0.0 })
                .collect();
            let sol = forces::solve(&delta, &entries, &mut solves, self.setup.closure_tol, &guess);
            rep.newton += sol.newton;
            rep.line_search += sol.line_search;
            rep.links = delta.len();
            for v in st.vr.iter_mut() {
                v.node_force.iter_mut().for_each(|x| *x = 0.0);
            }
            for (id, &(ci, li)) in link_of.iter().enumerate() {
                let l = &contacts[ci].links[li];
                if l.node_body < nv {
                    st.vr[l.node_body].node_force[l.node] = sol.forces[id];
                }
            }
            rep.force_iterations = sol.iterations;
            rep.force_converged = sol.converged;
            rep.closure_residual = sol.residual_m;
            // 5. Forces on the bodies, each at the (deformed) node where it acts.
            let vr = &st.vr;
            let loaded_point = |b: usize, node: usize| -> V2 {
                let v = &vr[b];
                v.pos + rotate(models[b].anchors[node] + solves[slot[b]].u[node], v.heading.cos(), v.heading.sin())
            };
            let mut contact_force = vec![0.0; contacts.len()];
            for (id, &(ci, li)) in link_of.iter().enumerate() {
                let fl = sol.forces[id];
                if fl == 0.0 {
                    continue;
                }
                contact_force[ci] += fl;
                let l = &contacts[ci].links[li];
                let fnode = l.node_dir * fl;
                let edge_point = |b: usize| {
                    let n = models[b].node_count();
                    loaded_point(b, l.edge) * (1.0 - l.s) + loaded_point(b, (l.edge + 1) % n) * l.s
                };
                if l.node_body < nv {
                    let b = l.node_body;
                    rep.force_on[b] += fnode;
                    rep.moment_on[b] += cross(loaded_point(b, l.node) - vr[b].pos, fnode);
                    if l.edge_body >= nv {
                        ext_force += fnode;
                        ext_moment += cross(loaded_point(b, l.node), fnode);
                    }
                }
                if l.edge_body < nv {
                    let b = l.edge_body;
                    let n = models[b].node_count();
                    let c = vr[b].pos;
                    rep.force_on[b] -= fnode;
                    rep.moment_on[b] -= cross(loaded_point(b, l.edge) - c, fnode) * (1.0 - l.s)
                        + cross(loaded_point(b, (l.edge + 1) % n) - c, fnode) * l.s;
                    if l.node_body >= nv {
                        ext_force -= fnode;
                        ext_moment -= cross(edge_point(b), fnode);
                    }
                }
            }
            // Interface (friction) work, link by link: the work the link force takes from the two
            // bodies, `-F·(node_dir·w)`, minus what it puts into the springs, `F·dδ/dt` with
            // `dδ/dt = w_n / cos θ`, for the relative velocity `w` of the node against the surface
            // it is paired with and the angle θ between the force and that surface's normal.
            // It vanishes when the force is along the relative motion (a full impact).
            for (id, &(ci, li)) in link_of.iter().enumerate() {
                let fl = sol.forces[id];
                if fl == 0.0 {
                    continue;
                }
                let l = &contacts[ci].links[li];
                let surf = &outlines[l.edge_body].0;
                let e = surf[(l.edge + 1) % surf.len()] - surf[l.edge];
                let n_s = V2::new(e.y, -e.x).normalize();
                let t_s = perp(n_s);
                let cos_t = l.node_dir.dot(&n_s);
                if cos_t <= 1e-6 {
                    continue;
                }
                let sin_t = l.node_dir.dot(&t_s);
                let p = outlines[l.node_body].0[l.node];
                let vel = |b: usize| -> V2 {
                    if b < nv { vr[b].vel + perp(p - vr[b].pos) * vr[b].omega } else { V2::zeros() }
                };
                let w = vel(l.node_body) - vel(l.edge_body);
                let wn = -w.dot(&n_s);
                let wt = w.dot(&t_s);
                st.friction_work += -fl * sin_t * (wt + wn * sin_t / cos_t) * dt;
            }
            // Unloading step for separating contacts: stiffness of the loaded springs along the
            // PDOF (unloading slope), in series across the two bodies, and the effective mass.
            let unloading_stiffness = |b: usize| -> f64 {
                if b >= nv {
                    return f64::INFINITY;
                }
                let vs = &solves[slot[b]];
                let m = &models[b];
                let mut nodes: Vec<usize> = entries.iter().filter(|e| e.veh == slot[b]).map(|e| e.node).collect();
                nodes.sort_unstable();
                nodes.dedup();
                let mut k = 0.0;
                for &i in &nodes {
                    let f = vs.f[i];
                    if f.norm() == 0.0 {
                        continue;
                    }
                    let d = f / f.norm();
                    for s in [2 * i, 2 * i + 1] {
                        let sp = &m.springs[s];
                        let br: &Branch = &vs.branches[s].normal;
                        k += sp.width * br.ku * sp.normal.dot(&d).powi(2);
                    }
                }
                if k > 0.0 { k } else { f64::INFINITY }
            };
            let inv_mass = |b: usize, c: &Contact| -> f64 {
                if b >= nv {
                    return 0.0;
                }
                let r = c.centre - vr[b].pos;
                1.0 / models[b].mass_kg + cross(r, c.normal).powi(2) / models[b].inertia_kgm2
            };
            let mut unload_dt: Option<f64> = None;
            let mut wn_before = Vec::with_capacity(contacts.len());
            for (ci, c) in contacts.iter().enumerate() {
                wn_before.push((-c.v_rel).dot(&c.normal));
                if contact_force[ci] == 0.0 {
                    continue;
                }
                let k = 1.0 / (1.0 / unloading_stiffness(c.a) + 1.0 / unloading_stiffness(c.b));
                let im = inv_mass(c.a, c) + inv_mass(c.b, c);
                if k.is_finite() && k > 0.0 && im > 0.0 {
                    let omega = (k * im).sqrt();
                    let h = std::f64::consts::FRAC_PI_2 / omega / UNLOADING_STEPS;
                    unload_dt = Some(unload_dt.map_or(h, |x: f64| x.min(h)));
                }
            }
            rep.contact_force = contact_force.clone();
            // 6. History of the springs, work, shapes.
            for (i, v) in st.vr.iter_mut().enumerate() {
                if !rep.in_contact[i] {
                    continue;
                }
                v.branches = std::mem::take(&mut solves[slot[i]].branches);
                let vs = &solves[slot[i]];
                let sp = Springs { model: &models[i], branches: &v.branches };
                let m = &models[i];
                let (mut energy, rs) = ws[i].shape.energy_and_stretch(&sp, &vs.u);
                v.spring_work += energy - v.energy;
                rep.rod_stretch = rep.rod_stretch.max(rs);
                // The springs' histories and the largest crush, node by node (springs `2i` and
                // `2i+1` are node `i`'s). If the last step ended in contact, its loaded shape
                // `v.u` is what they were last brought up to date with, and a node the solve did
                // not move changes neither: that is most of the contour (looking at every spring
                // cost 2.6 % of the example's run-out).
                let since_last = v.loaded;
                for (i, &u) in vs.u.iter().enumerate() {
                    if since_last && u == v.u[i] {
                        continue;
                    }
                    for s in [2 * i, 2 * i + 1] {
                        let (h, b, spr) = (&mut v.history[s], &mut v.branches[s], &m.springs[s]);
                        let before = *h;
                        h.update(-spr.normal.dot(&u), spr.tangent.dot(&u));
                        if *h != before {
                            v.history_version += 1;
                            let new = SpringBranches::new(&m.laws[spr.law], &m.tangential_laws[spr.law], h);
                            if new != *b {
                                energy += spring_potential(m, spr, &new, u) - spring_potential(m, spr, b, u);
                                *b = new;
                                v.relaxed_current = false;
                            }
                        }
                    }
                    v.max_crush = v.max_crush.max(-m.node_normals[i].dot(&u));
                }
                v.u.copy_from_slice(&vs.u);
                v.energy = energy;
                v.loaded = true;
            }
            for (i, w) in ws.iter_mut().enumerate() {
                if rep.in_contact[i] {
                    w.force_cache = std::mem::take(&mut solves[slot[i]].cache);
                    w.force_scratch = std::mem::take(&mut solves[slot[i]].scratch);
                }
            }
            // Second half kick with the new forces, then the closing speeds after it. A vehicle at
            // rest stays at rest while the contact pushes it with less than its tyres hold.
            for (i, v) in st.vr.iter_mut().enumerate() {
                rep.held[i] = v.at_rest && rep.in_contact[i] && self.holds(i, v, rep.force_on[i], rep.moment_on[i]);
                if rep.held[i] {
                    let (f, m) = (rep.force_on[i], rep.moment_on[i]);
                    ground_takes(v.pos, f, m, 0.5 * dt, &mut st.external_impulse, &mut st.external_ang_impulse);
                    continue;
                }
                v.vel += rep.force_on[i] * (0.5 * dt / models[i].mass_kg);
                v.omega += rep.moment_on[i] * (0.5 * dt / models[i].inertia_kgm2);
            }
            for (ci, c) in contacts.iter().enumerate() {
                let vel = |b: usize| -> V2 {
                    if b < nv { st.vr[b].vel + perp(c.centre - st.vr[b].pos) * st.vr[b].omega } else { V2::zeros() }
                };
                let wn_after = (vel(c.a) - vel(c.b)).dot(&c.normal);
                // The closing speed before the step's first half kick: that kick, with the
                // last step's force, can by itself turn a contact round, which the speed after
                // it would miss (and the unloading would go without its sub-steps).
                let vel0 = |b: usize| -> V2 {
                    if b < nv { vel_start[b] + perp(c.centre - st.vr[b].pos) * omega_start[b] } else { V2::zeros() }
                };
                let wn_start = (vel0(c.a) - vel0(c.b)).dot(&c.normal).max(wn_before[ci]);
                if wn_start > 0.0 && wn_after < 0.0 && wn_start - wn_after > TURNING_MIN_SPEED_MPS {
                    let tau = wn_start / (wn_start - wn_after);
                    rep.turning = Some(rep.turning.map_or(tau, |x: f64| x.min(tau)));
                }
            }
            rep.unloading_dt = unload_dt;
        }
        // Vehicles that relaxed without new contact: the relaxed shape is their state now.
        for (i, v) in st.vr.iter_mut().enumerate() {
            if v.loaded && !rep.in_contact[i] {
                adopt_relaxed(&models[i], v);
            }
        }
        for (i, v) in st.vr.iter_mut().enumerate() {
            v.force = rep.force_on[i];
            v.moment = rep.moment_on[i];
            rep.impulse[i] = (force_start[i] + rep.force_on[i]) * (0.5 * dt);
        }
        st.external_impulse += ext_force * (0.5 * dt);
        st.external_ang_impulse += ext_moment * 0.5 * dt;
        st.external_force = ext_force;
        st.external_moment = ext_moment;
        // Rest: below 0.05 m/s and 0.5 deg/s, out of contact, a vehicle with tyres stops.
        for (i, v) in st.vr.iter_mut().enumerate() {
            if rep.in_contact[i] {
                v.impacted = true;
                v.at_rest = rep.held[i];
            } else if self.setup.road_mu > 0.0
                && !v.at_rest
                && v.force == V2::zeros()
                && v.vel.norm() < REST_SPEED_MPS
                && v.omega.abs().to_degrees() < REST_YAW_DEGS
            {
                stop(v, &models[i], &mut st.external_impulse, &mut st.external_ang_impulse, &mut st.tyre_work);
            }
        }
        rep.tyre_force = tyre_force;
        rep.vel_start = vel_start;
        rep.omega_start = omega_start;
        rep.contacts = contacts;
        rep
    }

    /// Brings `u_rel` to the contour's relaxed shape under its current spring laws, if it is not
    /// already.
    fn relax(&self, i: usize, v: &mut VehicleRun, ws: &mut Workspace) {
        if !v.relaxed_current {
            // Newton starts from the last relaxed shape (the undeformed one before the first),
            // not from the loaded shape: since the relaxed shape depends on the spring laws only
            // (see `relaxed_current`), only the nodes whose springs reached a new largest crush or
            // shear are out of balance there, and their chains are all a Newton step moves. From
            // the loaded shape the whole dent had to spring back: 237 relaxation Newton iterations
            // instead of 184 in the example's impact, 368 instead of 272 in its run-out. The
            // relaxed shape is the same to the solve's tolerance (the example's delta-V to the
            // printed 1e-6 km/h).
            let sp = Springs { model: &self.models[i], branches: &v.branches };
            sp.solve(&self.zeros[..v.u.len()], &mut v.u_rel, ws);
            v.u_rel_max_m = v.u_rel.iter().map(|u| u.norm_squared()).fold(0.0, f64::max).sqrt();
            v.relaxed_current = true;
        }
    }
}

/// A loaded contour out of contact takes its relaxed shape (`u_rel`, from [`Run::relax`]); the
/// spring energy this returns leaves the spring work.
fn adopt_relaxed(m: &VehicleModel, v: &mut VehicleRun) {
    let sp = Springs { model: m, branches: &v.branches };
    let energy = sp.spring_energy(&v.u_rel);
    v.spring_work += energy - v.energy;
    v.energy = energy;
    v.u.copy_from_slice(&v.u_rel);
    v.loaded = false;
}

/// Books the impulse of a contact force `force` and moment `moment` (about the body's centre at
/// `pos`) over `h` on a vehicle the ground holds at rest as external: the tyres take it, so the
/// balances still close.
fn ground_takes(pos: V2, force: V2, moment: f64, h: f64, impulse: &mut V2, ang_impulse: &mut f64) {
    *impulse -= force * h;
    *ang_impulse -= (cross(pos, force) + moment) * h;
}

/// Static friction takes the last of a vehicle's motion: it stops, and its momentum and kinetic
/// energy are booked as tyre impulse and work.
fn stop(v: &mut VehicleRun, model: &VehicleModel, impulse: &mut V2, ang_impulse: &mut f64, tyre_work: &mut f64) {
    let (m, j) = (model.mass_kg, model.inertia_kgm2);
    *impulse -= v.vel * m;
    *ang_impulse -= m * cross(v.pos, v.vel) + j * v.omega;
    *tyre_work += 0.5 * m * v.vel.norm_squared() + 0.5 * j * v.omega * v.omega;
    v.at_rest = true;
    v.vel = V2::zeros();
    v.omega = 0.0;
}

/// A contact episode being recorded.
struct OpenImpact {
    summary: ImpactSummary,
    best_work: f64,
    bodies: std::collections::BTreeSet<usize>,
    /// Impulse-weighted sums of the contacts' centres and plane normals.
    weight: f64,
    centre: V2,
    normal: V2,
}

impl OpenImpact {
    fn close(mut self, t: f64, s: &Scenario, nv: usize) -> ImpactSummary {
        self.summary.end_s = t;
        self.summary.bodies = self.bodies.iter().map(|&b| body_name(s, nv, b)).collect();
        if self.weight > 0.0 && self.normal.norm() > 0.0 {
            let c = self.centre / self.weight;
            let n = self.normal.normalize();
            self.summary.point_m = Some([c.x, c.y]);
            self.summary.plane_deg = Some(wrap_deg(n.y.atan2(n.x).to_degrees() - 90.0));
        }
        self.summary
    }
}

fn body_name(s: &Scenario, nv: usize, b: usize) -> String {
    if b < nv { s.vehicles[b].id.clone() } else { format!("obstacle:{}", b - nv) }
}

/// Overlap at the start that a scenario may have (a touch, or round-off in typed positions).
const START_OVERLAP_TOLERANCE_M: f64 = 1e-3;

/// Refuses a scenario whose bodies already overlap at t = 0: the engine would turn the overlap into
/// deformation energy that no motion supplied.
fn check_initial_overlap(s: &Scenario, models: &[VehicleModel], obstacles: &[ObstacleModel]) -> Result<(), SimError> {
    let nv = models.len();
    let outline = |b: usize| -> Vec<V2> {
        if b < nv {
            let p = &s.vehicles[b].position;
            let h = p.heading_deg.to_radians();
            models[b].anchors.iter().map(|a| V2::new(p.x_m, p.y_m) + rotate(*a, h.cos(), h.sin())).collect()
        } else {
            obstacles[b - nv].points.clone()
        }
    };
    let all: Vec<Vec<V2>> = (0..nv + obstacles.len()).map(outline).collect();
    let mut errors = Vec::new();
    for a in 0..nv {
        for b in (a + 1)..all.len() {
            let depth = |x: &[V2], y: &[V2]| -> f64 {
                x.iter()
                    .filter(|p| crate::geometry::point_in_polygon(**p, y))
                    .map(|p| crate::geometry::nearest_edge(*p, y).1)
                    .fold(0.0, f64::max)
            };
            let d = depth(&all[a], &all[b]).max(depth(&all[b], &all[a]));
            if d > START_OVERLAP_TOLERANCE_M {
                let other =
                    if b < nv { format!("vehicle \"{}\"", s.vehicles[b].id) } else { format!("obstacles[{}]", b - nv) };
                errors.push(InputError::new(
                    format!("vehicles[{a}].position"),
                    format!("at the start vehicle \"{}\" already overlaps {other} by {:.3} m; place the bodies apart (contact must begin during the run)", s.vehicles[a].id, d),
                ));
            }
        }
    }
    if errors.is_empty() { Ok(()) } else { Err(SimError::Input(errors)) }
}

#[allow(clippy::too_many_arguments)]
fn run(
    s: &Scenario,
    setup: &Setup,
    models: &[VehicleModel],
    defs: &[VehicleDef],
    obstacles: &[ObstacleModel],
    sha: String,
    opts: &RunOptions,
    obs: &mut dyn Observer,
) -> Result<SimResult, SimError> {
    let nv = models.len();
    let wheels: Vec<Vec<Wheel>> = s
        .vehicles
        .iter()
        .zip(defs)
        .zip(models)
        .map(|((sv, d), m)| {
            tyres::wheels(
                m.mass_kg,
                setup.gravity,
                d.cg_to_front_axle_m,
                d.wheelbase_m,
                d.track_front_m,
                d.track_rear_m,
                &sv.wheels,
            )
        })
        .collect();
    let zeros = vec![V2::zeros(); models.iter().map(|m| m.node_count()).max().unwrap_or(0)];
    let run = Run { models, obstacles, wheels: &wheels, setup, nv, nb: nv + obstacles.len(), zeros };
    let vr: Vec<VehicleRun> = s
        .vehicles
        .iter()
        .zip(models)
        .map(|(sv, m)| {
            let heading = sv.position.heading_deg.to_radians();
            let dir = sv.velocity.direction_deg.unwrap_or(sv.position.heading_deg).to_radians();
            let speed = sv.velocity.speed_kmh / KMH;
            let n = m.node_count();
            VehicleRun {
                pos: V2::new(sv.position.x_m, sv.position.y_m),
                heading,
                vel: V2::new(dir.cos(), dir.sin()) * speed,
                omega: sv.velocity.yaw_rate_degs.unwrap_or(0.0).to_radians(),
                u: vec![V2::zeros(); n],
                u_rel: vec![V2::zeros(); n],
                u_rel_max_m: 0.0,
                relaxed_current: false,
                // Undeformed, never loaded: every spring's potential is zero.
                energy: 0.0,
                history_version: 0,
                history: vec![SpringHistory::default(); m.springs.len()],
                branches: branches(m, &vec![SpringHistory::default(); m.springs.len()]),
                loaded: false,
                spring_work: 0.0,
                max_crush: 0.0,
                node_force: vec![0.0; n],
                impacted: false,
                at_rest: setup.road_mu > 0.0
                    && speed < REST_SPEED_MPS
                    && sv.velocity.yaw_rate_degs.unwrap_or(0.0).abs() < REST_YAW_DEGS,
                force: V2::zeros(),
                moment: 0.0,
            }
        })
        .collect();
    let mut ws: Vec<Workspace> = models.iter().map(|m| Workspace::new(m.node_count())).collect();
    let mut st = State {
        t: 0.0,
        vr,
        friction_work: 0.0,
        tyre_work: 0.0,
        external_impulse: V2::zeros(),
        external_ang_impulse: 0.0,
        external_force: V2::zeros(),
        external_moment: 0.0,
    };
    let mut logs: Vec<VehicleLog> = st
        .vr
        .iter()
        .zip(&s.vehicles)
        .map(|(v, sv)| VehicleLog {
            rest_t: v.at_rest.then_some(0.0),
            points: sv
                .control_points
                .iter()
                .map(|c| PointLog { name: c.name.clone(), r: V2::new(c.x_m, c.y_m), ..Default::default() })
                .collect(),
            ..Default::default()
        })
        .collect();

    let kinetic = |vr: &[VehicleRun]| -> f64 {
        vr.iter()
            .zip(models)
            .map(|(v, m)| 0.5 * m.mass_kg * v.vel.norm_squared() + 0.5 * m.inertia_kgm2 * v.omega * v.omega)
            .sum()
    };
    let momentum = |vr: &[VehicleRun]| -> V2 { vr.iter().zip(models).map(|(v, m)| v.vel * m.mass_kg).sum() };
    let ang_momentum = |vr: &[VehicleRun]| -> f64 {
        vr.iter().zip(models).map(|(v, m)| m.mass_kg * cross(v.pos, v.vel) + m.inertia_kgm2 * v.omega).sum()
    };
    let ke0 = kinetic(&st.vr);
    let p0 = momentum(&st.vr);
    let l0 = ang_momentum(&st.vr);
    let p_ref = st.vr.iter().zip(models).map(|(v, m)| m.mass_kg * v.vel.norm()).sum::<f64>().max(1e-9);
    // The lever arm of a contact force reaches a vehicle's radius beyond its CG: with `|r|` alone
    // the scale vanished when the only moving vehicle started at the origin, and a residual of
    // 0.1 kg·m²/s read as 1e8.
    let l_ref = st
        .vr
        .iter()
        .zip(models)
        .map(|(v, m)| m.mass_kg * (v.pos.norm() + m.radius_m) * v.vel.norm() + m.inertia_kgm2 * v.omega.abs())
        .sum::<f64>()
        .max(1e-9);
    let mut mom_res: f64 = 0.0;
    let mut ang_res: f64 = 0.0;
    let mut diag = Diagnostics::default();
    diag.warnings.extend(coarse_step_warnings(&st.vr, s, setup.dt, !run.obstacles.is_empty()));
    let mut impacts: Vec<ImpactSummary> = Vec::new();
    let mut open_impact: Option<OpenImpact> = None;
    let mut hist = opts.history.then(|| History {
        t_s: Vec::new(),
        vehicles: vec![VehicleHistory::default(); nv],
        frames: Vec::new(),
    });

    let dt = setup.dt;
    let dt_min = dt * MIN_STEP_FRACTION;
    let mut dt_next = dt;
    let mut unloading_until = f64::NEG_INFINITY;
    let mut steps = 0usize;
    let mut rest_in_contact = false;
    // The state before a step that may have to be repeated (kept for its buffers).
    let mut backup = st.clone();
    let mut tunnel_warned = vec![false; nv];
    let ids: Vec<&str> = s.vehicles.iter().map(|v| v.id.as_str()).collect();
    while st.t < setup.max_time - 0.5 * dt_min {
        let h = dt_next.min(setup.max_time - st.t).max(dt_min.min(setup.max_time - st.t));
        let saved = run.contact_possible(&st, h);
        if saved {
            st.save_into(&mut backup);
        }
        let mut rep = run.step(&mut st, h, &mut ws);
        if let Some(tau) = rep.turning
            && saved
            && tau * h < h - dt_min
        {
            restore(&mut st, &mut backup, models);
            // The discarded step may have changed the histories under the versions that the
            // repeated step will count up to again: the next save copies them in full.
            for v in &mut backup.vr {
                v.history_version = u64::MAX;
            }
            diag.shortened_steps += 1;
            rep = run.step(&mut st, (tau * h).max(dt_min), &mut ws);
            // The contact now unloads: sub-step it for a few unloading quarter periods.
            if let Some(u) = rep.unloading_dt {
                unloading_until = st.t + UNLOADING_PERIODS * UNLOADING_STEPS * u;
            }
        }
        steps += 1;
        if !obstacles.is_empty() {
            for w in tunnelling_warnings(&st.vr, models, &ids, obstacles, h, &mut tunnel_warned) {
                diag.warnings.push(format!("{w} (t = {:.3} s)", st.t));
            }
        }
        if let Some(i) = first_broken(&st.vr) {
            return Err(SimError::Input(vec![InputError::new(
                format!("vehicles[{i}]"),
                format!(
                    "the run broke down at t = {:.4} s: this vehicle's position, speed or deformation energy is no \
                     longer a finite number (its mass, inertia and stiffnesses together are outside what the model \
                     can integrate at this time step)",
                    st.t
                ),
            )]));
        }
        dt_next = match rep.unloading_dt {
            Some(u) if u < dt && st.t < unloading_until => {
                diag.unloading_substeps += 1;
                u.max(dt_min)
            }
            _ => dt,
        };
        let t = st.t;
        // Diagnostics of the step.
        if !rep.contacts.is_empty() {
            diag.contact_steps += 1;
            diag.sliding_contact_steps +=
                rep.contacts.iter().any(|c| c.sliding || c.links.iter().any(|l| l.sliding)) as usize;
            diag.max_links = diag.max_links.max(rep.links);
            diag.max_force_iterations = diag.max_force_iterations.max(rep.force_iterations);
            diag.newton_iterations += rep.newton;
            diag.line_search_evaluations += rep.line_search;
            diag.max_closure_residual_m = diag.max_closure_residual_m.max(rep.closure_residual);
            diag.max_rod_stretch_m = diag.max_rod_stretch_m.max(rep.rod_stretch);
            if !rep.force_converged {
                diag.unconverged_steps += 1;
            }
        }
        // Episodes per vehicle: opened with the state before the step's force (vs at contact).
        for (i, v) in st.vr.iter().enumerate() {
            let log = &mut logs[i];
            let accel = rep.accel_force(i).norm() / models[i].mass_kg;
            if v.at_rest {
                log.rest_t.get_or_insert(t);
            } else {
                log.rest_t = None;
            }
            if rep.in_contact[i] {
                let ep = log.open.get_or_insert_with(|| Episode {
                    start_s: t,
                    end_s: t,
                    heading0: v.heading,
                    v0: rep.vel_start[i],
                    omega0: rep.omega_start[i],
                    v1: v.vel,
                    omega1: v.omega,
                    impulse: V2::zeros(),
                    peak_accel: 0.0,
                    best_work: f64::NEG_INFINITY,
                });
                ep.impulse += rep.impulse[i];
                ep.peak_accel = ep.peak_accel.max(accel);
                ep.v1 = v.vel;
                ep.omega1 = v.omega;
                ep.end_s = t;
                if v.spring_work > ep.best_work {
                    ep.best_work = v.spring_work;
                    if log.episodes.is_empty() {
                        log.contour_max = Some(deformed_contour(&models[i], &v.u));
                    }
                }
            } else if let Some(mut ep) = log.open.take() {
                ep.impulse += rep.impulse[i];
                ep.end_s = t;
                ep.v1 = v.vel;
                ep.omega1 = v.omega;
                log.episodes.push(ep);
            }
        }
        // Kinematics of the step: COCA samples and control points.
        for (i, v) in st.vr.iter().enumerate() {
            let log = &mut logs[i];
            let (c, sn) = (v.heading.cos(), v.heading.sin());
            let accel = rotate((v.vel - rep.vel_start[i]) / h, c, -sn);
            let sample = Sample { t, accel, alpha: (v.omega - rep.omega_start[i]) / h, omega: v.omega };
            let first_impact = log.episodes.is_empty() && log.open.is_some();
            if first_impact && log.peak_sample.is_none_or(|p| accel.norm() > p.accel.norm()) {
                log.peak_sample = Some(sample);
            }
            if let Some(ta) = s.vehicles[i].coca.as_ref().and_then(|c| c.t_s)
                && log.asked_sample.is_none_or(|p| (t - ta).abs() < (p.t - ta).abs())
            {
                log.asked_sample = Some(sample);
            }
            // The first impact, including the step that closed it (its start half kick still
            // carries the last contact force).
            let in_first =
                first_impact || (log.episodes.len() == 1 && log.open.is_none() && log.episodes[0].end_s == t);
            for p in &mut log.points {
                let rg = rotate(p.r, c, sn);
                let vp = kinematics::point_velocity(v.vel, v.omega, rg);
                if in_first {
                    if p.v_start.is_none() {
                        p.v_start = Some(kinematics::point_velocity(rep.vel_start[i], rep.omega_start[i], rg));
                    }
                    p.v_end = vp;
                    let ap = kinematics::point_acceleration(sample.accel, sample.alpha, sample.omega, p.r).norm();
                    if ap > p.peak {
                        p.peak = ap;
                        p.peak_t = Some(t);
                    }
                }
            }
        }
        // System impact episodes.
        let any = !rep.contacts.is_empty();
        let total_work: f64 = st.vr.iter().map(|v| v.spring_work).sum();
        if any {
            let entry = open_impact.get_or_insert_with(|| OpenImpact {
                summary: ImpactSummary {
                    start_s: t,
                    end_s: t,
                    max_intrusion_s: t,
                    bodies: Vec::new(),
                    point_m: None,
                    plane_deg: None,
                },
                best_work: f64::NEG_INFINITY,
                bodies: Default::default(),
                weight: 0.0,
                centre: V2::zeros(),
                normal: V2::zeros(),
            });
            entry.summary.end_s = t;
            if total_work > entry.best_work {
                entry.best_work = total_work;
                entry.summary.max_intrusion_s = t;
            }
            for (c, f) in rep.contacts.iter().zip(&rep.contact_force) {
                entry.bodies.insert(c.a);
                entry.bodies.insert(c.b);
                entry.weight += f * h;
                entry.centre += c.centre * (f * h);
                entry.normal += c.normal * (f * h);
            }
        } else if let Some(open) = open_impact.take() {
            impacts.push(open.close(t, s, nv));
        }
        // Vehicles that end pressed together (or against an obstacle) crawl on under the
        // regularised tyre forces, which fade with the speed, while the contact's elastic
        // push fades with the distance: an exponential creep that took up to 4.9 s of contact
        // steps (over 10,000 Monte Carlo samples of the example) to part them by round-off.
        // When every vehicle in contact is below the rest speeds and its contact force is
        // within its tyres' grip, they come to rest together. The rule acts before the step's
        // balances and history are recorded, so the history ends on the state the result reports.
        if setup.road_mu > 0.0
            && open_impact.is_some()
            && st.vr.iter().enumerate().all(|(i, v)| {
                v.at_rest
                    || rep.in_contact[i]
                        && v.vel.norm() < REST_SPEED_MPS
                        && v.omega.abs().to_degrees() < REST_YAW_DEGS
                        && run.holds(i, v, rep.force_on[i], rep.moment_on[i])
            })
        {
            for (i, v) in st.vr.iter_mut().enumerate() {
                // The wrecks are compared with photos after they were parted: the permanent shape,
                // also of a vehicle the ground held at rest while the other pushed it.
                if v.at_rest && !v.loaded {
                    continue;
                }
                run.relax(i, v, &mut ws[i]);
                adopt_relaxed(&models[i], v);
                if !v.at_rest {
                    stop(v, &models[i], &mut st.external_impulse, &mut st.external_ang_impulse, &mut st.tyre_work);
                    logs[i].rest_t = Some(t);
                }
            }
            rest_in_contact = true;
        }
        // Balances at every step.
        let dp = momentum(&st.vr) - p0 - st.external_impulse;
        mom_res = mom_res.max(dp.norm() / p_ref);
        let dl = ang_momentum(&st.vr) - l0 - st.external_ang_impulse;
        ang_res = ang_res.max(dl.abs() / l_ref);
        if let Some(hs) = hist.as_mut() {
            hs.t_s.push(t);
            for (i, v) in st.vr.iter().enumerate() {
                let vh = &mut hs.vehicles[i];
                vh.x_m.push(v.pos.x);
                vh.y_m.push(v.pos.y);
                vh.heading_deg.push(v.heading.to_degrees());
                vh.speed_kmh.push(v.vel.norm() * KMH);
                vh.yaw_rate_degs.push(v.omega.to_degrees());
                vh.accel_g.push(rep.accel_force(i).norm() / models[i].mass_kg / setup.gravity);
                let (c, sn) = (v.heading.cos(), v.heading.sin());
                let accel = rotate((v.vel - rep.vel_start[i]) / h, c, -sn);
                let alpha = (v.omega - rep.omega_start[i]) / h;
                if vh.control_points.is_empty() {
                    vh.control_points = logs[i]
                        .points
                        .iter()
                        .map(|p| ControlPointHistory { name: p.name.clone(), ..Default::default() })
                        .collect();
                }
                for (ph, p) in vh.control_points.iter_mut().zip(&logs[i].points) {
                    let vp = kinematics::point_velocity(v.vel, v.omega, rotate(p.r, c, sn));
                    ph.speed_kmh.push(vp.norm() * KMH);
                    ph.accel_g.push(kinematics::point_acceleration(accel, alpha, v.omega, p.r).norm() / setup.gravity);
                    ph.delta_v_kmh.push(p.v_start.map_or(0.0, |v0| (vp - v0).norm() * KMH));
                }
            }
            if any || rep.relaxed {
                hs.frames.push(Frame {
                    t_s: t,
                    contours_m: st.vr.iter().zip(models).map(|(v, m)| to_pairs(&deformed_contour(m, &v.u))).collect(),
                });
            }
        }
        let p = Progress { step: steps, t_s: t, max_time_s: setup.max_time, in_contact: any, step_check: false };
        if !obs.progress(&p) {
            return Err(SimError::Cancelled { t_s: t });
        }
        if rest_in_contact {
            break;
        }
        let settled = open_impact.is_none() && !st.vr.iter().any(|v| v.loaded);
        if setup.road_mu > 0.0 {
            // Run-out: until every vehicle is at rest.
            if settled && st.vr.iter().all(|v| v.at_rest) {
                break;
            }
        } else if settled && !impacts.is_empty() {
            // Without tyre forces nothing changes after the bodies separate: stop at the impact's end.
            break;
        }
    }
    let t = st.t;
    diag.steps = steps;
    if let Some(open) = open_impact.take() {
        let summary = open.close(t, s, nv);
        diag.warnings.push(if rest_in_contact {
            format!(
                "{} came to rest in contact at t = {t:.2} s (below the rest speeds, contact forces within the \
                 tyres' grip); their final contours are the permanent shapes, without the contact's elastic part",
                summary.bodies.join(" and ")
            )
        } else {
            format!("the bodies were still in contact when the run ended at t = {t:.3} s (max_time_s)")
        });
        impacts.push(summary);
    }
    for (log, v) in logs.iter_mut().zip(&st.vr) {
        if let Some(mut ep) = log.open.take() {
            ep.end_s = t;
            ep.v1 = v.vel;
            ep.omega1 = v.omega;
            log.episodes.push(ep);
        }
    }
    if impacts.is_empty() {
        diag.warnings.push("no contact: the bodies never touched".into());
    }
    if diag.unconverged_steps > 0 {
        diag.warnings.push(format!(
            "the force solve missed its tolerance of {:.1e} m in {} step(s) (largest residual {:.1e} m)",
            setup.closure_tol, diag.unconverged_steps, diag.max_closure_residual_m
        ));
    }
    // Rods are free up to their slack; what the penalty allows beyond it should stay below the
    // slack again.
    if diag.max_rod_stretch_m > 2.0 * setup.rod_tol {
        diag.warnings.push(format!(
            "a rod stretched {:.2e} m, beyond its slack of {:.2e} m and the penalty's give",
            diag.max_rod_stretch_m, setup.rod_tol
        ));
    }

    let ke1 = kinetic(&st.vr);
    let ed_total: f64 = st.vr.iter().map(|v| v.spring_work).sum();
    let tyre_work = st.tyre_work;
    if setup.road_mu > 0.0 {
        for (v, sv) in st.vr.iter().zip(&s.vehicles) {
            if !v.at_rest {
                diag.warnings.push(format!(
                    "vehicle \"{}\" was still moving when the run ended at t = {t:.2} s (max_time_s)",
                    sv.id
                ));
            }
        }
    }
    let residual = ke0 - ke1 - ed_total - st.friction_work - tyre_work;
    if ke0 > 0.0 && (residual / ke0).abs() > ENERGY_WARNING_REL {
        diag.warnings.push(format!(
            "the energy balance does not close: {:+.1} % of the initial kinetic energy is unaccounted for \
             (seen with high friction between interlocked contours, with friction against a narrow or off-centre \
             pole, and with a contour that passed into an obstacle between two steps; README, known limitations); \
             treat delta-V and Ed with care",
            100.0 * residual / ke0
        ));
    }
    let balances = Balances {
        momentum_residual_rel: mom_res,
        energy_residual_rel: if ke0 > 0.0 { residual / ke0 } else { 0.0 },
        angular_momentum_residual_rel: ang_res,
        kinetic_initial_j: ke0,
        kinetic_final_j: ke1,
        deformation_j: ed_total,
        friction_j: st.friction_work,
        tyre_j: tyre_work,
        residual_j: residual,
    };
    let vehicles =
        (0..nv).map(|i| vehicle_result(s, i, &st.vr[i], &logs[i], &models[i], setup.gravity, st.t)).collect();
    let settings = Settings {
        time_step_ms: dt * 1000.0,
        max_time_s: setup.max_time,
        nodes_per_vehicle: setup.nodes,
        road_friction: setup.road_mu,
        vehicle_friction: setup.mu_vehicles,
        gravity_mps2: setup.gravity,
        corner_angle_deg: setup.corner_angle,
        rod_tolerance_m: setup.rod_tol,
        closure_tolerance_m: setup.closure_tol,
        default_restitution: defaults::RESTITUTION,
        default_tangential_ratio: defaults::TANGENTIAL_RATIO,
        threshold_ramp_m: law::THRESHOLD_RAMP_M,
        min_restitution: law::MIN_RESTITUTION,
        friction_regularisation_mps: contact::FRICTION_REGULARISATION_MPS,
        cornering_coefficient_per_rad: tyres::CORNERING_COEFFICIENT_PER_RAD,
        rolling_resistance: tyres::ROLLING_RESISTANCE,
        tyre_slip_regularisation_mps: tyres::SLIP_REGULARISATION_MPS,
        rest_speed_mps: REST_SPEED_MPS,
        rest_yaw_rate_degs: REST_YAW_DEGS,
        impact_centre: "centroid of the hull of intruded nodes and outline crossings".into(),
        impact_plane: "chord of the outline crossings; master contour when fewer than two".into(),
        integrator: format!(
            "velocity Verlet (half kick, move, forces, half kick); the step in which a contact turns round ends at zero closing speed, separating contacts take {UNLOADING_STEPS} steps per unloading quarter period"
        ),
        step_check: false,
        vehicles: models
            .iter()
            .zip(defs)
            .map(|(m, d)| VehicleSettings {
                id: m.id.clone(),
                mass_kg: m.mass_kg,
                yaw_inertia_kgm2: m.inertia_kgm2,
                yaw_inertia_source: if m.inertia_estimated {
                    format!(
                        "estimated: J = {} · m · a · b (dynamic index, Milliken & Milliken 1995)",
                        defaults::DYNAMIC_INDEX
                    )
                } else {
                    "given".into()
                },
                contour_source: if d.contour_m.is_some() {
                    "given".into()
                } else {
                    "generated from the dimensions".into()
                },
            })
            .collect(),
    };
    Ok(SimResult {
        format: RESULT_FORMAT.into(),
        engine: EngineInfo { name: "recontour-engine".into(), version: env!("CARGO_PKG_VERSION").into() },
        scenario_sha256: sha,
        settings,
        impact: impacts.first().cloned(),
        vehicles,
        total_deformation_energy_j: ed_total,
        balances,
        impacts,
        diagnostics: diag,
        history: hist,
        step_check: None,
    })
}

fn vehicle_result(
    s: &Scenario,
    i: usize,
    v: &VehicleRun,
    log: &VehicleLog,
    m: &VehicleModel,
    g: f64,
    t_end: f64,
) -> VehicleResult {
    let ep = log.episodes.first();
    let (vs, vf, dvl, pdof, w0, w1, peak, mean, start, end) = match ep {
        Some(e) => {
            let (c, sn) = (e.heading0.cos(), e.heading0.sin());
            let dv = e.v1 - e.v0;
            let dvl = rotate(dv, c, -sn);
            let pdof = if e.impulse.norm() > 0.0 {
                let j = rotate(-e.impulse, c, -sn);
                Some(wrap_deg(j.y.atan2(j.x).to_degrees()))
            } else {
                None
            };
            let dur = (e.end_s - e.start_s).max(1e-12);
            (
                e.v0.norm(),
                e.v1.norm(),
                dvl,
                pdof,
                e.omega0,
                e.omega1,
                e.peak_accel,
                dv.norm() / dur,
                Some(e.start_s),
                Some(e.end_s),
            )
        }
        None => (v.vel.norm(), v.vel.norm(), V2::zeros(), None, v.omega, v.omega, 0.0, 0.0, None, None),
    };
    let ed = v.spring_work;
    let final_shape = deformed_contour(m, &v.u);
    let residual = m.node_normals.iter().zip(&v.u).map(|(n, u)| -n.dot(u)).fold(0.0, f64::max);
    let profile = crush_profile(m, &final_shape);
    VehicleResult {
        id: s.vehicles[i].id.clone(),
        vs_kmh: vs * KMH,
        vf_kmh: vf * KMH,
        delta_v_kmh: dvl.norm() * KMH,
        delta_v_x_kmh: dvl.x * KMH,
        delta_v_y_kmh: dvl.y * KMH,
        pdof_deg: pdof,
        pdof_clock: pdof.map(clock),
        yaw_rate_before_degs: w0.to_degrees(),
        yaw_rate_after_degs: w1.to_degrees(),
        deformation_energy_j: ed,
        ees_kmh: (2.0 * ed.max(0.0) / m.mass_kg).sqrt() * KMH,
        peak_accel_g: peak / g,
        mean_accel_g: mean / g,
        max_crush_m: v.max_crush,
        residual_crush_m: residual.max(0.0),
        crush_profile_m: profile.stations,
        crush_face: profile.face,
        crush_width_m: profile.width,
        crush_offset_m: profile.offset,
        contour_max_intrusion_m: to_pairs(log.contour_max.as_deref().unwrap_or(&final_shape)),
        contour_final_m: to_pairs(&final_shape),
        contour_undeformed_m: to_pairs(&m.anchors),
        zones: m
            .zones
            .iter()
            .map(|z| serde_json::to_value(z).ok().and_then(|x| x.as_str().map(String::from)).unwrap_or_default())
            .collect(),
        rest: log.rest_t.filter(|_| v.at_rest).map(|t| Rest {
            x_m: v.pos.x,
            y_m: v.pos.y,
            heading_deg: wrap_deg(v.heading.to_degrees()),
            t_s: t,
        }),
        end: Some(Rest {
            x_m: v.pos.x,
            y_m: v.pos.y,
            heading_deg: wrap_deg(v.heading.to_degrees()),
            t_s: log.rest_t.filter(|_| v.at_rest).unwrap_or(t_end),
        }),
        rest_error: match (log.rest_t.filter(|_| v.at_rest), s.vehicles[i].measured.as_ref().and_then(|m| m.rest)) {
            (Some(_), Some(meas)) => Some(RestError {
                distance_m: (v.pos - V2::new(meas.x_m, meas.y_m)).norm(),
                dx_m: v.pos.x - meas.x_m,
                dy_m: v.pos.y - meas.y_m,
                heading_deg: wrap_deg(v.heading.to_degrees() - meas.heading_deg),
            }),
            _ => None,
        },
        control_points: log
            .points
            .iter()
            .map(|p| {
                let dv = p.v_start.map_or(0.0, |v0| (p.v_end - v0).norm());
                let dur = ep.map_or(0.0, |e| e.end_s - e.start_s).max(1e-12);
                ControlPointResult {
                    name: p.name.clone(),
                    delta_v_kmh: dv * KMH,
                    peak_accel_g: p.peak / g,
                    mean_accel_g: if ep.is_some() { dv / dur / g } else { 0.0 },
                    peak_accel_t_s: p.peak_t,
                }
            })
            .collect(),
        coca: {
            let req = s.vehicles[i].coca.as_ref();
            let levels: Vec<f64> =
                req.and_then(|c| c.levels_g.clone()).unwrap_or_else(|| kinematics::COCA_LEVELS_G.to_vec());
            let sample = if req.and_then(|c| c.t_s).is_some() { log.asked_sample } else { log.peak_sample };
            sample.map(|x| kinematics::coca(x.t, x.accel, x.alpha, x.omega, &levels, g))
        },
        impact_start_s: start,
        impact_end_s: end,
    }
}

/// Crush at six stations of the most damaged face.
pub struct CrushProfile {
    pub face: Option<String>,
    pub stations: Vec<f64>,
    pub width: f64,
    pub offset: f64,
}

/// Threshold below which a node does not count as damaged when finding the crush span.
const DAMAGE_THRESHOLD_M: f64 = 0.005;

/// Outermost crossing of a polygon (or, with `closed` false, an open polyline) with the line
/// `lateral = value` along the face's axis.
fn face_extent(poly: &[V2], closed: bool, axis_x: bool, value: f64, outward_positive: bool) -> Option<f64> {
    let n = poly.len();
    let segments = if closed { n } else { n.saturating_sub(1) };
    let mut best: Option<f64> = None;
    for i in 0..segments {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        let (la, lb, ca, cb) = if axis_x { (a.y, b.y, a.x, b.x) } else { (a.x, b.x, a.y, b.y) };
        if (la - value) * (lb - value) <= 0.0 && la != lb {
            let t = (value - la) / (lb - la);
            let c = ca + t * (cb - ca);
            best = Some(match best {
                None => c,
                Some(x) => {
                    if outward_positive {
                        x.max(c)
                    } else {
                        x.min(c)
                    }
                }
            });
        }
    }
    best
}

/// The lateral positions of the six stations C1..C6 over a damaged span of `width` centred at
/// `offset` (y for the front and rear, x for the sides), in the result's station order.
pub fn station_positions(width: f64, offset: f64) -> [f64; 6] {
    let hi = offset + 0.5 * width;
    std::array::from_fn(|k| hi - width * k as f64 / 5.0)
}

/// Crush at the six stations of `face` ("front", "rear", "left", "right"): how far `edge` lies
/// inside the undeformed contour along the face normal at each station, `None` where `edge` does
/// not reach the station. The engine measures its deformed contour (`closed`); a damaged edge
/// digitised on a photo is an open polyline. Negative values (the edge outside the undeformed
/// contour) are returned as they are: on a photo they reveal a rectification error.
pub fn station_crush(
    face: &str,
    width: f64,
    offset: f64,
    undeformed: &[V2],
    edge: &[V2],
    edge_closed: bool,
) -> Option<[Option<f64>; 6]> {
    let (axis_x, outward_positive) = match face {
        "front" => (true, true),
        "rear" => (true, false),
        "left" => (false, true),
        "right" => (false, false),
        _ => return None,
    };
    let at = station_positions(width, offset);
    Some(std::array::from_fn(|k| {
        let und = face_extent(undeformed, true, axis_x, at[k], outward_positive)?;
        let def = face_extent(edge, edge_closed, axis_x, at[k], outward_positive)?;
        Some(if outward_positive { und - def } else { def - und })
    }))
}

/// The crush profile the deformed contour shows on its most damaged face: six equally spaced
/// stations (C1..C6) over the span of nodes crushed by more than 5 mm. Front and rear stations
/// run from the left (+y) to the right; side stations from the front to the rear.
pub fn crush_profile(m: &VehicleModel, deformed: &[V2]) -> CrushProfile {
    let crush: Vec<f64> =
        m.node_normals.iter().zip(deformed.iter().zip(&m.anchors)).map(|(n, (p, a))| -n.dot(&(p - a))).collect();
    let face_of = |z: Zone| match z.face() {
        Face::Front | Face::Corner { front: true } => 0,
        Face::Rear | Face::Corner { front: false } => 1,
        _ => {
            if matches!(z, Zone::Left | Zone::FrontLeftWheel | Zone::RearLeftWheel) {
                2
            } else {
                3
            }
        }
    };
    let mut sums = [0.0; 4];
    for (z, c) in m.zones.iter().zip(&crush) {
        sums[face_of(*z)] += c.max(0.0);
    }
    let (face, total) = sums.iter().enumerate().fold((0, 0.0), |acc, (k, s)| if *s > acc.1 { (k, *s) } else { acc });
    if total <= DAMAGE_THRESHOLD_M {
        return CrushProfile { face: None, stations: vec![0.0; 6], width: 0.0, offset: 0.0 };
    }
    let names = ["front", "rear", "left", "right"];
    // Lateral coordinate along the face: y for front/rear, x for the sides.
    let axis_x = face < 2;
    let lateral = |p: &V2| if axis_x { p.y } else { p.x };
    let damaged: Vec<f64> = m
        .zones
        .iter()
        .zip(&crush)
        .zip(&m.anchors)
        .filter(|((z, c), _)| face_of(**z) == face && **c > DAMAGE_THRESHOLD_M)
        .map(|(_, a)| lateral(a))
        .collect();
    let (lo, hi) = damaged.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(*x), h.max(*x)));
    let (width, offset) = ((hi - lo).max(0.0), 0.5 * (hi + lo));
    let stations = station_crush(names[face], width, offset, &m.anchors, deformed, true)
        .map_or_else(|| vec![0.0; 6], |c| c.iter().map(|x| x.unwrap_or(0.0).max(0.0)).collect());
    CrushProfile { face: Some(names[face].into()), stations, width, offset }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run whose state stops being finite ends with an error naming the vehicle: every state
    /// variable is watched.
    #[test]
    fn a_state_that_is_not_finite_is_found() {
        let s = crate::json::parse_scenario(include_str!("../../../examples/scenarios/oblique-offset.json"))
            .expect("example");
        let d = s.vehicles[0].vehicle.clone().expect("inline");
        let m = VehicleModel::build(&d, &ModelSettings { nodes: 20, corner_angle_deg: 30.0, rod_slack_m: 1e-4 }, "v")
            .expect("model");
        let healthy = VehicleRun {
            pos: V2::zeros(),
            heading: 0.0,
            vel: V2::zeros(),
            omega: 0.0,
            u: vec![],
            u_rel: vec![],
            u_rel_max_m: 0.0,
            relaxed_current: false,
            energy: 0.0,
            history_version: 0,
            history: vec![],
            branches: branches(&m, &vec![SpringHistory::default(); m.springs.len()]),
            loaded: false,
            spring_work: 0.0,
            max_crush: 0.0,
            node_force: vec![],
            impacted: false,
            at_rest: false,
            force: V2::zeros(),
            moment: 0.0,
        };
        assert_eq!(first_broken(&[healthy.clone(), healthy.clone()]), None);
        let spoil: [fn(&mut VehicleRun); 8] = [
            |v| v.pos.x = f64::NAN,
            |v| v.pos.y = f64::INFINITY,
            |v| v.heading = f64::NAN,
            |v| v.vel.x = f64::NEG_INFINITY,
            |v| v.vel.y = f64::NAN,
            |v| v.omega = f64::NAN,
            |v| v.energy = f64::INFINITY,
            |v| v.spring_work = f64::NAN,
        ];
        for f in spoil {
            let mut b = healthy.clone();
            f(&mut b);
            assert_eq!(first_broken(&[healthy.clone(), b]), Some(1));
        }
    }
}
