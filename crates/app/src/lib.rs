//! # recontour-app
//!
//! The use cases both front ends (the desktop app and the `recontour` command) share, each a
//! short composition of the store, the vehicle library, the engine and the photo code. Nothing
//! here knows about windows or terminals: every use case runs, and is tested, headless.

use std::time::Instant;

pub mod companion;
pub mod demo;
pub mod photos;
pub mod reports;
pub mod studies;
pub mod vehicles;

use recontour_engine::{NoObserver, Observer, RunOptions, SimError};
use recontour_store::{NewPhoto, NewRun, NewVehicle, PhotoImport, PhotoMeta, Run, ScenarioVersion, Store, StoreError};

/// Why a use case failed. `Input` is the user's to fix (exit code 2 in the command line).
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    #[error("{}", .0.join("\n"))]
    Input(Vec<String>),
    /// A study's specification (its parameters or unknowns) does not fit the case's scenario. Kept
    /// apart from `Input` because only the caller knows where the specification came from (the
    /// command line names its file, the app shows the lines beside its form).
    #[error("{}", .0.join("\n"))]
    Spec(Vec<String>),
    #[error("the run was cancelled at t = {0:.3} s; nothing was recorded")]
    Cancelled(f64),
    #[error(transparent)]
    Store(StoreError),
}

impl From<StoreError> for AppError {
    fn from(e: StoreError) -> Self {
        match e {
            StoreError::Invalid(m) => AppError::Input(vec![m]),
            e @ (StoreError::NoCase(_)
            | StoreError::NotFound { .. }
            | StoreError::DuplicateCase(_)
            | StoreError::Archived(_)
            | StoreError::Archive { .. }
            | StoreError::Newer { .. }
            | StoreError::Open { .. }) => AppError::Input(vec![e.to_string()]),
            e => AppError::Store(e),
        }
    }
}

pub type Result<T> = std::result::Result<T, AppError>;

/// Which scenario to run: a new text (saved as a version of its `name` once the run or study on
/// it succeeds) or a stored version.
pub enum ScenarioSource<'a> {
    Text { text: &'a str, file: &'a str },
    Stored { name: &'a str, version: Option<i64> },
}

/// A recorded run and what it computed.
pub struct RunOutcome {
    pub run: Run,
    pub scenario: ScenarioVersion,
    /// Whether running saved a new scenario version.
    pub new_version: bool,
    pub result: recontour_engine::SimResult,
    pub resolved: recontour_engine::Scenario,
}

/// The scenario a run or study of a case uses, read and resolved (library vehicles from the
/// store's library) but not yet saved: a new text becomes a version only in [`Loaded::save`],
/// just before the run or study is recorded, so that one that fails or is cancelled leaves the
/// case as it was (the window keeps the edited scene; the command line, its file).
pub struct Loaded<'a> {
    /// The scenario's name, for messages.
    pub name: String,
    /// The exact scenario to simulate.
    pub scenario: recontour_engine::Scenario,
    source: Saved<'a>,
}

enum Saved<'a> {
    New(&'a str),
    Stored(ScenarioVersion),
}

impl Loaded<'_> {
    /// The scenario's version, saved now if it is a new text; `true` when that made a new
    /// version (the same text again is the same version).
    pub async fn save(&self, store: &Store, case: &str) -> Result<(ScenarioVersion, bool)> {
        match &self.source {
            Saved::New(text) => Ok(store.save_scenario(case, &self.name, text).await?),
            Saved::Stored(v) => Ok((v.clone(), false)),
        }
    }
}

/// Reads the scenario a run or study of a writable case uses (see [`Loaded`]).
pub async fn load_scenario<'a>(store: &Store, case: &str, source: ScenarioSource<'a>) -> Result<Loaded<'a>> {
    store.case(case).await?.writable()?;
    let (scenario, name, saved) = match source {
        ScenarioSource::Text { text, file } => {
            let s = recontour_engine::json::parse_scenario(text)
                .map_err(|e| AppError::Input(e.iter().map(|e| format!("{file}: {e}")).collect()))?;
            let name = s.name.clone();
            (s, name, Saved::New(text))
        }
        ScenarioSource::Stored { name, version } => {
            let (v, text) = store.scenario_json(case, name, version).await?;
            let s = recontour_engine::json::parse_scenario(&text)
                .map_err(|e| AppError::Input(e.iter().map(|e| format!("scenario '{}': {e}", v.name)).collect()))?;
            (s, v.name.clone(), Saved::Stored(v))
        }
    };
    if name.trim().is_empty() {
        return Err(AppError::Input(vec![format!("case '{case}': a scenario needs a name")]));
    }
    let library = store.library().await?;
    let resolved = library
        .resolve(&scenario)
        .map_err(|e| AppError::Input(e.iter().map(|e| format!("scenario '{name}': {e}")).collect()))?;
    Ok(Loaded { name, scenario: resolved, source: saved })
}

/// Runs a scenario of a case with the RODM and records the run: the scenario version, the exact
/// scenario simulated (library vehicles resolved from the store's library), the engine version
/// and the result. A cancelled or refused run records nothing, not even a new scenario version.
pub async fn run_scenario(
    store: &Store,
    case: &str,
    source: ScenarioSource<'_>,
    observer: &mut dyn Observer,
) -> Result<RunOutcome> {
    let loaded = load_scenario(store, case, source).await?;
    let started = Instant::now();
    let result =
        recontour_engine::simulate(&loaded.scenario, &RunOptions { history: true }, observer).map_err(|e| match e {
            SimError::Input(errs) => {
                AppError::Input(errs.iter().map(|e| format!("scenario '{}': {e}", loaded.name)).collect())
            }
            SimError::Cancelled { t_s } => AppError::Cancelled(t_s),
        })?;
    let duration_ms = started.elapsed().as_secs_f64() * 1000.0;
    let encode = |e: serde_json::Error| AppError::Input(vec![format!("cannot encode: {e}")]);
    let new_run = NewRun {
        model: "rodm".into(),
        scenario_json: serde_json::to_string(&loaded.scenario).map_err(encode)?,
        engine_version: recontour_engine::VERSION.into(),
        result_json: serde_json::to_string(&result).map_err(encode)?,
        duration_ms,
    };
    let (version, new_version) = loaded.save(store, case).await?;
    let run = store.record_run(case, &version.uuid, &new_run).await?;
    Ok(RunOutcome { run, scenario: version, new_version, result, resolved: loaded.scenario })
}

/// Checks a scenario as a run would — the format, every value, the library vehicles it names —
/// without running it. Returns the problems (each naming its JSON path); none means it will run.
pub async fn check_scenario(store: &Store, text: &str) -> Result<Vec<String>> {
    let scenario = match recontour_engine::json::parse_scenario(text) {
        Ok(s) => s,
        Err(e) => return Ok(e.iter().map(|e| e.to_string()).collect()),
    };
    let library = store.library().await?;
    Ok(match library.resolve(&scenario) {
        Ok(resolved) => match recontour_engine::scenario::validate(&resolved) {
            Ok(()) => Vec::new(),
            Err(e) => e.iter().map(|e| e.to_string()).collect(),
        },
        Err(e) => e.iter().map(|e| e.to_string()).collect(),
    })
}

/// A stored run as the app shows it: the record, the exact scenario simulated and the result.
#[derive(Clone, Debug, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct RunView {
    pub run: Run,
    pub scenario: recontour_engine::Scenario,
    pub result: recontour_engine::SimResult,
}

/// Reads a recorded RODM run back.
pub async fn run_view(store: &Store, run_uuid: &str) -> Result<RunView> {
    let (run, scenario_json, result_json) = store.run_data(run_uuid).await?;
    if run.model != "rodm" {
        return Err(AppError::Input(vec![format!(
            "run {run_uuid} is a {} run: its input and result are not a RODM scenario and result",
            run.model
        )]));
    }
    let bad = |what: &str, e: serde_json::Error| {
        AppError::Input(vec![format!("run {run_uuid}: the stored {what} cannot be read by this version: {e}")])
    };
    Ok(RunView {
        scenario: serde_json::from_str(&scenario_json).map_err(|e| bad("scenario", e))?,
        result: serde_json::from_str(&result_json).map_err(|e| bad("result", e))?,
        run,
    })
}

/// [`run_scenario`] without progress reports.
pub async fn run_scenario_quiet(store: &Store, case: &str, source: ScenarioSource<'_>) -> Result<RunOutcome> {
    run_scenario(store, case, source, &mut NoObserver).await
}

/// Imports a photo file into a case: its format, size and EXIF are read and every pixel is
/// decoded once (refusing what is not a photo, is truncated or corrupted, or is too large to
/// decode), then the bytes are stored. Nothing is stored when any check fails.
pub async fn add_photo(
    store: &Store,
    case: &str,
    bytes: &[u8],
    file_name: &str,
    caption: &str,
    vehicle_label: Option<&str>,
    tags: &[String],
) -> Result<PhotoImport> {
    let info = recontour_photo::decode(bytes, file_name, &recontour_photo::Limits::default())
        .map_err(|e| AppError::Input(vec![e.to_string()]))?
        .info;
    let meta = PhotoMeta {
        mime: info.mime,
        width_px: info.width_px,
        height_px: info.height_px,
        orientation: info.orientation,
        exif_time: info.exif_time,
        camera: info.camera,
    };
    Ok(store
        .import_photo(
            case,
            &NewPhoto {
                bytes,
                meta,
                original_name: file_name.to_string(),
                caption: caption.to_string(),
                vehicle_label: vehicle_label.map(str::to_string),
                tags: tags.to_vec(),
            },
        )
        .await?)
}

/// A library vehicle to add to a case.
#[derive(Clone, Debug, Default, serde::Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct LibraryVehicle {
    pub label: String,
    pub library_id: String,
    #[serde(default)]
    pub overrides: Option<recontour_engine::scenario::Overrides>,
    #[serde(default)]
    pub plate: Option<String>,
    #[serde(default)]
    pub vin: Option<String>,
    #[serde(default)]
    pub party: Option<String>,
}

/// Adds a library vehicle to a case as a snapshot (with the case's overrides).
pub async fn add_library_vehicle(store: &Store, case: &str, v: LibraryVehicle) -> Result<recontour_store::CaseVehicle> {
    let lib = store.library().await?;
    let e = lib.get(&v.library_id).ok_or_else(|| vehicles::not_in_library(&lib, &v.library_id))?;
    Ok(store
        .add_vehicle(
            case,
            &NewVehicle {
                label: v.label,
                vehicle: e.vehicle.clone(),
                library_sha256: Some(e.sha256.clone()),
                library_id: Some(v.library_id),
                overrides: v.overrides,
                plate: v.plate,
                vin: v.vin,
                party: v.party,
            },
        )
        .await?)
}
