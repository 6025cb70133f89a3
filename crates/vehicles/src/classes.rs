//! Vehicle classes and their defaults: crush stiffness per face (the table of
//! `docs/stiffness-defaults.md`, where every number's derivation is given), the yaw dynamic
//! index, and the share of the overhangs that lies in front of the front axle.
//!
//! The stiffness numbers are data, not code: they are written out here exactly as in the
//! documented table, and the library check ([`crate::library::check_library_vehicle`]) makes
//! sure every vehicle that cites the class default carries these very values.

use recontour_engine::scenario::{StiffnessSet, ZoneStiffness};

/// The classes of the library (the list: small car to light truck).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub enum VehicleClass {
    SmallCar,
    Compact,
    MidSize,
    LargeCar,
    Suv,
    Pickup,
    Van,
    LightTruck,
}

impl VehicleClass {
    pub const ALL: [VehicleClass; 8] = [
        VehicleClass::SmallCar,
        VehicleClass::Compact,
        VehicleClass::MidSize,
        VehicleClass::LargeCar,
        VehicleClass::Suv,
        VehicleClass::Pickup,
        VehicleClass::Van,
        VehicleClass::LightTruck,
    ];

    /// The name used in vehicle files' `class`.
    pub fn name(self) -> &'static str {
        match self {
            VehicleClass::SmallCar => "small car",
            VehicleClass::Compact => "compact",
            VehicleClass::MidSize => "mid-size",
            VehicleClass::LargeCar => "large car",
            VehicleClass::Suv => "SUV",
            VehicleClass::Pickup => "pickup",
            VehicleClass::Van => "van",
            VehicleClass::LightTruck => "light truck",
        }
    }
}

impl std::str::FromStr for VehicleClass {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        VehicleClass::ALL.into_iter().find(|c| c.name().eq_ignore_ascii_case(s.trim())).ok_or_else(|| {
            let names: Vec<&str> = VehicleClass::ALL.iter().map(|c| c.name()).collect();
            format!("unknown vehicle class '{s}': expected one of {}", names.join(", "))
        })
    }
}

/// How a vehicle file's `sources.stiffness` starts when it uses the class table.
pub const CLASS_DEFAULT_SOURCE_PREFIX: &str = "class default";

/// The class whose table a stiffness source says it is (`class default 'compact' (…)`),
/// directly or through the template a drawing was imported on (`as the template ID (…): class
/// default …`, `from_drawing`); `None` for any other source. The class named is the one to check
/// the values against: a drawing of a 'small car' on a compact template keeps the compact's.
pub fn class_default_in_source(s: &str) -> Option<VehicleClass> {
    let rest = match s.strip_prefix(CLASS_DEFAULT_SOURCE_PREFIX) {
        Some(rest) => rest,
        None => {
            let quoted = s.strip_prefix(crate::from_drawing::TEMPLATE_SOURCE_PREFIX)?;
            quoted.split_once(&format!("): {CLASS_DEFAULT_SOURCE_PREFIX}"))?.1
        }
    };
    rest.trim_start().strip_prefix('\'')?.split('\'').next()?.parse().ok()
}

/// Campbell A (N/m) and B (N/m²) of the front, from the medians of the class's NHTSA full-width
/// rigid-barrier tests at 46–57 km/h with a no-damage speed of 8 km/h (docs/stiffness-defaults.md).
fn front_ab(c: VehicleClass) -> (f64, f64) {
    match c {
        VehicleClass::SmallCar => (64_000.0, 751_000.0),
        VehicleClass::Compact => (66_000.0, 832_000.0),
        VehicleClass::MidSize => (75_000.0, 992_000.0),
        VehicleClass::LargeCar => (66_000.0, 805_000.0),
        VehicleClass::Suv => (90_000.0, 1_166_000.0),
        VehicleClass::Pickup => (82_000.0, 1_037_000.0),
        VehicleClass::Van => (91_000.0, 1_120_000.0),
        VehicleClass::LightTruck => (106_000.0, 1_143_000.0),
    }
}

/// CRASH3 size category 4, side (143 lb/in, 50 lb/in²), for every class: side stiffness has not
/// been found to follow size or weight (docs/stiffness-defaults.md).
const SIDE_AB: (f64, f64) = (25_000.0, 345_000.0);

/// Restitution of every face (SAE 2010-01-0069: about 0.15 once crush exceeds 0.2 m).
pub const RESTITUTION: f64 = 0.15;

fn zone((a, b): (f64, f64)) -> ZoneStiffness {
    ZoneStiffness { a_n_per_m: Some(a), b_n_per_m2: Some(b), restitution: Some(RESTITUTION), ..Default::default() }
}

/// The class table's stiffness: front as measured, rear equal to the front (no class rear data
/// could be sourced; the CRASH3 practice), side from CRASH3 category 4. Wheels and corners are
/// left to the engine's defaults (side and front/rear).
pub fn stiffness(c: VehicleClass) -> StiffnessSet {
    StiffnessSet { front: zone(front_ab(c)), rear: zone(front_ab(c)), side: zone(SIDE_AB), wheel: None, corner: None }
}

/// The `sources.stiffness` text of a vehicle that uses the class table.
pub fn stiffness_source(c: VehicleClass) -> String {
    format!(
        "{CLASS_DEFAULT_SOURCE_PREFIX} '{}' (docs/stiffness-defaults.md: front from NHTSA full-width barrier tests, \
         rear = front, side CRASH3 category 4, restitution 0.15)",
        c.name()
    )
}

/// Yaw dynamic index `k²/(a·b)` for the inertia estimate `J = DI·m·a·b`: 1.0 for cars, SUVs and
/// pickups, 1.1 for vans (NHTSA-derived sets: Ford Escort 0.94, BMW 320i 1.00, VW Vanagon 1.10).
pub fn dynamic_index(c: VehicleClass) -> f64 {
    match c {
        VehicleClass::Van | VehicleClass::LightTruck => 1.1,
        _ => 1.0,
    }
}

/// Share of the total overhang (length − wheelbase) ahead of the front axle, for vehicles whose
/// overhang is not published: 0.52 for cars and SUVs (TUM vehicle-concept parameters after
/// Mößner; the 2014 Corolla's published 958/981 mm gives 0.494), 0.45 for vans and 0.40 for
/// pickups and light trucks, whose load space sits behind the rear axle (estimate).
pub fn front_overhang_share(c: VehicleClass) -> f64 {
    match c {
        VehicleClass::Van => 0.45,
        VehicleClass::Pickup | VehicleClass::LightTruck => 0.40,
        _ => 0.52,
    }
}
