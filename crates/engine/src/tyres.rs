//! Tyre forces: friction circle, cornering stiffness, braking, locked wheels, rolling resistance.
//!
//! Each wheel sits on the reference body at its axle and half-track position and carries its
//! static share of the weight (from the CG position between the axles; no load transfer). The
//! force opposes the slip of the contact patch:
//! - a **locked** wheel slides: `-mu·N` along the patch velocity;
//! - a **rolling** wheel gives a lateral force `-C_alpha·alpha` from its slip angle and a
//!   longitudinal force from braking (`brake · mu · N`) and rolling resistance (`f_rr · N`); the
//!   sum is limited to the friction circle `mu·N`.
//!
//! The forces act as one kick per time step from the step's start velocities, implicit in how
//! they change with the velocities ([`kick`]): at walking pace they are stiff dampers.
//!
//! Below [`SLIP_REGULARISATION_MPS`] of patch speed every force shrinks linearly with the speed,
//! which lets a vehicle come to rest without chatter (the force would otherwise flip sign every
//! step); the extra distance this costs a locked skid is `v_reg² / (2 mu g)`, a millimetre.

use nalgebra::Matrix2;

use crate::geometry::{V2, perp, rotate};
use crate::scenario::{WheelId, WheelSetting};

/// Patch speed below which tyre forces are scaled down (m/s).
pub const SLIP_REGULARISATION_MPS: f64 = 0.1;
/// Cornering stiffness per unit of normal load, per radian of slip angle: 0.2 per degree, the
/// middle of the 0.1–0.3 /deg "cornering coefficient" range of passenger-car tyres (Gillespie,
/// *Fundamentals of Vehicle Dynamics*, SAE 1992, §6).
pub const CORNERING_COEFFICIENT_PER_RAD: f64 = 0.2 * 180.0 / std::f64::consts::PI;
/// Rolling resistance coefficient of a passenger-car tyre on asphalt (Gillespie, §4: 0.01–0.02).
pub const ROLLING_RESISTANCE: f64 = 0.015;

/// One wheel of a vehicle.
#[derive(Clone, Debug)]
pub struct Wheel {
    pub id: WheelId,
    /// Position on the reference body (vehicle frame, from the CG).
    pub position: V2,
    /// Static normal load, newtons.
    pub normal_load_n: f64,
    /// Rolling direction in the vehicle frame (unit; `(cos, sin)` of the steer angle): the tyre
    /// forces of every step rotate it with the heading instead of taking the sine and cosine of
    /// heading plus steer, a tenth of a long run-out's steps.
    pub steer_dir: V2,
    /// Braking force as a fraction of the friction limit.
    pub brake: f64,
    pub locked: bool,
    pub locked_after_impact: bool,
}

/// Builds the four wheels of a vehicle from its layout and the scenario's settings.
pub fn wheels(
    mass_kg: f64,
    gravity: f64,
    cg_to_front_axle_m: f64,
    wheelbase_m: f64,
    track_front_m: f64,
    track_rear_m: f64,
    settings: &[WheelSetting],
) -> Vec<Wheel> {
    let a = cg_to_front_axle_m;
    let b = wheelbase_m - a;
    let weight = mass_kg * gravity;
    let front = 0.5 * weight * b / wheelbase_m;
    let rear = 0.5 * weight * a / wheelbase_m;
    WheelId::ALL
        .iter()
        .map(|&id| {
            let (x, y, n) = match id {
                WheelId::FrontLeft => (a, 0.5 * track_front_m, front),
                WheelId::FrontRight => (a, -0.5 * track_front_m, front),
                WheelId::RearLeft => (-b, 0.5 * track_rear_m, rear),
                WheelId::RearRight => (-b, -0.5 * track_rear_m, rear),
            };
            let s = settings.iter().find(|w| w.wheel == id);
            Wheel {
                id,
                position: V2::new(x, y),
                normal_load_n: n,
                steer_dir: {
                    let a = s.and_then(|w| w.steer_deg).unwrap_or(0.0).to_radians();
                    V2::new(a.cos(), a.sin())
                },
                brake: s.and_then(|w| w.brake).unwrap_or(0.0),
                locked: s.and_then(|w| w.locked).unwrap_or(false),
                locked_after_impact: s.and_then(|w| w.locked_after_impact).unwrap_or(false),
            }
        })
        .collect()
}

/// One wheel's force (world axes) at its contact patch's velocity `v`, on a vehicle whose heading
/// has cosine `c` and sine `s`, and its derivative with respect to `v` (world axes; what the
/// implicit kick needs). The derivative is the force's own, taken by hand along each branch: a
/// finite difference cost two more force evaluations per wheel and step, a third of a long
/// run-out's tyre work, and across the longitudinal force's jump at zero rolling speed it would
/// be a slope of `2 f / eps`, which the derivative leaves out (the jump is a step, not a damper).
fn wheel_force(w: &Wheel, mu: f64, impacted: bool, c: f64, s: f64, v: V2) -> (V2, Matrix2<f64>) {
    let speed = v.norm();
    let limit = mu * w.normal_load_n;
    let locked = w.locked || (w.locked_after_impact && impacted);
    if speed == 0.0 {
        // No force. A locked wheel's regularised force, `-limit v / v_reg`, is linear in `v`
        // there, so its slope is that of any patch speed below `v_reg`; a rolling wheel's,
        // `f(v / |v|) |v| / v_reg`, has a slope that depends on the direction `v` comes from,
        // and none at zero.
        let slope = if locked { -Matrix2::identity() * (limit / SLIP_REGULARISATION_MPS) } else { Matrix2::zeros() };
        return (V2::zeros(), slope);
    }
    let unit = v / speed;
    let (f, slope) = if locked {
        // -limit v / |v|, whose derivative is -limit (I - v vᵀ / |v|²) / |v|.
        (-unit * limit, -(Matrix2::identity() - unit * unit.transpose()) * (limit / speed))
    } else {
        let el = rotate(w.steer_dir, c, s);
        let et = perp(el);
        let vl = v.dot(&el);
        let vt = v.dot(&et);
        let alpha = vt.atan2(vl.abs());
        let cn = CORNERING_COEFFICIENT_PER_RAD * w.normal_load_n;
        let lateral = -cn * alpha;
        let longitudinal = -vl.signum() * (w.brake * limit + ROLLING_RESISTANCE * w.normal_load_n);
        let f = el * longitudinal + et * lateral;
        // d alpha / d v = (-sign(vl) vt el + |vl| et) / |v|², the longitudinal force constant
        // on either side of its jump.
        let dalpha = (el * (-vl.signum() * vt) + et * vl.abs()) / (speed * speed);
        let slope = et * dalpha.transpose() * -cn;
        let m = f.norm();
        if m > limit {
            // On the circle: f limit / |f|, whose derivative projects out the part along f.
            let e = f / m;
            (e * limit, (Matrix2::identity() - e * e.transpose()) * slope * (limit / m))
        } else {
            (f, slope)
        }
    };
    if speed < SLIP_REGULARISATION_MPS {
        // f speed / v_reg: the product rule.
        let scale = speed / SLIP_REGULARISATION_MPS;
        (f * scale, slope * scale + f * unit.transpose() / SLIP_REGULARISATION_MPS)
    } else {
        (f, slope)
    }
}

/// What the tyres change of a vehicle's velocity and yaw rate over a step of `h` seconds.
///
/// The kick is linearly implicit (Rosenbrock–Euler): `(M - h K) Δw = h F(w)`, with `F` the
/// wheels' force and moment at the step's start velocities `w = (v, ω)`, `M = diag(m, m, J)` and
/// `K = ∂F/∂w`, summed from each wheel's force derivative (`wheel_force`, taken by hand). The forces
/// are applied over the whole step, and at low speed they are stiff: a rolling wheel's side force
/// grows with its slip angle, `v_t / v_l`, so a yaw rate is damped by about `sum C N x² / v_l`
/// (below [`SLIP_REGULARISATION_MPS`], `/ v_reg`). Explicit kicks at 5 ms are unstable there: a
/// car at 0.5 km/h pushing another at rest (`tests/tyres.rs`) rocked in yaw with an oscillation
/// that grew 3.5 times per step from round-off until the friction circles cut it off; a free
/// run-out's last kilometre per hour is in that regime too. Implicit in `K`, a damping that grows
/// with the slip is stable however stiff; where `h K` is small against `M` (at speed) the kick is
/// the explicit one to first order in `h`. A side force saturated at the friction circle does not
/// grow with the slip (it is Coulomb-like in it), so there `K` has no damping across the wheel
/// and the kick can still overshoot the slip, as the explicit one did, by up to `mu g h`.
///
/// `(vel, omega)` are the velocity and yaw rate, `(mass_kg, inertia_kgm2)` the vehicle's mass and
/// yaw inertia; `impacted` tells whether its first contact has happened (for
/// `locked_after_impact`). Returns the changes of velocity and yaw rate.
pub fn kick(
    wheels: &[Wheel],
    mu: f64,
    impacted: bool,
    heading: f64,
    (vel, omega): (V2, f64),
    (mass_kg, inertia_kgm2): (f64, f64),
    h: f64,
) -> (V2, f64) {
    use nalgebra::{Matrix3, Vector3};
    if mu <= 0.0 {
        return (V2::zeros(), 0.0);
    }
    let (force, stiffness) = load_and_stiffness(wheels, mu, impacted, heading, (vel, omega));
    if force == Vector3::zeros() {
        return (V2::zeros(), 0.0);
    }
    let inertia = Matrix3::from_diagonal(&Vector3::new(mass_kg, mass_kg, inertia_kgm2));
    let explicit = Vector3::new(force.x / mass_kg, force.y / mass_kg, force.z / inertia_kgm2) * h;
    let dw = (inertia - stiffness * h)
        .lu()
        .solve(&(force * h))
        .filter(|d| d.iter().all(|x| x.is_finite()))
        .unwrap_or(explicit);
    (V2::new(dw.x, dw.y), dw.z)
}

/// The wheels' force and moment about the CG, `F = (F_x, F_y, M)` (world axes), at the velocity
/// and yaw rate `w = (v, ω)`, and `K = ∂F/∂w`: each wheel's force derivative ([`wheel_force`])
/// carried through its patch velocity `v + ω perp(r)`, `K = Σ Lᵀ (∂f/∂v_patch) L` with the lever
/// `L = ∂v_patch/∂w`, whose transpose also turns the wheel's force into `(F, M)`.
fn load_and_stiffness(
    wheels: &[Wheel],
    mu: f64,
    impacted: bool,
    heading: f64,
    (vel, omega): (V2, f64),
) -> (nalgebra::Vector3<f64>, nalgebra::Matrix3<f64>) {
    use nalgebra::{Matrix2x3, Matrix3, Vector3};
    let (c, s) = (heading.cos(), heading.sin());
    let mut force = Vector3::zeros();
    let mut stiffness = Matrix3::zeros();
    for w in wheels {
        let r = rotate(w.position, c, s);
        let v = vel + perp(r) * omega;
        let (f, slope) = wheel_force(w, mu, impacted, c, s, v);
        let lever = Matrix2x3::new(1.0, 0.0, -r.y, 0.0, 1.0, r.x);
        force += lever.transpose() * f;
        stiffness += lever.transpose() * slope * lever;
    }
    (force, stiffness)
}

/// Whether the wheels of a vehicle at `heading` hold a contact force `force` (world axes) and
/// moment `moment` (about the CG) by static friction: [`grip_utilisation`] of the force in the
/// vehicle's axes at most 1. Most pushes are decided by two bounds
/// on the utilisation without the cone program, which costs about a million instructions:
/// - above: each wheel takes the share `c_i / C` of the force (no moment, as the static loads
///   balance about the CG: `sum c_i r_i = 0`) and the moment on forces `c_i perp(r_i)` scaled
///   to it (no net force, for the same reason), which uses at most
///   `|F| / C + |M| max|r_i| / sum c_i |r_i|²` of any circle (`c_i = mu N_i`, `C = sum c_i`);
/// - below: for the vehicle turning about a point `p`, its tyres can take out at most
///   `sum c_i |r_i - p|` of the push's power `|M - p × F|` (maximum dissipation), and sliding
///   at most `C |F|`: the ratios at the CG and at each wheel bound the utilisation from below.
pub fn holds_push(wheels: &[Wheel], mu: f64, heading: f64, force: V2, moment: f64) -> bool {
    let force = rotate(force, heading.cos(), -heading.sin());
    let grip: f64 = wheels.iter().map(|w| mu * w.normal_load_n).sum();
    let polar: f64 = wheels.iter().map(|w| mu * w.normal_load_n * w.position.norm_squared()).sum();
    let r_max = wheels.iter().map(|w| w.position.norm()).fold(0.0, f64::max);
    if !(grip > 0.0 && polar > 0.0) {
        return false;
    }
    if force.norm() / grip + moment.abs() * r_max / polar <= 1.0 {
        return true;
    }
    let turning = |p: V2| -> f64 {
        let friction: f64 = wheels.iter().map(|w| mu * w.normal_load_n * (w.position - p).norm()).sum();
        (moment - crate::geometry::cross(p, force)).abs() / friction
    };
    if force.norm() > grip
        || std::iter::once(V2::zeros()).chain(wheels.iter().map(|w| w.position)).any(|p| turning(p) > 1.0)
    {
        return false;
    }
    grip_utilisation(wheels, mu, force, moment).is_some_and(|t| t <= 1.0)
}

/// The least fraction of its friction circle (`mu · N`) that each wheel must use so that the
/// wheels together balance a contact force `force` (in the vehicle's axes) and moment `moment`
/// (about the CG) by static friction: a vehicle at rest holds the push if this is at most 1.
///
/// A check of the force against `mu · m · g` alone is not enough: a push at a corner has a moment
/// about the CG that the tyres can hold only with less force, and the tyres cannot turn all of
/// their grip into a moment with no net force either (their levers differ front and rear). The
/// exact condition is a second-order cone program (wheel forces `f_i` with `|f_i| ≤ t mu N_i`,
/// their sum `-force` and their moment `-moment`, least `t`), solved with Clarabel; forces and
/// levers are scaled to the vehicle's grip and mean lever so that the numbers are of order one.
/// `None` without grip or if the solver does not finish (the caller then does not hold the
/// vehicle), and
/// `Some(f64::INFINITY)` if the push exceeds what any use of the grip can hold (the sum of the
/// circles, or their moment about the CG), which needs no solve.
pub fn grip_utilisation(wheels: &[Wheel], mu: f64, force: V2, moment: f64) -> Option<f64> {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
    let grip: f64 = wheels.iter().map(|w| mu * w.normal_load_n).sum();
    let moment_grip: f64 = wheels.iter().map(|w| mu * w.normal_load_n * w.position.norm()).sum();
    if !(grip > 0.0 && moment_grip > 0.0) {
        return None;
    }
    if force.norm() > grip || moment.abs() > moment_grip {
        return Some(f64::INFINITY);
    }
    let lever = moment_grip / grip;
    // A wheel without load (a CG on an axle) has no grip, and its cone no interior.
    let wheels: Vec<&Wheel> = wheels.iter().filter(|w| w.normal_load_n > 0.0).collect();
    let nw = wheels.len();
    // Unknowns: each wheel's force over the grip (x, y), then t. Rows: the three balances (zero
    // cone), then for each wheel (t mu N_i / grip, f_x, f_y) in a second-order cone.
    let n = 2 * nw + 1;
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for (i, w) in wheels.iter().enumerate() {
        let r = w.position / lever;
        for (row, moment_arm, cone_row) in [(0, -r.y, 3 * i + 4), (1, r.x, 3 * i + 5)] {
            rowval.extend([row, 2, cone_row]);
            nzval.extend([1.0, moment_arm, -1.0]);
            colptr.push(rowval.len());
        }
    }
    for (i, w) in wheels.iter().enumerate() {
        rowval.push(3 * i + 3);
        nzval.push(-mu * w.normal_load_n / grip);
    }
    colptr.push(rowval.len());
    let a = CscMatrix::new(3 + 3 * nw, n, colptr, rowval, nzval);
    let mut b = vec![0.0; 3 + 3 * nw];
    b[..3].copy_from_slice(&[-force.x / grip, -force.y / grip, -moment / (grip * lever)]);
    let mut q = vec![0.0; n];
    q[n - 1] = 1.0;
    let mut cones = vec![SupportedConeT::ZeroConeT(3)];
    cones.extend((0..nw).map(|_| SupportedConeT::SecondOrderConeT(3)));
    let settings = DefaultSettingsBuilder::default().verbose(false).build().ok()?;
    let mut solver = DefaultSolver::new(&CscMatrix::zeros((n, n)), &q, &a, &b, &cones, settings).ok()?;
    solver.solve();
    matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved)
        .then(|| solver.solution.x[n - 1])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tyre forces on one vehicle, summed: force (global) and moment about the CG (what the
    /// kick applies, for the tests of the force model).
    #[derive(Clone, Copy, Debug, Default)]
    struct TyreLoad {
        force: V2,
        moment: f64,
    }

    /// Tyre forces of a vehicle at heading `heading`, velocity `vel`, yaw rate `omega`.
    fn load(wheels: &[Wheel], mu: f64, heading: f64, vel: V2, omega: f64, impacted: bool) -> TyreLoad {
        let mut out = TyreLoad::default();
        if mu <= 0.0 {
            return out;
        }
        let (c, s) = (heading.cos(), heading.sin());
        for w in wheels {
            let r = rotate(w.position, c, s);
            let (f, _) = wheel_force(w, mu, impacted, c, s, vel + perp(r) * omega);
            out.force += f;
            out.moment += crate::geometry::cross(r, f);
        }
        out
    }

    /// Whether a wheel's force has a kink within `eps` of the patch velocity `v` (heading cosine
    /// `c`, sine `s`): the regularisation speed, a rolling wheel's longitudinal jump at zero
    /// rolling speed, or the friction circle (within 1e-4 of it). A difference across one is not
    /// a slope.
    fn near_a_kink(wheel: &Wheel, mu: f64, c: f64, s: f64, v: V2, eps: f64) -> bool {
        let el = rotate(wheel.steer_dir, c, s);
        let limit = mu * wheel.normal_load_n;
        // The rolling force before the friction circle limits it.
        let (vl, vt) = (v.dot(&el), v.dot(&perp(el)));
        let n = wheel.normal_load_n;
        let unlimited = V2::new(
            wheel.brake * limit + ROLLING_RESISTANCE * n,
            CORNERING_COEFFICIENT_PER_RAD * n * vt.atan2(vl.abs()),
        )
        .norm();
        (v.norm() - SLIP_REGULARISATION_MPS).abs() < eps
            || (!wheel.locked && (vl.abs() < eps || (unlimited - limit).abs() < 1e-4 * limit))
    }

    /// The kick's `K` is the slope of the wheels' force and moment in `(v, ω)`, and its `F` the
    /// sum of the wheels' forces and their moments about the CG taken here on their own: on a car
    /// with a locked rear wheel, a braked one, steered front wheels, over random velocities and
    /// yaw rates (central differences, away from each wheel's kinks).
    #[test]
    fn the_kicks_stiffness_is_the_slope_of_the_wheels_force_and_moment() {
        let mut car = four(1400.0);
        car[0].steer_dir = V2::new(0.2f64.cos(), 0.2f64.sin());
        car[1].steer_dir = car[0].steer_dir;
        car[2].brake = 0.4;
        car[3].locked = true;
        let mut seed = 987654321u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut checked = 0;
        for _ in 0..3000 {
            let heading = 6.3 * next();
            let speed = 0.05 * (600f64).powf(next());
            let angle = 6.3 * next();
            let vel = V2::new(angle.cos(), angle.sin()) * speed;
            let omega = (2.0 * next() - 1.0) * 2.0 * speed.min(1.0);
            let (c, s) = (heading.cos(), heading.sin());
            let eps = 1e-6 * speed.max(1e-3);
            // Each wheel's patch velocity moves by at most |dv| + |dω| |r| under a difference.
            let reach = 4.0 * eps * (1.0 + 2.0);
            if car.iter().any(|w| near_a_kink(w, 0.8, c, s, vel + perp(rotate(w.position, c, s)) * omega, reach)) {
                continue;
            }
            let (f, k) = load_and_stiffness(&car, 0.8, false, heading, (vel, omega));
            let l = load(&car, 0.8, heading, vel, omega, false);
            let scale = l.force.norm() + l.moment.abs();
            assert!((f.x - l.force.x).abs() + (f.y - l.force.y).abs() + (f.z - l.moment).abs() < 1e-9 * scale);
            for col in 0..3 {
                let at = |sign: f64| {
                    let mut w = [vel.x, vel.y, omega];
                    w[col] += sign * eps;
                    let l = load(&car, 0.8, heading, V2::new(w[0], w[1]), w[2], false);
                    [l.force.x, l.force.y, l.moment]
                };
                let (p, m) = (at(1.0), at(-1.0));
                for row in 0..3 {
                    let diff = (p[row] - m[row]) / (2.0 * eps);
                    // Slopes are of the order of force over speed in both regimes.
                    let tol = 1e-5 * scale / speed + 1e-6;
                    assert!(
                        (diff - k[(row, col)]).abs() < tol,
                        "v {vel:?} omega {omega}: K[{row},{col}] = {} against {diff}",
                        k[(row, col)]
                    );
                }
            }
            checked += 1;
        }
        println!("checked {checked}");
        assert!(checked > 1500, "only {checked} states away from the kinks");
    }

    fn four(mass: f64) -> Vec<Wheel> {
        wheels(mass, 9.81, 1.2, 2.7, 1.5, 1.5, &[])
    }

    #[test]
    fn static_loads_carry_the_weight_and_balance_about_the_cg() {
        let w = four(1500.0);
        let total: f64 = w.iter().map(|w| w.normal_load_n).sum();
        assert!((total - 1500.0 * 9.81).abs() < 1e-9);
        let moment: f64 = w.iter().map(|w| w.normal_load_n * w.position.x).sum();
        assert!(moment.abs() < 1e-9);
    }

    #[test]
    fn a_locked_skid_pulls_with_mu_times_weight() {
        let mut w = four(1500.0);
        for x in &mut w {
            x.locked = true;
        }
        let l = load(&w, 0.8, 0.3, V2::new(10.0, 2.0), 0.0, false);
        assert!((l.force.norm() - 0.8 * 1500.0 * 9.81).abs() < 1e-6);
        assert!(l.force.dot(&V2::new(10.0, 2.0)) < 0.0);
        assert!(l.moment.abs() < 1e-6);
    }

    #[test]
    fn rolling_wheels_resist_side_slip_up_to_the_friction_circle() {
        let w = four(1500.0);
        // Sliding sideways at 1 m/s while rolling forward at 10 m/s: a lateral force against it.
        let l = load(&w, 0.8, 0.0, V2::new(10.0, 1.0), 0.0, false);
        assert!(l.force.y < 0.0);
        // Sideways at 10 m/s: saturated at the friction circle.
        let l = load(&w, 0.8, 0.0, V2::new(0.5, 10.0), 0.0, false);
        assert!(l.force.norm() <= 0.8 * 1500.0 * 9.81 + 1e-6);
        assert!(l.force.norm() > 0.7 * 1500.0 * 9.81);
    }

    /// The kick is implicit in the tyres' damping. A car rolling at 0.2 m/s with a side slip of
    /// 1 mm/s (its CG halfway between the axles, so the side forces have no moment) has a side
    /// force `F = -C m g atan(v_t / v_l)`, damped across by `c = C m g v_l / (v_l² + v_t²)` (the
    /// cornering coefficient times the weight, over the rolling speed), and along it the rolling
    /// resistance takes `f_rr g h` whatever the damping. Over a step of 5 ms the side slip
    /// changes by `h (F + K_tl Δv_l) / (m + h c)` (with `K_tl = C m g v_t / (v_l² + v_t²)`, the
    /// side force's growth as the car slows): it keeps about `m / (m + h c)` of itself, 0.26,
    /// where an explicit kick, `1 - h c / m`, would reverse it to -1.8 times.
    #[test]
    fn the_kick_damps_a_side_slip_implicitly() {
        let w = wheels(1500.0, 9.81, 1.35, 2.7, 1.5, 1.5, &[]);
        let (m, g, h, vl, vt) = (1500.0, 9.81, 0.005, 0.2, 0.001);
        let (dv, dw) = kick(&w, 0.8, false, 0.0, (V2::new(vl, vt), 0.0), (m, 2500.0), h);
        let along = -ROLLING_RESISTANCE * g * h;
        assert!((dv.x - along).abs() < 1e-9 * along.abs(), "{} vs {along}", dv.x);
        let cmg = CORNERING_COEFFICIENT_PER_RAD * m * g;
        let (c, k_tl) = (cmg * vl / (vl * vl + vt * vt), cmg * vt / (vl * vl + vt * vt));
        let exact = h * (-cmg * (vt / vl).atan() + k_tl * along) / (m + h * c);
        println!(
            "side slip kept {}, exactly {}, m / (m + h c) = {}",
            1.0 + dv.y / vt,
            1.0 + exact / vt,
            m / (m + h * c)
        );
        assert!((dv.y - exact).abs() < 1e-6 * exact.abs(), "{} vs {exact}", dv.y);
        assert!((1.0 + dv.y / vt - m / (m + h * c)).abs() < 0.01 && 1.0 - h * c / m < -1.5);
        assert!(dw.abs() < 1e-9, "no yaw: {dw}");
    }

    /// Each wheel's force derivative against central differences of its force, on every branch:
    /// locked and rolling, below and above the regularisation speed, inside and on the friction
    /// circle, braked, steered, rolling forwards and backwards. Velocities within `4 eps` of a
    /// branch's edge (the circle, the regularisation speed, zero rolling speed) are left out: a
    /// difference across an edge is not a derivative.
    #[test]
    fn the_force_derivative_is_the_forces_slope() {
        let mut wheel = four(1500.0).remove(0);
        let mut checked = [0usize; 2];
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for k in 0..4000 {
            wheel.locked = k % 2 == 0;
            wheel.brake = if k % 3 == 0 { 0.5 } else { 0.0 };
            let steer: f64 = if k % 5 == 0 { 0.3 } else { 0.0 };
            wheel.steer_dir = V2::new(steer.cos(), steer.sin());
            let heading = 6.0 * next();
            let (c, s) = (heading.cos(), heading.sin());
            // Patch speeds from 1 mm/s to 30 m/s, log-uniform, in every direction.
            let speed = 1e-3 * (3e4f64).powf(next());
            let angle = 6.3 * next();
            let v = V2::new(angle.cos(), angle.sin()) * speed;
            let eps = 1e-6 * speed;
            if near_a_kink(&wheel, 0.8, c, s, v, 4.0 * eps) {
                continue;
            }
            let (f, slope) = wheel_force(&wheel, 0.8, false, c, s, v);
            for (col, e) in [V2::x(), V2::y()].into_iter().enumerate() {
                let (fp, _) = wheel_force(&wheel, 0.8, false, c, s, v + e * eps);
                let (fm, _) = wheel_force(&wheel, 0.8, false, c, s, v - e * eps);
                let diff = (fp - fm) / (2.0 * eps);
                let scale = f.norm() / speed + 1e-9;
                let err = (diff - slope.column(col)).norm();
                assert!(err < 1e-5 * scale, "k {k} v {v:?}: {diff:?} against {:?}", slope.column(col));
            }
            checked[usize::from(wheel.locked)] += 1;
        }
        println!("checked rolling {} and locked {}", checked[0], checked[1]);
        assert!(checked.iter().all(|&n| n > 1500));
    }

    /// A locked wheel's force is linear in the patch velocity below the regularisation speed, so
    /// its slope at rest is the one next to it (a rolling wheel's has none there, and is zero).
    #[test]
    fn a_locked_wheel_at_rest_has_the_slope_next_to_it() {
        let mut wheel = four(1500.0).remove(0);
        wheel.locked = true;
        let (f0, slope0) = wheel_force(&wheel, 0.8, false, 1.0, 0.0, V2::zeros());
        assert_eq!(f0, V2::zeros());
        let (_, near) = wheel_force(&wheel, 0.8, false, 1.0, 0.0, V2::new(1e-4, 2e-4));
        assert!((slope0 - near).norm() < 1e-9 * near.norm(), "{slope0} vs {near}");
        assert!((slope0[(0, 0)] + 0.8 * wheel.normal_load_n / SLIP_REGULARISATION_MPS).abs() < 1e-9);
        wheel.locked = false;
        assert_eq!(wheel_force(&wheel, 0.8, false, 1.0, 0.0, V2::zeros()).1, Matrix2::zeros());
    }

    /// A push through the CG uses every wheel's circle to the same fraction, `|F| / (mu m g)`; a
    /// pure moment on wheels at the corners of a square with equal loads (whose levers cancel in
    /// the sum of forces) uses `|M| / (mu N sum |r_i|)`.
    #[test]
    fn grip_utilisation_of_a_central_push_and_of_a_pure_moment() {
        let w = four(1500.0);
        let grip = 0.8 * 1500.0 * 9.81;
        for (f, share) in [(V2::new(0.5 * grip, 0.0), 0.5), (V2::new(-0.6, 0.8) * (0.9 * grip), 0.9)] {
            let t = grip_utilisation(&w, 0.8, f, 0.0).expect("solved");
            assert!((t - share).abs() < 1e-6, "{t} vs {share}");
        }
        let square = wheels(1500.0, 9.81, 1.0, 2.0, 2.0, 2.0, &[]);
        let m_grip = grip * 2f64.sqrt();
        let t = grip_utilisation(&square, 0.8, V2::zeros(), 0.7 * m_grip).expect("solved");
        assert!((t - 0.7).abs() < 1e-6, "{t}");
        // The CG on the front axle: the rear wheels carry nothing, the front ones everything.
        let front = wheels(1500.0, 9.81, 0.0, 2.7, 1.5, 1.5, &[]);
        let t = grip_utilisation(&front, 0.8, V2::new(0.0, 0.5 * grip), 0.0).expect("solved");
        assert!((t - 0.5).abs() < 1e-6, "{t}");
        // Beyond the sum of the circles, or their moment: no solve.
        assert_eq!(grip_utilisation(&w, 0.8, V2::new(1.01 * grip, 0.0), 0.0), Some(f64::INFINITY));
        assert_eq!(grip_utilisation(&square, 0.8, V2::zeros(), -1.01 * m_grip), Some(f64::INFINITY));
    }

    /// For any motion the vehicle could start (a turn about a point `p`, or a slide), the tyres'
    /// friction can take out at most `sum mu N_i |v_i|` of the push's power (the maximum
    /// dissipation principle). So the utilisation is at least the push's moment about `p` over
    /// the wheels' `sum mu N_i |r_i - p|`, for every `p`, and the solved one is the largest of
    /// these (convex duality): checked against a fine search over `p` for pushes at a corner.
    #[test]
    fn grip_utilisation_is_the_worst_turning_point_of_the_push() {
        let w = four(1500.0);
        let mu = 0.8;
        let grip = mu * 1500.0 * 9.81;
        // A side push at the front corner, and an oblique one behind the rear axle.
        for (f, at) in
            [(V2::new(0.0, -0.3 * grip), V2::new(2.2, 0.8)), (V2::new(0.25, 0.2) * grip, V2::new(-2.0, -0.8))]
        {
            let m = crate::geometry::cross(at, f);
            let t = grip_utilisation(&w, mu, f, m).expect("solved");
            let mut best = f.norm() / grip;
            let friction_moment =
                |p: V2| -> f64 { w.iter().map(|w| mu * w.normal_load_n * (w.position - p).norm()).sum() };
            let mut search = |centre: V2, half: f64| {
                let mut arg = centre;
                for i in -100..=100 {
                    for j in -100..=100 {
                        let p = centre + V2::new(i as f64, j as f64) * (half / 100.0);
                        let r = (m - crate::geometry::cross(p, f)).abs() / friction_moment(p);
                        if r > best {
                            best = r;
                            arg = p;
                        }
                    }
                }
                arg
            };
            let coarse = search(V2::zeros(), 10.0);
            let fine = search(coarse, 0.1);
            search(fine, 0.002);
            assert!(t >= best - 1e-6, "below a turning point's bound: {t} < {best}");
            assert!(t <= best * (1.0 + 1e-4), "{t} vs the best turning point {best}");
            println!("{t} against {} for the force alone", f.norm() / grip);
            assert!(t > f.norm() / grip * 1.1, "the moment matters: {t}");
        }
    }

    /// [`holds_push`] takes the push in world axes and judges it in the vehicle's. The wheels of
    /// a car are not round its CG the same way along it and across it, nor ahead of it and behind
    /// (wheelbase 2.7 m, track 1.5 m, CG 1.2 m behind the front axle): a side push at the front
    /// bumper (2.2 m ahead of the CG), the same force the other way with the same moment (a push
    /// at the rear bumper), and the same force along the car each use a different fraction of
    /// the grip. Scaled between them, some are held and some not, and a car turned by ±90 deg or
    /// 180 deg must judge the world pushes that are these in its axes alike.
    #[test]
    fn a_push_is_judged_in_the_vehicle_axes() {
        let (w, mu) = (four(1500.0), 0.8);
        let grip = mu * 1500.0 * 9.81;
        let side = V2::new(0.0, -0.3 * grip);
        let moment = crate::geometry::cross(V2::new(2.2, 0.0), side);
        let utilisation = |local: V2| grip_utilisation(&w, mu, local, moment).expect("solved");
        let along = V2::new(0.3 * grip, 0.0);
        let t = [utilisation(side), utilisation(-side), utilisation(along)];
        println!("{t:?}");
        let (lo, hi) = (t.iter().copied().fold(f64::MAX, f64::min), t.iter().copied().fold(0.0, f64::max));
        assert!(hi / lo > 1.1, "{t:?}");
        // The scale puts the middle of the three on the side of the least.
        let mut sorted = t;
        sorted.sort_by(f64::total_cmp);
        let s = 2.0 / (sorted[1] + sorted[2]);
        let held = |local: V2| s * utilisation(local) <= 1.0;
        assert!(t.iter().any(|&x| s * x <= 0.98) && t.iter().any(|&x| s * x >= 1.02), "{t:?} at {s}");
        let (x, y) = (V2::new(0.3 * grip, 0.0), V2::new(0.0, 0.3 * grip));
        // Facing world y (90 deg), world x is the car's right (vehicle -y) and world y its front;
        // facing world -y, world x is its left; facing world -x, world -x is its front.
        let quarter = std::f64::consts::FRAC_PI_2;
        for (heading, world, local) in [
            (0.0, side, side),
            (0.0, -side, -side),
            (0.0, along, along),
            (quarter, x, side),
            (quarter, -x, -side),
            (quarter, y, along),
            (-quarter, x, -side),
            (-quarter, -x, side),
            (std::f64::consts::PI, -x, along),
            (std::f64::consts::PI, y, side),
        ] {
            assert_eq!(
                holds_push(&w, mu, heading, world * s, moment * s),
                held(local),
                "heading {heading}, push {world:?}"
            );
        }
    }

    /// The two bounds [`holds_push`] decides most pushes by hold the solved utilisation between
    /// them, for pushes of every direction, size and lever over a car's outline.
    #[test]
    fn the_bounds_of_the_utilisation_hold_it_between_them() {
        let w = four(1400.0);
        let mu = 0.75;
        let grip = mu * 1400.0 * 9.81;
        let polar: f64 = w.iter().map(|w| mu * w.normal_load_n * w.position.norm_squared()).sum();
        let r_max = w.iter().map(|w| w.position.norm()).fold(0.0, f64::max);
        let (mut decided, mut solved) = (0, 0);
        for k in 0..400 {
            // A deterministic spread of pushes: angle, size up to 1.2 times the grip, a point on
            // a 4.6 m by 1.8 m outline.
            let x = k as f64;
            let dir = V2::new((x * 2.399).cos(), (x * 2.399).sin());
            let f = dir * grip * (1.2 * (x * 0.618).fract());
            let at = V2::new(2.3 * (x * 1.3).sin(), 0.9 * (x * 0.7).cos().signum());
            let m = crate::geometry::cross(at, f);
            let t = grip_utilisation(&w, mu, f, m).expect("solved");
            let above = f.norm() / grip + m.abs() * r_max / polar;
            if t.is_infinite() {
                // Beyond the sum of the circles or their moment, unsolved.
                assert!(!holds_push(&w, mu, 0.0, f, m) && above > 1.0, "push {k}");
                decided += 1;
                continue;
            }
            assert!(t <= above + 1e-7, "push {k}: {t} above the upper bound {above}");
            let below = std::iter::once(V2::zeros())
                .chain(w.iter().map(|w| w.position))
                .map(|p| {
                    let d: f64 = w.iter().map(|w| mu * w.normal_load_n * (w.position - p).norm()).sum();
                    (m - crate::geometry::cross(p, f)).abs() / d
                })
                .fold(f.norm() / grip, f64::max);
            assert!(t >= below - 1e-7, "push {k}: {t} below the lower bound {below}");
            assert_eq!(holds_push(&w, mu, 0.0, f, m), t <= 1.0, "push {k}: utilisation {t}");
            if above <= 1.0 || below > 1.0 {
                decided += 1;
            } else {
                solved += 1;
            }
        }
        println!("{decided} decided by the bounds, {solved} solved");
        assert!(solved > 0 && decided > solved);
    }
}
