//! Load–crush laws of the node springs, per unit of contour width.
//!
//! A spring's crush `c` is its inward displacement along the contour normal of the face it belongs
//! to (metres; positive = crushed). Forces are per metre of width (N/m) and become node forces
//! when multiplied by the width the spring represents, so a resampled contour keeps its stiffness.
//!
//! Loading follows the zone's curve; unloading follows a straight line from the largest crush
//! reached, `c_max`, down to the permanent set `c_perm`. Within one time step the history is
//! frozen, which makes the force a non-decreasing function of `c` and the spring energy convex in
//! the node displacement — the property the force solve ([`crate::equilibrium`]) relies on.
//!
//! Choices the method page leaves open, written down here:
//! - **Threshold (Campbell `A`)**: the jump from 0 to `A` at zero crush is replaced by a linear ramp
//!   over [`THRESHOLD_RAMP_M`]; it changes the absorbed energy by `A·ramp/2` per metre of width
//!   (12.5 J/m for A = 50 kN/m), far below any measured uncertainty, and keeps Newton's method
//!   well defined.
//! - **Restitution** `e` sets the unloading slope so that the energy recovered from `c_max` is
//!   `e²` times the energy absorbed (for the linear law this is `k/e²`). Values of `e` below
//!   [`MIN_RESTITUTION`] are raised to it; the unloading slope is never flatter than the secant to
//!   the origin (the permanent set is never negative) nor steeper than [`MAX_UNLOADING_RATIO`] times
//!   the reference stiffness.
//! - **Pulling a node outward** beyond its permanent set is resisted with the unloading slope, so
//!   the outline never bulges out without a force doing it.
//! - **Tangential springs** (shear along the face) follow the zone's loading curve scaled by
//!   `tangential_ratio`, in either direction while virgin; once loaded they remember the direction
//!   and largest excursion like a normal spring, so sheet metal dragged along by a neighbouring
//!   dent (through the rods) keeps its permanent set instead of springing back. Loading in the
//!   opposite direction meets the unloading line (no reverse yielding within one impact).

use serde::Serialize;

/// Width of the ramp that replaces the Campbell threshold jump, metres.
pub const THRESHOLD_RAMP_M: f64 = 5e-4;
/// Largest crush or shear that leaves no permanent set (see [`SpringBranches::new`]).
pub const ELASTIC_LIMIT_M: f64 = 1e-4;
/// Crush within which a spring counts as sitting on its kink (see [`Branch::stiffness`]).
pub const KINK_M: f64 = 1e-12;
/// Smallest restitution used to derive an unloading slope.
pub const MIN_RESTITUTION: f64 = 0.01;
/// Cap of the unloading slope relative to the reference stiffness.
pub const MAX_UNLOADING_RATIO: f64 = 1e4;
/// Floor of the loading slope relative to the reference stiffness (keeps plateaus strictly convex).
pub const MIN_LOADING_RATIO: f64 = 1e-3;
/// Floor of the tangential stiffness relative to the reference stiffness.
pub const MIN_TANGENTIAL_RATIO: f64 = 1e-3;

/// The loading branch of a zone, per unit width.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum LoadCurve {
    /// `f/w = A + B·C` once crush begins (`A = 0` gives the linear Campbell law).
    Campbell { a_n_per_m: f64, b_n_per_m2: f64 },
    /// Piecewise-linear through `(crush m, force N/m)` points; the first at zero crush, forces
    /// non-decreasing; continued with the last slope beyond the last point.
    Points(Vec<(f64, f64)>),
}

/// How a zone unloads.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Unloading {
    /// Energy recovered / absorbed = `e²`.
    Restitution(f64),
    /// A given unloading slope, N/m per metre of width.
    Stiffness(f64),
}

/// Everything the springs of one zone need.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ZoneLaw {
    pub load: LoadCurve,
    pub unloading: Unloading,
    pub tangential_ratio: f64,
    /// [`MIN_LOADING_RATIO`]·[`ZoneLaw::k_ref`], the floor of [`ZoneLaw::slope`]: every
    /// tangent of a loading spring needs it, and a point curve's `k_ref` is a pass over its
    /// segments.
    #[serde(skip)]
    slope_floor: f64,
}

impl ZoneLaw {
    /// Builds a law, normalising a point curve with a non-zero first force into a ramp.
    pub fn new(load: LoadCurve, unloading: Unloading, tangential_ratio: f64) -> ZoneLaw {
        let load = match load {
            LoadCurve::Points(p) if p.first().is_some_and(|q| q.1 > 0.0) => {
                let f0 = p[0].1;
                let mut q = vec![(0.0, 0.0)];
                let slope1 = if p.len() > 1 { (p[1].1 - p[0].1) / (p[1].0 - p[0].0) } else { 0.0 };
                q.push((THRESHOLD_RAMP_M, f0 + slope1 * THRESHOLD_RAMP_M));
                q.extend(p.into_iter().skip(1).filter(|x| x.0 > THRESHOLD_RAMP_M));
                LoadCurve::Points(q)
            }
            other => other,
        };
        ZoneLaw::with_floor(load, unloading, tangential_ratio)
    }

    fn with_floor(load: LoadCurve, unloading: Unloading, tangential_ratio: f64) -> ZoneLaw {
        let mut law = ZoneLaw { load, unloading, tangential_ratio, slope_floor: 0.0 };
        law.slope_floor = MIN_LOADING_RATIO * law.k_ref();
        law
    }

    /// Reference stiffness per width (N/m²): `B`, or for a plateau law `A` over 0.1 m, or the
    /// steepest segment of a point curve.
    pub fn k_ref(&self) -> f64 {
        match &self.load {
            LoadCurve::Campbell { a_n_per_m, b_n_per_m2 } => {
                if *b_n_per_m2 > 0.0 {
                    *b_n_per_m2
                } else {
                    (a_n_per_m / 0.1).max(1.0)
                }
            }
            LoadCurve::Points(p) => p
                .windows(2)
                .map(|w| (w[1].1 - w[0].1) / (w[1].0 - w[0].0))
                .filter(|k| k.is_finite())
                .fold(1.0_f64, f64::max),
        }
    }

    /// Loading force per width at crush `c >= 0`.
    pub fn force(&self, c: f64) -> f64 {
        let c = c.max(0.0);
        match &self.load {
            LoadCurve::Campbell { a_n_per_m: a, b_n_per_m2: b } => {
                if *a > 0.0 && c < THRESHOLD_RAMP_M {
                    (a / THRESHOLD_RAMP_M + b) * c
                } else {
                    a + b * c
                }
            }
            LoadCurve::Points(p) => {
                let (i, c0, f0, k) = segment(p, c);
                let _ = i;
                f0 + k * (c - c0)
            }
        }
    }

    /// Energy per width absorbed along the loading curve from 0 to `c`.
    pub fn energy(&self, c: f64) -> f64 {
        let c = c.max(0.0);
        match &self.load {
            LoadCurve::Campbell { a_n_per_m: a, b_n_per_m2: b } => {
                if *a > 0.0 {
                    let r = THRESHOLD_RAMP_M;
                    if c < r {
                        0.5 * (a / r + b) * c * c
                    } else {
                        0.5 * (a + b * r) * r + a * (c - r) + 0.5 * b * (c * c - r * r)
                    }
                } else {
                    0.5 * b * c * c
                }
            }
            LoadCurve::Points(p) => {
                let mut e = 0.0;
                for w in p.windows(2) {
                    let (c0, f0) = w[0];
                    let (c1, f1) = w[1];
                    if c <= c0 {
                        break;
                    }
                    let ce = c.min(c1);
                    let fe = f0 + (f1 - f0) * (ce - c0) / (c1 - c0);
                    e += 0.5 * (f0 + fe) * (ce - c0);
                }
                let (cl, fl) = *p.last().unwrap_or(&(0.0, 0.0));
                if c > cl {
                    let k = last_slope(p);
                    e += fl * (c - cl) + 0.5 * k * (c - cl) * (c - cl);
                }
                e
            }
        }
    }

    /// Slope of the loading curve just above `c`, floored at [`MIN_LOADING_RATIO`]·`k_ref`.
    pub fn slope(&self, c: f64) -> f64 {
        let c = c.max(0.0);
        let k = match &self.load {
            LoadCurve::Campbell { a_n_per_m: a, b_n_per_m2: b } => {
                if *a > 0.0 && c < THRESHOLD_RAMP_M {
                    a / THRESHOLD_RAMP_M + b
                } else {
                    *b
                }
            }
            LoadCurve::Points(p) => segment(p, c).3,
        };
        k.max(self.slope_floor)
    }

    /// [`ZoneLaw::force`] and [`ZoneLaw::slope`] at once, to the bit: the gradient cache needs
    /// both for every spring it evaluates, and one pass over the curve serves them.
    #[inline]
    pub fn force_slope(&self, c: f64) -> (f64, f64) {
        let c = c.max(0.0);
        let (f, k) = match &self.load {
            LoadCurve::Campbell { a_n_per_m: a, b_n_per_m2: b } => {
                if *a > 0.0 && c < THRESHOLD_RAMP_M {
                    let k = a / THRESHOLD_RAMP_M + b;
                    (k * c, k)
                } else {
                    (a + b * c, *b)
                }
            }
            LoadCurve::Points(p) => {
                let (_, c0, f0, k) = segment(p, c);
                (f0 + k * (c - c0), k)
            }
        };
        (f, k.max(self.slope_floor))
    }

    /// The law of the tangential springs: this one scaled by `tangential_ratio` (floored at
    /// [`MIN_TANGENTIAL_RATIO`]).
    pub fn tangential(&self) -> ZoneLaw {
        let r = self.tangential_ratio.max(MIN_TANGENTIAL_RATIO);
        let load = match &self.load {
            LoadCurve::Campbell { a_n_per_m, b_n_per_m2 } => {
                LoadCurve::Campbell { a_n_per_m: a_n_per_m * r, b_n_per_m2: b_n_per_m2 * r }
            }
            LoadCurve::Points(p) => LoadCurve::Points(p.iter().map(|(c, f)| (*c, f * r)).collect()),
        };
        let unloading = match self.unloading {
            Unloading::Stiffness(k) => Unloading::Stiffness(k * r),
            e => e,
        };
        ZoneLaw::with_floor(load, unloading, r)
    }

    /// The unloading branch that starts at the largest crush reached.
    pub fn branch(&self, c_max: f64) -> Branch {
        let c_max = c_max.max(0.0);
        let k_ref = self.k_ref();
        let f_max = self.force(c_max);
        let e_abs = self.energy(c_max);
        let cap = MAX_UNLOADING_RATIO * k_ref;
        let mut ku = match self.unloading {
            Unloading::Stiffness(k) => k,
            Unloading::Restitution(e) => {
                let e = e.clamp(MIN_RESTITUTION, 1.0);
                if e_abs > 0.0 && f_max > 0.0 {
                    f_max * f_max / (2.0 * e * e * e_abs)
                } else {
                    // A spring never loaded has no unloading line yet: pulling it outward meets
                    // its loading slope, so the law has no kink at zero and the many springs
                    // of an untouched contour stay smooth for Newton's method.
                    self.slope(0.0)
                }
            }
        };
        ku = ku.min(cap);
        if c_max > 0.0 {
            ku = ku.max(f_max / c_max);
        }
        ku = ku.max(self.slope(c_max));
        let c_perm = (c_max - f_max / ku).max(0.0);
        Branch {
            c_max,
            f_max,
            ku,
            c_perm,
            energy_at_max: 0.5 * ku * (c_max - c_perm).powi(2),
            law_energy_at_max: e_abs,
        }
    }
}

fn last_slope(p: &[(f64, f64)]) -> f64 {
    if p.len() < 2 {
        return 0.0;
    }
    let a = p[p.len() - 2];
    let b = p[p.len() - 1];
    (b.1 - a.1) / (b.0 - a.0)
}

/// The segment of a point curve that holds `c`: (index, c0, f0, slope).
fn segment(p: &[(f64, f64)], c: f64) -> (usize, f64, f64, f64) {
    for (i, w) in p.windows(2).enumerate() {
        if c < w[1].0 {
            return (i, w[0].0, w[0].1, (w[1].1 - w[0].1) / (w[1].0 - w[0].0));
        }
    }
    let (cl, fl) = *p.last().unwrap_or(&(0.0, 0.0));
    (p.len().saturating_sub(1), cl, fl, last_slope(p))
}

/// A spring's law for one time step, given its history (per unit width).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    pub c_max: f64,
    pub f_max: f64,
    /// Unloading slope.
    pub ku: f64,
    /// Crush left when the spring is fully unloaded.
    pub c_perm: f64,
    /// Elastic energy held at `c_max` on the unloading line.
    pub energy_at_max: f64,
    /// Loading-curve energy at `c_max`.
    pub law_energy_at_max: f64,
}

impl Branch {
    /// Force per width at crush `c` (negative when the node is pulled out past its set).
    #[inline]
    pub fn force(&self, law: &ZoneLaw, c: f64) -> f64 {
        if c > self.c_max { law.force(c) } else { self.ku * (c - self.c_perm) }
    }

    /// Potential per width whose derivative is [`Branch::force`]; zero at the permanent set.
    #[inline]
    pub fn potential(&self, law: &ZoneLaw, c: f64) -> f64 {
        if c > self.c_max {
            self.energy_at_max + law.energy(c) - self.law_energy_at_max
        } else {
            0.5 * self.ku * (c - self.c_perm).powi(2)
        }
    }

    /// Whether `c` is on the kink at the largest crush, where the two slopes meet:
    /// [`Branch::stiffness`] takes the loading one there, [`Branch::unloading_stiffness`] (for a
    /// spring that has been loaded) the unloading one. The same comparisons as theirs, to the bit.
    #[inline]
    pub fn on_kink(&self, c: f64) -> bool {
        c >= self.c_max - KINK_M && c <= self.c_max + KINK_M
    }

    /// Tangent stiffness per width at `c`. At the kink itself (`c = c_max`, where a spring is left
    /// after being loaded) this is the loading slope: a Newton step from a loaded state looks
    /// in the direction of more load, and a stiff unloading slope there would make it overshoot.
    #[inline]
    pub fn stiffness(&self, law: &ZoneLaw, c: f64) -> f64 {
        if c >= self.c_max - KINK_M { law.slope(c) } else { self.ku }
    }

    /// [`Branch::force`] and the tangent stiffness ([`Branch::unloading_stiffness`] if
    /// `unloading`, else [`Branch::stiffness`]) at once, to the bit, with the loading curve
    /// evaluated once.
    #[inline]
    pub fn force_stiffness(&self, law: &ZoneLaw, c: f64, unloading: bool) -> (f64, f64) {
        if c > self.c_max {
            let (f, k) = law.force_slope(c);
            // Above the largest crush only a spring about to unload, within the kink, takes
            // the unloading slope (a spring never loaded has no kink: `c_max == 0`).
            if unloading && c <= self.c_max + KINK_M && self.c_max != 0.0 { (f, self.ku) } else { (f, k) }
        } else {
            let k = if unloading { self.unloading_stiffness(law, c) } else { self.stiffness(law, c) };
            (self.ku * (c - self.c_perm), k)
        }
    }

    /// Tangent stiffness per width at `c` for a spring about to unload: like
    /// [`Branch::stiffness`], but at the kink itself the unloading slope. A contour that relaxes
    /// from a loaded state leaves every loaded spring's kink outward, along the steep unloading
    /// line; the loading slope there would make Newton's first step overshoot the spring-back
    /// by the ratio of the slopes (`1/e²`).
    #[inline]
    pub fn unloading_stiffness(&self, law: &ZoneLaw, c: f64) -> f64 {
        if c > self.c_max + KINK_M || (self.c_max == 0.0 && c >= 0.0) { law.slope(c) } else { self.ku }
    }
}

/// What a spring remembers between steps.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SpringHistory {
    /// Largest crush reached.
    pub c_max: f64,
    /// Tangential excursion of largest magnitude reached (signed).
    pub t_peak: f64,
}

impl SpringHistory {
    /// Records the state a step ended in.
    pub fn update(&mut self, c: f64, t: f64) {
        if c > self.c_max {
            self.c_max = c;
        }
        if t.abs() > self.t_peak.abs() {
            self.t_peak = t;
        }
    }
}

/// Both laws of one half-edge spring for one step, with the history frozen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringBranches {
    pub normal: Branch,
    pub tangential: Branch,
    /// Direction of the tangential loading so far; 0 while the spring has never been sheared.
    pub t_sign: f64,
}

impl SpringBranches {
    pub fn new(normal: &ZoneLaw, tangential: &ZoneLaw, h: &SpringHistory) -> SpringBranches {
        // Below ELASTIC_LIMIT_M a spring is treated as never loaded (elastic, no kink): the nodes
        // far from a dent move by fractions of a micrometre, and giving each of them an unloading
        // kink there would make the force solve's Newton iterations chase them.
        let c_max = if h.c_max > ELASTIC_LIMIT_M { h.c_max } else { 0.0 };
        let t_peak = if h.t_peak.abs() > ELASTIC_LIMIT_M { h.t_peak } else { 0.0 };
        let t_sign = if t_peak != 0.0 { t_peak.signum() } else { 0.0 };
        SpringBranches { normal: normal.branch(c_max), tangential: tangential.branch(t_peak.abs()), t_sign }
    }

    /// Tangential force per width at shear `t`.
    #[inline]
    pub fn t_force(&self, law: &ZoneLaw, t: f64) -> f64 {
        if self.t_sign == 0.0 {
            t.signum() * law.force(t.abs())
        } else {
            self.t_sign * self.tangential.force(law, self.t_sign * t)
        }
    }

    #[inline]
    pub fn t_potential(&self, law: &ZoneLaw, t: f64) -> f64 {
        if self.t_sign == 0.0 { law.energy(t.abs()) } else { self.tangential.potential(law, self.t_sign * t) }
    }

    #[inline]
    pub fn t_stiffness(&self, law: &ZoneLaw, t: f64) -> f64 {
        if self.t_sign == 0.0 { law.slope(t.abs()) } else { self.tangential.stiffness(law, self.t_sign * t) }
    }

    /// Tangential counterpart of [`Branch::force_stiffness`].
    #[inline]
    pub fn t_force_stiffness(&self, law: &ZoneLaw, t: f64, unloading: bool) -> (f64, f64) {
        if self.t_sign == 0.0 {
            let (f, k) = law.force_slope(t.abs());
            (t.signum() * f, k)
        } else {
            let (f, k) = self.tangential.force_stiffness(law, self.t_sign * t, unloading);
            (self.t_sign * f, k)
        }
    }

    /// Tangential counterpart of [`Branch::unloading_stiffness`].
    #[inline]
    pub fn t_unloading_stiffness(&self, law: &ZoneLaw, t: f64) -> f64 {
        if self.t_sign == 0.0 { law.slope(t.abs()) } else { self.tangential.unloading_stiffness(law, self.t_sign * t) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn linear(e: f64) -> ZoneLaw {
        ZoneLaw::new(LoadCurve::Campbell { a_n_per_m: 0.0, b_n_per_m2: 1.0e6 }, Unloading::Restitution(e), 0.0)
    }

    #[test]
    fn linear_law_unloads_with_k_over_e_squared() {
        let law = linear(0.2);
        let b = law.branch(0.3);
        assert_relative_eq!(b.ku, 1.0e6 / 0.04, max_relative = 1e-12);
        // Recovered / absorbed = e^2.
        assert_relative_eq!(b.energy_at_max / law.energy(0.3), 0.04, max_relative = 1e-12);
        assert_relative_eq!(b.c_perm, 0.3 - 0.3 * 0.04, max_relative = 1e-12);
    }

    #[test]
    fn campbell_threshold_energy_matches_closed_form() {
        let law =
            ZoneLaw::new(LoadCurve::Campbell { a_n_per_m: 5.0e4, b_n_per_m2: 4.0e5 }, Unloading::Restitution(0.1), 0.5);
        let c: f64 = 0.4;
        let exact = 5.0e4 * c + 0.5 * 4.0e5 * c * c;
        // The ramp costs A * ramp / 2.
        assert_relative_eq!(law.energy(c), exact - 5.0e4 * THRESHOLD_RAMP_M / 2.0, max_relative = 1e-12);
        assert_relative_eq!(law.force(c), 5.0e4 + 4.0e5 * c, max_relative = 1e-12);
    }

    #[test]
    fn point_curve_energy_is_trapezoid_area() {
        let law = ZoneLaw::new(
            LoadCurve::Points(vec![(0.0, 0.0), (0.1, 1.0e5), (0.3, 1.5e5)]),
            Unloading::Stiffness(5.0e6),
            0.5,
        );
        assert_relative_eq!(law.energy(0.1), 5000.0, max_relative = 1e-12);
        assert_relative_eq!(law.energy(0.3), 5000.0 + 0.2 * 1.25e5, max_relative = 1e-12);
        // Beyond the last point the last slope continues.
        assert_relative_eq!(law.force(0.4), 1.75e5, max_relative = 1e-12);
        let b = law.branch(0.2);
        assert_relative_eq!(b.ku, 5.0e6, max_relative = 1e-12);
        assert_relative_eq!(b.c_perm, 0.2 - law.force(0.2) / 5.0e6, max_relative = 1e-12);
    }

    /// The combined evaluations give what the separate ones give, to the bit, on either side of
    /// and on every kink (zero crush, the ramp's end, the largest crush), loaded or virgin, for
    /// both curve kinds and both signs of shear.
    #[test]
    fn combined_evaluations_are_the_separate_ones() {
        let laws = [
            ZoneLaw::new(LoadCurve::Campbell { a_n_per_m: 5.0e4, b_n_per_m2: 4.0e5 }, Unloading::Restitution(0.1), 0.5),
            ZoneLaw::new(
                LoadCurve::Points(vec![(0.0, 0.0), (0.1, 1.0e5), (0.3, 1.5e5)]),
                Unloading::Stiffness(5.0e6),
                0.5,
            ),
        ];
        for law in &laws {
            let tlaw = law.tangential();
            for c_max in [0.0, 2e-4, 0.12] {
                let br = law.branch(c_max);
                let mut cs = vec![-0.01, 0.0, THRESHOLD_RAMP_M, 0.05, 0.1, 0.2, 0.4];
                cs.extend([c_max - KINK_M, c_max, c_max + KINK_M, c_max + 2.0 * KINK_M, c_max - 1e-6, c_max + 1e-6]);
                for &c in &cs {
                    assert_eq!(law.force_slope(c), (law.force(c), law.slope(c)));
                    assert_eq!(br.force_stiffness(law, c, false), (br.force(law, c), br.stiffness(law, c)));
                    assert_eq!(br.force_stiffness(law, c, true), (br.force(law, c), br.unloading_stiffness(law, c)));
                    for t_peak in [0.0, 0.05, -0.05] {
                        let h = SpringHistory { c_max, t_peak };
                        let sb = SpringBranches::new(law, &tlaw, &h);
                        for t in [c, -c] {
                            assert_eq!(
                                sb.t_force_stiffness(&tlaw, t, false),
                                (sb.t_force(&tlaw, t), sb.t_stiffness(&tlaw, t))
                            );
                            assert_eq!(
                                sb.t_force_stiffness(&tlaw, t, true),
                                (sb.t_force(&tlaw, t), sb.t_unloading_stiffness(&tlaw, t))
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn branch_force_is_continuous_and_monotone() {
        let law = ZoneLaw::new(
            LoadCurve::Campbell { a_n_per_m: 5.0e4, b_n_per_m2: 4.0e5 },
            Unloading::Restitution(0.15),
            0.5,
        );
        let b = law.branch(0.25);
        let below = b.force(&law, 0.25);
        let above = b.force(&law, 0.25 + 1e-12);
        assert_relative_eq!(below, above, max_relative = 1e-9);
        let mut last = f64::NEG_INFINITY;
        for i in 0..200 {
            let c = -0.05 + i as f64 * 0.002;
            let f = b.force(&law, c);
            assert!(f >= last, "force must not decrease with crush");
            last = f;
        }
        // The potential's derivative is the force.
        let h = 1e-7;
        for &c in &[0.1, 0.24, 0.3] {
            let d = (b.potential(&law, c + h) - b.potential(&law, c - h)) / (2.0 * h);
            assert_relative_eq!(d, b.force(&law, c), max_relative = 1e-5);
        }
    }
}
