//! The discretised vehicle: reference body, contour nodes, the springs that tie them to the body and
//! the rods between neighbours — built from a `recontour-vehicle/1` definition.
//!
//! Each node carries two springs, one for each half of the two edges that meet at it. A spring acts
//! along its own edge's normal (crush) and tangent (shear), with the stiffness of the node's zone
//! times the half-edge length. On a straight face this is the paper's node spring with width
//! `w_i = (d_{i-1} + d_i) / 2`; at a corner it makes a push along the front load the front's
//! half-edge in crush and the side's half-edge in shear, instead of loading an ill-defined bisector.

use crate::contour::{self, Dimensions, Face, WheelLayout, Zone};
use crate::defaults;
use crate::error::InputError;
use crate::geometry::{Aabb, V2, perp};
use crate::law::{LoadCurve, Unloading, ZoneLaw};
use crate::scenario::{VehicleDef, ZoneStiffness};

/// One half-edge spring of a node.
#[derive(Clone, Copy, Debug)]
pub struct Spring {
    pub node: usize,
    /// Outward normal of its edge, vehicle frame (crush is displacement against it).
    pub normal: V2,
    pub tangent: V2,
    /// Contour width it represents, metres.
    pub width: f64,
    /// Index into [`VehicleModel::laws`].
    pub law: usize,
}

/// What the solver needs of one vehicle.
#[derive(Clone, Debug)]
pub struct VehicleModel {
    pub id: String,
    pub mass_kg: f64,
    pub inertia_kgm2: f64,
    /// Whether the inertia was estimated (no `yaw_inertia_kgm2` given).
    pub inertia_estimated: bool,
    /// Undeformed node positions (anchors on the reference body), vehicle frame.
    pub anchors: Vec<V2>,
    pub zones: Vec<Zone>,
    /// Outward unit normal of the undeformed contour at each node.
    pub node_normals: Vec<V2>,
    /// Springs `2i` (edge i-1 → i) and `2i+1` (edge i → i+1) belong to node `i`.
    pub springs: Vec<Spring>,
    /// Rest length of rod `i` (node i → i+1).
    pub rest_len: Vec<f64>,
    /// Length beyond which rod `i` resists stretching: rest length plus the slack ε. As in the
    /// paper's eq. (4), `|P_{i+1} - P_i| < d_i + ε`: within ε a rod is free, so a dent drags its
    /// neighbours but a pull of a few micrometres does not run round the whole contour.
    pub rod_limit: Vec<f64>,
    /// Normal laws per face, and the matching tangential laws (same index).
    pub laws: Vec<ZoneLaw>,
    pub tangential_laws: Vec<ZoneLaw>,
    pub rod_stiffness: f64,
    /// Stiffness of the stiffest node's springs, N/m (reference slopes times widths): the scale
    /// of the rods' and the force solve's penalties.
    pub k_node_max: f64,
    pub wheels: WheelLayout,
    pub length_m: f64,
    pub width_m: f64,
    /// Largest distance of the undeformed contour from the CG.
    pub radius_m: f64,
}

/// Settings that shape the model.
#[derive(Clone, Copy, Debug)]
pub struct ModelSettings {
    pub nodes: usize,
    pub corner_angle_deg: f64,
    /// The paper's ε: a rod is slack until it is this much longer than at rest.
    pub rod_slack_m: f64,
}

fn zone_law(z: &ZoneStiffness) -> ZoneLaw {
    let load = match &z.load_curve {
        Some(pts) => LoadCurve::Points(pts.iter().map(|p| (p.crush_m, p.force_n_per_m)).collect()),
        None => LoadCurve::Campbell { a_n_per_m: z.a_n_per_m.unwrap_or(0.0), b_n_per_m2: z.b_n_per_m2.unwrap_or(0.0) },
    };
    let unloading = match z.unloading_n_per_m2 {
        Some(k) => Unloading::Stiffness(k),
        None => Unloading::Restitution(z.restitution.unwrap_or(defaults::RESTITUTION)),
    };
    ZoneLaw::new(load, unloading, z.tangential_ratio.unwrap_or(defaults::TANGENTIAL_RATIO))
}

/// Yaw inertia from the dynamic-index estimate (see [`defaults::DYNAMIC_INDEX`]).
pub fn estimated_inertia(mass_kg: f64, cg_to_front_axle_m: f64, wheelbase_m: f64) -> f64 {
    let a = cg_to_front_axle_m.max(0.05 * wheelbase_m);
    let b = (wheelbase_m - cg_to_front_axle_m).max(0.05 * wheelbase_m);
    defaults::DYNAMIC_INDEX * mass_kg * a * b
}

/// Where a vehicle's wheels are: axles from the CG position and wheelbase, half tracks, and wheel
/// arches 0.36 m long each way (at most a fifth of the wheelbase).
pub fn wheel_layout(def: &VehicleDef) -> WheelLayout {
    WheelLayout {
        front_axle_x: def.cg_to_front_axle_m,
        rear_axle_x: def.cg_to_front_axle_m - def.wheelbase_m,
        front_half_track: 0.5 * def.track_front_m,
        rear_half_track: 0.5 * def.track_rear_m,
        arch_half_length: 0.36_f64.min(0.2 * def.wheelbase_m),
    }
}

impl VehicleModel {
    /// Builds the model; `path` locates the definition in its document for error messages.
    pub fn build(def: &VehicleDef, settings: &ModelSettings, path: &str) -> Result<VehicleModel, InputError> {
        let dims = Dimensions {
            length_m: def.length_m,
            width_m: def.width_m,
            wheelbase_m: def.wheelbase_m,
            front_overhang_m: def.front_overhang_m,
            cg_to_front_axle_m: def.cg_to_front_axle_m,
        };
        let raw: Vec<V2> = match &def.contour_m {
            Some(p) => p.iter().map(|q| V2::new(q[0], q[1])).collect(),
            None => contour::generated_outline(&dims),
        };
        let outline = contour::clean(&raw).map_err(|e| InputError::new(format!("{path}.contour_m"), e))?;
        let anchors = contour::resample(&outline, settings.nodes, settings.corner_angle_deg)
            .map_err(|e| InputError::new(format!("{path}.contour_m"), e))?;
        let n = anchors.len();
        let wheels = wheel_layout(def);
        let zones = contour::assign_zones(&anchors, &wheels);
        let node_normals = contour::node_normals(&anchors);

        let s = &def.stiffness;
        let faces = [
            zone_law(&s.front),
            zone_law(&s.rear),
            zone_law(&s.side),
            zone_law(s.corner.as_ref().unwrap_or(&s.front)),
            zone_law(s.corner.as_ref().unwrap_or(&s.rear)),
            zone_law(s.wheel.as_ref().unwrap_or(&s.side)),
        ];
        let law_of = |z: Zone| match z.face() {
            Face::Front => 0,
            Face::Rear => 1,
            Face::Side => 2,
            Face::Corner { front: true } => 3,
            Face::Corner { front: false } => 4,
            Face::Wheel => 5,
        };
        let mut springs = Vec::with_capacity(2 * n);
        let mut rest_len = Vec::with_capacity(n);
        for i in 0..n {
            rest_len.push((anchors[(i + 1) % n] - anchors[i]).norm());
        }
        for i in 0..n {
            let prev = (i + n - 1) % n;
            for (a, b, len) in
                [(anchors[prev], anchors[i], rest_len[prev]), (anchors[i], anchors[(i + 1) % n], rest_len[i])]
            {
                let t = (b - a) / len;
                springs.push(Spring { node: i, normal: -perp(t), tangent: t, width: 0.5 * len, law: law_of(zones[i]) });
            }
        }
        let k_node_max = (0..n)
            .map(|i| {
                springs[2 * i].width * faces[springs[2 * i].law].k_ref()
                    + springs[2 * i + 1].width * faces[springs[2 * i + 1].law].k_ref()
            })
            .fold(0.0, f64::max);
        let radius_m = anchors.iter().map(|p| p.norm()).fold(0.0, f64::max);
        let (inertia, estimated) = match def.yaw_inertia_kgm2 {
            Some(j) => (j, false),
            None => (estimated_inertia(def.mass_kg, def.cg_to_front_axle_m, def.wheelbase_m), true),
        };
        Ok(VehicleModel {
            id: def.id.clone(),
            mass_kg: def.mass_kg,
            inertia_kgm2: inertia,
            inertia_estimated: estimated,
            anchors,
            zones,
            node_normals,
            springs,
            rod_limit: rest_len.iter().map(|d| d + settings.rod_slack_m).collect(),
            rest_len,
            tangential_laws: faces.iter().map(ZoneLaw::tangential).collect(),
            laws: faces.to_vec(),
            rod_stiffness: defaults::ROD_STIFFNESS_RATIO * k_node_max,
            k_node_max,
            wheels,
            length_m: def.length_m,
            width_m: def.width_m,
            radius_m,
        })
    }

    pub fn node_count(&self) -> usize {
        self.anchors.len()
    }
}

/// A fixed, rigid obstacle: a polygon in the global frame.
#[derive(Clone, Debug)]
pub struct ObstacleModel {
    pub points: Vec<V2>,
    pub bbox: Aabb,
    pub friction: f64,
    /// The shortest way through it (a wall's thickness, a pole's diameter): contact is found
    /// by nodes inside it at the end of a step, so a node that moves more than half of this in
    /// one step can cross it unseen.
    pub depth_m: f64,
}

impl ObstacleModel {
    fn new(points: Vec<V2>, friction: f64, depth_m: f64) -> ObstacleModel {
        let bbox = Aabb::from_points(&points);
        ObstacleModel { points, bbox, friction, depth_m }
    }

    /// A wall along `from → to` whose solid lies to the right of that direction.
    pub fn wall(from: V2, to: V2, thickness: f64, friction: f64) -> ObstacleModel {
        let d = (to - from).normalize();
        let right = V2::new(d.y, -d.x);
        // from → from+right·t → to+right·t → to runs counter-clockwise around the solid.
        ObstacleModel::new(vec![from, from + right * thickness, to + right * thickness, to], friction, thickness)
    }

    pub fn pole(centre: V2, diameter: f64, friction: f64) -> ObstacleModel {
        let n = defaults::POLE_NODES;
        let r = 0.5 * diameter;
        let pts = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * (k as f64 + 0.5) / n as f64;
                centre + V2::new(a.cos(), a.sin()) * r
            })
            .collect();
        ObstacleModel::new(pts, friction, diameter)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::signed_area;

    #[test]
    fn wall_is_counter_clockwise_with_solid_on_the_right() {
        let w = ObstacleModel::wall(V2::new(5.0, -3.0), V2::new(5.0, 3.0), 1.0, 0.5);
        assert!(signed_area(&w.points) > 0.0);
        assert!(crate::geometry::point_in_polygon(V2::new(5.5, 0.0), &w.points));
        assert!(!crate::geometry::point_in_polygon(V2::new(4.5, 0.0), &w.points));
    }

    #[test]
    fn inertia_estimate_is_m_a_b() {
        let j = estimated_inertia(930.0, 0.98, 2.44);
        assert!((j - 930.0 * 0.98 * 1.46).abs() < 1e-9);
    }
}
