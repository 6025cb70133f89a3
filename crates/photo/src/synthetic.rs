//! Synthetic "photos" of a wreck, for tests and for trying the overlay on the demo case.
//!
//! A camera is a homography from the vehicle frame to pixels; the picture is a checkered ground
//! (1 m squares) with five numbered ground markers and the vehicle's contour filled in. Because
//! the camera is known exactly, an overlay of the same contour must land on the drawn vehicle,
//! which is what the tests check. Every such picture says "SYNTHETIC" in its corner, and the demo
//! case captions it so: it is never to be mistaken for evidence.

use ab_glyph::{FontRef, PxScale};
use image::{Rgba, RgbaImage};
use imageproc::drawing::{draw_filled_circle_mut, draw_polygon_mut, draw_text_mut};
use imageproc::point::Point;

use crate::homography::{Correspondence, Homography, fit};

/// The ground markers, in the vehicle frame (metres): four around a car-sized wreck and a fifth
/// beside it, so that a fit from clicks has a point to spare and its errors mean something
/// (four points always fit exactly).
pub const MARKERS_M: [[f64; 2]; 5] = [[-3.0, -1.6], [3.0, -1.6], [3.0, 1.6], [-3.0, 1.6], [0.0, 2.1]];

/// An oblique camera: the marker rectangle appears as a trapezoid in a 1200 × 800 picture.
pub fn camera() -> Homography {
    let px = [[180.0, 690.0], [1030.0, 700.0], [880.0, 210.0], [330.0, 200.0]];
    let pts: Vec<Correspondence> = MARKERS_M
        .iter()
        .take(4)
        .zip(px)
        .enumerate()
        .map(|(i, (m, p))| Correspondence { name: format!("marker {}", i + 1), px: p, m: *m })
        .collect();
    fit(&pts).expect("four points in general position").homography
}

/// The picture `cam` takes of `contour_m` (vehicle frame) on the checkered ground.
pub fn wreck_photo(contour_m: &[[f64; 2]], cam: &Homography, width: u32, height: u32) -> RgbaImage {
    let mut img = RgbaImage::from_fn(width, height, |x, y| match cam.to_plane([f64::from(x), f64::from(y)]) {
        Some(p) if p[0].abs() < 12.0 && p[1].abs() < 8.0 => {
            let dark = (p[0].floor() as i64 + p[1].floor() as i64).rem_euclid(2) == 1;
            if dark { Rgba([118, 118, 112, 255]) } else { Rgba([150, 150, 144, 255]) }
        }
        _ => Rgba([190, 205, 220, 255]),
    });
    let poly = |pts: &[[f64; 2]]| -> Vec<Point<i32>> {
        let mut v: Vec<Point<i32>> = pts
            .iter()
            .filter_map(|p| cam.to_photo(*p))
            .map(|q| Point::new(q[0].round() as i32, q[1].round() as i32))
            .collect();
        v.dedup();
        if v.len() > 1 && v.first() == v.last() {
            v.pop();
        }
        v
    };
    let body = poly(contour_m);
    if body.len() >= 3 {
        draw_polygon_mut(&mut img, &body, Rgba([28, 52, 110, 255]));
    }
    for (i, m) in MARKERS_M.iter().enumerate() {
        if let Some(q) = cam.to_photo(*m) {
            let c = (q[0].round() as i32, q[1].round() as i32);
            draw_filled_circle_mut(&mut img, c, 11, Rgba([255, 220, 0, 255]));
            draw_filled_circle_mut(&mut img, c, 3, Rgba([0, 0, 0, 255]));
            if let Ok(font) = FontRef::try_from_slice(crate::overlay::DEJAVU_SANS) {
                draw_text_mut(
                    &mut img,
                    Rgba([0, 0, 0, 255]),
                    c.0 + 14,
                    c.1 - 30,
                    PxScale::from(22.0),
                    &font,
                    &format!("M{}", i + 1),
                );
            }
        }
    }
    if let Ok(font) = FontRef::try_from_slice(crate::overlay::DEJAVU_SANS) {
        draw_text_mut(
            &mut img,
            Rgba([200, 0, 0, 255]),
            12,
            8,
            PxScale::from(26.0),
            &font,
            "SYNTHETIC (generated, not a photograph)",
        );
    }
    img
}

/// The marker points as the expert would give them for `wreck_photo` with `cam`.
pub fn marker_points(cam: &Homography) -> Vec<Correspondence> {
    MARKERS_M
        .iter()
        .enumerate()
        .map(|(i, m)| Correspondence {
            name: format!("marker M{}", i + 1),
            px: cam.to_photo(*m).expect("markers are in view"),
            m: *m,
        })
        .collect()
}
