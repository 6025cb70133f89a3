//! DXF import against drawings from other writers: ezdxf-generated drawings of known shapes in
//! R12, R2000 and R2018 (made by `tests/fixtures/dxf/generate.py` in the test set-up), committed
//! drawings from other CAD programs, the round trip through our own export, and bad input.

use std::path::{Path, PathBuf};

use nalgebra::Vector2;
use recontour_vehicles::dxf_import::{ImportOptions, LengthUnit, UnitsFrom, import};
use recontour_vehicles::{Library, dxf_export, outline};
use serde::Deserialize;

type V2 = Vector2<f64>;

fn fixtures() -> PathBuf {
    let dir = std::env::var_os("RECONTOUR_DXF_FIXTURES")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target/dxf-fixtures"));
    assert!(
        dir.join("expected.json").is_file(),
        "the ezdxf drawings are missing from {}: scripts/test.sh makes them \
         (or run scripts/dxf-fixtures.sh)",
        dir.display()
    );
    dir
}

fn third_party(name: &str) -> Vec<u8> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/dxf/third-party").join(name);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Distance from `q` to the closed polyline `p`.
fn distance_to(q: V2, p: &[V2]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            let d = b - a;
            let t = if d.norm_squared() > 0.0 { ((q - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
            (q - (a + d * t)).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Symmetric Hausdorff distance between two closed polylines (points of each against the other).
fn hausdorff(a: &[V2], b: &[V2]) -> f64 {
    let ab = a.iter().map(|q| distance_to(*q, b)).fold(0.0, f64::max);
    let ba = b.iter().map(|q| distance_to(*q, a)).fold(0.0, f64::max);
    ab.max(ba)
}

fn area(p: &[V2]) -> f64 {
    recontour_engine::geometry::signed_area(p)
}

#[derive(Deserialize)]
struct Expected {
    generator: String,
    files: Vec<ExpectedFile>,
}

#[derive(Deserialize)]
struct ExpectedFile {
    file: String,
    version: String,
    entities: Vec<String>,
    layer: String,
    units: String,
    note: String,
    expected_m: Vec<[f64; 2]>,
    area_m2: f64,
}

#[test]
fn ezdxf_drawings_of_every_entity_type_and_version_match_their_shapes_within_1_mm() {
    let dir = fixtures();
    let e: Expected = serde_json::from_str(&std::fs::read_to_string(dir.join("expected.json")).expect("readable"))
        .expect("expected.json");
    let mut versions_of: std::collections::BTreeMap<String, std::collections::BTreeSet<String>> = Default::default();
    for f in &e.files {
        let bytes = std::fs::read(dir.join(&f.file)).expect("drawing");
        // R12 has no $INSUNITS: give the unit, as a user would.
        let units = (f.version == "R12").then(|| f.units.parse::<LengthUnit>().expect("unit"));
        let opts = ImportOptions { layers: vec![f.layer.clone()], units, ..ImportOptions::default() };
        let imp = import(&bytes, &f.file, &opts).unwrap_or_else(|err| panic!("{} ({}): {err}", f.file, f.note));
        let expected: Vec<V2> = f.expected_m.iter().map(|p| V2::new(p[0], p[1])).collect();
        let got = imp.points();
        let d = hausdorff(&got, &expected);
        let da = (area(&got) - f.area_m2) / f.area_m2;
        println!(
            "{:<26} {:<6} {:<30} Hausdorff {:.3} mm, area {:+.4} %, {} points",
            f.file,
            f.version,
            f.entities.join("+"),
            d * 1000.0,
            da * 100.0,
            got.len()
        );
        assert!(d <= 1e-3, "{} ({}): the outline is {:.3} mm from the shape", f.file, f.note, d * 1000.0);
        assert!(da.abs() < 1e-3, "{}: area off by {:.4} %", f.file, da * 100.0);
        assert_eq!(imp.units.name(), f.units, "{}: unit", f.file);
        if f.version != "R12" {
            assert_eq!(imp.units_from, UnitsFrom::Insunits, "{}: the unit comes from $INSUNITS", f.file);
        }
        for ent in &f.entities {
            versions_of.entry(ent.clone()).or_default().insert(f.version.clone());
        }
    }
    println!("generator: {}", e.generator);
    // Every entity type of the issue, in every version where it exists.
    for (ent, want) in [
        ("LINE", &["R12", "R2000", "R2018"][..]),
        ("ARC", &["R12", "R2000", "R2018"]),
        ("CIRCLE", &["R12", "R2000", "R2018"]),
        ("POLYLINE", &["R12", "R2000", "R2018"]),
        ("INSERT", &["R12", "R2000", "R2018"]),
        ("LWPOLYLINE", &["R2000", "R2018"]),
        ("SPLINE", &["R2000", "R2018"]),
        ("ELLIPSE", &["R2000", "R2018"]),
    ] {
        let have = versions_of.get(ent).cloned().unwrap_or_default();
        for v in want {
            assert!(have.contains(*v), "{ent} is not tested in {v}");
        }
    }
}

/// Imports a third-party drawing at its own (small) scale, flattening finely enough for it.
fn import_part(name: &str, layer: Option<&str>) -> recontour_vehicles::dxf_import::Imported {
    let opts = ImportOptions {
        layers: layer.map(|l| vec![l.to_string()]).unwrap_or_default(),
        check_vehicle_size: false,
        flatten_tolerance_m: 2e-6,
        join_tolerance_m: 1e-5,
        ..ImportOptions::default()
    };
    import(&third_party(name), name, &opts).unwrap_or_else(|e| panic!("{e}"))
}

/// Lowest and highest corner of the outline, in drawing units.
fn bbox(i: &recontour_vehicles::dxf_import::Imported) -> [f64; 4] {
    let (lo, hi) = outline::extents(&i.points());
    let k = i.units.metres();
    [lo.x / k, lo.y / k, hi.x / k, hi.y / k]
}

fn assert_bbox(name: &str, got: [f64; 4], want: [f64; 4], tol: f64) {
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= tol, "{name}: extents {got:?}, expected {want:?}");
    }
}

#[test]
fn drawings_from_other_cad_programs() {
    // QCAD (dxflib), R2000, mm: the 40 mm square plate of four LINEs, with its holes inside.
    let i = import_part("qcad_fan_plate_ac1015.dxf", Some("plate"));
    assert_bbox("qcad plate", bbox(&i), [-20.0, -20.0, 20.0, 20.0], 1e-9);
    assert!((i.area_m2 - 1600e-6).abs() < 1e-12, "plate area {}", i.area_m2);
    assert_eq!(i.points().len(), 4, "a square of four lines stays four corners");
    assert_eq!(i.inner_loops, 8, "four corner holes, three spokes and the centre hole");
    let dims = i.skipped.iter().find(|s| s.entity.contains("DIMENSION")).expect("dimensions are reported as skipped");
    // Each named by its handle, as the file writes it after the entity's name (group 5).
    let text = String::from_utf8_lossy(&third_party("qcad_fan_plate_ac1015.dxf")).replace("\r\n", "\n");
    assert_eq!(dims.handles.len(), dims.count.min(recontour_vehicles::dxf_import::SKIPPED_HANDLES), "{dims:?}");
    for h in &dims.handles {
        assert!(text.contains(&format!("\nDIMENSION\n  5\n{h}\n")), "handle {h} is a DIMENSION's in the file");
    }
    // The same drawing's fan body: eight ARCs chained; its exact outline is the circle of radius
    // 20 cut by the square, so every point lies within the square and at radius 18–20.83.
    let i = import_part("qcad_fan_plate_ac1015.dxf", Some("body"));
    assert_bbox("qcad body", bbox(&i), [-20.0, -20.0, 20.0, 20.0], 1e-3);
    assert_eq!(i.entities_read.get("ARC"), Some(&8));

    // AutoCAD saved as R12: LINE and ARC with mirrored object coordinate systems, an R12 POLYLINE
    // and nested anonymous blocks; without OCS handling the corner arcs would not meet the lines.
    let i = import_part("autocad_r12_plate_ocs_ac1009.dxf", None);
    assert_bbox("autocad r12", bbox(&i), [-178.8542, -211.9086, 105.1458, -3.9086], 1e-4);
    assert_eq!(i.loops_found, 15);
    assert_eq!(i.units_from, UnitsFrom::Assumed);
    assert!(i.entities_read.get("INSERT").is_some_and(|n| *n >= 1));

    // ArchiCAD (ODA), R2004, inches: the outline is a bulged LWPOLYLINE inside a block whose base
    // point differs from its insertion point.
    let i = import_part("archicad_cnc_slab_ac1018.dxf", Some("Cutout"));
    assert_eq!(i.units, LengthUnit::In);
    assert_bbox("archicad", bbox(&i), [2911.6111, 3180.3876, 2930.4307, 3187.7532], 2e-3);

    // LibreCAD, R2007: a nested INSERT with a 14-row array of holes (and a z scale of 0).
    let i = import_part("librecad_arrayed_holes_ac1021.dxf", None);
    assert_bbox("librecad", bbox(&i), [-11.8463, -13.4483, -9.9939, -6.1983], 1e-4);
    assert_eq!(i.inner_loops, 14, "the array's 14 holes");

    // Rhino (ODA), R2004: one closed rational quadratic SPLINE that is an exact circle of radius 0.756 in.
    let i = import_part("rhino_squircle_spline_ac1018.dxf", None);
    let r = 0.756 * 0.0254;
    for p in i.points() {
        assert!((p.norm() - r).abs() < 1e-6, "point at radius {} in, not 0.756", p.norm() / 0.0254);
    }

    // BricsCAD, R2018: forty separate parts; the largest (a full ELLIPSE 365 × 160 mm) is taken and
    // the others reported.
    let i = import_part("bricscad_forms_ac1032.dxf", None);
    assert_bbox("bricscad forms", bbox(&i), [200.0, -1015.0, 565.0, -855.0], 5e-3);
    assert_eq!(i.other_loops, 39);
    assert!(i.warnings.iter().any(|w| w.contains("outside")));

    // BricsCAD, R2018, metres: loose LINEs and ARCs with branches and dangling pieces.
    let i = import_part("bricscad_line_arc_loops_ac1032.dxf", None);
    assert_bbox("bricscad loops", bbox(&i), [119.5081, 134.4911, 169.7885, 251.7049], 1e-4);
    assert!(i.open_chains > 0);

    // AutoCAD, R2018, inches: one outline chained from three LWPOLYLINEs, an ARC, a SPLINE and an
    // elliptical arc, and the same shape as one 1301-vertex LWPOLYLINE beside it. The two must agree.
    let i = import_part("autocad_mixed_boundary_ac1032.dxf", None);
    assert_bbox("autocad mixed", bbox(&i), [15.9462, 13.0702, 70.7959, 43.9709], 1e-3);
    for k in ["LWPOLYLINE", "ARC", "SPLINE", "ELLIPSE"] {
        assert!(i.entities_read.contains_key(k), "{k} read");
    }
    let chained = i.points();
    // The single polyline lies 83 in to the right and ~1 in lower; compare the shapes' areas.
    assert!((i.area_m2 / (0.0254f64 * 0.0254) - 1268.35).abs() < 1.0, "area {} in²", i.area_m2 / 0.0254f64.powi(2));
    assert!(chained.len() > 100);
}

#[test]
fn a_hand_written_minimal_r12_file_without_header_is_read() {
    // The style of small CAM and script writers: only an ENTITIES section, no header, no tables.
    let mut s = String::from("0\nSECTION\n2\nENTITIES\n");
    let pts = [(0.0, 0.0), (4000.0, 0.0), (4000.0, 1700.0), (0.0, 1700.0)];
    for i in 0..4 {
        let (a, b) = (pts[i], pts[(i + 1) % 4]);
        s += &format!("0\nLINE\n8\nCAR\n10\n{}\n20\n{}\n30\n0.0\n11\n{}\n21\n{}\n31\n0.0\n", a.0, a.1, b.0, b.1);
    }
    s += "0\nENDSEC\n0\nEOF\n";
    let i = import(s.as_bytes(), "minimal.dxf", &ImportOptions::default()).expect("read");
    assert_eq!(i.units_from, UnitsFrom::Assumed);
    assert!((i.length_m - 4.0).abs() < 1e-12 && (i.width_m - 1.7).abs() < 1e-12);
    assert!(i.warnings.iter().any(|w| w.contains("millimetres were assumed")));
}

/// An ARC whose angles no sweep can be read from (1e20 degrees parses as a number) is skipped
/// and reported; the import used to add turns to the end angle until it passed the start, which
/// never ends there. An arc whose end lies several turns past its start is one full circle.
#[test]
fn arcs_with_absurd_or_many_turn_angles_are_read_without_looping() {
    let outline = |extra: &str| {
        let mut s = String::from("0\nSECTION\n2\nENTITIES\n");
        let pts = [(0.0, 0.0), (4000.0, 0.0), (4000.0, 1700.0), (0.0, 1700.0)];
        for i in 0..4 {
            let (a, b) = (pts[i], pts[(i + 1) % 4]);
            s += &format!("0\nLINE\n8\nCAR\n10\n{}\n20\n{}\n11\n{}\n21\n{}\n", a.0, a.1, b.0, b.1);
        }
        s + extra + "0\nENDSEC\n0\nEOF\n"
    };
    let arc = |start: &str, end: &str| format!("0\nARC\n8\nWHEEL\n10\n800\n20\n300\n40\n300\n50\n{start}\n51\n{end}\n");
    for (start, end) in [("1e20", "0"), ("0", "-1e20"), ("1e300", "1e300")] {
        let i = import(outline(&arc(start, end)).as_bytes(), "absurd.dxf", &ImportOptions::default()).expect("read");
        assert!((i.length_m - 4.0).abs() < 1e-12, "the outline is still found");
        assert!(
            i.skipped.iter().any(|k| k.entity == "ARC" && k.reason.contains("plausible")),
            "start {start}, end {end}: {:?}",
            i.skipped
        );
    }
    // The skipped arcs are named by their handles, each once, in the message too.
    let two =
        arc("1e20", "0").replace("ARC\n8", "ARC\n5\n2A\n8") + &arc("1e20", "0").replace("ARC\n8", "ARC\n5\n2B\n8");
    let i = import(outline(&two).as_bytes(), "handles.dxf", &ImportOptions::default()).expect("read");
    let k = i.skipped.iter().find(|k| k.entity == "ARC").expect("skipped arcs");
    assert_eq!((k.count, k.handles.clone()), (2, vec!["2A".to_string(), "2B".to_string()]));
    assert!(k.to_string().ends_with("(handle 2A, 2B)"), "{k}");
    // An arc without a handle in the file: none listed (the reader makes one up).
    let i = import(outline(&arc("1e20", "0")).as_bytes(), "r12.dxf", &ImportOptions::default()).expect("read");
    let k = i.skipped.iter().find(|k| k.entity == "ARC").expect("skipped arc");
    assert!(k.handles.is_empty() && k.to_string().ends_with("plausible size"), "{k}");
    // 0 to 1080 degrees: one circle, inside the outline (an inner loop, as a drawn wheel is).
    let i = import(outline(&arc("0", "1080")).as_bytes(), "turns.dxf", &ImportOptions::default()).expect("read");
    assert!(i.skipped.is_empty(), "{:?}", i.skipped);
    assert_eq!(i.inner_loops, 1);
}

/// A hand-written R12 drawing with BLOCKS: `blocks` (name, body) and `entities` after a car's
/// outline of four LINEs on layer CAR.
fn with_blocks(blocks: &[(String, String)], entities: &str) -> String {
    let mut s = String::from("0\nSECTION\n2\nBLOCKS\n");
    for (name, body) in blocks {
        s += &format!("0\nBLOCK\n8\n0\n2\n{name}\n70\n0\n10\n0\n20\n0\n30\n0\n3\n{name}\n{body}0\nENDBLK\n8\n0\n");
    }
    s += "0\nENDSEC\n0\nSECTION\n2\nENTITIES\n";
    let pts = [(0.0, 0.0), (4000.0, 0.0), (4000.0, 1700.0), (0.0, 1700.0)];
    for i in 0..4 {
        let (a, b) = (pts[i], pts[(i + 1) % 4]);
        s += &format!("0\nLINE\n8\nCAR\n10\n{}\n20\n{}\n11\n{}\n21\n{}\n", a.0, a.1, b.0, b.1);
    }
    s + entities + "0\nENDSEC\n0\nEOF\n"
}

fn insert(name: &str, x: f64, scale: f64) -> String {
    format!("0\nINSERT\n8\n0\n2\n{name}\n10\n{x}\n20\n0\n30\n0\n41\n{scale}\n42\n{scale}\n43\n1\n")
}

/// Blocks inserted four times into each other twelve deep repeat one line 4^12 = 16.8 million
/// times without adding a point (it is on another layer): refused by the count of entities
/// visited, not followed for minutes. An insert whose scale takes a line beyond any drawing is
/// skipped with the reason.
#[test]
fn inserts_that_expand_without_end_are_refused_and_absurd_scales_skipped() {
    let mut blocks = vec![("L0".to_string(), "0\nLINE\n8\nOTHER\n10\n0\n20\n0\n11\n1\n21\n1\n".to_string())];
    for k in 1..=12 {
        let below = format!("L{}", k - 1);
        blocks.push((format!("L{k}"), (0..4).map(|i| insert(&below, i as f64, 1.0)).collect()));
    }
    // The outline's layer only: the repeated line on OTHER is skipped and adds no point.
    let car = ImportOptions { layers: vec!["CAR".into()], ..ImportOptions::default() };
    let m = err(with_blocks(&blocks, &insert("L12", 0.0, 1.0)).as_bytes(), &car);
    assert!(m.contains("expand to more than 2000000 entities"), "{m}");
    let wheel = vec![("W".to_string(), "0\nLINE\n8\nCAR\n10\n0\n20\n0\n11\n1\n21\n1\n".to_string())];
    let i = import(with_blocks(&wheel, &insert("W", 10.0, 1e300)).as_bytes(), "scaled.dxf", &ImportOptions::default())
        .expect("read");
    assert!((i.length_m - 4.0).abs() < 1e-12, "the outline is still found");
    assert!(i.skipped.iter().any(|k| k.reason.contains("beyond 1e10")), "{:?}", i.skipped);
    // A skipped entity of a block is named by the INSERT that places it, the one a CAD program
    // selects in the drawing (the reader renumbers the entities of blocks).
    let mut placed = insert("W", 10.0, 1e300);
    placed.insert_str("0\nINSERT\n".len(), "5\n4D\n");
    let block = vec![("W".to_string(), "0\nLINE\n5\n3C\n8\nCAR\n10\n0\n20\n0\n11\n1\n21\n1\n".to_string())];
    let i = import(with_blocks(&block, &placed).as_bytes(), "handles.dxf", &ImportOptions::default()).expect("read");
    let k = i.skipped.iter().find(|k| k.reason.contains("beyond 1e10")).expect("skipped");
    assert_eq!(k.handles, vec!["4D".to_string()], "{k}");
}

#[test]
fn every_library_outline_survives_a_round_trip_through_dxf_within_1_mm() {
    let lib = Library::shipped().expect("library");
    for e in lib.iter() {
        let v = &e.vehicle;
        let o = outline::outline_of(v).expect("outline");
        let bytes = dxf_export::export(&o, Some(v)).expect("export");
        let opts = ImportOptions { layers: vec![dxf_export::OUTLINE_LAYER.into()], ..ImportOptions::default() };
        let imp = import(&bytes, &v.id, &opts).expect("import");
        assert_eq!(imp.units, LengthUnit::Mm);
        let back =
            outline::to_vehicle_frame(&imp.points(), outline::Front::PosX, outline::front_end_x_m(v)).expect("frame");
        let d = hausdorff(&back, &o);
        assert!(d < 1e-3, "{}: round trip moved the outline by {:.3} mm", v.id, d * 1000.0);
        // Without choosing the layer the wheel circles are found inside and ignored.
        let all = import(&bytes, &v.id, &ImportOptions::default()).expect("import");
        assert_eq!(all.inner_loops, 4, "{}: four wheels inside the outline", v.id);
    }
}

fn err(bytes: &[u8], opts: &ImportOptions) -> String {
    import(bytes, "bad.dxf", opts).map(|_| ()).expect_err("refused").to_string()
}

#[test]
fn bad_drawings_are_refused_with_the_place_and_the_reason() {
    let d = ImportOptions::default();
    // Not a DXF at all.
    let m = err(b"%PDF-1.7\n1 0 obj\n", &d);
    assert!(m.starts_with("bad.dxf: not a DXF file"), "{m}");
    assert!(err(b"", &d).contains("empty"));
    // A DXF whose structure breaks off.
    let full = std::fs::read(fixtures().join("line_arc_R2000.dxf")).expect("drawing");
    let m = err(&full[..full.len() / 2], &d);
    assert!(m.starts_with("bad.dxf: "), "{m}");

    let lines = |pts: &[(f64, f64)], close: bool| {
        let mut s = String::from("0\nSECTION\n2\nENTITIES\n");
        let n = pts.len();
        for i in 0..if close { n } else { n - 1 } {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            s += &format!("0\nLINE\n8\nBODY\n10\n{}\n20\n{}\n11\n{}\n21\n{}\n", a.0, a.1, b.0, b.1);
        }
        s + "0\nENDSEC\n0\nEOF\n"
    };
    // No closed outline: the gap and where it is.
    let m =
        err(lines(&[(0.0, 0.0), (4000.0, 0.0), (4000.0, 1700.0), (0.0, 1700.0), (0.0, 12.0)], false).as_bytes(), &d);
    assert!(m.contains("layer BODY") && m.contains("no closed outline") && m.contains("gap of 12.0 mm"), "{m}");
    assert!(m.contains("(0.0000, 0.0000) m") && m.contains("(0.0000, 0.0120) m"), "{m}");
    // A self-intersecting outline (a bow tie), with the crossing edges.
    let m = err(lines(&[(0.0, 0.0), (4000.0, 1700.0), (4000.0, 0.0), (0.0, 1700.0)], true).as_bytes(), &d);
    assert!(m.contains("crosses itself") && m.contains("layer BODY"), "{m}");
    // Absurd size: a 4 m car drawn in mm but declared in metres, with the unit that fits.
    let opts = ImportOptions { units: Some(LengthUnit::M), ..ImportOptions::default() };
    let m = err(lines(&[(0.0, 0.0), (4000.0, 0.0), (4000.0, 1700.0), (0.0, 1700.0)], true).as_bytes(), &opts);
    assert!(m.contains("absurd for a vehicle") && m.contains("in mm it would be 4.000 m × 1.700 m"), "{m}");
    // An empty layer, and a layer that does not exist, each list the layers with geometry.
    let with_empty = std::fs::read(fixtures().join("line_arc_R2018.dxf")).expect("drawing");
    let opts = ImportOptions { layers: vec!["0".into()], ..ImportOptions::default() };
    let m = err(&with_empty, &opts);
    assert!(m.contains("layer 0") && m.contains("the layer is empty") && m.contains("BODY ("), "{m}");
    let opts = ImportOptions { layers: vec!["WHEELS".into()], ..ImportOptions::default() };
    let m = err(&with_empty, &opts);
    assert!(m.contains("no such layer") && m.contains("BODY"), "{m}");
}

mod garbage {
    use super::*;
    use proptest::prelude::*;

    fn seed() -> Vec<u8> {
        std::fs::read(fixtures().join("insert_R2000.dxf")).expect("drawing")
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..4096)) {
            let _ = import(&bytes, "random.dxf", &ImportOptions::default());
        }

        #[test]
        fn random_code_pairs_never_panic(pairs in proptest::collection::vec((0i32..1100, "[ -~]{0,12}"), 0..200)) {
            let mut s = String::from("0\nSECTION\n2\nENTITIES\n");
            for (c, v) in pairs {
                s += &format!("{c}\n{v}\n");
            }
            let _ = import(s.as_bytes(), "pairs.dxf", &ImportOptions::default());
        }

        #[test]
        fn truncated_and_mutated_drawings_never_panic(cut in 0.0f64..1.0, edits in proptest::collection::vec((0.0f64..1.0, any::<u8>()), 0..16)) {
            let mut b = seed();
            for (at, byte) in edits {
                let i = ((b.len() - 1) as f64 * at) as usize;
                b[i] = byte;
            }
            b.truncate((b.len() as f64 * cut) as usize);
            let _ = import(&b, "mutated.dxf", &ImportOptions::default());
        }
    }
}
