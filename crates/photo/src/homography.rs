//! The plane-to-photo homography from four or more point correspondences.
//!
//! Normalised direct linear transform (Hartley & Zisserman, *Multiple View Geometry*, alg. 4.2):
//! both point sets are moved to their centroid and scaled to a mean distance of √2, the 2n × 9
//! system is solved by SVD, and the result is denormalised. Written here on nalgebra's SVD
//! because imageproc's `Projection::from_control_points` takes exactly four points in `f32`,
//! while the expert may click more to average out click error, and wants each point's error.

use nalgebra::{DMatrix, Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// A fitted homography between a plane (metres) and the upright photo (pixels).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Homography {
    /// Row-major 3 × 3, plane metres → photo pixels, scaled so that the last entry is 1 where
    /// possible.
    pub plane_to_photo: [f64; 9],
    /// The inverse, photo pixels → plane metres.
    pub photo_to_plane: [f64; 9],
}

/// One point's fit: how far its reprojection lands from where it was clicked, and how far the
/// click maps from its given plane position.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct PointError {
    pub name: String,
    pub error_px: f64,
    pub error_m: f64,
}

/// The homography with its per-point errors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Fit {
    pub homography: Homography,
    pub points: Vec<PointError>,
    pub rms_error_px: f64,
    pub max_error_px: f64,
}

/// A clicked point and its known position on the plane.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Correspondence {
    pub name: String,
    /// Pixel coordinates on the upright photo: x to the right, y down, pixel centres at integers.
    pub px: [f64; 2],
    /// Coordinates on the plane in metres (the vehicle frame or the ground frame).
    pub m: [f64; 2],
}

impl Homography {
    fn mat(a: &[f64; 9]) -> Matrix3<f64> {
        Matrix3::from_row_slice(a)
    }
    /// A plane point in photo pixels (`None` on the horizon line).
    pub fn to_photo(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        apply(&Self::mat(&self.plane_to_photo), p)
    }
    /// A photo pixel on the plane (`None` on the horizon line).
    pub fn to_plane(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        apply(&Self::mat(&self.photo_to_plane), p)
    }
    /// Builds both directions from a plane → photo matrix.
    pub fn from_matrix(m: Matrix3<f64>) -> Option<Homography> {
        let inv = m.try_inverse()?;
        let norm = |m: Matrix3<f64>| {
            let s = if m[(2, 2)].abs() > 1e-12 { m[(2, 2)] } else { m.norm() };
            let m = m / s;
            let mut a = [0.0; 9];
            for r in 0..3 {
                for c in 0..3 {
                    a[r * 3 + c] = m[(r, c)];
                }
            }
            a
        };
        Some(Homography { plane_to_photo: norm(m), photo_to_plane: norm(inv) })
    }
}

fn apply(m: &Matrix3<f64>, p: [f64; 2]) -> Option<[f64; 2]> {
    let v = m * Vector3::new(p[0], p[1], 1.0);
    (v.z.abs() > 1e-12 * (v.x.abs() + v.y.abs() + 1.0)).then(|| [v.x / v.z, v.y / v.z])
}

/// The similarity that moves points to their centroid and scales them to mean distance √2.
fn normaliser(pts: &[[f64; 2]]) -> Matrix3<f64> {
    let n = pts.len() as f64;
    let (cx, cy) = (pts.iter().map(|p| p[0]).sum::<f64>() / n, pts.iter().map(|p| p[1]).sum::<f64>() / n);
    let mean = pts.iter().map(|p| ((p[0] - cx).powi(2) + (p[1] - cy).powi(2)).sqrt()).sum::<f64>() / n;
    let s = if mean > 0.0 { std::f64::consts::SQRT_2 / mean } else { 1.0 };
    Matrix3::new(s, 0.0, -s * cx, 0.0, s, -s * cy, 0.0, 0.0, 1.0)
}

/// Fits the homography to `points` (four or more, no three on a line).
pub fn fit(points: &[Correspondence]) -> Result<Fit, String> {
    if points.len() < 4 {
        return Err(format!("a homography needs at least 4 points; {} given", points.len()));
    }
    for (i, p) in points.iter().enumerate() {
        if !p.px.iter().chain(&p.m).all(|v| v.is_finite()) {
            return Err(format!("point {} ('{}') has a coordinate that is not a finite number", i + 1, p.name));
        }
    }
    let plane: Vec<[f64; 2]> = points.iter().map(|p| p.m).collect();
    let photo: Vec<[f64; 2]> = points.iter().map(|p| p.px).collect();
    let (tp, tq) = (normaliser(&plane), normaliser(&photo));
    // At least 9 rows so that the SVD returns the full 9 × 9 right factor (4 points give 8).
    let rows = (2 * points.len()).max(9);
    let mut a = DMatrix::<f64>::zeros(rows, 9);
    for (i, (p, q)) in plane.iter().zip(&photo).enumerate() {
        let p = tp * Vector3::new(p[0], p[1], 1.0);
        let q = tq * Vector3::new(q[0], q[1], 1.0);
        let (x, y, u, v) = (p.x, p.y, q.x, q.y);
        a.row_mut(2 * i).copy_from_slice(&[-x, -y, -1.0, 0.0, 0.0, 0.0, u * x, u * y, u]);
        a.row_mut(2 * i + 1).copy_from_slice(&[0.0, 0.0, 0.0, -x, -y, -1.0, v * x, v * y, v]);
    }
    let svd = a.svd(false, true);
    let vt = svd.v_t.ok_or("the point system could not be decomposed")?;
    let s = &svd.singular_values;
    let mut order: Vec<usize> = (0..s.len()).collect();
    order.sort_by(|&i, &j| s[i].total_cmp(&s[j]));
    // A second (near-)zero singular value means the solution is not unique: points repeat or
    // three of four lie on one line.
    if s[order[1]] < 1e-8 * s[order[8]] {
        return Err("the points do not fix a homography: some repeat, or three or more lie on one line".into());
    }
    let h = vt.row(order[0]);
    let hn = Matrix3::new(h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8]);
    // Three points on one line in one of the two sets, and four in general position in the
    // other, fix a unique solution that is singular: it maps the plane onto a line. Its
    // reprojection errors were infinite (and written as null in the overlay's record).
    let sv = hn.singular_values();
    if sv.min() < 1e-8 * sv.max() {
        return Err(
            "the points do not fix a homography: three or more of them lie on one line, in the photo or on the plane"
                .into(),
        );
    }
    let tq_inv = tq.try_inverse().ok_or("degenerate photo points")?;
    let m = tq_inv * hn * tp;
    let homography = Homography::from_matrix(m).ok_or("the homography is singular")?;
    let mut errs = Vec::with_capacity(points.len());
    for p in points {
        let e_px = homography.to_photo(p.m).map_or(f64::INFINITY, |q| (q[0] - p.px[0]).hypot(q[1] - p.px[1]));
        let e_m = homography.to_plane(p.px).map_or(f64::INFINITY, |q| (q[0] - p.m[0]).hypot(q[1] - p.m[1]));
        errs.push(PointError { name: p.name.clone(), error_px: e_px, error_m: e_m });
    }
    if let Some(e) = errs.iter().find(|e| !(e.error_px.is_finite() && e.error_m.is_finite())) {
        return Err(format!(
            "point '{}' lies on the horizon of the fitted homography: the points do not fix one",
            e.name
        ));
    }
    let rms = (errs.iter().map(|e| e.error_px * e.error_px).sum::<f64>() / errs.len() as f64).sqrt();
    let max = errs.iter().map(|e| e.error_px).fold(0.0, f64::max);
    Ok(Fit { homography, points: errs, rms_error_px: rms, max_error_px: max })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn known() -> Matrix3<f64> {
        // A camera looking obliquely at the plane: strong perspective, metres → pixels.
        Matrix3::new(210.0, -35.0, 640.0, 18.0, 95.0, 420.0, 0.02, -0.11, 1.0)
    }

    fn pts(m: &Matrix3<f64>, plane: &[[f64; 2]]) -> Vec<Correspondence> {
        plane
            .iter()
            .enumerate()
            .map(|(i, &p)| Correspondence { name: format!("P{i}"), px: apply(m, p).expect("finite"), m: p })
            .collect()
    }

    /// Four plane points in general position with three of their clicks on one line (or the
    /// other way round) are refused with the reason, not fitted to a homography that maps the
    /// plane onto a line.
    #[test]
    fn three_clicks_on_a_line_are_refused() {
        let plane = [[0.0, 0.0], [4.0, 0.2], [3.8, 1.7], [-0.3, 1.8]];
        let clicks = [[100.0, 100.0], [200.0, 100.0], [300.0, 100.0], [150.0, 300.0]];
        let corr = |m: &[[f64; 2]; 4], px: &[[f64; 2]; 4]| -> Vec<Correspondence> {
            (0..4).map(|i| Correspondence { name: format!("P{i}"), px: px[i], m: m[i] }).collect()
        };
        for c in [corr(&plane, &clicks), corr(&clicks, &plane)] {
            let e = fit(&c).expect_err("refused");
            assert!(e.contains("on one line"), "{e}");
        }
    }

    #[test]
    fn four_exact_points_recover_the_homography() {
        let m = known();
        let f = fit(&pts(&m, &[[0.0, 0.0], [4.0, 0.2], [3.8, 1.7], [-0.3, 1.8]])).expect("fit");
        assert!(f.max_error_px < 1e-8, "{f:?}");
        for p in [[1.0, 1.0], [2.5, -0.5], [-1.0, 3.0]] {
            let a = apply(&m, p).expect("finite");
            let b = f.homography.to_photo(p).expect("finite");
            assert!((a[0] - b[0]).hypot(a[1] - b[1]) < 1e-7, "{a:?} {b:?}");
            let back = f.homography.to_plane(b).expect("finite");
            assert!((back[0] - p[0]).hypot(back[1] - p[1]) < 1e-9);
        }
    }

    #[test]
    fn more_points_with_click_noise_average_out() {
        let m = known();
        let plane: Vec<[f64; 2]> = (0..12).map(|i| [f64::from(i % 4) * 1.3, f64::from(i / 4) * 0.9]).collect();
        let mut c = pts(&m, &plane);
        // Deterministic ±0.4 px "click" noise.
        for (i, p) in c.iter_mut().enumerate() {
            let s = if i % 2 == 0 { 0.4 } else { -0.4 };
            p.px[0] += s;
            p.px[1] -= s * 0.5;
        }
        let f = fit(&c).expect("fit");
        assert!(f.rms_error_px < 0.5 && f.max_error_px < 0.9, "{f:?}");
        assert!(f.points.iter().all(|e| e.error_px > 0.0 && e.error_m < 0.02));
    }

    #[test]
    fn degenerate_points_are_refused() {
        let m = known();
        assert!(fit(&pts(&m, &[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])).expect_err("3").contains("at least 4"));
        let e = fit(&pts(&m, &[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [0.0, 1.0]])).expect_err("collinear");
        assert!(e.contains("one line"), "{e}");
        let mut c = pts(&m, &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        c[2].px[0] = f64::NAN;
        assert!(fit(&c).expect_err("nan").contains("point 3"));
    }
}
