//! The Recontour desktop app: a thin Tauri shell over `recontour-app`.
//!
//! Each command turns its JSON arguments into typed values (so the UI's input is validated again
//! here, by the same types and checks the command line uses), calls one use case of
//! `recontour-app` or one typed function of the store, and returns the typed result or a
//! [`UiError`]. No reconstruction logic lives in this crate. The TypeScript declarations of every
//! type crossing the IPC boundary are generated from the Rust types (`ui/src/bindings/`, see
//! [`bindings`]); a test fails when they are stale.

pub mod bindings;
pub mod commands;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use recontour_store::Store;
use tauri::Manager;

/// What every command can reach.
pub struct AppState {
    pub store: Store,
    /// Set by `cancel_run`; the running simulation's observer reads it after every step.
    pub cancel: Arc<AtomicBool>,
    /// Display copies of photos already made (thumbnails of the case page, overlay backgrounds).
    pub photo_copies: recontour_app::photos::DisplayCache,
}

/// Where the case store lives: `RECONTOUR_DB` if set (the end-to-end tests use their own file),
/// else `recontour.sqlite` in the platform's app-data folder (Tauri's path API).
fn database_path(app: &tauri::App) -> Result<PathBuf, String> {
    if let Some(p) = std::env::var_os("RECONTOUR_DB").filter(|p| !p.is_empty()) {
        return Ok(PathBuf::from(p));
    }
    let dir = app.path().app_data_dir().map_err(|e| format!("no app-data folder: {e}"))?;
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    Ok(dir.join("recontour.sqlite"))
}

/// Opens the store (creating it, with the library and the demo case, on first start).
async fn open_store(path: &std::path::Path) -> Result<Store, String> {
    let actor = std::env::var("RECONTOUR_ACTOR")
        .or_else(|_| std::env::var("USER"))
        .unwrap_or_else(|_| "recontour-desktop".into());
    let (store, report) = Store::open(path, &actor).await.map_err(|e| e.to_string())?;
    // A new database gets the demo case; one that has it gets whatever a seeding cut short left out.
    if report.created || store.case(recontour_app::demo::DEMO_CASE).await.is_ok() {
        recontour_app::demo::seed_demo_case(&store).await.map_err(|e| format!("demo case: {e}"))?;
    }
    Ok(store)
}

/// Starts the app.
pub fn run() {
    let result = tauri::Builder::default()
        .setup(|app| {
            let path = database_path(app)?;
            let store = tauri::async_runtime::block_on(open_store(&path))
                .map_err(|e| format!("cannot open the case store {}: {e}", path.display()))?;
            app.manage(AppState { store, cancel: Arc::new(AtomicBool::new(false)), photo_copies: Default::default() });
            Ok(())
        })
        .invoke_handler(commands::handler())
        .run(tauri::generate_context!());
    if let Err(e) = result {
        eprintln!("error: Recontour could not start: {e}");
        std::process::exit(1);
    }
}
