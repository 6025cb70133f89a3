//! The distributions a scenario number can be given, with bounds.
//!
//! A distribution that leaves a value unset takes the scenario's own (nominal) value: a normal
//! distribution's mean, a triangular one's mode. Zero width (min = max, or sd = 0) returns that
//! value exactly, so a study with zero-width distributions reproduces the single run bit for bit.

use rand::{Rng, RngExt as _};
use rand_distr::{Distribution as _, Normal, Triangular};
use serde::{Deserialize, Serialize};

/// How many normal draws a truncated normal may reject before the bounds are called too narrow.
const MAX_REJECTIONS: usize = 10_000;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution {
    Uniform {
        min: f64,
        max: f64,
    },
    /// A normal distribution, truncated to `[min, max]` when they are given (by rejection, so the
    /// shape inside the bounds is exactly the normal's).
    Normal {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mean: Option<f64>,
        sd: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        min: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max: Option<f64>,
    },
    Triangular {
        min: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mode: Option<f64>,
        max: f64,
    },
}

impl Distribution {
    /// The distribution with every default filled in from the nominal value, or what is wrong.
    pub fn resolved(&self, nominal: f64) -> Result<Distribution, String> {
        let finite = |name: &str, v: f64| {
            if v.is_finite() { Ok(()) } else { Err(format!("{name} must be a finite number, got {v}")) }
        };
        match *self {
            Distribution::Uniform { min, max } => {
                finite("min", min)?;
                finite("max", max)?;
                if min > max {
                    return Err(format!("min ({min}) is above max ({max})"));
                }
                Ok(self.clone())
            }
            Distribution::Normal { mean, sd, min, max } => {
                let mean = mean.unwrap_or(nominal);
                finite("mean", mean)?;
                if !(sd >= 0.0) || !sd.is_finite() {
                    return Err(format!("sd must be zero or positive, got {sd}"));
                }
                let lo = min.unwrap_or(f64::NEG_INFINITY);
                let hi = max.unwrap_or(f64::INFINITY);
                if lo > hi {
                    return Err(format!("min ({lo}) is above max ({hi})"));
                }
                if sd == 0.0 && !(lo..=hi).contains(&mean) {
                    return Err(format!("sd is zero and the mean {mean} lies outside [{lo}, {hi}]"));
                }
                if sd > 0.0 {
                    // Rejection needs a fair chance of landing inside: refuse bounds more than
                    // 4 sd away from the mean on the same side (acceptance below 3e-5).
                    if lo > mean + 4.0 * sd || hi < mean - 4.0 * sd {
                        return Err(format!(
                            "the bounds [{lo}, {hi}] lie more than 4 sd from the mean {mean}; nothing would be sampled"
                        ));
                    }
                }
                Ok(Distribution::Normal { mean: Some(mean), sd, min, max })
            }
            Distribution::Triangular { min, mode, max } => {
                let mode = mode.unwrap_or(nominal);
                finite("min", min)?;
                finite("max", max)?;
                finite("mode", mode)?;
                if !(min <= mode && mode <= max) {
                    return Err(format!("the mode {mode} must lie within [min, max] = [{min}, {max}]"));
                }
                Ok(Distribution::Triangular { min, mode: Some(mode), max })
            }
        }
    }

    /// One draw. `self` must be [`resolved`](Self::resolved).
    pub fn sample(&self, rng: &mut impl Rng) -> f64 {
        match *self {
            Distribution::Uniform { min, max } => {
                if min == max {
                    min
                } else {
                    rng.random_range(min..=max)
                }
            }
            Distribution::Normal { mean, sd, min, max } => {
                let mean = mean.unwrap_or(0.0);
                if sd == 0.0 {
                    return mean;
                }
                let lo = min.unwrap_or(f64::NEG_INFINITY);
                let hi = max.unwrap_or(f64::INFINITY);
                #[allow(clippy::unwrap_used)] // sd > 0 and finite: checked by `resolved`
                let n = Normal::new(mean, sd).unwrap();
                for _ in 0..MAX_REJECTIONS {
                    let x = n.sample(rng);
                    if (lo..=hi).contains(&x) {
                        return x;
                    }
                }
                // Unreachable in practice (acceptance ≥ 3e-5 per draw); the nearest bound keeps
                // the sample valid rather than failing a whole study.
                mean.clamp(lo, hi)
            }
            Distribution::Triangular { min, mode, max } => {
                let mode = mode.unwrap_or(min);
                if min == max {
                    return min;
                }
                #[allow(clippy::unwrap_used)] // min <= mode <= max, min < max: checked by `resolved`
                Triangular::new(min, max, mode).unwrap().sample(rng)
            }
        }
    }

    /// The value at cumulative probability `p` where a closed form exists (uniform, triangular),
    /// for checking sampled percentiles against the analytic ones.
    pub fn quantile(&self, p: f64) -> Option<f64> {
        match *self {
            Distribution::Uniform { min, max } => Some(min + p * (max - min)),
            Distribution::Triangular { min, mode, max } => {
                let c = mode.unwrap_or(min);
                let f = if max > min { (c - min) / (max - min) } else { 0.0 };
                Some(if p < f {
                    min + (p * (max - min) * (c - min)).sqrt()
                } else {
                    max - ((1.0 - p) * (max - min) * (max - c)).sqrt()
                })
            }
            Distribution::Normal { .. } => None,
        }
    }
}
