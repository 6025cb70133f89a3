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
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, Weak};

use recontour_store::Store;
use tauri::Manager;

/// What every command can reach.
pub struct AppState {
    pub store: Store,
    /// The runs under way, which `cancel_run` stops.
    pub runs: Runs,
    /// Display copies of photos already made (thumbnails of the case page, overlay backgrounds).
    pub photo_copies: recontour_app::photos::DisplayCache,
}

/// The cancel flags of the runs and studies under way, one each; their observers read them
/// after every step. `cancel_run` sets every one (a page has one Cancel button, for what it
/// started). With one flag for all, which every start cleared, a cancel sent to a study just
/// before another run began was lost, and the study ran on and was recorded.
#[derive(Default)]
pub struct Runs(Mutex<Vec<Weak<AtomicBool>>>);

impl Runs {
    /// A new run's flag (the list forgets those of runs that ended).
    pub fn start(&self) -> Arc<AtomicBool> {
        let flag = Arc::new(AtomicBool::new(false));
        let mut v = self.0.lock().unwrap_or_else(|e| e.into_inner());
        v.retain(|w| w.strong_count() > 0);
        v.push(Arc::downgrade(&flag));
        flag
    }

    /// Asks every run under way to stop.
    pub fn cancel_all(&self) {
        for f in self.0.lock().unwrap_or_else(|e| e.into_inner()).iter().filter_map(Weak::upgrade) {
            f.store(true, Ordering::Relaxed);
        }
    }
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
    // A new database gets the demo case; one that has it gets whatever a seeding cut short left
    // out. Completing it is a courtesy: if it fails (a library vehicle no longer shipped), the
    // store opens all the same.
    if report.created {
        recontour_app::demo::seed_demo_case(&store).await.map_err(|e| format!("demo case: {e}"))?;
    } else if store.case(recontour_app::demo::DEMO_CASE).await.is_ok()
        && let Err(e) = recontour_app::demo::seed_demo_case(&store).await
    {
        eprintln!("recontour: the demo case could not be completed: {e}");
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
            app.manage(AppState { store, runs: Runs::default(), photo_copies: Default::default() });
            Ok(())
        })
        .invoke_handler(commands::handler())
        .run(tauri::generate_context!());
    if let Err(e) = result {
        eprintln!("error: Recontour could not start: {e}");
        std::process::exit(1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cancel reaches every run under way and none that starts after it; a run that ended is
    /// forgotten.
    #[test]
    fn a_cancel_reaches_the_runs_under_way_and_not_the_next() {
        let runs = Runs::default();
        let (study, sim) = (runs.start(), runs.start());
        runs.cancel_all();
        let next = runs.start();
        assert!(study.load(Ordering::Relaxed) && sim.load(Ordering::Relaxed));
        assert!(!next.load(Ordering::Relaxed), "a run started after the cancel goes on");
        assert!(study.load(Ordering::Relaxed), "and the cancelled study stays cancelled");
        drop((study, sim));
        runs.start();
        assert_eq!(runs.0.lock().expect("lock").len(), 2, "the ended runs are forgotten");
    }
}
