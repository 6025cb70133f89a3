//! How a run compares with what was measured at the scene: the rest positions and crush given as
//! `measured` in the scenario, and EDR delta-V given in a fit's spec.

use recontour_engine::result::VehicleResult;

/// Reconstructed minus measured crush at the measured stations.
///
/// The measured profile has 2, 4 or 6 equally spaced stations (CRASH3 practice) over the damaged
/// width; the run's profile has six (C1..C6) over its damaged width. Fewer measured stations are
/// compared with the run's profile interpolated linearly at the same fractions of the width. A
/// run that left no profile counts as zero crush everywhere.
pub fn crush_differences(computed: &[f64], measured: &[f64]) -> Vec<f64> {
    let at = |f: f64| -> f64 {
        if computed.len() < 2 {
            return computed.first().copied().unwrap_or(0.0);
        }
        let x = f * (computed.len() - 1) as f64;
        let k = (x.floor() as usize).min(computed.len() - 2);
        computed[k] + (x - k as f64) * (computed[k + 1] - computed[k])
    };
    let n = measured.len();
    measured.iter().enumerate().map(|(i, m)| at(if n > 1 { i as f64 / (n - 1) as f64 } else { 0.0 }) - m).collect()
}

/// Root mean square of [`crush_differences`].
pub fn crush_rms_m(v: &VehicleResult, measured: &[f64]) -> f64 {
    let d = crush_differences(&v.crush_profile_m, measured);
    if d.is_empty() { 0.0 } else { (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fewer_stations_compare_with_the_interpolated_profile() {
        let c = [0.5, 0.4, 0.3, 0.2, 0.1, 0.0];
        let d6 = crush_differences(&c, &c);
        assert!(d6.iter().all(|d| d.abs() < 1e-15));
        // Four stations at 0, 1/3, 2/3 and 1 of the width of a linear profile.
        let d4 = crush_differences(&c, &[0.5, 0.5 - 0.5 / 3.0, 0.5 - 1.0 / 3.0, 0.0]);
        assert!(d4.iter().all(|d| d.abs() < 1e-12), "{d4:?}");
        let d2 = crush_differences(&c, &[0.4, 0.1]);
        assert!((d2[0] - 0.1).abs() < 1e-12 && (d2[1] + 0.1).abs() < 1e-12);
    }
}
