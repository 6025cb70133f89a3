//! The report of a real case on a real SQLite file, checked with the tools a reader's side would
//! use (qpdf, poppler's pdffonts, pdftotext, pdfinfo, pdfdetach, pdftoppm), and `verify`.

use std::path::Path;
use std::process::Command;

use recontour_app::{add_photo, demo, photos, reports};
use recontour_photo::synthetic;
use recontour_report::Paper;
use recontour_store::{CaseFields, Store};

const TITLE: &str = "Škoda Octavia vs Müller's Golf, Łódź – Øresund";

/// The demo case with names from four alphabets, a photo of the A4 with its overlay saved (and
/// the crush typed in), and `extra` more photos.
async fn case(dir: &Path, extra: usize) -> Store {
    let store = demo_store(dir, "Dr. Jörg Müller").await;
    let mut f: CaseFields = store.case(demo::DEMO_CASE).await.expect("case").fields;
    f.title = TITLE.into();
    f.expert = Some("Dr. Jörg Müller".into());
    f.court_ref = Some("Sąd Okręgowy w Łodzi, I C 123/26".into());
    f.client = Some("Øresund Forsikring A/S".into());
    store.update_case(demo::DEMO_CASE, &f).await.expect("edit");
    let d = store.case_detail(demo::DEMO_CASE).await.expect("case");
    let run = &d.runs[0];
    let view = recontour_app::run_view(&store, &run.uuid).await.expect("run");
    let a4 = view.result.vehicles.iter().find(|v| v.id == "a4").expect("a4");
    let cam = synthetic::camera();
    let png = recontour_photo::png::encode(&synthetic::wreck_photo(&a4.contour_final_m, &cam, 1200, 800), &[]);
    let p = add_photo(&store, demo::DEMO_CASE, &png, "a4-rear.png", "A4 rear", Some("a4"), &[]).await.expect("photo");
    let spec = serde_json::json!({
        "format": "recontour-photo-points/1", "plane": "vehicle",
        "points": synthetic::marker_points(&cam), "crush": { "crush_m": a4.crush_profile_m },
    })
    .to_string();
    photos::case_overlay(&store, demo::DEMO_CASE, &p.photo.uuid, &run.uuid, "a4", &spec, true).await.expect("overlay");
    for k in 0..extra {
        // Different bytes for each: the wreck moved a little.
        let c: Vec<[f64; 2]> = a4.contour_final_m.iter().map(|q| [q[0] + 0.05 * k as f64, q[1]]).collect();
        let png = recontour_photo::png::encode(&synthetic::wreck_photo(&c, &cam, 2400, 1600), &[]);
        add_photo(&store, demo::DEMO_CASE, &png, &format!("scene-{k}.png"), "scene", None, &[]).await.expect("photo");
    }
    store
}

/// A new store in `dir` with the demo case seeded, opened as `user`.
async fn demo_store(dir: &Path, user: &str) -> Store {
    let (store, _) = Store::open(&dir.join("cases.sqlite"), user).await.expect("open");
    demo::seed_demo_case(&store).await.expect("seed");
    store
}

fn tool(dir: &Path, args: &[&str]) -> String {
    let o = Command::new(args[0])
        .args(&args[1..])
        .current_dir(dir)
        .output()
        .unwrap_or_else(|e| panic!("{}: {e} (scripts/setup-system.sh installs it)", args[0]));
    assert!(
        o.status.success(),
        "{args:?}: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The share of pixels darker than near-white on a greyscale PGM that pdftoppm wrote.
fn ink(pgm: &[u8]) -> f64 {
    // "P5\n<w> <h>\n255\n" then the pixels.
    let mut fields = 0;
    let mut i = 0;
    while fields < 4 {
        while pgm[i].is_ascii_whitespace() {
            i += 1;
        }
        while !pgm[i].is_ascii_whitespace() {
            i += 1;
        }
        fields += 1;
    }
    let px = &pgm[i + 1..];
    px.iter().filter(|v| **v < 200).count() as f64 / px.len() as f64
}

#[tokio::test]
async fn a_report_stands_up_to_the_readers_tools() {
    let dir = tempfile::tempdir().expect("tmp");
    let store = case(dir.path(), 1).await;
    let r = reports::build_report(&store, demo::DEMO_CASE, None, Paper::A4, Some("öbuv Sachverständiger".into()), true)
        .await
        .expect("report");
    let pdf = dir.path().join("report.pdf");
    std::fs::write(&pdf, &r.pdf).expect("write");
    let p = pdf.to_str().expect("utf8");

    assert!(tool(dir.path(), &["qpdf", "--check", p]).contains("No syntax or stream encoding errors"));
    let fonts = tool(dir.path(), &["pdffonts", p]);
    let rows: Vec<&str> = fonts.lines().skip(2).collect();
    assert!(!rows.is_empty(), "{fonts}");
    for row in rows {
        let cols: Vec<&str> = row.split_whitespace().collect();
        // name, type (two words), encoding, emb, sub, uni, object, generation
        assert_eq!(cols[cols.len() - 5], "yes", "not embedded: {row}");
    }
    let info = tool(dir.path(), &["pdfinfo", p]);
    assert!(info.contains("(A4)") && info.contains(TITLE) && info.contains("Dr. Jörg Müller"), "{info}");
    assert!(tool(dir.path(), &["pdfdetach", "-list", p]).contains("3 embedded files"));

    let text = tool(dir.path(), &["pdftotext", "-layout", p, "-"]);
    let d = store.case_detail(demo::DEMO_CASE).await.expect("case");
    let run = &d.runs[0];
    let view = recontour_app::run_view(&store, &run.uuid).await.expect("run");
    // Each delta-V as printed: in the summary, and in the results table's row.
    let row = text.lines().find(|l| l.trim_start().starts_with("Delta-V (km/h)")).expect("the delta-V row");
    for v in &view.result.vehicles {
        let printed = format!("{:.1}", v.delta_v_kmh);
        assert!(text.contains(&format!("delta-V {printed} km/h")), "{} delta-V not in the summary", v.id);
        assert!(row.split_whitespace().any(|w| w == printed), "{} delta-V {printed} not in '{row}'", v.id);
    }
    for needle in [
        demo::DEMO_CASE,
        TITLE,
        "Sąd Okręgowy w Łodzi",
        "Øresund Forsikring",
        &run.result_sha256,
        &view.result.scenario_sha256,
        &r.report_id,
        "Page 1 of",
        "Contents",
        "Audit trail of the case",
        "C3",
    ] {
        assert!(text.contains(needle), "'{needle}' is not in the text");
    }
    // Read across line breaks: the summary says the speeds are inputs that no study has tested,
    // the inputs name the braking assumed (the Fiorino's wheels lock at the impact, the Audi's
    // brakes are applied), and the audit trail names the run by its model.
    let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
    for needle in [
        "are inputs of the scenario, not findings of this run; no Monte Carlo study or backward fit",
        "locked from first contact",
        "brake 1.00",
        "RODM run",
        "a run warns beyond 5 %",
        // The plans name their coordinates: the vehicle's own in the deformed contours.
        "(vehicle frame: x forward, y left, metres)",
        "(scene frame, metres)",
        // The method's source and what was and was not checked for this run.
        "the reduced-order dynamic model of the paper \"Vehicle accident reconstruction by a reduced order impact model\"",
        "for this run the time step was not checked by a second run",
        "is the default of its vehicle class",
        "Place and date: ",
        // The sources name the values as a reader does, not by their file keys.
        "cg to front axle (m)",
        "Expert: Dr. Jörg Müller, öbuv Sachverständiger.",
    ] {
        assert!(flat.contains(needle), "'{needle}' is not in the text:\n{flat}");
    }
    // The cover's draft notice names what the case's facts lack, and only that.
    let f = &d.case.fields;
    assert!(f.expert.is_some());
    for (what, gone) in
        [("the accident date", f.accident_date.is_none()), ("the accident place", f.accident_place.is_none())]
    {
        let draft = flat.split("DRAFT:").nth(1).and_then(|t| t.split('.').next()).unwrap_or("");
        assert_eq!(draft.contains(what), gone, "{what}: '{draft}'");
        assert!(!draft.contains("the expert"), "'{draft}'");
    }
    let pages: usize = info
        .lines()
        .find(|l| l.starts_with("Pages:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|n| n.parse().ok())
        .expect("pages");
    for k in 1..=pages {
        assert!(text.contains(&format!("Page {k} of {pages}")), "page {k} has no 'Page {k} of {pages}'");
    }
    assert_eq!(
        text.matches(&format!("Case {} · Report", demo::DEMO_CASE)).count(),
        pages,
        "the case number on every page"
    );

    tool(dir.path(), &["pdftoppm", "-r", "30", "-gray", p, "page"]);
    let mut seen = 0;
    for e in std::fs::read_dir(dir.path()).expect("dir") {
        let e = e.expect("entry");
        if e.file_name().to_string_lossy().starts_with("page") {
            let share = ink(&std::fs::read(e.path()).expect("pgm"));
            assert!(share > 0.003, "{:?} is blank ({share})", e.file_name());
            seen += 1;
        }
    }
    assert_eq!(seen, pages);

    // Pictures go in losslessly: the 1200 × 800 photo (under the print size, so not downsampled)
    // comes out of the PDF with the case's pixels, its alpha as the soft mask.
    let photo = d.photos.iter().find(|p| p.original_name == "a4-rear.png").expect("the photo");
    let stored = image::load_from_memory(&store.blob(&photo.sha256).await.expect("blob")).expect("png").to_rgba8();
    let list = tool(dir.path(), &["pdfimages", "-list", p]);
    let rows: Vec<Vec<&str>> = list.lines().skip(2).map(|l| l.split_whitespace().collect()).collect();
    let at = rows.iter().position(|c| c[2] == "image" && c[3] == "1200" && c[4] == "800").expect(&list);
    assert_eq!(rows[at][8], "image", "not deflated as it was: {list}");
    tool(dir.path(), &["pdfimages", "-png", p, "img"]);
    let extracted = |k: usize| image::open(dir.path().join(format!("img-{k:03}.png"))).expect("extracted");
    let rgb = extracted(at).to_rgb8();
    assert_eq!(rgb.dimensions(), stored.dimensions());
    assert!(
        rgb.pixels().zip(stored.pixels()).all(|(a, b)| a.0 == [b.0[0], b.0[1], b.0[2]]),
        "the photo's pixels changed"
    );
    if stored.pixels().any(|q| q.0[3] != 255) {
        assert_eq!(rows[at + 1][2], "smask", "{list}");
        let alpha = extracted(at + 1).to_luma8();
        assert!(alpha.pixels().zip(stored.pixels()).all(|(a, b)| a.0[0] == b.0[3]), "the photo's alpha changed");
    }

    // Recorded in the case, byte for byte.
    let rep = r.report.expect("recorded");
    assert_eq!(rep.pdf_sha256, recontour_store::sha256_hex(&r.pdf));
    assert_eq!(store.blob(&rep.pdf_sha256).await.expect("stored"), r.pdf);
    assert_eq!(d.reports.len(), 1);
}

/// A recorded report is saved whole under a new name and never over a file: a second save to the
/// same name is refused, and the temporary part file is gone either way.
#[tokio::test]
async fn a_saved_report_is_the_stored_one_and_never_replaces_a_file() {
    let dir = tempfile::tempdir().expect("tmp");
    let store = demo_store(dir.path(), "saver").await;
    let r = reports::build_report(&store, demo::DEMO_CASE, None, Paper::A4, None, true).await.expect("report");
    let rec = r.report.expect("recorded");
    let out = dir.path().join("Gutachten.pdf");
    reports::save_stored(&store, demo::DEMO_CASE, &rec.uuid, &out).await.expect("saved");
    assert_eq!(std::fs::read(&out).expect("read"), r.pdf, "the stored bytes");
    std::fs::write(&out, b"the expert's own edit").expect("overwrite by hand");
    let e = reports::save_stored(&store, demo::DEMO_CASE, &rec.uuid, &out).await.expect_err("refused").to_string();
    assert!(e.contains("exists already"), "{e}");
    assert_eq!(std::fs::read(&out).expect("read"), b"the expert's own edit", "left alone");
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .expect("dir")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".part"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[tokio::test]
async fn letter_paper_is_letter() {
    let dir = tempfile::tempdir().expect("tmp");
    let store = case(dir.path(), 0).await;
    let r = reports::build_report(&store, demo::DEMO_CASE, None, Paper::Letter, None, false).await.expect("report");
    assert!(r.report.is_none(), "not recorded when asked not to");
    let pdf = dir.path().join("letter.pdf");
    std::fs::write(&pdf, &r.pdf).expect("write");
    let info = tool(dir.path(), &["pdfinfo", pdf.to_str().expect("utf8")]);
    assert!(
        info.lines().any(|l| l.starts_with("Page size:") && l.contains("612 x 792") && l.ends_with("(letter)")),
        "{info}"
    );
}

/// Replaces the bytes of one attachment, as someone editing the file would.
fn alter(pdf: &[u8], name: &str, f: impl Fn(&str) -> String) -> Vec<u8> {
    let mut doc = lopdf::Document::load_mem(pdf).expect("pdf");
    let ids: Vec<lopdf::ObjectId> = doc.objects.keys().copied().collect();
    for id in ids {
        let fs =
            doc.get_dictionary(id).ok().filter(|d| d.get(b"Type").and_then(|t| t.as_name()).ok() == Some(b"Filespec"));
        let Some(fs) = fs else { continue };
        if fs.get(b"F").and_then(|f| f.as_str()).ok() != Some(name.as_bytes()) {
            continue;
        }
        let ef =
            fs.get(b"EF").and_then(|e| e.as_dict()).expect("EF").get(b"F").and_then(|r| r.as_reference()).expect("ref");
        let stream = doc.get_object_mut(ef).and_then(|o| o.as_stream_mut()).expect("stream");
        let old = String::from_utf8(stream.get_plain_content().expect("content")).expect("utf8");
        stream.set_plain_content(f(&old).into_bytes());
    }
    let mut out = Vec::new();
    doc.save_to(&mut out).expect("save");
    out
}

#[tokio::test]
async fn verify_passes_on_a_fresh_report_and_names_what_was_altered() {
    let dir = tempfile::tempdir().expect("tmp");
    let store = case(dir.path(), 0).await;
    let r = reports::build_report(&store, demo::DEMO_CASE, None, Paper::A4, None, false).await.expect("report");
    let v = recontour_report::verify::verify(&r.pdf).expect("readable");
    assert!(v.ok(), "{:?}", v.checks);

    // The result altered: the second delta-V in the file lowered (edited as text, as a forger
    // would, so that every other number keeps its exact digits).
    let dv = |t: &str| {
        let key = "\"delta_v_kmh\":";
        let at = t.match_indices(key).nth(1).expect("two vehicles").0 + key.len();
        let end = at + t[at..].find(',').expect("more keys");
        format!("{}9.0{}", &t[..at], &t[end..])
    };
    let bad = alter(&r.pdf, "result.json", dv);
    let v = recontour_report::verify::verify(&bad).expect("readable");
    assert!(!v.ok());
    let failed: Vec<_> = v.checks.iter().filter(|c| !c.ok).collect();
    assert!(failed.iter().any(|c| c.name.starts_with("result.json matches")), "{failed:?}");
    assert!(
        failed.iter().any(|c| c.name.starts_with("re-running") && c.detail.contains("delta_v_kmh: attached 9.0")),
        "{failed:?}"
    );

    // The scenario altered and the manifest's hash forged to match: the printed hash and the
    // re-run still disagree.
    let faster = |t: &str| t.replacen("\"speed_kmh\":25.0", "\"speed_kmh\":30.0", 1);
    let forged = alter(&r.pdf, "scenario.json", faster);
    let new_sha = recontour_store::sha256_hex(
        recontour_report::verify::attachments(&forged)
            .expect("files")
            .iter()
            .find(|(n, _)| n == "scenario.json")
            .expect("s")
            .1
            .as_slice(),
    );
    let forged = alter(&forged, "manifest.json", |t| {
        let mut j: serde_json::Value = serde_json::from_str(t).expect("json");
        j["scenario_file_sha256"] = serde_json::json!(new_sha);
        serde_json::to_string(&j).expect("json")
    });
    let v = recontour_report::verify::verify(&forged).expect("readable");
    let failed: Vec<&str> = v.checks.iter().filter(|c| !c.ok).map(|c| c.name.as_str()).collect();
    assert!(failed.contains(&"the scenario.json SHA-256 is printed in the report"), "{failed:?}");
    assert!(failed.iter().any(|n| n.starts_with("re-running")), "{failed:?}");
    assert!(!failed.contains(&"scenario.json matches the manifest"), "{failed:?}");

    // Not a report at all.
    assert!(recontour_report::verify::verify(b"%PDF-1.4 nothing").is_err());
}

/// Studies of the reported scenario version are printed: the Monte Carlo percentiles, the fit,
/// and their figures; a study of the run shows its delta-V p50 as the report prints it.
#[tokio::test]
async fn a_report_prints_the_studies_of_its_scenario() {
    use recontour_app::ScenarioSource;
    use recontour_app::studies;
    use recontour_uncertainty::Unmonitored;
    let dir = tempfile::tempdir().expect("tmp");
    let store = demo_store(dir.path(), "expert").await;
    let d = store.case_detail(demo::DEMO_CASE).await.expect("case");
    let run = d.runs[0].clone();
    let view = recontour_app::run_view(&store, &run.uuid).await.expect("run");
    let source = || ScenarioSource::Stored { name: &run.scenario_name, version: Some(run.scenario_version) };
    let spec = recontour_uncertainty::montecarlo::parse_spec(
        r#"{"format":"recontour-montecarlo/1","parameters":[
            {"path":"/vehicles/0/velocity/speed_kmh","label":"speed of the Fiorino","distribution":{"kind":"uniform","min":23,"max":27}}]}"#,
    )
    .expect("spec");
    let mc = studies::montecarlo(&store, demo::DEMO_CASE, source(), &spec, 12, 3, &Unmonitored).await.expect("mc");
    let v0 = &view.scenario.vehicles[0].id;
    let fit_spec = recontour_uncertainty::fit::parse_spec(
        &serde_json::json!({
            "format": "recontour-fit/1",
            "unknowns": [{ "path": "/vehicles/0/velocity/speed_kmh", "label": "speed of the Fiorino", "min": 10, "max": 40, "start": 20 }],
            "measurements": [{ "kind": "delta_v", "vehicle": v0, "delta_v_kmh": view.result.vehicles[0].delta_v_kmh, "sd_kmh": 1 }],
            "sensitivity": [{ "path": "/environment/road_friction", "label": "road friction" }],
            "max_evaluations": 60
        })
        .to_string(),
    )
    .expect("fit spec");
    let fit = studies::fit(&store, demo::DEMO_CASE, source(), &fit_spec, &Unmonitored).await.expect("fit");
    // Both are recorded as runs of that scenario version and read back as they were returned.
    let back = studies::studies_of(&store, demo::DEMO_CASE, &run.scenario_uuid).await.expect("studies");
    assert_eq!(back.len(), 2);
    match &back[0] {
        studies::StudyView::Montecarlo { result, input, .. } => {
            assert_eq!(**result, mc.result);
            assert_eq!((input.samples, input.seed), (12, 3));
        }
        other => panic!("first is not the Monte Carlo study: {other:?}"),
    }

    let r =
        reports::build_report(&store, demo::DEMO_CASE, Some(&run.uuid), Paper::A4, None, false).await.expect("report");
    let pdf = dir.path().join("report.pdf");
    std::fs::write(&pdf, &r.pdf).expect("write");
    let p = pdf.to_str().expect("utf8");
    assert!(tool(dir.path(), &["qpdf", "--check", p]).contains("No syntax or stream encoding errors"));
    let text = tool(dir.path(), &["pdftotext", "-layout", p, "-"]);
    let dv = mc.result.vehicles[0].delta_v_kmh.as_ref().expect("stats");
    let p50 = dv.p50;
    // The percentiles' 95 % intervals as printed: 12 runs bound the median between their 3rd
    // and 10th values, and leave the 5th percentile open below.
    let ci = dv.ci95.as_ref().expect("intervals");
    let mut sorted: Vec<f64> = mc.result.samples.iter().map(|s| s.vehicles[0].delta_v_kmh).collect();
    sorted.sort_by(f64::total_cmp);
    assert_eq!((ci.p50, ci.p5[0]), ([Some(sorted[2]), Some(sorted[9])], None));
    let median_ci = recontour_uncertainty::stats::interval_text(&ci.p50, 1.0, 1);
    let fitted = fit.result.unknowns[0].value;
    assert!((fitted - view.scenario.vehicles[0].velocity.speed_kmh).abs() < 1.0, "fitted {fitted}");
    for needle in [
        "Uncertainty and backward reconstruction".to_string(),
        "Monte Carlo study, 12 samples".into(),
        "speed of the Fiorino".into(),
        "uniform [23, 27]".into(),
        format!("{p50:.1}"),
        "CI of p95".into(),
        median_ci,
        format!("≤ {:.1}", ci.p5[1].expect("bounded above")),
        "assume no distribution".into(),
        "Distribution of delta-V over the runs".into(),
        "Rest positions of the vehicles' centres of gravity in 12 runs".into(),
        "Backward reconstruction (fit)".into(),
        format!("{fitted:.2}"),
        format!("delta-V {v0} (km/h)"),
        "road friction (from 0.8".into(),
        "speed of the Fiorino (km/h)".into(),
    ] {
        assert!(text.contains(&needle), "'{needle}' is not in the report:\n{text}");
    }
    // The summary gives what the studies found (read across line breaks), and the audit trail
    // tells the two studies apart.
    let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
    let se = fit.result.unknowns[0].standard_error.expect("identifiable");
    for needle in [
        format!("{v0} {:.1} to {:.1} km/h", dv.p5, dv.p95),
        format!("gives speed of the Fiorino {fitted:.1} ± {se:.1} km/h"),
        "Monte Carlo study".into(),
        "backward fit".into(),
    ] {
        assert!(flat.contains(&needle), "'{needle}' is not in the report:\n{flat}");
    }
    assert!(!text.contains("No uncertainty analysis"), "the no-studies paragraph must give way to the studies");
}

#[tokio::test]
async fn a_run_checked_at_half_the_time_step_reports_the_check() {
    let dir = tempfile::tempdir().expect("tmp");
    let store = demo_store(dir.path(), "Dr. Jörg Müller").await;
    let d = store.case_detail(demo::DEMO_CASE).await.expect("case");
    let first = &d.runs[0];
    let (_, text) = store
        .scenario_json(demo::DEMO_CASE, &first.scenario_name, Some(first.scenario_version))
        .await
        .expect("scenario");
    let mut s: serde_json::Value = serde_json::from_str(&text).expect("json");
    s["solver"]["step_check"] = true.into();
    let checked = s.to_string();
    let out = recontour_app::run_scenario_quiet(
        &store,
        demo::DEMO_CASE,
        recontour_app::ScenarioSource::Text { text: &checked, file: "checked.json" },
    )
    .await
    .expect("run");
    let c = out.result.step_check.as_ref().expect("the run carries its check");
    let r = reports::build_report(&store, demo::DEMO_CASE, Some(&out.run.uuid), Paper::A4, None, false)
        .await
        .expect("report");
    let pdf = dir.path().join("report.pdf");
    std::fs::write(&pdf, &r.pdf).expect("write");
    let p = pdf.to_str().expect("utf8");
    assert!(tool(dir.path(), &["qpdf", "--check", p]).contains("No syntax or stream encoding errors"));
    let text = tool(dir.path(), &["pdftotext", "-layout", p, "-"]);
    assert!(text.contains("Time-step check"), "no section");
    assert!(text.contains(&format!("({} ms instead of {} ms)", c.time_step_ms, out.result.settings.time_step_ms)));
    // Each vehicle's row: its changes of delta-V, vf, Ed, rest position and heading, as rounded.
    // (The last "Time-step check": the first is in the contents.)
    let at = text.rfind("Time-step check").expect("section");
    for v in &c.vehicles {
        let row = text[at..]
            .lines()
            .find(|l| l.split_whitespace().next() == Some(v.id.as_str()))
            .unwrap_or_else(|| panic!("no row for {}:\n{text}", v.id));
        let printed: Vec<f64> =
            row.split_whitespace().skip(1).map(|x| x.parse().unwrap_or_else(|_| panic!("{x} in {row}"))).collect();
        let want = [
            (v.delta_v_change_kmh, 0.005),
            (v.vf_change_kmh, 0.005),
            (v.deformation_energy_change_j / 1000.0, 0.05),
            (v.rest_shift_m.expect("at rest in both"), 0.005),
            (v.rest_heading_change_deg.expect("at rest in both"), 0.05),
        ];
        assert_eq!(printed.len(), want.len(), "{row}");
        for (p, (w, half)) in printed.iter().zip(want) {
            assert!((p - w).abs() <= half + 1e-12, "{row}: {p} against {w}");
        }
    }
}

/// A case's overrides are printed as simulated: the overridden stiffness in the stiffness table,
/// the library values they replace among the sources, and the library's yaw inertia said to be
/// for the library's mass, not the overridden one.
#[tokio::test]
async fn a_report_prints_the_overrides_as_simulated() {
    let dir = tempfile::tempdir().expect("tmp");
    let store = demo_store(dir.path(), "expert").await;
    let mut s: serde_json::Value = serde_json::from_str(demo::DEMO_SCENARIO).expect("json");
    s["name"] = "heavier Fiorino, stiffer front".into();
    s["vehicles"][0]["overrides"] =
        serde_json::json!({ "mass_kg": 1480, "stiffness": { "front": { "b_n_per_m2": 1234000 } } });
    // The Audi's whole law replaced in its three main zones, and a wheel zone of its own.
    let ab = serde_json::json!({ "a_n_per_m": 50000, "b_n_per_m2": 900000 });
    s["vehicles"][1]["overrides"] = serde_json::json!({
        "stiffness": { "front": ab, "rear": ab, "side": ab, "wheel": { "a_n_per_m": 20000, "b_n_per_m2": 300000 } }
    });
    let text = s.to_string();
    let source = recontour_app::ScenarioSource::Text { text: &text, file: "heavier.json" };
    let out = recontour_app::run_scenario(&store, demo::DEMO_CASE, source, &mut recontour_engine::NoObserver)
        .await
        .expect("runs");
    let r = reports::build_report(&store, demo::DEMO_CASE, Some(&out.run.uuid), Paper::A4, None, false)
        .await
        .expect("report");
    let pdf = dir.path().join("report.pdf");
    std::fs::write(&pdf, &r.pdf).expect("write");
    let text = tool(dir.path(), &["pdftotext", "-layout", pdf.to_str().expect("utf8"), "-"]);
    let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
    let front = text
        .lines()
        .find(|l| l.split_whitespace().take(2).eq(["fiorino", "front"]))
        .expect("the Fiorino's front zone row");
    assert!(front.split_whitespace().any(|w| w == "1234.0"), "not the overridden B: {front}");
    let row = |zone: &str| text.lines().find(|l| l.split_whitespace().take(2).eq(["a4", zone])).map(str::to_string);
    let wheel = row("wheel").expect("the Audi's own wheel zone is listed");
    assert!(wheel.split_whitespace().any(|w| w == "300.0") && wheel.contains("case override of:"), "{wheel}");
    // The Fiorino keeps the table's A (only its front B was changed): still on a class default;
    // the Audi's three main zones have laws of the case's, so it is not named.
    assert!(flat.contains("The stiffness of fiorino is the default of its vehicle class"), "{flat}");
    // The demo case names no expert: the cover says the report is a draft.
    assert!(store.case(demo::DEMO_CASE).await.expect("case").fields.expert.is_none());
    for needle in [
        "mass 1480 kg (library 1255 kg)",
        "stiffness of the front zone(s) (section 3.1)",
        "case override of: class default",
        "2050 (library,",
        "the library's, given for its 1255 kg and not scaled to the case's 1480 kg",
        "DRAFT: the case does not name the expert",
    ] {
        assert!(flat.contains(needle), "'{needle}' is not in the report:\n{flat}");
    }
}
