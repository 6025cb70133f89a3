//! The desktop app's use cases against a real SQLite file: the demo case a new database starts
//! with, the impulse check recorded beside its RODM run, vehicle drawings and DXF import.

use recontour_app::{companion, demo, run_view, vehicles};
use recontour_store::Store;

async fn fresh() -> (tempfile::TempDir, Store) {
    let dir = tempfile::tempdir().expect("temp dir");
    let (store, report) = Store::open(&dir.path().join("cases.sqlite"), "test").await.expect("open");
    assert!(report.created);
    (dir, store)
}

#[tokio::test]
async fn the_demo_case_is_complete_and_its_run_is_the_engines() {
    let (_dir, store) = fresh().await;
    demo::seed_demo_case(&store).await.expect("seed");
    demo::seed_demo_case(&store).await.expect("a second seeding leaves it alone");
    let d = store.case_detail(demo::DEMO_CASE).await.expect("demo case");
    assert_eq!(d.vehicles.len(), 2);
    assert_eq!((d.scenarios.len(), d.runs.len()), (1, 1));
    // The recorded result is what the engine gives for the shipped scenario.
    let view = run_view(&store, &d.runs[0].uuid).await.expect("run");
    let s = recontour_engine::json::parse_scenario(demo::DEMO_SCENARIO).expect("scenario");
    let s = store.library().await.expect("library").resolve(&s).expect("resolves");
    let r = recontour_engine::simulate(
        &s,
        &recontour_engine::RunOptions { history: true },
        &mut recontour_engine::NoObserver,
    )
    .expect("runs");
    for (a, b) in view.result.vehicles.iter().zip(&r.vehicles) {
        assert_eq!(a.delta_v_kmh, b.delta_v_kmh, "{}", a.id);
    }
    // The paper's reference delta-V (15 / 13 km/h) within the paper's own 3 km/h.
    assert!((view.result.vehicles[0].delta_v_kmh - 15.0).abs() < 3.0);
    assert!(store.verify_audit().await.expect("verify").problem.is_none());
}

/// A seeding cut short after the case (or after one vehicle) is completed by the next, and a
/// complete demo case is left as it is.
#[tokio::test]
async fn a_demo_case_that_a_seeding_left_incomplete_is_completed() {
    let (_dir, store) = fresh().await;
    let fields = recontour_store::CaseFields { title: "Demo".into(), ..Default::default() };
    store.create_case(demo::DEMO_CASE, &fields).await.expect("case only");
    demo::seed_demo_case(&store).await.expect("completed");
    let d = store.case_detail(demo::DEMO_CASE).await.expect("demo case");
    assert_eq!((d.vehicles.len(), d.scenarios.len(), d.runs.len()), (2, 1, 1));
    let entries = store.verify_audit().await.expect("verify").entries;
    demo::seed_demo_case(&store).await.expect("again");
    assert_eq!(store.verify_audit().await.expect("verify").entries, entries, "nothing more written");
}

#[tokio::test]
async fn an_impulse_check_is_recorded_beside_the_run_it_checks() {
    let (_dir, store) = fresh().await;
    demo::seed_demo_case(&store).await.expect("seed");
    let rodm = store.case_detail(demo::DEMO_CASE).await.expect("case").runs[0].clone();
    let check = companion::record_impulse_check(&store, demo::DEMO_CASE, &rodm.uuid).await.expect("check");
    let run = check.run.clone().expect("recorded");
    assert_eq!(run.model, "impulse");
    assert_eq!(run.scenario_uuid, rodm.scenario_uuid);
    assert!(check.input.name.contains(&rodm.uuid), "the input names the run it checks");
    // Momentum: the impulse model conserves it exactly; its delta-V ratio is the mass ratio.
    let (m1, m2) = (check.input.vehicles[0].mass_kg, check.input.vehicles[1].mass_kg);
    let (a, b) = (&check.result.vehicles[0], &check.result.vehicles[1]);
    assert!((a.delta_v_kmh * m1 - b.delta_v_kmh * m2).abs() < 1e-9 * a.delta_v_kmh * m1);
    // What was recorded is exactly what was returned.
    let (_, input, result) = store.run_data(&run.uuid).await.expect("stored");
    assert_eq!(input, serde_json::to_string(&check.input).expect("json"));
    assert_eq!(result, serde_json::to_string(&check.result).expect("json"));
    // An impulse run is not read as a RODM run, and a check of a check is refused.
    assert!(run_view(&store, &run.uuid).await.is_err());
    assert!(companion::record_impulse_check(&store, demo::DEMO_CASE, &run.uuid).await.is_err());
    assert_eq!(store.case_detail(demo::DEMO_CASE).await.expect("case").runs.len(), 2);
}

/// A stored result need not be the engine's own (an archive's result is checked against its own
/// hash only): one whose history or settings are shorter than they should be is refused with
/// the reason, where indexing them panicked the app's command.
#[tokio::test]
async fn an_impulse_check_of_a_truncated_result_is_refused_not_a_panic() {
    let (_dir, store) = fresh().await;
    demo::seed_demo_case(&store).await.expect("seed");
    let rodm = store.case_detail(demo::DEMO_CASE).await.expect("case").runs[0].clone();
    let view = run_view(&store, &rodm.uuid).await.expect("run");
    assert!(companion::impulse_check(&view.scenario, &view.result).is_ok());
    let mut short = view.result.clone();
    for v in &mut short.history.as_mut().expect("history").vehicles {
        v.heading_deg.truncate(1);
    }
    let e = companion::impulse_check(&view.scenario, &short).map(|_| ()).expect_err("refused").to_string();
    assert!(e.contains("history is shorter"), "{e}");
    let mut fewer = view.result.clone();
    fewer.settings.vehicles.pop();
    let e = companion::impulse_check(&view.scenario, &fewer).map(|_| ()).expect_err("refused").to_string();
    assert!(e.contains("settings lack a vehicle"), "{e}");
}

#[tokio::test]
async fn a_library_vehicle_is_drawn_with_its_zones_and_wheels() {
    let (_dir, store) = fresh().await;
    let v = vehicles::library_vehicle(&store, "vw-golf-2012").await.expect("golf");
    let d = &v.drawing;
    assert_eq!(d.nodes_m.len(), d.zones.len());
    assert_eq!(d.wheels_m.len(), 4);
    // Wheels at the axles the vehicle gives, inside the outline's extents.
    assert!((d.wheels_m[0][0] - d.wheels_m[2][0] - v.vehicle.wheelbase_m).abs() < 1e-12);
    let max_x = d.outline_m.iter().map(|p| p[0]).fold(f64::MIN, f64::max);
    assert!(d.wheels_m[0][0] < max_x);
    assert!(d.zones.iter().any(|z| z == "front") && d.zones.iter().any(|z| z == "rear"));
    assert!(vehicles::library_vehicle(&store, "vw-golff-2012").await.is_err());
}

#[tokio::test]
async fn a_drawing_becomes_a_user_vehicle_and_bad_input_writes_nothing() {
    let (_dir, store) = fresh().await;
    let fixtures =
        std::env::var_os("RECONTOUR_DXF_FIXTURES").expect("RECONTOUR_DXF_FIXTURES (scripts/test.sh sets it)");
    let bytes = std::fs::read(std::path::Path::new(&fixtures).join("lwpolyline_R2018.dxf")).expect("ezdxf drawing");
    let before = store.library_rows().await.expect("rows").len();
    let req = vehicles::DxfRequest {
        template: Some("vw-golf-2012".into()),
        id: Some("drawn-car".into()),
        make: Some("Drawn".into()),
        model: Some("Car".into()),
        ..Default::default()
    };
    // Garbage: a clear error naming the file, nothing saved.
    let e = vehicles::import_dxf_vehicle(&store, b"0\nSECTION\n2\nnonsense", "bad.dxf", &req, true).await;
    assert!(e.as_ref().err().is_some_and(|e| e.to_string().contains("bad.dxf")), "{e:?}");
    // The preview writes nothing either.
    let preview = vehicles::import_dxf_vehicle(&store, &bytes, "car.dxf", &req, false).await.expect("preview");
    assert_eq!(store.library_rows().await.expect("rows").len(), before);
    // The drawing is 4.2 m x 1.8 m (ezdxf wrote it; see tests/fixtures/dxf).
    assert!((preview.vehicle.length_m - 4.2).abs() < 1e-3 && (preview.vehicle.width_m - 1.8).abs() < 1e-3);
    let saved = vehicles::import_dxf_vehicle(&store, &bytes, "car.dxf", &req, true).await.expect("saved");
    assert_eq!(saved.vehicle, preview.vehicle);
    let v = vehicles::library_vehicle(&store, "drawn-car").await.expect("in the library");
    assert_eq!(v.item.origin, "user");
    // A shipped id cannot be overwritten by an edited copy.
    let mut golf = vehicles::library_vehicle(&store, "vw-golf-2012").await.expect("golf").vehicle;
    golf.mass_kg += 100.0;
    assert!(vehicles::save_user_vehicle(&store, golf).await.is_err());
}

/// An archived case refuses a run before the engine is started (a study of minutes would
/// otherwise be computed and then not kept) and a recorded report before it is built; a
/// report that is not recorded is reading, which an archived case allows.
#[tokio::test]
async fn an_archived_case_refuses_a_run_before_computing_it() {
    struct Count(usize);
    impl recontour_engine::Observer for Count {
        fn progress(&mut self, _: &recontour_engine::Progress) -> bool {
            self.0 += 1;
            true
        }
    }
    let (_dir, store) = fresh().await;
    demo::seed_demo_case(&store).await.expect("seed");
    store.archive_case(demo::DEMO_CASE).await.expect("archive");
    let entries = store.verify_audit().await.expect("verify").entries;
    let mut seen = Count(0);
    let name = store.case_detail(demo::DEMO_CASE).await.expect("case").scenarios[0].name.clone();
    let source = recontour_app::ScenarioSource::Stored { name: &name, version: None };
    let e = recontour_app::run_scenario(&store, demo::DEMO_CASE, source, &mut seen).await.err().expect("refused");
    assert!(e.to_string().contains("is archived"), "{e}");
    assert_eq!(seen.0, 0, "the engine was not started");
    use recontour_app::reports::build_report;
    use recontour_report::Paper;
    let e = build_report(&store, demo::DEMO_CASE, None, Paper::A4, None, true).await.err().expect("refused");
    assert!(e.to_string().contains("is archived"), "{e}");
    build_report(&store, demo::DEMO_CASE, None, Paper::A4, None, false).await.expect("a preview reads only");
    assert_eq!(store.verify_audit().await.expect("verify").entries, entries, "nothing written");
}

/// A new scenario text becomes a version only with the run on it: one that the engine refuses,
/// that names a vehicle the library lacks, or that is cancelled, leaves the case as it was; one
/// that runs saves the version, then records the run on it.
#[tokio::test]
async fn a_failed_run_of_a_new_scenario_saves_no_version() {
    struct Stop;
    impl recontour_engine::Observer for Stop {
        fn progress(&mut self, _: &recontour_engine::Progress) -> bool {
            false
        }
    }
    let (_dir, store) = fresh().await;
    demo::seed_demo_case(&store).await.expect("seed");
    let entries = store.verify_audit().await.expect("verify").entries;
    let mut s: serde_json::Value = serde_json::from_str(demo::DEMO_SCENARIO).expect("json");
    s["name"] = "edited scene".into();
    // Refused by the engine after the text was read and resolved: the two cars start overlapping.
    let mut refused = s.clone();
    refused["vehicles"][1]["position"] = refused["vehicles"][0]["position"].clone();
    let mut unknown = s.clone();
    unknown["vehicles"][0]["library"] = "no-such-vehicle".into();
    let run = |text: String| {
        let store = &store;
        async move {
            let source = recontour_app::ScenarioSource::Text { text: &text, file: "scene.json" };
            recontour_app::run_scenario(store, demo::DEMO_CASE, source, &mut recontour_engine::NoObserver).await
        }
    };
    for (what, text, says) in [("refused", refused, "overlap"), ("unknown vehicle", unknown, "no-such-vehicle")] {
        let e = run(text.to_string()).await.err().unwrap_or_else(|| panic!("{what}: ran"));
        assert!(matches!(e, recontour_app::AppError::Input(_)) && e.to_string().contains(says), "{what}: {e}");
    }
    let text = s.to_string();
    let source = recontour_app::ScenarioSource::Text { text: &text, file: "scene.json" };
    let e = recontour_app::run_scenario(&store, demo::DEMO_CASE, source, &mut Stop).await.err().expect("cancelled");
    assert!(matches!(e, recontour_app::AppError::Cancelled(_)), "{e}");
    let d = store.case_detail(demo::DEMO_CASE).await.expect("case");
    assert_eq!((d.scenarios.len(), d.runs.len()), (1, 1), "nothing saved");
    assert_eq!(store.verify_audit().await.expect("verify").entries, entries, "nothing written");
    let ok = run(text).await.expect("runs");
    assert!(ok.new_version);
    let d = store.case_detail(demo::DEMO_CASE).await.expect("case");
    assert_eq!((d.scenarios.len(), d.runs.len()), (2, 2));
    assert_eq!(ok.run.scenario_name, "edited scene");
}
