//! Every default the engine applies, in one place. Each one that applied to a run is echoed in the
//! result's `settings`, so a result always says how it was computed.

/// Integration time step (the paper's 5 ms).
pub const TIME_STEP_MS: f64 = 5.0;
/// Longest simulated time.
pub const MAX_TIME_S: f64 = 15.0;
/// Contour nodes per vehicle (the paper's 50).
pub const NODES_PER_VEHICLE: usize = 50;
/// Friction between vehicle parts (the paper: 0.45–0.55 is usual practice).
pub const VEHICLE_FRICTION: f64 = 0.5;
/// Standard gravity.
pub const GRAVITY_MPS2: f64 = 9.81;
/// Outline vertices turning by at least this much are kept as nodes.
pub const CORNER_ANGLE_DEG: f64 = 30.0;
/// Allowed stretch of a rod beyond its rest length.
pub const ROD_TOLERANCE_M: f64 = 5e-4;
/// Tolerance on closing each intrusion in the force solve.
pub const CLOSURE_TOLERANCE_M: f64 = 1e-6;
/// Restitution of a zone that does not give one.
pub const RESTITUTION: f64 = 0.1;
/// Tangential stiffness / normal reference stiffness of a zone that does not give it.
pub const TANGENTIAL_RATIO: f64 = 0.5;
/// Dynamic index `k² / (a·b)` for the yaw inertia estimate `J = DI · m · a · b` when a vehicle
/// gives none (Milliken & Milliken, *Race Car Vehicle Dynamics*, 1995, §5: passenger cars lie
/// close to 1).
pub const DYNAMIC_INDEX: f64 = 1.0;
/// Rod penalty stiffness relative to the stiffest loading spring of the vehicle.
pub const ROD_STIFFNESS_RATIO: f64 = 1e4;
/// Nodes of a pole's polygon.
pub const POLE_NODES: usize = 32;
/// Thickness of a wall's solid behind its face.
pub const WALL_THICKNESS_M: f64 = 1.0;
/// Step check (`solver.step_check`): the largest change at half the time step that still counts
/// as converged. 1 km/h of delta-V is the convergence bar of the engine's own tests; 0.5 m and 5°
/// of rest position and heading are about what the marks of a scene locate a vehicle's rest to.
pub const STEP_CHECK_DELTA_V_KMH: f64 = 1.0;
pub const STEP_CHECK_REST_M: f64 = 0.5;
pub const STEP_CHECK_HEADING_DEG: f64 = 5.0;
/// A contact episode longer than this in a run with tyres and without the step check gets a
/// warning: the example's vehicles, which touch again and come to rest together, stay in
/// contact about 0.6 s and their rest positions agree within 0.1 m from 5 ms to 1 ms; in a case
/// that slides along for 3 s they move by metres.
pub const LONG_CONTACT_S: f64 = 1.0;
