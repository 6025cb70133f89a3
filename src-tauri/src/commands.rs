//! The IPC commands: each converts, calls one function of `recontour-app` or the store, and
//! converts back. Argument names are snake_case on both sides.

use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use recontour_app::companion::ImpulseCheck;
use recontour_app::photos::{CaseOverlay, PhotoImage};
use recontour_app::studies::{Study, StudyView};
use recontour_app::vehicles::{DxfRequest, DxfVehicle, LibraryItem, LibraryVehicleView};
use recontour_app::{AppError, LibraryVehicle, RunView, ScenarioSource};
use recontour_engine::scenario::VehicleDef;
use recontour_engine::{Observer, Progress};
use recontour_report::verify::Verification;
use recontour_store::{Case, CaseDetail, CaseFields, CaseFilter, CaseSummary, CaseVehicle, PhotoImport, Report};
use recontour_uncertainty::fit::FitResult;
use recontour_uncertainty::montecarlo::McResult;
use serde::Serialize;
use tauri::State;
use tauri::ipc::Channel;

use crate::AppState;

/// An error as the UI shows it: `input` errors are the user's to fix (each message names the
/// field or JSON path), `cancelled` needs no action, `internal` is a fault to report.
#[derive(Debug, Serialize, ts_rs::TS)]
pub struct UiError {
    pub kind: String,
    pub messages: Vec<String>,
}

impl From<AppError> for UiError {
    fn from(e: AppError) -> Self {
        match e {
            AppError::Input(m) | AppError::Spec(m) => UiError { kind: "input".into(), messages: m },
            e @ AppError::Cancelled(_) => UiError { kind: "cancelled".into(), messages: vec![e.to_string()] },
            AppError::Store(e) => UiError { kind: "internal".into(), messages: vec![e.to_string()] },
        }
    }
}

impl From<recontour_store::StoreError> for UiError {
    fn from(e: recontour_store::StoreError) -> Self {
        AppError::from(e).into()
    }
}

type Res<T> = Result<T, UiError>;

/// Versions and where the data is, for the About line.
#[derive(Debug, Serialize, ts_rs::TS)]
pub struct AppInfo {
    pub version: String,
    pub engine_version: String,
    pub database_path: String,
    pub demo_case: String,
}

#[tauri::command(rename_all = "snake_case")]
fn app_info(state: State<'_, AppState>) -> AppInfo {
    AppInfo {
        version: env!("CARGO_PKG_VERSION").into(),
        engine_version: recontour_engine::VERSION.into(),
        database_path: state.store.path().display().to_string(),
        demo_case: recontour_app::demo::DEMO_CASE.into(),
    }
}

#[tauri::command(rename_all = "snake_case")]
async fn list_cases(state: State<'_, AppState>, filter: CaseFilter) -> Res<Vec<CaseSummary>> {
    Ok(state.store.list_cases(&filter).await?)
}

#[tauri::command(rename_all = "snake_case")]
async fn get_case(state: State<'_, AppState>, case_number: String) -> Res<CaseDetail> {
    Ok(state.store.case_detail(&case_number).await?)
}

#[tauri::command(rename_all = "snake_case")]
async fn create_case(state: State<'_, AppState>, case_number: String, fields: CaseFields) -> Res<Case> {
    Ok(state.store.create_case(&case_number, &fields).await?)
}

#[tauri::command(rename_all = "snake_case")]
async fn update_case(state: State<'_, AppState>, case_number: String, fields: CaseFields) -> Res<Case> {
    Ok(state.store.update_case(&case_number, &fields).await?)
}

#[tauri::command(rename_all = "snake_case")]
async fn archive_case(state: State<'_, AppState>, case_number: String) -> Res<Case> {
    Ok(state.store.archive_case(&case_number).await?)
}

#[tauri::command(rename_all = "snake_case")]
async fn add_case_vehicle(
    state: State<'_, AppState>,
    case_number: String,
    vehicle: LibraryVehicle,
) -> Res<CaseVehicle> {
    Ok(recontour_app::add_library_vehicle(&state.store, &case_number, vehicle).await?)
}

#[tauri::command(rename_all = "snake_case")]
async fn add_photo(
    state: State<'_, AppState>,
    case_number: String,
    bytes: Vec<u8>,
    file_name: String,
    caption: String,
) -> Res<PhotoImport> {
    Ok(recontour_app::add_photo(&state.store, &case_number, &bytes, &file_name, &caption, None, &[]).await?)
}

#[tauri::command(rename_all = "snake_case")]
async fn library(state: State<'_, AppState>, query: String) -> Res<Vec<LibraryItem>> {
    Ok(recontour_app::vehicles::library_items(&state.store, &query).await?)
}

#[tauri::command(rename_all = "snake_case")]
async fn library_vehicle(state: State<'_, AppState>, id: String) -> Res<LibraryVehicleView> {
    Ok(recontour_app::vehicles::library_vehicle(&state.store, &id).await?)
}

#[tauri::command(rename_all = "snake_case")]
async fn save_user_vehicle(state: State<'_, AppState>, vehicle: VehicleDef) -> Res<LibraryVehicleView> {
    Ok(recontour_app::vehicles::save_user_vehicle(&state.store, vehicle).await?)
}

#[tauri::command(rename_all = "snake_case")]
async fn import_dxf(
    state: State<'_, AppState>,
    bytes: Vec<u8>,
    file_name: String,
    request: DxfRequest,
    save: bool,
) -> Res<DxfVehicle> {
    Ok(recontour_app::vehicles::import_dxf_vehicle(&state.store, &bytes, &file_name, &request, save).await?)
}

/// Checks a scenario as a run would (format, values, library vehicles) without running it.
#[tauri::command(rename_all = "snake_case")]
async fn check_scenario(state: State<'_, AppState>, scenario_json: String) -> Res<Vec<String>> {
    Ok(recontour_app::check_scenario(&state.store, &scenario_json).await?)
}

#[tauri::command(rename_all = "snake_case")]
async fn scenario_json(
    state: State<'_, AppState>,
    case_number: String,
    name: String,
    version: Option<i64>,
) -> Res<String> {
    Ok(state.store.scenario_json(&case_number, &name, version).await?.1)
}

/// Forwards progress to the window (the first step, then at most every 50 ms) and stops when
/// `cancel_run` was called.
struct ChannelObserver {
    channel: Channel<Progress>,
    cancel: std::sync::Arc<std::sync::atomic::AtomicBool>,
    last: Option<Instant>,
}

impl Observer for ChannelObserver {
    fn progress(&mut self, p: &Progress) -> bool {
        if self.last.is_none_or(|t| t.elapsed() >= Duration::from_millis(50)) {
            self.last = Some(Instant::now());
            // A closed window cannot take progress; the run goes on and is recorded.
            let _ = self.channel.send(*p);
        }
        !self.cancel.load(Ordering::Relaxed)
    }
}

/// Runs a scenario with the RODM on a worker thread and records it in the case.
#[tauri::command(rename_all = "snake_case")]
async fn run_scenario(
    state: State<'_, AppState>,
    case_number: String,
    scenario_json: String,
    on_progress: Channel<Progress>,
) -> Res<RunView> {
    let store = state.store.clone();
    let mut observer = ChannelObserver { channel: on_progress, cancel: state.runs.start(), last: None };
    let outcome = tauri::async_runtime::spawn_blocking(move || {
        tauri::async_runtime::block_on(recontour_app::run_scenario(
            &store,
            &case_number,
            ScenarioSource::Text { text: &scenario_json, file: "scene" },
            &mut observer,
        ))
    })
    .await
    .map_err(|e| UiError { kind: "internal".into(), messages: vec![format!("the run stopped: {e}")] })??;
    Ok(RunView { run: outcome.run, scenario: outcome.resolved, result: outcome.result })
}

/// Where a study is: runs done of the expected total.
#[derive(Clone, Copy, Debug, Serialize, ts_rs::TS)]
pub struct StudyProgress {
    pub done: usize,
    pub total: usize,
}

/// Forwards a study's progress to the window (at most every 50 ms, and the last) and stops it
/// when `cancel_run` was called.
struct ChannelMonitor {
    channel: Channel<StudyProgress>,
    cancel: std::sync::Arc<std::sync::atomic::AtomicBool>,
    last: std::sync::Mutex<Option<Instant>>,
}

impl recontour_uncertainty::Monitor for ChannelMonitor {
    fn progress(&self, done: usize, total: usize) {
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        if done == total || last.is_none_or(|t| t.elapsed() >= Duration::from_millis(50)) {
            *last = Some(Instant::now());
            let _ = self.channel.send(StudyProgress { done, total });
        }
    }
    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

fn spec_error(e: recontour_engine::InputError) -> UiError {
    UiError { kind: "input".into(), messages: vec![format!("spec: {e}")] }
}

/// A Monte Carlo study of a stored scenario version, on rayon's threads, recorded in the case.
#[tauri::command(rename_all = "snake_case")]
#[allow(clippy::too_many_arguments)] // one per IPC argument
async fn run_montecarlo(
    state: State<'_, AppState>,
    case_number: String,
    scenario_name: String,
    version: i64,
    spec_json: String,
    samples: usize,
    seed: u64,
    on_progress: Channel<StudyProgress>,
) -> Res<Study<McResult>> {
    let spec = recontour_uncertainty::montecarlo::parse_spec(&spec_json).map_err(spec_error)?;
    let store = state.store.clone();
    let monitor = ChannelMonitor { channel: on_progress, cancel: state.runs.start(), last: Default::default() };
    tauri::async_runtime::spawn_blocking(move || {
        tauri::async_runtime::block_on(recontour_app::studies::montecarlo(
            &store,
            &case_number,
            ScenarioSource::Stored { name: &scenario_name, version: Some(version) },
            &spec,
            samples,
            seed,
            &monitor,
        ))
    })
    .await
    .map_err(|e| UiError { kind: "internal".into(), messages: vec![format!("the study stopped: {e}")] })?
    .map_err(UiError::from)
}

/// A backward fit of a stored scenario version, recorded in the case.
#[tauri::command(rename_all = "snake_case")]
async fn run_fit(
    state: State<'_, AppState>,
    case_number: String,
    scenario_name: String,
    version: i64,
    spec_json: String,
    on_progress: Channel<StudyProgress>,
) -> Res<Study<FitResult>> {
    let spec = recontour_uncertainty::fit::parse_spec(&spec_json).map_err(spec_error)?;
    let store = state.store.clone();
    let monitor = ChannelMonitor { channel: on_progress, cancel: state.runs.start(), last: Default::default() };
    tauri::async_runtime::spawn_blocking(move || {
        tauri::async_runtime::block_on(recontour_app::studies::fit(
            &store,
            &case_number,
            ScenarioSource::Stored { name: &scenario_name, version: Some(version) },
            &spec,
            &monitor,
        ))
    })
    .await
    .map_err(|e| UiError { kind: "internal".into(), messages: vec![format!("the study stopped: {e}")] })?
    .map_err(UiError::from)
}

#[tauri::command(rename_all = "snake_case")]
async fn get_study(state: State<'_, AppState>, run_uuid: String) -> Res<StudyView> {
    Ok(recontour_app::studies::study_view(&state.store, &run_uuid).await?)
}

#[tauri::command(rename_all = "snake_case")]
fn cancel_run(state: State<'_, AppState>) {
    state.runs.cancel_all();
}

#[tauri::command(rename_all = "snake_case")]
async fn get_run(state: State<'_, AppState>, run_uuid: String) -> Res<RunView> {
    Ok(recontour_app::run_view(&state.store, &run_uuid).await?)
}

/// The impulse–momentum model at a recorded RODM run's impact, recorded as a run of the case.
#[tauri::command(rename_all = "snake_case")]
async fn impulse_check(state: State<'_, AppState>, case_number: String, run_uuid: String) -> Res<ImpulseCheck> {
    Ok(recontour_app::companion::record_impulse_check(&state.store, &case_number, &run_uuid).await?)
}

/// An upright display copy of a case photo (made once per photo and size).
#[tauri::command(rename_all = "snake_case")]
async fn photo_image(
    state: State<'_, AppState>,
    case_number: String,
    photo_uuid: String,
    max_side_px: u32,
) -> Res<PhotoImage> {
    Ok(state.photo_copies.photo_image(&state.store, &case_number, &photo_uuid, max_side_px).await?)
}

/// The overlay of a run's contours on a case photo; with `save`, stored in the case.
#[tauri::command(rename_all = "snake_case")]
async fn photo_overlay(
    state: State<'_, AppState>,
    case_number: String,
    photo_uuid: String,
    run_uuid: String,
    vehicle: String,
    spec_json: String,
    save: bool,
) -> Res<CaseOverlay> {
    Ok(recontour_app::photos::case_overlay(
        &state.store,
        &case_number,
        &photo_uuid,
        &run_uuid,
        &vehicle,
        &spec_json,
        save,
    )
    .await?)
}

/// Builds the report of a run (default: the latest RODM run) and records it in the case.
#[tauri::command(rename_all = "snake_case")]
async fn build_report(
    state: State<'_, AppState>,
    case_number: String,
    run_uuid: Option<String>,
    paper: String,
    qualification: Option<String>,
) -> Res<Report> {
    let paper = recontour_report::Paper::parse(&paper)
        .ok_or_else(|| recontour_app::AppError::Input(vec![format!("unknown paper size '{paper}': a4 or letter")]))?;
    let q = qualification.filter(|q| !q.trim().is_empty());
    let r =
        recontour_app::reports::build_report(&state.store, &case_number, run_uuid.as_deref(), paper, q, true).await?;
    Ok(r.report.expect("recorded when asked to"))
}

/// Re-runs a stored report's attached scenario and checks its hashes.
#[tauri::command(rename_all = "snake_case")]
async fn verify_report(state: State<'_, AppState>, case_number: String, report_uuid: String) -> Res<Verification> {
    Ok(recontour_app::reports::verify_stored(&state.store, &case_number, &report_uuid).await?)
}

/// Writes a stored report to a new file.
#[tauri::command(rename_all = "snake_case")]
async fn save_report(state: State<'_, AppState>, case_number: String, report_uuid: String, path: String) -> Res<()> {
    Ok(recontour_app::reports::save_stored(&state.store, &case_number, &report_uuid, std::path::Path::new(&path))
        .await?)
}

pub fn handler() -> impl Fn(tauri::ipc::Invoke) -> bool + Send + Sync + 'static {
    tauri::generate_handler![
        app_info,
        list_cases,
        get_case,
        create_case,
        update_case,
        archive_case,
        add_case_vehicle,
        add_photo,
        library,
        library_vehicle,
        save_user_vehicle,
        import_dxf,
        check_scenario,
        scenario_json,
        run_scenario,
        cancel_run,
        get_run,
        run_montecarlo,
        run_fit,
        get_study,
        impulse_check,
        photo_image,
        photo_overlay,
        build_report,
        verify_report,
        save_report
    ]
}
