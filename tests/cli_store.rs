//! The case store through the `recontour` command: the whole workflow, bad input, two processes
//! writing at once, and a process killed in the middle of a large import.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

mod common;

use common::cli::{bin, fails, ok, run};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A small valid PNG (the photo probe reads real image headers).
fn png() -> Vec<u8> {
    use image::ImageEncoder;
    let img = image::RgbImage::from_fn(3, 2, |x, y| image::Rgb([x as u8 * 80, y as u8 * 120, 30]));
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(img.as_raw(), 3, 2, image::ExtendedColorType::Rgb8)
        .expect("encode");
    out
}

#[test]
fn the_case_workflow_from_the_command_line() {
    let d = tempfile::tempdir().expect("tmp");
    let db = d.path().join("cases.sqlite");
    let out = ok(
        &db,
        &[
            "case",
            "new",
            "G-2026-17",
            "--title",
            "Kreuzung B12/Hauptstraße",
            "--accident-date",
            "2026-10-03",
            "--client",
            "HUK-Coburg",
            "--court-ref",
            "3 O 117/26",
        ],
    );
    assert!(out.contains("case G-2026-17 created"), "{out}");
    ok(
        &db,
        &[
            "case",
            "add-vehicle",
            "G-2026-17",
            "--label",
            "A",
            "--library",
            "vw-golf-2012",
            "--plate",
            "CO-XY 42",
            "--overrides",
            r#"{"mass_kg": 1345}"#,
        ],
    );
    ok(&db, &["case", "add-vehicle", "G-2026-17", "--label", "B", "--library", "toyota-corolla-2014"]);
    let photo = d.path().join("site 1 'north'.png");
    std::fs::write(&photo, png()).expect("photo");
    let out = ok(
        &db,
        &[
            "photo",
            "add",
            "G-2026-17",
            photo.to_str().expect("utf8"),
            "--caption",
            "rest positions",
            "--vehicle",
            "A",
            "--tag",
            "site",
        ],
    );
    assert!(out.contains("image/png 3×2 px imported"), "{out}");
    let out = ok(&db, &["photo", "add", "G-2026-17", photo.to_str().expect("utf8")]);
    assert!(out.contains("already in case"), "{out}");
    let scenario = root().join("examples/scenarios/library-side-impact.json");
    let out = ok(&db, &["run", "G-2026-17", scenario.to_str().expect("utf8")]);
    assert!(out.contains("recorded in case G-2026-17") && out.contains("version 1, saved now"), "{out}");
    // The stored scenario runs again by name, without a new version.
    let name = "illustrative intersection side impact: a VW Golf at 50 km/h into the right side of a Toyota Corolla crossing at 30 km/h (library vehicles)";
    let out = ok(&db, &["run", "G-2026-17", &format!("{name}@1")]);
    assert!(out.contains("version 1,") && !out.contains("saved now"), "{out}");
    let list = ok(&db, &["case", "list", "--search", "hauptstr"]);
    assert!(list.contains("G-2026-17") && list.contains("1 case(s)"), "{list}");
    let show: serde_json::Value =
        serde_json::from_str(&ok(&db, &["case", "show", "G-2026-17", "--json"])).expect("json");
    assert_eq!(show["vehicles"].as_array().expect("vehicles").len(), 2);
    assert_eq!(show["runs"].as_array().expect("runs").len(), 2);
    assert_eq!(show["photos"][0]["caption"], "rest positions");
    assert_eq!(show["audit"].as_array().expect("audit").len(), 7, "create, 2 vehicles, photo, scenario, 2 runs");
    assert!(show["audit"].as_array().expect("a").iter().all(|e| e["actor"] == "test expert"));
    assert!(ok(&db, &["audit", "verify"]).contains("audit log intact"));

    // Export, import elsewhere, import again.
    let archive = d.path().join("G-2026-17.rcase");
    ok(&db, &["case", "export", "G-2026-17", "--out", archive.to_str().expect("utf8")]);
    let other = d.path().join("other.sqlite");
    assert!(ok(&other, &["case", "import", archive.to_str().expect("utf8")]).contains("imported"));
    assert!(ok(&other, &["case", "import", archive.to_str().expect("utf8")]).contains("nothing imported"));
    assert!(ok(&other, &["case", "show", "G-2026-17"]).contains("CO-XY 42"));

    // Bad input: exit code 2, a message that names what is wrong, nothing recorded.
    assert!(fails(&db, &["case", "new", "G-2026-17", "--title", "again"], 2).contains("already exists"));
    assert!(fails(&db, &["case", "show", "NOPE"], 2).contains("no case numbered 'NOPE'"));
    assert!(
        fails(&db, &["case", "new", "X", "--title", "t", "--accident-date", "03.10.2026"], 2).contains("not a date")
    );
    let notes = d.path().join("notes.png");
    std::fs::write(&notes, "not an image").expect("write");
    assert!(
        fails(&db, &["photo", "add", "G-2026-17", notes.to_str().expect("utf8")], 2).contains("notes.png: not a photo")
    );
    let bad = d.path().join("bad.json");
    std::fs::write(&bad, r#"{"format": "recontour-scenario/1", "name": "x"}"#).expect("write");
    let e = fails(&db, &["run", "G-2026-17", bad.to_str().expect("utf8")], 2);
    assert!(e.contains("bad.json") && e.contains("environment"), "{e}");
    assert!(
        fails(&db, &["case", "add-vehicle", "G-2026-17", "--label", "C", "--library", "vw-golf-2021"], 2)
            .contains("did you mean")
    );
    let show: serde_json::Value =
        serde_json::from_str(&ok(&db, &["case", "show", "G-2026-17", "--json"])).expect("json");
    assert_eq!(show["runs"].as_array().expect("runs").len(), 2, "nothing recorded by the failures");
    assert_eq!(show["audit"].as_array().expect("audit").len(), 7);
    // Archived, the case takes no change until it is reopened.
    ok(&db, &["case", "edit", "G-2026-17", "--status", "archived"]);
    let photo = d.path().join("late.png");
    let mut late = Vec::new();
    image::DynamicImage::new_rgb8(4, 4)
        .write_to(&mut std::io::Cursor::new(&mut late), image::ImageFormat::Png)
        .expect("png");
    std::fs::write(&photo, late).expect("write");
    let e = fails(&db, &["photo", "add", "G-2026-17", photo.to_str().expect("utf8")], 2);
    assert!(e.contains("case 'G-2026-17' is archived") && e.contains("--status open"), "{e}");
    assert!(fails(&db, &["case", "edit", "G-2026-17", "--title", "t"], 2).contains("is archived"));
    ok(&db, &["case", "edit", "G-2026-17", "--status", "open"]);
    ok(&db, &["photo", "add", "G-2026-17", photo.to_str().expect("utf8")]);
    let garbage = d.path().join("garbage.rcase");
    std::fs::write(&garbage, "PK\u{3}\u{4} and then nothing").expect("write");
    assert!(fails(&other, &["case", "import", garbage.to_str().expect("utf8")], 2).contains("nothing was imported"));
    let notdb = d.path().join("notdb.sqlite");
    std::fs::write(&notdb, "hello").expect("write");
    assert!(fails(&notdb, &["case", "list"], 2).contains("not an SQLite database"));
}

#[test]
fn two_processes_writing_at_once_both_succeed() {
    let d = tempfile::tempdir().expect("tmp");
    let db = d.path().join("cases.sqlite");
    ok(&db, &["case", "list"]); // create the store first, so both writers race on writes only
    let writers: Vec<std::thread::JoinHandle<Vec<bool>>> = (0..2)
        .map(|w| {
            let db = db.clone();
            std::thread::spawn(move || {
                (0..15)
                    .map(|i| {
                        let n = format!("W{w}-{i}");
                        let o = run(&db, &["case", "new", &n, "--title", "concurrent", "--notes", &"x".repeat(2000)]);
                        if !o.status.success() {
                            eprintln!("{n}: {}", String::from_utf8_lossy(&o.stderr));
                        }
                        o.status.success()
                    })
                    .collect()
            })
        })
        .collect();
    let results: Vec<bool> = writers.into_iter().flat_map(|h| h.join().expect("writer")).collect();
    assert!(results.iter().all(|ok| *ok), "every write succeeded (no SQLITE_BUSY reached the user)");
    let list: serde_json::Value = serde_json::from_str(&ok(&db, &["case", "list", "--json"])).expect("json");
    assert_eq!(list.as_array().expect("list").len(), 30);
    assert!(ok(&db, &["audit", "verify"]).contains("intact"));
}

/// A case with many large, incompressible photos, exported to an archive.
fn big_archive(dir: &Path) -> PathBuf {
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().expect("runtime");
    rt.block_on(async {
        let (s, _) = recontour_store::Store::open(&dir.join("source.sqlite"), "t").await.expect("open");
        s.create_case("BIG-1", &recontour_store::CaseFields { title: "a large case".into(), ..Default::default() })
            .await
            .expect("case");
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        for i in 0..60 {
            let bytes: Vec<u8> = (0..1_500_000)
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    x as u8
                })
                .collect();
            let meta = recontour_store::PhotoMeta {
                mime: "image/jpeg".into(),
                width_px: 4000,
                height_px: 3000,
                orientation: 1,
                exif_time: None,
                camera: None,
            };
            s.import_photo(
                "BIG-1",
                &recontour_store::NewPhoto {
                    bytes: &bytes,
                    meta,
                    original_name: format!("IMG_{i:04}.JPG"),
                    caption: String::new(),
                    vehicle_label: None,
                    tags: vec![],
                },
            )
            .await
            .expect("photo");
        }
        let p = dir.join("big.rcase");
        s.export_case("BIG-1", &p).await.expect("export");
        s.close().await;
        p
    })
}

#[test]
fn a_process_killed_during_a_large_import_leaves_all_or_nothing() {
    let d = tempfile::tempdir().expect("tmp");
    let archive = big_archive(d.path());
    let mut killed_midway = 0;
    for attempt in 0..4 {
        let db = d.path().join(format!("target-{attempt}.sqlite"));
        ok(&db, &["case", "list"]);
        let wal = PathBuf::from(format!("{}-wal", db.display()));
        let base_wal = std::fs::metadata(&wal).map(|m| m.len()).unwrap_or(0);
        let mut child = bin(&db).args(["case", "import", archive.to_str().expect("utf8")]).spawn().expect("spawn");
        // Wait until the import has written a good part of its transaction, then kill it hard.
        let target = base_wal + 8_000_000 * (attempt + 1) as u64;
        let start = Instant::now();
        loop {
            let grown = std::fs::metadata(&wal).map(|m| m.len()).unwrap_or(0);
            if grown >= target || start.elapsed() > Duration::from_secs(60) {
                break;
            }
            if child.try_wait().expect("poll").is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        let finished = child.try_wait().expect("poll").is_some();
        child.kill().ok(); // SIGKILL
        child.wait().expect("reaped");
        // The store opens, passes the integrity check, and holds the whole case or none of it.
        let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().expect("runtime");
        let photos = rt.block_on(async {
            let (s, _) = recontour_store::Store::open(&db, "t").await.expect("opens after the kill");
            assert_eq!(s.integrity_check().await.expect("check"), "ok");
            let n = match s.case_detail("BIG-1").await {
                Ok(c) => c.photos.len(),
                Err(recontour_store::StoreError::NoCase(_)) => 0,
                Err(e) => panic!("{e}"),
            };
            assert!(s.verify_audit().await.expect("verify").problem.is_none());
            s.close().await;
            n
        });
        assert!(photos == 0 || photos == 60, "attempt {attempt}: {photos} of 60 photos: a half-written case");
        if photos == 0 && !finished {
            killed_midway += 1;
        }
        // Importing again completes the case.
        assert!(ok(&db, &["case", "import", archive.to_str().expect("utf8")]).contains("BIG-1"));
    }
    assert!(killed_midway > 0, "at least one import was killed in the middle of its transaction");
}
