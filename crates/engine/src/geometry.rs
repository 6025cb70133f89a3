//! Plane geometry on closed polygons: the few primitives the contact phase needs.
//!
//! Written here rather than taken from `geo` or `parry2d` because the engine needs exactly these
//! operations on its own node arrays, in a fixed evaluation order (results must be bit-for-bit
//! reproducible, and mirror images must give mirrored answers), and without converting between
//! point types on the hot path. Each function is short and tested against hand-computed cases.

use nalgebra::Vector2;

/// A point or vector in the plane, metres (or metres per second) as the caller decides.
pub type V2 = Vector2<f64>;

/// z-component of the cross product `a × b`.
#[inline]
pub fn cross(a: V2, b: V2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// `v` turned 90° counter-clockwise.
#[inline]
pub fn perp(v: V2) -> V2 {
    V2::new(-v.y, v.x)
}

/// `v` turned by the angle whose cosine and sine are given.
#[inline]
pub fn rotate(v: V2, cos: f64, sin: f64) -> V2 {
    V2::new(cos * v.x - sin * v.y, sin * v.x + cos * v.y)
}

/// Signed area (positive when the polygon runs counter-clockwise).
pub fn signed_area(pts: &[V2]) -> f64 {
    let n = pts.len();
    let mut a = 0.0;
    for i in 0..n {
        a += cross(pts[i], pts[(i + 1) % n]);
    }
    0.5 * a
}

/// Area centroid of a simple polygon; the vertex mean when the area vanishes.
pub fn centroid(pts: &[V2]) -> V2 {
    let n = pts.len();
    if n == 0 {
        return V2::zeros();
    }
    let mut a = 0.0;
    let mut c = V2::zeros();
    for i in 0..n {
        let p = pts[i];
        let q = pts[(i + 1) % n];
        let w = cross(p, q);
        a += w;
        c += (p + q) * w;
    }
    if a.abs() <= 1e-14 * perimeter(pts).powi(2).max(1e-300) {
        return pts.iter().sum::<V2>() / n as f64;
    }
    c / (3.0 * a)
}

/// Length of the closed polyline.
pub fn perimeter(pts: &[V2]) -> f64 {
    let n = pts.len();
    (0..n).map(|i| (pts[(i + 1) % n] - pts[i]).norm()).sum()
}

/// Crossing-number test. Points on the boundary may fall either way; callers treat a node lying
/// exactly on the other contour as touching, which carries no force either way.
pub fn point_in_polygon(p: V2, pts: &[V2]) -> bool {
    let n = pts.len();
    let mut inside = false;
    let mut j = n - 1;
    for i in 0..n {
        let a = pts[i];
        let b = pts[j];
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
            if p.x < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// The box of a body's outline in the body's own axes, placed in the plane: a pre-filter for
/// point-in-polygon tests that follows the body's heading, where an [`Aabb`] of the outline does
/// not. Two cars sliding along each other at an angle to the road's axes overlap in most of their
/// axis-aligned boxes, and a crossing-number test of each node there against every edge of the
/// other outline was half of contact detection; in the car's own axes its box is tight.
#[derive(Clone, Copy, Debug)]
pub struct OrientedBox {
    origin: V2,
    cos: f64,
    sin: f64,
    local: Aabb,
}

impl OrientedBox {
    /// The box of `local` (outline points in body axes, which `origin + rotate(p, cos, sin)`
    /// places), grown by [`OrientedBox::MARGIN_M`] so that no point the placed outline holds is
    /// left out by the round-off of turning it back.
    pub fn new(origin: V2, cos: f64, sin: f64, local: impl IntoIterator<Item = V2>) -> OrientedBox {
        OrientedBox::of_box(origin, cos, sin, Aabb::of(local))
    }

    /// [`OrientedBox::new`] from the box of the local points.
    pub fn of_box(origin: V2, cos: f64, sin: f64, local: Aabb) -> OrientedBox {
        OrientedBox { origin, cos, sin, local: local.inflate(Self::MARGIN_M) }
    }

    /// Far above the round-off of turning points of a few metres (1e-15 m), far below anything
    /// physical.
    pub const MARGIN_M: f64 = 1e-9;

    /// Whether `p` may lie inside the outline (`false`: it certainly does not).
    pub fn may_contain(&self, p: V2) -> bool {
        self.local.contains(rotate(p - self.origin, self.cos, -self.sin))
    }
}

/// Axis-aligned bounding box, the cheap pre-filter before point-in-polygon tests.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: V2,
    pub max: V2,
}

impl Aabb {
    pub fn from_points(pts: &[V2]) -> Aabb {
        Aabb::of(pts.iter().copied())
    }

    /// The box of `points` (empty: an inverted box that overlaps and contains nothing).
    pub fn of(points: impl IntoIterator<Item = V2>) -> Aabb {
        let mut b = Aabb::EMPTY;
        for p in points {
            b.grow(p);
        }
        b
    }

    /// The box of no points.
    pub const EMPTY: Aabb =
        Aabb { min: V2::new(f64::INFINITY, f64::INFINITY), max: V2::new(f64::NEG_INFINITY, f64::NEG_INFINITY) };

    /// Grows the box to hold `p`.
    #[inline]
    pub fn grow(&mut self, p: V2) {
        self.min = self.min.inf(&p);
        self.max = self.max.sup(&p);
    }

    pub fn overlaps(&self, o: &Aabb) -> bool {
        self.min.x <= o.max.x && o.min.x <= self.max.x && self.min.y <= o.max.y && o.min.y <= self.max.y
    }

    pub fn contains(&self, p: V2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// The box grown by `m` on every side.
    pub fn inflate(&self, m: f64) -> Aabb {
        Aabb { min: self.min - V2::new(m, m), max: self.max + V2::new(m, m) }
    }

    pub fn intersection(&self, o: &Aabb) -> Aabb {
        Aabb {
            min: V2::new(self.min.x.max(o.min.x), self.min.y.max(o.min.y)),
            max: V2::new(self.max.x.min(o.max.x), self.max.y.min(o.max.y)),
        }
    }

    pub fn segment_may_touch(&self, a: V2, b: V2) -> bool {
        !(a.x.max(b.x) < self.min.x
            || a.x.min(b.x) > self.max.x
            || a.y.max(b.y) < self.min.y
            || a.y.min(b.y) > self.max.y)
    }
}

/// Where a ray from `p` along `dir` first crosses the polygon boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// Distance along `dir` (in units of `|dir|`).
    pub t: f64,
    /// Edge from vertex `edge` to vertex `edge + 1` (cyclic).
    pub edge: usize,
    /// Position along the edge, 0 at its first vertex and 1 at its second.
    pub s: f64,
}

/// Nearest crossing, at `t > 0`, of the ray `p + t·dir` with the edges of the closed polygon.
pub fn ray_exit(p: V2, dir: V2, pts: &[V2]) -> Option<RayHit> {
    let n = pts.len();
    let mut best: Option<RayHit> = None;
    for i in 0..n {
        let a = pts[i];
        let b = pts[ring_next(i, n)];
        let e = b - a;
        let den = cross(dir, e);
        if den.abs() < 1e-300 {
            continue;
        }
        let ap = a - p;
        let t = cross(ap, e) / den;
        let s = cross(ap, dir) / den;
        if t > 0.0 && (0.0..=1.0).contains(&s) && best.is_none_or(|h| t < h.t) {
            best = Some(RayHit { t, edge: i, s });
        }
    }
    best
}

/// Nearest edge of a closed polygon to `p`, and the distance to it.
pub fn nearest_edge(p: V2, pts: &[V2]) -> (usize, f64) {
    let n = pts.len();
    (0..n)
        .map(|k| {
            let a = pts[k];
            let e = pts[ring_next(k, n)] - a;
            let t = ((p - a).dot(&e) / e.norm_squared().max(1e-300)).clamp(0.0, 1.0);
            (k, (a + e * t - p).norm())
        })
        .fold((0, f64::INFINITY), |b, c| if c.1 < b.1 { c } else { b })
}

/// Intersection point of segments `a0a1` and `b0b1`, if they properly cross or touch.
pub fn segment_intersection(a0: V2, a1: V2, b0: V2, b1: V2) -> Option<V2> {
    let r = a1 - a0;
    let s = b1 - b0;
    let den = cross(r, s);
    if den.abs() < 1e-300 {
        return None;
    }
    let q = b0 - a0;
    let t = cross(q, s) / den;
    let u = cross(q, r) / den;
    if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) { Some(a0 + r * t) } else { None }
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, collinear points dropped.
pub fn convex_hull(points: &[V2]) -> Vec<V2> {
    let mut p: Vec<V2> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let mut hull: Vec<V2> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &V2>> = if pass == 0 { Box::new(p.iter()) } else { Box::new(p.iter().rev()) };
        for &q in iter {
            while hull.len() >= start + 2 {
                let a = hull[hull.len() - 2];
                let b = hull[hull.len() - 1];
                if cross(b - a, q - a) <= 0.0 {
                    hull.pop();
                } else {
                    break;
                }
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// Whether a closed polygon is simple: no two non-adjacent edges touch.
/// Returns the first offending pair of edge indices.
pub fn first_self_intersection(pts: &[V2]) -> Option<(usize, usize)> {
    // A sweep along x over the edges' boxes: only edges whose boxes overlap can cross, and every
    // run checks its outlines (a vehicle's has a hundred points or so: testing every pair of
    // edges took 1.3 % of the example impact). Boxes are grown by a nanometre, far above the
    // round-off of the crossing test (some 1e-16 of the outline's size). Of the crossing pairs
    // the first in the order (i, j) is returned, as a loop over all pairs would find it.
    let n = pts.len();
    let edge = |i: usize| (pts[i], pts[ring_next(i, n)]);
    let boxes: Vec<Aabb> = (0..n).map(|i| Aabb::of([edge(i).0, edge(i).1]).inflate(1e-9)).collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| boxes[a].min.x.total_cmp(&boxes[b].min.x));
    let mut first: Option<(usize, usize)> = None;
    for (k, &p) in order.iter().enumerate() {
        for &q in &order[k + 1..] {
            if boxes[q].min.x > boxes[p].max.x {
                break;
            }
            let (i, j) = (p.min(q), p.max(q));
            if j == i + 1 || (i == 0 && j == n - 1) || first.is_some_and(|f| f <= (i, j)) {
                continue;
            }
            if boxes[p].overlaps(&boxes[q])
                && segment_intersection(edge(i).0, edge(i).1, edge(j).0, edge(j).1).is_some()
            {
                first = Some((i, j));
            }
        }
    }
    first
}

/// Index after `i` on a ring of `n` (`i < n`). Contours are rings; the hot loops step around
/// them millions of times per run, and this avoids an integer division each time.
#[inline]
pub fn ring_next(i: usize, n: usize) -> usize {
    if i + 1 == n { 0 } else { i + 1 }
}

/// Index before `i` on a ring of `n` (`i < n`).
#[inline]
pub fn ring_prev(i: usize, n: usize) -> usize {
    if i == 0 { n - 1 } else { i - 1 }
}

/// Index `k` places after `i` on a ring of `n` (`i < n`, `k <= n`).
#[inline]
pub fn ring_add(i: usize, k: usize, n: usize) -> usize {
    let j = i + k;
    if j >= n { j - n } else { j }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn square() -> Vec<V2> {
        vec![V2::new(0.0, 0.0), V2::new(2.0, 0.0), V2::new(2.0, 1.0), V2::new(0.0, 1.0)]
    }

    #[test]
    fn area_and_centroid_of_rectangle() {
        let s = square();
        assert_relative_eq!(signed_area(&s), 2.0, epsilon = 1e-15);
        let c = centroid(&s);
        assert_relative_eq!(c.x, 1.0, epsilon = 1e-15);
        assert_relative_eq!(c.y, 0.5, epsilon = 1e-15);
        let mut r = s.clone();
        r.reverse();
        assert_relative_eq!(signed_area(&r), -2.0, epsilon = 1e-15);
    }

    #[test]
    fn point_in_polygon_inside_outside() {
        let s = square();
        assert!(point_in_polygon(V2::new(1.0, 0.5), &s));
        assert!(!point_in_polygon(V2::new(2.5, 0.5), &s));
        assert!(!point_in_polygon(V2::new(1.0, -0.01), &s));
        // A concave L shape: the notch is outside.
        let l = vec![
            V2::new(0.0, 0.0),
            V2::new(2.0, 0.0),
            V2::new(2.0, 1.0),
            V2::new(1.0, 1.0),
            V2::new(1.0, 2.0),
            V2::new(0.0, 2.0),
        ];
        assert!(point_in_polygon(V2::new(0.5, 1.5), &l));
        assert!(!point_in_polygon(V2::new(1.5, 1.5), &l));
    }

    /// The oriented box holds every point the placed outline holds, and leaves out points that
    /// the axis-aligned box of a turned outline holds but the outline does not.
    #[test]
    fn the_oriented_box_holds_what_the_outline_holds() {
        let local = [V2::new(2.0, -0.8), V2::new(2.0, 0.8), V2::new(-2.0, 0.8), V2::new(-2.0, -0.8)];
        let (h, origin) = (0.7_f64, V2::new(10.0, -3.0));
        let placed: Vec<V2> = local.iter().map(|p| origin + rotate(*p, h.cos(), h.sin())).collect();
        let obb = OrientedBox::new(origin, h.cos(), h.sin(), local.iter().copied());
        let aabb = Aabb::from_points(&placed);
        let (mut inside, mut cut) = (0, 0);
        for i in 0..=80 {
            for j in 0..=80 {
                let p = V2::new(
                    aabb.min.x + (aabb.max.x - aabb.min.x) * i as f64 / 80.0,
                    aabb.min.y + (aabb.max.y - aabb.min.y) * j as f64 / 80.0,
                );
                if point_in_polygon(p, &placed) {
                    inside += 1;
                    assert!(obb.may_contain(p), "{p:?} is inside the outline");
                } else if !obb.may_contain(p) {
                    cut += 1;
                }
            }
        }
        // The corners themselves, on the boundary.
        assert!(placed.iter().all(|p| obb.may_contain(*p)));
        assert!(inside > 1000 && cut > 1000, "{inside} inside, {cut} left out");
        assert!(!obb.may_contain(origin + rotate(V2::new(2.01, 0.0), h.cos(), h.sin())));
    }

    #[test]
    fn ray_exit_finds_nearest_edge() {
        let s = square();
        let h = ray_exit(V2::new(1.5, 0.5), V2::new(1.0, 0.0), &s).expect("hit");
        assert_eq!(h.edge, 1);
        assert_relative_eq!(h.t, 0.5, epsilon = 1e-15);
        assert_relative_eq!(h.s, 0.5, epsilon = 1e-15);
        let h = ray_exit(V2::new(1.5, 0.5), V2::new(-1.0, 0.0), &s).expect("hit");
        assert_eq!(h.edge, 3);
        assert_relative_eq!(h.t, 1.5, epsilon = 1e-15);
    }

    #[test]
    fn hull_of_points() {
        let pts = vec![
            V2::new(0.0, 0.0),
            V2::new(1.0, 0.0),
            V2::new(0.5, 0.2),
            V2::new(1.0, 1.0),
            V2::new(0.0, 1.0),
            V2::new(0.5, 1.0),
        ];
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 4);
        assert_relative_eq!(signed_area(&h), 1.0, epsilon = 1e-15);
    }

    #[test]
    fn self_intersection_of_bow_tie() {
        let bow = vec![V2::new(0.0, 0.0), V2::new(1.0, 1.0), V2::new(1.0, 0.0), V2::new(0.0, 1.0)];
        assert!(first_self_intersection(&bow).is_some());
        assert!(first_self_intersection(&square()).is_none());
    }

    /// The sweep finds the pair a test of every pair of edges finds first, on random polygons
    /// (most cross themselves somewhere, some several times), on star-shaped ones (simple) and on
    /// ones with collinear, touching and repeated-coordinate edges.
    #[test]
    fn the_sweep_finds_the_first_crossing_of_all_pairs() {
        fn all_pairs(pts: &[V2]) -> Option<(usize, usize)> {
            let n = pts.len();
            for i in 0..n {
                for j in (i + 2)..n {
                    if i == 0 && j == n - 1 {
                        continue;
                    }
                    if segment_intersection(pts[i], pts[(i + 1) % n], pts[j], pts[(j + 1) % n]).is_some() {
                        return Some((i, j));
                    }
                }
            }
            None
        }
        let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut crossing, mut simple) = (0, 0);
        for case in 0..600 {
            let n = 3 + case % 40;
            let pts: Vec<V2> = match case % 3 {
                // On a coarse grid: shared coordinates, collinear and touching edges.
                0 => (0..n).map(|_| V2::new((next() * 8.0).round(), (next() * 8.0).round())).collect(),
                1 => (0..n).map(|_| V2::new(next() * 4.0, next() * 2.0)).collect(),
                // Star-shaped about the origin: simple.
                _ => (0..n)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / n as f64;
                        V2::new(a.cos(), a.sin()) * (1.0 + next())
                    })
                    .collect(),
            };
            let expected = all_pairs(&pts);
            assert_eq!(first_self_intersection(&pts), expected, "case {case}: {pts:?}");
            if expected.is_some() {
                crossing += 1;
            } else {
                simple += 1;
            }
        }
        assert!(crossing > 300 && simple > 150, "{crossing} crossing, {simple} simple");
    }
}
