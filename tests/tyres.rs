//! Tyre forces and the run-out to rest against closed forms.

mod common;

use common::*;
use recontour_engine::scenario::{WheelId, WheelSetting};
use recontour_engine::sim::REST_SPEED_MPS;
use recontour_engine::{NoObserver, RunOptions, simulate};

fn single(speed_kmh: f64, wheels: Vec<WheelSetting>, mu: f64) -> recontour_engine::Scenario {
    let car = box_body("car", 1400.0, 4.3, 1.75, 4.0e4, 6.0e5, 0.1, 0.5);
    let mut v = placed("car", car, 0.0, 0.0, 0.0, speed_kmh);
    v.wheels = wheels;
    let mut s = scenario("tyres", vec![v], 5.0, 50, 0.5);
    s.environment.road_friction = mu;
    s.solver.as_mut().expect("solver").max_time_s = Some(60.0);
    s
}

fn wheel(id: WheelId) -> WheelSetting {
    WheelSetting { wheel: id, steer_deg: None, brake: None, locked: None, locked_after_impact: None }
}

#[test]
fn a_locked_skid_stops_in_v_squared_over_two_mu_g() {
    for (v_kmh, mu) in [(60.0, 0.8), (90.0, 0.5)] {
        let locked = WheelId::ALL.iter().map(|&w| WheelSetting { locked: Some(true), ..wheel(w) }).collect();
        let r = run(&single(v_kmh, locked, mu));
        let rest = r.vehicles[0].rest.as_ref().expect("comes to rest");
        let v = v_kmh / KMH;
        let exact = v * v / (2.0 * mu * 9.81);
        println!(
            "skid {v_kmh} km/h mu {mu}: {:.3} m vs {exact:.3} m ({:+.3} %)",
            rest.x_m,
            100.0 * (rest.x_m / exact - 1.0)
        );
        assert!((rest.x_m / exact - 1.0).abs() < 0.01, "{v_kmh} km/h, mu {mu}: {} m vs {exact} m", rest.x_m);
        assert!(rest.y_m.abs() < 1e-6 && rest.heading_deg.abs() < 1e-6);
        // Time to stop v / (mu g).
        assert!((rest.t_s / (v / (mu * 9.81)) - 1.0).abs() < 0.02, "stopping time {}", rest.t_s);
        // All the kinetic energy went into the tyres.
        let b = &r.balances;
        assert!(
            (b.tyre_j / b.kinetic_initial_j - 1.0).abs() < 1e-3,
            "tyre work {} of {}",
            b.tyre_j,
            b.kinetic_initial_j
        );
    }
}

#[test]
fn braking_one_side_yaws_the_car_towards_it() {
    for (side, sign) in
        [([WheelId::FrontLeft, WheelId::RearLeft], 1.0), ([WheelId::FrontRight, WheelId::RearRight], -1.0)]
    {
        let braked = side.iter().map(|&w| WheelSetting { brake: Some(1.0), ..wheel(w) }).collect();
        let r = run(&single(50.0, braked, 0.8));
        let rest = r.vehicles[0].rest.as_ref().expect("comes to rest");
        assert!(sign * rest.heading_deg > 1.0, "heading at rest {}", rest.heading_deg);
        assert!(sign * rest.y_m > 0.0, "drifts to the braked side: y {}", rest.y_m);
    }
}

#[test]
fn free_rolling_at_constant_steer_follows_the_kinematic_radius() {
    let steer = 8.0_f64;
    let front =
        [WheelId::FrontLeft, WheelId::FrontRight].iter().map(|&w| WheelSetting { steer_deg: Some(steer), ..wheel(w) });
    let mut s = single(8.0, front.collect(), 0.8);
    s.solver.as_mut().expect("solver").max_time_s = Some(6.0);
    let r = simulate(&s, &RunOptions { history: true }, &mut NoObserver).expect("runs");
    let h = r.history.as_ref().expect("history");
    let (x, y) = (&h.vehicles[0].x_m, &h.vehicles[0].y_m);
    // Circle through three points of the CG path.
    let pick = |k: usize| nalgebra::Vector2::new(x[k], y[k]);
    let n = x.len();
    let (a, b, c) = (pick(n / 10), pick(n / 2), pick(9 * n / 10));
    let d = 2.0 * (a.x * (b.y - c.y) + b.x * (c.y - a.y) + c.x * (a.y - b.y));
    let ux = (a.norm_squared() * (b.y - c.y) + b.norm_squared() * (c.y - a.y) + c.norm_squared() * (a.y - b.y)) / d;
    let uy = (a.norm_squared() * (c.x - b.x) + b.norm_squared() * (a.x - c.x) + c.norm_squared() * (b.x - a.x)) / d;
    let radius = (a - nalgebra::Vector2::new(ux, uy)).norm();
    // Kinematic: the rear axle turns on L / tan(steer); the CG (b = 1.29 m ahead of it) on
    // sqrt(R_rear² + b²).
    let wheelbase = 0.6 * 4.3;
    let b_cg = wheelbase - 0.3 * 4.3;
    let r_rear = wheelbase / steer.to_radians().tan();
    let exact = (r_rear * r_rear + b_cg * b_cg).sqrt();
    println!("turning radius {radius:.3} m vs {exact:.3} m ({:+.3} %)", 100.0 * (radius / exact - 1.0));
    assert!((radius / exact - 1.0).abs() < 0.02, "radius {radius} m vs {exact} m");
}

/// The oblique example with the inputs the Monte Carlo example varies (`examples/uncertainty/`:
/// A's and B's speeds in km/h, B's heading in degrees, the road friction, A's mass in kg), run
/// with its history.
fn monte_carlo_sample(inputs: [f64; 5]) -> recontour_engine::SimResult {
    let [speed_a, speed_b, heading_b, mu, mass_a] = inputs;
    let mut s = oblique_example();
    s.vehicles[0].velocity.speed_kmh = speed_a;
    s.vehicles[1].velocity.speed_kmh = speed_b;
    s.vehicles[1].position.heading_deg = heading_b;
    s.environment.road_friction = mu;
    s.vehicles[0].vehicle.as_mut().expect("inline vehicle").mass_kg = mass_a;
    simulate(&s, &RunOptions { history: true }, &mut NoObserver).expect("runs")
}

/// A sample of the Monte Carlo example (A 55.7 km/h and 1413 kg, B 36.5 km/h at 148.9 deg, road
/// friction 0.744) in which the cars end pressed together: they slide on in contact for about 5 s
/// and then crawl at a few millimetres per second, the regularised tyre forces fading with the
/// speed while the contact's elastic push fades with the distance. They used to crawl for another
/// 2.5 s of contact steps (rest at 8.40 s, both speeds under 1 mm/s for the last second) until
/// round-off parted them; now they come to rest in contact once both are below the rest speeds.
#[test]
fn cars_pressed_together_come_to_rest_in_contact_once_both_are_below_the_rest_speeds() {
    let r = monte_carlo_sample([
        55.74189241697994,
        36.47849318027134,
        148.92343282604443,
        0.7436950448153873,
        1413.0705864337845,
    ]);
    let (ra, rb) = (r.vehicles[0].rest.as_ref().expect("A rests"), r.vehicles[1].rest.as_ref().expect("B rests"));
    assert_eq!(ra.t_s, rb.t_s, "they stop together");
    assert!(
        r.diagnostics.warnings.iter().any(|w| w.starts_with("A and B came to rest in contact")),
        "{:?}",
        r.diagnostics.warnings
    );
    // The first step after which both are below the rest speed, and still in contact (the
    // contact episode is open until the rest).
    let h = r.history.as_ref().expect("history");
    let slow = REST_KMH;
    let first = (0..h.t_s.len())
        .find(|&k| h.vehicles.iter().all(|v| v.speed_kmh[k] < slow))
        .map(|k| h.t_s[k])
        .expect("both slow down");
    println!("both below {slow} km/h from t = {first:.3} s; rest at {:.3} s", ra.t_s);
    assert!(ra.t_s <= first + 0.1, "rest at {} s, both below the rest speed from {first} s", ra.t_s);
    let last = r.impacts.last().expect("impacts");
    assert!((last.end_s - ra.t_s).abs() < 1e-12, "the last contact lasts until the rest");
    // The history ends where the result does: at rest, on the permanent shapes (not the loaded
    // ones of the last contact step, a few millimetres away).
    let frame = h.frames.last().expect("frames");
    assert_eq!(frame.t_s, ra.t_s);
    for (k, (v, vh)) in r.vehicles.iter().zip(&h.vehicles).enumerate() {
        assert_eq!(frame.contours_m[k], v.contour_final_m, "last frame of {} is its final contour", v.id);
        assert_eq!(vh.speed_kmh.last(), Some(&0.0));
        assert_eq!(vh.yaw_rate_degs.last(), Some(&0.0));
    }
    // The balances still close: the kinetic energy left at the rest goes to the tyres.
    assert!(r.balances.kinetic_final_j == 0.0);
    assert!(r.balances.energy_residual_rel.abs() < 0.05, "{:?}", r.balances);
}

const REST_KMH: f64 = REST_SPEED_MPS * KMH;

/// Two soft test boxes (4.3 m × 1.75 m, 1400 kg, linear Campbell law of 100 kN/m², road friction
/// 0.8) at `dt_ms`: A at rest at the origin facing world y (90 deg), B driving into the middle
/// of its left side along world x at 0.5 km/h from 1 cm away. The contact force stays below
/// 2.2 kN (the closing speed times `sqrt(k m)`), within A's grip of 11 kN, and lasts about 0.2 s.
fn slow_side_push(dt_ms: f64) -> recontour_engine::SimResult {
    let body = |id: &str| box_body(id, 1400.0, 4.3, 1.75, 0.0, 1.0e5, 0.1, 0.5);
    let a = placed("A", body("A"), 0.0, 0.0, 90.0, 0.0);
    let b = placed("B", body("B"), -0.875 - 2.15 - 0.01, 0.0, 0.0, 0.5);
    let mut s = scenario("slow side push", vec![a, b], dt_ms, 50, 0.5);
    s.environment.road_friction = 0.8;
    simulate(&s, &RunOptions { history: true }, &mut NoObserver).expect("runs")
}

/// At walking pace a rolling car's tyres are stiff dampers: a yaw rate `ω` slips its wheels
/// sideways by `ω x`, and below the regularisation speed the side force grows with that slip over
/// 0.1 m/s, a yaw damping of about `sum C N x² / 0.1 m/s`, 2.6e6 N m s here, which explicit kicks
/// at 5 ms over-correct 5 times (`tyres::kick`). B, pushing A square and straight at 0.5 km/h,
/// used to rock in yaw with an oscillation that grew 3.5 times per step from round-off to
/// 0.62 deg/s, where the friction circles cut it off, and the energy balance left 5.6 %
/// unaccounted for. With the kick implicit in that damping B stays straight, the balance
/// closes to within 1e-3 of what it does at 1 ms, and B stops where it does at 1 ms to within
/// 0.25 mm (0.1 mm; 0.44 mm before). (B starts at 0.14 m/s, above the regularisation speed; the
/// damping grows as it slows down.)
#[test]
fn a_car_pushing_another_at_walking_pace_does_not_rock_in_yaw() {
    let (r, fine) = (slow_side_push(5.0), slow_side_push(1.0));
    let h = r.history.as_ref().expect("history");
    let hb = &h.vehicles[1];
    let rocking = hb.yaw_rate_degs.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    let turned = hb.heading_deg.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    println!("largest yaw rate {rocking:e} deg/s, heading {turned:e} deg; balances {:?}", r.balances);
    assert!(!r.impacts.is_empty(), "B reaches A");
    assert!(rocking < 1e-6 && turned < 1e-6, "B rocks: {rocking} deg/s, {turned} deg");
    assert!(r.balances.energy_residual_rel.abs() < 0.01, "{:?}", r.balances);
    assert!((r.balances.energy_residual_rel - fine.balances.energy_residual_rel).abs() < 1e-3);
    let (rb, rb_fine) =
        (r.vehicles[1].rest.as_ref().expect("B rests"), fine.vehicles[1].rest.as_ref().expect("B rests"));
    println!("B rests at x {} m (5 ms) and {} m (1 ms)", rb.x_m, rb_fine.x_m);
    assert!((rb.x_m - rb_fine.x_m).abs() < 2.5e-4, "{} vs {}", rb.x_m, rb_fine.x_m);
    // A, held by its grip, does not move.
    let ha = &h.vehicles[0];
    assert!(ha.speed_kmh.iter().all(|&v| v == 0.0));
}

/// A sample of the Monte Carlo example (A 44.9 km/h and 1413 kg, B 42.8 km/h at 149.9 deg, road
/// friction 0.75) in which A comes to rest at 2.15 s while B still slides along its side, until
/// B comes to rest against it at 3.55 s. Every touch used to wake A: its regularised tyre forces
/// fade with the speed, so B pushed it along until it stopped again, 0 to 0.2 km/h from step to
/// step (in stop 35's sample of this test, A then rested at 3.08 s and B, freed, rolled on to
/// 10.7 s, 4 m further; since the tyre kick is implicit, stop 36, that sample runs otherwise). A
/// vehicle at rest now stays put while the contact pushes it with less than its tyres hold
/// (`tyres::holds_push`, the grip the rule for coming to rest in contact uses): the ground takes
/// the push, and B comes to rest against A.
#[test]
fn a_car_at_rest_stays_put_while_another_pushes_it_with_less_than_its_grip() {
    let r = monte_carlo_sample([
        44.85035472731402,
        42.783661480111704,
        149.89471246434525,
        0.7522371636133219,
        1413.180149879587,
    ]);
    let h = r.history.as_ref().expect("history");
    let (ra, rb) = (r.vehicles[0].rest.as_ref().expect("A rests"), r.vehicles[1].rest.as_ref().expect("B rests"));
    // From the step in which A first stops to the end of the run, A does not move at all, while
    // B is still in contact with it for part of that time.
    let ha = &h.vehicles[0];
    let first = ha.speed_kmh.iter().position(|&v| v == 0.0).expect("A stops");
    println!("A stops at {:.3} s, rests at {:.3} s; B rests at {:.3} s", h.t_s[first], ra.t_s, rb.t_s);
    assert_eq!(h.t_s[first], ra.t_s, "A's rest is its first stop");
    for k in first..h.t_s.len() {
        assert_eq!(ha.speed_kmh[k], 0.0, "A woken at {} s", h.t_s[k]);
        assert_eq!((ha.x_m[k], ha.y_m[k], ha.heading_deg[k]), (ha.x_m[first], ha.y_m[first], ha.heading_deg[first]));
        if k > first {
            // (In the step it stops in, its tyres still decelerate it.)
            assert_eq!(ha.accel_g[k], 0.0, "A accelerates at {} s", h.t_s[k]);
        }
    }
    // B slides on along A for more than half a second and comes to rest against it: the contact lasts
    // until B's rest, which ends the run.
    let touching = r.impacts.last().expect("impacts").end_s;
    assert!(touching > ra.t_s + 0.5, "B still slides along A after A stopped (contact until {touching} s)");
    assert_eq!(rb.t_s, touching);
    assert!(
        r.diagnostics.warnings.iter().any(|w| w.starts_with("A and B came to rest in contact")),
        "{:?}",
        r.diagnostics.warnings
    );
    // A's shape at its stop, out of contact, was its permanent one; B's push while A was held
    // loaded it elastically and no further, so at the end it is the permanent one again.
    let at_stop = h.frames.iter().rfind(|f| f.t_s <= ra.t_s).expect("a frame before A's stop");
    let last = h.frames.last().expect("frames");
    // (Left loaded, it would end off by the elastic part of B's push.)
    assert_eq!(at_stop.contours_m[0], last.contours_m[0], "A's final shape is its permanent one");
    assert_eq!(last.contours_m[0], r.vehicles[0].contour_final_m);
    // The ground's reaction is booked as an external impulse: the balances still close (the
    // angular one to what the impact's rotation leaves; the ground takes kilonewtons for more
    // than a second at a lever of metres, which unbooked would be of the order of the initial
    // angular momentum).
    let b = &r.balances;
    assert!(b.momentum_residual_rel < 1e-9, "{b:?}");
    assert!(b.angular_momentum_residual_rel < 1e-3, "{b:?}");
    assert!(b.energy_residual_rel.abs() < 0.05, "{b:?}");
}

/// A sample of the Monte Carlo example (A 45.9 km/h and 1390 kg, B 44.1 km/h at 150.4 deg, road
/// friction 0.86) in which A stops at 1.26 s while B still pushes at its front corner at 3 km/h.
/// The push's force alone, 0.65 g, is within A's grip of 0.86 g (`road_friction · m · g`), but
/// its moment about A's CG is more than A's four friction circles can hold together with that force
/// (`tyres::grip_utilisation`): A is pushed off again, turning, instead of being held. Counted
/// over 2,000 samples of the example, 135 held a car at some step against such a push before the
/// moment was checked. (Stop 35 used another sample; since the tyre kick is implicit, stop 36, it
/// runs otherwise.)
#[test]
fn a_car_at_rest_is_pushed_off_when_the_push_has_more_moment_than_its_tyres_hold() {
    let mu = 0.8606499558416927;
    let r = monte_carlo_sample([45.90101901949359, 44.09505991838627, 150.40336525552834, mu, 1390.1974322389485]);
    let h = r.history.as_ref().expect("history");
    let (ha, hb) = (&h.vehicles[0], &h.vehicles[1]);
    let first = ha.speed_kmh.iter().position(|&v| v == 0.0).expect("A stops");
    assert!(hb.speed_kmh[first] > 2.0, "B still slides along A when A stops: {} km/h", hb.speed_kmh[first]);
    let woken = (first..h.t_s.len()).find(|&k| ha.speed_kmh[k] > 0.0).expect("A is pushed off again");
    let contact = r.impacts.iter().find(|c| c.start_s <= h.t_s[woken] && h.t_s[woken] <= c.end_s);
    assert!(contact.is_some(), "by the contact, at {} s", h.t_s[woken]);
    // At rest at the step's start, A's tyres gave no force in the step it was woken: its
    // acceleration is the contact's push, below what its grip holds by force alone.
    let push_g = ha.accel_g[woken];
    println!("A stops at {:.4} s, is pushed off at {:.4} s by {push_g:.3} g", h.t_s[first], h.t_s[woken]);
    assert!(push_g > 0.0 && push_g < mu, "push {push_g} g against a grip of {mu} g");
    let turned = ha.heading_deg.last().expect("steps") - ha.heading_deg[first];
    assert!(turned.abs() > 0.05, "the push turns A: {turned} deg");
    let b = &r.balances;
    assert!(b.momentum_residual_rel < 1e-9, "{b:?}");
    assert!(b.angular_momentum_residual_rel < 1e-3, "{b:?}");
    assert!(b.energy_residual_rel.abs() < 0.05, "{b:?}");
}
