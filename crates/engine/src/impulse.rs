//! The impulse–momentum collision model (Kudlich–Slibar, as PC-Crash applies it; in Brach's
//! planar rigid-body notation): two rigid bodies, one instant of contact at a point of impact with
//! a contact plane, a restitution and a friction between the vehicles.
//!
//! With `r_i` the arm from CG `i` to the point of impact and `p_i = perp(r_i)`, an impulse `P` on
//! body 2 (and `-P` on body 1) changes the velocity of body 1's point relative to body 2's point by
//! `-K·P`, `K = (1/m1 + 1/m2)·I + p1·p1ᵀ/J1 + p2·p2ᵀ/J2`.
//! - **Compression** ends when the points move together. A *full* (sticking) impact stops all
//!   relative motion: `P_c = K⁻¹·u`, valid while `|P_c·t| <= mu·P_c·n`.
//! - Otherwise the impact is *sliding*: the impulse lies on the friction cone,
//!   `P = P_n·(n + s·mu·t)` with `s` the sign of the sticking impulse's tangential part, and
//!   compression ends when the normal relative velocity vanishes.
//! - **Restitution** (Kudlich–Slibar): the restitution impulse is `e` times the compression impulse,
//!   so `P = (1 + e)·P_c`.
//!
//! The backward mode finds the pre-impact speeds (directions given) whose forward solution
//! matches given post-impact velocities and yaw rates, by linear least squares: within one
//! impact type the model is linear in the speeds.

use nalgebra::{DMatrix, DVector, Matrix2};
use serde::{Deserialize, Serialize};

use crate::error::InputError;
use crate::geometry::{V2, cross, perp, rotate};
use crate::scenario::{Check, Position, Velocity, limits};

pub const IMPULSE_FORMAT: &str = "recontour-impulse/1";
pub const IMPULSE_RESULT_FORMAT: &str = "recontour-impulse-result/1";
const KMH: f64 = 3.6;

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct ImpulseInput {
    pub format: String,
    #[serde(default)]
    pub name: String,
    pub vehicles: Vec<ImpulseVehicle>,
    pub impact: ImpactConfig,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backward: Option<Backward>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct ImpulseVehicle {
    pub id: String,
    pub mass_kg: f64,
    pub yaw_inertia_kgm2: f64,
    pub position: Position,
    /// Pre-impact velocity. In backward mode `speed_kmh` is only the starting guess (any value,
    /// 0 included); the direction is what counts.
    pub velocity: Velocity,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct ImpactConfig {
    /// Point of impact, global frame.
    pub point_m: [f64; 2],
    /// Direction of the contact plane (its tangent), degrees counter-clockwise from +X.
    pub plane_deg: f64,
    pub restitution: f64,
    pub friction: f64,
}

/// Backward mode: the post-impact motion of both vehicles.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Backward {
    pub post_impact: Vec<Velocity>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct ImpulseResult {
    pub format: String,
    pub mode: String,
    /// `full` (the points stick at the end of compression) or `sliding`.
    pub impact_type: String,
    /// Impulse on the second vehicle (global frame), and its normal and tangential parts.
    pub impulse_ns: [f64; 2],
    pub impulse_normal_ns: f64,
    pub impulse_tangential_ns: f64,
    /// Unit normal of the contact plane, pointing from the first vehicle towards the second.
    pub normal: [f64; 2],
    /// Velocity of the first vehicle's point of impact relative to the second's: before, at the
    /// end of compression, after.
    pub closing_velocity_mps: [f64; 2],
    pub compression_velocity_mps: [f64; 2],
    pub separation_velocity_mps: [f64; 2],
    pub kinetic_before_j: f64,
    pub kinetic_after_j: f64,
    pub energy_dissipated_j: f64,
    pub vehicles: Vec<ImpulseVehicleResult>,
    /// Backward mode: the speeds found and how well the forward solution meets the given motion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backward: Option<BackwardResult>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct ImpulseVehicleResult {
    pub id: String,
    pub vs_kmh: f64,
    pub vf_kmh: f64,
    pub direction_before_deg: f64,
    pub direction_after_deg: f64,
    pub yaw_rate_before_degs: f64,
    pub yaw_rate_after_degs: f64,
    pub delta_v_kmh: f64,
    /// In the vehicle's frame (x forward, y left).
    pub delta_v_x_kmh: f64,
    pub delta_v_y_kmh: f64,
    /// Direction the impulse came from, vehicle frame, as in `recontour-result/1`.
    pub pdof_deg: f64,
    pub pdof_clock: u8,
    pub velocity_after_mps: [f64; 2],
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct BackwardResult {
    pub speeds_kmh: Vec<f64>,
    /// Largest difference between the forward solution and the given post-impact velocities
    /// (km/h) and yaw rates (deg/s).
    pub velocity_misfit_kmh: f64,
    pub yaw_rate_misfit_degs: f64,
}

struct Body {
    m: f64,
    j: f64,
    x: V2,
    heading: f64,
    v: V2,
    w: f64,
}

/// The result of one forward solve, in SI.
#[derive(Clone, Copy, Debug)]
pub struct Solution {
    pub impulse: V2,
    pub full: bool,
    pub v_after: [V2; 2],
    pub w_after: [f64; 2],
    pub u_before: V2,
    pub u_compression: V2,
    pub u_after: V2,
    pub n: V2,
}

/// Forward solve in SI. `n` is the unit plane normal from body 1 towards body 2.
fn solve_bodies(b: &[Body; 2], point: V2, n: V2, e: f64, mu: f64) -> Result<Solution, String> {
    let t = perp(n);
    let r1 = point - b[0].x;
    let r2 = point - b[1].x;
    let (p1, p2) = (perp(r1), perp(r2));
    let u = (b[0].v + p1 * b[0].w) - (b[1].v + p2 * b[1].w);
    if u.dot(&n) <= 0.0 {
        return Err(format!(
            "the vehicles do not approach each other at the point of impact (closing speed along the normal {:.3} m/s)",
            u.dot(&n)
        ));
    }
    let k = Matrix2::identity() * (1.0 / b[0].m + 1.0 / b[1].m)
        + p1 * p1.transpose() / b[0].j
        + p2 * p2.transpose() / b[1].j;
    let kinv = k.try_inverse().ok_or("the impact's mass matrix is singular")?;
    let pc = kinv * u;
    let (pc, full) = if pc.dot(&t).abs() <= mu * pc.dot(&n) {
        (pc, true)
    } else {
        let s = pc.dot(&t).signum();
        let d = n + t * (s * mu);
        let pn = u.dot(&n) / n.dot(&(k * d));
        (d * pn, false)
    };
    let impulse = pc * (1.0 + e);
    let v_after = [b[0].v - impulse / b[0].m, b[1].v + impulse / b[1].m];
    let w_after = [b[0].w - p1.dot(&impulse) / b[0].j, b[1].w + p2.dot(&impulse) / b[1].j];
    Ok(Solution {
        impulse,
        full,
        v_after,
        w_after,
        u_before: u,
        u_compression: u - k * pc,
        u_after: u - k * impulse,
        n,
    })
}

fn check(input: &ImpulseInput) -> Result<(), Vec<InputError>> {
    let mut errors = Vec::new();
    if let Err(e) = crate::scenario::check_format(&input.format, IMPULSE_FORMAT, "format") {
        errors.push(e);
    }
    if input.vehicles.len() != 2 {
        errors.push(InputError::new("vehicles", format!("expected exactly 2 vehicles, got {}", input.vehicles.len())));
    }
    let mut c = Check::new();
    for (i, v) in input.vehicles.iter().enumerate() {
        c.range(format_args!("vehicles[{i}].mass_kg"), v.mass_kg, limits::MASS_KG.0, limits::MASS_KG.1);
        let (lo, hi) = limits::YAW_INERTIA_KGM2;
        c.range(format_args!("vehicles[{i}].yaw_inertia_kgm2"), v.yaw_inertia_kgm2, lo, hi);
        c.coordinate(format_args!("vehicles[{i}].position.x_m"), v.position.x_m, limits::SCENE_M);
        c.coordinate(format_args!("vehicles[{i}].position.y_m"), v.position.y_m, limits::SCENE_M);
        c.finite(format_args!("vehicles[{i}].position.heading_deg"), v.position.heading_deg);
        if !(v.velocity.speed_kmh >= 0.0 && v.velocity.speed_kmh < 500.0) {
            c.fail(format_args!("vehicles[{i}].velocity.speed_kmh"), "expected a speed in [0, 500)");
        }
    }
    if let Some(b) = &input.backward {
        for (i, v) in b.post_impact.iter().enumerate() {
            c.range(format_args!("backward.post_impact[{i}].speed_kmh"), v.speed_kmh, 0.0, 500.0);
            if let Some(d) = v.direction_deg {
                c.finite(format_args!("backward.post_impact[{i}].direction_deg"), d);
            }
            if let Some(w) = v.yaw_rate_degs {
                c.range(format_args!("backward.post_impact[{i}].yaw_rate_degs"), w, -2000.0, 2000.0);
            }
        }
    }
    for k in 0..2 {
        c.coordinate(format_args!("impact.point_m[{k}]"), input.impact.point_m[k], limits::SCENE_M);
    }
    errors.append(&mut c.errors);
    let c = &input.impact;
    if !(c.restitution >= 0.0 && c.restitution <= 1.0) {
        errors
            .push(InputError::new("impact.restitution", format!("expected a number in [0, 1], got {}", c.restitution)));
    }
    if !(c.friction >= 0.0 && c.friction <= 3.0) {
        errors.push(InputError::new("impact.friction", format!("expected a number in [0, 3], got {}", c.friction)));
    }
    if !c.plane_deg.is_finite() {
        errors.push(InputError::new("impact.plane_deg", "expected a finite angle"));
    }
    if let Some(b) = &input.backward
        && b.post_impact.len() != 2
    {
        errors.push(InputError::new("backward.post_impact", "expected the post-impact motion of both vehicles"));
    }
    if errors.is_empty() { Ok(()) } else { Err(errors) }
}

fn bodies(input: &ImpulseInput, speeds: Option<[f64; 2]>) -> [Body; 2] {
    let mk = |i: usize| {
        let v = &input.vehicles[i];
        let dir = v.velocity.direction_deg.unwrap_or(v.position.heading_deg).to_radians();
        let speed = speeds.map_or(v.velocity.speed_kmh / KMH, |s| s[i]);
        Body {
            m: v.mass_kg,
            j: v.yaw_inertia_kgm2,
            x: V2::new(v.position.x_m, v.position.y_m),
            heading: v.position.heading_deg.to_radians(),
            v: V2::new(dir.cos(), dir.sin()) * speed,
            w: v.velocity.yaw_rate_degs.unwrap_or(0.0).to_radians(),
        }
    };
    [mk(0), mk(1)]
}

/// Unit normal of the contact plane, turned to point from vehicle 1's CG side towards vehicle 2's.
fn normal(input: &ImpulseInput, b: &[Body; 2]) -> V2 {
    let a = input.impact.plane_deg.to_radians();
    let n = perp(V2::new(a.cos(), a.sin()));
    if n.dot(&(b[1].x - b[0].x)) >= 0.0 { n } else { -n }
}

fn kinetic(b: &[Body; 2], v: &[V2; 2], w: &[f64; 2]) -> f64 {
    (0..2).map(|i| 0.5 * b[i].m * v[i].norm_squared() + 0.5 * b[i].j * w[i] * w[i]).sum()
}

fn deg(v: V2) -> f64 {
    v.y.atan2(v.x).to_degrees()
}

/// Runs the model (forward, or backward when the input has `backward`).
pub fn solve(input: &ImpulseInput) -> Result<ImpulseResult, Vec<InputError>> {
    check(input)?;
    let (speeds, back) = match &input.backward {
        None => (None, None),
        Some(bw) => {
            let (s, misfit) = backward_speeds(input, bw)?;
            (Some(s), Some(misfit))
        }
    };
    let b = bodies(input, speeds);
    let n = normal(input, &b);
    let point = V2::new(input.impact.point_m[0], input.impact.point_m[1]);
    let sol = solve_bodies(&b, point, n, input.impact.restitution, input.impact.friction)
        .map_err(|e| vec![InputError::new("impact", e)])?;
    let t = perp(n);
    let vehicles = (0..2)
        .map(|i| {
            let (c, s) = (b[i].heading.cos(), b[i].heading.sin());
            let dv = rotate(sol.v_after[i] - b[i].v, c, -s);
            let on_me = if i == 0 { -sol.impulse } else { sol.impulse };
            let from = rotate(-on_me, c, -s);
            let pdof = from.y.atan2(from.x).to_degrees();
            ImpulseVehicleResult {
                id: input.vehicles[i].id.clone(),
                vs_kmh: b[i].v.norm() * KMH,
                vf_kmh: sol.v_after[i].norm() * KMH,
                direction_before_deg: deg(b[i].v),
                direction_after_deg: deg(sol.v_after[i]),
                yaw_rate_before_degs: b[i].w.to_degrees(),
                yaw_rate_after_degs: sol.w_after[i].to_degrees(),
                delta_v_kmh: dv.norm() * KMH,
                delta_v_x_kmh: dv.x * KMH,
                delta_v_y_kmh: dv.y * KMH,
                pdof_deg: pdof,
                pdof_clock: crate::sim::clock(pdof),
                velocity_after_mps: [sol.v_after[i].x, sol.v_after[i].y],
            }
        })
        .collect();
    let ke0 = kinetic(&b, &[b[0].v, b[1].v], &[b[0].w, b[1].w]);
    let ke1 = kinetic(&b, &sol.v_after, &sol.w_after);
    Ok(ImpulseResult {
        format: IMPULSE_RESULT_FORMAT.into(),
        mode: if input.backward.is_some() { "backward" } else { "forward" }.into(),
        impact_type: if sol.full { "full" } else { "sliding" }.into(),
        impulse_ns: [sol.impulse.x, sol.impulse.y],
        impulse_normal_ns: sol.impulse.dot(&n),
        impulse_tangential_ns: sol.impulse.dot(&t),
        normal: [n.x, n.y],
        closing_velocity_mps: [sol.u_before.x, sol.u_before.y],
        compression_velocity_mps: [sol.u_compression.x, sol.u_compression.y],
        separation_velocity_mps: [sol.u_after.x, sol.u_after.y],
        kinetic_before_j: ke0,
        kinetic_after_j: ke1,
        energy_dissipated_j: ke0 - ke1,
        vehicles,
        backward: back.map(|(vm, wm)| BackwardResult {
            speeds_kmh: speeds.map(|s| s.iter().map(|x| x * KMH).collect()).unwrap_or_default(),
            velocity_misfit_kmh: vm,
            yaw_rate_misfit_degs: wm,
        }),
    })
}

/// Pre-impact speeds (m/s) whose forward solution best matches the post-impact motion, and the
/// remaining misfit (km/h, deg/s). The model is affine in the speeds for a fixed impact type (full,
/// or sliding with a given slip direction), so each candidate type is a linear least-squares
/// problem; the solution whose type is consistent with its own forward solve is kept.
/// Speeds found (m/s) and the misfit (km/h, deg/s).
type BackwardFit = ([f64; 2], (f64, f64));

fn backward_speeds(input: &ImpulseInput, bw: &Backward) -> Result<BackwardFit, Vec<InputError>> {
    let target: Vec<(V2, f64)> = (0..2)
        .map(|i| {
            let v = &bw.post_impact[i];
            let dir = v.direction_deg.unwrap_or(input.vehicles[i].position.heading_deg).to_radians();
            (V2::new(dir.cos(), dir.sin()) * (v.speed_kmh / KMH), v.yaw_rate_degs.unwrap_or(0.0).to_radians())
        })
        .collect();
    // Yaw rates are weighted by a length of 1 m against velocities.
    let residual = |s: [f64; 2]| -> Option<DVector<f64>> {
        let b = bodies(input, Some(s));
        let n = normal(input, &b);
        let sol = solve_bodies(
            &b,
            V2::new(input.impact.point_m[0], input.impact.point_m[1]),
            n,
            input.impact.restitution,
            input.impact.friction,
        )
        .ok()?;
        Some(DVector::from_vec(vec![
            sol.v_after[0].x - target[0].0.x,
            sol.v_after[0].y - target[0].0.y,
            sol.v_after[1].x - target[1].0.x,
            sol.v_after[1].y - target[1].0.y,
            sol.w_after[0] - target[0].1,
            sol.w_after[1] - target[1].1,
        ]))
    };
    // Start from momentum conservation alone (directions given), then Gauss–Newton: the residual is
    // piecewise affine, so each step lands on the least-squares solution of the current impact type.
    let b0 = bodies(input, Some([1.0, 1.0]));
    let (e1, e2) = (b0[0].v, b0[1].v);
    let total = target[0].0 * b0[0].m + target[1].0 * b0[1].m;
    let a = Matrix2::new(b0[0].m * e1.x, b0[1].m * e2.x, b0[0].m * e1.y, b0[1].m * e2.y);
    let mut s = match a.try_inverse() {
        Some(inv) if cross(e1, e2).abs() > 1e-6 => {
            let x = inv * total;
            [x.x.max(0.1), x.y.max(0.1)]
        }
        _ => {
            [input.vehicles[0].velocity.speed_kmh.max(10.0) / KMH, input.vehicles[1].velocity.speed_kmh.max(10.0) / KMH]
        }
    };
    for _ in 0..30 {
        let Some(r0) = residual(s) else {
            return Err(vec![InputError::new(
                "backward",
                "no pre-impact speeds make the vehicles approach at the point of impact",
            )]);
        };
        let h = 1e-6;
        let mut jac = DMatrix::<f64>::zeros(6, 2);
        for k in 0..2 {
            let mut sp = s;
            sp[k] += h;
            let rp = residual(sp).unwrap_or_else(|| r0.clone());
            for row in 0..6 {
                jac[(row, k)] = (rp[row] - r0[row]) / h;
            }
        }
        let step = match jac.clone().svd(true, true).solve(&(-&r0), 1e-12) {
            Ok(x) => x,
            Err(_) => break,
        };
        s = [s[0] + step[0], s[1] + step[1]];
        if step.norm() < 1e-13 {
            break;
        }
    }
    let r = residual(s)
        .ok_or_else(|| vec![InputError::new("backward", "the solution does not make the vehicles approach")])?;
    let vm = (0..4).map(|k| r[k].abs()).fold(0.0, f64::max) * KMH;
    let wm = r[4].abs().max(r[5].abs()).to_degrees();
    Ok((s, (vm, wm)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(v1: f64, v2: f64, point: [f64; 2], plane: f64, e: f64, mu: f64) -> ImpulseInput {
        ImpulseInput {
            format: IMPULSE_FORMAT.into(),
            name: "test".into(),
            vehicles: vec![
                ImpulseVehicle {
                    id: "A".into(),
                    mass_kg: 1200.0,
                    yaw_inertia_kgm2: 1800.0,
                    position: Position { x_m: -2.0, y_m: 0.0, heading_deg: 0.0 },
                    velocity: Velocity { speed_kmh: v1, direction_deg: None, yaw_rate_degs: None },
                },
                ImpulseVehicle {
                    id: "B".into(),
                    mass_kg: 1500.0,
                    yaw_inertia_kgm2: 2500.0,
                    position: Position { x_m: 2.0, y_m: 0.0, heading_deg: 180.0 },
                    velocity: Velocity { speed_kmh: v2, direction_deg: None, yaw_rate_degs: None },
                },
            ],
            impact: ImpactConfig { point_m: point, plane_deg: plane, restitution: e, friction: mu },
            backward: None,
        }
    }

    #[test]
    fn collinear_central_impact_is_the_closed_form() {
        let r = solve(&input(50.0, 20.0, [0.0, 0.0], 90.0, 0.3, 0.5)).expect("solves");
        let v = (50.0 + 20.0) / KMH;
        let dv1 = 1.3 * v * 1500.0 / 2700.0 * KMH;
        let dv2 = 1.3 * v * 1200.0 / 2700.0 * KMH;
        assert!((r.vehicles[0].delta_v_kmh - dv1).abs() < 1e-12 * dv1);
        assert!((r.vehicles[1].delta_v_kmh - dv2).abs() < 1e-12 * dv2);
        assert_eq!(r.impact_type, "full");
    }
}
