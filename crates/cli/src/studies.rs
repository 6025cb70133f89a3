//! `recontour montecarlo` and `recontour fit`: on a scenario file, or on a case's scenario with
//! the study recorded in the case.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use recontour_uncertainty::{Flag, StudyError};

use crate::cases::{StoreArgs, app_failure, open, runtime, scenario_source};
use crate::{Failure, emit, input_errors, read, write_atomic};

#[derive(clap::Args)]
pub struct StudyArgs {
    /// Study a scenario of this case and record the study in it (SCENARIO may then be a stored
    /// NAME or NAME@VERSION).
    #[arg(long, value_name = "CASE")]
    case: Option<String>,
    /// A folder of the user's own vehicle files, besides the shipped library (without --case:
    /// a case's studies use the case store's library, as its runs do).
    #[arg(long, value_name = "DIR", conflicts_with = "case")]
    library: Vec<PathBuf>,
    #[command(flatten)]
    store: StoreArgs,
}

impl StudyArgs {
    /// The case store a study with `--case` records in (see [`crate::store_file`]).
    pub(crate) fn store_file(&self) -> Option<&Path> {
        self.case.as_ref().and(crate::store_file(&self.store))
    }
}

/// Progress on standard error when it is a terminal (a log file gets only the summary).
fn progress(done: usize, total: usize) {
    if std::io::stderr().is_terminal() && (done.is_multiple_of(50) || done == total) {
        let mut e = std::io::stderr();
        let _ = write!(e, "\r{done} / {total} runs");
        if done == total {
            let _ = writeln!(e);
        }
    }
}

fn study_failure(path: &str, e: StudyError) -> Failure {
    match e {
        StudyError::Input(lines) => {
            Failure::input(lines.iter().map(|l| format!("error: {path}: {l}")).collect::<Vec<_>>().join("\n"))
        }
        e @ StudyError::Cancelled { .. } => Failure::other(format!("error: {e}")),
    }
}

/// A case's study failed: the specification's own errors are named by its file, as without
/// `--case`; the rest (the case, its scenario, the store) as any case command names them.
fn case_study_failure(spec_name: &str, e: recontour_app::AppError) -> Failure {
    match e {
        recontour_app::AppError::Spec(lines) => study_failure(spec_name, StudyError::Input(lines)),
        e => app_failure(e),
    }
}

fn scenario_file(path: &str, library: &[PathBuf]) -> Result<recontour_engine::Scenario, Failure> {
    let p = Path::new(path);
    let text = read(p)?;
    let s = recontour_engine::json::parse_scenario(&text).map_err(|e| input_errors(p, &e))?;
    crate::vehicles::library(library)?.resolve(&s).map_err(|e| input_errors(p, &e))
}

/// The case's scenario text when SCENARIO is a file, else `None` (a stored name).
fn case_text(scenario: &str) -> Result<Option<String>, Failure> {
    let p = Path::new(scenario);
    if p.is_file() { Ok(Some(read(p)?)) } else { Ok(None) }
}

pub fn montecarlo(
    scenario: &str,
    spec_path: &Path,
    n: usize,
    seed: u64,
    out: Option<&Path>,
    json: bool,
    a: &StudyArgs,
) -> Result<(), Failure> {
    let spec =
        recontour_uncertainty::montecarlo::parse_spec(&read(spec_path)?).map_err(|e| input_errors(spec_path, &[e]))?;
    let cancel = AtomicBool::new(false);
    let monitor = Flag { cancel: &cancel, on_progress: progress };
    let spec_name = spec_path.display().to_string();
    match &a.case {
        None => {
            let s = scenario_file(scenario, &a.library)?;
            let r = recontour_uncertainty::montecarlo::run(&s, &spec, n, seed, &monitor)
                .map_err(|e| study_failure(&spec_name, e))?;
            emit(&r, out, json, &crate::summary::montecarlo(&r), true)
        }
        Some(case) => {
            let text = case_text(scenario)?;
            runtime()?.block_on(async {
                let store = open(&a.store).await?;
                let source = scenario_source(scenario, text.as_deref())?;
                let r = recontour_app::studies::montecarlo(&store, case, source, &spec, n, seed, &monitor).await;
                store.close().await;
                let st = r.map_err(|e| case_study_failure(&spec_name, e))?;
                emit(&st.result, out, json, &crate::summary::montecarlo(&st.result), true)?;
                if !json {
                    say!(
                        "study {} recorded in case {case} (scenario '{}' version {})",
                        st.run.uuid,
                        st.scenario.name,
                        st.scenario.version
                    );
                }
                Ok(())
            })
        }
    }
}

pub fn fit(
    scenario: &str,
    unknowns: &Path,
    out: Option<&Path>,
    scenario_out: Option<&Path>,
    json: bool,
    a: &StudyArgs,
) -> Result<(), Failure> {
    let spec = recontour_uncertainty::fit::parse_spec(&read(unknowns)?).map_err(|e| input_errors(unknowns, &[e]))?;
    let cancel = AtomicBool::new(false);
    let monitor = Flag { cancel: &cancel, on_progress: progress };
    let spec_name = unknowns.display().to_string();
    let write_scenario = |s: &recontour_engine::Scenario| -> Result<(), Failure> {
        if let Some(p) = scenario_out {
            let bytes = serde_json::to_vec_pretty(s).map_err(|e| Failure::other(format!("error: {e}")))?;
            write_atomic(p, &bytes)?;
        }
        Ok(())
    };
    match &a.case {
        None => {
            let s = scenario_file(scenario, &a.library)?;
            let r = recontour_uncertainty::fit::fit(&s, &spec, &monitor).map_err(|e| study_failure(&spec_name, e))?;
            write_scenario(&r.scenario)?;
            emit(&r, out, json, &crate::summary::fit(&r), true)
        }
        Some(case) => {
            let text = case_text(scenario)?;
            runtime()?.block_on(async {
                let store = open(&a.store).await?;
                let source = scenario_source(scenario, text.as_deref())?;
                let r = recontour_app::studies::fit(&store, case, source, &spec, &monitor).await;
                store.close().await;
                let st = r.map_err(|e| case_study_failure(&spec_name, e))?;
                write_scenario(&st.result.scenario)?;
                emit(&st.result, out, json, &crate::summary::fit(&st.result), true)?;
                if !json {
                    say!(
                        "fit {} recorded in case {case} (scenario '{}' version {})",
                        st.run.uuid,
                        st.scenario.name,
                        st.scenario.version
                    );
                }
                Ok(())
            })
        }
    }
}
