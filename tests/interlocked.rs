//! Interlocked corners: a corner of one car driven into the other's rear corner, which then
//! wraps round it, so that nodes of each car sit in a pocket of the other's outline. With high
//! friction between the cars the energy balance of such runs does not close (and varies with the
//! time step); the run must say so. The cases come from the random-scenario test
//! (tests/properties.rs).

mod common;

use common::pair::{Params, build};
use common::*;

/// Case 38 of the random scenarios (tests/properties.rs): A's front corner wraps round B's rear corner.
fn interlocked(mu: f64) -> Params {
    Params {
        m: [1932.745265629986, 1948.876104966562],
        len: [4.085829751488213, 4.795482090145239],
        wid: [1.6386895930133536, 1.6910633727876994],
        a: [2304.1920171116844, 28849.64225192444],
        b: [1002159.1144465755, 494656.7180896304],
        e: [0.3833947105147271, 0.023875474001109096],
        t: [0.6208571080275713, 0.5307510220438562],
        speed: [52.439107575127665, 24.49927009661954],
        bearing_deg: 15.979238314530688,
        aim_deg: 0.049797636828101025,
        heading_b_deg: 15.549901393971815,
        mu,
        nodes: 56,
        dt_ms: 1.2965134818256698,
        generated: true,
    }
}

fn has(r: &recontour_engine::SimResult, what: &str) -> bool {
    r.diagnostics.warnings.iter().any(|w| w.contains(what))
}

#[test]
fn interlocked_corners_with_friction_warn_that_the_energy_balance_does_not_close() {
    let case = |mu: f64| run(&build(&interlocked(mu)));
    let r = case(0.7443325240034934);
    assert!(r.balances.energy_residual_rel < -0.05, "{}", r.balances.energy_residual_rel);
    assert!(has(&r, "energy balance does not close"), "{:?}", r.diagnostics.warnings);
    // Without friction between the cars the same crash closes its balance and does not warn:
    // the residual comes from the friction at the interlocked corners.
    let r = case(0.0);
    assert!(r.balances.energy_residual_rel.abs() < 0.02, "{}", r.balances.energy_residual_rel);
    assert!(!has(&r, "energy balance"), "{:?}", r.diagnostics.warnings);
}

#[test]
fn a_clean_crash_does_not_warn_about_its_energy_balance() {
    let r = run(&oblique_example());
    assert!(r.balances.energy_residual_rel.abs() < 0.02);
    assert!(!has(&r, "energy balance"), "{:?}", r.diagnostics.warnings);
}

/// The shrunk form of the same crash that the random-scenario test found: shorter cars, B's
/// restitution 0 and A's Campbell A 0, at 1 ms. One of B's nodes ends up in a pocket of A's
/// outline; along the impact-plane normal the face it would be linked to lies 3 m away across
/// A. Linked there, the force solve drove the contours through each other: 5.2 m of crush in a
/// 3.5 m car and an energy residual of -18,700 %. Linked to the face it sits behind, the crash
/// stays a crash.
#[test]
fn a_node_hooked_into_a_pocket_does_not_drive_the_cars_through_each_other() {
    let mut p = interlocked(0.7443325240034934);
    (p.len, p.wid[1], p.a[0], p.e[1], p.t[0]) = ([3.5, 3.5], 1.55, 0.0, 0.0, 0.2);
    (p.aim_deg, p.nodes, p.dt_ms) = (0.0, 46, 1.0);
    let r = run(&build(&p));
    for v in &r.vehicles {
        assert!(v.max_crush_m < 1.0, "{} crushed {} m", v.id, v.max_crush_m);
    }
    let res = r.balances.energy_residual_rel;
    assert!(res.is_finite() && res.abs() < 0.5, "energy residual {res}");
    assert!(has(&r, "energy balance does not close"), "{:?}", r.diagnostics.warnings);
}
