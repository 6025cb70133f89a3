//! The distributions a scenario number can be given, with bounds.
//!
//! A distribution that leaves a value unset takes the scenario's own (nominal) value: a normal
//! distribution's mean, a triangular one's mode. Zero width (min = max, or sd = 0) returns that
//! value exactly, so a study with zero-width distributions reproduces the single run bit for bit.

use rand::{Rng, RngExt as _};
use rand_distr::{Distribution as _, Normal, Triangular};
use serde::{Deserialize, Serialize};

/// How many normal draws a truncated normal may reject before the sample takes the nearest bound.
const MAX_REJECTIONS: usize = 10_000;
/// Least share of a normal distribution that its bounds may keep. Rejection needs a fair chance
/// of landing inside: at 1 % the chance that 10,000 draws all miss is 0.99^10000 = 2e-44, so the
/// fallback never happens; bounds that keep less (4 sd to one side of the mean keeps 3e-5, and a
/// window of 0.0002 sd keeps 8e-5, where 45 % of the samples had fallen back to a bound) are
/// refused, as a uniform distribution on them is what they describe.
const MIN_NORMAL_SHARE: f64 = 0.01;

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
                if !(max - min).is_finite() {
                    return Err(format!("the width max − min of [{min}, {max}] is beyond the range of numbers"));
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
                    let phi = statrs::distribution::Normal::standard();
                    use statrs::distribution::ContinuousCDF as _;
                    let share = phi.cdf((hi - mean) / sd) - phi.cdf((lo - mean) / sd);
                    if !(share >= MIN_NORMAL_SHARE) {
                        return Err(format!(
                            "the bounds [{lo}, {hi}] keep {:.2e} of the normal distribution (mean {mean}, sd {sd}), \
                             less than {MIN_NORMAL_SHARE}; a uniform distribution on them is what they describe",
                            share.max(0.0)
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
                if !(max - min).is_finite() {
                    return Err(format!("the width max − min of [{min}, {max}] is beyond the range of numbers"));
                }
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
                // Unreachable in practice (acceptance ≥ 1 % per draw); the nearest bound keeps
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng as _;
    use rand::rngs::ChaCha8Rng;

    fn normal(sd: f64, min: Option<f64>, max: Option<f64>) -> Distribution {
        Distribution::Normal { mean: Some(50.0), sd, min, max }
    }

    /// Bounds whose width overflows (a uniform draw on them panicked in the random number crate,
    /// a triangular one drew NaN), and truncations that keep too little of a normal to be drawn
    /// by rejection, are refused; ordinary truncations are kept.
    #[test]
    fn distributions_that_cannot_be_drawn_are_refused() {
        let e = Distribution::Uniform { min: -1e308, max: 1e308 }.resolved(0.0).expect_err("refused");
        assert!(e.contains("beyond the range of numbers"), "{e}");
        let e = Distribution::Triangular { min: -1e308, mode: None, max: 1e308 }.resolved(0.0).expect_err("refused");
        assert!(e.contains("beyond the range of numbers"), "{e}");
        // A window of 0.0002 sd (0.002 wide, sd 10) keeps 8e-5 of the normal; 3.9 sd to one side 4.8e-5.
        for d in [normal(10.0, Some(49.999), Some(50.001)), normal(1.0, Some(53.9), None)] {
            let e = d.resolved(0.0).expect_err("refused");
            assert!(e.contains("keep") && e.contains("uniform"), "{e}");
        }
        // ±2 sd keeps 95 %, one side of the mean a half, 2.3 sd to one side 1.07 %: kept, and drawn
        // inside the bounds.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for (sd, lo, hi) in [(2.0, Some(46.0), Some(54.0)), (2.0, Some(50.0), None), (1.0, None, Some(47.7))] {
            let d = normal(sd, lo, hi).resolved(0.0).expect("kept");
            for _ in 0..1000 {
                let x = d.sample(&mut rng);
                assert!(lo.is_none_or(|l| x >= l) && hi.is_none_or(|h| x <= h), "{x} outside {lo:?}..{hi:?}");
            }
        }
        assert!(Distribution::Uniform { min: -1e300, max: 1e300 }.resolved(0.0).is_ok());
    }
}
