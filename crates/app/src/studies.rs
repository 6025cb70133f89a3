//! Monte Carlo studies and backward fits of a case's scenario, recorded in the case.
//!
//! A study is recorded like any run (immutable, audited) with `model` `montecarlo` or `fit`: its
//! input is the exact scenario studied (library vehicles resolved) with the spec, the sample
//! count and the seed; its result is the `recontour-montecarlo-result/1` or
//! `recontour-fit-result/1`. A cancelled study records nothing.

use std::time::Instant;

use recontour_store::{NewRun, Run, ScenarioVersion, Store};
use recontour_uncertainty::fit::{FitResult, FitSpec};
use recontour_uncertainty::montecarlo::{McResult, Spec};
use recontour_uncertainty::{Monitor, StudyError};
use serde::{Deserialize, Serialize};

use crate::{AppError, Result, ScenarioSource, load_scenario};

pub const MONTECARLO: &str = "montecarlo";
pub const FIT: &str = "fit";

/// What a Monte Carlo study ran on, as recorded.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct McInput {
    pub scenario: recontour_engine::Scenario,
    pub spec: Spec,
    pub samples: usize,
    pub seed: u64,
}

/// What a fit ran on, as recorded.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct FitInput {
    pub scenario: recontour_engine::Scenario,
    pub spec: FitSpec,
}

/// A recorded study.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Study<T> {
    pub run: Run,
    pub scenario: ScenarioVersion,
    pub result: T,
}

fn study_error(e: StudyError) -> AppError {
    match e {
        StudyError::Input(m) => AppError::Spec(m),
        StudyError::Cancelled { done, total } => {
            AppError::Input(vec![format!("the study was cancelled after {done} of {total} runs; nothing was recorded")])
        }
    }
}

async fn record<I: Serialize, R: Serialize>(
    store: &Store,
    case: &str,
    version: &ScenarioVersion,
    model: &str,
    input: &I,
    result: &R,
    started: Instant,
) -> Result<Run> {
    let encode = |e: serde_json::Error| AppError::Input(vec![format!("cannot encode: {e}")]);
    Ok(store
        .record_run(
            case,
            &version.uuid,
            &NewRun {
                model: model.into(),
                scenario_json: serde_json::to_string(input).map_err(encode)?,
                engine_version: recontour_engine::VERSION.into(),
                result_json: serde_json::to_string(result).map_err(encode)?,
                duration_ms: started.elapsed().as_secs_f64() * 1000.0,
            },
        )
        .await?)
}

/// Runs a Monte Carlo study of a case's scenario and records it. The samples run on rayon's
/// threads; this call waits for them.
pub async fn montecarlo(
    store: &Store,
    case: &str,
    source: ScenarioSource<'_>,
    spec: &Spec,
    samples: usize,
    seed: u64,
    monitor: &dyn Monitor,
) -> Result<Study<McResult>> {
    let loaded = load_scenario(store, case, source).await?;
    let started = Instant::now();
    let result =
        recontour_uncertainty::montecarlo::run(&loaded.scenario, spec, samples, seed, monitor).map_err(study_error)?;
    let (version, _) = loaded.save(store, case).await?;
    let input = McInput { scenario: loaded.scenario, spec: spec.clone(), samples, seed };
    let run = record(store, case, &version, MONTECARLO, &input, &result, started).await?;
    Ok(Study { run, scenario: version, result })
}

/// Fits the unknowns of a case's scenario to its measurements and records the fit.
pub async fn fit(
    store: &Store,
    case: &str,
    source: ScenarioSource<'_>,
    spec: &FitSpec,
    monitor: &dyn Monitor,
) -> Result<Study<FitResult>> {
    let loaded = load_scenario(store, case, source).await?;
    let started = Instant::now();
    let result = recontour_uncertainty::fit::fit(&loaded.scenario, spec, monitor).map_err(study_error)?;
    let (version, _) = loaded.save(store, case).await?;
    let input = FitInput { scenario: loaded.scenario, spec: spec.clone() };
    let run = record(store, case, &version, FIT, &input, &result, started).await?;
    Ok(Study { run, scenario: version, result })
}

/// A recorded study read back.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum StudyView {
    Montecarlo { run: Run, input: Box<McInput>, result: Box<McResult> },
    Fit { run: Run, input: Box<FitInput>, result: Box<FitResult> },
}

/// Reads a recorded study back.
pub async fn study_view(store: &Store, run_uuid: &str) -> Result<StudyView> {
    let (run, input, result) = store.run_data(run_uuid).await?;
    let bad = |what: &str, e: serde_json::Error| {
        AppError::Input(vec![format!("run {run_uuid}: the stored {what} cannot be read by this version: {e}")])
    };
    match run.model.as_str() {
        MONTECARLO => Ok(StudyView::Montecarlo {
            input: Box::new(serde_json::from_str(&input).map_err(|e| bad("study input", e))?),
            result: Box::new(serde_json::from_str(&result).map_err(|e| bad("study result", e))?),
            run,
        }),
        FIT => Ok(StudyView::Fit {
            input: Box::new(serde_json::from_str(&input).map_err(|e| bad("fit input", e))?),
            result: Box::new(serde_json::from_str(&result).map_err(|e| bad("fit result", e))?),
            run,
        }),
        other => Err(AppError::Input(vec![format!("run {run_uuid} is a {other} run, not a study")])),
    }
}

/// The case's recorded studies of one scenario version, oldest first.
pub async fn studies_of(store: &Store, case: &str, scenario_uuid: &str) -> Result<Vec<StudyView>> {
    let detail = store.case_detail(case).await?;
    let mut out = Vec::new();
    for r in detail.runs.iter().filter(|r| r.scenario_uuid == scenario_uuid) {
        if r.model == MONTECARLO || r.model == FIT {
            out.push(study_view(store, &r.uuid).await?);
        }
    }
    Ok(out)
}
