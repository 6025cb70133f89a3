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

/// A sample of the Monte Carlo example (A 55.7 km/h and 1413 kg, B 36.5 km/h at 148.9 deg, road
/// friction 0.744) in which the cars end pressed together: they slide on in contact for about 5 s
/// and then crawl at a few millimetres per second, the regularised tyre forces fading with the
/// speed while the contact's elastic push fades with the distance. They used to crawl for another
/// 2.5 s of contact steps (rest at 8.40 s, both speeds under 1 mm/s for the last second) until
/// round-off parted them; now they come to rest in contact once both are below the rest speeds.
#[test]
fn cars_pressed_together_come_to_rest_in_contact_once_both_are_below_the_rest_speeds() {
    let mut s = oblique_example();
    s.vehicles[0].velocity.speed_kmh = 55.74189241697994;
    s.vehicles[1].velocity.speed_kmh = 36.47849318027134;
    s.vehicles[1].position.heading_deg = 148.92343282604443;
    s.environment.road_friction = 0.7436950448153873;
    s.vehicles[0].vehicle.as_mut().expect("inline vehicle").mass_kg = 1413.0705864337845;
    let r = simulate(&s, &RunOptions { history: true }, &mut NoObserver).expect("runs");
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
