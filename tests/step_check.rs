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
    // B at 35 km/h: the run at 5 ms is converged, judged independently of the check by a run at
    // a quarter of the step (1.25 ms) within the check's own limits. (At 40 km/h, B's rest
    // heading at 5 ms lies 5.2 deg from a run at 0.625 ms and 5.9 deg from the check's 2.5 ms
    // run, beyond its 5 deg: not converged, and the check warns.)
    let converged = with_tyres(50.0, 35.0, 150.0, 0.8);
    let plain = run(&converged);
    let mut quarter = converged.clone();
    quarter.solver.get_or_insert_with(Default::default).time_step_ms = Some(1.25);
    let fine = run(&quarter);
    for (p, f) in plain.vehicles.iter().zip(&fine.vehicles) {
        let (rp, rf) = (p.rest.as_ref().expect("at rest"), f.rest.as_ref().expect("at rest"));
        let close =
            |what: &str, a: f64, b: f64, limit: f64| assert!((a - b).abs() < limit, "{} {what} {a} against {b}", p.id);
        close("delta-V", p.delta_v_kmh, f.delta_v_kmh, 1.0);
        close("rest heading", rp.heading_deg, rf.heading_deg, 5.0);
        assert!(rest_distance(rp, rf) < 0.5, "{} rest moved {} m", p.id, rest_distance(rp, rf));
    }
    let r = run(&checked(converged));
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

/// An offset frontal impact of two library cars: the rebound after the maximum crush is fast
/// (unloading lines are 1/e² times stiffer than loading ones), and resolved at 5 ms only because
/// the step control sub-steps it once the contact turns round. It used not to when the step's
/// first half kick alone turned the contact round: the Golf then left the impact at 11.7 km/h
/// and 19.5 deg/s instead of 7.8 km/h and 67 deg/s.
#[test]
fn the_rebound_of_an_offset_frontal_impact_converges_in_the_time_step() {
    let text = r#"{ "format": "recontour-scenario/1", "name": "offset frontal", "environment": { "road_friction": 0.7 },
        "vehicles": [
          { "id": "golf", "library": "vw-golf-2012", "position": { "x_m": 0, "y_m": 0, "heading_deg": 0 }, "velocity": { "speed_kmh": 50 } },
          { "id": "passat", "library": "vw-passat-2015", "position": { "x_m": 5.2, "y_m": 0.8, "heading_deg": 180 }, "velocity": { "speed_kmh": 40 } } ] }"#;
    let s = recontour_engine::json::parse_scenario(text).expect("valid");
    let s = recontour_vehicles::Library::shipped().expect("library").resolve(&s).expect("library vehicles");
    let at = |dt: f64| {
        let mut x = s.clone();
        x.solver.get_or_insert_with(Default::default).time_step_ms = Some(dt);
        run(&x)
    };
    let (coarse, fine) = (at(5.0), at(0.25));
    assert!(coarse.diagnostics.unloading_substeps > 0, "the rebound was not sub-stepped");
    for (c, f) in coarse.vehicles.iter().zip(&fine.vehicles) {
        println!(
            "{}: vf {:.2} / {:.2} km/h, yaw rate after {:.1} / {:.1} deg/s at 5 / 0.25 ms",
            c.id, c.vf_kmh, f.vf_kmh, c.yaw_rate_after_degs, f.yaw_rate_after_degs
        );
        assert!((c.vf_kmh - f.vf_kmh).abs() < 0.5, "{}: vf {} against {}", c.id, c.vf_kmh, f.vf_kmh);
        assert!(
            (c.yaw_rate_after_degs - f.yaw_rate_after_degs).abs() < 0.15 * f.yaw_rate_after_degs.abs(),
            "{}: yaw rate after {} against {}",
            c.id,
            c.yaw_rate_after_degs,
            f.yaw_rate_after_degs
        );
        assert!((c.delta_v_kmh - f.delta_v_kmh).abs() < 1.0);
    }
}

/// Bodies that close by more than a quarter metre per step are warned about before anything
/// else: at 500 km/h each and 50 ms the example's cars jump 14 m per step and are never found in
/// contact, and even a run that finds the contact resolves it in a few steps.
#[test]
fn a_step_too_coarse_for_the_closing_speed_is_warned_about() {
    let coarse = |a: f64, b: f64, dt: f64| {
        let mut s = with_tyres(a, b, 150.0, 0.0);
        s.solver.get_or_insert_with(Default::default).time_step_ms = Some(dt);
        let r = simulate(&s, &RunOptions::default(), &mut NoObserver).expect("runs");
        r.diagnostics.warnings.iter().find(|w| w.contains("per time step")).cloned()
    };
    assert_eq!(coarse(50.0, 40.0, 5.0), None, "the example at its own step");
    let w = coarse(499.0, 499.0, 50.0).expect("a warning");
    assert!(w.contains("vehicles \"A\" and \"B\"") && w.contains("step_check"), "{w}");
    // The closing speed along the line of the CGs: 50 and 40 km/h at 30 degrees close at about
    // 25 m/s, so at 20 ms by about half a metre a step.
    let w = coarse(50.0, 40.0, 20.0).expect("a warning");
    assert!(w.contains("per time step of 20 ms"), "{w}");
}

/// Without tyres no vehicle comes to rest: the check says the rest positions were not compared,
/// not that they agree to 0.00 m; a vehicle that neither run has at rest is named as left out.
#[test]
fn rest_positions_that_neither_run_has_are_said_not_compared() {
    use recontour_engine::stepcheck::rest_text;
    let r = run(&checked(with_tyres(50.0, 40.0, 150.0, 0.0)));
    let c = r.step_check.as_ref().expect("a step check");
    assert!(r.vehicles.iter().all(|v| v.rest.is_none()));
    assert_eq!(rest_text(c), "rest positions not compared (no vehicle comes to rest in both runs)");
    let r = run(&checked(long_contact()));
    let c = r.step_check.as_ref().expect("a step check");
    let text = rest_text(c);
    assert!(text.starts_with(&format!("rest positions within {:.2} m", c.max_rest_shift_m)), "{text}");
    assert!(!text.contains("not compared"), "{text}");
    // The second vehicle as if neither run had it at rest (still moving at max_time_s).
    let mut c = c.clone();
    let v = &mut c.vehicles[1];
    (v.rest, v.rest_shift_m, v.rest_heading_change_deg) = (None, None, None);
    let id = v.id.clone();
    assert!(rest_text(&c).ends_with(&format!("({id} not at rest in either run, not compared)")), "{}", rest_text(&c));
}

/// A car that moves more than half a wall's thickness per step can pass through it unseen (at
/// 80 km/h and 5 ms, 0.11 m a step against a 0.1 m wall: delta-V 1.4 km/h instead of about 88):
/// the run says so. The same wall at 0.5 ms is met (delta-V near the rigid barrier's
/// `(1 + e) v`), and so is the default 1 m wall at 5 ms, neither with the warning.
#[test]
fn a_wall_thinner_than_two_steps_of_travel_is_warned_about() {
    use recontour_engine::scenario::Obstacle;
    let wall = |thickness: Option<f64>, dt_ms: f64| {
        let body = box_body_exact("car", 1300.0, 4.3, 1.7, 4.0e4, 6.0e5, 0.1);
        let mut s = scenario("thin wall", vec![placed("car", body, -2.2, 0.0, 0.0, 80.0)], dt_ms, 50, 0.0);
        s.obstacles.push(Obstacle::Wall {
            from_m: [0.0, -5.0],
            to_m: [0.0, 5.0],
            thickness_m: thickness,
            friction: None,
        });
        run(&s)
    };
    let warned = |r: &recontour_engine::SimResult| {
        r.diagnostics.warnings.iter().any(|w| w.contains("can pass through the obstacle"))
    };
    let thin = wall(Some(0.1), 5.0);
    assert!(warned(&thin), "{:?}", thin.diagnostics.warnings);
    let w = thin.diagnostics.warnings.iter().find(|w| w.contains("can pass through")).expect("warned");
    assert!(w.contains("\"car\" closes 0.11 m") && w.contains("0.10 m deep") && w.contains("below 2.2 ms"), "{w}");
    for (r, what) in [(wall(Some(0.1), 0.5), "0.1 m at 0.5 ms"), (wall(None, 5.0), "1 m at 5 ms")] {
        assert!(!warned(&r), "{what}: {:?}", r.diagnostics.warnings);
        let dv = r.vehicles[0].delta_v_kmh;
        assert!((dv - 88.0).abs() < 4.0, "{what}: delta-V {dv}");
    }
    // The warning names the scenario's vehicle, and is not given for one that drives away from
    // the thin wall, or along it 0.35 m from its face, or along a diagonal wall 23 m off whose
    // bounding box it is next to.
    let body = |id: &str| box_body_exact(id, 1300.0, 4.3, 1.7, 4.0e4, 6.0e5, 0.1);
    let thin =
        |from_m: [f64; 2], to_m: [f64; 2]| Obstacle::Wall { from_m, to_m, thickness_m: Some(0.1), friction: None };
    let mut s = scenario("named", vec![placed("golf", body("vw-golf-2012"), -2.2, 0.0, 0.0, 80.0)], 5.0, 50, 0.0);
    s.obstacles.push(thin([0.0, -5.0], [0.0, 5.0]));
    let w = run(&s).diagnostics.warnings.into_iter().find(|w| w.contains("can pass through")).expect("warned");
    assert!(w.starts_with("vehicle \"golf\" closes"), "{w}");
    for (what, heading, wall) in [
        ("away", 180.0, thin([0.0, -5.0], [0.0, 5.0])),
        ("along, its side 0.35 m from the face", 90.0, thin([-1.0, -20.0], [-1.0, 20.0])),
        ("along a diagonal wall 23 m off, next to its bounding box", 315.0, thin([30.0, 0.0], [0.0, 30.0])),
    ] {
        let mut s = scenario(what, vec![placed("car", body("car"), -2.2, 0.0, heading, 80.0)], 5.0, 50, 0.0);
        s.obstacles.push(wall);
        let r = run(&s);
        assert!(!warned(&r), "{what}: {:?}", r.diagnostics.warnings);
    }
}
