//! `recontour overlay` on a synthetic wreck photo of a real run: the contours land on the drawn
//! vehicle, the PNGs and record are written, and bad input exits with code 2 naming the file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use recontour_engine::SimResult;
use recontour_photo::synthetic;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_recontour"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The paper's rear-end case, simulated; the A4's final contour photographed by the synthetic
/// camera; the expert's points file with the markers and the measured crush typed in.
fn setup(dir: &Path) -> (PathBuf, PathBuf, PathBuf, SimResult) {
    let result = dir.join("result.json");
    let o = bin()
        .arg("simulate")
        .arg(root().join("examples/scenarios/paper-rear-end-fiorino-a4.json"))
        .args(["--out", result.to_str().expect("utf8")])
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: SimResult = serde_json::from_str(&std::fs::read_to_string(&result).expect("result")).expect("json");
    let a4 = r.vehicles.iter().find(|v| v.id == "a4").expect("a4");
    let cam = synthetic::camera();
    let photo = dir.join("wreck.png");
    synthetic::wreck_photo(&a4.contour_final_m, &cam, 1200, 800).save(&photo).expect("png");
    let mut pts = synthetic::marker_points(&cam);
    for p in &mut pts {
        p.px = [p.px[0].round(), p.px[1].round()];
    }
    let spec = serde_json::json!({
        "format": "recontour-photo-points/1",
        "plane": "vehicle",
        "points": pts,
        "view": { "px_per_m": 80 },
        "opacity": 1.0,
        "crush": { "crush_m": a4.crush_profile_m },
    });
    let points = dir.join("points.json");
    std::fs::write(&points, serde_json::to_string_pretty(&spec).expect("json")).expect("write");
    (photo, points, result, r)
}

fn overlay(photo: &Path, points: &Path, result: &Path, vehicle: &str, dir: &Path) -> Output {
    bin()
        .arg("overlay")
        .arg(photo)
        .arg("--points")
        .arg(points)
        .arg("--result")
        .arg(result)
        .args(["--vehicle", vehicle])
        .arg("--out")
        .arg(dir.join("top.png"))
        .arg("--photo-out")
        .arg(dir.join("on-photo.png"))
        .arg("--record")
        .arg(dir.join("record.json"))
        .output()
        .expect("runs")
}

#[test]
fn the_final_contour_lands_on_the_photographed_wreck() {
    let dir = tempfile::tempdir().expect("tmp");
    let (photo, points, result, r) = setup(dir.path());
    let o = overlay(&photo, &points, &result, "a4", dir.path());
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.contains("homography from 5 points") && out.contains("marker M3") && out.contains("crush, rear face"),
        "{out}"
    );
    let rec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("record.json")).expect("record")).expect("json");
    assert!(rec["fit"]["max_error_px"].as_f64().expect("number") < 0.5, "{rec}");
    // The measured crush typed in equals the run's own: zero difference at every station.
    assert!(rec["crush"]["rms_m"].as_f64().expect("number") < 1e-12);

    // On the photo view, along the final contour, the drawn red line covers the edge of the
    // painted body: sample the projected contour nodes.
    let cam = synthetic::camera();
    let a4 = r.vehicles.iter().find(|v| v.id == "a4").expect("a4");
    let on_photo = image::open(dir.path().join("on-photo.png")).expect("png").to_rgba8();
    let red = a4
        .contour_final_m
        .iter()
        .filter(|p| {
            let q = cam.to_photo(**p).expect("in view");
            let c = on_photo.get_pixel(q[0].round() as u32, q[1].round() as u32);
            c[0] > 200 && c[1] < 40 && c[2] < 40
        })
        .count();
    assert!(red * 10 >= a4.contour_final_m.len() * 9, "{red} of {} nodes red", a4.contour_final_m.len());
    // The top view: the body's paint is where the contour says, true to scale (80 px/m).
    let top = image::open(dir.path().join("top.png")).expect("png").to_rgba8();
    let b = rec["bounds_m"].as_array().expect("bounds");
    let (x_min, y_max) = (b[0][0].as_f64().expect("x"), b[1][1].as_f64().expect("y"));
    let c = top.get_pixel(((0.0 - x_min) * 80.0) as u32, ((y_max - 0.0) * 80.0) as u32);
    assert!(c[2] > 90 && c[0] < 45, "the CG of the wreck shows its paint: {c:?}");
    assert_eq!(
        recontour_photo::png::text(&std::fs::read(dir.path().join("top.png")).expect("read"), "recontour-overlay")
            .map(|t| t.contains("\"vehicle\":\"a4\"")),
        Some(true)
    );
}

#[test]
fn bad_input_exits_with_2_and_names_the_file() {
    let dir = tempfile::tempdir().expect("tmp");
    let (photo, points, result, _) = setup(dir.path());
    let bytes = std::fs::read(&photo).expect("read");
    let cut = dir.path().join("cut.png");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).expect("write");
    let bad_points = dir.path().join("bad-points.json");
    std::fs::write(
        &bad_points,
        r#"{"format": "recontour-photo-points/1", "plane": "vehicle", "points": [{"name": "a"}]}"#,
    )
    .expect("write");
    let cases: [(&Path, &Path, &str, &str); 3] = [
        (&cut, &points, "a4", "cut.png: "),
        (&photo, &bad_points, "a4", "bad-points.json: at points[0]"),
        (&photo, &points, "golf", "no vehicle 'golf'"),
    ];
    for (ph, pt, v, want) in cases {
        let o = overlay(ph, pt, &result, v, dir.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(want), "{want}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!dir.path().join("top.png").exists(), "nothing written on failure");
}
