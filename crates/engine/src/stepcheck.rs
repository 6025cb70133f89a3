//! The time-step check (`solver.step_check`): the same scenario run again at half the time step,
//! and how far its results lie from the run's own.
//!
//! Delta-V converges quickly in the time step, rest positions do not always: where two vehicles
//! stay in contact after the impact and slide along each other to rest, the contact and tyre
//! forces of those hundreds of steps are integrated to first order only, and the rest positions
//! move by metres between 5 ms and 1 ms (the oblique example at 55 / 40 km/h and road friction
//! 0.7: 1.2 m from 5 ms to 2.5 ms). A numerical check the expert can quote is worth the extra
//! run: it costs about twice the run itself, so it is asked for, not always done. Without it, a
//! run with such a long contact says so in a warning.

use crate::defaults;
use crate::result::{ImpactSummary, Rest, SimResult, StepCheck, StepCheckLimits, StepCheckVehicle};

/// Compares a run (`base`) with the same scenario at half its time step (`fine`).
pub fn compare(base: &SimResult, fine: &SimResult) -> StepCheck {
    let limits = StepCheckLimits {
        delta_v_kmh: defaults::STEP_CHECK_DELTA_V_KMH,
        rest_m: defaults::STEP_CHECK_REST_M,
        rest_heading_deg: defaults::STEP_CHECK_HEADING_DEG,
    };
    let vehicles: Vec<StepCheckVehicle> = base
        .vehicles
        .iter()
        .zip(&fine.vehicles)
        .map(|(b, f)| {
            let (shift, heading) = match (&b.rest, &f.rest) {
                (Some(rb), Some(rf)) => (Some(distance(rb, rf)), Some(wrap_deg(rf.heading_deg - rb.heading_deg))),
                _ => (None, None),
            };
            StepCheckVehicle {
                id: b.id.clone(),
                delta_v_kmh: f.delta_v_kmh,
                delta_v_change_kmh: f.delta_v_kmh - b.delta_v_kmh,
                vf_change_kmh: f.vf_kmh - b.vf_kmh,
                deformation_energy_change_j: f.deformation_energy_j - b.deformation_energy_j,
                max_crush_change_m: f.max_crush_m - b.max_crush_m,
                rest: f.rest.clone(),
                rest_shift_m: shift,
                rest_heading_change_deg: heading,
                rest_state_agrees: b.rest.is_some() == f.rest.is_some(),
            }
        })
        .collect();
    let max_abs =
        |x: &dyn Fn(&StepCheckVehicle) -> Option<f64>| vehicles.iter().filter_map(x).map(f64::abs).fold(0.0, f64::max);
    let mut c = StepCheck {
        time_step_ms: fine.settings.time_step_ms,
        max_delta_v_change_kmh: max_abs(&|v| Some(v.delta_v_change_kmh)),
        max_rest_shift_m: max_abs(&|v| v.rest_shift_m),
        max_rest_heading_change_deg: max_abs(&|v| v.rest_heading_change_deg),
        vehicles,
        limits,
        within_limits: false,
    };
    c.within_limits = beyond_limits(&c).is_empty();
    c
}

/// What moved beyond its limit, vehicle by vehicle, in words: the one place the limits are
/// applied (the verdict is that nothing did, the warning lists what did).
fn beyond_limits(c: &StepCheck) -> Vec<String> {
    let mut moved = Vec::new();
    for v in &c.vehicles {
        if v.delta_v_change_kmh.abs() > c.limits.delta_v_kmh {
            moved.push(format!("{}'s delta-V by {:.1} km/h", v.id, v.delta_v_change_kmh.abs()));
        }
        if let Some(d) = v.rest_shift_m.filter(|d| *d > c.limits.rest_m) {
            moved.push(format!("{}'s rest position by {d:.2} m", v.id));
        }
        if let Some(d) = v.rest_heading_change_deg.filter(|d| d.abs() > c.limits.rest_heading_deg) {
            moved.push(format!("{}'s rest heading by {:.1} deg", v.id, d.abs()));
        }
        if !v.rest_state_agrees {
            moved.push(format!("{} comes to rest in one run only", v.id));
        }
    }
    moved
}

/// The warning of a check whose results moved beyond its limits, naming what moved.
pub fn warning(c: &StepCheck, base_step_ms: f64) -> Option<String> {
    let moved = beyond_limits(c);
    if moved.is_empty() {
        return None;
    }
    Some(format!(
        "time-step check: at {} ms instead of {} ms, {} (limits {} km/h, {} m, {} deg): the integration alone makes these results uncertain by about as much; quote them with that margin, or compare runs at smaller time steps",
        c.time_step_ms,
        base_step_ms,
        moved.join(", "),
        c.limits.delta_v_kmh,
        c.limits.rest_m,
        c.limits.rest_heading_deg
    ))
}

/// What the check says about the rest positions, in words for a summary: their largest shift, or
/// that none could be compared, and which vehicles were left out because neither run has them at
/// rest (without this a run with no vehicle at rest read "rest positions within 0.00 m").
pub fn rest_text(c: &StepCheck) -> String {
    let compared = c.vehicles.iter().filter(|v| v.rest_shift_m.is_some()).count();
    let left_out: Vec<&str> =
        c.vehicles.iter().filter(|v| v.rest.is_none() && v.rest_state_agrees).map(|v| v.id.as_str()).collect();
    if compared == 0 {
        return "rest positions not compared (no vehicle comes to rest in both runs)".into();
    }
    let mut t =
        format!("rest positions within {:.2} m and {:.1} deg", c.max_rest_shift_m, c.max_rest_heading_change_deg);
    if !left_out.is_empty() {
        t.push_str(&format!(" ({} not at rest in either run, not compared)", left_out.join(", ")));
    }
    t
}

/// A warning for a run with tyres whose bodies stayed in contact longer than
/// [`defaults::LONG_CONTACT_S`] in one episode, when no step check was run.
pub fn long_contact_warning(impacts: &[ImpactSummary], road_friction: f64) -> Option<String> {
    if road_friction <= 0.0 {
        return None;
    }
    let longest = impacts.iter().max_by(|a, b| (a.end_s - a.start_s).total_cmp(&(b.end_s - b.start_s)))?;
    let length = longest.end_s - longest.start_s;
    (length > defaults::LONG_CONTACT_S).then(|| {
        format!(
            "{} stayed in contact for {:.1} s (from t = {:.2} s): rest positions after a long contact depend on the time step; set solver.step_check (recontour simulate --check-step) to see by how much",
            longest.bodies.join(" and "),
            length,
            longest.start_s
        )
    })
}

fn distance(a: &Rest, b: &Rest) -> f64 {
    (a.x_m - b.x_m).hypot(a.y_m - b.y_m)
}

/// Wrapped to (-180, 180].
fn wrap_deg(a: f64) -> f64 {
    let w = a.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}
