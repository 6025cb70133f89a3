//! The impulse–momentum and CRASH3 models, on their own and against the RODM.

mod common;

use common::*;
use proptest::prelude::*;
use recontour_engine::crush::{self, CrushInput, CrushVehicle};
use recontour_engine::impulse::{self, Backward, ImpactConfig, ImpulseInput, ImpulseVehicle};
use recontour_engine::scenario::{Obstacle, Position, Velocity};

#[allow(clippy::too_many_arguments)]
fn two(
    m: [f64; 2],
    j: [f64; 2],
    pos: [[f64; 3]; 2],
    speed: [f64; 2],
    dir: [f64; 2],
    yaw: [f64; 2],
    point: [f64; 2],
    plane: f64,
    e: f64,
    mu: f64,
) -> ImpulseInput {
    ImpulseInput {
        format: impulse::IMPULSE_FORMAT.into(),
        name: String::new(),
        vehicles: (0..2)
            .map(|i| ImpulseVehicle {
                id: ["A", "B"][i].into(),
                mass_kg: m[i],
                yaw_inertia_kgm2: j[i],
                position: Position { x_m: pos[i][0], y_m: pos[i][1], heading_deg: pos[i][2] },
                velocity: Velocity { speed_kmh: speed[i], direction_deg: Some(dir[i]), yaw_rate_degs: Some(yaw[i]) },
            })
            .collect(),
        impact: ImpactConfig { point_m: point, plane_deg: plane, restitution: e, friction: mu },
        backward: None,
    }
}

fn momentum(i: &ImpulseInput, r: &impulse::ImpulseResult) -> (f64, f64) {
    let mut before = nalgebra::Vector2::zeros();
    let mut after = nalgebra::Vector2::zeros();
    let mut scale = 0.0;
    for (v, o) in i.vehicles.iter().zip(&r.vehicles) {
        let d = o.direction_before_deg.to_radians();
        before += nalgebra::Vector2::new(d.cos(), d.sin()) * (v.mass_kg * o.vs_kmh / KMH);
        after += nalgebra::Vector2::new(o.velocity_after_mps[0], o.velocity_after_mps[1]) * v.mass_kg;
        scale += v.mass_kg * o.vs_kmh / KMH;
    }
    ((after - before).norm(), scale)
}

#[test]
fn impulse_model_collinear_impact_is_the_closed_form() {
    for e in [0.0, 0.2, 0.7] {
        let i = two(
            [1200.0, 1500.0],
            [1800.0, 2500.0],
            [[-2.0, 0.0, 0.0], [2.0, 0.0, 180.0]],
            [50.0, 20.0],
            [0.0, 180.0],
            [0.0, 0.0],
            [0.0, 0.0],
            90.0,
            e,
            0.5,
        );
        let r = impulse::solve(&i).expect("solves");
        let v = 70.0 / KMH;
        let exact = [(1.0 + e) * v * 1500.0 / 2700.0 * KMH, (1.0 + e) * v * 1200.0 / 2700.0 * KMH];
        for k in 0..2 {
            assert!((r.vehicles[k].delta_v_kmh - exact[k]).abs() <= 1e-12 * exact[k], "e={e}");
        }
        let expected_loss = (1.0 - e * e) * 0.5 * (1200.0 * 1500.0 / 2700.0) * v * v;
        assert!((r.energy_dissipated_j - expected_loss).abs() < 1e-9 * expected_loss);
    }
}

#[test]
fn a_full_impact_leaves_the_points_moving_together_after_compression() {
    // An offset impact with ample friction: sticking.
    let i = two(
        [1400.0, 1250.0],
        [2100.0, 1700.0],
        [[-2.2, 0.0, 0.0], [2.3, -0.9, 165.0]],
        [60.0, 40.0],
        [0.0, 165.0],
        [0.0, 5.0],
        [0.1, -0.4],
        95.0,
        0.1,
        0.8,
    );
    let r = impulse::solve(&i).expect("solves");
    assert_eq!(r.impact_type, "full");
    let u0 = nalgebra::Vector2::new(r.closing_velocity_mps[0], r.closing_velocity_mps[1]).norm();
    let uc = nalgebra::Vector2::new(r.compression_velocity_mps[0], r.compression_velocity_mps[1]).norm();
    assert!(uc < 1e-12 * u0, "relative velocity after compression {uc} of {u0}");
    let (dp, scale) = momentum(&i, &r);
    assert!(dp < 1e-12 * scale);
}

#[test]
fn a_sliding_impact_has_the_friction_ratio() {
    for mu in [0.2, 0.5] {
        // Side-swipe: the closing velocity lies almost along the plane.
        let i = two(
            [1400.0, 1250.0],
            [2100.0, 1700.0],
            [[-2.2, 1.0, 0.0], [2.2, -1.0, 180.0]],
            [70.0, 60.0],
            [0.0, 180.0],
            [0.0, 0.0],
            [0.0, 0.0],
            8.0,
            0.1,
            mu,
        );
        let r = impulse::solve(&i).expect("solves");
        assert_eq!(r.impact_type, "sliding");
        let ratio = (r.impulse_tangential_ns / r.impulse_normal_ns).abs();
        assert!((ratio - mu).abs() < 1e-12, "mu={mu}: |Pt/Pn| = {ratio}");
        assert!(r.energy_dissipated_j >= 0.0);
        let (dp, scale) = momentum(&i, &r);
        assert!(dp < 1e-12 * scale);
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 200,
        rng_seed: proptest::test_runner::RngSeed::Fixed(7),
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    /// Over random configurations the model never creates energy, conserves momentum, and its
    /// backward mode recovers the speeds the forward mode was given.
    #[test]
    fn impulse_model_is_sound_and_invertible(
        m1 in 800.0..2600.0f64, m2 in 800.0..2600.0f64,
        v1 in 5.0..90.0f64, v2 in 0.0..70.0f64,
        h2 in -180.0..180.0f64, off in -1.2..1.2f64,
        plane in -180.0..180.0f64, e in 0.0..0.6f64, mu in 0.0..1.0f64,
        w1 in -30.0..30.0f64, w2 in -30.0..30.0f64,
    ) {
        let i = two([m1, m2], [1.5 * m1, 1.5 * m2], [[-2.0, 0.0, 0.0], [2.0, off, h2]], [v1, v2], [0.0, h2], [w1, w2], [0.0, 0.3 * off], plane, e, mu);
        let Ok(r) = impulse::solve(&i) else { return Ok(()); };  // not approaching at the point
        prop_assert!(r.energy_dissipated_j >= -1e-9 * r.kinetic_before_j, "energy created: {}", r.energy_dissipated_j);
        let (dp, scale) = momentum(&i, &r);
        prop_assert!(dp < 1e-12 * scale);
        if r.impact_type == "sliding" {
            prop_assert!(((r.impulse_tangential_ns / r.impulse_normal_ns).abs() - mu).abs() < 1e-9);
        }
        // Backward from the exact post-impact motion.
        let mut b = i.clone();
        b.backward = Some(Backward {
            post_impact: r.vehicles.iter().map(|v| Velocity {
                speed_kmh: v.vf_kmh,
                direction_deg: Some(v.direction_after_deg),
                yaw_rate_degs: Some(v.yaw_rate_after_degs),
            }).collect(),
        });
        for v in &mut b.vehicles { v.velocity.speed_kmh = 0.0; }
        let rb = impulse::solve(&b).expect("backward solves");
        let speeds = &rb.backward.as_ref().expect("backward result").speeds_kmh;
        prop_assert!((speeds[0] - v1).abs() < 1e-9 * v1.max(1.0), "speed 1: {} vs {}", speeds[0], v1);
        prop_assert!((speeds[1] - v2).abs() < 1e-9 * v2.max(1.0), "speed 2: {} vs {}", speeds[1], v2);
    }
}

/// The RODM run and the impulse model, given the impact point and contact plane the RODM found,
/// the same restitution and friction: delta-V within 10 %.
#[test]
fn rodm_and_impulse_model_agree_on_delta_v() {
    let oblique = oblique_example();
    let mut frontal = oblique.clone();
    frontal.name = "full-overlap frontal".into();
    frontal.vehicles[1].position = Position { x_m: 2.2, y_m: 0.0, heading_deg: 180.0 };
    for s in [frontal, oblique] {
        let r = run(&s);
        // The app's own construction: positions and speeds when contact began, the RODM's impact
        // point and plane, the scenario's restitution and inter-vehicle friction.
        let ri = recontour_app::companion::impulse_check(&s, &r).expect("solves").result;
        for (a, b) in r.vehicles.iter().zip(&ri.vehicles) {
            let rel = (b.delta_v_kmh / a.delta_v_kmh - 1.0).abs();
            println!(
                "{}: {} RODM {:.2} km/h, impulse {:.2} km/h ({:+.1} %)",
                s.name,
                a.id,
                a.delta_v_kmh,
                b.delta_v_kmh,
                100.0 * (b.delta_v_kmh / a.delta_v_kmh - 1.0)
            );
            assert!(rel < 0.10, "{}: {} delta-V RODM {} vs impulse {}", s.name, a.id, a.delta_v_kmh, b.delta_v_kmh);
        }
    }
}

/// The crush a RODM barrier impact leaves, put through CRASH3 with the same A and B, returns the
/// RODM's deformation energy within 10 %.
#[test]
fn crash3_on_the_rodm_crush_profile_returns_its_energy() {
    for v_kmh in [35.0, 50.0] {
        let (m, a, b) = (1300.0, 4.0e4, 6.0e5);
        let body = box_body_exact("car", m, 4.3, 1.7, a, b, 0.1);
        let mut s = scenario("barrier", vec![placed("car", body, -2.151, 0.0, 0.0, v_kmh)], 1.0, 50, 0.0);
        s.obstacles.push(Obstacle::Wall { from_m: [0.0, -5.0], to_m: [0.0, 5.0], thickness_m: None, friction: None });
        let r = run(&s);
        let v = &r.vehicles[0];
        assert_eq!(v.crush_face.as_deref(), Some("front"));
        let input = CrushInput {
            format: crush::CRUSH_FORMAT.into(),
            name: String::new(),
            vehicles: vec![CrushVehicle {
                id: "car".into(),
                mass_kg: m,
                a_n_per_m: a,
                b_n_per_m2: b,
                width_m: v.crush_width_m,
                crush_m: v.crush_profile_m.clone(),
                pdof_deg: 0.0,
            }],
            restitution: None,
        };
        let c = crush::solve(&input).expect("solves");
        let e = c.vehicles[0].energy_j;
        println!(
            "{v_kmh} km/h: CRASH3 {:.1} kJ, RODM {:.1} kJ ({:+.1} %)",
            e / 1000.0,
            v.deformation_energy_j / 1000.0,
            100.0 * (e / v.deformation_energy_j - 1.0)
        );
        assert!((e / v.deformation_energy_j - 1.0).abs() < 0.10, "CRASH3 {e} vs RODM {}", v.deformation_energy_j);
    }
}

/// With tyres, impact and run-out keep the balances: momentum changes only by the tyre impulses,
/// and the energy closes with the tyre work.
#[test]
fn the_whole_run_keeps_the_balances_with_tyres() {
    let mut s = oblique_example();
    s.environment.road_friction = 0.8;
    let sol = s.solver.as_mut().expect("solver");
    sol.time_step_ms = Some(1.0);
    let r = run(&s);
    assert!(r.vehicles.iter().all(|v| v.rest.is_some()), "{:?}", r.diagnostics.warnings);
    let b = &r.balances;
    assert!(b.momentum_residual_rel < 1e-9, "momentum {}", b.momentum_residual_rel);
    assert!(b.tyre_j > 0.05 * b.kinetic_initial_j);
    assert!(b.kinetic_final_j == 0.0);
    assert!(b.energy_residual_rel.abs() < 0.02, "energy residual {}", b.energy_residual_rel);
    // The COCA instant is the peak of the first impact: the CG acceleration there, from the change
    // of velocity over the step, is the peak acceleration reported from the forces.
    for v in &r.vehicles {
        let c = v.coca.as_ref().expect("coca");
        let a = (c.accel_cg_g[0].powi(2) + c.accel_cg_g[1].powi(2)).sqrt();
        assert!((a / v.peak_accel_g - 1.0).abs() < 0.02, "COCA acceleration {a} g vs peak {} g", v.peak_accel_g);
        assert!(c.pole_m.is_some() && c.radii_m.len() == c.levels_g.len());
    }
}
