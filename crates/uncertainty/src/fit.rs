//! Backward reconstruction: the unknowns (usually the pre-impact speeds) that best reproduce what
//! was measured.
//!
//! The misfit is a weighted least-squares sum `Σ ((computed − measured) / sd)²` over the chosen
//! measurements: rest positions and headings (`measured.rest` of the scenario), crush profiles
//! (`measured.crush_m`) and EDR delta-V (given in the spec). Each measurement's weight is
//! `1 / sd²`: the sd says how well it is known. The search is argmin's Nelder–Mead (derivative
//! free: the run-out to rest is not smooth enough for gradients), over unknowns scaled to their
//! bounds, with a second, smaller simplex restarted at the first one's best point (the usual guard
//! against a simplex that collapsed early). Outside the bounds the cost is that of the nearest
//! point inside plus a steep penalty, so the simplex is pushed back in.
//!
//! At the best point the misfit's Jacobian (central differences, in parallel) gives, to first
//! order (Gauss–Newton): each unknown's standard error from the measurement sds, how the answer
//! moves per unit of each measurement, and how it moves when a fixed input (friction, masses, …)
//! is changed by a stated step.

use std::sync::Mutex;

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use recontour_engine::Scenario;
use recontour_engine::result::{EngineInfo, SimResult};
use serde::{Deserialize, Serialize};

use crate::{Counter, Monitor, Result, RunFailure, StudyError, Template, measure};

pub const SPEC_FORMAT: &str = "recontour-fit/1";
pub const RESULT_FORMAT: &str = "recontour-fit-result/1";

/// Defaults of the measurement sds (how well each kind is usually known at a scene).
pub const REST_SD_M: f64 = 0.25;
pub const REST_HEADING_SD_DEG: f64 = 5.0;
pub const CRUSH_SD_M: f64 = 0.05;
pub const DELTA_V_SD_KMH: f64 = 2.0;
pub const MAX_EVALUATIONS: usize = 400;
/// Each normalised residual of a rest position a result does not have (results written before
/// `end` existed).
pub const NOT_AT_REST_RESIDUAL: f64 = 1.0e3;
/// Penalty per squared scaled distance outside the bounds.
const BOUND_PENALTY: f64 = 1.0e8;

/// `recontour-fit/1`: the unknowns, the measurements to fit and the inputs to test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct FitSpec {
    pub format: String,
    pub unknowns: Vec<Unknown>,
    /// Default: every `measured.rest` and `measured.crush_m` of the scenario, with default sds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measurements: Option<Vec<Measurement>>,
    /// Fixed inputs whose influence on the answer is reported. Default: the road friction, the
    /// inter-vehicle friction when given, and each vehicle's mass.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<Vec<SensitivityInput>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_evaluations: Option<usize>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Unknown {
    /// JSON Pointer into the resolved scenario, e.g. `/vehicles/0/velocity/speed_kmh`.
    pub path: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    pub min: f64,
    pub max: f64,
    /// Starting guess; default: the scenario's value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Measurement {
    /// The vehicle's `measured.rest` in the scenario.
    Rest {
        vehicle: String,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        sd_m: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        sd_heading_deg: Option<f64>,
    },
    /// The vehicle's `measured.crush_m` in the scenario.
    Crush {
        vehicle: String,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        sd_m: Option<f64>,
    },
    /// A delta-V read from the vehicle's event data recorder.
    DeltaV {
        vehicle: String,
        delta_v_kmh: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        sd_kmh: Option<f64>,
    },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct SensitivityInput {
    pub path: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// The change tested (both ways). Default: 5 % of the value (0.05 for a value below 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
}

/// `recontour-fit-result/1`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct FitResult {
    pub format: String,
    pub engine: EngineInfo,
    /// Of the resolved scenario before fitting.
    pub scenario_sha256: String,
    /// The spec with every default filled in (starts, measurements and sds, inputs, budget).
    pub spec: FitSpec,
    pub method: String,
    /// Whether the simplex converged (rather than running out of evaluations).
    pub converged: bool,
    pub termination: String,
    pub evaluations: usize,
    /// `Σ ((computed − measured) / sd)²` at the best point.
    pub cost: f64,
    pub unknowns: Vec<FittedUnknown>,
    pub residuals: Vec<Residual>,
    pub sensitivity: Sensitivity,
    /// The scenario with the fitted values, and its run (without history).
    pub scenario: Scenario,
    pub result: SimResult,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct FittedUnknown {
    pub path: String,
    pub label: String,
    pub start: f64,
    pub value: f64,
    pub min: f64,
    pub max: f64,
    /// Within 0.1 % of the range of a bound: the measurements may want a value outside it.
    pub at_bound: bool,
    /// One standard error from the measurement sds (first order); `null` if not identifiable.
    pub standard_error: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Residual {
    /// E.g. "rest A x", "crush B C3", "delta-V A".
    pub measurement: String,
    pub unit: String,
    pub measured: f64,
    /// `null` only when the result has no position to compare.
    pub computed: Option<f64>,
    /// Set when the vehicle was still moving at the end of the run, so `computed` is where it was
    /// then rather than a rest position.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    pub sd: f64,
    /// `(computed − measured) / sd` (headings wrapped to ±180°).
    pub normalised: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Sensitivity {
    /// Whether the measurements determine every unknown (the Gauss–Newton matrix is invertible).
    pub identifiable: bool,
    pub note: String,
    /// Per measurement (in `residuals` order): the change of each unknown per unit of it.
    pub to_measurements: Vec<Vec<f64>>,
    pub to_inputs: Vec<InputSensitivity>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct InputSensitivity {
    pub path: String,
    pub label: String,
    pub nominal: f64,
    pub step: f64,
    /// The change of each unknown (in `unknowns` order) when the input grows by `step`.
    pub change: Vec<f64>,
}

/// Reads a spec, naming the JSON path of what is wrong.
pub fn parse_spec(text: &str) -> std::result::Result<FitSpec, recontour_engine::InputError> {
    let s: FitSpec = recontour_engine::json::parse(text)?;
    recontour_engine::scenario::check_format(&s.format, SPEC_FORMAT, "format")?;
    Ok(s)
}

/// One scalar measurement: where it comes from and how well it is known.
#[derive(Clone)]
struct Component {
    label: String,
    unit: &'static str,
    vehicle: usize,
    what: What,
    measured: f64,
    sd: f64,
}

#[derive(Clone, Copy)]
enum What {
    RestX,
    RestY,
    RestHeading,
    Crush { station: usize, of: usize },
    DeltaV,
}

impl Component {
    /// `(computed, normalised)` for one run. A vehicle still moving when the run ends is
    /// compared by where it was then: the misfit stays continuous, so the search can move on.
    fn evaluate(&self, r: &SimResult, measured_crush: &[f64]) -> (Option<f64>, f64) {
        let v = &r.vehicles[self.vehicle];
        let place = v.rest.as_ref().or(v.end.as_ref());
        let computed = match self.what {
            What::RestX => place.map(|p| p.x_m),
            What::RestY => place.map(|p| p.y_m),
            What::RestHeading => place.map(|p| p.heading_deg),
            What::Crush { station, of } => {
                debug_assert_eq!(measured_crush.len(), of);
                Some(measure::crush_differences(&v.crush_profile_m, measured_crush)[station] + self.measured)
            }
            What::DeltaV => Some(v.delta_v_kmh),
        };
        let normalised = match computed {
            Some(c) => {
                let mut d = c - self.measured;
                if matches!(self.what, What::RestHeading) {
                    d = (d + 180.0).rem_euclid(360.0) - 180.0;
                }
                d / self.sd
            }
            None => NOT_AT_REST_RESIDUAL,
        };
        (computed, normalised)
    }
}

struct Problem<'a> {
    template: Template,
    pointers: Vec<&'a str>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    components: Vec<Component>,
    /// Measured crush per vehicle (empty where none is fitted).
    crush: Vec<Vec<f64>>,
    monitor: &'a dyn Monitor,
    counter: Counter<'a>,
    budget: usize,
    best: Mutex<Option<(f64, Vec<f64>)>>,
}

enum Stop {
    Cancelled,
    Budget,
    Input(String),
}

impl Problem<'_> {
    fn physical(&self, u: &[f64]) -> Vec<f64> {
        u.iter().enumerate().map(|(k, &u)| self.lo[k] + u.clamp(0.0, 1.0) * (self.hi[k] - self.lo[k])).collect()
    }

    fn run_at(&self, pointers: &[&str], values: &[f64]) -> std::result::Result<(Scenario, SimResult), Stop> {
        let s = self.template.with(pointers, values).map_err(Stop::Input)?;
        let r = crate::simulate(&s, self.monitor).map_err(|e| match e {
            RunFailure::Cancelled => Stop::Cancelled,
            RunFailure::Input(m) => Stop::Input(m),
        })?;
        Ok((s, r))
    }

    fn residuals(&self, r: &SimResult) -> Vec<f64> {
        self.components.iter().map(|c| c.evaluate(r, &self.crush[c.vehicle]).1).collect()
    }

    /// Cost at scaled point `u`, counted against the budget.
    fn cost_at(&self, u: &[f64]) -> std::result::Result<f64, Stop> {
        if self.monitor.cancelled() {
            return Err(Stop::Cancelled);
        }
        if self.counter.done() >= self.budget {
            return Err(Stop::Budget);
        }
        let x = self.physical(u);
        let (_, r) = self.run_at(&self.pointers, &x)?;
        self.counter.tick();
        let outside: f64 = u.iter().map(|&u| (u - u.clamp(0.0, 1.0)).powi(2)).sum();
        let cost = self.residuals(&r).iter().map(|r| r * r).sum::<f64>() + BOUND_PENALTY * outside;
        let mut best = self.best.lock().unwrap_or_else(|e| e.into_inner());
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            *best = Some((cost, u.iter().map(|u| u.clamp(0.0, 1.0)).collect()));
        }
        Ok(cost)
    }
}

/// The argmin view of a [`Problem`]; a stop travels as an error and is read back from `stop`.
struct Objective<'p, 'a> {
    problem: &'p Problem<'a>,
    stop: &'p Mutex<Option<Stop>>,
    /// The first simplex's costs, evaluated before argmin starts (see [`simplex`]), each handed
    /// out once.
    first: Mutex<Vec<(Vec<f64>, f64)>>,
}

impl CostFunction for Objective<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        let mut first = self.first.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(k) = first.iter().position(|(p, _)| p == u) {
            return Ok(first.swap_remove(k).1);
        }
        drop(first);
        self.problem.cost_at(u).map_err(|stop| {
            *self.stop.lock().unwrap_or_else(|e| e.into_inner()) = Some(stop);
            argmin::core::Error::msg("stopped")
        })
    }
}

/// Fits `spec.unknowns` of `scenario` (library vehicles resolved) to its measurements.
pub fn fit(scenario: &Scenario, spec: &FitSpec, monitor: &dyn Monitor) -> Result<FitResult> {
    let template = Template::new(scenario)?;
    let (resolved, components, crush, inputs) = resolve_spec(scenario, spec, &template)?;
    let budget = resolved.max_evaluations.unwrap_or(MAX_EVALUATIONS);
    let n = resolved.unknowns.len();
    let extra = 2 * n + 2 * inputs.len() + 1;
    let problem = Problem {
        pointers: resolved.unknowns.iter().map(|u| u.path.as_str()).collect(),
        lo: resolved.unknowns.iter().map(|u| u.min).collect(),
        hi: resolved.unknowns.iter().map(|u| u.max).collect(),
        template,
        components,
        crush,
        monitor,
        counter: Counter::new(budget + extra, monitor),
        budget,
        best: Mutex::new(None),
    };
    let start: Vec<f64> =
        resolved.unknowns.iter().map(|u| (u.start.unwrap_or(u.min) - u.min) / (u.max - u.min)).collect();
    let mut converged = false;
    let mut termination = String::new();
    for step in [0.1, 0.02] {
        let from = match problem.best.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
            Some((_, u)) => u.clone(),
            None => start.clone(),
        };
        let (ok, why) = simplex(&problem, &from, step)?;
        converged = ok;
        termination = why;
        if !ok {
            break;
        }
    }
    let best_u = problem.best.lock().unwrap_or_else(|e| e.into_inner()).clone();
    let (cost, u) = best_u.ok_or_else(|| StudyError::Input(vec!["the fit made no evaluation".into()]))?;
    let evaluations = problem.counter.done();
    let x = problem.physical(&u);
    let stop = |s: Stop| match s {
        Stop::Cancelled | Stop::Budget => StudyError::Cancelled { done: problem.counter.done(), total: budget + extra },
        Stop::Input(m) => StudyError::Input(vec![m]),
    };
    let (fitted, result) = problem.run_at(&problem.pointers, &x).map_err(stop)?;
    problem.counter.tick();
    let residuals: Vec<Residual> = problem
        .components
        .iter()
        .map(|c| {
            let (computed, normalised) = c.evaluate(&result, &problem.crush[c.vehicle]);
            let v = &result.vehicles[c.vehicle];
            let moving = matches!(c.what, What::RestX | What::RestY | What::RestHeading) && v.rest.is_none();
            Residual {
                note: moving.then(|| {
                    format!(
                        "still moving when the run ended at t = {:.2} s (max_time_s): its position then",
                        v.end.as_ref().map_or(f64::NAN, |e| e.t_s)
                    )
                }),
                measurement: c.label.clone(),
                unit: c.unit.into(),
                measured: c.measured,
                computed,
                sd: c.sd,
                normalised,
            }
        })
        .collect();
    let sensitivity = sensitivity(&problem, &x, &inputs).map_err(stop)?;
    let unknowns = resolved
        .unknowns
        .iter()
        .enumerate()
        .map(|(k, un)| {
            let range = un.max - un.min;
            FittedUnknown {
                path: un.path.clone(),
                label: un.label.clone().unwrap_or_else(|| un.path.clone()),
                start: un.start.unwrap_or(un.min),
                value: x[k],
                min: un.min,
                max: un.max,
                at_bound: (x[k] - un.min).abs() <= 1e-3 * range || (un.max - x[k]).abs() <= 1e-3 * range,
                standard_error: sensitivity.1.as_ref().map(|se| se[k]),
            }
        })
        .collect();
    let mut spec_out = resolved.clone();
    spec_out.sensitivity = Some(
        inputs
            .iter()
            .map(|i| SensitivityInput { path: i.path.clone(), label: Some(i.label.clone()), step: Some(i.step) })
            .collect(),
    );
    Ok(FitResult {
        format: RESULT_FORMAT.into(),
        engine: EngineInfo { name: "recontour-engine".into(), version: recontour_engine::VERSION.into() },
        scenario_sha256: problem.template.sha256(),
        spec: spec_out,
        method: "Nelder-Mead (argmin 0.11) on unknowns scaled to their bounds, restarted once with a 5x smaller \
                 simplex; Gauss-Newton sensitivities from central differences"
            .into(),
        converged,
        termination,
        evaluations,
        cost,
        unknowns,
        residuals,
        sensitivity: sensitivity.0,
        scenario: fitted,
        result,
    })
}

/// One Nelder–Mead search from `from` with an initial simplex `step` wide (scaled units).
/// Returns whether it converged and why it ended.
fn simplex(problem: &Problem, from: &[f64], step: f64) -> Result<(bool, String)> {
    let n = from.len();
    let mut vertices = vec![from.to_vec()];
    for k in 0..n {
        let mut v = from.to_vec();
        v[k] += if v[k] + step <= 1.0 { step } else { -step };
        vertices.push(v);
    }
    // argmin's Nelder–Mead unwraps the costs of its first simplex (a run refused there, a
    // cancel or the budget panicked the fit), so they are evaluated here, where a stop is an
    // answer, and handed to it.
    let mut first = Vec::with_capacity(vertices.len());
    for v in &vertices {
        match problem.cost_at(v) {
            Ok(c) => first.push((v.clone(), c)),
            Err(stop) => return ended(problem, Some(stop), "the first simplex"),
        }
    }
    let stop = Mutex::new(None);
    let objective = Objective { problem, stop: &stop, first: Mutex::new(first) };
    let solver = NelderMead::new(vertices)
        .with_sd_tolerance(1e-9)
        .map_err(|e| StudyError::Input(vec![format!("Nelder-Mead: {e}")]))?;
    let run = Executor::new(objective, solver).configure(|s| s.max_iters(problem.budget as u64)).run();
    match run {
        Ok(r) => {
            let reason = r.state.get_termination_reason().map(|t| t.text().to_string()).unwrap_or_default();
            let ok = matches!(r.state.get_termination_reason(), Some(argmin::core::TerminationReason::SolverConverged));
            Ok((ok, reason))
        }
        Err(e) => ended(problem, stop.lock().unwrap_or_else(|e| e.into_inner()).take(), &e.to_string()),
    }
}

/// What a simplex search stopped by `stop` (none: by argmin's own error `e`) gives.
fn ended(problem: &Problem, stop: Option<Stop>, e: &str) -> Result<(bool, String)> {
    match stop {
        Some(Stop::Budget) => Ok((false, format!("the budget of {} evaluations was used up", problem.budget))),
        Some(Stop::Cancelled) => {
            Err(StudyError::Cancelled { done: problem.counter.done(), total: problem.counter.total })
        }
        Some(Stop::Input(m)) => Err(StudyError::Input(vec![format!("a run of the fit failed: {m}")])),
        None => Err(StudyError::Input(vec![format!("Nelder-Mead: {e}")])),
    }
}

struct Input {
    path: String,
    label: String,
    nominal: f64,
    step: f64,
}

type Resolved = (FitSpec, Vec<Component>, Vec<Vec<f64>>, Vec<Input>);

/// Checks the spec against the scenario and fills in every default.
fn resolve_spec(scenario: &Scenario, spec: &FitSpec, template: &Template) -> Result<Resolved> {
    let mut errors = Vec::new();
    // The same rule as when the file is read: a later minor version (`/1.1`) is read too.
    if let Err(e) = recontour_engine::scenario::check_format(&spec.format, SPEC_FORMAT, "format") {
        errors.push(format!("format: {}", e.message));
    }
    let mut out = spec.clone();
    if spec.unknowns.is_empty() {
        errors.push("unknowns: at least one is needed".into());
    }
    for (k, u) in spec.unknowns.iter().enumerate() {
        let place = format!("unknowns[{k}]");
        if spec.unknowns[..k].iter().any(|q| q.path == u.path) {
            errors.push(format!("{place}.path: '{}' is given twice", u.path));
        }
        let nominal = match template.nominal(&u.path, &format!("{place}.path")) {
            Ok(v) => v,
            Err(e) => {
                errors.push(e);
                continue;
            }
        };
        if !(u.min < u.max) || !u.min.is_finite() || !u.max.is_finite() {
            errors.push(format!("{place}: min ({}) must be below max ({})", u.min, u.max));
            continue;
        }
        let start = u.start.unwrap_or(nominal);
        if !(u.min..=u.max).contains(&start) {
            errors.push(format!("{place}.start: {start} lies outside [min, max] = [{}, {}]", u.min, u.max));
        }
        out.unknowns[k].start = Some(start);
        out.unknowns[k].label.get_or_insert_with(|| u.path.clone());
    }
    let id_of = |id: &str, place: &str, errors: &mut Vec<String>| -> Option<usize> {
        let i = scenario.vehicles.iter().position(|v| v.id == id);
        if i.is_none() {
            errors.push(format!("{place}.vehicle: no vehicle '{id}' in the scenario"));
        }
        i
    };
    let measurements = match &spec.measurements {
        Some(m) => m.clone(),
        None => scenario
            .vehicles
            .iter()
            .flat_map(|v| {
                let m = v.measured.as_ref();
                let rest = m.and_then(|m| m.rest.as_ref()).map(|_| Measurement::Rest {
                    vehicle: v.id.clone(),
                    sd_m: None,
                    sd_heading_deg: None,
                });
                let crush = m
                    .and_then(|m| m.crush_m.as_ref())
                    .map(|_| Measurement::Crush { vehicle: v.id.clone(), sd_m: None });
                rest.into_iter().chain(crush)
            })
            .collect(),
    };
    let mut components = Vec::new();
    let mut crush = vec![Vec::new(); scenario.vehicles.len()];
    let mut resolved_m = Vec::new();
    let positive = |place: String, v: f64, errors: &mut Vec<String>| {
        if !(v > 0.0) || !v.is_finite() {
            errors.push(format!("{place}: the sd must be positive, got {v}"));
        }
    };
    for (k, m) in measurements.iter().enumerate() {
        let place = format!("measurements[{k}]");
        match m {
            Measurement::Rest { vehicle, sd_m, sd_heading_deg } => {
                let Some(i) = id_of(vehicle, &place, &mut errors) else { continue };
                let Some(rest) = scenario.vehicles[i].measured.as_ref().and_then(|m| m.rest) else {
                    errors.push(format!("{place}: vehicle '{vehicle}' has no measured.rest in the scenario"));
                    continue;
                };
                let (sd, sdh) = (sd_m.unwrap_or(REST_SD_M), sd_heading_deg.unwrap_or(REST_HEADING_SD_DEG));
                positive(format!("{place}.sd_m"), sd, &mut errors);
                positive(format!("{place}.sd_heading_deg"), sdh, &mut errors);
                for (what, axis, measured, sd, unit) in [
                    (What::RestX, "x", rest.x_m, sd, "m"),
                    (What::RestY, "y", rest.y_m, sd, "m"),
                    (What::RestHeading, "heading", rest.heading_deg, sdh, "deg"),
                ] {
                    components.push(Component {
                        label: format!("rest {vehicle} {axis}"),
                        unit,
                        vehicle: i,
                        what,
                        measured,
                        sd,
                    });
                }
                resolved_m.push(Measurement::Rest {
                    vehicle: vehicle.clone(),
                    sd_m: Some(sd),
                    sd_heading_deg: Some(sdh),
                });
            }
            Measurement::Crush { vehicle, sd_m } => {
                let Some(i) = id_of(vehicle, &place, &mut errors) else { continue };
                let Some(c) = scenario.vehicles[i].measured.as_ref().and_then(|m| m.crush_m.clone()) else {
                    errors.push(format!("{place}: vehicle '{vehicle}' has no measured.crush_m in the scenario"));
                    continue;
                };
                let sd = sd_m.unwrap_or(CRUSH_SD_M);
                positive(format!("{place}.sd_m"), sd, &mut errors);
                for (s, &measured) in c.iter().enumerate() {
                    components.push(Component {
                        label: format!("crush {vehicle} C{}", s + 1),
                        unit: "m",
                        vehicle: i,
                        what: What::Crush { station: s, of: c.len() },
                        measured,
                        sd,
                    });
                }
                crush[i] = c;
                resolved_m.push(Measurement::Crush { vehicle: vehicle.clone(), sd_m: Some(sd) });
            }
            Measurement::DeltaV { vehicle, delta_v_kmh, sd_kmh } => {
                let Some(i) = id_of(vehicle, &place, &mut errors) else { continue };
                let sd = sd_kmh.unwrap_or(DELTA_V_SD_KMH);
                positive(format!("{place}.sd_kmh"), sd, &mut errors);
                if !delta_v_kmh.is_finite() || *delta_v_kmh < 0.0 {
                    errors.push(format!("{place}.delta_v_kmh: must be zero or positive, got {delta_v_kmh}"));
                }
                components.push(Component {
                    label: format!("delta-V {vehicle}"),
                    unit: "km/h",
                    vehicle: i,
                    what: What::DeltaV,
                    measured: *delta_v_kmh,
                    sd,
                });
                resolved_m.push(Measurement::DeltaV {
                    vehicle: vehicle.clone(),
                    delta_v_kmh: *delta_v_kmh,
                    sd_kmh: Some(sd),
                });
            }
        }
    }
    if components.is_empty() && errors.is_empty() {
        errors.push(
            "measurements: nothing to fit (give the scenario a measured.rest or measured.crush_m, or list an EDR \
             delta_v measurement)"
                .into(),
        );
    }
    out.measurements = Some(resolved_m);
    let budget = spec.max_evaluations.unwrap_or(MAX_EVALUATIONS);
    if !(10..=100_000).contains(&budget) {
        errors.push(format!("max_evaluations: {budget} is outside 10..=100000"));
    }
    out.max_evaluations = Some(budget);
    let asked = match &spec.sensitivity {
        Some(s) => s.clone(),
        None => default_inputs(scenario, template),
    };
    let mut inputs = Vec::new();
    for (k, i) in asked.iter().enumerate() {
        let place = format!("sensitivity[{k}]");
        if spec.unknowns.iter().any(|u| u.path == i.path) {
            errors.push(format!("{place}.path: '{}' is an unknown; its sensitivity is the fit itself", i.path));
            continue;
        }
        match template.nominal(&i.path, &format!("{place}.path")) {
            Ok(nominal) => {
                let step = i.step.unwrap_or(if nominal.abs() < 1.0 { 0.05 } else { 0.05 * nominal.abs() });
                if !(step > 0.0) || !step.is_finite() {
                    errors.push(format!("{place}.step: must be positive, got {step}"));
                }
                inputs.push(Input {
                    path: i.path.clone(),
                    label: i.label.clone().unwrap_or_else(|| i.path.clone()),
                    nominal,
                    step,
                });
            }
            Err(e) => errors.push(e),
        }
    }
    if !errors.is_empty() {
        return Err(StudyError::Input(errors));
    }
    Ok((out, components, crush, inputs))
}

/// The road friction, the inter-vehicle friction when given, and each vehicle's mass (the
/// override when there is one, since that is the value the run uses).
fn default_inputs(scenario: &Scenario, template: &Template) -> Vec<SensitivityInput> {
    let mut v = vec![SensitivityInput {
        path: "/environment/road_friction".into(),
        label: Some("road friction".into()),
        step: None,
    }];
    if scenario.environment.vehicle_friction.is_some() {
        v.push(SensitivityInput {
            path: "/environment/vehicle_friction".into(),
            label: Some("vehicle-to-vehicle friction".into()),
            step: None,
        });
    }
    for (i, sv) in scenario.vehicles.iter().enumerate() {
        let over = format!("/vehicles/{i}/overrides/mass_kg");
        let path = if template.nominal(&over, "").is_ok() { over } else { format!("/vehicles/{i}/vehicle/mass_kg") };
        v.push(SensitivityInput { path, label: Some(format!("mass of {}", sv.id)), step: None });
    }
    v
}

/// Gauss–Newton sensitivities at the fitted point `x`, and the unknowns' standard errors.
fn sensitivity(
    problem: &Problem,
    x: &[f64],
    inputs: &[Input],
) -> std::result::Result<(Sensitivity, Option<Vec<f64>>), Stop> {
    let n = x.len();
    let m = problem.components.len();
    // Central differences over 1 % of each unknown's range, one-sided against a bound.
    let probes: Vec<(usize, f64)> = (0..n)
        .flat_map(|k| {
            let h = 0.01 * (problem.hi[k] - problem.lo[k]);
            let up = (x[k] + h).min(problem.hi[k]);
            let down = (x[k] - h).max(problem.lo[k]);
            [(k, up), (k, down)]
        })
        .collect();
    let unknown_runs: Vec<Vec<f64>> = probes
        .par_iter()
        .map(|&(k, v)| {
            let mut xs = x.to_vec();
            xs[k] = v;
            let r = problem.run_at(&problem.pointers, &xs).map(|(_, r)| problem.residuals(&r));
            problem.counter.tick();
            r
        })
        .collect::<std::result::Result<_, _>>()?;
    let mut j = DMatrix::<f64>::zeros(m, n);
    for k in 0..n {
        let span = probes[2 * k].1 - probes[2 * k + 1].1;
        for i in 0..m {
            j[(i, k)] = if span > 0.0 { (unknown_runs[2 * k][i] - unknown_runs[2 * k + 1][i]) / span } else { 0.0 };
        }
    }
    let a = j.transpose() * &j;
    let inverse = if m >= n { a.clone().cholesky().map(|c| c.inverse()) } else { None };
    // Every input's residual derivative, with the unknowns held at the fit.
    let input_runs: Vec<Vec<f64>> = inputs
        .par_iter()
        .flat_map(|i| [(i, i.nominal + i.step), (i, i.nominal - i.step)])
        .map(|(i, v)| {
            let mut pointers = problem.pointers.clone();
            pointers.push(i.path.as_str());
            let mut xs = x.to_vec();
            xs.push(v);
            let r = problem.run_at(&pointers, &xs).map(|(_, r)| problem.residuals(&r));
            problem.counter.tick();
            r
        })
        .collect::<std::result::Result<_, _>>()?;
    let Some(inv) = inverse else {
        let note = format!(
            "not identifiable: the {m} measured values do not determine the {n} unknowns (the Gauss-Newton matrix is \
             singular); the fitted values are one of many equally good answers"
        );
        let to_inputs = inputs
            .iter()
            .map(|i| InputSensitivity {
                path: i.path.clone(),
                label: i.label.clone(),
                nominal: i.nominal,
                step: i.step,
                change: Vec::new(),
            })
            .collect();
        return Ok((Sensitivity { identifiable: false, note, to_measurements: vec![], to_inputs }, None));
    };
    let standard_error: Vec<f64> = (0..n).map(|k| inv[(k, k)].max(0.0).sqrt()).collect();
    let gain = &inv * j.transpose(); // n × m: δx = −gain · δr
    let to_measurements = (0..m).map(|i| (0..n).map(|k| gain[(k, i)] / problem.components[i].sd).collect()).collect();
    let to_inputs = inputs
        .iter()
        .enumerate()
        .map(|(q, i)| {
            let dr = DVector::from_iterator(
                m,
                (0..m).map(|r| (input_runs[2 * q][r] - input_runs[2 * q + 1][r]) / (2.0 * i.step)),
            );
            let dx = -(&gain * dr) * i.step;
            InputSensitivity {
                path: i.path.clone(),
                label: i.label.clone(),
                nominal: i.nominal,
                step: i.step,
                change: dx.iter().copied().collect(),
            }
        })
        .collect();
    Ok((
        Sensitivity {
            identifiable: true,
            note: "first order (Gauss-Newton) about the fit: standard errors from the measurement sds; changes per \
                   unit of each measurement; changes of the unknowns when an input grows by its step"
                .into(),
            to_measurements,
            to_inputs,
        },
        Some(standard_error),
    ))
}
