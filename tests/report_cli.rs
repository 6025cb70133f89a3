//! `recontour report` and `recontour verify` on a case built with the command line.

use std::path::PathBuf;

mod common;

use common::cli::{ok, run};

fn example() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/paper-rear-end-fiorino-a4.json")
}

#[test]
fn a_report_is_recorded_and_verifies_and_a_damaged_one_does_not() {
    let dir = tempfile::tempdir().expect("tmp");
    let db = dir.path().join("cases.sqlite");
    let pdf = dir.path().join("report.pdf");
    let p = pdf.to_str().expect("utf8");
    ok(&db, &["case", "new", "K-7", "--title", "Rear end on the Øresund bridge", "--expert", "Åsa Ødegård"]);
    // No run yet: a clear message, exit 2, no file.
    let o = run(&db, &["report", "K-7", "--out", p]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no RODM run"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!pdf.exists());

    ok(&db, &["run", "K-7", example().to_str().expect("utf8")]);
    let out = ok(&db, &["report", "K-7", "--out", p, "--paper", "letter"]);
    assert!(out.contains("recorded in the case"), "{out}");
    assert!(ok(&db, &["case", "show", "K-7"]).contains("report"), "the case lists its report");
    let v = ok(&db, &["verify", p]);
    assert!(v.contains("verified") && !v.contains("FAIL"), "{v}");
    let json: serde_json::Value = serde_json::from_str(
        &ok(&db, &["verify", p, "--json"])
            .lines()
            .take_while(|l| !l.ends_with("verified"))
            .collect::<Vec<_>>()
            .join("\n"),
    )
    .expect("json");
    assert!(json["checks"].as_array().is_some_and(|c| c.len() >= 7), "{json}");

    // The result attachment swapped for another run's: verification fails, exit 1, naming it.
    let mut doc = lopdf::Document::load_mem(&std::fs::read(&pdf).expect("read")).expect("pdf");
    let ids: Vec<lopdf::ObjectId> = doc.objects.keys().copied().collect();
    for id in ids {
        if let Ok(s) = doc.get_object_mut(id).and_then(|o| o.as_stream_mut()) {
            let Ok(content) = s.get_plain_content() else { continue };
            let Ok(t) = String::from_utf8(content) else { continue };
            if t.contains("recontour-result/1") {
                // The first vehicle's impact speed, edited as text.
                let key = "\"vs_kmh\":";
                let at = t.find(key).expect("vs_kmh") + key.len();
                let end = at + t[at..].find(',').expect("more keys");
                s.set_plain_content(format!("{}35.0{}", &t[..at], &t[end..]).into_bytes());
            }
        }
    }
    let bad = dir.path().join("altered.pdf");
    doc.save(&bad).expect("save");
    let o = run(&db, &["verify", bad.to_str().expect("utf8")]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{text}");
    assert!(text.contains("FAIL result.json matches the manifest"), "{text}");
    assert!(text.contains("vs_kmh: attached 35.0"), "{text}");

    // A second report at once gets an identifier of its own; one whose file cannot be written
    // (no such folder) is refused before it is built, and the case records neither it nor its audit entry.
    let second = dir.path().join("second.pdf");
    ok(&db, &["report", "K-7", "--out", second.to_str().expect("utf8")]);
    let id = |p: &std::path::Path| {
        let v: serde_json::Value = serde_json::from_str(
            &ok(&db, &["verify", p.to_str().expect("utf8"), "--json"])
                .lines()
                .take_while(|l| !l.ends_with("verified"))
                .collect::<Vec<_>>()
                .join("\n"),
        )
        .expect("json");
        v["manifest"]["report_id"].as_str().unwrap_or_default().to_string()
    };
    let (a, b) = (id(&pdf), id(&second));
    assert!(a.starts_with("K-7-R") && b.starts_with("K-7-R") && a != b, "{a} and {b}");
    let show = |db: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&ok(db, &["case", "show", "K-7", "--json"])).expect("json")
    };
    let before = show(&db);
    let nowhere = dir.path().join("no-such-folder").join("r.pdf");
    let o = run(&db, &["report", "K-7", "--out", nowhere.to_str().expect("utf8")]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("does not exist"), "{}", String::from_utf8_lossy(&o.stderr));
    // Nor over the case store itself (named by RECONTOUR_DB here), which the file would replace.
    let o = run(&db, &["report", "K-7", "--out", db.to_str().expect("utf8")]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("would overwrite"), "{}", String::from_utf8_lossy(&o.stderr));
    // An archived case refuses the record: no file is left behind either.
    ok(&db, &["case", "edit", "K-7", "--status", "archived"]);
    let late = dir.path().join("late.pdf");
    let o = run(&db, &["report", "K-7", "--out", late.to_str().expect("utf8")]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        !late.exists()
            && std::fs::read_dir(dir.path()).expect("dir").all(|e| !e
                .expect("entry")
                .file_name()
                .to_string_lossy()
                .contains(".tmp-")),
        "no file and no temporary file"
    );
    ok(&db, &["case", "edit", "K-7", "--status", "open"]);
    let after = show(&db);
    assert_eq!(after["reports"], before["reports"], "nothing recorded");

    // Not a report: exit 2 naming the file.
    let junk = dir.path().join("junk.pdf");
    std::fs::write(&junk, b"%PDF-1.7\nnot really").expect("write");
    let o = run(&db, &["verify", junk.to_str().expect("utf8")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("junk.pdf"));
}
