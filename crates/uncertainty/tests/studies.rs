//! Monte Carlo and the backward fit on the two-car oblique offset example (impact and run-out).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use recontour_engine::scenario::{Measured, Position};
use recontour_engine::{NoObserver, RunOptions, Scenario, SimResult, simulate};
use recontour_uncertainty::fit::{self, FitSpec, Measurement, Unknown};
use recontour_uncertainty::montecarlo::{self, Spec};
use recontour_uncertainty::{Flag, Monitor, StudyError, Unmonitored};

fn oblique() -> Scenario {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenarios/oblique-offset.json");
    let mut s = recontour_engine::json::parse_scenario(&std::fs::read_to_string(path).expect("example"))
        .expect("valid scenario");
    s.environment.road_friction = 0.8;
    s
}

fn single(s: &Scenario) -> SimResult {
    simulate(s, &RunOptions::default(), &mut NoObserver).expect("runs")
}

fn spec(json: serde_json::Value) -> Spec {
    montecarlo::parse_spec(&json.to_string()).expect("valid spec")
}

fn spread() -> Spec {
    spec(serde_json::json!({
        "format": "recontour-montecarlo/1",
        "parameters": [
            { "path": "/vehicles/0/velocity/speed_kmh", "distribution": { "kind": "normal", "sd": 3.0, "min": 40, "max": 60 } },
            { "path": "/vehicles/1/velocity/speed_kmh", "distribution": { "kind": "uniform", "min": 35, "max": 45 } },
            { "path": "/environment/road_friction", "distribution": { "kind": "triangular", "min": 0.7, "max": 0.9 } }
        ]
    }))
}

#[test]
fn zero_width_distributions_reproduce_the_single_run_exactly() {
    let mut s = oblique();
    let one = single(&s);
    // Measured where the single run stops: every sample is within.
    for (sv, v) in s.vehicles.iter_mut().zip(&one.vehicles) {
        let r = v.rest.as_ref().expect("at rest");
        sv.measured = Some(Measured {
            rest: Some(Position { x_m: r.x_m, y_m: r.y_m, heading_deg: r.heading_deg }),
            crush_m: None,
        });
    }
    let one = single(&s);
    let spec = spec(serde_json::json!({
        "format": "recontour-montecarlo/1",
        "parameters": [
            { "path": "/vehicles/0/velocity/speed_kmh", "distribution": { "kind": "uniform", "min": 50, "max": 50 } },
            { "path": "/vehicles/1/velocity/speed_kmh", "distribution": { "kind": "normal", "sd": 0 } },
            { "path": "/environment/road_friction", "distribution": { "kind": "triangular", "min": 0.8, "max": 0.8 } },
            { "path": "/vehicles/0/vehicle/mass_kg", "distribution": { "kind": "normal", "sd": 0, "min": 1000, "max": 2000 } }
        ]
    }));
    let mc = montecarlo::run(&s, &spec, 6, 42, &Unmonitored).expect("runs");
    assert_eq!((mc.completed, mc.failed), (6, 0));
    assert_eq!(mc.scenario_sha256, one.scenario_sha256);
    for (v, mv) in one.vehicles.iter().zip(&mc.vehicles) {
        let rest = v.rest.as_ref().expect("at rest");
        for (stats, exact) in [
            (&mv.delta_v_kmh, v.delta_v_kmh),
            (&mv.vf_kmh, v.vf_kmh),
            (&mv.deformation_energy_j, v.deformation_energy_j),
            (&mv.rest_x_m, rest.x_m),
            (&mv.rest_y_m, rest.y_m),
            (&mv.rest_heading_deg, rest.heading_deg),
        ] {
            let st = stats.as_ref().expect("summarised");
            assert_eq!([st.p5, st.p50, st.p95, st.min, st.max], [exact; 5], "vehicle {}", v.id);
            // Six samples bound the median (ranks 1 and 6: P(B = 0) = P(B = 6) = 1/64 < 2.5 %)
            // but neither tail percentile on its outer side.
            let ci = st.ci95.as_ref().expect("intervals");
            assert_eq!((ci.p5, ci.p50, ci.p95), ([None, Some(exact)], [Some(exact); 2], [Some(exact), None]));
        }
        assert_eq!(mv.within_rest_fraction, Some(1.0));
        // All 6 within: the exact interval is [0.025^(1/6), 1].
        let [lo, hi] = mv.within_rest_fraction_ci95.expect("interval");
        assert!((lo - 0.025f64.powf(1.0 / 6.0)).abs() < 1e-9 && hi == 1.0, "{lo} {hi}");
    }
    assert_eq!(mc.within_all_fraction, Some(1.0));
    assert_eq!(mc.within_all_fraction_ci95, mc.vehicles[0].within_rest_fraction_ci95);
    for sample in &mc.samples {
        assert_eq!(sample.inputs, vec![50.0, 40.0, 0.8, mc.parameters[3].nominal]);
        assert_eq!(sample.vehicles[0].rest, one.vehicles[0].rest);
    }
}

#[test]
fn the_same_seed_gives_the_same_result_on_any_number_of_threads() {
    let s = oblique();
    let spec = spread();
    let on = |threads: usize, seed: u64| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        pool.install(|| montecarlo::run(&s, &spec, 12, seed, &Unmonitored).expect("runs"))
    };
    let one = on(1, 7);
    let three = on(3, 7);
    assert_eq!(one, three, "one thread and three give the same result");
    let p = |r: &montecarlo::McResult| r.vehicles[0].delta_v_kmh.as_ref().map(|s| s.p50.to_bits());
    assert_eq!(p(&one), p(&three));
    let other = on(2, 8);
    assert_ne!(one.samples[0].inputs, other.samples[0].inputs, "another seed draws other inputs");
    // Inputs stay in their bounds; the drawn spread is reported.
    for smp in &one.samples {
        assert!((40.0..=60.0).contains(&smp.inputs[0]) && (35.0..=45.0).contains(&smp.inputs[1]));
        assert!((0.7..=0.9).contains(&smp.inputs[2]));
    }
    assert_eq!(one.parameters[2].stats.as_ref().map(|s| s.n), Some(12));
    assert_eq!(one.within_all_fraction, None, "nothing measured, nothing to be within");
    assert_eq!(one.within_all_fraction_ci95, None);
}

#[test]
fn bad_specs_name_the_place() {
    let s = oblique();
    let bad = spec(serde_json::json!({
        "format": "recontour-montecarlo/1",
        "parameters": [
            { "path": "/vehicles/0/velocity/speed", "distribution": { "kind": "uniform", "min": 1, "max": 2 } },
            { "path": "/vehicles/0/id", "distribution": { "kind": "uniform", "min": 1, "max": 2 } },
            { "path": "/environment/road_friction", "distribution": { "kind": "uniform", "min": 2, "max": 1 } },
            { "path": "environment/road_friction", "distribution": { "kind": "triangular", "min": 0.1, "max": 0.2 } },
            { "path": "/solver/nodes_per_vehicle", "distribution": { "kind": "uniform", "min": 40, "max": 60 } }
        ]
    }));
    let Err(StudyError::Input(e)) = montecarlo::run(&s, &bad, 10, 1, &Unmonitored) else { panic!("refused") };
    let all = e.join("\n");
    assert!(all.contains("parameters[0].path: '/vehicles/0/velocity/speed' does not exist"), "{all}");
    assert!(all.contains("parameters[1].path: '/vehicles/0/id' is a string"), "{all}");
    assert!(all.contains("parameters[2].distribution: min (2) is above max (1)"), "{all}");
    assert!(all.contains("parameters[3].path: 'environment/road_friction' is not a JSON Pointer"), "{all}");
    assert!(all.contains("parameters[4].path: '/solver/nodes_per_vehicle' takes whole numbers only"), "{all}");
    let e = montecarlo::parse_spec(
        r#"{"format":"recontour-montecarlo/1","parameters":[{"path":"/x","distribution":{"kind":"beta"}}]}"#,
    )
    .expect_err("unknown kind");
    assert!(e.to_string().contains("parameters[0].distribution"), "{e}");
    // A sample the engine refuses is reported, not fatal.
    let neg = spec(serde_json::json!({
        "format": "recontour-montecarlo/1",
        "parameters": [ { "path": "/vehicles/0/vehicle/mass_kg", "distribution": { "kind": "uniform", "min": -10, "max": -5 } } ]
    }));
    let r = montecarlo::run(&s, &neg, 3, 1, &Unmonitored).expect("runs");
    assert_eq!((r.completed, r.failed), (0, 3));
    assert!(r.samples[0].error.as_deref().is_some_and(|e| e.contains("mass_kg")), "{:?}", r.samples[0].error);
}

struct CancelAfter(AtomicUsize, usize);

impl Monitor for CancelAfter {
    fn progress(&self, done: usize, _: usize) {
        self.0.store(done, Ordering::Relaxed);
    }
    fn cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed) >= self.1
    }
}

#[test]
fn studies_report_progress_and_stop_when_cancelled() {
    let s = oblique();
    let seen = AtomicUsize::new(0);
    let cancel = AtomicBool::new(false);
    let flag = Flag {
        cancel: &cancel,
        on_progress: |done: usize, total: usize| {
            assert_eq!(total, 4);
            seen.fetch_max(done, Ordering::Relaxed);
        },
    };
    montecarlo::run(&s, &spread(), 4, 1, &flag).expect("runs");
    assert_eq!(seen.load(Ordering::Relaxed), 4);
    let stop = CancelAfter(AtomicUsize::new(0), 3);
    match montecarlo::run(&s, &spread(), 400, 1, &stop) {
        Err(StudyError::Cancelled { done, total }) => assert!((3..400).contains(&done) && total == 400, "{done}"),
        other => panic!("not cancelled: {other:?}"),
    }
    let fit_spec = speeds_spec(50.0, 40.0, 10.0);
    let mut measured = oblique();
    measure_rest(&mut measured);
    match fit::fit(&measured, &fit_spec, &CancelAfter(AtomicUsize::new(0), 5)) {
        Err(StudyError::Cancelled { done, .. }) => assert!((5..20).contains(&done), "{done}"),
        other => panic!("not cancelled: {other:?}"),
    }
}

/// Cancels once it has been asked a given number of times (a front end's Cancel pressed while a
/// sample runs).
struct CancelOnPoll(AtomicUsize, usize);

impl Monitor for CancelOnPoll {
    fn progress(&self, _: usize, _: usize) {}
    fn cancelled(&self) -> bool {
        self.0.fetch_add(1, Ordering::Relaxed) >= self.1
    }
}

#[test]
fn a_cancel_stops_the_running_sample_within_a_step() {
    let s = oblique();
    let steps = single(&s).diagnostics.steps;
    assert!(steps > 100, "the run-out takes {steps} steps");
    // One sample: cancelled on the 20th question, long before its run would end.
    let monitor = CancelOnPoll(AtomicUsize::new(0), 20);
    match montecarlo::run(&s, &spread(), 1, 1, &monitor) {
        Err(StudyError::Cancelled { done, total }) => assert_eq!((done, total), (0, 1)),
        other => panic!("not cancelled: {other:?}"),
    }
    // Asked once per step and once more: it stopped right after the 20th answer, a step later.
    assert_eq!(monitor.0.load(Ordering::Relaxed), 21);
}

/// Puts the scenario's own computed rest positions in as measured.
fn measure_rest(s: &mut Scenario) -> SimResult {
    let r = single(s);
    for (sv, v) in s.vehicles.iter_mut().zip(&r.vehicles) {
        let rest = v.rest.as_ref().expect("at rest");
        sv.measured = Some(Measured {
            rest: Some(Position { x_m: rest.x_m, y_m: rest.y_m, heading_deg: rest.heading_deg }),
            crush_m: None,
        });
    }
    r
}

fn speeds_spec(a: f64, b: f64, off: f64) -> FitSpec {
    FitSpec {
        format: fit::SPEC_FORMAT.into(),
        unknowns: vec![
            Unknown {
                path: "/vehicles/0/velocity/speed_kmh".into(),
                label: Some("speed of A".into()),
                min: 10.0,
                max: 120.0,
                start: Some(a + off),
            },
            Unknown {
                path: "/vehicles/1/velocity/speed_kmh".into(),
                label: Some("speed of B".into()),
                min: 10.0,
                max: 120.0,
                start: Some(b + off),
            },
        ],
        measurements: None,
        sensitivity: None,
        max_evaluations: None,
    }
}

/// At 1 ms. At the example's 5 ms the rest positions carry numerical noise that is rough at the
/// scale of a km/h (README, known limitations): a grid of the misfit every 0.5 km/h over A 46–52
/// and B 37–41 km/h shows the true speeds as an isolated zero beside a wider second basin at
/// about 48.5 / 39 km/h, and a simplex that falls into that basin ends 1.5 km/h off. With the
/// contact rounds the engine used to take, the grid was as rough (a basin at 48.5 / 38.5 km/h)
/// and the fit at 5 ms happened to reach the true speeds. At 1 ms the grid has one smooth
/// basin, around the true speeds.
#[test]
fn fitting_its_own_rest_positions_recovers_the_speeds() {
    let mut s = oblique();
    s.solver.get_or_insert_with(Default::default).time_step_ms = Some(1.0);
    let truth = measure_rest(&mut s);
    for off in [15.0, -15.0] {
        let f = fit::fit(&s, &speeds_spec(50.0, 40.0, off), &Unmonitored).expect("fits");
        let (a, b) = (f.unknowns[0].value, f.unknowns[1].value);
        println!(
            "start {off:+}: A {a:.3} B {b:.3} km/h, cost {:.2e}, {} evaluations, {}; se {:?}",
            f.cost,
            f.evaluations,
            f.termination,
            f.unknowns.iter().map(|u| u.standard_error).collect::<Vec<_>>()
        );
        assert!((a - 50.0).abs() < 1.0 && (b - 40.0).abs() < 1.0, "from {off:+} km/h: A {a}, B {b}");
        // Residuals: six (x, y, heading of both), all small against their sds.
        assert_eq!(f.residuals.len(), 6);
        assert!(f.residuals.iter().all(|r| r.normalised.abs() < 1.0), "{:?}", f.residuals);
        assert!(f.sensitivity.identifiable, "{}", f.sensitivity.note);
        assert_eq!(f.sensitivity.to_measurements.len(), 6);
        // Default inputs: road friction, vehicle friction (given in the example), two masses.
        let labels: Vec<&str> = f.sensitivity.to_inputs.iter().map(|i| i.label.as_str()).collect();
        assert_eq!(labels, ["road friction", "vehicle-to-vehicle friction", "mass of A", "mass of B"]);
        // Higher road friction: the same rest positions need more kinetic energy before the impact
        // (how it shares between the two speeds depends on the impact; B's may even drop).
        let mu = &f.sensitivity.to_inputs[0];
        let (ma, mb) = (truth.settings.vehicles[0].mass_kg, truth.settings.vehicles[1].mass_kg);
        let more_energy = ma * 50.0 * mu.change[0] + mb * 40.0 * mu.change[1];
        assert!(more_energy > 0.0, "{mu:?}");
        // The fitted scenario's run is the one reported, and stops where measured.
        for (v, t) in f.result.vehicles.iter().zip(&truth.vehicles) {
            let (r, tr) = (v.rest.as_ref().expect("rest"), t.rest.as_ref().expect("rest"));
            assert!(((r.x_m - tr.x_m).powi(2) + (r.y_m - tr.y_m).powi(2)).sqrt() < 0.25);
        }
    }
}

#[test]
fn an_edr_delta_v_alone_fits_one_speed() {
    let s = oblique();
    let truth = single(&s);
    let spec = FitSpec {
        format: fit::SPEC_FORMAT.into(),
        unknowns: vec![Unknown {
            path: "/vehicles/0/velocity/speed_kmh".into(),
            label: None,
            min: 20.0,
            max: 90.0,
            start: Some(65.0),
        }],
        measurements: Some(vec![Measurement::DeltaV {
            vehicle: "A".into(),
            delta_v_kmh: truth.vehicles[0].delta_v_kmh,
            sd_kmh: Some(1.0),
        }]),
        sensitivity: Some(vec![]),
        max_evaluations: Some(120),
    };
    let f = fit::fit(&s, &spec, &Unmonitored).expect("fits");
    assert!((f.unknowns[0].value - 50.0).abs() < 1.0, "{}", f.unknowns[0].value);
    assert_eq!(f.residuals[0].measurement, "delta-V A");
    assert!(f.evaluations <= 120);
    let se = f.unknowns[0].standard_error.expect("identifiable");
    assert!(se > 0.0 && se < 5.0, "one km/h of delta-V sd gives about a km/h of speed: {se}");
}

#[test]
fn fit_specs_are_checked_against_the_scenario() {
    let s = oblique();
    let mut spec = speeds_spec(50.0, 40.0, 100.0);
    spec.measurements = Some(vec![Measurement::Rest { vehicle: "C".into(), sd_m: None, sd_heading_deg: None }]);
    let Err(StudyError::Input(e)) = fit::fit(&s, &spec, &Unmonitored) else { panic!("refused") };
    let all = e.join("\n");
    assert!(all.contains("unknowns[0].start: 150 lies outside [min, max] = [10, 120]"), "{all}");
    assert!(all.contains("measurements[0].vehicle: no vehicle 'C'"), "{all}");
    spec.measurements = None;
    spec.unknowns[0].start = None;
    spec.unknowns[1].start = None;
    let Err(StudyError::Input(e)) = fit::fit(&s, &spec, &Unmonitored) else { panic!("refused") };
    assert!(e[0].contains("nothing to fit"), "{e:?}");
}

/// A run refused, a cancel or the budget while the first simplex is evaluated end the fit with
/// an answer (argmin's Nelder–Mead unwraps those costs: each of them panicked the fit).
#[test]
fn a_fit_stopped_in_its_first_simplex_answers_instead_of_panicking() {
    let mut s = oblique();
    measure_rest(&mut s);
    // Bounds wider than the engine's speeds: the first simplex steps from 480 to 540 km/h.
    let mut spec = speeds_spec(50.0, 40.0, 0.0);
    spec.unknowns[0].max = 600.0;
    spec.unknowns[0].start = Some(480.0);
    match fit::fit(&s, &spec, &Unmonitored) {
        Err(StudyError::Input(e)) => {
            assert!(e[0].contains("a run of the fit failed") && e[0].contains("speed_kmh"), "{e:?}")
        }
        other => panic!("not refused: {other:?}"),
    }
    let spec = speeds_spec(50.0, 40.0, 5.0);
    match fit::fit(&s, &spec, &CancelAfter(AtomicUsize::new(0), 0)) {
        Err(StudyError::Cancelled { done: 0, .. }) => {}
        other => panic!("not cancelled at once: {other:?}"),
    }
    // The smallest budget runs out in a later simplex (the searches restart), as an answer.
    let spec = FitSpec { max_evaluations: Some(10), ..speeds_spec(50.0, 40.0, 5.0) };
    let r = fit::fit(&s, &spec, &Unmonitored).expect("a fit out of budget is a result");
    assert!(!r.converged && r.termination.contains("budget"), "{}", r.termination);
}

/// A spec of a later minor version is read as the file reader reads it (it was read, then
/// refused by the study).
#[test]
fn a_later_minor_version_of_a_spec_runs() {
    let s = oblique();
    let mut v: serde_json::Value = serde_json::to_value(spread()).expect("json");
    v["format"] = "recontour-montecarlo/1.1".into();
    montecarlo::run(&s, &spec(v), 2, 1, &Unmonitored).expect("a /1.1 spec runs");
    let mut f = speeds_spec(50.0, 40.0, 5.0);
    f.format = "recontour-fit/1.1".into();
    f.max_evaluations = Some(10);
    let mut m = oblique();
    measure_rest(&mut m);
    fit::fit(&m, &f, &Unmonitored).expect("a /1.1 fit spec runs");
}
