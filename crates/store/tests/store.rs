//! The case store on real SQLite files: schema and migrations, refusal of foreign and newer files,
//! verbatim text, photo bytes and tampering, the audit chain, scenario versions, archives.

use std::path::{Path, PathBuf};

use recontour_store::{
    CaseFields, CaseFilter, CaseStatus, NewPhoto, NewRun, NewVehicle, PhotoMeta, Store, StoreError, schema_version,
    sha256_hex,
};
use sqlx::Connection;

fn dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("tmp")
}

async fn open(p: &Path) -> Store {
    Store::open(p, "tester").await.unwrap_or_else(|e| panic!("{e}")).0
}

/// A raw connection that goes behind the store's back, as another program (or a tamperer) would.
async fn raw(p: &Path) -> sqlx::SqliteConnection {
    sqlx::SqliteConnection::connect(&format!("sqlite://{}", p.display())).await.expect("raw connection")
}

fn fields(title: &str) -> CaseFields {
    CaseFields { title: title.into(), accident_date: Some("2026-03-04".into()), ..CaseFields::default() }
}

fn meta() -> PhotoMeta {
    PhotoMeta {
        mime: "image/jpeg".into(),
        width_px: 4000,
        height_px: 3000,
        orientation: 1,
        exif_time: None,
        camera: None,
    }
}

/// Bytes that stand for a photo's (they are stored, not decoded).
fn three_megabytes() -> Vec<u8> {
    (0..3_000_000u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8).collect()
}

fn photo(bytes: &[u8]) -> NewPhoto<'_> {
    NewPhoto {
        bytes,
        meta: meta(),
        original_name: "IMG_0001.JPG".into(),
        caption: String::new(),
        vehicle_label: None,
        tags: vec![],
    }
}

fn golf() -> recontour_engine::scenario::VehicleDef {
    recontour_vehicles::Library::shipped().expect("library").get("vw-golf-2012").expect("golf").vehicle.clone()
}

fn schema_fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/store/schema.sql")
}

#[tokio::test]
async fn a_fresh_store_has_the_committed_schema() {
    let d = dir();
    let s = open(&d.path().join("a.sqlite")).await;
    let dump = s.schema_dump().await.expect("dump");
    let fixture = schema_fixture();
    if std::env::var_os("RECONTOUR_BLESS").is_some() {
        std::fs::create_dir_all(fixture.parent().expect("parent")).expect("dir");
        std::fs::write(&fixture, &dump).expect("bless");
    }
    let committed =
        std::fs::read_to_string(&fixture).expect("tests/fixtures/store/schema.sql (RECONTOUR_BLESS=1 writes it)");
    assert_eq!(
        dump, committed,
        "the schema differs from tests/fixtures/store/schema.sql; if intended, rerun with RECONTOUR_BLESS=1"
    );
    assert_eq!(s.integrity_check().await.expect("check"), "ok");
    let lib = s.library_rows().await.expect("library");
    assert_eq!(lib.len(), recontour_vehicles::Library::shipped().expect("library").len(), "the library is seeded");
    assert!(lib.iter().all(|r| r.origin == "shipped" && !r.retired));
}

#[tokio::test]
async fn migrations_apply_from_every_earlier_version_keeping_data_and_writing_a_backup() {
    let migrations = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../migrations");
    let migrator = sqlx::migrate::Migrator::new(migrations.as_path()).await.expect("migrations");
    let committed = std::fs::read_to_string(schema_fixture()).expect("schema fixture");
    for from in 0..schema_version() {
        let d = dir();
        let p = d.path().join("old.sqlite");
        {
            let mut c =
                sqlx::SqliteConnection::connect(&format!("sqlite://{}?mode=rwc", p.display())).await.expect("create");
            migrator.run_to(from, &mut c).await.expect("old schema");
            if from >= 1 {
                sqlx::query(
                    "INSERT INTO cases (uuid, case_number, title, status, notes, created_at, updated_at) \
                     VALUES ('u-1', 'OLD-1', 'from an old version', 'open', '', '2020-01-01T00:00:00Z', '2020-01-01T00:00:00Z')",
                )
                .execute(&mut c)
                .await
                .expect("old data");
            }
            c.close().await.expect("close");
        }
        let (s, report) = Store::open(&p, "tester").await.expect("opens and migrates");
        assert_eq!(s.schema_dump().await.expect("dump"), committed, "from version {from}");
        if from >= 1 {
            let backup = report.backup.expect("a backup before migrating");
            assert!(backup.is_file(), "{}", backup.display());
            assert_eq!(report.migrated_from, Some(from));
            assert_eq!(s.case("OLD-1").await.expect("kept").fields.title, "from an old version");
            // The backup is the old database, whole.
            let mut b = raw(&backup).await;
            let n: i64 =
                sqlx::query_scalar("SELECT count(*) FROM cases").fetch_one(&mut b).await.expect("backup readable");
            assert_eq!(n, 1);
        }
        s.close().await;
    }
}

#[tokio::test]
async fn foreign_damaged_and_newer_files_are_refused_and_left_alone() {
    let d = dir();
    // Not SQLite.
    let p = d.path().join("notes.sqlite");
    std::fs::write(&p, "these are my notes, not a database").expect("write");
    let e = Store::open(&p, "t").await.expect_err("refused").to_string();
    assert!(e.contains("notes.sqlite") && e.contains("not an SQLite database"), "{e}");
    assert_eq!(std::fs::read_to_string(&p).expect("kept"), "these are my notes, not a database");
    // SQLite, but another program's.
    let p = d.path().join("other.sqlite");
    {
        let mut c =
            sqlx::SqliteConnection::connect(&format!("sqlite://{}?mode=rwc", p.display())).await.expect("create");
        sqlx::query("CREATE TABLE invoices (id INTEGER PRIMARY KEY, total REAL)").execute(&mut c).await.expect("table");
        c.close().await.expect("close");
    }
    let before = std::fs::read(&p).expect("bytes");
    let e = Store::open(&p, "t").await.expect_err("refused").to_string();
    assert!(e.contains("not a Recontour case store") && e.contains("invoices"), "{e}");
    assert!(std::fs::read(&p).expect("bytes") == before, "nothing was changed");
    // Another program that keeps an sqlx migration history of its own.
    let p = d.path().join("sqlx-app.sqlite");
    {
        let mut c =
            sqlx::SqliteConnection::connect(&format!("sqlite://{}?mode=rwc", p.display())).await.expect("create");
        for q in [
            "CREATE TABLE _sqlx_migrations (version BIGINT PRIMARY KEY, description TEXT NOT NULL, installed_on \
             TIMESTAMP NOT NULL DEFAULT CURRENT_TIMESTAMP, success BOOLEAN NOT NULL, checksum BLOB NOT NULL, \
             execution_time BIGINT NOT NULL)",
            "INSERT INTO _sqlx_migrations VALUES (20240101120000, 'orders', '2024-01-01', 1, x'0102', 5)",
            "CREATE TABLE orders (id INTEGER PRIMARY KEY)",
        ] {
            sqlx::query(q).execute(&mut c).await.expect("foreign schema");
        }
        c.close().await.expect("close");
    }
    let before = std::fs::read(&p).expect("bytes");
    let e = Store::open(&p, "t").await.expect_err("refused").to_string();
    assert!(e.contains("sqlx-app.sqlite") && e.contains("another program") && !e.contains("newer"), "{e}");
    assert!(std::fs::read(&p).expect("bytes") == before, "nothing was changed");
    let backups = std::fs::read_dir(d.path()).expect("dir").filter_map(|e| e.ok());
    assert!(!backups.into_iter().any(|e| e.file_name().to_string_lossy().starts_with("sqlx-app.sqlite.")), "no backup");
    // Written by a newer Recontour.
    let p = d.path().join("newer.sqlite");
    open(&p).await.close().await;
    {
        let mut c = raw(&p).await;
        sqlx::query(
            "INSERT INTO _sqlx_migrations (version, description, installed_on, success, checksum, execution_time) \
             VALUES (99, 'from the future', '2030-01-01', 1, x'00', 0)",
        )
        .execute(&mut c)
        .await
        .expect("future migration");
        c.close().await.expect("close");
    }
    match Store::open(&p, "t").await {
        Err(StoreError::Newer { found: 99, known, .. }) => assert_eq!(known, schema_version()),
        other => panic!("expected a refusal as newer, got {:?}", other.map(|_| ())),
    }
}

#[tokio::test]
async fn text_is_stored_verbatim() {
    let d = dir();
    let s = open(&d.path().join("a.sqlite")).await;
    let long: String = "Ł".repeat(10_000);
    let nasty =
        ["K'1\"; DROP TABLE cases; --", "🚗💥🚙 Øresund/Łódź/Škoda", "  padded  ", "100%_match\\escape", long.as_str()];
    for (i, n) in nasty.iter().enumerate() {
        let f = CaseFields {
            title: format!("title {n}"),
            notes: format!("{n}\n\tsecond line {n}"),
            client: Some(n.to_string()),
            ..fields("x")
        };
        let c = s.create_case(n, &f).await.unwrap_or_else(|e| panic!("{i}: {e}"));
        assert_eq!(c.case_number, *n);
        let back = s.case(n).await.expect("read");
        assert_eq!(back.fields, f, "case {i} read back verbatim");
        // Search finds it by a fragment, with LIKE's wildcards taken literally.
        let frag: String = n.chars().skip(1).take(8).collect();
        let hits =
            s.list_cases(&CaseFilter { search: Some(frag.clone()), ..CaseFilter::default() }).await.expect("search");
        assert!(hits.iter().any(|h| h.case_number == *n), "search for {frag:?}");
        // A photo with the same name.
        let bytes = format!("photo bytes {i}").into_bytes();
        let imp = s
            .import_photo(
                n,
                &NewPhoto {
                    bytes: &bytes,
                    meta: meta(),
                    original_name: n.to_string(),
                    caption: n.to_string(),
                    vehicle_label: None,
                    tags: vec![n.to_string()],
                },
            )
            .await
            .expect("photo");
        assert_eq!((imp.photo.original_name.as_str(), imp.photo.caption.as_str()), (*n, *n));
        assert_eq!(imp.photo.tags, vec![n.to_string()]);
    }
    let hits = s.list_cases(&CaseFilter { search: Some("%_".into()), ..CaseFilter::default() }).await.expect("search");
    assert_eq!(hits.len(), 1, "% and _ are literal in searches");
    assert!(s.create_case(nasty[0], &fields("again")).await.is_err(), "case numbers are unique");
}

/// Photos imported together (an overlay's two views) land together or not at all: the second's
/// unknown vehicle refuses both, and the audit log has nothing of the first.
#[tokio::test]
async fn photos_imported_together_land_together_or_not_at_all() {
    let d = dir();
    let s = open(&d.path().join("p.sqlite")).await;
    a_case_with_everything(&s, "P-1").await;
    let before = (s.case_detail("P-1").await.expect("case").photos.len(), s.verify_audit().await.expect("v").entries);
    let (a, b) = (vec![7u8; 500], vec![8u8; 600]);
    let mut second = photo(&b);
    second.vehicle_label = Some("no such vehicle".into());
    let e = s.import_photos("P-1", &[photo(&a), second]).await.expect_err("refused").to_string();
    assert!(e.contains("no such vehicle"), "{e}");
    let after = (s.case_detail("P-1").await.expect("case").photos.len(), s.verify_audit().await.expect("v").entries);
    assert_eq!(after, before, "neither photo, no audit entry");
    let both = s.import_photos("P-1", &[photo(&a), photo(&b)]).await.expect("both");
    assert_eq!(both.len(), 2);
    assert_eq!(s.case_detail("P-1").await.expect("case").photos.len(), before.0 + 2);
}

#[tokio::test]
async fn photo_bytes_come_back_whole_and_tampering_is_reported() {
    let d = dir();
    let p = d.path().join("a.sqlite");
    let s = open(&p).await;
    s.create_case("P-1", &fields("photos")).await.expect("case");
    let bytes = three_megabytes();
    let np = NewPhoto { caption: "front".into(), ..photo(&bytes) };
    let imp = s.import_photo("P-1", &np).await.expect("imported");
    assert!(!imp.already_in_case);
    assert_eq!(s.blob(&imp.photo.sha256).await.expect("read"), bytes);
    let again = s.import_photo("P-1", &np).await.expect("again");
    assert!(again.already_in_case, "the same bytes are recognised");
    assert_eq!(s.case_detail("P-1").await.expect("detail").photos.len(), 1);
    // An update through SQL is refused by the store's triggers ...
    let mut c = raw(&p).await;
    assert!(sqlx::query("UPDATE blobs SET bytes = x'00'").execute(&mut c).await.is_err());
    // ... so a tamperer drops them first; the hash check still catches it.
    sqlx::query("DROP TRIGGER blobs_immutable").execute(&mut c).await.expect("drop");
    sqlx::query("UPDATE blobs SET bytes = ? WHERE sha256 = ?")
        .bind(&bytes[..bytes.len() - 1])
        .bind(&imp.photo.sha256)
        .execute(&mut c)
        .await
        .expect("tamper");
    match s.blob(&imp.photo.sha256).await {
        Err(StoreError::Tampered { sha256, .. }) => assert_eq!(sha256, imp.photo.sha256),
        other => panic!("expected tampering to be reported, got {:?}", other.map(|b| b.len())),
    }
}

/// The store copies each commit from the WAL into the database file after the commit has
/// returned: this checks that the copy happens while the store is open (SQLite's own checkpoint
/// comes at 10,000 pages, and the photo is 733).
#[tokio::test]
async fn a_commit_reaches_the_database_file_after_it_returns() {
    let d = dir();
    let p = d.path().join("a.sqlite");
    let s = open(&p).await;
    s.create_case("P-1", &fields("photos")).await.expect("case");
    let bytes = three_megabytes();
    let np = photo(&bytes);
    let before = std::fs::metadata(&p).expect("file").len();
    s.import_photo("P-1", &np).await.expect("imported");
    let start = std::time::Instant::now();
    let mut size = before;
    while size < before + bytes.len() as u64 && start.elapsed() < std::time::Duration::from_secs(20) {
        tokio::time::sleep(std::time::Duration::from_millis(5)).await;
        size = std::fs::metadata(&p).expect("file").len();
    }
    assert!(
        size >= before + bytes.len() as u64,
        "the photo's pages were not copied into the database file: {before} -> {size} bytes"
    );
    assert_eq!(s.blob(&sha256_hex(&bytes)).await.expect("read"), bytes);
    s.close().await;
    // The last close leaves nothing behind in a WAL.
    assert!(std::fs::metadata(format!("{}-wal", p.display())).map(|m| m.len()).unwrap_or(0) == 0);
    let s = open(&p).await;
    assert_eq!(s.case_detail("P-1").await.expect("detail").photos.len(), 1);
}

async fn a_case_with_everything(s: &Store, number: &str) {
    s.create_case(number, &CaseFields { client: Some("Müller GmbH".into()), ..fields("Kreuzung") })
        .await
        .expect("case");
    s.add_vehicle(
        number,
        &NewVehicle {
            label: "A".into(),
            vehicle: golf(),
            library_id: Some("vw-golf-2012".into()),
            library_sha256: None,
            overrides: None,
            plate: Some("M-AB 1".into()),
            vin: None,
            party: Some("Ms Øre".into()),
        },
    )
    .await
    .expect("vehicle");
    for i in 0..3 {
        let b = vec![i as u8; 1000 + i];
        s.import_photo(
            number,
            &NewPhoto {
                bytes: &b,
                meta: meta(),
                original_name: format!("p{i}.jpg"),
                caption: String::new(),
                vehicle_label: Some("A".into()),
                tags: vec!["site".into()],
            },
        )
        .await
        .expect("photo");
    }
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenarios/oblique-offset.json"),
    )
    .expect("example");
    let (v, _) = s.save_scenario(number, "oblique", &text).await.expect("scenario");
    let run = s
        .record_run(
            number,
            &v.uuid,
            &NewRun {
                model: "rodm".into(),
                scenario_json: text.clone(),
                engine_version: "0.1.0".into(),
                result_json: r#"{"vehicles":[]}"#.into(),
                duration_ms: 12.0,
            },
        )
        .await
        .expect("run");
    s.record_report(number, Some(&run.uuid), "Gutachten", b"%PDF-1.7\n% a report\n").await.expect("report");
}

#[tokio::test]
async fn scenario_edits_make_versions_and_runs_keep_theirs() {
    let d = dir();
    let s = open(&d.path().join("a.sqlite")).await;
    a_case_with_everything(&s, "S-1").await;
    let (v1, text1) = s.scenario_json("S-1", "oblique", None).await.expect("v1");
    assert_eq!(v1.version, 1);
    let (same, new) = s.save_scenario("S-1", "oblique", &text1).await.expect("same");
    assert!(!new && same.version == 1, "an unchanged scenario is not a new version");
    let edited = text1.replace("\"speed_kmh\": 50.0", "\"speed_kmh\": 55.0");
    assert_ne!(edited, text1);
    let (v2, new) = s.save_scenario("S-1", "oblique", &edited).await.expect("v2");
    assert!(new && v2.version == 2);
    let d1 = s.case_detail("S-1").await.expect("detail");
    assert_eq!(d1.runs[0].scenario_version, 1, "the run still points at version 1");
    assert_eq!(s.scenario_json("S-1", "oblique", Some(1)).await.expect("v1").1, text1);
    let bad = s.save_scenario("S-1", "broken", "{\"format\": \"recontour-scenario/1\"}").await;
    assert!(matches!(bad, Err(StoreError::Invalid(m)) if m.contains("broken")));
}

#[tokio::test]
async fn audit_log_detects_edits_and_deletions_and_names_the_row() {
    let d = dir();
    let p = d.path().join("a.sqlite");
    let s = open(&p).await;
    a_case_with_everything(&s, "A-1").await;
    s.update_case("A-1", &CaseFields { status: CaseStatus::InProgress, ..fields("Kreuzung") }).await.expect("update");
    let rep = s.verify_audit().await.expect("verify");
    assert!(rep.problem.is_none(), "{:?}", rep.problem);
    let n = rep.entries;
    assert!(n > 35);
    let mut c = raw(&p).await;
    assert!(sqlx::query("UPDATE audit_log SET actor = 'x'").execute(&mut c).await.is_err(), "append-only");
    assert!(sqlx::query("DELETE FROM audit_log").execute(&mut c).await.is_err(), "append-only");
    sqlx::query("DROP TRIGGER audit_log_no_update").execute(&mut c).await.expect("drop");
    sqlx::query("DROP TRIGGER audit_log_no_delete").execute(&mut c).await.expect("drop");
    // An edit of one entry's detail.
    let target = n - 3;
    sqlx::query("UPDATE audit_log SET detail_json = '{\"label\":\"Z\"}' WHERE seq = ?")
        .bind(target)
        .execute(&mut c)
        .await
        .expect("edit");
    let rep = s.verify_audit().await.expect("verify");
    let p1 = rep.problem.expect("an edit is found");
    assert_eq!(p1.seq, target, "{}", p1.message);
    assert!(p1.message.contains("altered"), "{}", p1.message);
    // A previous hash replaced by text whose 16th byte falls inside a character (the message
    // quotes its start): found and named, not a panic.
    sqlx::query("UPDATE audit_log SET prev_hash = 'xéééééééééééééééé…' WHERE seq = 2")
        .execute(&mut c)
        .await
        .expect("edit");
    let p0 = s.verify_audit().await.expect("verify").problem.expect("a broken chain is found");
    assert_eq!(p0.seq, 2, "{}", p0.message);
    assert!(p0.message.contains("does not continue the chain") && p0.message.contains("éééé"), "{}", p0.message);
    // Put it back and delete another row instead.
    let d2 = dir();
    let p2 = d2.path().join("b.sqlite");
    let s2 = open(&p2).await;
    a_case_with_everything(&s2, "A-2").await;
    let mut c2 = raw(&p2).await;
    sqlx::query("DROP TRIGGER audit_log_no_delete").execute(&mut c2).await.expect("drop");
    sqlx::query("DELETE FROM audit_log WHERE seq = 33").execute(&mut c2).await.expect("delete");
    let p = s2.verify_audit().await.expect("verify").problem.expect("a deletion is found");
    assert_eq!(p.seq, 33, "{}", p.message);
    assert!(p.message.contains("missing"), "{}", p.message);
    // Cutting off the tail is found against the recorded head.
    let last: i64 = sqlx::query_scalar("SELECT max(seq) FROM audit_log").fetch_one(&mut c2).await.expect("max");
    sqlx::query("DELETE FROM audit_log WHERE seq >= 33").execute(&mut c2).await.expect("delete");
    let p = s2.verify_audit().await.expect("verify").problem.expect("a cut tail is found");
    assert!(p.message.contains(&format!("recorded its last entry as {last}")), "{}", p.message);
}

/// A store `one.sqlite` in `dir` with [`a_case_with_everything`] numbered `number`, and that case
/// exported to `<number>.rcase` beside it.
async fn exported(dir: &Path, number: &str) -> (Store, PathBuf) {
    let s = open(&dir.join("one.sqlite")).await;
    a_case_with_everything(&s, number).await;
    let archive = dir.join(format!("{number}.rcase"));
    s.export_case(number, &archive).await.expect("export");
    (s, archive)
}

#[tokio::test]
async fn archives_round_trip_without_loss_and_are_recognised() {
    let d = dir();
    let (s1, a1) = exported(d.path(), "R-1").await;
    let s2 = open(&d.path().join("two.sqlite")).await;
    let rep = s2.import_archive(&a1).await.expect("import");
    assert!(rep.new_case);
    assert_eq!((rep.vehicles, rep.photos, rep.scenarios, rep.runs, rep.reports, rep.blobs), (1, 3, 1, 1, 1, 4));
    // Twice: nothing added, nothing duplicated.
    let again = s2.import_archive(&a1).await.expect("again");
    assert!(!again.added_anything(), "{again:?}");
    let detail1 = s1.case_detail("R-1").await.expect("one");
    let detail2 = s2.case_detail("R-1").await.expect("two");
    assert_eq!(detail1.case, detail2.case);
    assert_eq!(detail1.vehicles, detail2.vehicles);
    assert_eq!(detail1.photos, detail2.photos);
    assert_eq!(detail1.scenarios, detail2.scenarios);
    assert_eq!(detail1.runs, detail2.runs);
    assert_eq!(detail1.reports, detail2.reports);
    for p in &detail2.photos {
        assert_eq!(s2.blob(&p.sha256).await.expect("bytes"), s1.blob(&p.sha256).await.expect("bytes"));
    }
    // Export again: the same content; the audit trail is the first one plus the import.
    let a2 = d.path().join("r2.rcase");
    s2.export_case("R-1", &a2).await.expect("export again");
    let m1 = manifest(&a1);
    let m2 = manifest(&a2);
    assert_eq!(m1["content"], m2["content"], "export → import → export gives identical content");
    let (t1, t2) = (m1["audit"].as_array().expect("audit"), m2["audit"].as_array().expect("audit"));
    assert_eq!(&t2[..t1.len()], &t1[..], "the original audit trail travels unchanged");
    assert_eq!(t2.len(), t1.len() + 1);
    assert_eq!(t2[t1.len()]["action"], "import");
    assert_eq!(blobs(&a1), blobs(&a2));
    assert_eq!(s2.verify_audit().await.expect("verify").problem, None);
}

fn manifest(p: &Path) -> serde_json::Value {
    let f = std::fs::File::open(p).expect("archive");
    let mut z = zip::ZipArchive::new(f).expect("zip");
    let m = z.by_name("manifest.json").expect("manifest");
    serde_json::from_reader(m).expect("json")
}

fn blobs(p: &Path) -> Vec<(String, Vec<u8>)> {
    use std::io::Read;
    let f = std::fs::File::open(p).expect("archive");
    let mut z = zip::ZipArchive::new(f).expect("zip");
    let mut out = Vec::new();
    for i in 0..z.len() {
        let mut e = z.by_index(i).expect("entry");
        let name = e.name().expect("name").to_string();
        if name.starts_with("blobs/") {
            let mut b = Vec::new();
            e.read_to_end(&mut b).expect("read");
            out.push((name, b));
        }
    }
    out.sort();
    out
}

#[tokio::test]
async fn damaged_and_foreign_archives_are_refused_and_nothing_is_written() {
    let d = dir();
    let (_source, good) = exported(d.path(), "D-1").await;
    let bytes = std::fs::read(&good).expect("bytes");
    let target_path = d.path().join("target.sqlite");
    let s2 = open(&target_path).await;
    let before = s2.verify_audit().await.expect("verify").entries;
    let try_import = |name: &str, data: &[u8]| {
        let p = d.path().join(name);
        std::fs::write(&p, data).expect("write");
        p
    };
    let mut flipped = bytes.clone();
    let mid = flipped.len() / 2;
    for b in &mut flipped[mid..mid + 64] {
        *b ^= 0x5a;
    }
    let cases: Vec<(PathBuf, &str)> = vec![
        (try_import("cut.rcase", &bytes[..bytes.len() * 2 / 3]), "damaged"),
        (try_import("flipped.rcase", &flipped), ""),
        (try_import("photo.rcase", b"\xff\xd8\xff\xe0 a jpeg"), "not a ZIP"),
        (try_import("empty.rcase", b""), "not a ZIP"),
        (foreign_zip(d.path()), "no manifest.json"),
    ];
    for (p, want) in cases {
        let e = s2.import_archive(&p).await.expect_err("refused").to_string();
        assert!(
            e.contains(p.file_name().expect("name").to_str().expect("utf8")) && e.contains("nothing was imported"),
            "{e}"
        );
        assert!(e.contains(want), "{p:?}: {e}");
    }
    assert!(
        s2.list_cases(&CaseFilter { include_archived: true, ..CaseFilter::default() }).await.expect("list").is_empty()
    );
    assert_eq!(s2.verify_audit().await.expect("verify").entries, before, "nothing was written");
    // A case number taken by another case here is a refusal, not a merge.
    s2.create_case("D-1", &fields("a different case")).await.expect("case");
    let e = s2.import_archive(&good).await.expect_err("refused").to_string();
    assert!(e.contains("different case numbered 'D-1'"), "{e}");
}

/// A copy of the archive `from` with its manifest changed by `edit`, the blobs as they were.
fn edited_archive(from: &Path, to: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    use std::io::Write;
    let mut m = manifest(from);
    edit(&mut m);
    let mut z = zip::ZipWriter::new(std::fs::File::create(to).expect("create"));
    let o = zip::write::SimpleFileOptions::default();
    z.start_file("manifest.json", o).expect("file");
    z.write_all(&serde_json::to_vec(&m).expect("json")).expect("write");
    for (name, bytes) in blobs(from) {
        z.start_file(name, o).expect("file");
        z.write_all(&bytes).expect("write");
    }
    z.finish().expect("finish");
}

/// Records are matched by their uuids, which are random: an archive whose records carry the uuids
/// of another case's records (altered, or pieced together from another case) is refused, where
/// those records used to be skipped as present and the new case's photos and runs tied to the
/// other case's vehicle and scenario. A picture that this case already holds under another uuid
/// (two copies of the case each imported it) is present, not an error.
#[tokio::test]
async fn records_of_another_case_are_refused_and_the_same_picture_is_present() {
    let d = dir();
    let (s1, a) = exported(d.path(), "X-1").await;
    let before = s1.verify_audit().await.expect("verify").entries;
    let stolen = d.path().join("x2.rcase");
    edited_archive(&a, &stolen, |m| {
        m["content"]["case"]["uuid"] = "7d9b3c52-1111-4e5b-9a0e-5a1f1c2d3e4f".into();
        m["content"]["case"]["case_number"] = "X-2".into();
    });
    let e = s1.import_archive(&stolen).await.expect_err("refused").to_string();
    assert!(
        e.contains("x2.rcase") && e.contains("belongs to another case") && e.contains("nothing was imported"),
        "{e}"
    );
    let all = CaseFilter { include_archived: true, ..CaseFilter::default() };
    assert_eq!(s1.list_cases(&all).await.expect("list").len(), 1, "no case X-2");
    assert_eq!(s1.verify_audit().await.expect("verify").entries, before, "nothing was written");
    // The same case from another copy, whose photo rows have other uuids: nothing new, no error.
    let s2 = open(&d.path().join("two.sqlite")).await;
    s2.import_archive(&a).await.expect("import");
    let copy = d.path().join("x1-copy.rcase");
    edited_archive(&a, &copy, |m| {
        for (k, p) in m["content"]["photos"].as_array_mut().expect("photos").iter_mut().enumerate() {
            p["uuid"] = format!("0c3f5a9e-2222-4d6b-8e1f-00000000000{k}").into();
        }
    });
    let rep = s2.import_archive(&copy).await.expect("the same pictures are present");
    assert_eq!(rep.photos, 0, "{rep:?}");
    assert_eq!(s2.case_detail("X-1").await.expect("case").photos.len(), 3);
}

/// What the store reads back from a case must be readable when it comes in: an archive whose
/// vehicle overrides or photo tags are not what they should be, whose records' sizes are not
/// their bytes', whose identifiers are not uuids or whose status is written otherwise is refused
/// with the record named, and nothing is written. (Before, such overrides made the imported case
/// unreadable, tags read as none, and a uuid with a character across its 8th byte panicked the
/// overlay's title.)
#[tokio::test]
async fn an_archive_with_unreadable_records_is_refused_naming_the_record() {
    let d = dir();
    let (_source, a) = exported(d.path(), "M-1").await;
    let s2 = open(&d.path().join("two.sqlite")).await;
    let before = s2.verify_audit().await.expect("verify").entries;
    type Edit = fn(&mut serde_json::Value);
    let edits: [(Edit, &str); 7] = [
        (|m| m["content"]["vehicles"][0]["overrides_json"] = "{\"mass\": 1}".into(), "vehicle 'A': its overrides"),
        (|m| m["content"]["photos"][1]["tags_json"] = "site".into(), ".jpg: its tags cannot be read"),
        (|m| m["content"]["photos"][2]["size_bytes"] = 5.into(), ".jpg: the record says 5 bytes"),
        (|m| m["content"]["reports"][0]["size_bytes"] = 1.into(), "report 'Gutachten' (its PDF): the record says 1"),
        (|m| m["content"]["runs"][0]["uuid"] = "ab€cdefgh".into(), "'ab€cdefgh' is not a uuid"),
        (|m| m["content"]["case"]["status"] = " open".into(), "status ' open' is not written as"),
        // Blobs that would inflate to gigabytes in memory (a zip bomb's shape).
        (|m| m["content"]["blobs"][0]["size"] = 5_000_000_000i64.into(), "come to 5.0 GB, more than"),
    ];
    for (k, (edit, want)) in edits.into_iter().enumerate() {
        let bad = d.path().join(format!("bad{k}.rcase"));
        edited_archive(&a, &bad, edit);
        let e = s2.import_archive(&bad).await.expect_err("refused").to_string();
        assert!(e.contains(&format!("bad{k}.rcase")) && e.contains(want) && e.contains("nothing was imported"), "{e}");
    }
    let all = CaseFilter { include_archived: true, ..CaseFilter::default() };
    assert!(s2.list_cases(&all).await.expect("list").is_empty());
    assert_eq!(s2.verify_audit().await.expect("verify").entries, before);
    s2.import_archive(&a).await.expect("the archive as written is fine");
}

fn foreign_zip(dir: &Path) -> PathBuf {
    use std::io::Write;
    let p = dir.join("holiday.rcase");
    let mut z = zip::ZipWriter::new(std::fs::File::create(&p).expect("create"));
    z.start_file("readme.txt", zip::write::SimpleFileOptions::default()).expect("file");
    z.write_all(b"holiday pictures").expect("write");
    z.finish().expect("finish");
    p
}

#[tokio::test]
async fn the_list_shows_the_latest_change_first_and_its_limit_takes_the_first_rows() {
    let d = dir();
    let s = open(&d.path().join("a.sqlite")).await;
    // Ten cases, so that an order that merely followed the insertion would show.
    let names: Vec<String> = (0..10).map(|i| format!("O-{i}")).collect();
    for n in &names {
        s.create_case(n, &fields(n)).await.expect("case");
    }
    let edited =
        s.update_case("O-3", &CaseFields { title: "edited last".into(), ..fields("O-3") }).await.expect("edit");
    let rows = s.list_cases(&CaseFilter::default()).await.expect("list");
    let mut expected: Vec<(String, String)> =
        rows.iter().map(|c| (c.updated_at.clone(), c.case_number.clone())).collect();
    expected.sort_by(|a, b| b.0.cmp(&a.0).then_with(|| a.1.cmp(&b.1)));
    let got: Vec<(String, String)> = rows.iter().map(|c| (c.updated_at.clone(), c.case_number.clone())).collect();
    assert_eq!(got, expected, "newest change first, ties by case number");
    assert_eq!(rows[0].case_number, "O-3");
    assert_eq!(rows[0].updated_at, edited.updated_at);
    let limited = s.list_cases(&CaseFilter { limit: Some(3), ..CaseFilter::default() }).await.expect("limited");
    assert_eq!(limited, rows[..3].to_vec(), "the limit keeps the first rows of the full list");
    // Content changes a case as much as its facts: a photo added to O-7 brings it to the top, and
    // the same photo again (nothing added) leaves the order.
    let b = vec![9u8; 700];
    s.import_photo("O-7", &photo(&b)).await.expect("photo");
    let rows = s.list_cases(&CaseFilter::default()).await.expect("list");
    assert_eq!(rows[0].case_number, "O-7");
    let at = rows[0].updated_at.clone();
    s.import_photo("O-7", &photo(&b)).await.expect("again");
    s.update_case("O-5", &CaseFields { title: "edited".into(), ..fields("O-5") }).await.expect("edit");
    let rows = s.list_cases(&CaseFilter::default()).await.expect("list");
    assert_eq!((rows[0].case_number.as_str(), rows[1].case_number.as_str()), ("O-5", "O-7"));
    assert_eq!(rows[1].updated_at, at, "nothing added, no change");
}

#[tokio::test]
async fn a_list_row_carries_each_field_of_its_case() {
    let d = dir();
    let s = open(&d.path().join("a.sqlite")).await;
    a_case_with_everything(&s, "E-1").await;
    s.create_case("E-2", &CaseFields { accident_date: None, ..fields("bare") }).await.expect("case");
    let rows = s.list_cases(&CaseFilter::default()).await.expect("list");
    for row in &rows {
        let c = s.case_detail(&row.case_number).await.expect("detail");
        let expected = recontour_store::CaseSummary {
            uuid: c.case.uuid.clone(),
            case_number: c.case.case_number.clone(),
            title: c.case.fields.title.clone(),
            status: c.case.fields.status.as_str().to_string(),
            accident_date: c.case.fields.accident_date.clone(),
            client: c.case.fields.client.clone(),
            updated_at: c.case.updated_at.clone(),
            vehicles: c.vehicles.len() as i64,
            photos: c.photos.len() as i64,
            runs: c.runs.len() as i64,
        };
        assert_eq!(*row, expected);
    }
    assert_eq!((rows.len(), rows.iter().map(|r| (r.vehicles, r.photos, r.runs)).max()), (2, Some((1, 3, 1))));
}

#[tokio::test]
async fn lists_filter_by_status_client_and_date_and_hide_archived() {
    let d = dir();
    let s = open(&d.path().join("a.sqlite")).await;
    for (n, st, client, date) in [
        ("L-1", CaseStatus::Open, "AXA", "2026-01-10"),
        ("L-2", CaseStatus::Closed, "AXA", "2026-02-10"),
        ("L-3", CaseStatus::InProgress, "HUK", "2026-03-10"),
    ] {
        s.create_case(
            n,
            &CaseFields { status: st, client: Some(client.into()), accident_date: Some(date.into()), ..fields(n) },
        )
        .await
        .expect("case");
    }
    s.archive_case("L-2").await.expect("archive");
    let nums = |v: Vec<recontour_store::CaseSummary>| v.into_iter().map(|c| c.case_number).collect::<Vec<_>>();
    assert_eq!(nums(s.list_cases(&CaseFilter::default()).await.expect("list")).len(), 2, "archived left out");
    assert_eq!(
        nums(s.list_cases(&CaseFilter { include_archived: true, ..Default::default() }).await.expect("l")).len(),
        3
    );
    assert_eq!(
        nums(s.list_cases(&CaseFilter { client: Some("AXA".into()), ..Default::default() }).await.expect("l")),
        vec!["L-1"]
    );
    assert_eq!(
        nums(
            s.list_cases(&CaseFilter {
                accident_from: Some("2026-02-01".into()),
                include_archived: true,
                ..Default::default()
            })
            .await
            .expect("l")
        ),
        vec!["L-2", "L-3"],
        "newest change first: L-2 was archived last"
    );
    assert_eq!(
        nums(s.list_cases(&CaseFilter { status: Some(CaseStatus::Archived), ..Default::default() }).await.expect("l")),
        vec!["L-2"]
    );
    let bad = s.create_case("L-9", &CaseFields { accident_date: Some("2026-02-30".into()), ..fields("x") }).await;
    assert!(matches!(bad, Err(StoreError::Invalid(m)) if m.contains("not a date")));
}

/// An archived case is read-only in the store, not only in the app's form: the command line and
/// every page write through the store. Reopening it is the one change it takes.
#[tokio::test]
async fn an_archived_case_refuses_every_change_until_it_is_reopened() {
    let d = dir();
    let s = open(&d.path().join("a.sqlite")).await;
    a_case_with_everything(&s, "R-1").await;
    s.archive_case("R-1").await.expect("archive");
    let snapshot = |d: recontour_store::CaseDetail| {
        (d.case.clone(), d.vehicles.len(), d.photos.len(), d.scenarios.len(), d.runs.len(), d.reports.len())
    };
    let before = (snapshot(s.case_detail("R-1").await.expect("detail")), s.verify_audit().await.expect("v").entries);
    let archived = |r: Result<(), StoreError>, what: &str| {
        assert!(matches!(&r, Err(StoreError::Archived(n)) if n == "R-1"), "{what}: {r:?}");
        let msg = r.expect_err(what).to_string();
        assert!(msg.contains("case 'R-1' is archived") && msg.contains("reopen"), "{msg}");
    };
    let v = NewVehicle {
        label: "B".into(),
        vehicle: golf(),
        library_id: None,
        library_sha256: None,
        overrides: None,
        plate: None,
        vin: None,
        party: None,
    };
    archived(s.add_vehicle("R-1", &v).await.map(drop), "vehicle");
    let b = three_megabytes();
    archived(s.import_photo("R-1", &photo(&b)).await.map(drop), "photo");
    let (v1, text) = s.scenario_json("R-1", "oblique", None).await.expect("scenario");
    archived(s.save_scenario("R-1", "oblique", &text.replace("50.0", "51.0")).await.map(drop), "scenario");
    let run = NewRun {
        model: "rodm".into(),
        scenario_json: text.clone(),
        engine_version: "0.1.0".into(),
        result_json: "{}".into(),
        duration_ms: 1.0,
    };
    archived(s.record_run("R-1", &v1.uuid, &run).await.map(drop), "run");
    archived(s.record_report("R-1", None, "again", b"%PDF-1.7\n").await.map(drop), "report");
    let old = s.case("R-1").await.expect("case").fields;
    archived(s.update_case("R-1", &CaseFields { title: "renamed".into(), ..old.clone() }).await.map(drop), "facts");
    let after = (snapshot(s.case_detail("R-1").await.expect("detail")), s.verify_audit().await.expect("v").entries);
    assert_eq!(after, before, "nothing of a refused change is written, audit entries included");
    // Reopened (and renamed in the same edit), it takes changes again.
    let reopened = CaseFields { title: "renamed".into(), status: CaseStatus::Open, ..old };
    assert_eq!(s.update_case("R-1", &reopened).await.expect("reopen").fields, reopened);
    s.add_vehicle("R-1", &v).await.expect("a vehicle once reopened");
}

#[tokio::test]
async fn user_vehicles_live_beside_the_shipped_library() {
    let d = dir();
    let s = open(&d.path().join("a.sqlite")).await;
    let mut mine = golf();
    mine.id = "golf-of-the-client".into();
    mine.mass_kg = 1390.0;
    mine.sources.insert("mass_kg".into(), "weighbridge ticket 12345".into());
    s.save_user_vehicle(&mine).await.expect("saved");
    let lib = s.library().await.expect("library");
    assert_eq!(lib.get("golf-of-the-client").expect("there").vehicle.mass_kg, 1390.0);
    assert!(lib.get("vw-golf-2012").is_some());
    let e = s.save_user_vehicle(&golf()).await.expect_err("refused");
    assert!(e.to_string().contains("belongs to a shipped vehicle"), "{e}");
    let mut unsourced = mine.clone();
    unsourced.id = "no-sources".into();
    unsourced.sources.clear();
    assert!(s.save_user_vehicle(&unsourced).await.is_err());
    // A new state of it replaces the library's, and the one it replaces is kept in the audit
    // log whole; the same state again records nothing.
    let first = serde_json::to_value(&mine).expect("json");
    mine.mass_kg = 1402.0;
    s.save_user_vehicle(&mine).await.expect("new state");
    let entries = s.audit(None).await.expect("audit");
    let last = entries.last().expect("an entry");
    assert_eq!((last.action.as_str(), last.entity.as_str()), ("update", "library_vehicle"));
    assert_eq!(last.detail["replaces"]["vehicle"], first, "the replaced state, whole");
    let n = entries.len();
    s.save_user_vehicle(&mine).await.expect("same again");
    assert_eq!(s.audit(None).await.expect("audit").len(), n, "nothing to record");
    assert_eq!(s.library().await.expect("lib").get("golf-of-the-client").expect("there").vehicle.mass_kg, 1402.0);
    // Reopening leaves user vehicles alone and finds the shipped library unchanged.
    let p = s.path().to_path_buf();
    s.close().await;
    let (s, rep) = Store::open(&p, "t").await.expect("reopen");
    assert!(rep.library.added.is_empty() && rep.library.updated.is_empty(), "{:?}", rep.library);
    assert!(s.library().await.expect("lib").get("golf-of-the-client").is_some());
}

#[tokio::test]
async fn the_shipped_library_is_brought_up_to_date_when_a_build_ships_changes() {
    let d = dir();
    let p = d.path().join("a.sqlite");
    open(&p).await.close().await;
    // As if an older build had shipped another version of the Golf and a vehicle no longer shipped.
    let mut c = raw(&p).await;
    sqlx::query("UPDATE library_vehicles SET sha256 = 'old', vehicle_json = '{}' WHERE vehicle_id = 'vw-golf-2012'")
        .execute(&mut c)
        .await
        .expect("old golf");
    sqlx::query(
        "INSERT INTO library_vehicles (vehicle_id, origin, vehicle_json, sha256, retired, updated_at) \
         VALUES ('trabant-601-1964', 'shipped', ?, 'x', 0, '2020-01-01T00:00:00Z')",
    )
    .bind(
        serde_json::to_string(&recontour_engine::scenario::VehicleDef { id: "trabant-601-1964".into(), ..golf() })
            .expect("json"),
    )
    .execute(&mut c)
    .await
    .expect("old vehicle");
    c.close().await.expect("close");
    let (s, rep) = Store::open(&p, "t").await.expect("reopen");
    assert_eq!(rep.library.updated, vec!["vw-golf-2012".to_string()]);
    assert_eq!(rep.library.retired, vec!["trabant-601-1964".to_string()]);
    assert!(rep.library.added.is_empty());
    let rows = s.library_rows().await.expect("rows");
    let golf_row = rows.iter().find(|r| r.vehicle.id == "vw-golf-2012").expect("golf");
    assert_eq!(golf_row.vehicle, golf(), "the shipped version is back");
    assert!(rows.iter().find(|r| r.vehicle.id == "trabant-601-1964").expect("kept").retired, "retired, not deleted");
    assert!(s.library().await.expect("lib").get("trabant-601-1964").is_none(), "retired vehicles are not offered");
    let audit = s.audit(None).await.expect("audit");
    assert!(audit.iter().any(|e| e.action == "update" && e.entity_uuid.as_deref() == Some("vw-golf-2012")));
    assert!(audit.iter().any(|e| e.action == "retire" && e.entity_uuid.as_deref() == Some("trabant-601-1964")));
}
