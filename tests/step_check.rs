//! The time-step check (`solver.step_check`): what it reports must be the difference to an
//! independent run of the same scenario at half the time step, and it must warn exactly when
//! that difference passes its limits.

mod common;

use common::*;
use recontour_engine::{NoObserver, Progress, RunOptions, Scenario, SimError, simulate};

/// The oblique example (A 50, B 40 km/h, B heading 150 deg) with other speeds, heading and road
/// friction, at 5 ms.
fn with_tyres(speed_a: f64, speed_b: f64, heading_b: f64, mu: f64) -> Scenario {
    let mut s = oblique_example();
    s.vehicles[0].velocity.speed_kmh = speed_a;
    s.vehicles[1].velocity.speed_kmh = speed_b;
    s.vehicles[1].position.heading_deg = heading_b;
    s.environment.road_friction = mu;
    let sol = s.solver.get_or_insert_with(Default::default);
    sol.time_step_ms = Some(5.0);
    s
}

/// The cars slide along each other for about 3 s after the impact and come to rest together.
fn long_contact() -> Scenario {
    with_tyres(55.0, 40.0, 150.0, 0.7)
}

fn checked(mut s: Scenario) -> Scenario {
    s.solver.get_or_insert_with(Default::default).step_check = Some(true);
    s
}

fn at_half_step(mut s: Scenario) -> Scenario {
    s.solver.get_or_insert_with(Default::default).time_step_ms = Some(2.5);
    s
}

fn rest_distance(a: &recontour_engine::result::Rest, b: &recontour_engine::result::Rest) -> f64 {
    (a.x_m - b.x_m).hypot(a.y_m - b.y_m)
}

#[test]
fn the_check_reports_the_difference_to_a_run_at_half_the_step() {
    let plain = run(&long_contact());
    let fine = run(&at_half_step(long_contact()));
    let r = run(&checked(long_contact()));
    // The run itself is the plain run: the check only adds to it.
    assert_eq!(r.vehicles, plain.vehicles);
    assert_eq!(r.impacts, plain.impacts);
    assert!(r.settings.step_check && !plain.settings.step_check);
    let c = r.step_check.as_ref().expect("a step check");
    assert_eq!(c.time_step_ms, 2.5);
    let mut largest_shift: f64 = 0.0;
    for ((v, p), f) in c.vehicles.iter().zip(&plain.vehicles).zip(&fine.vehicles) {
        assert_eq!(v.id, p.id);
        assert!((v.delta_v_change_kmh - (f.delta_v_kmh - p.delta_v_kmh)).abs() < 1e-12);
        assert!((v.vf_change_kmh - (f.vf_kmh - p.vf_kmh)).abs() < 1e-12);
        let (rp, rf) = (p.rest.as_ref().expect("plain run at rest"), f.rest.as_ref().expect("fine run at rest"));
        let shift = v.rest_shift_m.expect("both at rest");
        assert!((shift - rest_distance(rp, rf)).abs() < 1e-12, "{shift} against {}", rest_distance(rp, rf));
        largest_shift = largest_shift.max(shift);
        assert!(v.rest_state_agrees);
    }
    assert!((c.max_rest_shift_m - largest_shift).abs() < 1e-12);
    // This case is not converged at 5 ms (see the README's limitations): the check says so.
    assert!(c.max_rest_shift_m > c.limits.rest_m, "rest positions moved only {} m", c.max_rest_shift_m);
    assert!(!c.within_limits);
    let w = r.diagnostics.warnings.iter().find(|w| w.starts_with("time-step check")).expect("a warning");
    assert!(w.contains("rest position by"), "{w}");
    // Delta-V, by contrast, has converged.
    assert!(c.max_delta_v_change_kmh < c.limits.delta_v_kmh, "{}", c.max_delta_v_change_kmh);
}

#[test]
fn a_converged_run_passes_the_check_without_a_warning() {
    let r = run(&checked(with_tyres(50.0, 40.0, 150.0, 0.8)));
    let c = r.step_check.as_ref().expect("a step check");
    assert!(c.within_limits, "{c:?}");
    assert!(c.max_rest_shift_m <= c.limits.rest_m && c.max_delta_v_change_kmh <= c.limits.delta_v_kmh);
    assert!(!r.diagnostics.warnings.iter().any(|w| w.contains("time-step check") || w.contains("stayed in contact")));
}

#[test]
fn a_long_contact_without_the_check_is_warned_about() {
    let r = run(&long_contact());
    assert!(r.step_check.is_none());
    let w = r.diagnostics.warnings.iter().find(|w| w.contains("stayed in contact")).expect("a warning");
    assert!(w.contains("A and B") && w.contains("step_check"), "{w}");
}

#[test]
fn the_check_run_reports_progress_as_such_and_can_be_cancelled() {
    let s = checked(with_tyres(50.0, 40.0, 150.0, 0.8));
    let (mut plain, mut check) = (0usize, 0usize);
    let mut count = |p: &Progress| {
        if p.step_check {
            check += 1;
        } else {
            assert_eq!(check, 0, "the run's own progress comes first");
            plain += 1;
        }
        true
    };
    simulate(&s, &RunOptions::default(), &mut count).expect("runs");
    // Half the step: about twice the steps.
    assert!(plain > 100 && check > plain * 3 / 2, "{plain} steps, then {check}");
    let mut cancel_in_check = |p: &Progress| !p.step_check || p.step < 50;
    match simulate(&s, &RunOptions::default(), &mut cancel_in_check) {
        Err(SimError::Cancelled { .. }) => {}
        other => panic!("expected a cancelled run, got {:?}", other.map(|r| r.step_check)),
    }
    // A plain run of the same scenario with the check off is unaffected by any of this.
    let mut off = s.clone();
    off.solver.as_mut().expect("solver").step_check = Some(false);
    let r = simulate(&off, &RunOptions::default(), &mut NoObserver).expect("runs");
    assert!(r.step_check.is_none() && !r.settings.step_check);
}
