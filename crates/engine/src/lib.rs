//! # recontour-engine
//!
//! The reduced-order impact model (RODM) of vehicle collisions described in
//! `docs/rodm-method.md`: each vehicle is a rigid reference body carrying mass, yaw inertia and
//! wheels, and a contour of nodes tied to it by springs and to each other by tension-only rods. A
//! run yields the kinematics (delta-V, post-impact speeds, PDOF) and the deformed shapes.
//!
//! The engine is pure: no files, no database, no threads, no printing. A caller follows a run and
//! may cancel it through an [`Observer`].
//!
//! | module | step of the method |
//! |---|---|
//! | [`contour`] | outline clean-up, resampling with corners, zones, outlines from dimensions |
//! | [`model`] | reference body, nodes, half-edge springs, rods, obstacles |
//! | [`law`] | load–crush laws, unloading, permanent set |
//! | [`equilibrium`] | contour equilibrium under node forces (convex energy, O(n) Newton) |
//! | [`cyclic`] | the cyclic block-tridiagonal solver behind it |
//! | [`contact`] | intrusion, impact centre, closing velocity, plane, PDOF, node pairs |
//! | [`forces`] | the pair forces that close every intrusion (augmented Lagrangian, Newton with an exact line search) |
//! | [`kinematics`] | rigid-body field, control points, circles of constant acceleration |
//! | [`tyres`] | friction circle, cornering stiffness, braking, locked wheels |
//! | [`sim`] | the time loop, run-out to rest, balances and the reported quantities |
//! | [`stepcheck`] | the same run at half the time step, and how far its results move |
//! | [`impulse`] | the impulse–momentum model (Kudlich–Slibar), forward and backward |
//! | [`crush`] | CRASH3 crush energy and the delta-V it implies |
//! | [`scenario`], [`result`] | the JSON contracts of `docs/formats.md` |

pub mod contact;
pub mod contour;
pub mod crush;
pub mod cyclic;
pub mod defaults;
pub mod equilibrium;
pub mod error;
pub mod forces;
pub mod geometry;
pub mod impulse;
pub mod json;
pub mod kinematics;
pub mod law;
pub mod model;
pub mod result;
pub mod scenario;
pub mod sim;
pub mod stepcheck;
pub mod tyres;

pub use error::{InputError, SimError};
pub use result::SimResult;
pub use scenario::Scenario;
pub use sim::{NoObserver, Observer, Progress, RunOptions, simulate};

/// This engine's version, as echoed in every result.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
