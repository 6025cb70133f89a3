//! Conservation, symmetry, determinism and convergence on the oblique offset example.

mod common;

use common::*;
use recontour_engine::scenario::{Obstacle, Scenario};

/// The mirror image of a scenario in the x axis: positions and angles negated, contours
/// reflected (and re-ordered to stay counter-clockwise), walls reversed to keep their solid side.
fn mirrored(s: &Scenario) -> Scenario {
    let mut m = s.clone();
    for v in &mut m.vehicles {
        v.position.y_m = -v.position.y_m;
        v.position.heading_deg = -v.position.heading_deg;
        if let Some(d) = v.velocity.direction_deg.as_mut() {
            *d = -*d;
        }
        if let Some(w) = v.velocity.yaw_rate_degs.as_mut() {
            *w = -*w;
        }
        if let Some(def) = v.vehicle.as_mut()
            && let Some(c) = def.contour_m.as_mut()
        {
            for p in c.iter_mut() {
                p[1] = -p[1];
            }
            c.reverse();
        }
        for w in &mut v.wheels {
            w.wheel = w.wheel.mirrored();
            if let Some(st) = w.steer_deg.as_mut() {
                *st = -*st;
            }
        }
        for cp in &mut v.control_points {
            cp.y_m = -cp.y_m;
        }
    }
    for o in &mut m.obstacles {
        match o {
            Obstacle::Wall { from_m, to_m, .. } => {
                let (f, t) = ([to_m[0], -to_m[1]], [from_m[0], -from_m[1]]);
                *from_m = f;
                *to_m = t;
            }
            Obstacle::Pole { y_m, .. } => *y_m = -*y_m,
        }
    }
    m
}

fn close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol * (1.0 + a.abs().max(b.abs())), "{what}: {a} vs {b}");
}

#[test]
fn linear_momentum_is_conserved_without_tyres() {
    let s = oblique_example();
    let r = run(&s);
    // Reported: the largest relative change over every step.
    assert!(r.balances.momentum_residual_rel < 1e-9, "{}", r.balances.momentum_residual_rel);
    // Independently, from the reported delta-V vectors and masses.
    let mut p = nalgebra::Vector2::zeros();
    let mut scale = 0.0;
    for (sv, v) in s.vehicles.iter().zip(&r.vehicles) {
        let m = sv.vehicle.as_ref().expect("inline").mass_kg;
        let h = sv.position.heading_deg.to_radians();
        let dv = nalgebra::Vector2::new(
            h.cos() * v.delta_v_x_kmh - h.sin() * v.delta_v_y_kmh,
            h.sin() * v.delta_v_x_kmh + h.cos() * v.delta_v_y_kmh,
        );
        p += dv * m;
        scale += m * v.vs_kmh;
    }
    assert!(p.norm() / scale < 1e-9, "momentum change {} of {}", p.norm(), scale);
}

/// A car that starts at the origin of the scene and strikes a parked one off its axis: the
/// angular momentum about the origin changes by the contact's torque, so the residual's scale must
/// not be the (zero) moment of the initial momenta about the origin.
#[test]
fn the_angular_momentum_residual_is_small_when_the_striking_car_starts_at_the_origin() {
    let car = box_body("car", 1400.0, 4.3, 1.75, 4.0e4, 6.0e5, 0.1, 0.5);
    let a = placed("A", car.clone(), 0.0, 0.0, 0.0, 30.0);
    let b = placed("B", car, 4.4, 1.0, 0.0, 0.0);
    let r = run(&scenario("offset", vec![a, b], 1.0, 50, 0.5));
    assert!(!r.impacts.is_empty());
    println!("angular momentum residual {:.2e}", r.balances.angular_momentum_residual_rel);
    assert!(r.balances.angular_momentum_residual_rel < 1e-2, "{:?}", r.balances);
}

#[test]
fn energy_balance_closes_at_one_millisecond() {
    let mut s = oblique_example();
    s.solver.as_mut().expect("solver").time_step_ms = Some(1.0);
    let r = run(&s);
    let b = &r.balances;
    assert!(b.energy_residual_rel.abs() < 0.02, "energy residual {}", b.energy_residual_rel);
    // The terms add up to what is reported.
    close(
        b.kinetic_initial_j - b.kinetic_final_j - b.deformation_j - b.friction_j - b.tyre_j,
        b.residual_j,
        1e-12,
        "residual",
    );
    close(b.deformation_j, r.vehicles.iter().map(|v| v.deformation_energy_j).sum(), 1e-12, "Ed sum");
    assert!(b.deformation_j > 0.5 * b.kinetic_initial_j, "a real crash absorbs most of the energy");
}

/// Each quantity is compared to 1e-9 of its natural scale: velocities of the impact speed, energies
/// of the initial kinetic energy, lengths of the vehicle length, angles of a full turn. The mirrored
/// run sums the same terms in another order (its contour runs the other way round), so the two
/// agree to round-off times the conditioning of the force solve, not bit for bit.
#[test]
fn the_mirror_image_gives_the_mirrored_result() {
    let s = oblique_example();
    let r = run(&s);
    let m = run(&mirrored(&s));
    let v_scale = r.vehicles.iter().map(|v| v.vs_kmh).fold(0.0, f64::max);
    let e_scale = r.balances.kinetic_initial_j;
    let tol = 1e-9;
    let same = |a: f64, b: f64, scale: f64, what: &str| {
        assert!(
            (a - b).abs() <= tol * scale,
            "{what}: {a} vs {b} (difference {:.2e} of the scale {scale})",
            (a - b).abs() / scale
        );
    };
    for (a, b) in r.vehicles.iter().zip(&m.vehicles) {
        same(a.delta_v_kmh, b.delta_v_kmh, v_scale, "delta-V");
        same(a.delta_v_x_kmh, b.delta_v_x_kmh, v_scale, "delta-V x");
        same(a.delta_v_y_kmh, -b.delta_v_y_kmh, v_scale, "delta-V y");
        same(a.vf_kmh, b.vf_kmh, v_scale, "vf");
        same(a.pdof_deg.expect("hit"), -b.pdof_deg.expect("hit"), 360.0, "PDOF");
        same(a.yaw_rate_after_degs, -b.yaw_rate_after_degs, 360.0, "yaw rate");
        same(a.deformation_energy_j, b.deformation_energy_j, e_scale, "Ed");
        same(a.max_crush_m, b.max_crush_m, 5.0, "max crush");
        // The final contours are mirror images (node order reversed).
        for p in &a.contour_final_m {
            let best = b
                .contour_final_m
                .iter()
                .map(|q| ((q[0] - p[0]).powi(2) + (q[1] + p[1]).powi(2)).sqrt())
                .fold(f64::INFINITY, f64::min);
            assert!(best < 1e-9 * 5.0, "node {p:?} has no mirror image ({best})");
        }
    }
    same(r.balances.energy_residual_rel, m.balances.energy_residual_rel, 1.0, "energy residual");
}

/// The same crash placed in UTM coordinates (500 km east, 5,400 km north) is the same crash to
/// within the engine's discretisation: translating the scene changes the round-off, and through
/// the discrete contact events (which node intrudes in which step) that moves delta-V by a few
/// hundredths of a km/h there and by 0.37 km/h at (70 km, -70 km) (README, known limitations),
/// below the step check's 1 km/h.
#[test]
fn a_scene_in_survey_coordinates_is_the_same_crash_within_the_discretisation() {
    let s = oblique_example();
    let moved = |dx: f64, dy: f64| {
        let mut t = s.clone();
        for v in &mut t.vehicles {
            v.position.x_m += dx;
            v.position.y_m += dy;
        }
        t
    };
    let r = run(&s);
    for (dx, dy) in [(500_000.0, 5_400_000.0), (70_000.0, -70_000.0)] {
        let f = run(&moved(dx, dy));
        for (a, b) in r.vehicles.iter().zip(&f.vehicles) {
            let what = format!("moved by ({dx}, {dy}) m, vehicle {}", a.id);
            assert!(
                (a.delta_v_kmh - b.delta_v_kmh).abs() < 0.5,
                "{what}: delta-V {} vs {}",
                a.delta_v_kmh,
                b.delta_v_kmh
            );
            assert!((a.pdof_deg.expect("hit") - b.pdof_deg.expect("hit")).abs() < 1.0, "{what}: PDOF");
            assert!((a.max_crush_m - b.max_crush_m).abs() < 0.1, "{what}: max crush");
        }
    }
}

#[test]
fn two_runs_are_bitwise_identical() {
    let s = oblique_example();
    let a = serde_json::to_vec(&run(&s)).expect("json");
    let b = serde_json::to_vec(&run(&s)).expect("json");
    assert_eq!(a, b);
}

#[test]
fn delta_v_converges_in_time_step_and_node_count() {
    let base = oblique_example();
    let with = |dt: f64, n: usize| {
        let mut s = base.clone();
        let sol = s.solver.as_mut().expect("solver");
        sol.time_step_ms = Some(dt);
        sol.nodes_per_vehicle = Some(n);
        run(&s)
    };
    let coarse = with(5.0, 50);
    let fine_dt = with(1.0, 50);
    let fine_n = with(5.0, 100);
    for i in 0..2 {
        let d_dt = (coarse.vehicles[i].delta_v_kmh - fine_dt.vehicles[i].delta_v_kmh).abs();
        let d_n = (coarse.vehicles[i].delta_v_kmh - fine_n.vehicles[i].delta_v_kmh).abs();
        assert!(d_dt < 1.0, "vehicle {i}: delta-V changes by {d_dt} km/h from 5 ms to 1 ms");
        assert!(d_n < 1.0, "vehicle {i}: delta-V changes by {d_n} km/h from 50 to 100 nodes");
    }
}

/// Every force solve ends converged, with the links closed to the closure tolerance, in the impact
/// (at the example's 5 ms, where each loading step brings new intrusions and the soft first update
/// is cut short after `forces::SOFT_NEWTON` iterations, and at 1 ms) and in the run-out's long
/// sliding contact (mu 0.8). (Convergence is the solver's own flag: an update sets it only when its
/// Newton iterations met the balance tolerance and the links are closed.)
#[test]
fn every_force_solve_converges() {
    for (dt, mu) in [(5.0, 0.0), (1.0, 0.0), (5.0, 0.8)] {
        let mut s = oblique_example();
        s.solver.as_mut().expect("solver").time_step_ms = Some(dt);
        s.environment.road_friction = mu;
        let r = run(&s);
        let d = &r.diagnostics;
        assert!(d.contact_steps > 10, "dt {dt} mu {mu}: {} contact steps", d.contact_steps);
        assert_eq!(d.unconverged_steps, 0, "dt {dt} mu {mu}");
        assert!(
            d.max_closure_residual_m <= r.settings.closure_tolerance_m,
            "dt {dt} mu {mu}: closure residual {} against {}",
            d.max_closure_residual_m,
            r.settings.closure_tolerance_m
        );
    }
}
