//! Rectification and overlay on synthetic photos made by projecting a known plane pattern
//! through a known homography: what comes back must be the pattern, and each contour must be
//! drawn where it belongs.

use image::{Rgba, RgbaImage};
use nalgebra::Matrix3;
use recontour_engine::result::VehicleResult;
use recontour_engine::{NoObserver, RunOptions, simulate};
use recontour_photo::crush::MeasuredCrush;
use recontour_photo::homography::{Correspondence, Homography, fit};
use recontour_photo::overlay::{
    FINAL, MAX_INTRUSION, NO_PHOTO, Plane, PointsSpec, Pose, TopView, UNDEFORMED, View, parse_spec, rectify, render,
};

/// Plane (metres) → photo (pixels): an oblique camera over a 6 m × 3 m patch.
fn camera() -> Homography {
    Homography::from_matrix(Matrix3::new(110.0, -30.0, 250.0, 8.0, -80.0, 560.0, 0.01, 0.06, 1.0)).expect("invertible")
}

/// A checkerboard of 0.5 m squares in four colours, so a shifted or mirrored rectification fails.
fn pattern(p: [f64; 2]) -> Rgba<u8> {
    let (i, j) = ((p[0] / 0.5).floor() as i64, (p[1] / 0.5).floor() as i64);
    const C: [Rgba<u8>; 4] =
        [Rgba([230, 230, 230, 255]), Rgba([30, 30, 30, 255]), Rgba([200, 40, 40, 255]), Rgba([40, 60, 200, 255])];
    C[((i.rem_euclid(2)) + 2 * (j.rem_euclid(2))) as usize]
}

/// The photo a camera with `h` would take of the pattern (2 × 2 supersampled).
fn photograph(h: &Homography, w: u32, hgt: u32) -> RgbaImage {
    RgbaImage::from_fn(w, hgt, |x, y| {
        let mut acc = [0u32; 3];
        for (dx, dy) in [(-0.25, -0.25), (0.25, -0.25), (-0.25, 0.25), (0.25, 0.25)] {
            let p = h.to_plane([f64::from(x) + dx, f64::from(y) + dy]).expect("finite");
            let c = pattern(p);
            for k in 0..3 {
                acc[k] += u32::from(c[k]);
            }
        }
        Rgba([(acc[0] / 4) as u8, (acc[1] / 4) as u8, (acc[2] / 4) as u8, 255])
    })
}

fn correspondences(h: &Homography, plane: &[[f64; 2]]) -> Vec<Correspondence> {
    plane
        .iter()
        .enumerate()
        .map(|(i, &m)| Correspondence { name: format!("corner {}", i + 1), px: h.to_photo(m).expect("finite"), m })
        .collect()
}

fn close(a: Rgba<u8>, b: Rgba<u8>, tol: u8) -> bool {
    (0..3).all(|k| a[k].abs_diff(b[k]) <= tol)
}

#[test]
fn the_recovered_homography_reprojects_within_half_a_pixel_and_rectifies_to_the_pattern() {
    let cam = camera();
    let photo = photograph(&cam, 900, 600);
    // The expert clicks square corners; clicks are rounded to whole pixels as a mouse gives them.
    let mut pts = correspondences(&cam, &[[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0], [2.0, 1.0], [1.0, 1.5]]);
    for p in &mut pts {
        p.px = [p.px[0].round(), p.px[1].round()];
    }
    let f = fit(&pts).expect("fit");
    assert!(f.max_error_px < 0.5, "reprojection errors {:?}", f.points);
    for e in &f.points {
        assert!(e.error_m < 0.02, "{e:?}");
    }

    let tv = TopView { x_min: 0.0, y_max: 2.0, px_per_m: 40.0, width_px: 160, height_px: 80 };
    let top = rectify(&photo, &f.homography, &tv);
    let (mut checked, mut matched) = (0, 0);
    for (x, y, c) in top.enumerate_pixels() {
        let p = tv.to_plane([f64::from(x), f64::from(y)]);
        // Skip pixels within 3 cm of a square edge, where interpolation blends two colours.
        let near_edge = |v: f64| ((v / 0.5) - (v / 0.5).round()).abs() * 0.5 < 0.03;
        if near_edge(p[0]) || near_edge(p[1]) {
            continue;
        }
        checked += 1;
        if close(*c, pattern(p), 30) {
            matched += 1;
        }
    }
    assert!(checked > 8000, "{checked}");
    assert!(matched as f64 / checked as f64 > 0.99, "{matched} of {checked} pixels match the pattern");
    // Outside the photo the view is marked, not filled with stretched edge pixels.
    let far = TopView { x_min: -60.0, y_max: 2.0, px_per_m: 1.0, width_px: 4, height_px: 2 };
    assert_eq!(*rectify(&photo, &f.homography, &far).get_pixel(0, 0), NO_PHOTO);
}

/// A real run's vehicle with its contours replaced by rectangles whose every edge is known.
fn vehicle() -> VehicleResult {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/scenarios/oblique-offset.json"))
            .expect("example");
    let s = recontour_engine::json::parse_scenario(&text).expect("scenario");
    let r = simulate(&s, &RunOptions::default(), &mut NoObserver).expect("run");
    let mut v = r.vehicles[0].clone();
    let rect = |front: f64| vec![[front, 0.9], [-2.0, 0.9], [-2.0, -0.9], [front, -0.9]];
    v.contour_undeformed_m = rect(2.0);
    v.contour_max_intrusion_m = rect(1.4);
    v.contour_final_m = rect(1.6);
    v.crush_face = Some("front".into());
    v.crush_width_m = 1.5;
    v.crush_offset_m = 0.0;
    v.crush_profile_m = vec![0.4; 6];
    v
}

/// Vehicle-frame camera: the wreck photographed from above at an angle.
fn vehicle_camera() -> Homography {
    Homography::from_matrix(Matrix3::new(120.0, -20.0, 480.0, 8.0, -110.0, 340.0, 0.015, 0.05, 1.0))
        .expect("invertible")
}

fn spec(plane: Plane, pts: Vec<Correspondence>, opacity: f64) -> PointsSpec {
    PointsSpec {
        format: "recontour-photo-points/1".into(),
        plane,
        points: pts,
        pose: None,
        view: View { px_per_m: 100.0, margin_m: 0.5, bounds_m: Some([[-2.5, -1.5], [2.5, 1.5]]) },
        opacity,
        crush: None,
    }
}

#[test]
fn each_contour_is_drawn_where_it_belongs_on_the_top_view_and_on_the_photo() {
    let cam = vehicle_camera();
    let photo = RgbaImage::from_pixel(1000, 700, Rgba([120, 120, 120, 255]));
    let pts = correspondences(&cam, &[[-2.0, -0.9], [2.0, -0.9], [2.0, 0.9], [-2.0, 0.9]]);
    let v = vehicle();
    let o = render(&photo, "p", &v, "r", &spec(Plane::Vehicle, pts.clone(), 1.0), "test").expect("overlay");
    assert_eq!((o.rectified.width(), o.rectified.height() > 300), (500, true));
    let tv = TopView { x_min: -2.5, y_max: 1.5, px_per_m: 100.0, width_px: 500, height_px: 300 };
    let at = |img: &RgbaImage, q: [f64; 2]| *img.get_pixel(q[0].round() as u32, q[1].round() as u32);
    // The front edges on the centre line, on the top view...
    assert!(close(at(&o.rectified, tv.to_px([1.6, 0.0])), FINAL, 2));
    assert!(close(at(&o.rectified, tv.to_px([1.4, 0.0])), MAX_INTRUSION, 2));
    assert!(close(at(&o.rectified, tv.to_px([1.5, 0.0])), Rgba([120, 120, 120, 255]), 2));
    // ...the undeformed front is dashed: blue along a good part of it, never another colour.
    let blue = (0..=120)
        .filter(|k| close(at(&o.rectified, tv.to_px([2.0, -0.6 + 0.01 * f64::from(*k)])), UNDEFORMED, 2))
        .count();
    assert!((30..=100).contains(&blue), "{blue} of 121 pixels dashed blue");
    // ...the shared sides show the final contour drawn last.
    assert!(close(at(&o.rectified, tv.to_px([0.0, 0.9])), FINAL, 2));
    // Away from every line, the rectified photo shows through unchanged.
    assert!(close(at(&o.rectified, tv.to_px([0.0, 0.0])), Rgba([120, 120, 120, 255]), 2));
    // The same points, projected back onto the photo.
    for (p, c) in [([1.6, 0.0], FINAL), ([1.4, 0.0], MAX_INTRUSION), ([0.0, -0.9], FINAL)] {
        let q = cam.to_photo(p).expect("finite");
        assert!(close(at(&o.photo, q), c, 2), "{p:?} at {q:?}: {:?}", at(&o.photo, q));
    }
    assert!(o.record.fit.max_error_px < 1e-6);
    // The PNG carries its record.
    let png = o.rectified_png();
    let rec = recontour_photo::png::text(&png, recontour_photo::overlay::PNG_KEYWORD).expect("record");
    assert!(rec.contains("\"vehicle\":\"A\"") || rec.contains(&format!("\"vehicle\":\"{}\"", v.id)), "{rec}");

    // Opacity: at 0 nothing is drawn; at 0.5 the line colour is half way to the photo.
    let clear = render(&photo, "p", &v, "r", &spec(Plane::Vehicle, pts.clone(), 0.0), "test").expect("overlay");
    assert!(close(at(&clear.rectified, tv.to_px([1.6, 0.0])), Rgba([120, 120, 120, 255]), 0));
    let half = render(&photo, "p", &v, "r", &spec(Plane::Vehicle, pts, 0.5), "test").expect("overlay");
    assert!(close(at(&half.rectified, tv.to_px([1.6, 0.0])), Rgba([175, 60, 60, 255]), 2));
}

#[test]
fn on_the_ground_plane_the_vehicle_stands_at_its_pose() {
    let cam = camera();
    let photo = RgbaImage::from_pixel(900, 600, Rgba([120, 120, 120, 255]));
    let pts = correspondences(&cam, &[[0.0, 0.0], [6.0, 0.0], [6.0, 3.0], [0.0, 3.0]]);
    let mut s = spec(Plane::Ground, pts, 1.0);
    s.pose = Some(Pose { x_m: 3.0, y_m: 1.0, heading_deg: 90.0 });
    s.view.bounds_m = Some([[0.0, 0.0], [6.0, 3.0]]);
    let o = render(&photo, "p", &vehicle(), "r", &s, "test").expect("overlay");
    let tv = TopView { x_min: 0.0, y_max: 3.0, px_per_m: 100.0, width_px: 600, height_px: 300 };
    // Heading 90°: the vehicle's front (final front at x = 1.6) points to +y on the ground.
    let q = tv.to_px([3.0, 1.0 + 1.6]);
    assert!(close(*o.rectified.get_pixel(q[0] as u32, q[1] as u32), FINAL, 2));
    assert_eq!(o.record.pose, s.pose);
}

#[test]
fn the_crush_comparison_measures_a_digitised_edge_like_the_engine() {
    let cam = vehicle_camera();
    let photo = RgbaImage::from_pixel(900, 600, Rgba([120, 120, 120, 255]));
    let pts = correspondences(&cam, &[[-2.0, -0.9], [2.0, -0.9], [2.0, 0.9], [-2.0, 0.9]]);
    let v = vehicle();
    let mut s = spec(Plane::Vehicle, pts, 1.0);
    // The edge clicked 0.05 m behind the reconstructed final front (x = 1.55: crush 0.45 m).
    s.crush = Some(MeasuredCrush { crush_m: None, edge_m: Some(vec![[1.55, 0.8], [1.55, -0.8], [1.55, 0.0]]) });
    let o = render(&photo, "p", &v, "r", &s, "test").expect("overlay");
    let c = o.record.crush.expect("comparison");
    assert_eq!((c.face.as_str(), c.source.as_str(), c.stations.len()), ("front", "digitised", 6));
    for st in &c.stations {
        assert!((st.measured_m.expect("measured") - 0.45).abs() < 1e-9, "{st:?}");
        assert!((st.difference_m.expect("diff") - (-0.05)).abs() < 1e-9);
    }
    assert!((c.rms_m - 0.05).abs() < 1e-9 && (c.max_abs_m - 0.05).abs() < 1e-9);
    assert!((c.stations[0].position_m - 0.75).abs() < 1e-12 && (c.stations[5].position_m + 0.75).abs() < 1e-12);
    // Typed values: one station off by 0.1 m.
    s.crush = Some(MeasuredCrush { crush_m: Some(vec![0.4, 0.4, 0.5, 0.4, 0.4, 0.4]), edge_m: None });
    let c = render(&photo, "p", &v, "r", &s, "test").expect("overlay").record.crush.expect("comparison");
    assert!((c.rms_m - (0.01f64 / 6.0).sqrt()).abs() < 1e-9, "{}", c.rms_m);
    assert!((c.stations[2].difference_m.expect("diff") + 0.1).abs() < 1e-9);
}

#[test]
fn bad_points_files_name_the_place() {
    let e = parse_spec("{\"format\":\"recontour-photo-points/1\",\"plane\":\"roof\",\"points\":[]}", "pts.json")
        .expect_err("bad plane");
    assert!(e.starts_with("pts.json: at plane: "), "{e}");
    let e = parse_spec(
        "{\"format\":\"recontour-photo-points/1\",\"plane\":\"vehicle\",\"points\":[{\"name\":\"a\",\"px\":[1],\"m\":[0,0]}]}",
        "pts.json",
    )
    .expect_err("short px");
    assert!(e.starts_with("pts.json: at points[0].px"), "{e}");
    let e = parse_spec("{\"format\":\"x\",\"plane\":\"vehicle\",\"points\":[]}", "pts.json").expect_err("format");
    assert!(e.contains("at format"), "{e}");
    // What can be checked without the run is refused when the file is read, with its name.
    let head = "{\"format\":\"recontour-photo-points/1\",\"plane\":\"vehicle\",\"points\":[]";
    for (rest, place) in [
        (",\"view\":{\"bounds_m\":[[0,0],[-1,2]]}}", "pts.json: at view.bounds_m: "),
        (",\"crush\":{\"crush_m\":[0.1,0.2]}}", "pts.json: at crush.crush_m: "),
        (",\"crush\":{\"crush_m\":[0,0,-0.1,0,0,0]}}", "pts.json: at crush.crush_m[2]: "),
        (",\"crush\":{\"edge_m\":[[0,0]]}}", "pts.json: at crush.edge_m: "),
        (",\"crush\":{}}", "pts.json: at crush: give exactly one"),
        (",\"crush\":{\"crush_m\":[0,0,0,0,0,0],\"edge_m\":[[0,0],[1,0]]}}", "pts.json: at crush: give exactly one"),
    ] {
        let e = parse_spec(&format!("{head}{rest}"), "pts.json").expect_err(rest);
        assert!(e.starts_with(place), "{rest}: {e}");
    }
    let photo = RgbaImage::from_pixel(900, 600, Rgba([0, 0, 0, 255]));
    let cam = camera();
    let mut pts = correspondences(&cam, &[[0.0, 0.0], [6.0, 0.0], [6.0, 3.0], [0.0, 3.0]]);
    pts[1].px = [5000.0, 10.0];
    let e = render(&photo, "p", &vehicle(), "r", &spec(Plane::Vehicle, pts, 1.0), "t").err().expect("outside");
    assert!(e.contains("points[1]") && e.contains("outside"), "{e}");
    let mut big = spec(Plane::Vehicle, correspondences(&cam, &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), 1.0);
    big.view.bounds_m = Some([[0.0, 0.0], [100.0, 100.0]]);
    let photo = RgbaImage::from_pixel(900, 600, Rgba([0, 0, 0, 255]));
    let e = render(&photo, "p", &vehicle(), "r", &big, "t").err().expect("too big");
    assert!(e.contains("px_per_m"), "{e}");
}
