//! The shipped vehicle library, its checks, user folders, scenario resolution, the generated
//! outlines, and resampling of an imported outline.

mod common;

use std::path::Path;

use recontour_engine::contour::{self, Zone};
use recontour_engine::geometry::{V2, signed_area};
use recontour_engine::scenario::{Overrides, VehicleDef};
use recontour_vehicles::classes::{self, VehicleClass};
use recontour_vehicles::dxf_import::{ImportOptions, import};
use recontour_vehicles::from_drawing::{self, DrawingInfo, VehicleData};
use recontour_vehicles::library::check_library_vehicle;
use recontour_vehicles::outline::{self, Front};
use recontour_vehicles::{Library, Origin};

const PAPER: [&str; 11] = [
    "mitsubishi-galant",
    "mitsubishi-lancer",
    "seat-ibiza",
    "ford-sierra",
    "fiat-fiorino",
    "audi-a4",
    "skoda-fabia",
    "bmw-550i",
    "toyota-avensis",
    "renault-master",
    "mercedes-a-class",
];

fn lib() -> Library {
    Library::shipped().unwrap_or_else(|e| panic!("{}", e.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n")))
}

#[test]
fn the_library_has_the_papers_vehicles_and_fifteen_more_in_every_class() {
    let lib = lib();
    let ids: Vec<&str> = lib.iter().map(|e| e.vehicle.id.as_str()).collect();
    for p in PAPER {
        assert!(ids.iter().any(|i| i.starts_with(p)), "the paper's {p} is in the library");
    }
    let others = ids.iter().filter(|i| !PAPER.iter().any(|p| i.starts_with(p))).count();
    assert!(others >= 15, "{others} vehicles beyond the paper's");
    for c in VehicleClass::ALL {
        assert!(lib.iter().any(|e| e.vehicle.class == c.name()), "no {} in the library", c.name());
    }
    for e in lib.iter() {
        assert!(matches!(e.origin, Origin::Shipped { .. }));
        assert_eq!(e.sha256.len(), 64);
    }
}

#[test]
fn every_library_file_passes_validation_and_its_values_are_plausible() {
    for e in lib().iter() {
        let v = &e.vehicle;
        assert!(check_library_vehicle(v).is_empty(), "{}", v.id);
        // Physical plausibility, so a typo in a file (mm for m, lb for kg) cannot pass.
        assert!((700.0..4000.0).contains(&v.mass_kg), "{}: mass {}", v.id, v.mass_kg);
        assert!((3.0..7.5).contains(&v.length_m) && (1.5..2.2).contains(&v.width_m), "{}: size", v.id);
        assert!(v.wheelbase_m / v.length_m > 0.5 && v.wheelbase_m / v.length_m < 0.72, "{}: wheelbase", v.id);
        for t in [v.track_front_m, v.track_rear_m] {
            assert!(t / v.width_m > 0.78 && t / v.width_m < 0.95, "{}: track {t}", v.id);
        }
        let share = v.front_overhang_m / (v.length_m - v.wheelbase_m);
        assert!((0.35..0.6).contains(&share), "{}: front overhang share {share}", v.id);
        let f = 1.0 - v.cg_to_front_axle_m / v.wheelbase_m;
        assert!((0.45..0.65).contains(&f), "{}: front axle load fraction {f}", v.id);
        let j = v.yaw_inertia_kgm2.expect("the library gives every inertia");
        let k2 = j / v.mass_kg;
        assert!(k2 > 0.8 && k2 < 4.5, "{}: radius of gyration² {k2}", v.id);
    }
}

#[test]
fn a_value_without_a_source_fails_the_check() {
    let base = lib().get("seat-ibiza-2002").expect("ibiza").vehicle.clone();
    for key in recontour_vehicles::library::SOURCED {
        let mut v = base.clone();
        v.sources.remove(key);
        let e = check_library_vehicle(&v);
        assert!(e.iter().any(|e| e.path == format!("sources.{key}")), "{key}: {e:?}");
        v.sources.insert(key.into(), " ".into());
        assert!(!check_library_vehicle(&v).is_empty(), "{key}: an empty source is no source");
    }
    // A contour needs its source too.
    let mut v = base.clone();
    v.contour_m = Some(vec![[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]);
    assert!(check_library_vehicle(&v).iter().any(|e| e.path == "sources.contour"));
}

#[test]
fn class_default_stiffness_must_be_the_tables() {
    let lib = lib();
    let mut n = 0;
    for e in lib.iter() {
        let v = &e.vehicle;
        let c: VehicleClass = v.class.parse().expect("class");
        if v.sources["stiffness"].starts_with(classes::CLASS_DEFAULT_SOURCE_PREFIX) {
            assert_eq!(v.stiffness, classes::stiffness(c), "{}", v.id);
            n += 1;
        }
    }
    assert!(n > 0);
    let mut v = lib.get("vw-golf-2012").expect("golf").vehicle.clone();
    v.stiffness.front.b_n_per_m2 = Some(900_000.0);
    let e = check_library_vehicle(&v);
    assert!(e.iter().any(|e| e.path == "stiffness" && e.message.contains("class table")), "{e:?}");
    // With its own source the vehicle may differ from the table.
    v.sources.insert("stiffness".into(), "NHTSA test 0000, front fitted with b0 = 8 km/h".into());
    assert!(check_library_vehicle(&v).is_empty());
}

#[test]
fn the_class_table_matches_its_documentation() {
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/stiffness-defaults.md"))
        .expect("docs/stiffness-defaults.md");
    let fmt = |x: f64| {
        let s = format!("{x:.0}");
        let mut out = String::new();
        for (i, ch) in s.chars().enumerate() {
            if i > 0 && (s.len() - i) % 3 == 0 {
                out.push(' ');
            }
            out.push(ch);
        }
        out
    };
    for c in VehicleClass::ALL {
        let s = classes::stiffness(c);
        let row = format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            c.name(),
            fmt(s.front.a_n_per_m.expect("A")),
            fmt(s.front.b_n_per_m2.expect("B")),
            fmt(s.rear.a_n_per_m.expect("A")),
            fmt(s.rear.b_n_per_m2.expect("B")),
            fmt(s.side.a_n_per_m.expect("A")),
            fmt(s.side.b_n_per_m2.expect("B")),
            s.front.restitution.expect("e")
        );
        assert!(doc.contains(&row), "docs/stiffness-defaults.md lacks the row {row}");
    }
}

#[test]
fn generated_outlines_are_vehicle_shaped_not_rectangles() {
    for e in lib().iter() {
        let v = &e.vehicle;
        let o = outline::outline_of(v).expect("valid outline");
        let (lo, hi) = outline::extents(&o);
        assert!((hi.x - lo.x - v.length_m).abs() < 1e-6, "{}: length", v.id);
        assert!((hi.y - lo.y - v.width_m).abs() < 2e-3, "{}: width {}", v.id, hi.y - lo.y);
        assert!((hi.x - outline::front_end_x_m(v)).abs() < 1e-9, "{}: front at cg + axle + overhang", v.id);
        // Rounded, tapered corners take area off the bounding box, but not much.
        let fill = signed_area(&o) / (v.length_m * v.width_m);
        assert!(fill > 0.88 && fill < 0.985, "{}: fills {fill:.3} of its box", v.id);
        // The corner itself is cut away: no outline point near the box corner.
        let corner = V2::new(hi.x, hi.y);
        let nearest = o.iter().map(|p| (p - corner).norm()).fold(f64::INFINITY, f64::min);
        assert!(nearest > 0.05, "{}: a sharp front corner", v.id);
        // Zones from the geometry: wheels where the wheels are, on both sides; front and rear faces.
        let nodes = contour::resample(&o, 50, 30.0).expect("resampled");
        let wl = recontour_engine::model::wheel_layout(v);
        let zones = contour::assign_zones(&nodes, &wl);
        for z in [
            Zone::Front,
            Zone::Rear,
            Zone::Left,
            Zone::Right,
            Zone::FrontLeftWheel,
            Zone::FrontRightWheel,
            Zone::RearLeftWheel,
            Zone::RearRightWheel,
            Zone::FrontLeftCorner,
            Zone::RearRightCorner,
        ] {
            assert!(zones.contains(&z), "{}: no {z:?} node", v.id);
        }
        for (p, z) in nodes.iter().zip(&zones) {
            if matches!(z, Zone::FrontLeftWheel | Zone::FrontRightWheel) {
                assert!((p.x - wl.front_axle_x).abs() <= wl.arch_half_length + 1e-9, "{}: wheel node at {p:?}", v.id);
            }
        }
    }
}

#[test]
fn scenarios_name_library_vehicles_and_override_them() {
    let lib = lib();
    let mut s = common::oblique_example();
    s.vehicles[0].vehicle = None;
    s.vehicles[0].library = Some("vw-golf-2012".into());
    s.vehicles[0].overrides = Some(Overrides { mass_kg: Some(1400.0), ..Default::default() });
    s.vehicles[1].vehicle = None;
    s.vehicles[1].library = Some("toyota-corolla-2014".into());
    let resolved = lib.resolve(&s).expect("resolved");
    assert_eq!(resolved.vehicles[0].vehicle.as_ref().expect("inline").id, "vw-golf-2012");
    assert!(resolved.vehicles[0].library.is_none());
    let r = common::run(&resolved);
    assert_eq!(r.settings.vehicles[0].mass_kg, 1400.0, "the override applies");
    assert_eq!(r.settings.vehicles[1].mass_kg, 1279.0);
    assert!(r.impact.is_some());
    // Momentum shares follow the masses: the lighter car takes the larger delta-V.
    assert!(r.vehicles[1].delta_v_kmh > r.vehicles[0].delta_v_kmh);

    s.vehicles[1].library = Some("toyota-corola-2014".into());
    let e = lib.resolve(&s).expect_err("unknown id");
    assert_eq!(e[0].path, "vehicles[1].library");
    assert!(e[0].message.contains("toyota-corolla-2014"), "suggests the near match: {}", e[0].message);
}

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).expect("write");
}

#[test]
fn user_folders_add_vehicles_and_refuse_bad_or_clashing_files() {
    let lib0 = lib();
    let mut golf: VehicleDef = lib0.get("vw-golf-2012").expect("golf").vehicle.clone();
    let dir = tempfile::tempdir().expect("tmp");
    golf.id = "my-golf".into();
    write(dir.path(), "my-golf.json", &serde_json::to_string_pretty(&golf).expect("json"));
    let mut lib = lib0.clone();
    assert_eq!(lib.add_dir(dir.path()).expect("added"), 1);
    assert!(matches!(lib.get("my-golf").expect("there").origin, Origin::User { .. }));

    // A clash with a shipped id, a malformed file, a file without sources: each refused by name.
    let bad = tempfile::tempdir().expect("tmp");
    golf.id = "vw-golf-2012".into();
    write(bad.path(), "vw-golf-2012.json", &serde_json::to_string(&golf).expect("json"));
    write(bad.path(), "broken.json", "{\n  \"format\": \"recontour-vehicle/1\",\n  \"id\": 5\n}");
    let mut nosrc = golf.clone();
    nosrc.id = "nosrc".into();
    nosrc.sources.clear();
    write(bad.path(), "nosrc.json", &serde_json::to_string(&nosrc).expect("json"));
    let mut lib = lib0.clone();
    let errs = lib.add_dir(bad.path()).expect_err("refused");
    let text: Vec<String> = errs.iter().map(|e| e.to_string()).collect();
    let all = text.join("\n");
    assert!(all.contains("vw-golf-2012.json: at id: the id 'vw-golf-2012' is already taken"), "{all}");
    assert!(all.contains("broken.json: at id:") && all.contains("line 3"), "{all}");
    assert!(all.contains("nosrc.json: at sources.mass_kg: missing"), "{all}");
    assert_eq!(lib.get("vw-golf-2012").expect("shipped").origin, lib0.get("vw-golf-2012").expect("x").origin);
    assert!(lib.get("nosrc").is_none());
}

#[test]
fn a_user_vehicle_may_take_its_contour_from_a_dxf_beside_it() {
    let dir = tempfile::tempdir().expect("tmp");
    let mut v: VehicleDef = lib().get("renault-clio-2005").expect("clio").vehicle.clone();
    v.id = "clio-drawn".into();
    // A plain box drawing in mm, 3.99 m × 1.709 m: placed by the vehicle's overhang and CG.
    let (l, w) = (3990.0, 1709.0);
    let mut d = String::from(
        "0\nSECTION\n2\nHEADER\n9\n$INSUNITS\n70\n4\n0\nENDSEC\n0\nSECTION\n2\nENTITIES\n0\nLWPOLYLINE\n8\nOUTLINE\n90\n4\n70\n1\n",
    );
    for (x, y) in [(0.0, 0.0), (l, 0.0), (l, w), (0.0, w)] {
        d += &format!("10\n{x}\n20\n{y}\n");
    }
    d += "0\nENDSEC\n0\nEOF\n";
    write(dir.path(), "clio.dxf", &d);
    v.contour_dxf = Some("clio.dxf".into());
    v.sources.insert("contour".into(), "test drawing: the Clio's bounding box".into());
    write(dir.path(), "clio-drawn.json", &serde_json::to_string(&v).expect("json"));
    let mut lib = lib();
    lib.add_dir(dir.path()).expect("added");
    let c = lib.get("clio-drawn").expect("there").vehicle.contour_m.clone().expect("contour read");
    let xs: Vec<f64> = c.iter().map(|p| p[0]).collect();
    let front = xs.iter().cloned().fold(f64::MIN, f64::max);
    assert!((front - (v.cg_to_front_axle_m + v.front_overhang_m)).abs() < 1e-9);
    assert!((front - xs.iter().cloned().fold(f64::MAX, f64::min) - 3.99).abs() < 1e-9);
}

/// The ezdxf drawing of a rounded rectangle (4.2 m × 1.8 m), imported.
fn rounded_rectangle() -> recontour_vehicles::dxf_import::Imported {
    let dir = std::env::var_os("RECONTOUR_DXF_FIXTURES")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target/dxf-fixtures"));
    let bytes = std::fs::read(dir.join("lwpolyline_R2018.dxf"))
        .unwrap_or_else(|e| panic!("{}: {e} (scripts/test.sh makes the drawings)", dir.display()));
    import(&bytes, "lwpolyline_R2018.dxf", &ImportOptions::default()).expect("imported")
}

/// A vehicle imported from the ezdxf drawing of a rounded rectangle (4.2 m × 1.8 m).
fn imported_vehicle() -> VehicleDef {
    let imp = rounded_rectangle();
    let golf = lib().get("toyota-corolla-2014").expect("corolla").vehicle.clone();
    let data = VehicleData { id: Some("drawn-compact".into()), ..Default::default() };
    let info = DrawingInfo { file: "lwpolyline_R2018.dxf".into(), front: Front::PosX };
    let b = from_drawing::build(&imp, &info, Some(&golf), &data, "test").expect("built");
    assert!(
        b.notes.iter().any(|n| n.contains("differs from the template")),
        "4.2 m against the Corolla's 4.638 m: {:?}",
        b.notes
    );
    b.vehicle
}

#[test]
fn resampling_an_imported_outline_keeps_area_and_corners() {
    let v = imported_vehicle();
    let o = outline::outline_of(&v).expect("outline");
    let a0 = signed_area(&o);
    let angles = contour::turning_angles(&o);
    let corners: Vec<V2> = o.iter().zip(&angles).filter(|(_, a)| **a >= 30f64.to_radians()).map(|(p, _)| *p).collect();
    for n in [50usize, 100, 200] {
        let nodes = contour::resample(&o, n, 30.0).expect("resampled");
        let a = signed_area(&nodes);
        println!("{n} nodes: area {:+.3} %", (a - a0) / a0 * 100.0);
        assert!(((a - a0) / a0).abs() < 0.005, "{n} nodes: area {a:.4} against {a0:.4}");
        for c in &corners {
            assert!(nodes.iter().any(|p| (p - c).norm() < 1e-12), "{n} nodes: corner {c:?} kept");
        }
    }
    // A polygon with real corners keeps them exactly.
    let hexagon: Vec<V2> = (0..6)
        .map(|i| {
            let t = (i as f64 * 60.0).to_radians();
            V2::new(2.0 * t.cos(), 0.9 * t.sin())
        })
        .collect();
    let h = contour::clean(&hexagon).expect("valid");
    let nodes = contour::resample(&h, 50, 30.0).expect("resampled");
    for c in &h {
        assert!(nodes.iter().any(|p| (p - c).norm() < 1e-12), "hexagon corner {c:?} kept");
    }
}

#[test]
fn delta_v_changes_by_less_than_1_kmh_between_50_and_100_nodes_of_an_imported_outline() {
    let v = imported_vehicle();
    let mut s = common::oblique_example();
    s.vehicles[0].vehicle = Some(v);
    let run = |n: usize| {
        let mut s = s.clone();
        s.solver.get_or_insert_with(Default::default).nodes_per_vehicle = Some(n);
        common::run(&s)
    };
    let (a, b) = (run(50), run(100));
    for i in 0..2 {
        let d = (a.vehicles[i].delta_v_kmh - b.vehicles[i].delta_v_kmh).abs();
        println!(
            "vehicle {i}: delta-V {:.2} (50 nodes) / {:.2} km/h (100 nodes)",
            a.vehicles[i].delta_v_kmh, b.vehicles[i].delta_v_kmh
        );
        assert!(d < 1.0, "vehicle {i}: delta-V moved {d:.2} km/h");
        assert!(a.vehicles[i].delta_v_kmh > 5.0, "a real impact");
    }
}

/// A drawing given its own make and model is another vehicle: it does not take the template's
/// years or their source, and every value it does take from the template says so in its source.
#[test]
fn a_drawing_of_another_vehicle_does_not_take_the_templates_identity() {
    let imp = rounded_rectangle();
    let golf = lib().get("vw-golf-2012").expect("golf").vehicle.clone();
    let info = DrawingInfo { file: "lwpolyline_R2018.dxf".into(), front: Front::PosX };
    let data = VehicleData {
        id: Some("drawn-car".into()),
        make: Some("Drawn".into()),
        model: Some("Car".into()),
        ..Default::default()
    };
    let b = from_drawing::build(&imp, &info, Some(&golf), &data, "test").expect("built");
    let v = &b.vehicle;
    assert_eq!((v.make.as_str(), v.model.as_str(), v.years.as_str()), ("Drawn", "Car", "unknown"));
    assert_eq!(v.sources["years"], "not given at import (test)");
    assert!(b.notes.iter().any(|n| n.contains("years not given")), "{:?}", b.notes);
    assert_eq!(v.mass_kg, golf.mass_kg);
    assert!(v.sources["mass_kg"].starts_with("as the template vw-golf-2012 (Volkswagen"), "{}", v.sources["mass_kg"]);
    assert!(v.sources["mass_kg"].ends_with(&golf.sources["mass_kg"]));
    // Given a make only, its model is unknown too, not the template's.
    let data = VehicleData { id: Some("drawn-skoda".into()), make: Some("Skoda".into()), ..Default::default() };
    let v = from_drawing::build(&imp, &info, Some(&golf), &data, "test").expect("built").vehicle;
    assert_eq!((v.make.as_str(), v.model.as_str(), v.years.as_str()), ("Skoda", "unknown", "unknown"));
    // The template's class-default stiffness is still known as such through the template prefix.
    assert_eq!(
        recontour_vehicles::classes::class_default_in_source(&v.sources["stiffness"]),
        Some(VehicleClass::Compact),
        "{}",
        v.sources["stiffness"]
    );
    // Drawn as another class on the same template, it keeps the template's stiffness, which is
    // checked against the table its source names (the compact's), not the drawing's class.
    let data = VehicleData { id: Some("drawn-small".into()), class: Some("small car".into()), ..Default::default() };
    let v =
        from_drawing::build(&imp, &info, Some(&golf), &data, "test").expect("a small car on the compact's stiffness");
    assert_eq!((v.vehicle.class.as_str(), &v.vehicle.stiffness), ("small car", &golf.stiffness));
    // Given only an id, it is the template's vehicle drawn again: its years and their source.
    let data = VehicleData { id: Some("drawn-golf".into()), ..Default::default() };
    let v = from_drawing::build(&imp, &info, Some(&golf), &data, "test").expect("built").vehicle;
    assert_eq!(v.years, golf.years);
    assert!(v.sources["years"].ends_with(&golf.sources["years"]));
}
