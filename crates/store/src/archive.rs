//! Case archives: one ZIP file with everything a case references.
//!
//! `manifest.json` (format `recontour-case-archive/1`) holds the case, its vehicles, photo
//! records, scenario versions, runs and reports exactly as stored (JSON texts as strings, so their
//! bytes and hashes survive), the case's audit trail, and the list of blobs with their SHA-256;
//! `blobs/<sha256>` holds each photo's and report's bytes. Rows keep their uuids and timestamps,
//! so an archive imported twice is recognised and an import into a fresh store exports again to
//! the same content.
//!
//! Import reads and checks the whole archive before writing anything (format, every hash, every
//! reference, every scenario), then writes in one transaction: a damaged, foreign or half-written
//! file leaves the store as it was.

use std::collections::{BTreeMap, BTreeSet};
use std::io::{Read, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::json;
use sqlx::SqliteConnection;

use crate::audit::{Change, entry_hash};
use crate::cases::CaseRow as CaseRec;
use crate::{AuditEntry, Result, Store, StoreError, case_id, now, sha256_hex};

pub const ARCHIVE_FORMAT: &str = "recontour-case-archive/1";
/// Largest manifest read (it is text: the case and its JSON documents).
const MAX_MANIFEST_BYTES: u64 = 512 << 20;
/// Largest single blob read from an archive.
const MAX_BLOB_BYTES: u64 = 1 << 30;
/// Largest sum of an archive's blobs that an import reads: they are held in memory until the
/// transaction writes them, and a small archive of highly compressed entries can declare many
/// gigabytes (each within [`MAX_BLOB_BYTES`]), which ended in the allocator's abort, not an error.
/// A case of a hundred 12 MP photos and its reports is about 1 GB.
const MAX_ARCHIVE_CONTENT_BYTES: u64 = 4 << 30;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Manifest {
    pub format: String,
    pub exported_at: String,
    pub app_version: String,
    pub source_database: String,
    /// The exporting store's audit head (`seq:hash`), to compare with that store's log.
    pub source_audit_head: Option<String>,
    pub content: Content,
    pub audit: Vec<AuditEntry>,
}

/// Everything in the case, as stored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct Content {
    pub case: CaseRec,
    pub vehicles: Vec<VehicleRec>,
    pub photos: Vec<PhotoRec>,
    pub scenarios: Vec<ScenarioRec>,
    pub runs: Vec<RunRec>,
    pub reports: Vec<ReportRec>,
    pub blobs: Vec<BlobRec>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, sqlx::FromRow)]
#[serde(deny_unknown_fields)]
pub(crate) struct VehicleRec {
    uuid: String,
    label: String,
    library_id: Option<String>,
    library_sha256: Option<String>,
    vehicle_json: String,
    overrides_json: Option<String>,
    plate: Option<String>,
    vin: Option<String>,
    party: Option<String>,
    created_at: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, sqlx::FromRow)]
#[serde(deny_unknown_fields)]
pub(crate) struct PhotoRec {
    uuid: String,
    sha256: String,
    mime: String,
    size_bytes: i64,
    width_px: i64,
    height_px: i64,
    orientation: i64,
    exif_time: Option<String>,
    camera: Option<String>,
    original_name: String,
    imported_at: String,
    caption: String,
    vehicle_uuid: Option<String>,
    tags_json: String,
    added_at: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, sqlx::FromRow)]
#[serde(deny_unknown_fields)]
pub(crate) struct ScenarioRec {
    uuid: String,
    name: String,
    version: i64,
    scenario_json: String,
    sha256: String,
    created_at: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, sqlx::FromRow)]
#[serde(deny_unknown_fields)]
pub(crate) struct RunRec {
    uuid: String,
    scenario_uuid: String,
    model: String,
    scenario_json: String,
    scenario_sha256: String,
    engine_version: String,
    result_json: String,
    result_sha256: String,
    duration_ms: f64,
    created_at: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, sqlx::FromRow)]
#[serde(deny_unknown_fields)]
pub(crate) struct ReportRec {
    uuid: String,
    run_uuid: Option<String>,
    title: String,
    pdf_sha256: String,
    size_bytes: i64,
    created_at: String,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BlobRec {
    sha256: String,
    size: i64,
}

/// What an import did.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ImportReport {
    pub case_number: String,
    /// The case was not in this store before.
    pub new_case: bool,
    pub vehicles: usize,
    pub photos: usize,
    pub scenarios: usize,
    pub runs: usize,
    pub reports: usize,
    pub blobs: usize,
    pub audit_entries: usize,
    /// Facts of the case that differ between the archive and this store (the store's are kept).
    pub differences: Vec<String>,
}

impl ImportReport {
    /// Whether the import added anything at all.
    pub fn added_anything(&self) -> bool {
        self.new_case
            || self.vehicles + self.photos + self.scenarios + self.runs + self.reports + self.audit_entries > 0
    }
}

impl Store {
    async fn content_of(&self, conn: &mut SqliteConnection, case_number: &str) -> Result<Content> {
        let (cid, _) = case_id(conn, case_number).await?;
        let case: CaseRec = sqlx::query_as(
            "SELECT uuid, case_number, title, status, accident_date, accident_place, client, insurer_ref, court_ref, \
             expert, notes, created_at, updated_at FROM cases WHERE id = ?",
        )
        .bind(cid)
        .fetch_one(&mut *conn)
        .await?;
        let vehicles: Vec<VehicleRec> = sqlx::query_as(
            "SELECT uuid, label, library_id, library_sha256, vehicle_json, overrides_json, plate, vin, party, created_at \
             FROM case_vehicles WHERE case_id = ? ORDER BY uuid",
        )
        .bind(cid)
        .fetch_all(&mut *conn)
        .await?;
        let photos: Vec<PhotoRec> = sqlx::query_as(
            "SELECT cp.uuid, p.sha256, p.mime, p.size_bytes, p.width_px, p.height_px, p.orientation, p.exif_time, p.camera, \
             p.original_name, p.imported_at, cp.caption, v.uuid AS vehicle_uuid, cp.tags_json, cp.added_at \
             FROM case_photos cp JOIN photos p ON p.id = cp.photo_id LEFT JOIN case_vehicles v ON v.id = cp.vehicle_id \
             WHERE cp.case_id = ? ORDER BY cp.uuid",
        )
        .bind(cid)
        .fetch_all(&mut *conn)
        .await?;
        let scenarios: Vec<ScenarioRec> = sqlx::query_as(
            "SELECT uuid, name, version, scenario_json, sha256, created_at FROM scenarios WHERE case_id = ? ORDER BY uuid",
        )
        .bind(cid)
        .fetch_all(&mut *conn)
        .await?;
        let runs: Vec<RunRec> = sqlx::query_as(
            "SELECT r.uuid, s.uuid AS scenario_uuid, r.model, r.scenario_json, r.scenario_sha256, r.engine_version, \
             r.result_json, r.result_sha256, r.duration_ms, r.created_at FROM runs r JOIN scenarios s ON s.id = r.scenario_id \
             WHERE r.case_id = ? ORDER BY r.uuid",
        )
        .bind(cid)
        .fetch_all(&mut *conn)
        .await?;
        let reports: Vec<ReportRec> = sqlx::query_as(
            "SELECT p.uuid, r.uuid AS run_uuid, p.title, p.pdf_sha256, p.size_bytes, p.created_at FROM reports p \
             LEFT JOIN runs r ON r.id = p.run_id WHERE p.case_id = ? ORDER BY p.uuid",
        )
        .bind(cid)
        .fetch_all(&mut *conn)
        .await?;
        let mut shas: BTreeMap<String, i64> = BTreeMap::new();
        for p in &photos {
            shas.insert(p.sha256.clone(), p.size_bytes);
        }
        for r in &reports {
            shas.insert(r.pdf_sha256.clone(), r.size_bytes);
        }
        let blobs = shas.into_iter().map(|(sha256, size)| BlobRec { sha256, size }).collect();
        Ok(Content { case, vehicles, photos, scenarios, runs, reports, blobs })
    }

    /// Writes the case and everything it references to `path` (whole or not at all). Returns the
    /// SHA-256 of the archive file.
    pub async fn export_case(&self, case_number: &str, path: &Path) -> Result<String> {
        // The records, the audit trail and its head from one snapshot (a read transaction): read
        // one after another, a run that the app recorded in between could be in the archive
        // without its scenario, which the import then refused. The blobs they name are read
        // after it: they are content-addressed and never change or go.
        let mut snap = self.pool.begin().await?;
        let content = self.content_of(&mut snap, case_number).await?;
        let audit = self.audit_of(&mut snap, Some(&content.case.uuid)).await?;
        let head: Option<String> =
            sqlx::query_scalar("SELECT value FROM meta WHERE key = 'audit_head'").fetch_optional(&mut *snap).await?;
        snap.rollback().await?;
        let manifest = Manifest {
            format: ARCHIVE_FORMAT.into(),
            exported_at: now(),
            app_version: env!("CARGO_PKG_VERSION").into(),
            source_database: self.database_uuid.clone(),
            source_audit_head: head,
            content,
            audit,
        };
        let io = |e: std::io::Error| StoreError::Io(format!("{}: cannot write: {e}", path.display()));
        let zip_err = |e: zip::result::ZipError| StoreError::Io(format!("{}: cannot write: {e}", path.display()));
        let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let tmp = tempfile_in(dir, path)?;
        {
            let file = std::fs::File::create(&tmp).map_err(io)?;
            let mut zw = zip::ZipWriter::new(std::io::BufWriter::new(file));
            let deflate = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
            let stored = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
            zw.start_file("manifest.json", deflate).map_err(zip_err)?;
            let text = serde_json::to_vec_pretty(&manifest).map_err(|e| StoreError::Io(e.to_string()))?;
            zw.write_all(&text).map_err(io)?;
            for b in &manifest.content.blobs {
                let bytes = self.blob(&b.sha256).await?;
                zw.start_file(format!("blobs/{}", b.sha256), stored.large_file(bytes.len() as u64 >= u32::MAX as u64))
                    .map_err(zip_err)?;
                zw.write_all(&bytes).map_err(io)?;
            }
            let mut w = zw.finish().map_err(zip_err)?;
            w.flush().map_err(io)?;
            w.get_ref().sync_all().map_err(io)?;
        }
        std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            io(e)
        })?;
        let bytes = std::fs::read(path).map_err(io)?;
        Ok(sha256_hex(&bytes))
    }

    /// Imports an archive written by [`Store::export_case`]. Everything is checked first; then the
    /// case and whatever of it this store lacks are written in one transaction. Importing the
    /// same archive again adds nothing.
    pub async fn import_archive(&self, path: &Path) -> Result<ImportReport> {
        let file = path.display().to_string();
        let fail = |m: String| StoreError::Archive { file: file.clone(), message: m };
        let (manifest, blobs, archive_sha) = read_archive(path).map_err(&fail)?;
        check_manifest(&manifest, &blobs).map_err(&fail)?;
        let c = &manifest.content;
        let mut tx = self.begin().await?;
        let mut rep = ImportReport { case_number: c.case.case_number.clone(), ..ImportReport::default() };
        let by_uuid: Option<(i64, String)> = sqlx::query_as("SELECT id, case_number FROM cases WHERE uuid = ?")
            .bind(&c.case.uuid)
            .fetch_optional(&mut *tx)
            .await?;
        let cid = match by_uuid {
            Some((id, number)) => {
                let here: CaseRec = sqlx::query_as(
                    "SELECT uuid, case_number, title, status, accident_date, accident_place, client, insurer_ref, court_ref, \
                     expert, notes, created_at, updated_at FROM cases WHERE id = ?",
                )
                .bind(id)
                .fetch_one(&mut *tx)
                .await?;
                let (a, b) = (
                    serde_json::to_value(&here).unwrap_or_default(),
                    serde_json::to_value(&c.case).unwrap_or_default(),
                );
                if let (Some(a), Some(b)) = (a.as_object(), b.as_object()) {
                    for (k, v) in b {
                        if a.get(k) != Some(v) && k != "updated_at" {
                            rep.differences.push(format!(
                                "{k}: here {}, in the archive {v}",
                                a.get(k).cloned().unwrap_or_default()
                            ));
                        }
                    }
                }
                rep.case_number = number;
                id
            }
            None => {
                let clash: Option<String> = sqlx::query_scalar("SELECT uuid FROM cases WHERE case_number = ?")
                    .bind(&c.case.case_number)
                    .fetch_optional(&mut *tx)
                    .await?;
                if clash.is_some() {
                    return Err(fail(format!(
                        "this store already has a different case numbered '{}' (another case, not an earlier copy of this one)",
                        c.case.case_number
                    )));
                }
                let k = &c.case;
                sqlx::query(
                    "INSERT INTO cases (uuid, case_number, title, status, accident_date, accident_place, client, insurer_ref, \
                     court_ref, expert, notes, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                )
                .bind(&k.uuid)
                .bind(&k.case_number)
                .bind(&k.title)
                .bind(&k.status)
                .bind(&k.accident_date)
                .bind(&k.accident_place)
                .bind(&k.client)
                .bind(&k.insurer_ref)
                .bind(&k.court_ref)
                .bind(&k.expert)
                .bind(&k.notes)
                .bind(&k.created_at)
                .bind(&k.updated_at)
                .execute(&mut *tx)
                .await?;
                rep.new_case = true;
                sqlx::query_scalar("SELECT id FROM cases WHERE uuid = ?").bind(&k.uuid).fetch_one(&mut *tx).await?
            }
        };
        for b in &c.blobs {
            let bytes = &blobs[&b.sha256];
            let done =
                sqlx::query("INSERT INTO blobs (sha256, size, bytes) VALUES (?, ?, ?) ON CONFLICT (sha256) DO NOTHING")
                    .bind(&b.sha256)
                    .bind(b.size)
                    .bind(bytes.as_slice())
                    .execute(&mut *tx)
                    .await?;
            rep.blobs += done.rows_affected() as usize;
        }
        for v in &c.vehicles {
            let done = sqlx::query(
                "INSERT INTO case_vehicles (uuid, case_id, label, library_id, library_sha256, vehicle_json, overrides_json, \
                 plate, vin, party, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (uuid) DO NOTHING",
            )
            .bind(&v.uuid)
            .bind(cid)
            .bind(&v.label)
            .bind(&v.library_id)
            .bind(&v.library_sha256)
            .bind(&v.vehicle_json)
            .bind(&v.overrides_json)
            .bind(&v.plate)
            .bind(&v.vin)
            .bind(&v.party)
            .bind(&v.created_at)
            .execute(&mut *tx)
            .await
            .map_err(|e| fail(format!("vehicle '{}' cannot be added: {e}", v.label)))?;
            if done.rows_affected() == 0 {
                owned_here(&mut tx, Table::Vehicles, &v.uuid, cid, None)
                    .await
                    .map_err(|m| fail(format!("vehicle '{}': {m}", v.label)))?;
            }
            rep.vehicles += done.rows_affected() as usize;
        }
        for p in &c.photos {
            sqlx::query(
                "INSERT INTO photos (sha256, mime, size_bytes, width_px, height_px, orientation, exif_time, camera, \
                 original_name, imported_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (sha256) DO NOTHING",
            )
            .bind(&p.sha256)
            .bind(&p.mime)
            .bind(p.size_bytes)
            .bind(p.width_px)
            .bind(p.height_px)
            .bind(p.orientation)
            .bind(&p.exif_time)
            .bind(&p.camera)
            .bind(&p.original_name)
            .bind(&p.imported_at)
            .execute(&mut *tx)
            .await?;
            let done = sqlx::query(
                "INSERT INTO case_photos (uuid, case_id, photo_id, caption, vehicle_id, tags_json, added_at) \
                 SELECT ?, ?, p.id, ?, (SELECT id FROM case_vehicles WHERE uuid = ? AND case_id = ?), ?, ? FROM photos p \
                 WHERE p.sha256 = ? ON CONFLICT DO NOTHING",
            )
            .bind(&p.uuid)
            .bind(cid)
            .bind(&p.caption)
            .bind(&p.vehicle_uuid)
            .bind(cid)
            .bind(&p.tags_json)
            .bind(&p.added_at)
            .bind(&p.sha256)
            .execute(&mut *tx)
            .await?;
            if done.rows_affected() == 0 {
                owned_here(&mut tx, Table::Photos, &p.uuid, cid, Some(&p.sha256))
                    .await
                    .map_err(|m| fail(format!("photo {}: {m}", p.original_name)))?;
            }
            rep.photos += done.rows_affected() as usize;
        }
        for s in &c.scenarios {
            let done = sqlx::query(
                "INSERT INTO scenarios (uuid, case_id, name, version, scenario_json, sha256, created_at) \
                 VALUES (?, ?, ?, ?, ?, ?, ?) ON CONFLICT (uuid) DO NOTHING",
            )
            .bind(&s.uuid)
            .bind(cid)
            .bind(&s.name)
            .bind(s.version)
            .bind(&s.scenario_json)
            .bind(&s.sha256)
            .bind(&s.created_at)
            .execute(&mut *tx)
            .await
            .map_err(|e| fail(format!("scenario '{}' version {} cannot be added: {e}", s.name, s.version)))?;
            if done.rows_affected() == 0 {
                owned_here(&mut tx, Table::Scenarios, &s.uuid, cid, None)
                    .await
                    .map_err(|m| fail(format!("scenario '{}' version {}: {m}", s.name, s.version)))?;
            }
            rep.scenarios += done.rows_affected() as usize;
        }
        for r in &c.runs {
            let done = sqlx::query(
                "INSERT INTO runs (uuid, case_id, scenario_id, model, scenario_json, scenario_sha256, engine_version, \
                 result_json, result_sha256, duration_ms, created_at) \
                 SELECT ?, ?, s.id, ?, ?, ?, ?, ?, ?, ?, ? FROM scenarios s WHERE s.uuid = ? AND s.case_id = ? \
                 ON CONFLICT DO NOTHING",
            )
            .bind(&r.uuid)
            .bind(cid)
            .bind(&r.model)
            .bind(&r.scenario_json)
            .bind(&r.scenario_sha256)
            .bind(&r.engine_version)
            .bind(&r.result_json)
            .bind(&r.result_sha256)
            .bind(r.duration_ms)
            .bind(&r.created_at)
            .bind(&r.scenario_uuid)
            .bind(cid)
            .execute(&mut *tx)
            .await?;
            if done.rows_affected() == 0 {
                owned_here(&mut tx, Table::Runs, &r.uuid, cid, None)
                    .await
                    .map_err(|m| fail(format!("run {}: {m}", r.uuid)))?;
            }
            rep.runs += done.rows_affected() as usize;
        }
        for r in &c.reports {
            let done = sqlx::query(
                "INSERT INTO reports (uuid, case_id, run_id, title, pdf_sha256, size_bytes, created_at) \
                 VALUES (?, ?, (SELECT id FROM runs WHERE uuid = ? AND case_id = ?), ?, ?, ?, ?) ON CONFLICT (uuid) DO NOTHING",
            )
            .bind(&r.uuid)
            .bind(cid)
            .bind(&r.run_uuid)
            .bind(cid)
            .bind(&r.title)
            .bind(&r.pdf_sha256)
            .bind(r.size_bytes)
            .bind(&r.created_at)
            .execute(&mut *tx)
            .await?;
            if done.rows_affected() == 0 {
                owned_here(&mut tx, Table::Reports, &r.uuid, cid, None)
                    .await
                    .map_err(|m| fail(format!("report '{}': {m}", r.title)))?;
            }
            rep.reports += done.rows_affected() as usize;
        }
        for a in manifest.audit.iter().filter(|a| a.source != self.database_uuid) {
            let done = sqlx::query(
                "INSERT INTO imported_audit (source, seq, at, actor, action, entity, entity_uuid, case_uuid, detail_json, \
                 prev_hash, hash) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (source, seq) DO NOTHING",
            )
            .bind(&a.source)
            .bind(a.seq)
            .bind(&a.at)
            .bind(&a.actor)
            .bind(&a.action)
            .bind(&a.entity)
            .bind(&a.entity_uuid)
            .bind(&a.case_uuid)
            .bind(a.detail.to_string())
            .bind(&a.prev_hash)
            .bind(&a.hash)
            .execute(&mut *tx)
            .await?;
            rep.audit_entries += done.rows_affected() as usize;
        }
        if !rep.added_anything() {
            return Ok(rep);
        }
        self.log(
            &mut tx,
            Change {
                action: "import",
                entity: "case",
                entity_uuid: Some(&c.case.uuid),
                case_uuid: Some(&c.case.uuid),
                detail: json!({ "archive_sha256": archive_sha, "source_database": manifest.source_database,
                                "source_audit_head": manifest.source_audit_head, "new_case": rep.new_case,
                                "vehicles": rep.vehicles, "photos": rep.photos, "scenarios": rep.scenarios,
                                "runs": rep.runs, "reports": rep.reports, "audit_entries": rep.audit_entries }),
            },
        )
        .await?;
        self.commit(tx).await?;
        Ok(rep)
    }
}

/// The tables of a case's records, for [`owned_here`].
#[derive(Clone, Copy)]
enum Table {
    Vehicles,
    Photos,
    Scenarios,
    Runs,
    Reports,
}

/// Whether the row of `table` with `uuid`, which an import did not add, is this case's (`cid`):
/// an earlier import of the same case brought it. A row of another case with the archive's uuid
/// (uuids are random, so only an altered archive has one) would otherwise be skipped as present,
/// and this case's photos, runs and reports would point at that case's rows; a row that is not
/// there at all means that what it refers to was not added. A photo is also present when this
/// case holds the same picture under another uuid (two copies of the case each imported it).
async fn owned_here(
    tx: &mut sqlx::SqliteConnection,
    table: Table,
    uuid: &str,
    cid: i64,
    photo_sha256: Option<&str>,
) -> std::result::Result<(), String> {
    let sql = match table {
        Table::Vehicles => "SELECT case_id FROM case_vehicles WHERE uuid = ?",
        Table::Photos => "SELECT case_id FROM case_photos WHERE uuid = ?",
        Table::Scenarios => "SELECT case_id FROM scenarios WHERE uuid = ?",
        Table::Runs => "SELECT case_id FROM runs WHERE uuid = ?",
        Table::Reports => "SELECT case_id FROM reports WHERE uuid = ?",
    };
    let owner: Option<i64> = sqlx::query_scalar(sql)
        .bind(uuid)
        .fetch_optional(&mut *tx)
        .await
        .map_err(|e| format!("cannot be checked: {e}"))?;
    let same_picture = match (owner, photo_sha256) {
        (None, Some(sha)) => sqlx::query_scalar::<_, i64>(
            "SELECT 1 FROM case_photos cp JOIN photos p ON p.id = cp.photo_id WHERE cp.case_id = ? AND p.sha256 = ?",
        )
        .bind(cid)
        .bind(sha)
        .fetch_optional(&mut *tx)
        .await
        .map_err(|e| format!("cannot be checked: {e}"))?
        .is_some(),
        _ => false,
    };
    match owner {
        Some(c) if c == cid => Ok(()),
        Some(_) => Err(format!(
            "its identifier {uuid} belongs to another case in this store (the archive was altered, or built from \
             another case's records)"
        )),
        None if same_picture => Ok(()),
        None => Err("it was not added (what it refers to is not this case's)".to_string()),
    }
}

/// A temporary file beside `path`, removed by the caller on failure.
fn tempfile_in(dir: &Path, path: &Path) -> Result<std::path::PathBuf> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "archive".into());
    Ok(dir.join(format!(".{name}.tmp-{}", std::process::id())))
}

/// An archive read into memory: its manifest, its blobs by hash, and the file's own SHA-256.
type ReadArchive = (Manifest, BTreeMap<String, Vec<u8>>, String);

/// Reads the manifest and every blob, checking each blob's hash. Errors are messages for the user.
fn read_archive(path: &Path) -> std::result::Result<ReadArchive, String> {
    let len = std::fs::metadata(path).map_err(|e| format!("cannot read: {e}"))?.len();
    if len > MAX_ARCHIVE_CONTENT_BYTES + MAX_MANIFEST_BYTES {
        return Err(format!(
            "the file is {:.1} GB, more than this program imports at once ({} GB)",
            len as f64 / 1e9,
            MAX_ARCHIVE_CONTENT_BYTES >> 30
        ));
    }
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read: {e}"))?;
    let archive_sha = sha256_hex(&bytes);
    if !bytes.starts_with(b"PK\x03\x04") {
        return Err("not a Recontour case archive (not a ZIP file)".into());
    }
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(&bytes[..]))
        .map_err(|e| format!("not a readable case archive (damaged ZIP: {e})"))?;
    let mut manifest_text = Vec::new();
    {
        let mut m = zip
            .by_name("manifest.json")
            .map_err(|_| "not a Recontour case archive: it has no manifest.json".to_string())?;
        if m.size() > MAX_MANIFEST_BYTES {
            return Err(format!("the manifest is {} MB, more than this program reads", m.size() >> 20));
        }
        m.by_ref()
            .take(MAX_MANIFEST_BYTES + 1)
            .read_to_end(&mut manifest_text)
            .map_err(|e| format!("the manifest is damaged: {e}"))?;
    }
    let value: serde_json::Value =
        serde_json::from_slice(&manifest_text).map_err(|e| format!("the manifest is not valid JSON: {e}"))?;
    match value.get("format").and_then(|f| f.as_str()) {
        Some(f) if f == ARCHIVE_FORMAT => {}
        Some(f) => return Err(format!("unknown archive format '{f}' (this program reads {ARCHIVE_FORMAT})")),
        None => return Err("not a Recontour case archive: its manifest has no format".into()),
    }
    let manifest: Manifest =
        serde_json::from_value(value).map_err(|e| format!("the manifest does not hold together: {e}"))?;
    let declared = manifest.content.blobs.iter().fold(0u64, |a, b| a.saturating_add(b.size.max(0) as u64));
    if declared > MAX_ARCHIVE_CONTENT_BYTES {
        return Err(format!(
            "its photos and reports come to {:.1} GB, more than this program imports at once ({} GB)",
            declared as f64 / 1e9,
            MAX_ARCHIVE_CONTENT_BYTES >> 30
        ));
    }
    let mut blobs = BTreeMap::new();
    for b in &manifest.content.blobs {
        let mut f = zip
            .by_name(&format!("blobs/{}", b.sha256))
            .map_err(|_| format!("the archive lacks the bytes of {} (listed in its manifest)", b.sha256))?;
        if f.size() > MAX_BLOB_BYTES || f.size() != b.size as u64 {
            return Err(format!("blob {}: {} bytes, the manifest says {}", b.sha256, f.size(), b.size));
        }
        let mut data = Vec::with_capacity(f.size() as usize);
        f.read_to_end(&mut data).map_err(|e| format!("blob {} is damaged: {e}", b.sha256))?;
        if sha256_hex(&data) != b.sha256 {
            return Err(format!("blob {}: its bytes do not match their SHA-256 (damaged or altered)", b.sha256));
        }
        blobs.insert(b.sha256.clone(), data);
    }
    Ok((manifest, blobs, archive_sha))
}

/// Everything the database will not check for us: hashes of the JSON texts, references between
/// records, valid scenarios and vehicles, the audit entries' own hashes.
fn check_manifest(m: &Manifest, blobs: &BTreeMap<String, Vec<u8>>) -> std::result::Result<(), String> {
    let c = &m.content;
    let status: crate::CaseStatus = c.case.status.parse().map_err(|e: String| format!("case: {e}"))?;
    if status.as_str() != c.case.status {
        return Err(format!(
            "case: status '{}' is not written as this program writes it ('{}')",
            c.case.status,
            status.as_str()
        ));
    }
    // Identifiers are uuids: the store and the app take them as such (and cut them for titles).
    let uuid = |what: String, u: &str| {
        uuid::Uuid::parse_str(u).map(|_| ()).map_err(|_| format!("{what}: '{u}' is not a uuid"))
    };
    uuid("case".into(), &c.case.uuid)?;
    for v in &c.vehicles {
        uuid(format!("vehicle '{}'", v.label), &v.uuid)?;
    }
    for p in &c.photos {
        uuid(format!("photo {}", p.original_name), &p.uuid)?;
    }
    for s in &c.scenarios {
        uuid(format!("scenario '{}' version {}", s.name, s.version), &s.uuid)?;
    }
    for r in &c.runs {
        uuid(format!("run {}", r.uuid), &r.uuid)?;
    }
    for r in &c.reports {
        uuid(format!("report '{}'", r.title), &r.uuid)?;
    }
    crate::cases::check_fields(
        &c.case.case_number,
        &crate::CaseFields {
            title: c.case.title.clone(),
            status,
            accident_date: c.case.accident_date.clone(),
            notes: c.case.notes.clone(),
            ..Default::default()
        },
    )
    .map_err(|e| e.to_string())?;
    let vehicles: BTreeSet<&str> = c.vehicles.iter().map(|v| v.uuid.as_str()).collect();
    for v in &c.vehicles {
        let def: recontour_engine::scenario::VehicleDef =
            serde_json::from_str(&v.vehicle_json).map_err(|e| format!("vehicle '{}': {e}", v.label))?;
        if let Some(e) = recontour_engine::scenario::validate_vehicle(&def, "vehicle").first() {
            return Err(format!("vehicle '{}': {e}", v.label));
        }
        // The case is read back with them (an unreadable one made the whole case unreadable).
        if let Some(o) = &v.overrides_json {
            serde_json::from_str::<recontour_engine::scenario::Overrides>(o)
                .map_err(|e| format!("vehicle '{}': its overrides cannot be read: {e}", v.label))?;
        }
    }
    // A record's size must be its bytes' (the next export writes the size the record says).
    let sized = |what: String, sha: &str, size: i64| match blobs.get(sha) {
        None => Err(format!("{what}: its bytes are not in the archive")),
        Some(b) if b.len() as i64 != size => {
            Err(format!("{what}: the record says {size} bytes, its bytes in the archive are {}", b.len()))
        }
        Some(_) => Ok(()),
    };
    for p in &c.photos {
        sized(format!("photo {}", p.original_name), &p.sha256, p.size_bytes)?;
        serde_json::from_str::<Vec<String>>(&p.tags_json)
            .map_err(|e| format!("photo {}: its tags cannot be read: {e}", p.original_name))?;
        if let Some(v) = &p.vehicle_uuid
            && !vehicles.contains(v.as_str())
        {
            return Err(format!("photo {} names a vehicle that is not in the archive", p.original_name));
        }
    }
    let scenarios: BTreeSet<&str> = c.scenarios.iter().map(|s| s.uuid.as_str()).collect();
    for s in &c.scenarios {
        if sha256_hex(s.scenario_json.as_bytes()) != s.sha256 {
            return Err(format!("scenario '{}' version {}: its text does not match its SHA-256", s.name, s.version));
        }
        recontour_engine::json::parse_scenario(&s.scenario_json)
            .map_err(|e| format!("scenario '{}' version {}: {}", s.name, s.version, e[0]))?;
    }
    let runs: BTreeSet<&str> = c.runs.iter().map(|r| r.uuid.as_str()).collect();
    for r in &c.runs {
        if !scenarios.contains(r.scenario_uuid.as_str()) {
            return Err(format!("run {} names a scenario that is not in the archive", r.uuid));
        }
        if sha256_hex(r.scenario_json.as_bytes()) != r.scenario_sha256
            || sha256_hex(r.result_json.as_bytes()) != r.result_sha256
        {
            return Err(format!("run {}: its scenario or result does not match its SHA-256", r.uuid));
        }
    }
    for r in &c.reports {
        sized(format!("report '{}' (its PDF)", r.title), &r.pdf_sha256, r.size_bytes)?;
        if let Some(u) = &r.run_uuid
            && !runs.contains(u.as_str())
        {
            return Err(format!("report '{}' names a run that is not in the archive", r.title));
        }
    }
    for a in &m.audit {
        let h = entry_hash(
            &a.prev_hash,
            a.seq,
            &a.at,
            &a.actor,
            &a.action,
            &a.entity,
            a.entity_uuid.as_deref(),
            a.case_uuid.as_deref(),
            &a.detail.to_string(),
        );
        if h != a.hash {
            return Err(format!("audit entry {} of {}: its content does not match its hash", a.seq, a.source));
        }
    }
    Ok(())
}
