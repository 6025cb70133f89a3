//! `recontour vehicles`, `import-dxf` and `export-dxf`: thin shells over `recontour-vehicles`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use recontour_app::AppError;
use recontour_app::vehicles::{DxfRequest, build_dxf_vehicle};
use recontour_engine::scenario::{StiffnessSet, VehicleDef};
use recontour_vehicles::dxf_import::LengthUnit;
use recontour_vehicles::outline::{self, Front};
use recontour_vehicles::{Library, VehicleClass};

use crate::{Failure, input_errors, read, write_atomic};

#[derive(Subcommand)]
pub enum VehiclesCommand {
    /// List the library's vehicles (id, class, make, model, years, mass, length).
    List {
        /// Only this class (small car, compact, mid-size, large car, SUV, pickup, van, light truck).
        #[arg(long)]
        class: Option<String>,
        /// Only vehicles whose id, make, model, years or class contain every word.
        #[arg(long)]
        search: Option<String>,
        /// Print JSON (an array of the vehicles) instead of a table.
        #[arg(long)]
        json: bool,
        /// A folder of the user's own vehicle files (repeatable).
        #[arg(long, value_name = "DIR")]
        library: Vec<PathBuf>,
    },
    /// Print one vehicle with every value and its source.
    Show {
        id: String,
        /// Print the vehicle's `recontour-vehicle/1` JSON.
        #[arg(long)]
        json: bool,
        #[arg(long, value_name = "DIR")]
        library: Vec<PathBuf>,
    },
}

/// The shipped library plus the user's folders.
pub fn library(dirs: &[PathBuf]) -> Result<Library, Failure> {
    let shipped_error = |e: Vec<recontour_vehicles::LibraryError>| {
        e.iter().map(|e| format!("error: {e}")).collect::<Vec<_>>().join("\n")
    };
    let mut lib = Library::shipped().map_err(|e| Failure::other(shipped_error(e)))?;
    for d in dirs {
        lib.add_dir(d).map_err(|e| Failure::input(shipped_error(e)))?;
    }
    Ok(lib)
}

pub fn run(c: VehiclesCommand) -> Result<(), Failure> {
    match c {
        VehiclesCommand::List { class, search, json, library: dirs } => {
            let lib = library(&dirs)?;
            let class = class
                .map(|c| c.parse::<VehicleClass>().map_err(|m| Failure::input(format!("error: --class: {m}"))))
                .transpose()?;
            let q = search.unwrap_or_default();
            let rows: Vec<&VehicleDef> = lib
                .search(&q)
                .map(|e| &e.vehicle)
                .filter(|v| class.is_none_or(|c| v.class.eq_ignore_ascii_case(c.name())))
                .collect();
            if json {
                let text = serde_json::to_string_pretty(&rows)
                    .map_err(|e| Failure::other(format!("error: cannot encode: {e}")))?;
                say!("{text}");
                return Ok(());
            }
            say!(
                "{:<26} {:<11} {:<10} {:<34} {:<22} {:>7} {:>8}",
                "id",
                "class",
                "make",
                "model",
                "years",
                "kg",
                "length m"
            );
            for v in &rows {
                say!(
                    "{:<26} {:<11} {:<10} {:<34} {:<22} {:>7.0} {:>8.3}",
                    v.id,
                    v.class,
                    clip(&v.make, 10),
                    clip(&v.model, 34),
                    clip(&v.years, 22),
                    v.mass_kg,
                    v.length_m
                );
            }
            say!("{} of {} vehicles", rows.len(), lib.len());
            Ok(())
        }
        VehiclesCommand::Show { id, json, library: dirs } => {
            let lib = library(&dirs)?;
            let e = lib.get(&id).ok_or_else(|| {
                let near = lib.near(&id);
                let hint = if near.is_empty() { String::new() } else { format!("; did you mean {}?", near.join(", ")) };
                Failure::input(format!("error: no vehicle '{id}' in the library{hint}"))
            })?;
            if json {
                let text = serde_json::to_string_pretty(&e.vehicle)
                    .map_err(|e| Failure::other(format!("error: cannot encode: {e}")))?;
                say!("{text}");
            } else {
                say_raw!("{}", describe(&e.vehicle));
                let origin = match &e.origin {
                    recontour_vehicles::Origin::Shipped { file } => format!("vehicle_library/{file}"),
                    recontour_vehicles::Origin::User { path } => path.display().to_string(),
                };
                say!("file: {origin} (sha256 {})", &e.sha256[..16]);
            }
            Ok(())
        }
    }
}

fn clip(s: &str, n: usize) -> String {
    if s.chars().count() <= n { s.to_string() } else { format!("{}…", s.chars().take(n - 1).collect::<String>()) }
}

/// Every value of a vehicle with its source, as an expert reads it.
fn describe(v: &VehicleDef) -> String {
    let mut o = String::new();
    let src = |k: &str| v.sources.get(k).map(String::as_str).unwrap_or("(no source)");
    let _ = writeln!(o, "{} {} {} ({}), {}", v.id, v.make, v.model, v.years, v.class);
    let rows: Vec<(&str, String, &str)> = vec![
        ("mass", format!("{:.0} kg", v.mass_kg), "mass_kg"),
        (
            "yaw inertia",
            v.yaw_inertia_kgm2.map(|j| format!("{j:.0} kg m²")).unwrap_or_else(|| "estimated at run time".into()),
            "yaw_inertia_kgm2",
        ),
        ("length", format!("{:.3} m", v.length_m), "length_m"),
        ("width", format!("{:.3} m", v.width_m), "width_m"),
        ("wheelbase", format!("{:.3} m", v.wheelbase_m), "wheelbase_m"),
        ("track front", format!("{:.3} m", v.track_front_m), "track_front_m"),
        ("track rear", format!("{:.3} m", v.track_rear_m), "track_rear_m"),
        ("front overhang", format!("{:.3} m", v.front_overhang_m), "front_overhang_m"),
        ("CG to front axle", format!("{:.3} m", v.cg_to_front_axle_m), "cg_to_front_axle_m"),
    ];
    for (name, value, key) in rows {
        let _ = writeln!(o, "  {name:<17} {value:>15}   {}", src(key));
    }
    let s: &StiffnessSet = &v.stiffness;
    let _ = writeln!(o, "  stiffness: {}", src("stiffness"));
    for (name, z) in [
        ("front", Some(&s.front)),
        ("rear", Some(&s.rear)),
        ("side", Some(&s.side)),
        ("wheel", s.wheel.as_ref()),
        ("corner", s.corner.as_ref()),
    ] {
        if let Some(z) = z {
            let ab = match (&z.load_curve, z.a_n_per_m, z.b_n_per_m2) {
                (Some(c), _, _) => format!("load curve of {} points", c.len()),
                (None, Some(a), Some(b)) => format!("A {:.1} kN/m, B {:.0} kN/m²", a / 1e3, b / 1e3),
                _ => "incomplete".into(),
            };
            let e = z.restitution.map(|e| format!(", restitution {e}")).unwrap_or_default();
            let _ = writeln!(o, "    {name:<7} {ab}{e}");
        }
    }
    match outline::outline_of(v) {
        Ok(p) => {
            let area = recontour_engine::geometry::signed_area(&p);
            let what = if v.contour_m.is_some() { "given" } else { "generated from the dimensions" };
            let _ = writeln!(
                o,
                "  contour: {what}, {} points, {:.2} m²{}",
                p.len(),
                area,
                match v.sources.get("contour") {
                    Some(s) => format!(" ({s})"),
                    None => String::new(),
                }
            );
        }
        Err(m) => {
            let _ = writeln!(o, "  contour: invalid: {m}");
        }
    }
    o
}

#[derive(Args)]
pub struct ImportDxf {
    /// The drawing.
    pub dxf: PathBuf,
    /// Write the vehicle here (written whole, and only if the import succeeds).
    #[arg(long, value_name = "VEHICLE.json")]
    pub out: PathBuf,
    /// Read only this layer (repeatable); by default every layer.
    #[arg(long)]
    pub layer: Vec<String>,
    /// The drawing's unit (mm, cm, m, in, ft); by default `$INSUNITS`, or mm when it has none.
    #[arg(long)]
    pub units: Option<LengthUnit>,
    /// Which way the vehicle's front points in the drawing: +x, -x, +y or -y.
    #[arg(long, default_value = "+x", allow_hyphen_values = true)]
    pub front: Front,
    /// Ends closer than this are joined, millimetres.
    #[arg(long, default_value_t = 0.5)]
    pub join_tolerance_mm: f64,
    /// Take the data the drawing does not carry from this vehicle (a library id or a vehicle file).
    #[arg(long, value_name = "ID|FILE.json")]
    pub template: Option<String>,
    #[arg(long)]
    pub id: Option<String>,
    #[arg(long)]
    pub make: Option<String>,
    #[arg(long)]
    pub model: Option<String>,
    #[arg(long)]
    pub years: Option<String>,
    /// small car, compact, mid-size, large car, SUV, pickup, van or light truck.
    #[arg(long)]
    pub class: Option<String>,
    #[arg(long)]
    pub mass_kg: Option<f64>,
    #[arg(long)]
    pub yaw_inertia_kgm2: Option<f64>,
    #[arg(long)]
    pub wheelbase_m: Option<f64>,
    #[arg(long)]
    pub track_front_m: Option<f64>,
    #[arg(long)]
    pub track_rear_m: Option<f64>,
    /// By default the class estimate from the drawing's length and the wheelbase.
    #[arg(long)]
    pub front_overhang_m: Option<f64>,
    #[arg(long)]
    pub cg_to_front_axle_m: Option<f64>,
    /// Where a value comes from, as KEY=TEXT (for example `mass_kg="registration document"`).
    #[arg(long, value_name = "KEY=TEXT")]
    pub source: Vec<String>,
    /// A folder of the user's own vehicle files, for `--template` ids (repeatable).
    #[arg(long, value_name = "DIR")]
    pub library: Vec<PathBuf>,
}

/// A library id, or a vehicle file when the argument names one.
fn vehicle_arg(arg: &str, dirs: &[PathBuf]) -> Result<VehicleDef, Failure> {
    let p = Path::new(arg);
    if p.extension().is_some_and(|x| x == "json") || p.is_file() {
        let text = read(p)?;
        let v: VehicleDef = recontour_engine::json::parse(&text).map_err(|e| input_errors(p, &[e]))?;
        let errs = recontour_engine::scenario::validate_vehicle(&v, "");
        if !errs.is_empty() {
            return Err(input_errors(p, &errs));
        }
        return Ok(v);
    }
    let lib = library(dirs)?;
    lib.get(arg).map(|e| e.vehicle.clone()).ok_or_else(|| {
        Failure::input(format!("error: '{arg}' is neither a vehicle file nor a library id (`recontour vehicles list`)"))
    })
}

pub fn import_dxf(a: &ImportDxf) -> Result<(), Failure> {
    let name = a.dxf.display().to_string();
    let bytes = std::fs::read(&a.dxf).map_err(|e| Failure::input(format!("error: {name}: cannot read: {e}")))?;
    let template = a.template.as_deref().map(|t| vehicle_arg(t, &a.library)).transpose()?;
    let mut sources = std::collections::BTreeMap::new();
    for s in &a.source {
        let (k, v) = s.split_once('=').ok_or_else(|| {
            Failure::input(format!("error: --source {s}: expected KEY=TEXT, for example mass_kg=\"...\""))
        })?;
        sources.insert(k.trim().to_string(), v.trim().to_string());
    }
    let req = DxfRequest {
        layers: a.layer.clone(),
        units: a.units.map(|u| u.name().to_string()),
        front: Some(a.front.name().to_string()),
        join_tolerance_mm: Some(a.join_tolerance_mm),
        template: None,
        id: a.id.clone(),
        make: a.make.clone(),
        model: a.model.clone(),
        years: a.years.clone(),
        class: a.class.clone(),
        mass_kg: a.mass_kg,
        yaw_inertia_kgm2: a.yaw_inertia_kgm2,
        wheelbase_m: a.wheelbase_m,
        track_front_m: a.track_front_m,
        track_rear_m: a.track_rear_m,
        front_overhang_m: a.front_overhang_m,
        cg_to_front_axle_m: a.cg_to_front_axle_m,
        stiffness: None,
        sources,
    };
    let tool = format!("recontour {}", env!("CARGO_PKG_VERSION"));
    let built = build_dxf_vehicle(template.as_ref(), &bytes, &name, &req, &tool).map_err(|e| match e {
        AppError::Input(m) => Failure::input(m.iter().map(|m| format!("error: {m}")).collect::<Vec<_>>().join("\n")),
        e => Failure::other(format!("error: {e}")),
    })?;
    let imported = &built.report;
    let mut text = serde_json::to_string_pretty(&built.vehicle)
        .map_err(|e| Failure::other(format!("error: cannot encode the vehicle: {e}")))?;
    text.push('\n');
    write_atomic(&a.out, text.as_bytes())?;
    say!(
        "{name}: DXF {}, unit {} ({:?}), layer {}: outline {:.3} m × {:.3} m, {:.2} m², {} points",
        imported.version,
        imported.units.name(),
        imported.units_from,
        imported.layer,
        built.vehicle.length_m,
        built.vehicle.width_m,
        imported.area_m2,
        imported.outline_m.len()
    );
    let read: Vec<String> = imported.entities_read.iter().map(|(k, n)| format!("{n} {k}")).collect();
    say!(
        "read {}; {} closed loop(s), {} inside the outline, {} outside, {} open chain(s)",
        read.join(", "),
        imported.loops_found,
        imported.inner_loops,
        imported.other_loops,
        imported.open_chains
    );
    for m in &built.messages {
        say!("{}", if m.starts_with("skipped ") { m.clone() } else { format!("note: {m}") });
    }
    say!("vehicle written to {}", a.out.display());
    Ok(())
}

pub fn export_dxf(vehicle: &str, out: &Path, dirs: &[PathBuf]) -> Result<(), Failure> {
    let v = vehicle_arg(vehicle, dirs)?;
    let o = outline::outline_of(&v).map_err(|m| Failure::input(format!("error: {vehicle}: contour: {m}")))?;
    let bytes =
        recontour_vehicles::dxf_export::export(&o, Some(&v)).map_err(|m| Failure::other(format!("error: {m}")))?;
    write_atomic(out, &bytes)?;
    say!("{}: outline of {} points written to {} (mm, layer OUTLINE; wheels on WHEELS)", v.id, o.len(), out.display());
    Ok(())
}
