//! The `recontour` command line: good input gives a result file, bad input exit code 2 and a
//! message naming the file and the JSON path, and never a panic.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_recontour"))
}

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/oblique-offset.json")
}

fn example_json() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(example()).expect("example")).expect("json")
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

fn simulate(path: &Path, extra: &[&str]) -> Output {
    bin().arg("simulate").arg(path).args(extra).output().expect("runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_good_scenario_gives_a_valid_result_file() {
    let dir = tempfile::tempdir().expect("tmp");
    let out = dir.path().join("result.json");
    let o = simulate(&example(), &["--out", out.to_str().expect("utf8"), "--history"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = String::from_utf8_lossy(&o.stdout);
    assert!(summary.contains("dV km/h") && summary.contains("energy:"), "{summary}");
    let r: recontour_engine::SimResult =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("written")).expect("a result");
    assert_eq!(r.format, "recontour-result/1");
    assert_eq!(r.vehicles.len(), 2);
    assert!(r.history.as_ref().is_some_and(|h| !h.t_s.is_empty() && !h.frames.is_empty()));
    assert_eq!(r.scenario_sha256.len(), 64);
    // Every default that applied is echoed.
    assert_eq!(r.settings.time_step_ms, 5.0);
    assert_eq!(r.settings.nodes_per_vehicle, 50);
    // --json prints the same result on standard output.
    let o = simulate(&example(), &["--json"]);
    let printed: recontour_engine::SimResult = serde_json::from_slice(&o.stdout).expect("json on stdout");
    let mut written = r.clone();
    written.history = None;
    assert_eq!(printed, written);
    // The same file with a byte order mark in front, as Windows editors save it: the same run.
    let text = std::fs::read_to_string(example()).expect("example");
    let bom = write(dir.path(), "bom.json", &format!("\u{feff}{text}"));
    let o = simulate(&bom, &["--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let with_bom: recontour_engine::SimResult = serde_json::from_slice(&o.stdout).expect("json on stdout");
    assert_eq!(with_bom, printed);
    // Standard output on a full disk: an error and exit code 1, not a success with nothing written.
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").expect("/dev/full");
    let o = bin().arg("simulate").arg(example()).arg("--json").stdout(full).output().expect("runs");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot write to standard output"), "{}", stderr(&o));
}

#[test]
fn help_documents_the_commands() {
    let o = bin().arg("--help").output().expect("runs");
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("simulate"));
    let o = bin().args(["simulate", "--help"]).output().expect("runs");
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("--out") && text.contains("--history") && text.contains("Exit codes"), "{text}");
}

/// Each kind of bad input: exit code 2, the file named, the JSON path named, nothing written.
#[test]
fn bad_input_exits_2_and_names_the_json_path() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut cases: Vec<(&str, String, &str)> = Vec::new();
    let base = example_json();
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = base.clone();
        f(&mut v);
        serde_json::to_string_pretty(&v).expect("json")
    };
    cases.push(("syntax.json", "{ \"format\": \"recontour-scenario/1\", ".into(), "line"));
    // Cut inside a vehicle: the path up to the cut, not a `?` for the place never reached.
    cases.push((
        "cut.json",
        "{\"format\":\"recontour-scenario/1\",\"vehicles\":[{\"vehicle\":{".into(),
        "at vehicles[0].vehicle: EOF",
    ));
    cases.push((
        "unknown-key.json",
        edit(&|v| v["vehicles"][0]["velocity"]["speed_kph"] = 50.into()),
        "vehicles[0].velocity",
    ));
    cases.push((
        "wrong-type.json",
        edit(&|v| v["vehicles"][1]["velocity"]["speed_kmh"] = "fast".into()),
        "vehicles[1].velocity.speed_kmh",
    ));
    cases.push((
        "negative-mass.json",
        edit(&|v| v["vehicles"][0]["vehicle"]["mass_kg"] = (-5).into()),
        "vehicles[0].vehicle.mass_kg",
    ));
    cases.push(("bad-format.json", edit(&|v| v["format"] = "recontour-scenario/2".into()), "format"));
    cases.push(("missing-key.json", edit(&|v| v["environment"].as_object_mut().expect("obj").clear()), "environment"));
    cases.push(("friction.json", edit(&|v| v["environment"]["road_friction"] = 7.into()), "environment.road_friction"));
    cases.push(("both.json", edit(&|v| v["vehicles"][0]["library"] = "seat-ibiza-1993".into()), "vehicles[0]"));
    cases.push((
        "overlap.json",
        edit(&|v| {
            v["vehicles"][1]["position"]["x_m"] = (-1.0).into();
            v["vehicles"][1]["position"]["y_m"] = 0.0.into();
        }),
        "vehicles[0].position",
    ));
    cases.push(("nodes.json", edit(&|v| v["solver"]["nodes_per_vehicle"] = 3.into()), "solver.nodes_per_vehicle"));
    // Magnitudes no vehicle or scene has, which the model turned into NaN and infinities (a
    // result with nulls, exit 0): refused with their path.
    cases.push((
        "tiny-mass.json",
        edit(&|v| v["vehicles"][0]["vehicle"]["mass_kg"] = 1e-300.into()),
        "vehicles[0].vehicle.mass_kg",
    ));
    cases.push((
        "huge-b.json",
        edit(&|v| v["vehicles"][1]["vehicle"]["stiffness"]["rear"]["b_n_per_m2"] = 1e300.into()),
        "vehicles[1].vehicle.stiffness.rear.b_n_per_m2",
    ));
    cases.push((
        "gravity.json",
        edit(&|v| v["environment"]["gravity_mps2"] = 1e308.into()),
        "environment.gravity_mps2",
    ));
    cases.push(("far.json", edit(&|v| v["vehicles"][0]["position"]["x_m"] = 1e300.into()), "vehicles[0].position.x_m"));
    cases.push((
        "cg-outside.json",
        edit(&|v| v["vehicles"][0]["vehicle"]["contour_m"] = serde_json::json!([[1, 1], [-1, 1], [-1, 3], [1, 3]])),
        "vehicles[0].vehicle.contour_m",
    ));
    cases.push((
        "half-step.json",
        edit(&|v| {
            v["solver"]["time_step_ms"] = 0.015.into();
            v["solver"]["step_check"] = true.into();
        }),
        "solver.step_check",
    ));
    cases.push((
        "endless.json",
        edit(&|v| {
            v["solver"]["time_step_ms"] = 0.01.into();
            v["solver"]["max_time_s"] = 600.into();
        }),
        "solver.max_time_s",
    ));
    cases.push((
        "measured-crush.json",
        edit(&|v| v["vehicles"][0]["measured"] = serde_json::json!({"crush_m": [0.1, -0.2]})),
        "vehicles[0].measured.crush_m[1]",
    ));
    for (name, text, path) in cases {
        let p = write(dir.path(), name, &text);
        let out = dir.path().join(format!("{name}.result"));
        let o = simulate(&p, &["--out", out.to_str().expect("utf8")]);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {msg}");
        assert!(msg.contains(name), "{name}: the message names the file: {msg}");
        assert!(msg.contains(path), "{name}: the message names {path}: {msg}");
        assert!(!msg.contains("panicked"), "{name}: {msg}");
        assert!(!out.exists(), "{name}: nothing is written");
    }
    // A file that does not exist.
    let o = simulate(&dir.path().join("nope.json"), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nope.json"));
}

/// Library vehicles are not known yet to this command: a clear message, not a crash.
#[test]
fn an_unresolved_library_vehicle_is_reported() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut v = example_json();
    let veh = v["vehicles"][0].as_object_mut().expect("obj");
    veh.remove("vehicle");
    veh.insert("library".into(), "no-such-vehicle".into());
    let p = write(dir.path(), "lib.json", &serde_json::to_string(&v).expect("json"));
    let o = simulate(&p, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("vehicles[0].library"), "{}", stderr(&o));
}

#[test]
fn the_companion_models_run_and_refuse_bad_input() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    for (cmd, file, needle) in [
        ("impulse", "impulse/oblique-offset.json", "full impact"),
        ("impulse", "impulse/backward.json", "pre-impact speeds 50.00 / 40.00 km/h"),
        ("crush", "crush/two-cars.json", "CRASH3 crush energy"),
    ] {
        let o = bin().arg(cmd).arg(root.join(file)).output().expect("runs");
        assert!(o.status.success(), "{cmd} {file}: {}", stderr(&o));
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains(needle), "{cmd} {file}: {text}");
    }
    let dir = tempfile::tempdir().expect("tmp");
    let mut imp: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("impulse/oblique-offset.json")).expect("read"))
            .expect("json");
    imp["impact"]["restitution"] = 1.5.into();
    let p = write(dir.path(), "imp.json", &imp.to_string());
    let o = bin().arg("impulse").arg(&p).output().expect("runs");
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("impact.restitution") && stderr(&o).contains("imp.json"), "{}", stderr(&o));
    let mut cr: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("crush/two-cars.json")).expect("read")).expect("json");
    cr["vehicles"][1]["crush_m"] = serde_json::json!([0.1, 0.2, 0.3]);
    let p = write(dir.path(), "cr.json", &cr.to_string());
    let o = bin().arg("crush").arg(&p).output().expect("runs");
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("vehicles[1].crush_m"), "{}", stderr(&o));
    // Magnitudes that gave infinities and NaN with exit 0, refused with their path.
    let fresh = |file: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(root.join(file)).expect("read")).expect("json")
    };
    type Edit = fn(&mut serde_json::Value);
    let edits: [(&str, &str, Edit, &str); 5] = [
        (
            "impulse",
            "impulse/oblique-offset.json",
            |v| v["vehicles"][0]["yaw_inertia_kgm2"] = 1e-300.into(),
            "vehicles[0].yaw_inertia_kgm2",
        ),
        (
            "impulse",
            "impulse/oblique-offset.json",
            |v| v["impact"]["point_m"] = serde_json::json!([1e308, 1e308]),
            "impact.point_m[0]",
        ),
        (
            "impulse",
            "impulse/backward.json",
            |v| v["backward"]["post_impact"][0]["speed_kmh"] = 1e300.into(),
            "backward.post_impact[0].speed_kmh",
        ),
        ("crush", "crush/two-cars.json", |v| v["vehicles"][0]["b_n_per_m2"] = 1e-300.into(), "vehicles[0].b_n_per_m2"),
        ("crush", "crush/two-cars.json", |v| v["vehicles"][0]["mass_kg"] = 1e300.into(), "vehicles[0].mass_kg"),
    ];
    for (k, (cmd, file, edit, path)) in edits.into_iter().enumerate() {
        let mut v = fresh(file);
        edit(&mut v);
        let p = write(dir.path(), &format!("big{k}.json"), &v.to_string());
        let o = bin().arg(cmd).arg(&p).output().expect("runs");
        assert_eq!(o.status.code(), Some(2), "{path}: {}", stderr(&o));
        assert!(stderr(&o).contains(path), "{path}: {}", stderr(&o));
    }
}
