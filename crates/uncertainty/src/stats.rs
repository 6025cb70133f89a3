//! Summaries of sampled values: percentiles, moments and a histogram.
//!
//! Percentiles interpolate linearly between order statistics (Hyndman & Fan type 7, the default
//! of R, NumPy and spreadsheets), so an expert can recompute them from the samples with any tool.
//! Sums run in sample order, so a summary depends only on the samples, not on how they were run.

use serde::{Deserialize, Serialize};

/// Default histogram bins.
pub const DEFAULT_BINS: usize = 20;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Stats {
    /// Samples summarised (those that produced the quantity).
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (n - 1); 0 for a single sample.
    pub sd: f64,
    pub min: f64,
    pub max: f64,
    pub p5: f64,
    pub p50: f64,
    pub p95: f64,
    pub histogram: Histogram,
}

/// Equal-width bins from `min` to `max`; the last bin includes `max`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Histogram {
    /// `counts.len() + 1` bin edges.
    pub edges: Vec<f64>,
    pub counts: Vec<usize>,
}

/// The percentile `p` (0..=100) of sorted values, type 7.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * p / 100.0;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Summarises `values` (in sample order); `None` when there are none.
pub fn summarise(values: &[f64], bins: usize) -> Option<Stats> {
    if values.is_empty() {
        return None;
    }
    let n = values.len();
    let mean = values.iter().sum::<f64>() / n as f64;
    let sd = if n > 1 { (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt() } else { 0.0 };
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let (min, max) = (sorted[0], sorted[n - 1]);
    Some(Stats {
        n,
        mean,
        sd,
        min,
        max,
        p5: percentile(&sorted, 5.0),
        p50: percentile(&sorted, 50.0),
        p95: percentile(&sorted, 95.0),
        histogram: histogram(&sorted, bins.max(1)),
    })
}

fn histogram(sorted: &[f64], bins: usize) -> Histogram {
    let (min, max) = (sorted[0], sorted[sorted.len() - 1]);
    if max == min {
        return Histogram { edges: vec![min, max], counts: vec![sorted.len()] };
    }
    let width = (max - min) / bins as f64;
    let edges: Vec<f64> = (0..=bins).map(|k| if k == bins { max } else { min + width * k as f64 }).collect();
    let mut counts = vec![0; bins];
    for &v in sorted {
        let k = (((v - min) / width) as usize).min(bins - 1);
        counts[k] += 1;
    }
    Histogram { edges, counts }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_like_numpy() {
        // numpy.percentile([1, 2, 3, 4, 10], [5, 50, 95]) = [1.2, 3.0, 8.8]
        let s = [1.0, 2.0, 3.0, 4.0, 10.0];
        assert!((percentile(&s, 5.0) - 1.2).abs() < 1e-12);
        assert_eq!(percentile(&s, 50.0), 3.0);
        assert!((percentile(&s, 95.0) - 8.8).abs() < 1e-12);
    }

    #[test]
    fn histogram_counts_every_value_once() {
        let v: Vec<f64> = (0..101).map(|k| k as f64 / 10.0).collect();
        let s = summarise(&v, 10).expect("values");
        assert_eq!(s.histogram.counts.iter().sum::<usize>(), 101);
        assert_eq!(s.histogram.edges.len(), 11);
        assert_eq!(s.histogram.counts[9], 11, "the last bin holds 9.0..=10.0");
        assert!((s.mean - 5.0).abs() < 1e-12);
        let one = summarise(&[3.0, 3.0], 10).expect("values");
        assert_eq!((one.p5, one.p95, one.sd, one.histogram.counts.clone()), (3.0, 3.0, 0.0, vec![2]));
    }
}
