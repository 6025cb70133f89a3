//! Interlocked corners: a corner of one car driven into the other's rear corner, which then
//! wraps round it, so that nodes of each car sit in a pocket of the other's outline. With high
//! friction between the cars the energy balance of such runs does not close (and varies with the
//! time step); the run must say so. The cases come from the random-scenario test
//! (tests/properties.rs).

mod common;

use common::pair::{Params, build};
use common::*;

/// Case 38 of the 64 random scenarios: A's front corner wraps round B's rear corner.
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
