//! The records the store reads and writes. Text is kept exactly as given (no trimming, no
//! normalisation): what an expert typed is what a court sees.

use recontour_engine::scenario::{Overrides, VehicleDef};
use serde::{Deserialize, Serialize};

/// Where a case stands. `archived` cases are kept, read-only in the app, and left out of lists
/// unless asked for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "snake_case")]
pub enum CaseStatus {
    #[default]
    Open,
    InProgress,
    Closed,
    Archived,
}

impl CaseStatus {
    pub const ALL: [CaseStatus; 4] =
        [CaseStatus::Open, CaseStatus::InProgress, CaseStatus::Closed, CaseStatus::Archived];

    pub fn as_str(self) -> &'static str {
        match self {
            CaseStatus::Open => "open",
            CaseStatus::InProgress => "in_progress",
            CaseStatus::Closed => "closed",
            CaseStatus::Archived => "archived",
        }
    }
}

impl std::str::FromStr for CaseStatus {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        CaseStatus::ALL
            .into_iter()
            .find(|c| c.as_str() == s.trim())
            .ok_or_else(|| format!("unknown case status '{s}': expected open, in_progress, closed or archived"))
    }
}

/// The facts of a case that the expert edits.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct CaseFields {
    pub title: String,
    #[serde(default)]
    pub status: CaseStatus,
    /// `YYYY-MM-DD`.
    #[serde(default)]
    pub accident_date: Option<String>,
    #[serde(default)]
    pub accident_place: Option<String>,
    #[serde(default)]
    pub client: Option<String>,
    #[serde(default)]
    pub insurer_ref: Option<String>,
    #[serde(default)]
    pub court_ref: Option<String>,
    #[serde(default)]
    pub expert: Option<String>,
    #[serde(default)]
    pub notes: String,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Case {
    pub uuid: String,
    pub case_number: String,
    #[serde(flatten)]
    pub fields: CaseFields,
    pub created_at: String,
    pub updated_at: String,
}

impl Case {
    /// [`crate::StoreError::Archived`] for an archived case. The store refuses every change of an
    /// archived case when it writes it; callers that compute before they write (a run, a study,
    /// a report) ask first, so that the expert is not told after a long study that it cannot be
    /// kept.
    pub fn writable(&self) -> crate::Result<()> {
        match self.fields.status {
            CaseStatus::Archived => Err(crate::StoreError::Archived(self.case_number.clone())),
            _ => Ok(()),
        }
    }
}

/// A line of the case list.
// The list query writes each row as a JSON array in the order of these fields
// (`Store::list_cases`): keep the two in step.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, sqlx::FromRow)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct CaseSummary {
    pub uuid: String,
    pub case_number: String,
    pub title: String,
    pub status: String,
    pub accident_date: Option<String>,
    pub client: Option<String>,
    pub updated_at: String,
    pub vehicles: i64,
    pub photos: i64,
    pub runs: i64,
}

/// Which cases to list. Text search matches any part of the number, title, client, place,
/// references and notes, case-insensitively for ASCII letters.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct CaseFilter {
    pub search: Option<String>,
    pub status: Option<CaseStatus>,
    /// Archived cases are left out unless the status asks for them or this is set.
    pub include_archived: bool,
    pub client: Option<String>,
    /// Accident dates from and to (inclusive), `YYYY-MM-DD`.
    pub accident_from: Option<String>,
    pub accident_to: Option<String>,
    pub limit: Option<i64>,
}

/// A vehicle of a case: a snapshot of the vehicle and this case's overrides.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct CaseVehicle {
    pub uuid: String,
    pub label: String,
    pub library_id: Option<String>,
    pub library_sha256: Option<String>,
    pub vehicle: VehicleDef,
    pub overrides: Option<Overrides>,
    pub plate: Option<String>,
    pub vin: Option<String>,
    pub party: Option<String>,
    pub created_at: String,
}

/// A vehicle to add to a case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct NewVehicle {
    pub label: String,
    pub vehicle: VehicleDef,
    #[serde(default)]
    pub library_id: Option<String>,
    #[serde(default)]
    pub library_sha256: Option<String>,
    #[serde(default)]
    pub overrides: Option<Overrides>,
    #[serde(default)]
    pub plate: Option<String>,
    #[serde(default)]
    pub vin: Option<String>,
    #[serde(default)]
    pub party: Option<String>,
}

/// What is known about a photo's pixels (from `recontour-photo`'s probe).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct PhotoMeta {
    pub mime: String,
    pub width_px: u32,
    pub height_px: u32,
    pub orientation: u8,
    pub exif_time: Option<String>,
    pub camera: Option<String>,
}

/// A photo to import into a case.
#[derive(Clone, Debug)]
pub struct NewPhoto<'a> {
    pub bytes: &'a [u8],
    pub meta: PhotoMeta,
    pub original_name: String,
    pub caption: String,
    /// The label of the case vehicle it shows, if any.
    pub vehicle_label: Option<String>,
    pub tags: Vec<String>,
}

/// A photo as linked to a case.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct CasePhoto {
    pub uuid: String,
    pub sha256: String,
    pub mime: String,
    pub size_bytes: i64,
    pub width_px: i64,
    pub height_px: i64,
    pub orientation: i64,
    pub exif_time: Option<String>,
    pub camera: Option<String>,
    pub original_name: String,
    pub imported_at: String,
    pub caption: String,
    pub vehicle_label: Option<String>,
    pub tags: Vec<String>,
    pub added_at: String,
}

/// The outcome of a photo import: the link, and whether the same bytes were already in the case.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct PhotoImport {
    pub photo: CasePhoto,
    pub already_in_case: bool,
}

/// One version of a named scenario of a case.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, sqlx::FromRow)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct ScenarioVersion {
    pub uuid: String,
    pub name: String,
    pub version: i64,
    pub sha256: String,
    pub created_at: String,
}

/// A run to record: what was simulated, with what, and what came out.
#[derive(Clone, Debug)]
pub struct NewRun {
    /// `rodm` or `impulse`.
    pub model: String,
    /// The scenario exactly as simulated (library vehicles resolved).
    pub scenario_json: String,
    pub engine_version: String,
    pub result_json: String,
    pub duration_ms: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, sqlx::FromRow)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Run {
    pub uuid: String,
    pub scenario_uuid: String,
    pub scenario_name: String,
    pub scenario_version: i64,
    pub model: String,
    pub scenario_sha256: String,
    pub engine_version: String,
    pub result_sha256: String,
    pub duration_ms: f64,
    pub created_at: String,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, sqlx::FromRow)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Report {
    pub uuid: String,
    pub run_uuid: Option<String>,
    pub title: String,
    pub pdf_sha256: String,
    pub size_bytes: i64,
    pub created_at: String,
}

/// One entry of the audit log. `source` is the database it was written in: this one, or the one
/// an imported archive came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct AuditEntry {
    pub source: String,
    pub seq: i64,
    pub at: String,
    pub actor: String,
    pub action: String,
    pub entity: String,
    pub entity_uuid: Option<String>,
    pub case_uuid: Option<String>,
    pub detail: serde_json::Value,
    pub prev_hash: String,
    pub hash: String,
}

/// Everything about one case, for the case page.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct CaseDetail {
    pub case: Case,
    pub vehicles: Vec<CaseVehicle>,
    pub photos: Vec<CasePhoto>,
    pub scenarios: Vec<ScenarioVersion>,
    pub runs: Vec<Run>,
    pub reports: Vec<Report>,
    pub audit: Vec<AuditEntry>,
}
