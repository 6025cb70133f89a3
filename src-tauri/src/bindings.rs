//! The TypeScript declarations of every type crossing the IPC boundary, generated from the Rust
//! types with ts-rs into `ui/src/bindings/`. `cargo test -p recontour-desktop` fails when the
//! committed files differ from what the Rust types give; `RECONTOUR_BLESS=1` rewrites them.

use std::path::Path;

use ts_rs::{Config, TS};

/// Writes the declarations of the root types (and everything they reference) into `dir`.
pub fn export_to(dir: &Path) -> Result<(), ts_rs::ExportError> {
    // Integers in these types are counts and versions, far below 2^53: plain numbers, as serde_json
    // writes them.
    let cfg = Config::new().with_large_int("number").with_out_dir(dir);
    macro_rules! export {
        ($($t:ty),* $(,)?) => { $( <$t>::export_all(&cfg)?; )* };
    }
    export!(
        crate::commands::UiError,
        crate::commands::AppInfo,
        recontour_store::CaseFilter,
        recontour_store::CaseSummary,
        recontour_store::CaseDetail,
        recontour_store::CaseFields,
        recontour_store::PhotoImport,
        recontour_app::LibraryVehicle,
        recontour_app::RunView,
        recontour_app::vehicles::LibraryItem,
        recontour_app::vehicles::LibraryVehicleView,
        recontour_app::vehicles::DxfRequest,
        recontour_app::vehicles::DxfVehicle,
        recontour_engine::Scenario,
        recontour_engine::Progress,
        recontour_app::companion::ImpulseCheck,
        recontour_app::photos::PhotoImage,
        recontour_app::photos::CaseOverlay,
        recontour_photo::overlay::PointsSpec,
        recontour_report::verify::Verification,
        crate::commands::StudyProgress,
        recontour_app::studies::Study<recontour_uncertainty::montecarlo::McResult>,
        recontour_app::studies::Study<recontour_uncertainty::fit::FitResult>,
        recontour_app::studies::StudyView,
        recontour_uncertainty::montecarlo::Spec,
        recontour_uncertainty::fit::FitSpec,
    );
    Ok(())
}
