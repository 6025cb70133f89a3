//! The rigid-body field of a reference body and the circles of constant acceleration (COCA).
//!
//! At any instant a point `r` of a body (vehicle frame, from the CG) moves with
//! `v_P = v + ω × r` and accelerates with `a_P = a + α × r - ω² r` (the method page, as eq. 1 of
//! the paper). In the plane the map `r ↦ a_P` is affine with the matrix `[[-ω², -α], [α, -ω²]]`,
//! a rotation-dilation by `sqrt(α² + ω⁴)`: points of equal acceleration lie on circles about the
//! one point that does not accelerate, the acceleration pole.

use serde::{Deserialize, Serialize};

use crate::geometry::{V2, perp};

/// Acceleration of the body point `r` (all in the same frame).
pub fn point_acceleration(a: V2, alpha: f64, omega: f64, r: V2) -> V2 {
    a + perp(r) * alpha - r * (omega * omega)
}

/// Velocity of the body point `r`.
pub fn point_velocity(v: V2, omega: f64, r: V2) -> V2 {
    v + perp(r) * omega
}

/// The COCA of a vehicle at one instant, in its own frame.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Coca {
    pub t_s: f64,
    /// Acceleration of the CG, vehicle frame, in g.
    pub accel_cg_g: [f64; 2],
    pub angular_accel_rads2: f64,
    pub yaw_rate_rads: f64,
    /// The point of zero acceleration (vehicle frame); `null` for a pure translation, where every
    /// point accelerates alike and there are no circles.
    pub pole_m: Option<[f64; 2]>,
    /// Acceleration levels of the circles, in g, and their radii about the pole, in metres.
    pub levels_g: Vec<f64>,
    pub radii_m: Vec<f64>,
}

/// Default acceleration levels of the circles (g).
pub const COCA_LEVELS_G: [f64; 6] = [5.0, 10.0, 20.0, 30.0, 40.0, 60.0];

/// The COCA for CG acceleration `a` (vehicle frame, m/s²), angular acceleration `alpha` and yaw
/// rate `omega`, with circles at `levels_g`.
pub fn coca(t_s: f64, a: V2, alpha: f64, omega: f64, levels_g: &[f64], g: f64) -> Coca {
    let w2 = omega * omega;
    let det = w2 * w2 + alpha * alpha;
    let (pole, radii) = if det > 1e-18 {
        // Solve [[-ω², -α], [α, -ω²]] r = -a.
        let rx = (-w2 * -a.x + alpha * -a.y) / det;
        let ry = (-alpha * -a.x - w2 * -a.y) / det;
        let k = det.sqrt();
        (Some([rx, ry]), levels_g.iter().map(|l| l * g / k).collect())
    } else {
        (None, Vec::new())
    };
    Coca {
        t_s,
        accel_cg_g: [a.x / g, a.y / g],
        angular_accel_rads2: alpha,
        yaw_rate_rads: omega,
        pole_m: pole,
        levels_g: if pole.is_some() { levels_g.to_vec() } else { Vec::new() },
        radii_m: radii,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pole_does_not_accelerate_and_the_circles_carry_their_level() {
        for (a, alpha, omega) in
            [(V2::new(-250.0, 40.0), 35.0, 1.5), (V2::new(10.0, -300.0), -80.0, 0.0), (V2::new(0.0, 0.0), 0.0, 3.0)]
        {
            let c = coca(0.1, a, alpha, omega, &COCA_LEVELS_G, 9.81);
            let p = c.pole_m.expect("rotating");
            let pole = V2::new(p[0], p[1]);
            assert!(point_acceleration(a, alpha, omega, pole).norm() < 1e-9);
            for (level, r) in c.levels_g.iter().zip(&c.radii_m) {
                for k in 0..12 {
                    let th = k as f64 * std::f64::consts::FRAC_PI_6;
                    let q = pole + V2::new(th.cos(), th.sin()) * *r;
                    let acc = point_acceleration(a, alpha, omega, q).norm() / 9.81;
                    assert!((acc - level).abs() < 1e-9 * level.max(1.0), "{acc} vs {level}");
                }
            }
        }
        // Pure translation: no pole.
        assert!(coca(0.0, V2::new(1.0, 0.0), 0.0, 0.0, &COCA_LEVELS_G, 9.81).pole_m.is_none());
    }
}
