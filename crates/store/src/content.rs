//! What a case holds: vehicles, photos (and the content-addressed bytes behind them and behind
//! reports), scenario versions, runs and reports.

use serde_json::json;
use sqlx::SqliteConnection;

use crate::audit::Change;
use crate::{
    CasePhoto, CaseVehicle, NewPhoto, NewRun, NewVehicle, PhotoImport, Report, Result, Run, ScenarioVersion, Store,
    StoreError, case_id, new_uuid, now, sha256_hex, touch_case,
};

#[derive(sqlx::FromRow)]
struct VehicleRow {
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

impl VehicleRow {
    fn vehicle(self) -> Result<CaseVehicle> {
        let bad = |what: &str, e: serde_json::Error| {
            StoreError::Invalid(format!(
                "stored vehicle {} ({}): its {what} cannot be read: {e}",
                self.label, self.uuid
            ))
        };
        Ok(CaseVehicle {
            vehicle: serde_json::from_str(&self.vehicle_json).map_err(|e| bad("vehicle", e))?,
            overrides: match &self.overrides_json {
                Some(o) => Some(serde_json::from_str(o).map_err(|e| bad("overrides", e))?),
                None => None,
            },
            uuid: self.uuid,
            label: self.label,
            library_id: self.library_id,
            library_sha256: self.library_sha256,
            plate: self.plate,
            vin: self.vin,
            party: self.party,
            created_at: self.created_at,
        })
    }
}

#[derive(sqlx::FromRow)]
struct PhotoRow {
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
    vehicle_label: Option<String>,
    tags_json: String,
    added_at: String,
}

impl PhotoRow {
    fn photo(self) -> CasePhoto {
        CasePhoto {
            tags: serde_json::from_str(&self.tags_json).unwrap_or_default(),
            uuid: self.uuid,
            sha256: self.sha256,
            mime: self.mime,
            size_bytes: self.size_bytes,
            width_px: self.width_px,
            height_px: self.height_px,
            orientation: self.orientation,
            exif_time: self.exif_time,
            camera: self.camera,
            original_name: self.original_name,
            imported_at: self.imported_at,
            caption: self.caption,
            vehicle_label: self.vehicle_label,
            added_at: self.added_at,
        }
    }
}

const PHOTO_SELECT: &str = "SELECT cp.uuid, p.sha256, p.mime, p.size_bytes, p.width_px, p.height_px, p.orientation, \
    p.exif_time, p.camera, p.original_name, p.imported_at, cp.caption, v.label AS vehicle_label, cp.tags_json, cp.added_at \
    FROM case_photos cp JOIN photos p ON p.id = cp.photo_id LEFT JOIN case_vehicles v ON v.id = cp.vehicle_id \
    JOIN cases c ON c.id = cp.case_id";

const RUN_SELECT: &str = "SELECT r.uuid, s.uuid AS scenario_uuid, s.name AS scenario_name, s.version AS scenario_version, \
    r.model, r.scenario_sha256, r.engine_version, r.result_sha256, r.duration_ms, r.created_at \
    FROM runs r JOIN scenarios s ON s.id = r.scenario_id JOIN cases c ON c.id = r.case_id";

const REPORT_SELECT: &str = "SELECT p.uuid, r.uuid AS run_uuid, p.title, p.pdf_sha256, p.size_bytes, p.created_at \
    FROM reports p LEFT JOIN runs r ON r.id = p.run_id JOIN cases c ON c.id = p.case_id";

/// Stores bytes under their hash (once), inside the caller's transaction.
pub(crate) async fn put_blob(conn: &mut SqliteConnection, bytes: &[u8]) -> Result<String> {
    let sha = sha256_hex(bytes);
    sqlx::query("INSERT INTO blobs (sha256, size, bytes) VALUES (?, ?, ?) ON CONFLICT (sha256) DO NOTHING")
        .bind(&sha)
        .bind(bytes.len() as i64)
        .bind(bytes)
        .execute(conn)
        .await?;
    Ok(sha)
}

impl Store {
    /// Adds a vehicle to a case under a label unique in the case (`A`, `B`, …). The snapshot is
    /// checked as the engine would check it.
    pub async fn add_vehicle(&self, case_number: &str, v: &NewVehicle) -> Result<CaseVehicle> {
        if v.label.trim().is_empty() {
            return Err(StoreError::Invalid(format!("case '{case_number}': a vehicle needs a label")));
        }
        let errs = recontour_engine::scenario::validate_vehicle(&v.vehicle, "vehicle");
        if let Some(e) = errs.first() {
            return Err(StoreError::Invalid(format!("case '{case_number}', vehicle '{}': {e}", v.label)));
        }
        if let Some(o) = &v.overrides {
            let with = v.vehicle.with_overrides(o);
            if let Some(e) = recontour_engine::scenario::validate_vehicle(&with, "vehicle (with overrides)").first() {
                return Err(StoreError::Invalid(format!("case '{case_number}', vehicle '{}': {e}", v.label)));
            }
        }
        let mut tx = self.begin().await?;
        let (cid, case_uuid) = case_id(&mut tx, case_number).await?;
        let taken: Option<i64> = sqlx::query_scalar("SELECT id FROM case_vehicles WHERE case_id = ? AND label = ?")
            .bind(cid)
            .bind(&v.label)
            .fetch_optional(&mut *tx)
            .await?;
        if taken.is_some() {
            return Err(StoreError::Invalid(format!(
                "case '{case_number}' already has a vehicle labelled '{}'",
                v.label
            )));
        }
        let (uuid, t) = (new_uuid(), now());
        let vehicle_json = serde_json::to_string(&v.vehicle).map_err(|e| StoreError::Invalid(e.to_string()))?;
        let overrides_json = v
            .overrides
            .as_ref()
            .map(serde_json::to_string)
            .transpose()
            .map_err(|e| StoreError::Invalid(e.to_string()))?;
        sqlx::query(
            "INSERT INTO case_vehicles (uuid, case_id, label, library_id, library_sha256, vehicle_json, overrides_json, \
             plate, vin, party, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(&uuid)
        .bind(cid)
        .bind(&v.label)
        .bind(&v.library_id)
        .bind(&v.library_sha256)
        .bind(&vehicle_json)
        .bind(&overrides_json)
        .bind(&v.plate)
        .bind(&v.vin)
        .bind(&v.party)
        .bind(&t)
        .execute(&mut *tx)
        .await?;
        self.log(&mut tx, Change { action: "add", entity: "vehicle", entity_uuid: Some(&uuid), case_uuid: Some(&case_uuid), detail: json!({ "label": v.label, "vehicle_id": v.vehicle.id, "library_id": v.library_id,
                                "library_sha256": v.library_sha256, "overrides": v.overrides, "plate": v.plate,
                                "vin": v.vin, "party": v.party, "vehicle_sha256": sha256_hex(vehicle_json.as_bytes()) }) }).await?;
        touch_case(&mut tx, cid).await?;
        self.commit(tx).await?;
        self.vehicles_of(&mut *self.pool.acquire().await?, &case_uuid)
            .await?
            .into_iter()
            .find(|x| x.uuid == uuid)
            .ok_or_else(|| StoreError::Invalid("the vehicle vanished after it was added".into()))
    }

    pub(crate) async fn vehicles_of(&self, conn: &mut SqliteConnection, case_uuid: &str) -> Result<Vec<CaseVehicle>> {
        let rows: Vec<VehicleRow> = sqlx::query_as(
            "SELECT v.uuid, v.label, v.library_id, v.library_sha256, v.vehicle_json, v.overrides_json, v.plate, v.vin, \
             v.party, v.created_at FROM case_vehicles v JOIN cases c ON c.id = v.case_id WHERE c.uuid = ? ORDER BY v.label",
        )
        .bind(case_uuid)
        .fetch_all(conn)
        .await?;
        rows.into_iter().map(VehicleRow::vehicle).collect()
    }

    /// Imports a photo into a case. The bytes are stored once whatever the number of cases using
    /// them; importing the same bytes into the same case again returns the existing link.
    pub async fn import_photo(&self, case_number: &str, p: &NewPhoto<'_>) -> Result<PhotoImport> {
        let mut done = self.import_photos(case_number, std::slice::from_ref(p)).await?;
        done.pop().ok_or_else(|| StoreError::Invalid("no photo was imported".into()))
    }

    /// Imports `photos` into a case as [`Store::import_photo`] does each, in one transaction: all
    /// of them or, on an error, none (an overlay's top view and its view on the photo belong
    /// together; saved one by one, a failure of the second left the first in the case).
    pub async fn import_photos(&self, case_number: &str, photos: &[NewPhoto<'_>]) -> Result<Vec<PhotoImport>> {
        if let Some(p) = photos.iter().find(|p| p.bytes.is_empty()) {
            return Err(StoreError::Invalid(format!("case '{case_number}': {} is empty", p.original_name)));
        }
        let mut tx = self.begin().await?;
        let (cid, case_uuid) = case_id(&mut tx, case_number).await?;
        let mut out = Vec::with_capacity(photos.len());
        for p in photos {
            out.push(self.add_photo(&mut tx, case_number, cid, &case_uuid, p).await?);
        }
        if out.iter().any(|i| !i.already_in_case) {
            touch_case(&mut tx, cid).await?;
        }
        self.commit(tx).await?;
        Ok(out)
    }

    async fn add_photo(
        &self,
        tx: &mut SqliteConnection,
        case_number: &str,
        cid: i64,
        case_uuid: &str,
        p: &NewPhoto<'_>,
    ) -> Result<PhotoImport> {
        let vehicle_id: Option<i64> = match &p.vehicle_label {
            Some(l) => Some(
                sqlx::query_scalar("SELECT id FROM case_vehicles WHERE case_id = ? AND label = ?")
                    .bind(cid)
                    .bind(l)
                    .fetch_optional(&mut *tx)
                    .await?
                    .ok_or_else(|| StoreError::NotFound { case: case_number.into(), what: "vehicle", id: l.clone() })?,
            ),
            None => None,
        };
        let sha = put_blob(tx, p.bytes).await?;
        let t = now();
        sqlx::query(
            "INSERT INTO photos (sha256, mime, size_bytes, width_px, height_px, orientation, exif_time, camera, \
             original_name, imported_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (sha256) DO NOTHING",
        )
        .bind(&sha)
        .bind(&p.meta.mime)
        .bind(p.bytes.len() as i64)
        .bind(i64::from(p.meta.width_px))
        .bind(i64::from(p.meta.height_px))
        .bind(i64::from(p.meta.orientation))
        .bind(&p.meta.exif_time)
        .bind(&p.meta.camera)
        .bind(&p.original_name)
        .bind(&t)
        .execute(&mut *tx)
        .await?;
        let photo_id: i64 =
            sqlx::query_scalar("SELECT id FROM photos WHERE sha256 = ?").bind(&sha).fetch_one(&mut *tx).await?;
        let existing: Option<String> =
            sqlx::query_scalar("SELECT uuid FROM case_photos WHERE case_id = ? AND photo_id = ?")
                .bind(cid)
                .bind(photo_id)
                .fetch_optional(&mut *tx)
                .await?;
        let (uuid, already) = match existing {
            Some(u) => (u, true),
            None => {
                let uuid = new_uuid();
                let tags = serde_json::to_string(&p.tags).map_err(|e| StoreError::Invalid(e.to_string()))?;
                sqlx::query(
                    "INSERT INTO case_photos (uuid, case_id, photo_id, caption, vehicle_id, tags_json, added_at) \
                     VALUES (?, ?, ?, ?, ?, ?, ?)",
                )
                .bind(&uuid)
                .bind(cid)
                .bind(photo_id)
                .bind(&p.caption)
                .bind(vehicle_id)
                .bind(&tags)
                .bind(&t)
                .execute(&mut *tx)
                .await?;
                self.log(
                    tx,
                    Change {
                        action: "import",
                        entity: "photo",
                        entity_uuid: Some(&uuid),
                        case_uuid: Some(case_uuid),
                        detail: json!({ "sha256": sha, "original_name": p.original_name, "size_bytes": p.bytes.len(),
                                        "mime": p.meta.mime, "caption": p.caption, "vehicle": p.vehicle_label,
                                        "tags": p.tags }),
                    },
                )
                .await?;
                (uuid, false)
            }
        };
        let photo: CasePhoto =
            sqlx::query_as::<_, PhotoRow>(sqlx::AssertSqlSafe(format!("{PHOTO_SELECT} WHERE cp.uuid = ?")))
                .bind(&uuid)
                .fetch_one(&mut *tx)
                .await?
                .photo();
        Ok(PhotoImport { photo, already_in_case: already })
    }

    pub(crate) async fn photos_of(&self, conn: &mut SqliteConnection, case_uuid: &str) -> Result<Vec<CasePhoto>> {
        let rows: Vec<PhotoRow> = sqlx::query_as(sqlx::AssertSqlSafe(format!(
            "{PHOTO_SELECT} WHERE c.uuid = ? ORDER BY cp.added_at, cp.uuid"
        )))
        .bind(case_uuid)
        .fetch_all(conn)
        .await?;
        Ok(rows.into_iter().map(PhotoRow::photo).collect())
    }

    /// Stored bytes (a photo's or a report's), checked against their hash.
    pub async fn blob(&self, sha256: &str) -> Result<Vec<u8>> {
        let bytes: Option<Vec<u8>> = sqlx::query_scalar("SELECT bytes FROM blobs WHERE sha256 = ?")
            .bind(sha256)
            .fetch_optional(&self.pool)
            .await?;
        let bytes = bytes.ok_or_else(|| StoreError::Invalid(format!("no stored bytes with SHA-256 {sha256}")))?;
        if sha256_hex(&bytes) != sha256 {
            return Err(StoreError::Tampered { what: "stored bytes", sha256: sha256.to_string() });
        }
        Ok(bytes)
    }

    /// Saves a scenario under `name` in a case: a new version when it differs from the latest one,
    /// the latest one when it does not. The text must be a valid `recontour-scenario/1` and is
    /// stored exactly as given.
    pub async fn save_scenario(
        &self,
        case_number: &str,
        name: &str,
        scenario_json: &str,
    ) -> Result<(ScenarioVersion, bool)> {
        if name.trim().is_empty() {
            return Err(StoreError::Invalid(format!("case '{case_number}': a scenario needs a name")));
        }
        recontour_engine::json::parse_scenario(scenario_json).map_err(|e| {
            StoreError::Invalid(format!(
                "case '{case_number}', scenario '{name}': {}",
                e.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; ")
            ))
        })?;
        let sha = sha256_hex(scenario_json.as_bytes());
        let mut tx = self.begin().await?;
        let (cid, case_uuid) = case_id(&mut tx, case_number).await?;
        let latest: Option<ScenarioVersion> = sqlx::query_as(
            "SELECT uuid, name, version, sha256, created_at FROM scenarios WHERE case_id = ? AND name = ? \
             ORDER BY version DESC LIMIT 1",
        )
        .bind(cid)
        .bind(name)
        .fetch_optional(&mut *tx)
        .await?;
        if let Some(l) = &latest
            && l.sha256 == sha
        {
            return Ok((l.clone(), false));
        }
        let version = latest.map(|l| l.version + 1).unwrap_or(1);
        let (uuid, t) = (new_uuid(), now());
        sqlx::query(
            "INSERT INTO scenarios (uuid, case_id, name, version, scenario_json, sha256, created_at) VALUES (?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(&uuid)
        .bind(cid)
        .bind(name)
        .bind(version)
        .bind(scenario_json)
        .bind(&sha)
        .bind(&t)
        .execute(&mut *tx)
        .await?;
        self.log(
            &mut tx,
            Change {
                action: "save",
                entity: "scenario",
                entity_uuid: Some(&uuid),
                case_uuid: Some(&case_uuid),
                detail: json!({ "name": name, "version": version, "sha256": sha }),
            },
        )
        .await?;
        touch_case(&mut tx, cid).await?;
        self.commit(tx).await?;
        Ok((ScenarioVersion { uuid, name: name.into(), version, sha256: sha, created_at: t }, true))
    }

    pub(crate) async fn scenarios_of(
        &self,
        conn: &mut SqliteConnection,
        case_uuid: &str,
    ) -> Result<Vec<ScenarioVersion>> {
        Ok(sqlx::query_as(
            "SELECT s.uuid, s.name, s.version, s.sha256, s.created_at FROM scenarios s JOIN cases c ON c.id = s.case_id \
             WHERE c.uuid = ? ORDER BY s.name, s.version",
        )
        .bind(case_uuid)
        .fetch_all(conn)
        .await?)
    }

    /// A scenario version's text; `version` `None` is the latest.
    pub async fn scenario_json(
        &self,
        case_number: &str,
        name: &str,
        version: Option<i64>,
    ) -> Result<(ScenarioVersion, String)> {
        let mut conn = self.pool.acquire().await?;
        let (cid, _) = case_id(&mut conn, case_number).await?;
        let row: Option<(String, String, i64, String, String, String)> = sqlx::query_as(
            "SELECT uuid, name, version, sha256, created_at, scenario_json FROM scenarios WHERE case_id = ? AND name = ? \
             AND (?3 IS NULL OR version = ?3) ORDER BY version DESC LIMIT 1",
        )
        .bind(cid)
        .bind(name)
        .bind(version)
        .fetch_optional(&mut *conn)
        .await?;
        let (uuid, name, version, sha256, created_at, json) = row.ok_or_else(|| StoreError::NotFound {
            case: case_number.into(),
            what: "scenario",
            id: match version {
                Some(v) => format!("{name} version {v}"),
                None => name.to_string(),
            },
        })?;
        if sha256_hex(json.as_bytes()) != sha256 {
            return Err(StoreError::Tampered { what: "scenario", sha256 });
        }
        Ok((ScenarioVersion { uuid, name, version, sha256, created_at }, json))
    }

    /// Records a run of a scenario version of the case.
    pub async fn record_run(&self, case_number: &str, scenario_uuid: &str, r: &NewRun) -> Result<Run> {
        let result: serde_json::Value = serde_json::from_str(&r.result_json)
            .map_err(|e| StoreError::Invalid(format!("case '{case_number}': the run's result is not JSON: {e}")))?;
        let mut tx = self.begin().await?;
        let (cid, case_uuid) = case_id(&mut tx, case_number).await?;
        let sid: i64 = sqlx::query_scalar("SELECT id FROM scenarios WHERE uuid = ? AND case_id = ?")
            .bind(scenario_uuid)
            .bind(cid)
            .fetch_optional(&mut *tx)
            .await?
            .ok_or_else(|| StoreError::NotFound {
                case: case_number.into(),
                what: "scenario",
                id: scenario_uuid.into(),
            })?;
        let (uuid, t) = (new_uuid(), now());
        let scenario_sha = sha256_hex(r.scenario_json.as_bytes());
        let result_sha = sha256_hex(r.result_json.as_bytes());
        sqlx::query(
            "INSERT INTO runs (uuid, case_id, scenario_id, model, scenario_json, scenario_sha256, engine_version, result_json, \
             result_sha256, duration_ms, created_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(&uuid)
        .bind(cid)
        .bind(sid)
        .bind(&r.model)
        .bind(&r.scenario_json)
        .bind(&scenario_sha)
        .bind(&r.engine_version)
        .bind(&r.result_json)
        .bind(&result_sha)
        .bind(r.duration_ms)
        .bind(&t)
        .execute(&mut *tx)
        .await?;
        let summary: Vec<serde_json::Value> = result["vehicles"]
            .as_array()
            .map(|vs| vs.iter().map(|v| json!({ "id": v["id"], "delta_v_kmh": v["delta_v_kmh"] })).collect())
            .unwrap_or_default();
        self.log(
            &mut tx,
            Change {
                action: "run",
                entity: "run",
                entity_uuid: Some(&uuid),
                case_uuid: Some(&case_uuid),
                detail: json!({ "model": r.model, "scenario_uuid": scenario_uuid, "scenario_sha256": scenario_sha,
                                "result_sha256": result_sha, "engine_version": r.engine_version, "vehicles": summary }),
            },
        )
        .await?;
        let run: Run = sqlx::query_as(sqlx::AssertSqlSafe(format!("{RUN_SELECT} WHERE r.uuid = ?")))
            .bind(&uuid)
            .fetch_one(&mut *tx)
            .await?;
        touch_case(&mut tx, cid).await?;
        self.commit(tx).await?;
        Ok(run)
    }

    pub(crate) async fn runs_of(&self, conn: &mut SqliteConnection, case_uuid: &str) -> Result<Vec<Run>> {
        Ok(sqlx::query_as(sqlx::AssertSqlSafe(format!("{RUN_SELECT} WHERE c.uuid = ? ORDER BY r.created_at, r.uuid")))
            .bind(case_uuid)
            .fetch_all(conn)
            .await?)
    }

    /// A run's exact scenario and result, checked against their hashes.
    pub async fn run_data(&self, run_uuid: &str) -> Result<(Run, String, String)> {
        let run: Run = sqlx::query_as(sqlx::AssertSqlSafe(format!("{RUN_SELECT} WHERE r.uuid = ?")))
            .bind(run_uuid)
            .fetch_optional(&self.pool)
            .await?
            .ok_or_else(|| StoreError::Invalid(format!("no run {run_uuid}")))?;
        let (s, r): (String, String) = sqlx::query_as("SELECT scenario_json, result_json FROM runs WHERE uuid = ?")
            .bind(run_uuid)
            .fetch_one(&self.pool)
            .await?;
        if sha256_hex(s.as_bytes()) != run.scenario_sha256 {
            return Err(StoreError::Tampered { what: "run scenario", sha256: run.scenario_sha256 });
        }
        if sha256_hex(r.as_bytes()) != run.result_sha256 {
            return Err(StoreError::Tampered { what: "run result", sha256: run.result_sha256 });
        }
        Ok((run, s, r))
    }

    /// Records a report (its PDF bytes) of a case, from a run when it has one.
    pub async fn record_report(
        &self,
        case_number: &str,
        run_uuid: Option<&str>,
        title: &str,
        pdf: &[u8],
    ) -> Result<Report> {
        if !pdf.starts_with(b"%PDF-") {
            return Err(StoreError::Invalid(format!("case '{case_number}': the report '{title}' is not a PDF")));
        }
        let mut tx = self.begin().await?;
        let (cid, case_uuid) = case_id(&mut tx, case_number).await?;
        let run_id: Option<i64> = match run_uuid {
            Some(u) => Some(
                sqlx::query_scalar("SELECT id FROM runs WHERE uuid = ? AND case_id = ?")
                    .bind(u)
                    .bind(cid)
                    .fetch_optional(&mut *tx)
                    .await?
                    .ok_or_else(|| StoreError::NotFound { case: case_number.into(), what: "run", id: u.into() })?,
            ),
            None => None,
        };
        let sha = put_blob(&mut tx, pdf).await?;
        let (uuid, t) = (new_uuid(), now());
        sqlx::query(
            "INSERT INTO reports (uuid, case_id, run_id, title, pdf_sha256, size_bytes, created_at) VALUES (?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(&uuid)
        .bind(cid)
        .bind(run_id)
        .bind(title)
        .bind(&sha)
        .bind(pdf.len() as i64)
        .bind(&t)
        .execute(&mut *tx)
        .await?;
        self.log(
            &mut tx,
            Change {
                action: "record",
                entity: "report",
                entity_uuid: Some(&uuid),
                case_uuid: Some(&case_uuid),
                detail: json!({ "title": title, "run_uuid": run_uuid, "pdf_sha256": sha, "size_bytes": pdf.len() }),
            },
        )
        .await?;
        let rep: Report = sqlx::query_as(sqlx::AssertSqlSafe(format!("{REPORT_SELECT} WHERE p.uuid = ?")))
            .bind(&uuid)
            .fetch_one(&mut *tx)
            .await?;
        touch_case(&mut tx, cid).await?;
        self.commit(tx).await?;
        Ok(rep)
    }

    pub(crate) async fn reports_of(&self, conn: &mut SqliteConnection, case_uuid: &str) -> Result<Vec<Report>> {
        Ok(sqlx::query_as(sqlx::AssertSqlSafe(format!(
            "{REPORT_SELECT} WHERE c.uuid = ? ORDER BY p.created_at, p.uuid"
        )))
        .bind(case_uuid)
        .fetch_all(conn)
        .await?)
    }
}
