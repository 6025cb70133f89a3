//! # recontour-uncertainty
//!
//! Because one RODM run takes milliseconds, a court's two usual questions can be answered by
//! running it many times:
//!
//! - **How sure is the reconstruction?** [`montecarlo`] gives any number of a scenario a
//!   distribution, runs N samples in parallel and reports percentiles, histograms and how many
//!   samples end within the measured rest positions and crush.
//! - **What were the pre-impact speeds?** [`fit`] searches the unknowns (speeds, headings,
//!   positions, anything numeric) that best reproduce the measured rest positions, crush and EDR
//!   delta-V, and reports the residuals and how the answer moves with each input.
//!
//! Both address scenario numbers by JSON Pointer (RFC 6901) into the scenario with its library
//! vehicles resolved inline, so every number a scenario has can be varied without a list of
//! "supported" parameters. Both are pure: no files, no database; a caller follows progress and
//! cancels through a [`Monitor`].

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use recontour_engine::Scenario;
use serde_json::Value;

pub mod distribution;
pub mod fit;
pub mod measure;
pub mod montecarlo;
pub mod stats;

/// Why a study did not produce a result.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StudyError {
    /// The spec or scenario is wrong; each message names the place.
    #[error("{}", .0.join("\n"))]
    Input(Vec<String>),
    #[error("cancelled after {done} of {total} runs; nothing was recorded")]
    Cancelled { done: usize, total: usize },
}

pub type Result<T> = std::result::Result<T, StudyError>;

/// Unit suffixes of the formats' keys, longer first (`_n_per_m` also ends in `_m`).
const UNITS: [(&str, &str); 11] = [
    ("_n_per_m2", "N/m²"),
    ("_n_per_m", "N/m"),
    ("_kgm2", "kg·m²"),
    ("_kmh", "km/h"),
    ("_degs", "deg/s"),
    ("_deg", "deg"),
    ("_mps2", "m/s²"),
    ("_kg", "kg"),
    ("_ms", "ms"),
    ("_m", "m"),
    ("_s", "s"),
];

/// The unit of the scenario value a JSON Pointer addresses, read from its key: the formats name
/// every unit in the key (`speed_kmh`, `b_n_per_m2`), so no table of "supported" inputs is
/// needed; `""` for a pure number (a friction, a brake fraction, a restitution).
pub fn unit_of(path: &str) -> &'static str {
    split_unit(path.rsplit('/').next().unwrap_or(path)).1
}

/// A key without its unit suffix, and the unit: `("cg_to_front_axle", "m")`; `(key, "")` for a
/// key that names none.
pub fn split_unit(key: &str) -> (&str, &'static str) {
    UNITS.iter().find_map(|(suffix, unit)| key.strip_suffix(suffix).map(|stem| (stem, *unit))).unwrap_or((key, ""))
}

/// A varied input's or unknown's label with its unit, `speed of A (km/h)`, as tables print it.
pub fn with_unit(label: &str, path: &str) -> String {
    match unit_of(path) {
        "" => label.to_string(),
        u => format!("{label} ({u})"),
    }
}

/// Follows a study from any thread: progress after each run, and whether to stop.
pub trait Monitor: Sync {
    /// `done` runs of an expected `total` are finished (a fit's total is its evaluation budget).
    fn progress(&self, done: usize, total: usize);
    fn cancelled(&self) -> bool;
}

/// A monitor that reports nowhere and never cancels.
pub struct Unmonitored;

impl Monitor for Unmonitored {
    fn progress(&self, _: usize, _: usize) {}
    fn cancelled(&self) -> bool {
        false
    }
}

/// A monitor over a cancel flag and a progress callback, for front ends.
pub struct Flag<'a, F: Fn(usize, usize) + Sync> {
    pub cancel: &'a AtomicBool,
    pub on_progress: F,
}

impl<F: Fn(usize, usize) + Sync> Monitor for Flag<'_, F> {
    fn progress(&self, done: usize, total: usize) {
        (self.on_progress)(done, total)
    }
    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// The scenario as a JSON tree, with the numbers a study varies found by pointer once.
pub(crate) struct Template {
    tree: Value,
}

impl Template {
    /// `scenario` must have its library vehicles resolved (every vehicle inline).
    pub(crate) fn new(scenario: &Scenario) -> Result<Template> {
        if let Some(i) = scenario.vehicles.iter().position(|v| v.vehicle.is_none()) {
            return Err(StudyError::Input(vec![format!(
                "vehicles[{i}]: a library vehicle must be resolved before a study (the caller resolves it)"
            )]));
        }
        let tree = serde_json::to_value(scenario).map_err(|e| StudyError::Input(vec![e.to_string()]))?;
        Ok(Template { tree })
    }

    /// The canonical hash of the scenario, as `recontour-result/1` has it.
    pub(crate) fn sha256(&self) -> String {
        recontour_engine::sim::canonical_sha256(&self.tree)
    }

    /// The number at `pointer`, or an error naming `place` (the spec's JSON path).
    pub(crate) fn nominal(&self, pointer: &str, place: &str) -> std::result::Result<f64, String> {
        if !pointer.starts_with('/') {
            return Err(format!(
                "{place}: '{pointer}' is not a JSON Pointer (it starts with '/', e.g. /vehicles/0/velocity/speed_kmh)"
            ));
        }
        match self.tree.pointer(pointer) {
            Some(Value::Number(n)) => {
                let v = n.as_f64().ok_or_else(|| format!("{place}: '{pointer}' is not a finite number"))?;
                // A count (nodes_per_vehicle) reads whole numbers only: given a distribution,
                // every sample failed to read, with a message that named no place.
                if (n.is_i64() || n.is_u64()) && self.with(&[pointer], &[v + 0.5]).is_err() {
                    return Err(format!(
                        "{place}: '{pointer}' takes whole numbers only (a count), so it cannot be varied or fitted"
                    ));
                }
                Ok(v)
            }
            Some(other) => Err(format!(
                "{place}: '{pointer}' is {} in the scenario, not a number",
                match other {
                    Value::Null => "null",
                    Value::Bool(_) => "a boolean",
                    Value::String(_) => "a string",
                    Value::Array(_) => "an array",
                    Value::Object(_) => "an object",
                    Value::Number(_) => "a number",
                }
            )),
            None => Err(format!(
                "{place}: '{pointer}' does not exist in the scenario (library vehicles are inline under /vehicles/N/vehicle; \
                 optional values must be present to be varied)"
            )),
        }
    }

    /// The scenario with `values[k]` at `pointers[k]`.
    pub(crate) fn with(&self, pointers: &[&str], values: &[f64]) -> std::result::Result<Scenario, String> {
        let mut tree = self.tree.clone();
        for (p, &v) in pointers.iter().zip(values) {
            let n = serde_json::Number::from_f64(v).ok_or_else(|| format!("{p}: {v} is not a finite number"))?;
            match tree.pointer_mut(p) {
                Some(slot) => *slot = Value::Number(n),
                None => return Err(format!("{p}: not in the scenario")),
            }
        }
        serde_json::from_value(tree).map_err(|e| format!("the varied scenario cannot be read: {e}"))
    }
}

/// Runs one scenario without history, stopping when the monitor cancels. A study's runs skip the
/// scenario's `solver.step_check`: it would double every run to check what the study's spread
/// already shows, and a single checked run of the scenario says how much of that spread the
/// time step makes.
pub(crate) fn simulate(
    s: &Scenario,
    monitor: &dyn Monitor,
) -> std::result::Result<recontour_engine::SimResult, RunFailure> {
    let mut obs = |_: &recontour_engine::Progress| !monitor.cancelled();
    let unchecked;
    let s = if s.solver.as_ref().is_some_and(|x| x.step_check.is_some()) {
        let mut c = s.clone();
        if let Some(x) = c.solver.as_mut() {
            x.step_check = None;
        }
        unchecked = c;
        &unchecked
    } else {
        s
    };
    recontour_engine::simulate(s, &recontour_engine::RunOptions { history: false }, &mut obs).map_err(|e| match e {
        recontour_engine::SimError::Cancelled { .. } => RunFailure::Cancelled,
        recontour_engine::SimError::Input(errs) => {
            RunFailure::Input(errs.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))
        }
    })
}

pub(crate) enum RunFailure {
    Cancelled,
    Input(String),
}

/// Counts finished runs across threads and passes them on to the monitor.
pub(crate) struct Counter<'a> {
    done: AtomicUsize,
    total: usize,
    monitor: &'a dyn Monitor,
}

impl<'a> Counter<'a> {
    pub(crate) fn new(total: usize, monitor: &'a dyn Monitor) -> Counter<'a> {
        Counter { done: AtomicUsize::new(0), total, monitor }
    }
    pub(crate) fn tick(&self) {
        let d = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        self.monitor.progress(d, self.total);
    }
    pub(crate) fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod unit_tests {
    use super::{unit_of, with_unit};

    #[test]
    fn units_come_from_the_keys() {
        for (path, unit) in [
            ("/vehicles/0/velocity/speed_kmh", "km/h"),
            ("/vehicles/1/position/heading_deg", "deg"),
            ("/vehicles/0/velocity/yaw_rate_degs", "deg/s"),
            ("/vehicles/0/vehicle/stiffness/front/a_n_per_m", "N/m"),
            ("/vehicles/0/vehicle/stiffness/front/b_n_per_m2", "N/m²"),
            ("/vehicles/0/overrides/mass_kg", "kg"),
            ("/vehicles/0/vehicle/yaw_inertia_kgm2", "kg·m²"),
            ("/vehicles/0/position/x_m", "m"),
            ("/environment/road_friction", ""),
            ("/vehicles/0/wheels/2/brake", ""),
            ("/vehicles/0/vehicle/stiffness/front/restitution", ""),
        ] {
            assert_eq!(unit_of(path), unit, "{path}");
        }
        assert_eq!(super::split_unit("b_n_per_m2"), ("b", "N/m²"));
        assert_eq!(super::split_unit("cg_to_front_axle_m"), ("cg_to_front_axle", "m"));
        assert_eq!(super::split_unit("restitution"), ("restitution", ""));
        assert_eq!(with_unit("speed of A", "/vehicles/0/velocity/speed_kmh"), "speed of A (km/h)");
        assert_eq!(with_unit("road friction", "/environment/road_friction"), "road friction");
    }
}
