//! Two box bodies on a collision course, as the random-scenario test generates them: A at the
//! origin heading east, B on a circle clear of A, driving roughly at A.

use super::{box_body, placed, scenario};
use recontour_engine::scenario::Scenario;

/// Everything that varies between the generated scenarios (masses, sizes, Campbell A and B,
/// restitution, shear ratio, speeds, layout angles, friction between the cars, nodes, step, and
/// whether the contour is generated from the dimensions instead of given as four corners).
#[derive(Debug, Clone)]
pub struct Params {
    pub m: [f64; 2],
    pub len: [f64; 2],
    pub wid: [f64; 2],
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub e: [f64; 2],
    pub t: [f64; 2],
    pub speed: [f64; 2],
    pub bearing_deg: f64,
    pub aim_deg: f64,
    pub heading_b_deg: f64,
    pub mu: f64,
    pub nodes: usize,
    pub dt_ms: f64,
    pub generated: bool,
}

pub fn build(p: &Params) -> Scenario {
    let mut defs: Vec<_> =
        (0..2).map(|i| box_body(["a", "b"][i], p.m[i], p.len[i], p.wid[i], p.a[i], p.b[i], p.e[i], p.t[i])).collect();
    if p.generated {
        for d in &mut defs {
            d.contour_m = None;
        }
    }
    // A at the origin heading east; B on a circle clear of A, driving roughly at A.
    let r = 0.5 * (p.len[0].hypot(p.wid[0]) + p.len[1].hypot(p.wid[1])) + 0.05;
    let bearing = p.bearing_deg.to_radians();
    let (xb, yb) = (r * bearing.cos(), r * bearing.sin());
    let towards_a = (-yb).atan2(-xb).to_degrees() + p.aim_deg;
    let mut b = placed("B", defs[1].clone(), xb, yb, p.heading_b_deg, p.speed[1]);
    b.velocity.direction_deg = Some(towards_a);
    let mut s =
        scenario("random", vec![placed("A", defs[0].clone(), 0.0, 0.0, 0.0, p.speed[0]), b], p.dt_ms, p.nodes, p.mu);
    s.solver.as_mut().expect("solver").max_time_s = Some(1.5);
    s
}
