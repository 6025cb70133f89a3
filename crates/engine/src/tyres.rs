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
//! Below [`SLIP_REGULARISATION_MPS`] of patch speed every force shrinks linearly with the speed,
//! which lets a vehicle come to rest without chatter (the force would otherwise flip sign every
//! step); the extra distance this costs a locked skid is `v_reg² / (2 mu g)`, a millimetre.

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

/// The tyre forces on one vehicle, summed: force (global), moment about the CG, and the power they
/// take out of the motion (non-negative: tyres only dissipate).
#[derive(Clone, Copy, Debug, Default)]
pub struct TyreLoad {
    pub force: V2,
    pub moment: f64,
    pub dissipation_w: f64,
    /// Moment of the force about the global origin (for the angular-momentum balance).
    pub moment_origin: f64,
}

/// Tyre forces of a vehicle at CG position `pos`, heading `heading`, velocity `vel`, yaw rate
/// `omega`. `impacted` tells whether its first contact has happened (for `locked_after_impact`).
pub fn load(wheels: &[Wheel], mu: f64, pos: V2, heading: f64, vel: V2, omega: f64, impacted: bool) -> TyreLoad {
    let mut out = TyreLoad::default();
    if mu <= 0.0 {
        return out;
    }
    let (c, s) = (heading.cos(), heading.sin());
    for w in wheels {
        let r = rotate(w.position, c, s);
        let v = vel + perp(r) * omega;
        let speed = v.norm();
        if speed == 0.0 {
            continue;
        }
        let limit = mu * w.normal_load_n;
        let scale = (speed / SLIP_REGULARISATION_MPS).min(1.0);
        let locked = w.locked || (w.locked_after_impact && impacted);
        let f = if locked {
            -v / speed * limit
        } else {
            let el = rotate(w.steer_dir, c, s);
            let et = perp(el);
            let vl = v.dot(&el);
            let vt = v.dot(&et);
            let alpha = vt.atan2(vl.abs());
            let lateral = -CORNERING_COEFFICIENT_PER_RAD * w.normal_load_n * alpha;
            let longitudinal = -vl.signum() * (w.brake * limit + ROLLING_RESISTANCE * w.normal_load_n);
            let mut f = el * longitudinal + et * lateral;
            let m = f.norm();
            if m > limit {
                f *= limit / m;
            }
            f
        } * scale;
        out.force += f;
        out.moment += crate::geometry::cross(r, f);
        out.moment_origin += crate::geometry::cross(pos + r, f);
        out.dissipation_w -= f.dot(&v);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let l = load(&w, 0.8, V2::zeros(), 0.3, V2::new(10.0, 2.0), 0.0, false);
        assert!((l.force.norm() - 0.8 * 1500.0 * 9.81).abs() < 1e-6);
        assert!(l.force.dot(&V2::new(10.0, 2.0)) < 0.0);
        assert!(l.moment.abs() < 1e-6);
        assert!(l.dissipation_w > 0.0);
    }

    #[test]
    fn rolling_wheels_resist_side_slip_up_to_the_friction_circle() {
        let w = four(1500.0);
        // Sliding sideways at 1 m/s while rolling forward at 10 m/s: a lateral force against it.
        let l = load(&w, 0.8, V2::zeros(), 0.0, V2::new(10.0, 1.0), 0.0, false);
        assert!(l.force.y < 0.0);
        // Sideways at 10 m/s: saturated at the friction circle.
        let l = load(&w, 0.8, V2::zeros(), 0.0, V2::new(0.5, 10.0), 0.0, false);
        assert!(l.force.norm() <= 0.8 * 1500.0 * 9.81 + 1e-6);
        assert!(l.force.norm() > 0.7 * 1500.0 * 9.81);
    }
}
