//! Library browsing, vehicle drawings and DXF import, shared by the desktop app and the CLI.

use std::collections::BTreeMap;

use recontour_engine::defaults;
use recontour_engine::model::{ModelSettings, VehicleModel, wheel_layout};
use recontour_engine::scenario::{StiffnessSet, VehicleDef};
use recontour_store::Store;
use recontour_vehicles::dxf_import::{self, ImportOptions, Imported, LengthUnit};
use recontour_vehicles::from_drawing::{self, DrawingInfo, VehicleData};
use recontour_vehicles::library::check_library_vehicle;
use recontour_vehicles::outline::Front;
use recontour_vehicles::{Library, Origin};
use serde::{Deserialize, Serialize};

use crate::{AppError, Result};

/// One line of the library list.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct LibraryItem {
    pub id: String,
    pub make: String,
    pub model: String,
    pub years: String,
    pub class: String,
    pub mass_kg: f64,
    pub length_m: f64,
    pub width_m: f64,
    /// `shipped` (from `vehicle_library/`) or `user` (imported or edited by the user).
    pub origin: String,
}

/// A vehicle as the app draws it: the outline it was given, the nodes and zones the engine makes
/// of it, and the wheels. Vehicle frame: x forward from the CG, y to the left, metres.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct VehicleDrawing {
    pub outline_m: Vec<[f64; 2]>,
    pub nodes_m: Vec<[f64; 2]>,
    /// Zone of each node (`front`, `front_left_corner`, ...).
    pub zones: Vec<String>,
    /// Wheel centres, in the order front left, front right, rear left, rear right.
    pub wheels_m: Vec<[f64; 2]>,
}

/// A library vehicle with its drawing.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct LibraryVehicleView {
    pub item: LibraryItem,
    pub vehicle: VehicleDef,
    pub drawing: VehicleDrawing,
}

fn item(v: &VehicleDef, origin: &Origin) -> LibraryItem {
    LibraryItem {
        id: v.id.clone(),
        make: v.make.clone(),
        model: v.model.clone(),
        years: v.years.clone(),
        class: v.class.clone(),
        mass_kg: v.mass_kg,
        length_m: v.length_m,
        width_m: v.width_m,
        origin: match origin {
            Origin::Shipped { .. } => "shipped".into(),
            Origin::User { .. } => "user".into(),
        },
    }
}

/// The library's vehicles matching `query` (every word in the id, make, model, years or class).
pub async fn library_items(store: &Store, query: &str) -> Result<Vec<LibraryItem>> {
    let lib = store.library().await?;
    Ok(lib.search(query).map(|e| item(&e.vehicle, &e.origin)).collect())
}

/// One library vehicle with its drawing.
pub async fn library_vehicle(store: &Store, id: &str) -> Result<LibraryVehicleView> {
    let lib = store.library().await?;
    let e = lib.get(id).ok_or_else(|| not_in_library(&lib, id))?;
    Ok(LibraryVehicleView {
        item: item(&e.vehicle, &e.origin),
        vehicle: e.vehicle.clone(),
        drawing: drawing(&e.vehicle)?,
    })
}

pub(crate) fn not_in_library(lib: &Library, id: &str) -> AppError {
    let near = lib.near(id);
    AppError::Input(vec![format!(
        "no vehicle '{id}' in the library{}",
        if near.is_empty() { String::new() } else { format!("; did you mean {}?", near.join(", ")) }
    )])
}

/// Draws a vehicle as the engine models it, with the default node count.
pub fn drawing(v: &VehicleDef) -> Result<VehicleDrawing> {
    let settings = ModelSettings {
        nodes: defaults::NODES_PER_VEHICLE,
        corner_angle_deg: defaults::CORNER_ANGLE_DEG,
        rod_slack_m: defaults::ROD_TOLERANCE_M,
    };
    let model = VehicleModel::build(v, &settings, "vehicle").map_err(|e| AppError::Input(vec![e.to_string()]))?;
    let outline = recontour_vehicles::outline::outline_of(v).map_err(|e| AppError::Input(vec![e]))?;
    let w = wheel_layout(v);
    let zone = |z: &recontour_engine::contour::Zone| {
        serde_json::to_value(z).ok().and_then(|j| j.as_str().map(str::to_string)).unwrap_or_default()
    };
    Ok(VehicleDrawing {
        outline_m: outline.iter().map(|p| [p.x, p.y]).collect(),
        nodes_m: model.anchors.iter().map(|p| [p.x, p.y]).collect(),
        zones: model.zones.iter().map(zone).collect(),
        wheels_m: vec![
            [w.front_axle_x, w.front_half_track],
            [w.front_axle_x, -w.front_half_track],
            [w.rear_axle_x, w.rear_half_track],
            [w.rear_axle_x, -w.rear_half_track],
        ],
    })
}

/// Saves a vehicle the user cloned and edited (or imported) into the user part of the library,
/// after the library's own checks: every value valid and sourced, and buildable into a model.
pub async fn save_user_vehicle(store: &Store, v: VehicleDef) -> Result<LibraryVehicleView> {
    let errors = check_library_vehicle(&v);
    if !errors.is_empty() {
        return Err(AppError::Input(errors.iter().map(|e| e.to_string()).collect()));
    }
    let lib = store.library().await?;
    if let Some(e) = lib.get(&v.id)
        && matches!(e.origin, Origin::Shipped { .. })
    {
        return Err(AppError::Input(vec![format!(
            "vehicle '{}' is a shipped library vehicle; give the edited copy an id of its own",
            v.id
        )]));
    }
    store.save_user_vehicle(&v).await?;
    library_vehicle(store, &v.id).await
}

/// How to read a DXF drawing and what to take from elsewhere (everything a drawing cannot say).
#[derive(Clone, Debug, Default, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct DxfRequest {
    /// Layers to read; empty reads all.
    #[serde(default)]
    pub layers: Vec<String>,
    /// `mm`, `cm`, `m`, `in` or `ft`; none takes the drawing's `$INSUNITS`.
    #[serde(default)]
    pub units: Option<String>,
    /// Which way the vehicle's front points in the drawing: `+x`, `-x`, `+y`, `-y`.
    #[serde(default)]
    pub front: Option<String>,
    /// Join ends closer than this, mm (default 0.5).
    #[serde(default)]
    pub join_tolerance_mm: Option<f64>,
    /// A library vehicle to take mass, wheelbase, tracks, CG and stiffness from.
    #[serde(default)]
    pub template: Option<String>,
    #[serde(default)]
    pub id: Option<String>,
    #[serde(default)]
    pub make: Option<String>,
    #[serde(default)]
    pub model: Option<String>,
    #[serde(default)]
    pub years: Option<String>,
    #[serde(default)]
    pub class: Option<String>,
    #[serde(default)]
    pub mass_kg: Option<f64>,
    #[serde(default)]
    pub yaw_inertia_kgm2: Option<f64>,
    #[serde(default)]
    pub wheelbase_m: Option<f64>,
    #[serde(default)]
    pub track_front_m: Option<f64>,
    #[serde(default)]
    pub track_rear_m: Option<f64>,
    #[serde(default)]
    pub front_overhang_m: Option<f64>,
    #[serde(default)]
    pub cg_to_front_axle_m: Option<f64>,
    #[serde(default)]
    pub stiffness: Option<StiffnessSet>,
    /// Sources of the given values, by key (`mass_kg`, ...).
    #[serde(default)]
    pub sources: BTreeMap<String, String>,
}

/// A vehicle built from a drawing, with what the importer found and what it had to assume.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct DxfVehicle {
    pub vehicle: VehicleDef,
    pub drawing: VehicleDrawing,
    pub report: Imported,
    /// The importer's messages: what was skipped, warnings, estimates made.
    pub messages: Vec<String>,
}

/// Reads a drawing and builds a vehicle from it, taking what the drawing cannot say from
/// `template` and the request; nothing is written. `file` names it in messages. (`req.template`
/// is not read here: the caller resolves it, from the library or, in the CLI, from a file.)
pub fn build_dxf_vehicle(
    template: Option<&VehicleDef>,
    bytes: &[u8],
    file: &str,
    req: &DxfRequest,
    tool: &str,
) -> Result<DxfVehicle> {
    let input = |m: String| AppError::Input(vec![m]);
    let units = req
        .units
        .as_deref()
        .filter(|u| !u.trim().is_empty())
        .map(|u| u.parse::<LengthUnit>().map_err(|e| input(format!("{file}: {e}"))))
        .transpose()?;
    let front = match req.front.as_deref().filter(|f| !f.trim().is_empty()) {
        Some(f) => f.parse::<Front>().map_err(|e| input(format!("{file}: {e}")))?,
        None => Front::PosX,
    };
    let join_mm = req.join_tolerance_mm.unwrap_or(0.5);
    if !(join_mm > 0.0 && join_mm <= 100.0) {
        return Err(input(format!("{file}: join tolerance {join_mm} mm: expected more than 0 and at most 100 mm")));
    }
    let opts = ImportOptions {
        layers: req.layers.iter().filter(|l| !l.trim().is_empty()).cloned().collect(),
        units,
        join_tolerance_m: join_mm / 1000.0,
        ..ImportOptions::default()
    };
    let report = dxf_import::import(bytes, file, &opts).map_err(|e| input(e.to_string()))?;
    let data = VehicleData {
        id: req.id.clone(),
        make: req.make.clone(),
        model: req.model.clone(),
        years: req.years.clone(),
        class: req.class.clone(),
        mass_kg: req.mass_kg,
        yaw_inertia_kgm2: req.yaw_inertia_kgm2,
        wheelbase_m: req.wheelbase_m,
        track_front_m: req.track_front_m,
        track_rear_m: req.track_rear_m,
        front_overhang_m: req.front_overhang_m,
        cg_to_front_axle_m: req.cg_to_front_axle_m,
        stiffness: req.stiffness.clone(),
        sources: req.sources.clone(),
    };
    let short = std::path::Path::new(file)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| file.to_string());
    let built = from_drawing::build(&report, &DrawingInfo { file: short, front }, template, &data, tool)
        .map_err(|e| AppError::Input(e.iter().map(|e| format!("{file}: {e}")).collect()))?;
    let mut messages: Vec<String> = report.skipped.iter().map(ToString::to_string).collect();
    messages.extend(report.warnings.iter().chain(&built.notes).cloned());
    Ok(DxfVehicle { drawing: drawing(&built.vehicle)?, vehicle: built.vehicle, report, messages })
}

/// Builds a vehicle from a drawing against the store's library and, when `save`, adds it to the
/// user part of the library. Without `save` it is the preview: nothing is written.
pub async fn import_dxf_vehicle(
    store: &Store,
    bytes: &[u8],
    file: &str,
    req: &DxfRequest,
    save: bool,
) -> Result<DxfVehicle> {
    let lib = store.library().await?;
    let template = match req.template.as_deref().filter(|t| !t.trim().is_empty()) {
        Some(t) => Some(&lib.get(t).ok_or_else(|| not_in_library(&lib, t))?.vehicle),
        None => None,
    };
    let tool = format!("Recontour {}", env!("CARGO_PKG_VERSION"));
    let built = build_dxf_vehicle(template, bytes, file, req, &tool)?;
    if save {
        save_user_vehicle(store, built.vehicle.clone()).await?;
    }
    Ok(built)
}
