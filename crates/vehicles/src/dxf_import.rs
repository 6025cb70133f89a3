//! Reading a vehicle's plan-view outline from a DXF drawing.
//!
//! The drawing is parsed by the `dxf` crate (reading the format is a solved problem); this module
//! turns its entities into one closed outline:
//!
//! 1. every LINE, ARC, CIRCLE, LWPOLYLINE, POLYLINE (with bulges), SPLINE (evaluated as a NURBS
//!    curve, not its control polygon), ELLIPSE and INSERT (the block's entities through the insert's
//!    transform, arrays and nesting included) on the chosen layers becomes a polyline, flattened so
//!    that no chord strays more than [`ImportOptions::flatten_tolerance_m`] from the curve;
//! 2. the polylines are chained end to end into closed loops, ends within
//!    [`ImportOptions::join_tolerance_m`] counting as joined;
//! 3. the loop enclosing the largest area is the outer outline; loops inside it (windows, wheels)
//!    are ignored and counted.
//!
//! Everything else (text, dimensions, hatches, 3D entities, paper space) is skipped and reported
//! by type and count. Bad input gives an [`ImportError`] that names the file and the place: not a
//! DXF, no closed outline (with the gap and where it is), a self-intersecting outline, an empty or
//! missing layer, or a size that is absurd for a vehicle (with the units that would make it
//! plausible). Nothing here writes files; the caller writes only after a successful import.

use std::collections::BTreeMap;
use std::fmt;
use std::panic::{AssertUnwindSafe, catch_unwind};

use dxf::entities::{Entity, EntityType};
use dxf::enums::Units;
use dxf::{Drawing, Point, Vector};
use recontour_engine::contour;
use recontour_engine::geometry::{V2, signed_area};
use serde::Serialize;

/// Largest DXF file read, bytes: far beyond any vehicle drawing, small enough to parse in memory.
pub const MAX_FILE_BYTES: usize = 64 << 20;
/// Deepest nesting of block inserts followed.
const MAX_INSERT_DEPTH: usize = 16;
/// Most points a flattened drawing may produce; a drawing that needs more is refused.
const MAX_POINTS: usize = 2_000_000;
/// Most entities a drawing may expand to through its INSERTs (each repeat counts).
const MAX_ENTITY_VISITS: usize = 2_000_000;
/// Largest coordinate, in drawing units, once the inserts' transforms are applied: 10,000 km in
/// millimetres. Beyond it a drawing is damaged, and grid cells of the join tolerance would
/// leave the integers.
const MAX_COORDINATE: f64 = 1e10;
/// Plausible plan-view size of a road vehicle, metres (a bicycle to a long rigid truck).
const VEHICLE_LENGTH_M: (f64, f64) = (1.0, 25.0);
const VEHICLE_WIDTH_M: (f64, f64) = (0.4, 3.5);

/// A length unit of a drawing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    Mm,
    Cm,
    M,
    In,
    Ft,
}

impl LengthUnit {
    pub const ALL: [LengthUnit; 5] = [LengthUnit::Mm, LengthUnit::Cm, LengthUnit::M, LengthUnit::In, LengthUnit::Ft];

    /// Metres per drawing unit.
    pub fn metres(self) -> f64 {
        match self {
            LengthUnit::Mm => 1e-3,
            LengthUnit::Cm => 1e-2,
            LengthUnit::M => 1.0,
            LengthUnit::In => 0.0254,
            LengthUnit::Ft => 0.3048,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            LengthUnit::Mm => "mm",
            LengthUnit::Cm => "cm",
            LengthUnit::M => "m",
            LengthUnit::In => "in",
            LengthUnit::Ft => "ft",
        }
    }

    fn from_insunits(u: Units) -> Option<LengthUnit> {
        match u {
            Units::Millimeters => Some(LengthUnit::Mm),
            Units::Centimeters => Some(LengthUnit::Cm),
            Units::Meters => Some(LengthUnit::M),
            Units::Inches => Some(LengthUnit::In),
            Units::Feet => Some(LengthUnit::Ft),
            _ => None,
        }
    }
}

impl std::str::FromStr for LengthUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        LengthUnit::ALL
            .into_iter()
            .find(|u| u.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| format!("unknown unit '{s}': expected one of mm, cm, m, in, ft"))
    }
}

/// How to read a drawing.
#[derive(Clone, Debug)]
pub struct ImportOptions {
    /// Layers to read (case-insensitive); empty reads every layer.
    pub layers: Vec<String>,
    /// The drawing's unit; `None` takes `$INSUNITS`, and millimetres when the drawing has none.
    pub units: Option<LengthUnit>,
    /// Ends closer than this are joined, metres.
    pub join_tolerance_m: f64,
    /// Largest distance of a flattened chord from its curve, metres.
    pub flatten_tolerance_m: f64,
    /// Refuse outlines whose size is not that of a road vehicle (the usual sign of a wrong unit).
    /// Off only for drawings of other things (obstacles, test parts).
    pub check_vehicle_size: bool,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            layers: Vec::new(),
            units: None,
            join_tolerance_m: 5e-4,
            flatten_tolerance_m: 1e-4,
            check_vehicle_size: true,
        }
    }
}

/// Where the unit came from, for the import report.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "snake_case")]
pub enum UnitsFrom {
    Option,
    Insunits,
    /// The drawing says nothing; millimetres were assumed.
    Assumed,
}

/// Entities not used, grouped by type and reason.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Skipped {
    pub entity: String,
    pub reason: String,
    pub count: usize,
    /// The drawing's handles (hexadecimal, as in the file's group 5 and in a CAD program's
    /// properties) of the first [`SKIPPED_HANDLES`] such entities, so that they can be found. An
    /// entity of a block is named by the handle of the INSERT (in model space) that places it,
    /// which is what a CAD program selects. Only handles written in the file are listed (the DXF
    /// reader makes up handles where a file has none, as some R12 writers and binary DXF do).
    pub handles: Vec<String>,
}

/// How many handles a [`Skipped`] group lists.
pub const SKIPPED_HANDLES: usize = 5;

/// A group of skipped entities as the CLI and the app print it.
impl std::fmt::Display for Skipped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "skipped {} {}: {}", self.count, self.entity, self.reason)?;
        if !self.handles.is_empty() {
            let more =
                if self.handles.len() == SKIPPED_HANDLES && self.count > self.handles.len() { ", …" } else { "" };
            write!(f, " (handle {}{more})", self.handles.join(", "))?;
        }
        Ok(())
    }
}

/// A successful import: the outer outline in metres in the drawing's own axes, and the report.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Imported {
    /// Counter-clockwise, without a closing copy of the first point, metres.
    pub outline_m: Vec<[f64; 2]>,
    pub layer: String,
    pub version: String,
    pub units: LengthUnit,
    pub units_from: UnitsFrom,
    /// Closed loops found on the chosen layers, the outer one included.
    pub loops_found: usize,
    /// Loops inside the outer outline (windows, wheels), not used.
    pub inner_loops: usize,
    /// Loops outside the outer outline, not used (another part of the drawing).
    pub other_loops: usize,
    /// Open chains left over, not used.
    pub open_chains: usize,
    pub entities_read: BTreeMap<String, usize>,
    pub skipped: Vec<Skipped>,
    pub warnings: Vec<String>,
    pub length_m: f64,
    pub width_m: f64,
    pub area_m2: f64,
}

impl Imported {
    pub fn points(&self) -> Vec<V2> {
        self.outline_m.iter().map(|p| V2::new(p[0], p[1])).collect()
    }
}

/// Why a drawing gave no outline. `place` says where (a layer, an entity, a position, a line).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ImportError {
    pub file: String,
    pub place: String,
    pub message: String,
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.place.is_empty() {
            write!(f, "{}: {}", self.file, self.message)
        } else {
            write!(f, "{}: {}: {}", self.file, self.place, self.message)
        }
    }
}

impl std::error::Error for ImportError {}

/// Reads the outer outline of a DXF drawing. `file` names the drawing in messages.
pub fn import(bytes: &[u8], file: &str, opts: &ImportOptions) -> Result<Imported, ImportError> {
    let fail = |place: String, message: String| ImportError { file: file.to_string(), place, message };
    if bytes.len() > MAX_FILE_BYTES {
        return Err(fail(
            String::new(),
            format!("the file is {} MB; drawings over 64 MB are not read", bytes.len() >> 20),
        ));
    }
    if !(opts.join_tolerance_m > 0.0 && opts.flatten_tolerance_m > 0.0) {
        return Err(fail(String::new(), "the join and flatten tolerances must be greater than zero".into()));
    }
    looks_like_dxf(bytes).map_err(|m| fail(String::new(), m))?;
    // The parser is third-party code reading hostile input: a panic inside it becomes an error.
    let drawing = catch_unwind(AssertUnwindSafe(|| Drawing::load(&mut &bytes[..])))
        .map_err(|_| fail(String::new(), "not a readable DXF file (the parser gave up on its structure)".into()))?
        .map_err(|e| fail(String::new(), format!("not a readable DXF file: {e}")))?;

    let (units, units_from) = match opts.units {
        Some(u) => (u, UnitsFrom::Option),
        None => match LengthUnit::from_insunits(drawing.header.default_drawing_units) {
            Some(u) => (u, UnitsFrom::Insunits),
            None if drawing.header.default_drawing_units == Units::Unitless => (LengthUnit::Mm, UnitsFrom::Assumed),
            None => {
                return Err(fail(
                    "$INSUNITS".into(),
                    format!(
                        "the drawing's unit {:?} is not a vehicle-drawing unit; give the unit (mm, cm, m, in or ft)",
                        drawing.header.default_drawing_units
                    ),
                ));
            }
        },
    };
    let scale = units.metres();
    let mut fl = Flattener {
        drawing: &drawing,
        tol: opts.flatten_tolerance_m / scale,
        layers: opts.layers.iter().map(|l| l.to_lowercase()).collect(),
        pieces: Vec::new(),
        read: BTreeMap::new(),
        skipped: BTreeMap::new(),
        handle: 0,
        file_handles: written_handles(bytes),
        geometry_layers: BTreeMap::new(),
        points: 0,
        visits: 0,
    };
    for e in drawing.entities() {
        fl.entity(e, &Affine::IDENTITY, None, 0, &mut Vec::new());
    }
    if fl.points > MAX_POINTS {
        return Err(fail(String::new(), format!("the drawing flattens to more than {MAX_POINTS} points")));
    }
    if fl.visits > MAX_ENTITY_VISITS {
        return Err(fail(
            String::new(),
            format!("its blocks, inserted within each other, expand to more than {MAX_ENTITY_VISITS} entities"),
        ));
    }
    let layer_names: Vec<String> = drawing.layers().map(|l| l.name.clone()).collect();
    if fl.pieces.is_empty() {
        return Err(no_geometry(file, opts, &layer_names, &fl.geometry_layers));
    }
    let version = drawing.header.version.to_string();
    let tol = opts.join_tolerance_m / scale;
    let chains = chain(&fl.pieces, tol);
    let mut loops: Vec<(Vec<V2>, String)> = Vec::new();
    let mut open: Vec<&Chain> = Vec::new();
    for c in &chains {
        if c.closed { loops.push((c.points.clone(), c.layer.clone())) } else { open.push(c) }
    }
    if loops.is_empty() {
        return Err(gap_error(file, &open, scale));
    }
    // The outer outline: the loop of largest area.
    let (k, _) = loops
        .iter()
        .enumerate()
        .map(|(i, (p, _))| (i, signed_area(p).abs()))
        .fold((0, -1.0), |best, x| if x.1 > best.1 { x } else { best });
    let (outer, layer) = loops[k].clone();
    let outer_m: Vec<V2> = outer.iter().map(|p| p * scale).collect();
    let cleaned = contour::clean(&outer_m).map_err(|m| {
        let place = format!("layer {layer}");
        let m = if m.contains("crosses itself") { format!("the outer outline is not simple: {m} (metres)") } else { m };
        fail(place, m)
    })?;
    let (inner_loops, other_loops) =
        loops.iter().enumerate().filter(|(i, _)| *i != k).fold((0, 0), |(a, b), (_, (p, _))| {
            let c = p.iter().sum::<V2>() / p.len() as f64;
            if recontour_engine::geometry::point_in_polygon(c, &outer) { (a + 1, b) } else { (a, b + 1) }
        });
    let (lo, hi) = extents(&cleaned);
    let (length, width) = (hi.x - lo.x, hi.y - lo.y);
    if opts.check_vehicle_size {
        check_size(file, &layer, length.max(width), length.min(width), units, units_from)?;
    }
    let mut warnings = Vec::new();
    if units_from == UnitsFrom::Assumed {
        warnings.push("the drawing does not say its unit ($INSUNITS); millimetres were assumed".to_string());
    }
    if other_loops > 0 {
        warnings.push(format!(
            "{other_loops} closed loop(s) lie outside the outline that was taken; choose a layer if that is not the vehicle"
        ));
    }
    if !open.is_empty() {
        warnings.push(format!("{} open chain(s) were left over and not used", open.len()));
    }
    let skipped = fl
        .skipped
        .into_iter()
        .map(|((entity, reason), (count, handles))| Skipped {
            entity,
            reason,
            count,
            handles: handles.iter().map(|h| format!("{h:X}")).collect(),
        })
        .collect();
    Ok(Imported {
        area_m2: signed_area(&cleaned),
        outline_m: cleaned.iter().map(|p| [p.x, p.y]).collect(),
        layer,
        version,
        units,
        units_from,
        loops_found: loops.len(),
        inner_loops,
        other_loops,
        open_chains: open.len(),
        entities_read: fl.read,
        skipped,
        warnings,
        length_m: length,
        width_m: width,
    })
}

/// The handles an ASCII DXF file writes: the values of its group-5 pairs (code and value on lines
/// of their own). A binary DXF gives none.
fn written_handles(bytes: &[u8]) -> std::collections::HashSet<u64> {
    let text = String::from_utf8_lossy(bytes);
    let lines: Vec<&str> = text.lines().collect();
    lines
        .chunks_exact(2)
        .filter(|p| p[0].trim() == "5")
        .filter_map(|p| u64::from_str_radix(p[1].trim(), 16).ok())
        .collect()
}

/// A DXF file starts (after optional `999` comments) with `0` / `SECTION`, or is a binary DXF.
fn looks_like_dxf(bytes: &[u8]) -> Result<(), String> {
    if bytes.starts_with(b"AutoCAD Binary DXF") || bytes.starts_with(b"AutoCAD DXB") {
        return Ok(());
    }
    let head = &bytes[..bytes.len().min(4096)];
    let text = String::from_utf8_lossy(head);
    let text = text.trim_start_matches('\u{feff}');
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    loop {
        match (lines.next(), lines.next()) {
            (Some("999"), Some(_)) => continue,
            (Some("0"), Some("SECTION")) => return Ok(()),
            (None, _) => return Err("not a DXF file: it is empty".into()),
            _ => return Err("not a DXF file: it does not start with a DXF section (0 / SECTION)".into()),
        }
    }
}

fn extents(p: &[V2]) -> (V2, V2) {
    p.iter().fold((V2::repeat(f64::INFINITY), V2::repeat(f64::NEG_INFINITY)), |(lo, hi), q| (lo.inf(q), hi.sup(q)))
}

fn check_size(
    file: &str,
    layer: &str,
    long: f64,
    short: f64,
    units: LengthUnit,
    from: UnitsFrom,
) -> Result<(), ImportError> {
    let plausible = |l: f64, w: f64| {
        (VEHICLE_LENGTH_M.0..=VEHICLE_LENGTH_M.1).contains(&l) && (VEHICLE_WIDTH_M.0..=VEHICLE_WIDTH_M.1).contains(&w)
    };
    if plausible(long, short) {
        return Ok(());
    }
    let per_unit = units.metres();
    let hint: Vec<String> = LengthUnit::ALL
        .into_iter()
        .filter(|u| *u != units && plausible(long / per_unit * u.metres(), short / per_unit * u.metres()))
        .map(|u| {
            format!(
                "in {} it would be {:.3} m × {:.3} m",
                u.name(),
                long / per_unit * u.metres(),
                short / per_unit * u.metres()
            )
        })
        .collect();
    let how = match from {
        UnitsFrom::Option => "as given",
        UnitsFrom::Insunits => "from $INSUNITS",
        UnitsFrom::Assumed => "assumed, the drawing has no $INSUNITS",
    };
    let mut msg = format!(
        "the outline is {long:.3} m × {short:.3} m with the unit {} ({how}): absurd for a vehicle \
         (expected {}–{} m long and {}–{} m wide)",
        units.name(),
        VEHICLE_LENGTH_M.0,
        VEHICLE_LENGTH_M.1,
        VEHICLE_WIDTH_M.0,
        VEHICLE_WIDTH_M.1
    );
    if hint.is_empty() {
        msg.push_str("; no length unit makes it plausible");
    } else {
        msg.push_str(&format!("; probably the wrong unit: {} (give the unit)", hint.join(", ")));
    }
    Err(ImportError { file: file.to_string(), place: format!("layer {layer}"), message: msg })
}

fn no_geometry(
    file: &str,
    opts: &ImportOptions,
    layer_names: &[String],
    geometry_layers: &BTreeMap<String, usize>,
) -> ImportError {
    let with: Vec<String> = geometry_layers.iter().map(|(l, n)| format!("{l} ({n})")).collect();
    let with = if with.is_empty() { "none".to_string() } else { with.join(", ") };
    if opts.layers.is_empty() {
        return ImportError {
            file: file.into(),
            place: String::new(),
            message:
                "the drawing has no LINE, ARC, CIRCLE, LWPOLYLINE, POLYLINE, SPLINE, ELLIPSE or INSERT in model space"
                    .into(),
        };
    }
    let missing: Vec<&String> =
        opts.layers.iter().filter(|l| !layer_names.iter().any(|n| n.eq_ignore_ascii_case(l))).collect();
    let place = format!("layer {}", opts.layers.join(", "));
    if !missing.is_empty() && missing.len() == opts.layers.len() {
        let names = if layer_names.is_empty() { "none".to_string() } else { layer_names.join(", ") };
        return ImportError {
            file: file.into(),
            place,
            message: format!("no such layer; the drawing's layers are: {names}; layers with outline geometry: {with}"),
        };
    }
    ImportError {
        file: file.into(),
        place,
        message: format!("the layer is empty: it has no outline geometry; layers with outline geometry: {with}"),
    }
}

/// The open chain whose ends are furthest apart from closing, described for the user.
fn gap_error(file: &str, open: &[&Chain], scale: f64) -> ImportError {
    let longest = open.iter().max_by(|a, b| a.length.total_cmp(&b.length));
    let message = match longest {
        None => "no closed outline".to_string(),
        Some(c) => {
            let (a, b) = (c.points[0] * scale, c.points[c.points.len() - 1] * scale);
            format!(
                "no closed outline: the longest chain ({} segments, {:.3} m long) does not close: it ends at \
                 ({:.4}, {:.4}) m and ({:.4}, {:.4}) m, a gap of {:.1} mm{}",
                c.pieces,
                c.length * scale,
                a.x,
                a.y,
                b.x,
                b.y,
                (a - b).norm() * 1000.0,
                if open.len() > 1 { format!(" ({} open chains in all)", open.len()) } else { String::new() }
            )
        }
    };
    let place = longest.map(|c| format!("layer {}", c.layer)).unwrap_or_default();
    ImportError { file: file.into(), place, message }
}

/// A 2D affine map `p ↦ m·p + t` (block inserts, object coordinate systems).
#[derive(Clone, Copy, Debug)]
struct Affine {
    m: [[f64; 2]; 2],
    t: V2,
}

impl Affine {
    const IDENTITY: Affine = Affine { m: [[1.0, 0.0], [0.0, 1.0]], t: V2::new(0.0, 0.0) };

    fn apply(&self, p: V2) -> V2 {
        V2::new(self.m[0][0] * p.x + self.m[0][1] * p.y, self.m[1][0] * p.x + self.m[1][1] * p.y) + self.t
    }

    /// `self ∘ o`: first `o`, then `self`.
    fn then(&self, o: &Affine) -> Affine {
        let a = &self.m;
        let b = &o.m;
        Affine {
            m: [
                [a[0][0] * b[0][0] + a[0][1] * b[1][0], a[0][0] * b[0][1] + a[0][1] * b[1][1]],
                [a[1][0] * b[0][0] + a[1][1] * b[1][0], a[1][0] * b[0][1] + a[1][1] * b[1][1]],
            ],
            t: self.apply(o.t),
        }
    }

    fn translate(t: V2) -> Affine {
        Affine { t, ..Affine::IDENTITY }
    }

    fn rotate_scale(angle_rad: f64, sx: f64, sy: f64) -> Affine {
        let (s, c) = angle_rad.sin_cos();
        Affine { m: [[c * sx, -s * sy], [s * sx, c * sy]], t: V2::zeros() }
    }

    /// Largest stretch of a unit vector, so that flattening tolerances survive scaling.
    fn max_scale(&self) -> f64 {
        let m = &self.m;
        let fro = m[0][0].powi(2) + m[0][1].powi(2) + m[1][0].powi(2) + m[1][1].powi(2);
        fro.sqrt().max(1e-12)
    }

    /// Object coordinate system of an entity with extrusion `n` (the DXF arbitrary-axis
    /// algorithm), as a map of its x, y to world x, y. `None` when the entity is not flat in plan.
    fn ocs(n: &Vector) -> Option<Affine> {
        let len = (n.x * n.x + n.y * n.y + n.z * n.z).sqrt();
        if !(len > 0.0) {
            return Some(Affine::IDENTITY);
        }
        let (nx, ny, nz) = (n.x / len, n.y / len, n.z / len);
        if nx.abs() > 1e-9 || ny.abs() > 1e-9 {
            return None;
        }
        // Arbitrary axis algorithm with N = ±z: Ax = Wy × N = (nz, 0, 0)·sign, Ay = N × Ax.
        let ax = V2::new(nz.signum(), 0.0);
        let ay = V2::new(0.0, 1.0);
        Some(Affine { m: [[ax.x, ay.x], [ax.y, ay.y]], t: V2::zeros() })
    }
}

/// One flattened entity: a polyline in world drawing units.
#[derive(Clone, Debug)]
struct Piece {
    points: Vec<V2>,
    closed: bool,
    layer: String,
}

struct Flattener<'a> {
    drawing: &'a Drawing,
    /// Flattening tolerance in drawing units.
    tol: f64,
    layers: Vec<String>,
    pieces: Vec<Piece>,
    read: BTreeMap<String, usize>,
    skipped: BTreeMap<(String, String), (usize, Vec<u64>)>,
    /// Handle of the model-space entity being flattened (for an entity of a block, its INSERT's),
    /// which every skip is of; 0 when the file does not write it.
    handle: u64,
    /// The handles the file writes (group 5 of its text).
    file_handles: std::collections::HashSet<u64>,
    /// Outline-geometry entities per layer, for messages about layers.
    geometry_layers: BTreeMap<String, usize>,
    points: usize,
    /// Entities flattened so far, counting each time an INSERT repeats one.
    visits: usize,
}

fn p2(p: &Point) -> V2 {
    V2::new(p.x, p.y)
}

fn type_name(e: &EntityType) -> String {
    let dbg = format!("{e:?}");
    dbg.split(['(', ' ', '{']).next().unwrap_or("entity").to_uppercase()
}

impl Flattener<'_> {
    fn skip(&mut self, what: &str, why: &str) {
        let (count, handles) = self.skipped.entry((what.to_string(), why.to_string())).or_default();
        *count += 1;
        if self.handle != 0 && handles.len() < SKIPPED_HANDLES && !handles.contains(&self.handle) {
            handles.push(self.handle);
        }
    }

    fn wanted(&self, layer: &str) -> bool {
        self.layers.is_empty() || self.layers.iter().any(|l| l.eq_ignore_ascii_case(layer))
    }

    fn push(&mut self, kind: &str, layer: &str, pts: Vec<V2>, closed: bool, xf: &Affine) {
        if pts.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
            self.skip(kind, "coordinates are not finite numbers");
            return;
        }
        let pts: Vec<V2> = pts.into_iter().map(|p| xf.apply(p)).collect();
        // The inserts' scales can take finite points beyond any drawing (or to infinity).
        if pts.iter().any(|p| !(p.x.abs() <= MAX_COORDINATE && p.y.abs() <= MAX_COORDINATE)) {
            self.skip(kind, "coordinates beyond 1e10 drawing units once inserted");
            return;
        }
        if pts.len() < 2 {
            self.skip(kind, "fewer than two points");
            return;
        }
        self.points += pts.len();
        *self.read.entry(kind.to_string()).or_default() += 1;
        self.pieces.push(Piece { points: pts, closed, layer: layer.to_string() });
    }

    /// Flattens `e` through `xf` (the transform of the inserts it sits in). `insert_layer` is the
    /// layer of the innermost insert: block entities on layer `0` take it, as in CAD programs.
    fn entity(&mut self, e: &Entity, xf: &Affine, insert_layer: Option<&str>, depth: usize, stack: &mut Vec<String>) {
        // Every visit counts, skipped or not: nested INSERTs of 2 × 2 arrays 16 deep repeat one
        // entity on another layer 4^16 times without adding a point.
        self.visits += 1;
        if self.points > MAX_POINTS || self.visits > MAX_ENTITY_VISITS {
            return;
        }
        if depth == 0 {
            self.handle = if self.file_handles.contains(&e.common.handle.0) { e.common.handle.0 } else { 0 };
        }
        if e.common.is_in_paper_space {
            self.skip(&type_name(&e.specific), "in paper space");
            return;
        }
        let layer = match insert_layer {
            Some(l) if e.common.layer == "0" => l.to_string(),
            _ => e.common.layer.clone(),
        };
        let geometric = matches!(
            e.specific,
            EntityType::Line(_)
                | EntityType::Arc(_)
                | EntityType::Circle(_)
                | EntityType::LwPolyline(_)
                | EntityType::Polyline(_)
                | EntityType::Spline(_)
                | EntityType::Ellipse(_)
                | EntityType::Insert(_)
        );
        if !geometric {
            self.skip(&type_name(&e.specific), "not outline geometry");
            return;
        }
        if !self.wanted(&layer) && !matches!(e.specific, EntityType::Insert(_)) {
            *self.geometry_layers.entry(layer).or_default() += 1;
            self.skip(&type_name(&e.specific), "on another layer");
            return;
        }
        let tol_of = |xf: &Affine, tol: f64| tol / xf.max_scale();
        match &e.specific {
            EntityType::Line(l) => {
                *self.geometry_layers.entry(layer.clone()).or_default() += 1;
                self.push("LINE", &layer, vec![p2(&l.p1), p2(&l.p2)], false, xf);
            }
            EntityType::Arc(a) => {
                *self.geometry_layers.entry(layer.clone()).or_default() += 1;
                let Some(o) = Affine::ocs(&a.normal) else { return self.skip("ARC", "not in the plan (XY) plane") };
                let s = a.start_angle.to_radians();
                let Some(sweep) = ccw_sweep(s, a.end_angle.to_radians()) else {
                    return self.skip("ARC", "angles are not finite numbers of plausible size");
                };
                let pts = arc_points(p2(&a.center), a.radius, s, sweep, tol_of(xf, self.tol));
                self.push("ARC", &layer, pts, false, &xf.then(&o));
            }
            EntityType::Circle(c) => {
                *self.geometry_layers.entry(layer.clone()).or_default() += 1;
                let Some(o) = Affine::ocs(&c.normal) else { return self.skip("CIRCLE", "not in the plan (XY) plane") };
                let mut pts = arc_points(p2(&c.center), c.radius, 0.0, std::f64::consts::TAU, tol_of(xf, self.tol));
                pts.pop();
                self.push("CIRCLE", &layer, pts, true, &xf.then(&o));
            }
            EntityType::LwPolyline(p) => {
                *self.geometry_layers.entry(layer.clone()).or_default() += 1;
                let Some(o) = Affine::ocs(&p.extrusion_direction) else {
                    return self.skip("LWPOLYLINE", "not in the plan (XY) plane");
                };
                let v: Vec<(V2, f64)> = p.vertices.iter().map(|v| (V2::new(v.x, v.y), v.bulge)).collect();
                let (pts, closed) = bulge_polyline(&v, p.is_closed(), tol_of(xf, self.tol));
                self.push("LWPOLYLINE", &layer, pts, closed, &xf.then(&o));
            }
            EntityType::Polyline(p) => {
                *self.geometry_layers.entry(layer.clone()).or_default() += 1;
                if p.is_3d_polygon_mesh() || p.is_polyface_mesh() {
                    return self.skip("POLYLINE", "a mesh, not an outline");
                }
                // A 3D polyline is in world coordinates; a 2D one in its object coordinate system.
                let o = if p.is_3d_polyline() { Some(Affine::IDENTITY) } else { Affine::ocs(&p.normal) };
                let Some(o) = o else { return self.skip("POLYLINE", "not in the plan (XY) plane") };
                // Spline-fit polylines carry their frame (flag 16) besides the fitted vertices.
                let v: Vec<(V2, f64)> =
                    p.vertices().filter(|v| v.flags & 16 == 0).map(|v| (p2(&v.location), v.bulge)).collect();
                let (pts, closed) = bulge_polyline(&v, p.is_closed(), tol_of(xf, self.tol));
                self.push("POLYLINE", &layer, pts, closed, &xf.then(&o));
            }
            EntityType::Spline(s) => {
                *self.geometry_layers.entry(layer.clone()).or_default() += 1;
                match spline_points(s, tol_of(xf, self.tol)) {
                    Ok(pts) => self.push("SPLINE", &layer, pts, false, xf),
                    Err(why) => self.skip("SPLINE", why),
                }
            }
            EntityType::Ellipse(el) => {
                *self.geometry_layers.entry(layer.clone()).or_default() += 1;
                match ellipse_points(el, tol_of(xf, self.tol)) {
                    Ok((pts, closed)) => self.push("ELLIPSE", &layer, pts, closed, xf),
                    Err(why) => self.skip("ELLIPSE", why),
                }
            }
            EntityType::Insert(ins) => {
                if depth >= MAX_INSERT_DEPTH {
                    return self.skip("INSERT", "nested more than 16 deep");
                }
                if stack.iter().any(|n| n.eq_ignore_ascii_case(&ins.name)) {
                    return self.skip("INSERT", "a block that inserts itself");
                }
                let Some(block) = self.drawing.blocks().find(|b| b.name.eq_ignore_ascii_case(&ins.name)) else {
                    return self.skip("INSERT", "its block is not in the drawing");
                };
                let Some(o) = Affine::ocs(&ins.extrusion_direction) else {
                    return self.skip("INSERT", "not in the plan (XY) plane");
                };
                let (sx, sy) = (ins.x_scale_factor, ins.y_scale_factor);
                if !(sx.is_finite() && sy.is_finite() && sx != 0.0 && sy != 0.0) {
                    return self.skip("INSERT", "zero or invalid scale");
                }
                *self.read.entry("INSERT".into()).or_default() += 1;
                let cols = ins.column_count.max(1) as usize;
                let rows = ins.row_count.max(1) as usize;
                if cols * rows > 10_000 {
                    return self.skip("INSERT", "an array of more than 10000 copies");
                }
                let base = Affine::translate(-p2(&block.base_point));
                let scale = Affine::rotate_scale(0.0, sx, sy);
                let rot = Affine::rotate_scale(ins.rotation.to_radians(), 1.0, 1.0);
                stack.push(ins.name.clone());
                for r in 0..rows {
                    for c in 0..cols {
                        let cell =
                            Affine::translate(V2::new(c as f64 * ins.column_spacing, r as f64 * ins.row_spacing));
                        let local =
                            Affine::translate(p2(&ins.location)).then(&rot).then(&cell).then(&scale).then(&base);
                        let full = xf.then(&o).then(&local);
                        for be in &block.entities {
                            self.entity(be, &full, Some(&layer), depth + 1, stack);
                        }
                    }
                }
                stack.pop();
            }
            _ => {}
        }
    }
}

/// Largest angle or ellipse parameter an arc may start or end at, in radians: a drawing's angles
/// lie within a turn or a few; beyond this a file is damaged, and no sweep can be read from it.
const MAX_ANGLE_RAD: f64 = 1e6;

/// The counter-clockwise sweep from `s` to `t` (radians), in (0, 2π], as a DXF arc or ellipse
/// runs from its start to its end. Angles are directions, so ends that are not within a turn
/// after the start count modulo a turn, and ends that meet (to 1e-9 rad) a full turn: an end
/// written as the start plus 2π, or 1080 degrees from 0. `None` for angles that are not finite
/// or beyond [`MAX_ANGLE_RAD`] (adding turns in a loop, as this did before, never ended on a
/// start of 1e20: adding 2π to it changes nothing).
fn ccw_sweep(s: f64, t: f64) -> Option<f64> {
    use std::f64::consts::TAU;
    if !(s.abs() <= MAX_ANGLE_RAD && t.abs() <= MAX_ANGLE_RAD) {
        return None;
    }
    let d = t - s;
    if d > 0.0 && d <= TAU {
        return Some(d);
    }
    let r = d.rem_euclid(TAU);
    Some(if (1e-9..=TAU - 1e-9).contains(&r) { r } else { TAU })
}

/// Points of a circular arc from angle `start` sweeping `sweep` (radians, signed), both ends included.
fn arc_points(c: V2, r: f64, start: f64, sweep: f64, tol: f64) -> Vec<V2> {
    let n = segments(r.abs(), sweep.abs(), tol);
    (0..=n).map(|i| c + V2::from_polar(r.abs(), start + sweep * i as f64 / n as f64)).collect()
}

trait Polar {
    fn from_polar(r: f64, a: f64) -> V2;
}

impl Polar for V2 {
    fn from_polar(r: f64, a: f64) -> V2 {
        let (s, c) = a.sin_cos();
        V2::new(r * c, r * s)
    }
}

/// Chords for an arc of radius `r` and sweep `sweep` so that none strays more than `tol` from it:
/// the sagitta of a chord spanning the angle `h` is `r(1 − cos(h/2)) ≤ r h²/8`.
fn segments(r: f64, sweep: f64, tol: f64) -> usize {
    if !(r > 0.0 && sweep > 0.0) {
        return 1;
    }
    let h = (8.0 * tol / r).sqrt().min(std::f64::consts::FRAC_PI_4);
    ((sweep / h).ceil() as usize).clamp(1, 100_000)
}

/// A polyline with bulges (`tan(θ/4)` of the arc to the next vertex), flattened. Returns the
/// points and whether the polyline closes on itself.
fn bulge_polyline(v: &[(V2, f64)], closed: bool, tol: f64) -> (Vec<V2>, bool) {
    let n = v.len();
    let mut out: Vec<V2> = Vec::new();
    if n == 0 {
        return (out, closed);
    }
    let last = if closed { n } else { n - 1 };
    out.push(v[0].0);
    for i in 0..last {
        let (p, b) = v[i];
        let q = v[(i + 1) % n].0;
        if b.abs() > 1e-12 && b.is_finite() && (q - p).norm() > 0.0 {
            let theta = 4.0 * b.atan();
            let d = q - p;
            let c = d.norm();
            let h = 0.5 * c / (0.5 * theta).tan();
            let centre = 0.5 * (p + q) + V2::new(-d.y, d.x) / c * h;
            let r = (p - centre).norm();
            let a0 = (p.y - centre.y).atan2(p.x - centre.x);
            let arc = arc_points(centre, r, a0, theta, tol);
            out.extend_from_slice(&arc[1..arc.len() - 1]);
        }
        out.push(q);
    }
    if closed {
        out.pop();
    }
    (out, closed)
}

/// An ellipse or elliptical arc. The minor axis is the major axis turned by +90° about the
/// extrusion, so an ellipse seen from below (extrusion −z) runs clockwise in plan.
fn ellipse_points(el: &dxf::entities::Ellipse, tol: f64) -> Result<(Vec<V2>, bool), &'static str> {
    let n = &el.normal;
    if n.x.abs() > 1e-9 || n.y.abs() > 1e-9 {
        return Err("not in the plan (XY) plane");
    }
    let major = V2::new(el.major_axis.x, el.major_axis.y);
    let a = major.norm();
    let ratio = el.minor_axis_ratio;
    if !(a > 0.0 && ratio > 0.0 && ratio <= 1.0 + 1e-9) {
        return Err("degenerate axes");
    }
    let minor = V2::new(-major.y, major.x) * ratio * if n.z < 0.0 { -1.0 } else { 1.0 };
    let s = el.start_parameter;
    let Some(sweep) = ccw_sweep(s, el.end_parameter) else {
        return Err("parameters are not finite numbers of plausible size");
    };
    let full = (sweep - std::f64::consts::TAU).abs() < 1e-9;
    let sweep = if full { std::f64::consts::TAU } else { sweep };
    // |C''| ≤ a, so a parameter step h keeps the chord within a·h²/8 of the curve.
    let m = segments(a, sweep, tol);
    let c = p2(&el.center);
    let mut pts: Vec<V2> = (0..=m)
        .map(|i| {
            let u = s + sweep * i as f64 / m as f64;
            c + major * u.cos() + minor * u.sin()
        })
        .collect();
    if full {
        pts.pop();
    }
    Ok((pts, full))
}

/// A SPLINE evaluated as the NURBS curve its knots, control points and weights define (de Boor),
/// refined until every chord is within `tol` of the curve. Written here because the curve is a
/// dozen lines of de Boor and the NURBS crates bring a 3D modelling kernel with them.
fn spline_points(s: &dxf::entities::Spline, tol: f64) -> Result<Vec<V2>, &'static str> {
    let p = usize::try_from(s.degree_of_curve).map_err(|_| "negative degree")?;
    let ctrl: Vec<V2> = s.control_points.iter().map(p2).collect();
    if ctrl.is_empty() {
        return Err("only fit points, no control points (export the spline with its control points)");
    }
    if !(1..=11).contains(&p) {
        return Err("degree outside 1–11");
    }
    let k = &s.knot_values;
    if k.len() != ctrl.len() + p + 1 {
        return Err("knot count does not match the control points and degree");
    }
    if k.windows(2).any(|w| !(w[1] >= w[0])) || k.iter().any(|x| !x.is_finite()) {
        return Err("knots are not a non-decreasing sequence of numbers");
    }
    let w: Vec<f64> = if s.weight_values.is_empty() { vec![1.0; ctrl.len()] } else { s.weight_values.clone() };
    if w.len() != ctrl.len() || w.iter().any(|x| !(*x > 0.0 && x.is_finite())) {
        return Err("weights do not match the control points or are not positive");
    }
    let (u0, u1) = (k[p], k[ctrl.len()]);
    if !(u1 > u0) {
        return Err("empty parameter range");
    }
    let curve = Nurbs { p, k, ctrl: &ctrl, w: &w };
    let mut out = vec![curve.at(u0)];
    let spans: Vec<(f64, f64)> = k[p..=ctrl.len()].windows(2).filter(|s| s[1] > s[0]).map(|s| (s[0], s[1])).collect();
    for (a, b) in spans {
        // Four samples per knot span, each refined by halving until its chord fits the curve.
        let m = 4;
        for i in 0..m {
            let (ua, ub) = (a + (b - a) * i as f64 / m as f64, a + (b - a) * (i + 1) as f64 / m as f64);
            curve.refine(ua, ub, *out.last().unwrap_or(&ctrl[0]), tol, 0, &mut out);
        }
    }
    Ok(out)
}

struct Nurbs<'a> {
    p: usize,
    k: &'a [f64],
    ctrl: &'a [V2],
    w: &'a [f64],
}

impl Nurbs<'_> {
    fn at(&self, u: f64) -> V2 {
        let (p, k) = (self.p, self.k);
        let n = self.ctrl.len();
        // Knot span index: the last span with k[s] <= u < k[s+1], clamped to the domain.
        let mut s = p;
        while s + 1 < n && k[s + 1] <= u {
            s += 1;
        }
        let mut d: Vec<(V2, f64)> =
            (0..=p).map(|j| (self.ctrl[s - p + j] * self.w[s - p + j], self.w[s - p + j])).collect();
        for r in 1..=p {
            for j in (r..=p).rev() {
                let i = s - p + j;
                let den = k[i + p + 1 - r] - k[i];
                let a = if den > 0.0 { (u - k[i]) / den } else { 0.0 };
                d[j] = (d[j - 1].0 * (1.0 - a) + d[j].0 * a, d[j - 1].1 * (1.0 - a) + d[j].1 * a);
            }
        }
        d[p].0 / d[p].1
    }

    /// Appends the curve from `ua` (already in `out` as `pa`) to `ub`.
    fn refine(&self, ua: f64, ub: f64, pa: V2, tol: f64, depth: usize, out: &mut Vec<V2>) {
        let pb = self.at(ub);
        let um = 0.5 * (ua + ub);
        let pm = self.at(um);
        let q1 = self.at(0.5 * (ua + um));
        let q3 = self.at(0.5 * (um + ub));
        let off = |q: V2| distance_to_segment(q, pa, pb);
        // Within the points' budget: a spline of thousands of zigzag spans would otherwise refine
        // each to 2^16 points before the budget is checked after it.
        if depth < 16 && out.len() <= MAX_POINTS && (off(pm) > tol || off(q1) > tol || off(q3) > tol) {
            self.refine(ua, um, pa, tol, depth + 1, out);
            self.refine(um, ub, pm, tol, depth + 1, out);
        } else {
            out.push(pb);
        }
    }
}

fn distance_to_segment(q: V2, a: V2, b: V2) -> f64 {
    let d = b - a;
    let l2 = d.norm_squared();
    if l2 == 0.0 {
        return (q - a).norm();
    }
    let t = ((q - a).dot(&d) / l2).clamp(0.0, 1.0);
    (q - (a + d * t)).norm()
}

/// Polylines joined end to end.
#[derive(Clone, Debug)]
struct Chain {
    points: Vec<V2>,
    closed: bool,
    layer: String,
    pieces: usize,
    length: f64,
}

/// Joins pieces whose ends lie within `tol` into chains: ends are clustered on a grid of cell
/// `tol`; a cluster where exactly two ends meet continues a chain, any other count ends it.
fn chain(pieces: &[Piece], tol: f64) -> Vec<Chain> {
    let mut out = Vec::new();
    let length = |p: &[V2]| p.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>();
    let mut open: Vec<&Piece> = Vec::new();
    for p in pieces {
        let first = p.points[0];
        let last = p.points[p.points.len() - 1];
        if p.closed || (p.points.len() > 2 && (first - last).norm() <= tol) {
            let mut pts = p.points.clone();
            if !p.closed {
                pts.pop();
            }
            let len = length(&pts);
            out.push(Chain { points: pts, closed: true, layer: p.layer.clone(), pieces: 1, length: len });
        } else if (first - last).norm() > 0.0 || p.points.len() > 2 {
            open.push(p);
        }
    }
    // Duplicate pieces (the same segment drawn twice) would make every end a junction of three.
    // A duplicate has an end within `tol` of this piece's first point, so only the pieces with an
    // end in the grid cells around it are compared (comparing each with every other took hours
    // on an exploded drawing of half a million lines).
    let mut unique: Vec<&Piece> = Vec::new();
    let mut by_cell: BTreeMap<(i64, i64), Vec<usize>> = BTreeMap::new();
    for p in open {
        let (cx, cy) = grid_cell(p.points[0], tol);
        let near = (-1..=1).flat_map(|dx| (-1..=1).map(move |dy| (cx.saturating_add(dx), cy.saturating_add(dy))));
        let close = |(x, y): (&V2, &V2)| (x - y).norm() <= tol;
        let dup = near.filter_map(|c| by_cell.get(&c)).flatten().any(|&k| {
            let q = &unique[k].points;
            q.len() == p.points.len()
                && (p.points.iter().zip(q).all(close) || p.points.iter().zip(q.iter().rev()).all(close))
        });
        if !dup {
            for end in [p.points[0], p.points[p.points.len() - 1]] {
                let v = by_cell.entry(grid_cell(end, tol)).or_default();
                if v.last() != Some(&unique.len()) {
                    v.push(unique.len());
                }
            }
            unique.push(p);
        }
    }
    let ends: Vec<V2> = unique.iter().flat_map(|p| [p.points[0], p.points[p.points.len() - 1]]).collect();
    let cluster = cluster_points(&ends, tol);
    let mut members: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (i, c) in cluster.iter().enumerate() {
        members.entry(*c).or_default().push(i);
    }
    let mut used = vec![false; unique.len()];
    // The other end of the piece through end `e`, and the end that continues from its cluster.
    let next_end = |e: usize, members: &BTreeMap<usize, Vec<usize>>| -> Option<usize> {
        let m = &members[&cluster[e]];
        if m.len() == 2 { m.iter().copied().find(|x| *x != e) } else { None }
    };
    for start in 0..unique.len() {
        if used[start] {
            continue;
        }
        // Walk backwards first to the start of an open chain (or round a loop).
        let mut e = 2 * start; // entering `start` at its first point
        let mut guard = 0;
        while let Some(prev_end) = next_end(e, &members) {
            let prev_piece = prev_end / 2;
            if prev_piece == start || guard > unique.len() {
                break;
            }
            e = prev_end ^ 1;
            guard += 1;
        }
        // Now walk forward from end `e` (the piece's entry end).
        let mut pts: Vec<V2> = Vec::new();
        let mut layer = String::new();
        let mut count = 0;
        let mut closed = false;
        loop {
            let piece = e / 2;
            if used[piece] {
                closed = true;
                break;
            }
            used[piece] = true;
            count += 1;
            let p = unique[piece];
            if layer.is_empty() {
                layer = p.layer.clone();
            }
            let seq: Vec<V2> = if e % 2 == 0 { p.points.clone() } else { p.points.iter().rev().copied().collect() };
            let skip = usize::from(!pts.is_empty());
            pts.extend_from_slice(&seq[skip..]);
            let exit = e ^ 1;
            match next_end(exit, &members) {
                Some(n) => e = n,
                None => break,
            }
        }
        if closed && pts.len() > 1 {
            pts.pop();
        }
        let closed = closed && pts.len() >= 3;
        let len = length(&pts);
        out.push(Chain { points: pts, closed, layer, pieces: count, length: len });
    }
    out
}

/// The cell of a grid of `tol`-sized squares that `p` lies in: points within `tol` of each other
/// lie in the same or neighbouring cells. (The casts saturate for coordinates beyond the integers,
/// and neighbours are taken with saturating steps.)
fn grid_cell(p: V2, tol: f64) -> (i64, i64) {
    ((p.x / tol).floor() as i64, (p.y / tol).floor() as i64)
}

/// Cluster index of each point: points within `tol` of each other (transitively) share one.
fn cluster_points(pts: &[V2], tol: f64) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..pts.len()).collect();
    fn find(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let mut grid: BTreeMap<(i64, i64), Vec<usize>> = BTreeMap::new();
    for (i, p) in pts.iter().enumerate() {
        grid.entry(grid_cell(*p, tol)).or_default().push(i);
    }
    for (i, p) in pts.iter().enumerate() {
        let (cx, cy) = grid_cell(*p, tol);
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(js) = grid.get(&(cx.saturating_add(dx), cy.saturating_add(dy))) {
                    for &j in js {
                        if j != i && (pts[j] - p).norm() <= tol {
                            let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                            if a != b {
                                parent[a.max(b)] = a.min(b);
                            }
                        }
                    }
                }
            }
        }
    }
    (0..pts.len()).map(|i| find(&mut parent, i)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bulge_of_one_is_a_half_circle() {
        let (pts, _) = bulge_polyline(&[(V2::new(0.0, 0.0), 1.0), (V2::new(2.0, 0.0), 0.0)], false, 1e-4);
        // Positive bulge runs counter-clockwise: from (0,0) to (2,0) round the centre (1,0) below.
        for p in &pts {
            assert!(((p - V2::new(1.0, 0.0)).norm() - 1.0).abs() < 1e-12);
            assert!(p.y <= 1e-12);
        }
        assert!(pts.iter().any(|p| (p - V2::new(1.0, -1.0)).norm() < 0.01));
    }

    /// The sweep from start to end, counter-clockwise, for every way the two can lie.
    #[test]
    fn sweeps_run_counter_clockwise_within_one_turn() {
        use std::f64::consts::{PI, TAU};
        let close = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-12);
        assert!(close(ccw_sweep(0.0, 0.5 * PI), 0.5 * PI));
        assert!(close(ccw_sweep(0.5 * PI, 0.0), 1.5 * PI));
        assert!(close(ccw_sweep(1.0, 1.0), TAU));
        assert!(close(ccw_sweep(0.0, TAU), TAU));
        assert!(close(ccw_sweep(0.0, 3.0 * TAU + 0.1), 0.1));
        assert!(close(ccw_sweep(0.1, 0.1 + TAU + 1e-15), TAU));
        assert!(close(ccw_sweep(-3.0 * TAU, 0.25), 0.25));
        assert!(close(ccw_sweep(5.0, -2.0 * TAU + 4.0), TAU - 1.0));
        for (s, t) in [(1e20, 0.0), (0.0, -1e20), (f64::NAN, 0.0), (0.0, f64::INFINITY)] {
            assert_eq!(ccw_sweep(s, t), None, "{s} to {t}");
        }
    }

    #[test]
    fn chords_stay_within_tolerance() {
        let r = 0.35;
        let pts = arc_points(V2::zeros(), r, 0.0, 1.5, 1e-4);
        for w in pts.windows(2) {
            let mid = 0.5 * (w[0] + w[1]);
            assert!(r - mid.norm() <= 1e-4 + 1e-15, "sagitta {}", r - mid.norm());
        }
    }

    #[test]
    fn chaining_joins_reversed_and_shuffled_segments() {
        let sq = [V2::new(0.0, 0.0), V2::new(1.0, 0.0), V2::new(1.0, 1.0), V2::new(0.0, 1.0)];
        let piece = |a: V2, b: V2| Piece { points: vec![a, b], closed: false, layer: "L".into() };
        let pieces = vec![
            piece(sq[2], sq[1]),
            piece(sq[0], sq[1] + V2::new(1e-5, 0.0)),
            piece(sq[3], sq[0]),
            piece(sq[2], sq[3]),
            piece(sq[3], sq[0]), // drawn twice
        ];
        let c = chain(&pieces, 1e-4);
        assert_eq!(c.len(), 1);
        assert!(c[0].closed);
        assert_eq!(c[0].points.len(), 4);
        assert!((signed_area(&c[0].points).abs() - 1.0).abs() < 1e-4);
    }

    /// Duplicates are found through the grid of ends: across a cell's edge, reversed, and only
    /// when every point matches (a piece sharing its ends with another but not its middle stays).
    #[test]
    fn duplicates_are_found_across_grid_cells() {
        let tol = 1e-3;
        let piece = |pts: &[V2]| Piece { points: pts.to_vec(), closed: false, layer: "L".into() };
        let (a, b, c) = (V2::new(0.9999999, 0.0), V2::new(1.0, 0.5), V2::new(0.0, 1.0));
        let shifted = |p: V2| p + V2::new(2e-7, 0.0); // from cell 999 into cell 1000
        let pieces = vec![
            piece(&[a, b]),
            piece(&[b, c]),
            piece(&[c, a]),
            piece(&[shifted(a), shifted(b)]),
            piece(&[shifted(b), shifted(a)]),
            piece(&[c, V2::new(0.5, 0.6), a]),
        ];
        let c = chain(&pieces, tol);
        // The two copies of a–b are dropped; the bent c–a is not a copy of the straight one, so
        // the ends at c and a are junctions of three and nothing closes.
        assert_eq!(c.iter().map(|c| c.pieces).sum::<usize>(), 4, "{c:?}");
        let without_bent = chain(&pieces[..5], tol);
        assert_eq!(without_bent.len(), 1);
        assert!(without_bent[0].closed && without_bent[0].pieces == 3, "{without_bent:?}");
    }

    #[test]
    fn an_open_chain_is_reported_with_its_gap() {
        let piece = |a: V2, b: V2| Piece { points: vec![a, b], closed: false, layer: "BODY".into() };
        let pieces =
            vec![piece(V2::new(0.0, 0.0), V2::new(4000.0, 0.0)), piece(V2::new(4000.0, 0.0), V2::new(4000.0, 1800.0))];
        let c = chain(&pieces, 0.5);
        assert_eq!(c.len(), 1);
        assert!(!c[0].closed);
        let open: Vec<&Chain> = c.iter().collect();
        let e = gap_error("car.dxf", &open, 1e-3);
        assert_eq!(e.place, "layer BODY");
        assert!(e.message.contains("gap of 4386.3 mm"), "{}", e.message);
    }
}
