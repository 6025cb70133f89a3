//! The vehicle library: the vehicles shipped in `vehicle_library/` (embedded at build time) and
//! any folders of the user's own `recontour-vehicle/1` files, and the resolution of a scenario's
//! `library` references into inline vehicles.
//!
//! A library vehicle must be complete and sourced: besides the engine's own validation, every
//! number a court may ask about (mass, dimensions, wheelbase, tracks, overhang, CG position, yaw
//! inertia, stiffness, a given contour) needs an entry in `sources`, and a vehicle that says its
//! stiffness is the class default must carry exactly the class table's values
//! ([`crate::classes`]), so the two cannot drift apart.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use recontour_engine::InputError;
use recontour_engine::json::parse;
use recontour_engine::scenario::{Scenario, VEHICLE_FORMAT, VehicleDef, validate_vehicle};
use sha2::{Digest, Sha256};

use crate::classes::{self, VehicleClass};
use crate::dxf_import::{self, ImportOptions};
use crate::outline::{self, Front};

const SHIPPED: &[(&str, &[u8])] = include!(concat!(env!("OUT_DIR"), "/shipped.rs"));

/// Where a library vehicle comes from.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Origin {
    /// Shipped with this build, from `vehicle_library/<file>`.
    Shipped { file: String },
    /// A file of the user's.
    User { path: PathBuf },
}

/// One vehicle of the library.
#[derive(Clone, Debug, serde::Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Entry {
    pub vehicle: VehicleDef,
    pub origin: Origin,
    /// SHA-256 of the file's bytes, so a store can tell when a shipped vehicle changed.
    pub sha256: String,
}

/// A problem with one library file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LibraryError {
    pub file: String,
    pub error: InputError,
}

impl std::fmt::Display for LibraryError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.file, self.error)
    }
}

/// The vehicles by id.
#[derive(Clone, Debug, Default)]
pub struct Library {
    entries: BTreeMap<String, Entry>,
}

/// Keys every library vehicle must source.
pub const SOURCED: [&str; 10] = [
    "mass_kg",
    "length_m",
    "width_m",
    "wheelbase_m",
    "track_front_m",
    "track_rear_m",
    "front_overhang_m",
    "cg_to_front_axle_m",
    "yaw_inertia_kgm2",
    "stiffness",
];

impl Library {
    /// The library shipped with this build. Every shipped file is checked; any problem is returned
    /// (the test suite makes sure there is none).
    pub fn shipped() -> Result<Library, Vec<LibraryError>> {
        let mut lib = Library::default();
        let mut errors = Vec::new();
        let dxf: BTreeMap<&str, &[u8]> = SHIPPED.iter().filter(|(n, _)| n.ends_with(".dxf")).copied().collect();
        for (name, bytes) in SHIPPED.iter().filter(|(n, _)| n.ends_with(".json")) {
            let file = format!("vehicle_library/{name}");
            let drawing =
                |rel: &str| dxf.get(rel).map(|b| b.to_vec()).ok_or_else(|| format!("{rel} is not in vehicle_library/"));
            match read_vehicle(bytes, &file, name, drawing) {
                Ok(v) => lib.insert(v, Origin::Shipped { file: name.to_string() }, bytes, &file, &mut errors),
                Err(e) => errors.extend(e),
            }
        }
        if errors.is_empty() { Ok(lib) } else { Err(errors) }
    }

    /// Adds every `*.json` vehicle in `dir` (the user's own vehicles). An id that is already in the
    /// library is refused: a user vehicle never silently replaces a shipped one.
    pub fn add_dir(&mut self, dir: &Path) -> Result<usize, Vec<LibraryError>> {
        let fail = |m: String| vec![LibraryError { file: dir.display().to_string(), error: InputError::new("", m) }];
        let rd = std::fs::read_dir(dir).map_err(|e| fail(format!("cannot read the folder: {e}")))?;
        let mut paths: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        paths.sort();
        let mut errors = Vec::new();
        let mut added = 0;
        for p in paths {
            let file = p.display().to_string();
            let bytes = match std::fs::read(&p) {
                Ok(b) => b,
                Err(e) => {
                    errors.push(LibraryError { file, error: InputError::new("", format!("cannot read: {e}")) });
                    continue;
                }
            };
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or_default().to_string();
            let base = p.parent().map(Path::to_path_buf).unwrap_or_default();
            let drawing = |rel: &str| std::fs::read(base.join(rel)).map_err(|e| format!("cannot read {rel}: {e}"));
            match read_vehicle(&bytes, &file, &name, drawing) {
                Ok(v) => {
                    let before = errors.len();
                    self.insert(v, Origin::User { path: p.clone() }, &bytes, &file, &mut errors);
                    added += usize::from(errors.len() == before);
                }
                Err(e) => errors.extend(e),
            }
        }
        if errors.is_empty() { Ok(added) } else { Err(errors) }
    }

    /// Adds a vehicle that has already been read and checked elsewhere (the case store keeps the
    /// library in its database). `sha256` identifies the version it came from.
    pub fn add_checked(&mut self, vehicle: VehicleDef, origin: Origin, sha256: String) -> Result<(), LibraryError> {
        let mut errors = Vec::new();
        let file = match &origin {
            Origin::Shipped { file } => format!("vehicle_library/{file}"),
            Origin::User { path } => path.display().to_string(),
        };
        if self.entries.contains_key(&vehicle.id) {
            self.insert(vehicle, origin, &[], &file, &mut errors);
            return Err(errors.remove(0));
        }
        self.entries.insert(vehicle.id.clone(), Entry { vehicle, origin, sha256 });
        Ok(())
    }

    fn insert(&mut self, v: VehicleDef, origin: Origin, bytes: &[u8], file: &str, errors: &mut Vec<LibraryError>) {
        if let Some(old) = self.entries.get(&v.id) {
            let was = match &old.origin {
                Origin::Shipped { file } => format!("vehicle_library/{file}"),
                Origin::User { path } => path.display().to_string(),
            };
            errors.push(LibraryError {
                file: file.to_string(),
                error: InputError::new(
                    "id",
                    format!("the id '{}' is already taken by {was}; give the vehicle its own id", v.id),
                ),
            });
            return;
        }
        let sha256 = hex::encode(Sha256::digest(bytes));
        self.entries.insert(v.id.clone(), Entry { vehicle: v, origin, sha256 });
    }

    pub fn get(&self, id: &str) -> Option<&Entry> {
        self.entries.get(id)
    }

    pub fn iter(&self) -> impl Iterator<Item = &Entry> {
        self.entries.values()
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Vehicles whose id, make, model, years or class contain every word of `query`
    /// (case-insensitive).
    pub fn search<'a>(&'a self, query: &'a str) -> impl Iterator<Item = &'a Entry> + 'a {
        let words: Vec<String> = query.split_whitespace().map(str::to_lowercase).collect();
        self.iter().filter(move |e| {
            let v = &e.vehicle;
            let hay = format!("{} {} {} {} {}", v.id, v.make, v.model, v.years, v.class).to_lowercase();
            words.iter().all(|w| hay.contains(w.as_str()))
        })
    }

    /// Ids that look like `id`: a few edits away, or of the same make.
    pub fn near(&self, id: &str) -> Vec<&str> {
        let close: Vec<&str> =
            self.entries.keys().map(String::as_str).filter(|k| strsim::levenshtein(k, id) <= 3).collect();
        if !close.is_empty() {
            return close;
        }
        let make = id.split('-').next().unwrap_or_default();
        self.entries.keys().map(String::as_str).filter(|k| !make.is_empty() && k.starts_with(make)).collect()
    }

    /// The scenario with every `library` vehicle replaced by the library's definition inline
    /// (its `overrides` stay and are applied by the engine). Unknown ids are errors that name the
    /// vehicle's place in the scenario and suggest near matches.
    pub fn resolve(&self, s: &Scenario) -> Result<Scenario, Vec<InputError>> {
        let mut out = s.clone();
        let mut errors = Vec::new();
        for (i, v) in out.vehicles.iter_mut().enumerate() {
            let Some(id) = v.library.clone() else { continue };
            if v.vehicle.is_some() {
                continue; // the engine's validation reports "exactly one of"
            }
            match self.get(&id) {
                Some(e) => {
                    v.vehicle = Some(e.vehicle.clone());
                    v.library = None;
                }
                None => {
                    let near = self.near(&id);
                    let hint = if near.is_empty() {
                        "`recontour vehicles list` shows the library".to_string()
                    } else {
                        format!("did you mean {}?", near.join(", "))
                    };
                    errors.push(InputError::new(
                        format!("vehicles[{i}].library"),
                        format!("no vehicle '{id}' in the library; {hint}"),
                    ));
                }
            }
        }
        if errors.is_empty() { Ok(out) } else { Err(errors) }
    }
}

/// Parses and checks one library file. `drawing` reads a `contour_dxf` named by the file.
fn read_vehicle(
    bytes: &[u8],
    file: &str,
    name: &str,
    drawing: impl Fn(&str) -> Result<Vec<u8>, String>,
) -> Result<VehicleDef, Vec<LibraryError>> {
    let err = |e: InputError| LibraryError { file: file.to_string(), error: e };
    let text =
        std::str::from_utf8(bytes).map_err(|e| vec![err(InputError::new("", format!("not UTF-8 text: {e}")))])?;
    let mut v: VehicleDef = parse(text).map_err(|e| vec![err(e)])?;
    let mut problems = check_library_vehicle(&v);
    let stem = name.trim_end_matches(".json");
    if v.id != stem {
        problems.push(InputError::new("id", format!("the id '{}' must match the file name '{stem}'", v.id)));
    }
    if problems.is_empty()
        && v.contour_m.is_none()
        && let Some(rel) = v.contour_dxf.clone()
    {
        match drawing(&rel).and_then(|b| contour_from_dxf(&b, &rel, &v)) {
            Ok(c) => v.contour_m = Some(c),
            Err(m) => problems.push(InputError::new("contour_dxf", m)),
        }
    }
    if problems.is_empty() { Ok(v) } else { Err(problems.into_iter().map(err).collect()) }
}

/// A library file's `contour_dxf`: the drawing's outer outline (units from `$INSUNITS`, front
/// along +x), placed in the vehicle frame by the vehicle's front overhang and CG position.
pub fn contour_from_dxf(bytes: &[u8], file: &str, v: &VehicleDef) -> Result<Vec<[f64; 2]>, String> {
    let imp = dxf_import::import(bytes, file, &ImportOptions::default()).map_err(|e| e.to_string())?;
    let o = outline::to_vehicle_frame(&imp.points(), Front::PosX, outline::front_end_x_m(v))
        .map_err(|m| format!("{file}: {m}"))?;
    Ok(o.iter().map(|p| [p.x, p.y]).collect())
}

/// What a library vehicle needs beyond the engine's validation: the format key, a known class,
/// a source for every number, and class-default stiffness that matches the class table.
pub fn check_library_vehicle(v: &VehicleDef) -> Vec<InputError> {
    let mut e = validate_vehicle(v, "");
    // The engine's paths start with the document path; here the document is the vehicle itself.
    for x in &mut e {
        x.path = x.path.trim_start_matches('.').to_string();
    }
    if v.format.is_none() {
        e.push(InputError::new("format", format!("a library file must say \"format\": \"{VEHICLE_FORMAT}\"")));
    }
    if let Err(m) = v.class.parse::<VehicleClass>() {
        e.push(InputError::new("class", m));
    }
    let mut keys: Vec<&str> = SOURCED.to_vec();
    if v.contour_m.is_some() || v.contour_dxf.is_some() {
        keys.push("contour");
    }
    for k in keys {
        match v.sources.get(k) {
            Some(s) if s.trim().len() >= 8 => {}
            Some(_) => e.push(InputError::new(format!("sources.{k}"), "too short to say where the value comes from")),
            None => e.push(InputError::new(format!("sources.{k}"), format!("missing: say where {k} comes from"))),
        }
    }
    if let Some(c) = v.sources.get("stiffness").and_then(|s| classes::class_default_in_source(s)) {
        let table = classes::stiffness(c);
        if v.stiffness != table {
            e.push(InputError::new(
                "stiffness",
                format!(
                    "the sources say the class default for '{}' but the values differ from the class table \
                     (docs/stiffness-defaults.md); copy the table's values or give the vehicle's own source",
                    c.name()
                ),
            ));
        }
    }
    e
}
