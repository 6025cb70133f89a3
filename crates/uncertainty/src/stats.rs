//! Summaries of sampled values: percentiles, moments and a histogram.
//!
//! Percentiles interpolate linearly between order statistics (Hyndman & Fan type 7, the default
//! of R, NumPy and spreadsheets), so an expert can recompute them from the samples with any tool.
//! Sums run in sample order, so a summary depends only on the samples, not on how they were run.
//!
//! How far a percentile of the samples can be from the percentile over all the runs the inputs'
//! distributions can give (of the runs that complete; for rest positions, of those that stop) is
//! said by a confidence interval that assumes nothing about the distribution: the number of
//! samples below the population's `q`-quantile is binomial `(n, q)` (for a continuous quantity;
//! with ties the interval is only more conservative), so the order statistics `X_(l)` and `X_(u)`
//! with `P(B < l) <= 2.5 %` and `P(B >= u) <= 2.5 %` enclose it with at least 95 % probability
//! (the classical order-statistic interval, e.g. Conover, *Practical Nonparametric Statistics*,
//! 3rd ed., §3.2; Hahn & Meeker, *Statistical Intervals*, ch. 5). With too few samples a side has
//! no such rank and is left open: 40 samples cannot bound a 95th percentile from above (the
//! largest of 40 is below it with probability `0.95^40`, 13 %). A fraction of samples with a
//! property gets the exact (Clopper–Pearson) binomial interval. Both are of the sampling alone:
//! the model's own error (the time step, the inputs' distributions) is not in them.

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
    /// 95 % confidence intervals of the population's 5th, 50th and 95th percentiles from the
    /// order statistics (see the module docs); absent in results written before they were added.
    #[serde(default)]
    #[cfg_attr(feature = "ts", ts(optional = nullable))]
    pub ci95: Option<PercentileIntervals>,
    pub histogram: Histogram,
}

/// Distribution-free 95 % confidence intervals `[low, high]` of three percentiles; a side is
/// `null` when the samples are too few to bound it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct PercentileIntervals {
    pub p5: [Option<f64>; 2],
    pub p50: [Option<f64>; 2],
    pub p95: [Option<f64>; 2],
}

/// Two-sided confidence level of the intervals.
pub const CONFIDENCE: f64 = 0.95;

/// The 1-based ranks `(l, u)` of the order statistics that enclose the population's
/// `q`-quantile with probability at least [`CONFIDENCE`] among `n` samples: `l` the largest with
/// `P(B < l) <= (1 - CONFIDENCE) / 2`, `u` the smallest with `P(B >= u) <= (1 - CONFIDENCE) / 2`
/// for `B ~ Binomial(n, q)`; `None` where no rank in `1..=n` qualifies.
pub fn quantile_ranks(n: usize, q: f64) -> (Option<usize>, Option<usize>) {
    use statrs::distribution::{Binomial, DiscreteCDF};
    let tail = (1.0 - CONFIDENCE) / 2.0;
    let Ok(b) = Binomial::new(q, n as u64) else { return (None, None) };
    if n == 0 {
        return (None, None);
    }
    // P(B < l) = cdf(l - 1) grows with l: the largest k = l - 1 in 0..n with cdf(k) <= tail.
    let low = (b.cdf(0) <= tail).then(|| {
        let (mut lo, mut hi) = (0u64, n as u64);
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if b.cdf(mid) <= tail { lo = mid } else { hi = mid }
        }
        lo as usize + 1
    });
    // P(B >= u) = sf(u - 1) falls with u: the smallest k = u - 1 in 0..n with sf(k) <= tail.
    let last = n as u64 - 1;
    let high = (b.sf(last) <= tail).then(|| {
        let (mut lo, mut hi) = (0u64, last);
        if b.sf(0) <= tail {
            return 1;
        }
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if b.sf(mid) <= tail { hi = mid } else { lo = mid }
        }
        hi as usize + 1
    });
    (low, high)
}

/// The exact (Clopper–Pearson) [`CONFIDENCE`] interval of a proportion from `hits` of `n`.
pub fn proportion_interval(hits: usize, n: usize) -> Option<[f64; 2]> {
    use statrs::distribution::{Beta, ContinuousCDF};
    if n == 0 || hits > n {
        return None;
    }
    let tail = (1.0 - CONFIDENCE) / 2.0;
    let (x, n) = (hits as f64, n as f64);
    let low = if hits == 0 { 0.0 } else { Beta::new(x, n - x + 1.0).ok()?.inverse_cdf(tail) };
    let high = if hits as f64 == n { 1.0 } else { Beta::new(x + 1.0, n - x).ok()?.inverse_cdf(1.0 - tail) };
    Some([low, high])
}

/// `x` with `d` decimals, as Rust rounds them (an exact tie to the even digit), without a minus
/// sign on a value that rounds to zero ("-0.0" reads as a direction). The CLI's study summary,
/// the report and the app (`decimals` in `ui/src/units.ts`) print numbers so, so that the same
/// number reads the same in all three.
pub fn fixed(x: f64, d: usize) -> String {
    let t = format!("{x:.d$}");
    match t.strip_prefix('-') {
        Some(abs) if abs.chars().all(|c| c == '0' || c == '.') => abs.to_string(),
        _ => t,
    }
}

/// An interval as text, `lo to hi`, each side scaled by `k` with `d` decimals ([`fixed`]); an
/// open side reads `≤ hi` or `≥ lo`, both open `—`. The CLI, the report and the app print it so.
/// (`to`, not a dash: a dash between negative numbers reads as a minus.)
pub fn interval_text(iv: &[Option<f64>; 2], k: f64, d: usize) -> String {
    let side = |x: f64| fixed(x * k, d);
    match *iv {
        [Some(lo), Some(hi)] => format!("{} to {}", side(lo), side(hi)),
        [None, Some(hi)] => format!("≤ {}", side(hi)),
        [Some(lo), None] => format!("≥ {}", side(lo)),
        [None, None] => "—".to_string(),
    }
}

/// A fraction of the runs as a percentage with one decimal, and its confidence interval if there
/// is one: `12.5 % (95 % CI 9.8–15.7 %)` (a dash: both sides are at least zero). The CLI, the
/// report and the app (`pct` in `ui/src/studies.ts`) print it so.
pub fn fraction_text(x: f64, ci: Option<[f64; 2]>) -> String {
    let p = |x: f64| fixed(100.0 * x, 1);
    match ci {
        Some([lo, hi]) => format!("{} % (95 % CI {}–{} %)", p(x), p(lo), p(hi)),
        None => format!("{} %", p(x)),
    }
}

fn percentile_interval(sorted: &[f64], q: f64) -> [Option<f64>; 2] {
    let (l, u) = quantile_ranks(sorted.len(), q);
    [l.map(|l| sorted[l - 1]), u.map(|u| sorted[u - 1])]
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
        ci95: Some(PercentileIntervals {
            p5: percentile_interval(&sorted, 0.05),
            p50: percentile_interval(&sorted, 0.5),
            p95: percentile_interval(&sorted, 0.95),
        }),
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

    /// The ranks against exact binomial sums (rational arithmetic, Python's `math.comb`): the
    /// median of 20 and of 100 samples as in the published tables of median intervals (`X_(6)` to
    /// `X_(15)`, `X_(40)` to `X_(61)`), and the tails of 1,000 and of 40 samples.
    #[test]
    fn the_ranks_are_the_binomial_ones() {
        assert_eq!(quantile_ranks(20, 0.5), (Some(6), Some(15)));
        assert_eq!(quantile_ranks(100, 0.5), (Some(40), Some(61)));
        assert_eq!(quantile_ranks(1000, 0.95), (Some(936), Some(964)));
        assert_eq!(quantile_ranks(1000, 0.05), (Some(37), Some(65)));
        assert_eq!(quantile_ranks(40, 0.95), (Some(35), None));
        assert_eq!(quantile_ranks(40, 0.05), (None, Some(6)));
        // The largest sample bounds the 95th percentile from above once 0.95^n <= 2.5 %, from
        // n = ln 0.025 / ln 0.95 = 71.9 on.
        assert_eq!(quantile_ranks(71, 0.95).1, None);
        assert_eq!(quantile_ranks(72, 0.95).1, Some(72));
        assert_eq!(quantile_ranks(0, 0.5), (None, None));
    }

    /// Over 4,000 draws of 200 uniform samples the intervals hold the true quantiles at least 95 %
    /// of the time (less three standard errors of the count, 0.0034).
    #[test]
    fn the_intervals_cover_the_true_percentiles() {
        let mut seed = 7u64;
        let mut uniform = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut hits = [0usize; 3];
        let trials = 4000;
        for _ in 0..trials {
            let v: Vec<f64> = (0..200).map(|_| uniform()).collect();
            let ci = summarise(&v, 10).and_then(|s| s.ci95).expect("intervals");
            for (k, (iv, q)) in [(ci.p5, 0.05), (ci.p50, 0.5), (ci.p95, 0.95)].into_iter().enumerate() {
                let [Some(lo), Some(hi)] = iv else { panic!("200 samples bound every side") };
                if lo <= q && q <= hi {
                    hits[k] += 1;
                }
            }
        }
        let cover = hits.map(|h| h as f64 / trials as f64);
        println!("coverage p5 {} p50 {} p95 {}", cover[0], cover[1], cover[2]);
        assert!(cover.iter().all(|&c| c > CONFIDENCE - 3.0 * (0.05f64 * 0.95 / trials as f64).sqrt()));
    }

    /// Clopper–Pearson: none of `n` gives `[0, 1 - 0.025^(1/n)]`, all of them `[0.025^(1/n), 1]`;
    /// 3 of 10 gives the textbook `[0.0667, 0.6525]`.
    #[test]
    fn the_proportion_interval_is_clopper_pearson() {
        let close = |a: f64, b: f64, tol: f64| (a - b).abs() < tol;
        let [lo, hi] = proportion_interval(0, 40).expect("interval");
        assert!(lo == 0.0 && close(hi, 1.0 - 0.025f64.powf(1.0 / 40.0), 1e-9), "{hi}");
        let [lo, hi] = proportion_interval(40, 40).expect("interval");
        assert!(hi == 1.0 && close(lo, 0.025f64.powf(1.0 / 40.0), 1e-9), "{lo}");
        let [lo, hi] = proportion_interval(3, 10).expect("interval");
        assert!(close(lo, 0.0667, 5e-5) && close(hi, 0.6525, 5e-5), "{lo} {hi}");
        assert_eq!(proportion_interval(1, 0), None);
    }

    #[test]
    fn an_open_side_reads_as_a_bound() {
        assert_eq!(interval_text(&[Some(1.234), Some(2.0)], 1.0, 2), "1.23 to 2.00");
        assert_eq!(interval_text(&[Some(-3.581), Some(-0.001)], 1.0, 2), "-3.58 to 0.00");
        assert_eq!(interval_text(&[None, Some(2000.0)], 1e-3, 1), "≤ 2.0");
        assert_eq!(interval_text(&[Some(5.0), None], 1.0, 0), "≥ 5");
        assert_eq!(interval_text(&[None, None], 1.0, 0), "—");
    }

    /// The cases the app's `decimals` (ui/src/units.ts) is tested against: exact ties go to the
    /// even digit (0.25 % of 10,000 runs, 25 of them, is 0.2 %), a value above a tie up, a
    /// value that rounds to zero has no minus.
    #[test]
    fn numbers_round_as_the_app_rounds_them() {
        for (x, d, t) in [
            (0.25, 1, "0.2"),
            (0.75, 1, "0.8"),
            (-0.25, 1, "-0.2"),
            (6.25, 1, "6.2"),
            (2.5, 0, "2"),
            (3.5, 0, "4"),
            (0.125, 2, "0.12"),
            (0.05, 1, "0.1"),
            (1.005, 2, "1.00"),
            (-0.04, 1, "0.0"),
            (-0.0, 2, "0.00"),
            (12.345678, 3, "12.346"),
        ] {
            assert_eq!(fixed(x, d), t, "{x} to {d} decimals");
        }
        assert_eq!(fixed(100.0 * (25.0 / 10_000.0), 1), "0.2");
        assert_eq!(fraction_text(0.0625, Some([0.01, 0.155])), "6.2 % (95 % CI 1.0–15.5 %)");
        assert_eq!(fraction_text(1.0, None), "100.0 %");
    }
}
