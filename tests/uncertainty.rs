//! Monte Carlo against a closed form, and both studies through the `recontour` command, on files
//! and recorded in a case.

mod common;

use std::path::Path;

use common::cli::{ok, run};
use common::*;
use recontour_uncertainty::Unmonitored;
use recontour_uncertainty::distribution::Distribution;
use recontour_uncertainty::montecarlo;

/// Collinear central impact (docs/validation.md §1) with the striking speed uniform on
/// [40, 60] km/h: delta-V of A is `(1 + e) v m2 / (m1 + m2)`, linear in v, so its percentiles are
/// that map of the uniform's. The sampled percentile of N uniform draws has a standard error of
/// `(b - a) sqrt(p (1 - p) / N)`; the engine's own error is under 1 % (README, validation table).
#[test]
fn percentiles_of_collinear_delta_v_match_the_closed_form() {
    let (m1, m2, b, e) = (1200.0, 1500.0, 1.0e6, 0.4);
    let a = box_body_exact("a", m1, 4.0, 1.6, 0.0, b, e);
    let bb = box_body_exact("b", m2, 4.0, 1.602, 0.0, b, e);
    let mut s = scenario(
        "collinear central impact, uncertain speed",
        vec![placed("A", a, -2.01, 0.0, 0.0, 50.0), placed("B", bb, 2.01, 0.0, 180.0, 0.0)],
        1.0,
        50,
        0.0,
    );
    s.solver.as_mut().expect("solver").max_time_s = Some(0.4);
    let uniform = Distribution::Uniform { min: 40.0, max: 60.0 };
    let spec = montecarlo::Spec {
        format: montecarlo::SPEC_FORMAT.into(),
        parameters: vec![montecarlo::Parameter {
            path: "/vehicles/0/velocity/speed_kmh".into(),
            label: Some("speed of A".into()),
            distribution: uniform.clone(),
        }],
        acceptance: None,
        histogram_bins: None,
    };
    let n = 2000;
    let r = montecarlo::run(&s, &spec, n, 2026, &Unmonitored).expect("runs");
    assert_eq!(r.completed, n);
    let gain = (1.0 + e) * m2 / (m1 + m2);
    let dv = r.vehicles[0].delta_v_kmh.as_ref().expect("delta-V");
    let drawn = r.parameters[0].stats.as_ref().expect("speeds");
    for (p, sampled, speed) in [(0.05, dv.p5, drawn.p5), (0.5, dv.p50, drawn.p50), (0.95, dv.p95, drawn.p95)] {
        let analytic = gain * uniform.quantile(p).expect("closed form");
        let sampling = gain * 20.0 * (p * (1.0 - p) / n as f64).sqrt();
        let tol = 4.0 * sampling + 0.01 * analytic;
        println!("p{:.0}: {sampled:.3} km/h vs {analytic:.3} (tolerance {tol:.3})", p * 100.0);
        assert!((sampled - analytic).abs() < tol, "p{p}: {sampled} vs {analytic} ± {tol}");
        // The sampled delta-V percentile is the map of the sampled speed percentile (one run per
        // draw, monotone in v): this holds to the engine's accuracy, with no sampling error.
        assert!((sampled / (gain * speed) - 1.0).abs() < 0.01, "p{p}: {sampled} vs {}", gain * speed);
    }
    // Momentum: delta-V of B over delta-V of A is m1 / m2 in every sample.
    for smp in r.samples.iter().take(50) {
        let ratio = smp.vehicles[1].delta_v_kmh / smp.vehicles[0].delta_v_kmh;
        assert!((ratio - m1 / m2).abs() < 1e-6, "sample {}: {ratio}", smp.index);
    }
}

fn p(path: &Path) -> &str {
    path.to_str().expect("utf8")
}

#[test]
fn the_command_line_fits_speeds_and_records_studies_in_a_case() {
    let d = tempfile::tempdir().expect("tmp");
    let db = d.path().join("cases.sqlite");
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/library-side-impact.json");
    // The truth: the example's own rest positions, put in as measured.
    let truth: serde_json::Value = serde_json::from_str(&ok(&db, &["simulate", example, "--json"])).expect("json");
    let mut s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(example).expect("example")).expect("json");
    s["name"] = "side impact with measured rest positions".into();
    for i in 0..2 {
        let rest = &truth["vehicles"][i]["rest"];
        s["vehicles"][i]["measured"] = serde_json::json!({ "rest": { "x_m": rest["x_m"], "y_m": rest["y_m"], "heading_deg": rest["heading_deg"] } });
    }
    let scenario = d.path().join("measured.json");
    std::fs::write(&scenario, s.to_string()).expect("write");
    let unknowns = d.path().join("unknowns.json");
    std::fs::write(
        &unknowns,
        serde_json::json!({
            "format": "recontour-fit/1",
            "unknowns": [
                { "path": "/vehicles/0/velocity/speed_kmh", "label": "speed of the Golf", "min": 20, "max": 100, "start": 65 },
                { "path": "/vehicles/1/velocity/speed_kmh", "label": "speed of the Corolla", "min": 10, "max": 80, "start": 15 }
            ],
            "sensitivity": [ { "path": "/environment/road_friction", "label": "road friction", "step": 0.05 },
                             { "path": "/vehicles/0/overrides/mass_kg", "label": "mass of the Golf" } ]
        })
        .to_string(),
    )
    .expect("write");
    ok(&db, &["case", "new", "F-1", "--title", "fit test"]);
    let fit_out = d.path().join("fit.json");
    let fitted = d.path().join("fitted.json");
    let out = ok(
        &db,
        &[
            "fit",
            p(&scenario),
            "--unknowns",
            p(&unknowns),
            "--case",
            "F-1",
            "--out",
            p(&fit_out),
            "--scenario-out",
            p(&fitted),
        ],
    );
    println!("{out}");
    assert!(out.contains("recorded in case F-1"), "{out}");
    assert!(out.contains("speed of the Golf") && out.contains("road friction +0.05"), "{out}");
    let f: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&fit_out).expect("out")).expect("json");
    let (golf, corolla) =
        (f["unknowns"][0]["value"].as_f64().expect("v"), f["unknowns"][1]["value"].as_f64().expect("v"));
    assert!((golf - 50.0).abs() < 1.0 && (corolla - 30.0).abs() < 1.0, "golf {golf}, corolla {corolla}");
    assert_eq!(f["format"], "recontour-fit-result/1");
    let fs: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&fitted).expect("fitted")).expect("json");
    assert_eq!(fs["vehicles"][0]["velocity"]["speed_kmh"].as_f64(), Some(golf));
    // The fitted scenario is a scenario the engine runs.
    ok(&db, &["simulate", p(&fitted)]);

    // Monte Carlo on the stored scenario: the same seed writes the same result, both recorded.
    let spec = d.path().join("spec.json");
    std::fs::write(
        &spec,
        serde_json::json!({
            "format": "recontour-montecarlo/1",
            "parameters": [
                { "path": "/vehicles/0/velocity/speed_kmh", "distribution": { "kind": "normal", "sd": 2, "min": 44, "max": 56 } },
                { "path": "/vehicles/0/overrides/mass_kg", "distribution": { "kind": "triangular", "min": 1300, "max": 1400 } }
            ]
        })
        .to_string(),
    )
    .expect("write");
    let (r1, r2) = (d.path().join("r1.json"), d.path().join("r2.json"));
    let name = "side impact with measured rest positions";
    let out =
        ok(&db, &["montecarlo", name, "--spec", p(&spec), "-n", "16", "--seed", "5", "--case", "F-1", "--out", p(&r1)]);
    assert!(out.contains("within the measured rest position") && out.contains("recorded in case F-1"), "{out}");
    ok(&db, &["montecarlo", name, "--spec", p(&spec), "-n", "16", "--seed", "5", "--case", "F-1", "--out", p(&r2)]);
    assert_eq!(std::fs::read(&r1).expect("r1"), std::fs::read(&r2).expect("r2"), "same seed, same bytes");
    let shown = ok(&db, &["case", "show", "F-1"]);
    assert_eq!(shown.matches(" montecarlo of ").count(), 2, "{shown}");
    assert_eq!(shown.matches(" fit of ").count(), 1, "{shown}");
}

#[test]
fn bad_study_input_names_the_file_and_place_and_exits_2() {
    let d = tempfile::tempdir().expect("tmp");
    let db = d.path().join("cases.sqlite");
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenarios/oblique-offset.json");
    let spec = d.path().join("spec.json");
    std::fs::write(&spec, r#"{"format":"recontour-montecarlo/1","parameters":[{"path":"/vehicles/5/velocity/speed_kmh","distribution":{"kind":"uniform","min":1,"max":2}}]}"#).expect("write");
    let o = run(&db, &["montecarlo", example, "--spec", p(&spec), "-n", "4"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("spec.json: parameters[0].path: '/vehicles/5/velocity/speed_kmh' does not exist"), "{err}");
    // A case's study names the spec file as well, and records nothing.
    ok(&db, &["case", "new", "F-1", "--title", "bad spec"]);
    let o = run(&db, &["montecarlo", example, "--spec", p(&spec), "-n", "4", "--case", "F-1"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("spec.json: parameters[0].path: '/vehicles/5/velocity/speed_kmh' does not exist"), "{err}");
    assert!(!ok(&db, &["case", "show", "F-1"]).contains("montecarlo"), "a refused study was recorded");
    std::fs::write(
        &spec,
        r#"{"format":"recontour-montecarlo/1","parameters":[{"path":"/x","distribution":{"kind":"normal"}}]}"#,
    )
    .expect("write");
    let o = run(&db, &["montecarlo", example, "--spec", p(&spec)]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("spec.json") && err.contains("parameters[0].distribution") && err.contains("sd"), "{err}");
    // A case's study uses the store's library: a --library beside --case is refused, not ignored.
    let o = run(&db, &["montecarlo", example, "--spec", p(&spec), "--case", "F-1", "--library", "/nowhere"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("cannot be used with"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // A sample count out of range is the option's error, not the spec file's.
    let o = run(&db, &["montecarlo", example, "--spec", p(&spec), "-n", "0"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--samples") && err.contains("1..=1000000") && !err.contains("spec.json"), "{err}");
    let unknowns = d.path().join("u.json");
    std::fs::write(
        &unknowns,
        r#"{"format":"recontour-fit/1","unknowns":[{"path":"/environment/road_friction","min":0.9,"max":0.1}]}"#,
    )
    .expect("write");
    let o = run(&db, &["fit", example, "--unknowns", p(&unknowns)]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("u.json: unknowns[0]: min (0.9) must be below max (0.1)"), "{err}");
}
