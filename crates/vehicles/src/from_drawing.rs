//! A complete `recontour-vehicle/1` from a drawing and the data a drawing does not carry.
//!
//! The drawing gives the shape, hence the length and width; mass, wheelbase, tracks and CG position
//! come from a template vehicle (a library entry or a file) and/or values given one by one. Every
//! value keeps a source: the template's, the one the user gives, or a plain statement that the user
//! entered it without one. Stiffness without a template is the class default; a missing front
//! overhang or yaw inertia is the documented class estimate, said to be one.

use std::collections::BTreeMap;

use recontour_engine::InputError;
use recontour_engine::model::{ModelSettings, VehicleModel};
use recontour_engine::scenario::{StiffnessSet, VEHICLE_FORMAT, VehicleDef};

use crate::classes::{self, VehicleClass};
use crate::dxf_import::Imported;
use crate::library::check_library_vehicle;
use crate::outline::{self, Front};

/// How a source copied from the template starts.
pub const TEMPLATE_SOURCE_PREFIX: &str = "as the template ";

/// Values for the vehicle, each optional; given ones replace the template's.
#[derive(Clone, Debug, Default)]
pub struct VehicleData {
    pub id: Option<String>,
    pub make: Option<String>,
    pub model: Option<String>,
    pub years: Option<String>,
    pub class: Option<String>,
    pub mass_kg: Option<f64>,
    pub yaw_inertia_kgm2: Option<f64>,
    pub wheelbase_m: Option<f64>,
    pub track_front_m: Option<f64>,
    pub track_rear_m: Option<f64>,
    pub front_overhang_m: Option<f64>,
    pub cg_to_front_axle_m: Option<f64>,
    pub stiffness: Option<StiffnessSet>,
    /// Sources of the given values, by key (`mass_kg`, ...).
    pub sources: BTreeMap<String, String>,
}

/// What the drawing was and how it was read, for the `contour` source.
#[derive(Clone, Debug)]
pub struct DrawingInfo {
    pub file: String,
    pub front: Front,
}

/// The vehicle, and what the user should know about it (estimates made, dimensions that disagree).
#[derive(Clone, Debug)]
pub struct Built {
    pub vehicle: VehicleDef,
    pub notes: Vec<String>,
}

/// Builds the vehicle and checks it as the library does (every number sourced, valid, and
/// buildable into an engine model with the default 50 nodes). Nothing is written here.
pub fn build(
    imported: &Imported,
    drawing: &DrawingInfo,
    template: Option<&VehicleDef>,
    data: &VehicleData,
    tool: &str,
) -> Result<Built, Vec<InputError>> {
    let mut errors = Vec::new();
    let mut notes = Vec::new();
    // A template's make, model and years come together or not at all: a drawing given its own
    // make or model is another vehicle, and the template's years (and their source) are not its.
    let own_identity = data.make.is_some() || data.model.is_some();
    // The template's sources stay with the values taken from it, saying where they were taken.
    let mut sources: BTreeMap<String, String> = template
        .map(|t| {
            t.sources
                .iter()
                .filter(|(k, _)| !(own_identity && *k == "years"))
                .map(|(k, src)| {
                    (
                        k.clone(),
                        format!("{TEMPLATE_SOURCE_PREFIX}{} ({} {}, {}): {src}", t.id, t.make, t.model, t.years),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    let given = |key: &str, sources: &mut BTreeMap<String, String>| {
        let s = data
            .sources
            .get(key)
            .cloned()
            .unwrap_or_else(|| format!("entered at import by the user ({tool}); no source given"));
        sources.insert(key.to_string(), s);
    };
    macro_rules! pick {
        ($field:ident) => {{
            match (&data.$field, template.map(|t| t.$field.clone())) {
                (Some(v), _) => {
                    given(stringify!($field), &mut sources);
                    Some(v.clone())
                }
                (None, Some(v)) => Some(v),
                (None, None) => None,
            }
        }};
    }
    let text = |v: Option<String>, key: &str, errors: &mut Vec<InputError>| {
        v.unwrap_or_else(|| {
            errors
                .push(InputError::new(key, format!("missing: give --{} or a template vehicle", key.replace('_', "-"))));
            String::new()
        })
    };
    let id = text(data.id.clone().or_else(|| template.map(|t| t.id.clone())), "id", &mut errors);
    // With its own make or model, the one not given is unknown rather than the template's.
    let mut identity = |given: &Option<String>,
                        of_template: Option<String>,
                        key: &str,
                        errors: &mut Vec<InputError>| match (given, of_template) {
        (Some(v), _) => v.clone(),
        (None, Some(t)) if !own_identity => t,
        (None, Some(t)) => {
            notes.push(format!("{key} not given: 'unknown' (the template's is '{t}')"));
            "unknown".into()
        }
        (None, None) => text(None, key, errors),
    };
    let make = identity(&data.make, template.map(|t| t.make.clone()), "make", &mut errors);
    let model = identity(&data.model, template.map(|t| t.model.clone()), "model", &mut errors);
    let years = match (&data.years, template) {
        (Some(y), _) => {
            given("years", &mut sources);
            y.clone()
        }
        (None, Some(t)) if !own_identity => t.years.clone(),
        (None, Some(t)) => {
            notes.push(format!(
                "years not given: 'unknown' (the template's '{}' are those of the {} {})",
                t.years, t.make, t.model
            ));
            sources.insert("years".into(), format!("not given at import ({tool})"));
            "unknown".into()
        }
        (None, None) => text(None, "years", &mut errors),
    };
    let class_name = text(data.class.clone().or_else(|| template.map(|t| t.class.clone())), "class", &mut errors);
    let class = class_name.parse::<VehicleClass>();
    if let (Err(m), false) = (&class, class_name.is_empty()) {
        errors.push(InputError::new("class", m.clone()));
    }
    let number = |v: Option<f64>, key: &str, errors: &mut Vec<InputError>| {
        v.unwrap_or_else(|| {
            errors
                .push(InputError::new(key, format!("missing: give --{} or a template vehicle", key.replace('_', "-"))));
            f64::NAN
        })
    };
    let mass_kg = number(pick!(mass_kg), "mass_kg", &mut errors);
    let wheelbase_m = number(pick!(wheelbase_m), "wheelbase_m", &mut errors);
    let track_front_m = number(pick!(track_front_m), "track_front_m", &mut errors);
    let track_rear_m = number(pick!(track_rear_m), "track_rear_m", &mut errors);
    let cg_to_front_axle_m = number(pick!(cg_to_front_axle_m), "cg_to_front_axle_m", &mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }
    let class = class.map_err(|m| vec![InputError::new("class", m)])?;

    // The drawing's own extents: its length along the front direction and its width.
    let turned = outline::to_vehicle_frame(&imported.points(), drawing.front, 0.0)
        .map_err(|m| vec![InputError::new("contour", format!("{}: {m}", drawing.file))])?;
    let (lo, hi) = outline::extents(&turned);
    let (length_m, width_m) = (hi.x - lo.x, hi.y - lo.y);
    let front_overhang_m = match pick!(front_overhang_m) {
        Some(v) => v,
        None => {
            let share = classes::front_overhang_share(class);
            let v = round_mm(share * (length_m - wheelbase_m));
            sources.insert(
                "front_overhang_m".into(),
                format!(
                    "estimate: {share} × (length − wheelbase) = {share} × ({length_m:.3} − {wheelbase_m}) m, the class share \
                     of docs/stiffness-defaults.md"
                ),
            );
            notes.push(format!("front overhang estimated as {v:.3} m from the class share {share}"));
            v
        }
    };
    for key in ["length_m", "width_m"] {
        sources
            .insert(key.into(), format!("extents of the outline in {} ({} front)", drawing.file, drawing.front.name()));
    }
    if let Some(t) = template {
        for (what, drawn, stated) in [("length", length_m, t.length_m), ("width", width_m, t.width_m)] {
            if (drawn - stated).abs() > 0.02 * stated {
                notes.push(format!(
                    "the drawing's {what} {drawn:.3} m differs from the template's {stated:.3} m by more than 2 %; \
                     the drawing's is used"
                ));
            }
        }
    }
    let stiffness = match pick!(stiffness) {
        Some(s) => s,
        None => {
            sources.insert("stiffness".into(), classes::stiffness_source(class));
            classes::stiffness(class)
        }
    };
    let yaw_inertia_kgm2 = match (data.yaw_inertia_kgm2, template.and_then(|t| t.yaw_inertia_kgm2)) {
        (Some(j), _) => {
            given("yaw_inertia_kgm2", &mut sources);
            j
        }
        // A template's inertia belongs to its mass and axle positions; keep it only if they are unchanged.
        (None, Some(j))
            if template.is_some_and(|t| {
                t.mass_kg == mass_kg && t.cg_to_front_axle_m == cg_to_front_axle_m && t.wheelbase_m == wheelbase_m
            }) =>
        {
            j
        }
        _ => {
            let di = classes::dynamic_index(class);
            let (a, b) = (cg_to_front_axle_m, wheelbase_m - cg_to_front_axle_m);
            let j = (di * mass_kg * a * b / 10.0).round() * 10.0;
            sources.insert(
                "yaw_inertia_kgm2".into(),
                format!(
                    "estimate (not measured): J = DI·m·a·b = {di} × {mass_kg} kg × {a:.3} m × {b:.3} m (docs/stiffness-defaults.md)"
                ),
            );
            notes.push(format!("yaw inertia estimated as {j:.0} kg m² (DI = {di})"));
            j
        }
    };
    let mut v = VehicleDef {
        format: Some(VEHICLE_FORMAT.into()),
        id,
        make,
        model,
        years,
        class: class.name().into(),
        mass_kg,
        yaw_inertia_kgm2: Some(yaw_inertia_kgm2),
        length_m: round_mm(length_m),
        width_m: round_mm(width_m),
        wheelbase_m,
        track_front_m,
        track_rear_m,
        front_overhang_m,
        cg_to_front_axle_m,
        contour_m: None,
        contour_dxf: None,
        stiffness,
        sources: BTreeMap::new(),
    };
    let placed = outline::to_vehicle_frame(&imported.points(), drawing.front, outline::front_end_x_m(&v))
        .map_err(|m| vec![InputError::new("contour", format!("{}: {m}", drawing.file))])?;
    v.contour_m = Some(placed.iter().map(|p| [round_um(p.x), round_um(p.y)]).collect());
    sources.insert(
        "contour".into(),
        format!(
            "{}: outer outline on layer {}, unit {} ({}), front {}, DXF {}; imported by {tool}",
            drawing.file,
            imported.layer,
            imported.units.name(),
            match imported.units_from {
                crate::dxf_import::UnitsFrom::Option => "given",
                crate::dxf_import::UnitsFrom::Insunits => "from $INSUNITS",
                crate::dxf_import::UnitsFrom::Assumed => "assumed: the drawing has no $INSUNITS",
            },
            drawing.front.name(),
            imported.version
        ),
    );
    v.sources = sources;
    if template.is_some_and(|t| t.id == v.id) {
        notes.push(format!("the vehicle keeps the template's id '{}'; give it its own id to tell the two apart", v.id));
    }
    notes
        .extend(outline::dimension_warnings(&placed, &v, 0.02).into_iter().filter(|w| w.contains("centre of gravity")));
    let mut problems = check_library_vehicle(&v);
    if problems.is_empty() {
        let settings = ModelSettings {
            nodes: recontour_engine::defaults::NODES_PER_VEHICLE,
            corner_angle_deg: recontour_engine::defaults::CORNER_ANGLE_DEG,
            rod_slack_m: recontour_engine::defaults::ROD_TOLERANCE_M,
        };
        if let Err(e) = VehicleModel::build(&v, &settings, "") {
            problems.push(e);
        }
    }
    if problems.is_empty() { Ok(Built { vehicle: v, notes }) } else { Err(problems) }
}

fn round_mm(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// Outline coordinates are kept to a micrometre: far below the 1 mm a drawing is trusted to.
fn round_um(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}
