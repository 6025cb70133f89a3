//! Monte Carlo: the spread of the results when the inputs are uncertain.
//!
//! Sample `i` draws its inputs from a ChaCha8 generator seeded with the study's seed on stream
//! `i`, so each sample is fixed by (seed, i) alone: the same seed gives the same samples, and so
//! bit-identical percentiles, on one thread or many. Samples run in parallel (rayon) and are
//! summarised in index order.

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rayon::prelude::*;
use recontour_engine::Scenario;
use recontour_engine::result::{EngineInfo, Rest, SimResult};
use serde::{Deserialize, Serialize};

use crate::distribution::Distribution;
use crate::stats::{DEFAULT_BINS, Stats, proportion_interval, summarise};
use crate::{Counter, Monitor, Result, RunFailure, StudyError, Template, measure};

pub const SPEC_FORMAT: &str = "recontour-montecarlo/1";
pub const RESULT_FORMAT: &str = "recontour-montecarlo-result/1";
/// Largest study accepted in one call (its samples are all kept in the result).
pub const MAX_SAMPLES: usize = 1_000_000;

/// Default tolerances of "within the measured rest position and crush".
pub const REST_DISTANCE_M: f64 = 1.0;
pub const REST_HEADING_DEG: f64 = 15.0;
pub const CRUSH_RMS_M: f64 = 0.05;

/// `recontour-montecarlo/1`: which scenario numbers are uncertain, and how.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Spec {
    pub format: String,
    pub parameters: Vec<Parameter>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceptance: Option<Acceptance>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub histogram_bins: Option<usize>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// JSON Pointer into the resolved scenario, e.g. `/vehicles/0/velocity/speed_kmh`.
    pub path: String,
    /// What the expert calls it ("speed of A"); defaults to the path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    pub distribution: Distribution,
}

/// When a sample counts as "within" the measurements of a vehicle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Acceptance {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_distance_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_heading_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crush_rms_m: Option<f64>,
}

/// `recontour-montecarlo-result/1`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct McResult {
    pub format: String,
    pub engine: EngineInfo,
    /// Of the resolved scenario the samples vary (as in `recontour-result/1`).
    pub scenario_sha256: String,
    /// The spec with every default filled in (nominal means and modes, tolerances, bins).
    pub spec: Spec,
    pub samples_requested: usize,
    pub seed: u64,
    pub generator: String,
    pub percentile_method: String,
    /// Samples that ran to the end.
    pub completed: usize,
    /// Samples the engine refused (their error is in `samples`).
    pub failed: usize,
    pub parameters: Vec<ParameterSummary>,
    pub vehicles: Vec<VehicleSummary>,
    /// Fraction of completed samples within every measurement of every vehicle; `null` when the
    /// scenario has no measurements.
    pub within_all_fraction: Option<f64>,
    /// Exact (Clopper–Pearson) 95 % interval of `within_all_fraction` as a probability
    /// ([`crate::stats::proportion_interval`]); absent in results written before it was added.
    #[serde(default)]
    #[cfg_attr(feature = "ts", ts(optional = nullable))]
    pub within_all_fraction_ci95: Option<[f64; 2]>,
    pub samples: Vec<Sample>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct ParameterSummary {
    pub path: String,
    pub label: String,
    pub nominal: f64,
    /// Of the values drawn.
    pub stats: Option<Stats>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct VehicleSummary {
    pub id: String,
    pub delta_v_kmh: Option<Stats>,
    pub vf_kmh: Option<Stats>,
    pub deformation_energy_j: Option<Stats>,
    /// Over the samples in which the vehicle came to rest.
    pub rest_x_m: Option<Stats>,
    pub rest_y_m: Option<Stats>,
    /// Unwrapped to within 180° of the first sample's, so a spread across ±180° stays one range.
    pub rest_heading_deg: Option<Stats>,
    /// Completed samples in which the vehicle was still moving at `max_time_s`.
    pub not_at_rest: usize,
    /// Fraction of completed samples within the measured rest position (`null`: none measured).
    pub within_rest_fraction: Option<f64>,
    pub within_crush_fraction: Option<f64>,
    /// Exact 95 % intervals of the two fractions as probabilities, as `within_all_fraction_ci95`.
    #[serde(default)]
    #[cfg_attr(feature = "ts", ts(optional = nullable))]
    pub within_rest_fraction_ci95: Option<[f64; 2]>,
    #[serde(default)]
    #[cfg_attr(feature = "ts", ts(optional = nullable))]
    pub within_crush_fraction_ci95: Option<[f64; 2]>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Sample {
    pub index: usize,
    /// The drawn values, in the order of `spec.parameters`.
    pub inputs: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    pub vehicles: Vec<SampleVehicle>,
    pub within_all: Option<bool>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct SampleVehicle {
    pub delta_v_kmh: f64,
    pub vf_kmh: f64,
    pub deformation_energy_j: f64,
    pub rest: Option<Rest>,
    /// From the measured rest position, when there is one and the vehicle stopped.
    pub rest_distance_m: Option<f64>,
    pub rest_heading_error_deg: Option<f64>,
    pub crush_rms_m: Option<f64>,
    pub within_rest: Option<bool>,
    pub within_crush: Option<bool>,
}

/// Reads a spec, naming the JSON path of what is wrong.
pub fn parse_spec(text: &str) -> std::result::Result<Spec, recontour_engine::InputError> {
    let s: Spec = recontour_engine::json::parse(text)?;
    recontour_engine::scenario::check_format(&s.format, SPEC_FORMAT, "format")?;
    Ok(s)
}

struct Prepared<'a> {
    template: Template,
    pointers: Vec<&'a str>,
    distributions: Vec<Distribution>,
    spec: Spec,
    nominals: Vec<f64>,
    tol: (f64, f64, f64),
}

fn prepare<'a>(scenario: &Scenario, spec: &'a Spec, n: usize) -> Result<Prepared<'a>> {
    let template = Template::new(scenario)?;
    let mut errors = Vec::new();
    // The same rule as when the file is read: a later minor version (`/1.1`) is read too.
    if let Err(e) = recontour_engine::scenario::check_format(&spec.format, SPEC_FORMAT, "format") {
        errors.push(format!("format: {}", e.message));
    }
    if n == 0 || n > MAX_SAMPLES {
        errors.push(format!("samples: {n} is outside 1..={MAX_SAMPLES}"));
    }
    let mut resolved = spec.clone();
    let mut nominals = Vec::new();
    let mut distributions = Vec::new();
    for (k, p) in spec.parameters.iter().enumerate() {
        let place = format!("parameters[{k}].path");
        if spec.parameters[..k].iter().any(|q| q.path == p.path) {
            errors.push(format!("{place}: '{}' is given twice", p.path));
        }
        match template.nominal(&p.path, &place) {
            Ok(nominal) => match p.distribution.resolved(nominal) {
                Ok(d) => {
                    nominals.push(nominal);
                    resolved.parameters[k].distribution = d.clone();
                    resolved.parameters[k].label.get_or_insert_with(|| p.path.clone());
                    distributions.push(d);
                }
                Err(e) => errors.push(format!("parameters[{k}].distribution: {e}")),
            },
            Err(e) => errors.push(e),
        }
    }
    let a = spec.acceptance.clone().unwrap_or(Acceptance {
        rest_distance_m: None,
        rest_heading_deg: None,
        crush_rms_m: None,
    });
    let tol = (
        a.rest_distance_m.unwrap_or(REST_DISTANCE_M),
        a.rest_heading_deg.unwrap_or(REST_HEADING_DEG),
        a.crush_rms_m.unwrap_or(CRUSH_RMS_M),
    );
    for (name, v) in [("rest_distance_m", tol.0), ("rest_heading_deg", tol.1), ("crush_rms_m", tol.2)] {
        if !(v >= 0.0) || !v.is_finite() {
            errors.push(format!("acceptance.{name}: must be zero or positive, got {v}"));
        }
    }
    resolved.acceptance =
        Some(Acceptance { rest_distance_m: Some(tol.0), rest_heading_deg: Some(tol.1), crush_rms_m: Some(tol.2) });
    let bins = spec.histogram_bins.unwrap_or(DEFAULT_BINS);
    if bins == 0 || bins > 1000 {
        errors.push(format!("histogram_bins: {bins} is outside 1..=1000"));
    }
    resolved.histogram_bins = Some(bins);
    if !errors.is_empty() {
        return Err(StudyError::Input(errors));
    }
    Ok(Prepared {
        template,
        pointers: spec.parameters.iter().map(|p| p.path.as_str()).collect(),
        distributions,
        spec: resolved,
        nominals,
        tol,
    })
}

/// Runs `n` samples of `scenario` (library vehicles resolved) under `spec`.
pub fn run(scenario: &Scenario, spec: &Spec, n: usize, seed: u64, monitor: &dyn Monitor) -> Result<McResult> {
    let prep = prepare(scenario, spec, n)?;
    let counter = Counter::new(n, monitor);
    let samples: std::result::Result<Vec<Sample>, ()> = (0..n)
        .into_par_iter()
        .map(|i| {
            if monitor.cancelled() {
                return Err(());
            }
            let s = sample(&prep, seed, i, monitor)?;
            counter.tick();
            Ok(s)
        })
        .collect();
    let samples = samples.map_err(|()| StudyError::Cancelled { done: counter.done(), total: n })?;
    Ok(summarise_samples(scenario, prep, samples, n, seed))
}

/// Sample `i`; `Err` if the monitor cancelled it (checked after every time step, so a cancel
/// takes effect within one step of each running sample, not after whole samples).
fn sample(prep: &Prepared, seed: u64, i: usize, monitor: &dyn Monitor) -> std::result::Result<Sample, ()> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(i as u64);
    let inputs: Vec<f64> = prep.distributions.iter().map(|d| d.sample(&mut rng)).collect();
    let failed =
        |e: String| Sample { index: i, inputs: inputs.clone(), error: Some(e), vehicles: vec![], within_all: None };
    let s = match prep.template.with(&prep.pointers, &inputs) {
        Ok(s) => s,
        Err(e) => return Ok(failed(e)),
    };
    let r = match crate::simulate(&s, monitor) {
        Ok(r) => r,
        Err(RunFailure::Input(e)) => return Ok(failed(e)),
        Err(RunFailure::Cancelled) => return Err(()),
    };
    Ok(judge(&s, &r, prep.tol, i, inputs))
}

/// One sample's outcome against the measurements of its scenario.
fn judge(s: &Scenario, r: &SimResult, tol: (f64, f64, f64), index: usize, inputs: Vec<f64>) -> Sample {
    let mut any = false;
    let mut all = true;
    let vehicles = s
        .vehicles
        .iter()
        .zip(&r.vehicles)
        .map(|(sv, v)| {
            let m = sv.measured.as_ref();
            let within_rest = m
                .and_then(|m| m.rest.as_ref())
                .map(|_| v.rest_error.as_ref().is_some_and(|e| e.distance_m <= tol.0 && e.heading_deg.abs() <= tol.1));
            let crush_rms_m = m.and_then(|m| m.crush_m.as_ref()).map(|c| measure::crush_rms_m(v, c));
            let within_crush = crush_rms_m.map(|x| x <= tol.2);
            for w in [within_rest, within_crush].into_iter().flatten() {
                any = true;
                all &= w;
            }
            SampleVehicle {
                delta_v_kmh: v.delta_v_kmh,
                vf_kmh: v.vf_kmh,
                deformation_energy_j: v.deformation_energy_j,
                rest: v.rest.clone(),
                rest_distance_m: v.rest_error.as_ref().map(|e| e.distance_m),
                rest_heading_error_deg: v.rest_error.as_ref().map(|e| e.heading_deg),
                crush_rms_m,
                within_rest,
                within_crush,
            }
        })
        .collect();
    Sample { index, inputs, error: None, vehicles, within_all: any.then_some(all) }
}

fn summarise_samples(scenario: &Scenario, prep: Prepared, samples: Vec<Sample>, n: usize, seed: u64) -> McResult {
    let bins = prep.spec.histogram_bins.unwrap_or(DEFAULT_BINS);
    let ok: Vec<&Sample> = samples.iter().filter(|s| s.error.is_none()).collect();
    let fraction = |hits: usize, of: usize| if of == 0 { 0.0 } else { hits as f64 / of as f64 };
    // Hits of the completed samples, where any sample was judged.
    let hits = |flags: &[bool]| (!flags.is_empty()).then(|| flags.iter().filter(|&&b| b).count());
    let parameters = prep
        .spec
        .parameters
        .iter()
        .enumerate()
        .map(|(k, p)| ParameterSummary {
            path: p.path.clone(),
            label: p.label.clone().unwrap_or_else(|| p.path.clone()),
            nominal: prep.nominals[k],
            stats: summarise(&samples.iter().map(|s| s.inputs[k]).collect::<Vec<_>>(), bins),
        })
        .collect();
    let vehicles = scenario
        .vehicles
        .iter()
        .enumerate()
        .map(|(j, sv)| {
            let of = |f: &dyn Fn(&SampleVehicle) -> Option<f64>| -> Vec<f64> {
                ok.iter().filter_map(|s| s.vehicles.get(j).and_then(f)).collect()
            };
            let rests: Vec<&Rest> = ok.iter().filter_map(|s| s.vehicles.get(j)?.rest.as_ref()).collect();
            let reference = rests.first().map(|r| r.heading_deg).unwrap_or(0.0);
            let headings: Vec<f64> = rests.iter().map(|r| unwrap_deg(r.heading_deg, reference)).collect();
            let count = |f: &dyn Fn(&SampleVehicle) -> Option<bool>| -> Option<usize> {
                hits(&ok.iter().filter_map(|s| s.vehicles.get(j).and_then(f)).collect::<Vec<_>>())
            };
            let (rest_hits, crush_hits) = (count(&|v| v.within_rest), count(&|v| v.within_crush));
            VehicleSummary {
                id: sv.id.clone(),
                delta_v_kmh: summarise(&of(&|v| Some(v.delta_v_kmh)), bins),
                vf_kmh: summarise(&of(&|v| Some(v.vf_kmh)), bins),
                deformation_energy_j: summarise(&of(&|v| Some(v.deformation_energy_j)), bins),
                rest_x_m: summarise(&rests.iter().map(|r| r.x_m).collect::<Vec<_>>(), bins),
                rest_y_m: summarise(&rests.iter().map(|r| r.y_m).collect::<Vec<_>>(), bins),
                rest_heading_deg: summarise(&headings, bins),
                not_at_rest: ok.len() - rests.len(),
                within_rest_fraction: rest_hits.map(|h| fraction(h, ok.len())),
                within_crush_fraction: crush_hits.map(|h| fraction(h, ok.len())),
                within_rest_fraction_ci95: rest_hits.and_then(|h| proportion_interval(h, ok.len())),
                within_crush_fraction_ci95: crush_hits.and_then(|h| proportion_interval(h, ok.len())),
            }
        })
        .collect();
    let judged: Vec<bool> = ok.iter().filter_map(|s| s.within_all).collect();
    let all_hits = hits(&judged);
    McResult {
        format: RESULT_FORMAT.into(),
        engine: EngineInfo { name: "recontour-engine".into(), version: recontour_engine::VERSION.into() },
        scenario_sha256: prep.template.sha256(),
        completed: ok.len(),
        failed: samples.len() - ok.len(),
        spec: prep.spec,
        samples_requested: n,
        seed,
        generator: "ChaCha8 seeded with the seed, stream = sample index (rand 0.10)".into(),
        percentile_method: "linear between order statistics (Hyndman-Fan type 7)".into(),
        parameters,
        vehicles,
        within_all_fraction: all_hits.map(|h| fraction(h, ok.len())),
        within_all_fraction_ci95: all_hits.and_then(|h| proportion_interval(h, ok.len())),
        samples,
    }
}

/// `deg` shifted by whole turns to within 180° of `reference`; unchanged (bit for bit) when it
/// already is.
fn unwrap_deg(deg: f64, reference: f64) -> f64 {
    let turns = ((deg - reference) / 360.0).round();
    if turns == 0.0 { deg } else { deg - 360.0 * turns }
}
