//! The vehicle library in the store: the shipped vehicles, seeded at the first open and brought
//! up to date whenever a new build ships changed ones, and the user's own vehicles beside them.

use serde::Serialize;
use serde_json::json;

use recontour_engine::scenario::VehicleDef;
use recontour_vehicles::library::check_library_vehicle;
use recontour_vehicles::{Library, Origin};

use crate::audit::Change;
use crate::{Result, Store, StoreError, now, sha256_hex};

/// What bringing the shipped library up to date did.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct LibrarySync {
    pub added: Vec<String>,
    pub updated: Vec<String>,
    pub retired: Vec<String>,
    /// Shipped vehicles not taken because a user vehicle already has their id.
    pub conflicts: Vec<String>,
}

/// A library vehicle as the store holds it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LibraryRow {
    pub vehicle: VehicleDef,
    pub origin: String,
    pub sha256: String,
    pub retired: bool,
    pub updated_at: String,
}

impl Store {
    /// Compares the store's shipped vehicles with this build's and records the differences.
    pub(crate) async fn sync_shipped_library(&self) -> Result<LibrarySync> {
        let shipped = Library::shipped().map_err(|e| {
            StoreError::Invalid(format!(
                "the shipped vehicle library is broken: {}",
                e.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; ")
            ))
        })?;
        let mut tx = self.begin().await?;
        let rows: Vec<(String, String, String, i64)> =
            sqlx::query_as("SELECT vehicle_id, origin, sha256, retired FROM library_vehicles")
                .fetch_all(&mut *tx)
                .await?;
        let mut sync = LibrarySync::default();
        let t = now();
        for e in shipped.iter() {
            let id = &e.vehicle.id;
            let json = serde_json::to_string(&e.vehicle).map_err(|e| StoreError::Invalid(e.to_string()))?;
            let action = match rows.iter().find(|r| &r.0 == id) {
                None => {
                    sqlx::query(
                        "INSERT INTO library_vehicles (vehicle_id, origin, vehicle_json, sha256, retired, updated_at) \
                         VALUES (?, 'shipped', ?, ?, 0, ?)",
                    )
                    .bind(id)
                    .bind(&json)
                    .bind(&e.sha256)
                    .bind(&t)
                    .execute(&mut *tx)
                    .await?;
                    sync.added.push(id.clone());
                    "add"
                }
                Some((_, origin, _, _)) if origin == "user" => {
                    sync.conflicts.push(id.clone());
                    continue;
                }
                Some((_, _, sha, retired)) if sha != &e.sha256 || *retired != 0 => {
                    sqlx::query(
                        "UPDATE library_vehicles SET vehicle_json = ?, sha256 = ?, retired = 0, updated_at = ? WHERE vehicle_id = ?",
                    )
                    .bind(&json)
                    .bind(&e.sha256)
                    .bind(&t)
                    .bind(id)
                    .execute(&mut *tx)
                    .await?;
                    sync.updated.push(id.clone());
                    "update"
                }
                Some(_) => continue,
            };
            self.log(
                &mut tx,
                Change {
                    action,
                    entity: "library_vehicle",
                    entity_uuid: Some(id),
                    case_uuid: None,
                    detail: json!({ "origin": "shipped", "sha256": e.sha256, "app_version": env!("CARGO_PKG_VERSION") }),
                },
            )
            .await?;
        }
        for (id, origin, sha, retired) in &rows {
            if origin == "shipped" && *retired == 0 && shipped.get(id).is_none() {
                sqlx::query("UPDATE library_vehicles SET retired = 1, updated_at = ? WHERE vehicle_id = ?")
                    .bind(&t)
                    .bind(id)
                    .execute(&mut *tx)
                    .await?;
                self.log(
                    &mut tx,
                    Change {
                        action: "retire",
                        entity: "library_vehicle",
                        entity_uuid: Some(id),
                        case_uuid: None,
                        detail: json!({ "origin": "shipped", "sha256": sha, "reason": "no longer shipped" }),
                    },
                )
                .await?;
                sync.retired.push(id.clone());
            }
        }
        self.commit(tx).await?;
        Ok(sync)
    }

    /// Saves one of the user's own vehicles (new, or a new state of one of theirs). It must pass
    /// the library's checks (every value sourced) and may not take a shipped id.
    pub async fn save_user_vehicle(&self, v: &VehicleDef) -> Result<LibraryRow> {
        let problems = check_library_vehicle(v);
        if !problems.is_empty() {
            return Err(StoreError::Invalid(format!(
                "vehicle '{}': {}",
                v.id,
                problems.iter().map(|p| p.to_string()).collect::<Vec<_>>().join("; ")
            )));
        }
        let json = serde_json::to_string(v).map_err(|e| StoreError::Invalid(e.to_string()))?;
        let sha = sha256_hex(json.as_bytes());
        let mut tx = self.begin().await?;
        let before: Option<(String, String, String)> =
            sqlx::query_as("SELECT origin, vehicle_json, sha256 FROM library_vehicles WHERE vehicle_id = ?")
                .bind(&v.id)
                .fetch_optional(&mut *tx)
                .await?;
        let origin = before.as_ref().map(|b| b.0.clone());
        if origin.as_deref() == Some("shipped") {
            return Err(StoreError::Invalid(format!(
                "vehicle '{}': the id belongs to a shipped vehicle; give your vehicle its own id",
                v.id
            )));
        }
        if let Some((_, _, old_sha)) = &before
            && *old_sha == sha
        {
            // The same vehicle again: nothing changes, nothing to record.
            let updated_at: String = sqlx::query_scalar("SELECT updated_at FROM library_vehicles WHERE vehicle_id = ?")
                .bind(&v.id)
                .fetch_one(&mut *tx)
                .await?;
            return Ok(LibraryRow {
                vehicle: v.clone(),
                origin: "user".into(),
                sha256: sha,
                retired: false,
                updated_at,
            });
        }
        let t = now();
        sqlx::query(
            "INSERT INTO library_vehicles (vehicle_id, origin, vehicle_json, sha256, retired, updated_at) VALUES (?, 'user', ?, ?, 0, ?) \
             ON CONFLICT (vehicle_id) DO UPDATE SET vehicle_json = excluded.vehicle_json, sha256 = excluded.sha256, \
             updated_at = excluded.updated_at",
        )
        .bind(&v.id)
        .bind(&json)
        .bind(&sha)
        .bind(&t)
        .execute(&mut *tx)
        .await?;
        self.log(
            &mut tx,
            Change {
                action: if origin.is_some() { "update" } else { "add" },
                entity: "library_vehicle",
                entity_uuid: Some(&v.id),
                case_uuid: None,
                // The state it replaces goes into the append-only log whole: the library keeps a
                // vehicle's latest state only, and an expert must be able to say what a case's
                // copy was made from (the cases keep their own copies).
                detail: match &before {
                    Some((_, old_json, old_sha)) => json!({ "origin": "user", "sha256": sha,
                        "replaces": { "sha256": old_sha,
                                      "vehicle": serde_json::from_str::<serde_json::Value>(old_json).unwrap_or(serde_json::Value::String(old_json.clone())) } }),
                    None => json!({ "origin": "user", "sha256": sha }),
                },
            },
        )
        .await?;
        self.commit(tx).await?;
        Ok(LibraryRow { vehicle: v.clone(), origin: "user".into(), sha256: sha, retired: false, updated_at: t })
    }

    /// Every library vehicle the store holds, retired ones included.
    pub async fn library_rows(&self) -> Result<Vec<LibraryRow>> {
        let rows: Vec<(String, String, String, i64, String)> = sqlx::query_as(
            "SELECT vehicle_json, origin, sha256, retired, updated_at FROM library_vehicles ORDER BY vehicle_id",
        )
        .fetch_all(&self.pool)
        .await?;
        rows.into_iter()
            .map(|(j, origin, sha256, retired, updated_at)| {
                let vehicle: VehicleDef = serde_json::from_str(&j)
                    .map_err(|e| StoreError::Invalid(format!("a stored library vehicle cannot be read: {e}")))?;
                Ok(LibraryRow { vehicle, origin, sha256, retired: retired != 0, updated_at })
            })
            .collect()
    }

    /// The library to resolve scenarios with: the current shipped vehicles and the user's.
    pub async fn library(&self) -> Result<Library> {
        let mut lib = Library::default();
        for r in self.library_rows().await?.into_iter().filter(|r| !r.retired) {
            let origin = if r.origin == "shipped" {
                Origin::Shipped { file: format!("{}.json", r.vehicle.id) }
            } else {
                Origin::User { path: self.path.clone() }
            };
            lib.add_checked(r.vehicle, origin, r.sha256).map_err(|e| StoreError::Invalid(e.to_string()))?;
        }
        Ok(lib)
    }
}
