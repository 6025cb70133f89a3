//! Contact between two bodies at one time step: intruded nodes, impact centre, closing velocity,
//! impact plane, friction cone and PDOF, and the directly connected node pairs.
//!
//! Choices made where the method page allows better than the paper, and why:
//! - **Impact centre**: the area centroid of the convex hull of the intruded nodes and of the
//!   points where the two outlines cross — the overlap region for the small intrusions of one time
//!   step — rather than the centroid of the intruded nodes alone, which is undefined for one node.
//! - **Impact plane**: the line through the two crossing points of the outlines that lie farthest
//!   apart (the chord of the overlap). For a corner driven into a flat side it is the side, not the
//!   corner's own contour, which the paper's "line through the master's first two intruded nodes"
//!   would give. Without two crossings (one outline inside the other) the plane falls back to the
//!   master's contour along its intruded nodes. The *master* (more intruded nodes) orients the
//!   plane's normal.
//! - **Pairs**: every intruded node of either body is linked to the face of the other outline
//!   that it entered, found along the impact-plane normal ([`link_nodes`]). Where that face lies
//!   far across the other body — a node hooked into a pocket of the other outline, as when two
//!   corners interlock — the node is linked to its nearest face instead: along the normal its
//!   "intrusion" would be the other car's width (metres in one step), and the force solve would
//!   drive the two contours through each other (5 m of crush in a 3.5 m car,
//!   tests/interlocked.rs). With that rule no second force solve is needed for nodes left inside
//!   the deformed outlines after the solve: what a solve leaves, the next step links. An earlier
//!   version took up to four such solves per step, which doubled the cost of an impact and was
//!   the less robust of the two over 1,200 random crashes (README, performance).

use crate::geometry::{
    Aabb, OrientedBox, V2, convex_hull, cross, nearest_edge, perp, point_in_polygon, ray_exit, ring_next,
    segment_intersection,
};

/// A body as the contact phase sees it: its current outline in the global frame.
pub struct BodyView<'a> {
    pub points: &'a [V2],
    pub bbox: Aabb,
    /// The outline's box in the body's own axes, if it has any (an obstacle need not).
    pub frame: Option<OrientedBox>,
    /// CG position and velocity, yaw rate (zero for obstacles).
    pub cg: V2,
    pub vel: V2,
    pub yaw_rate: f64,
}

impl BodyView<'_> {
    /// Velocity of the body's material point at `p`.
    pub fn point_velocity(&self, p: V2) -> V2 {
        self.vel + perp(p - self.cg) * self.yaw_rate
    }
}

/// One directly connected pair: a node of one body and the point of the other body's outline that
/// it is paired with along the PDOF.
#[derive(Clone, Copy, Debug)]
pub struct Link {
    /// Intrusion along the PDOF, metres.
    pub delta: f64,
    /// Body and node index of the intruded node.
    pub node_body: usize,
    pub node: usize,
    /// Direction in which the force pushes that node (global).
    pub node_dir: V2,
    /// Body, edge and position on the edge of the paired outline point; pushed along `-node_dir`.
    pub edge_body: usize,
    pub edge: usize,
    pub s: f64,
    /// Whether the link's relative velocity lay outside its friction cone.
    pub sliding: bool,
}

/// The contact of bodies `a < b` at one step.
#[derive(Clone, Debug)]
pub struct Contact {
    pub a: usize,
    pub b: usize,
    pub centre: V2,
    /// Impact-plane normal, pointing from `a` into `b`.
    pub normal: V2,
    /// PDOF at the impact centre: unit direction of the force on `b` from the impact plane, the
    /// closing velocity there and the friction cone (each link has its own, see [`Link`]).
    pub dir: V2,
    /// Whether the closing velocity at the centre lay outside the friction cone.
    pub sliding: bool,
    /// Friction coefficient of the cone.
    pub mu: f64,
    /// Closing velocity `V_C^b - V_C^a`.
    pub v_rel: V2,
    pub master: usize,
    pub intruded_a: Vec<usize>,
    pub intruded_b: Vec<usize>,
    pub links: Vec<Link>,
}

fn nodes_inside(a: &BodyView, b: &BodyView, region: &Aabb) -> Vec<usize> {
    a.points
        .iter()
        .enumerate()
        .filter(|(_, p)| {
            region.contains(**p) && b.frame.is_none_or(|f| f.may_contain(**p)) && point_in_polygon(**p, b.points)
        })
        .map(|(i, _)| i)
        .collect()
}

fn outward_normal(pts: &[V2], i: usize) -> V2 {
    let n = pts.len();
    let e = pts[(i + 1) % n] - pts[(i + n - 1) % n];
    let v = V2::new(e.y, -e.x);
    let l = v.norm();
    if l > 0.0 { v / l } else { v }
}

/// Finds the contact of bodies `ia < ib`, or `None` when no node of either lies inside the other.
pub fn detect(ia: usize, a: &BodyView, ib: usize, b: &BodyView, mu: f64) -> Option<Contact> {
    if !a.bbox.overlaps(&b.bbox) {
        return None;
    }
    let region = a.bbox.intersection(&b.bbox);
    let in_a = nodes_inside(a, b, &region);
    let in_b = nodes_inside(b, a, &region);
    if in_a.is_empty() && in_b.is_empty() {
        return None;
    }
    // Crossings of the two outlines, from edges that touch the overlap box.
    let mut crossings: Vec<V2> = Vec::new();
    let na = a.points.len();
    let nb = b.points.len();
    let reg = region.inflate(1e-9);
    let edges_b: Vec<usize> =
        (0..nb).filter(|&j| reg.segment_may_touch(b.points[j], b.points[ring_next(j, nb)])).collect();
    for i in 0..na {
        let p0 = a.points[i];
        let p1 = a.points[ring_next(i, na)];
        if !reg.segment_may_touch(p0, p1) {
            continue;
        }
        for &j in &edges_b {
            if let Some(x) = segment_intersection(p0, p1, b.points[j], b.points[ring_next(j, nb)]) {
                crossings.push(x);
            }
        }
    }
    let mut cloud: Vec<V2> = in_a.iter().map(|&i| a.points[i]).chain(in_b.iter().map(|&i| b.points[i])).collect();
    cloud.extend(crossings.iter().copied());
    let hull = convex_hull(&cloud);
    let centre =
        if hull.len() >= 3 { crate::geometry::centroid(&hull) } else { cloud.iter().sum::<V2>() / cloud.len() as f64 };

    let master = if in_a.len() >= in_b.len() { ia } else { ib };
    // Master's outward normal along its intruded nodes, for orientation (and the fallback plane).
    let (m_pts, m_idx) = if master == ia { (a.points, &in_a) } else { (b.points, &in_b) };
    let n_master: V2 = m_idx.iter().map(|&i| outward_normal(m_pts, i)).sum();
    let mut tangent = None;
    if crossings.len() >= 2 {
        let mut best = (0.0, V2::zeros());
        for (k, p) in crossings.iter().enumerate() {
            for q in &crossings[k + 1..] {
                let d = q - p;
                let l = d.norm_squared();
                if l > best.0 {
                    best = (l, d);
                }
            }
        }
        if best.0 > 1e-18 {
            tangent = Some(best.1.normalize());
        }
    }
    let mut normal = match tangent {
        Some(t) => perp(t),
        None if n_master.norm() > 1e-12 => n_master.normalize(),
        None => (b.cg - a.cg).normalize(),
    };
    // Orient from a into b: along the master's outward normal if the master is a, against it otherwise.
    let reference = if n_master.norm() > 1e-12 { if master == ia { n_master } else { -n_master } } else { b.cg - a.cg };
    if normal.dot(&reference) < 0.0 {
        normal = -normal;
    }
    let v_rel = b.point_velocity(centre) - a.point_velocity(centre);
    let (dir, sliding) = pdof(normal, v_rel, mu);

    // Every intruded node of either body is linked (two-pass node-to-face contact): each link
    // keeps its node outside the face it entered, along that face's normal, so the two passes
    // describe the same non-penetration and do not over-close the gap. Tracing only the master's
    // nodes, as the paper does, would leave the other body's nodes inside.
    let mut links = link_nodes(ia, a, ib, b, &in_a, -normal, mu);
    links.extend(link_nodes(ib, b, ia, a, &in_b, normal, mu));
    Some(Contact {
        a: ia,
        b: ib,
        centre,
        normal,
        dir,
        sliding,
        mu,
        v_rel,
        master,
        intruded_a: in_a,
        intruded_b: in_b,
        links,
    })
}

/// Links for the nodes `nodes` of body `x` that lie inside body `y`; `out` points from `y`
/// towards `x` (the impact-plane normal, oriented).
///
/// The paper traces every node along the one PDOF of the contact and notes that this holds "in
/// case of small intrusion areas ... in the first instance". Here each node gets its own PDOF
/// from the same rule applied locally: the face of `y` it entered (found along `out`, or the
/// face it sits behind when it is hooked into a pocket of `y`), that face's normal, the relative velocity of the two bodies at the node and the friction cone.
/// On a flat contact face all links share one PDOF, as in the paper; on curved or rotating
/// contacts a single direction would push nodes across inclined faces, doing work on the sliding
/// that no real contact does (with `mu = 0` it even feeds energy in).
fn link_nodes(ix: usize, x: &BodyView, iy: usize, y: &BodyView, nodes: &[usize], out: V2, mu: f64) -> Vec<Link> {
    let ny = y.points.len();
    let outward = |k: usize| {
        let e = y.points[ring_next(k, ny)] - y.points[k];
        V2::new(e.y, -e.x).normalize()
    };
    nodes
        .iter()
        .map(|&i| {
            let p = x.points[i];
            // The face the node entered: along the impact-plane normal, unless the node is hooked
            // into a pocket of the other outline. Then the face along the normal lies across the
            // other body (metres away, where a step moves centimetres), and the node sits just
            // inside a face that looks back against the normal: that face is the one it entered.
            // Both conditions are needed: next to a corner of the other body a node is close to
            // the side face (perpendicular to the normal) while the face along the normal lies
            // as deep as the crush, and that node is not hooked.
            // The nearest face is sought only when it can matter: a face along the normal within
            // HOOK_SLACK_M cannot count as hooked, and that is most intruded nodes of a step.
            let mut near = None;
            let mut nearest_face = || *near.get_or_insert_with(|| nearest_edge(p, y.points));
            let exit = ray_exit(p, out, y.points).filter(|h| {
                h.t <= HOOK_SLACK_M || {
                    let (nearest, dist) = nearest_face();
                    !(h.t > 2.0 * dist + HOOK_SLACK_M && outward(nearest).dot(&out) < HOOK_FACING)
                }
            });
            // Depth below the face, and the intrusion along the link's PDOF to the face's line:
            // measured on that face alone, so a PDOF tilted by friction cannot run along the
            // outline to some far edge.
            let (edge, n_s, depth) = match exit {
                Some(exit) => {
                    let n = outward(exit.edge);
                    let n = if n.dot(&out) < 0.2 { out } else { n };
                    (exit.edge, n, (out * exit.t).dot(&n))
                }
                // Hooked, or no face along the normal at all (round-off only: from inside a closed
                // outline every ray leaves it): the nearest face.
                None => {
                    let nearest = nearest_face().0;
                    let n = outward(nearest);
                    (nearest, n, (y.points[nearest] - p).dot(&n).max(0.0))
                }
            };
            let a0 = y.points[edge];
            let e = y.points[(edge + 1) % ny] - a0;
            let w = x.point_velocity(p) - y.point_velocity(p);
            let (node_dir, sliding) = pdof(n_s, w, mu);
            let delta = depth / node_dir.dot(&n_s).max(0.2);
            let q = p + node_dir * delta;
            let s = ((q - a0).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
            Link { delta, node_body: ix, node: i, node_dir, edge_body: iy, edge, s, sliding }
        })
        .collect()
}

/// How much farther than the nearest face the face along the impact-plane normal must lie for a
/// node to count as hooked (metres).
const HOOK_SLACK_M: f64 = 0.01;
/// Cosine between the nearest face's outward normal and the impact-plane normal below which
/// that face looks back against the normal (a side face, perpendicular to it, does not).
const HOOK_FACING: f64 = -0.5;

/// Slip speed below which friction between the bodies is scaled down linearly (m/s).
///
/// At the instant of maximum crush the closing velocity vanishes and its direction is noise; without
/// this, round-off would tilt the PDOF to the edge of the friction cone exactly then. It plays the
/// role the low-speed regularisation plays for tyres.
pub const FRICTION_REGULARISATION_MPS: f64 = 0.05;

/// PDOF from the impact-plane normal `n` (from a into b) and the closing velocity `v_rel` of b
/// relative to a: along `-v_rel` inside the friction cone (full impact), on the cone's edge on the
/// side of the slip otherwise (sliding impact); the tangential part is scaled down for slip speeds
/// below [`FRICTION_REGULARISATION_MPS`]. Returns the force direction on b and whether the impact
/// is sliding.
pub fn pdof(n: V2, v_rel: V2, mu: f64) -> (V2, bool) {
    let t = perp(n);
    let w = -v_rel;
    let wn = w.dot(&n);
    let wt = w.dot(&t);
    let slip = wt.abs();
    let full = if wn > 0.0 { slip / wn } else { f64::INFINITY };
    let tan = full.min(mu).min(mu * slip / FRICTION_REGULARISATION_MPS);
    let sliding = slip > mu * wn.max(0.0) && mu > 0.0 && slip > 0.0;
    if tan == 0.0 || !tan.is_finite() {
        return (n, sliding);
    }
    ((n + t * (tan * wt.signum())).normalize(), sliding)
}

/// Signed angle from `a` to `b`.
pub fn angle_between(a: V2, b: V2) -> f64 {
    cross(a, b).atan2(a.dot(&b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn closing_velocity_inside_cone_gives_full_impact() {
        let n = V2::new(1.0, 0.0);
        let (d, sliding) = pdof(n, V2::new(-10.0, 2.0), 0.5);
        assert!(!sliding);
        assert_relative_eq!(d.y / d.x, -0.2, max_relative = 1e-12);
    }

    #[test]
    fn closing_velocity_outside_cone_gives_cone_edge() {
        let n = V2::new(1.0, 0.0);
        let (d, sliding) = pdof(n, V2::new(-1.0, 10.0), 0.5);
        assert!(sliding);
        assert_relative_eq!(angle_between(n, d).abs(), 0.5_f64.atan(), max_relative = 1e-12);
        // The tangential part of the force opposes the slip (b slides towards +y relative to a).
        assert!(d.y < 0.0);
    }

    fn square(c: V2, h: f64) -> Vec<V2> {
        vec![c + V2::new(-h, -h), c + V2::new(h, -h), c + V2::new(h, h), c + V2::new(-h, h)]
    }

    #[test]
    fn overlapping_squares_are_linked_along_the_pdof() {
        let pa = square(V2::new(0.0, 0.0), 1.0);
        // b's left face pushed 0.1 m into a's right face, shifted up so that one corner intrudes.
        let pb = vec![V2::new(0.9, 0.5), V2::new(2.9, 0.5), V2::new(2.9, 2.5), V2::new(0.9, 2.5)];
        let a = BodyView {
            points: &pa,
            bbox: Aabb::from_points(&pa),
            frame: None,
            cg: V2::zeros(),
            vel: V2::new(1.0, 0.0),
            yaw_rate: 0.0,
        };
        let b = BodyView {
            points: &pb,
            bbox: Aabb::from_points(&pb),
            frame: None,
            cg: V2::new(1.9, 1.5),
            vel: V2::zeros(),
            yaw_rate: 0.0,
        };
        let c = detect(0, &a, 1, &b, 0.5).expect("contact");
        // a's corner (1,1) is in b; b's corner (0.9, 0.5) is in a.
        assert_eq!(c.intruded_a.len(), 1);
        assert_eq!(c.intruded_b.len(), 1);
        // The crossings are (1, 0.5) and (0.9, 1): the plane is their chord.
        let chord_normal = V2::new(0.5, 0.1).normalize();
        assert_relative_eq!(c.normal.dot(&chord_normal), 1.0, max_relative = 1e-9);
        // Closing velocity of b relative to a is (-1, 0): 11° from the normal, inside the cone.
        assert!(!c.sliding);
        assert_relative_eq!(c.dir.x, 1.0, max_relative = 1e-12);
        for l in &c.links {
            assert!(l.delta > 0.0 && l.delta < 0.2);
        }
    }

    #[test]
    fn a_node_hooked_into_a_pocket_is_linked_to_the_nearest_face() {
        // A U open upwards; the node is 5 cm inside its right arm, next to the pocket. Along the
        // plane normal (+x) the arm is 1 m wide: that is not how far the node went in.
        let u = [(0.0, 0.0), (3.0, 0.0), (3.0, 2.0), (2.0, 2.0), (2.0, 0.5), (1.0, 0.5), (1.0, 2.0), (0.0, 2.0)];
        let pu: Vec<V2> = u.iter().map(|&(x, y)| V2::new(x, y)).collect();
        let px = vec![V2::new(2.05, 1.0)];
        fn view(pts: &[V2]) -> BodyView<'_> {
            BodyView {
                points: pts,
                bbox: Aabb::from_points(pts),
                frame: None,
                cg: V2::zeros(),
                vel: V2::zeros(),
                yaw_rate: 0.0,
            }
        }
        let (x, y) = (view(&px), view(&pu));
        let links = link_nodes(0, &x, 1, &y, &[0], V2::new(1.0, 0.0), 0.0);
        assert_eq!(links.len(), 1);
        let l = links[0];
        assert_eq!(l.edge, 3, "the arm's inner face, from (2, 2) to (2, 0.5)");
        assert_relative_eq!(l.delta, 0.05, max_relative = 1e-9);
        assert_relative_eq!(l.node_dir.x, -1.0, max_relative = 1e-12);
        // Just inside the arm's outer face the normal's face is the nearest one, and is kept.
        let px = vec![V2::new(2.95, 1.0)];
        let links = link_nodes(0, &view(&px), 1, &y, &[0], V2::new(1.0, 0.0), 0.0);
        assert_eq!(links[0].edge, 1);
        assert_relative_eq!(links[0].delta, 0.05, max_relative = 1e-9);
    }

    #[test]
    fn a_node_next_to_the_other_bodys_corner_is_not_hooked() {
        // B's front face at x = 0 faces A (towards -x); A's corner node went 20 cm into B, 1 mm
        // inside B's side face. The side face is the nearest (perpendicular to the normal), the
        // front face lies 20 cm away: the node is linked to the front face, 20 cm deep, not pushed
        // sideways onto the side.
        let b = [(0.0, -0.801), (4.0, -0.801), (4.0, 0.801), (0.0, 0.801)];
        let pb: Vec<V2> = b.iter().map(|&(x, y)| V2::new(x, y)).collect();
        let px = vec![V2::new(0.2, 0.8)];
        let view = |pts: &[V2]| -> (Vec<V2>, Aabb) { (pts.to_vec(), Aabb::from_points(pts)) };
        let ((xa, xb), (ya, yb)) = (view(&px), view(&pb));
        let x = BodyView { points: &xa, bbox: xb, frame: None, cg: V2::zeros(), vel: V2::zeros(), yaw_rate: 0.0 };
        let y = BodyView { points: &ya, bbox: yb, frame: None, cg: V2::zeros(), vel: V2::zeros(), yaw_rate: 0.0 };
        let links = link_nodes(0, &x, 1, &y, &[0], V2::new(-1.0, 0.0), 0.0);
        assert_eq!(links[0].edge, 3, "B's front face, from (0, 0.801) to (0, -0.801)");
        assert_relative_eq!(links[0].delta, 0.2, max_relative = 1e-9);
        assert_relative_eq!(links[0].node_dir.x, -1.0, max_relative = 1e-12);
    }
}
