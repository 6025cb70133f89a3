//! Rectification to a true-scale top view and the overlay of a run's contours on a photo.
//!
//! The expert gives, in a `recontour-photo-points/1` document (docs/photos.md), four or more
//! points clicked on the upright photo with their known coordinates on a plane: the vehicle frame
//! (wheel centres, undamaged corners of the wreck) or the ground (scene coordinates, where the
//! wreck stands at its rest position). The homography between that plane and the photo warps the
//! photo to a top view at a chosen resolution, and carries the run's undeformed, maximum-intrusion
//! and final contours onto both the top view and the original photo.
//!
//! Warping is imageproc's (`warp_into_with`, bilinear); drawing is imageproc's polygon, circle and
//! text primitives with the DejaVu Sans font shipped in `assets/fonts`.

use ab_glyph::{FontRef, PxScale};
use image::{Rgba, RgbaImage};
use imageproc::drawing::{draw_filled_circle_mut, draw_filled_rect_mut, draw_polygon_mut, draw_text_mut};
use imageproc::geometric_transformations::{Interpolation, warp_into_with};
use imageproc::point::Point;
use imageproc::rect::Rect;
use recontour_engine::result::VehicleResult;
use serde::{Deserialize, Serialize};

use crate::crush::{CrushComparison, MeasuredCrush, compare};
use crate::homography::{Correspondence, Fit, Homography, fit};

pub const POINTS_FORMAT: &str = "recontour-photo-points/1";
/// PNG text keyword under which an overlay carries its `OverlayRecord`.
pub const PNG_KEYWORD: &str = "recontour-overlay";
/// The largest top view drawn, per side; a finer resolution over a large area is refused.
pub const MAX_VIEW_SIDE_PX: u32 = 8000;

/// DejaVu Sans (assets/fonts, with its licence): the one copy of the font in the build, also
/// used by the synthetic photos and the PDF report.
pub static DEJAVU_SANS: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// The plane the points' coordinates are given in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(rename_all = "lowercase")]
pub enum Plane {
    /// The vehicle frame of the method page: CG origin, x forward, y left, metres.
    Vehicle,
    /// The scene's ground frame; the vehicle is drawn at `pose`, by default its computed rest.
    Ground,
}

/// Where the vehicle stands on the ground plane.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Pose {
    pub x_m: f64,
    pub y_m: f64,
    pub heading_deg: f64,
}

/// The top view: resolution and extent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct View {
    /// Pixels per metre of the top view (100 = 1 cm per pixel).
    #[serde(default = "default_px_per_m")]
    pub px_per_m: f64,
    /// Margin around the vehicle and the points when `bounds_m` is not given.
    #[serde(default = "default_margin")]
    pub margin_m: f64,
    /// `[[x_min, y_min], [x_max, y_max]]` on the plane; by default the undeformed contour and the
    /// points, with the margin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bounds_m: Option<[[f64; 2]; 2]>,
}

fn default_px_per_m() -> f64 {
    100.0
}
fn default_margin() -> f64 {
    0.5
}
fn default_opacity() -> f64 {
    0.9
}

impl View {
    /// `bounds_m`, if given, must be a box of finite metres; the message starts with its path.
    pub fn check_bounds(&self) -> Result<(), String> {
        match self.bounds_m {
            Some(b) if !(b[1][0] > b[0][0] && b[1][1] > b[0][1]) || b.iter().flatten().any(|x| !x.is_finite()) => {
                Err("view.bounds_m: [[x_min, y_min], [x_max, y_max]] with max above min expected".into())
            }
            _ => Ok(()),
        }
    }
}

impl Default for View {
    fn default() -> Self {
        View { px_per_m: default_px_per_m(), margin_m: default_margin(), bounds_m: None }
    }
}

/// A `recontour-photo-points/1` document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct PointsSpec {
    pub format: String,
    pub plane: Plane,
    pub points: Vec<Correspondence>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pose: Option<Pose>,
    #[serde(default)]
    pub view: View,
    /// Opacity of the drawn contours, 0 (invisible) to 1.
    #[serde(default = "default_opacity")]
    pub opacity: f64,
    /// The measured crush, typed or digitised, to compare with the run's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crush: Option<MeasuredCrush>,
}

/// What an overlay was drawn from and what it found, embedded in the PNG and kept in the case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct OverlayRecord {
    pub format: String,
    pub photo_sha256: String,
    pub result_sha256: String,
    pub vehicle: String,
    pub spec: PointsSpec,
    pub fit: Fit,
    /// Pose used on the ground plane (echoing the default when the spec gave none).
    pub pose: Option<Pose>,
    /// `[[x_min, y_min], [x_max, y_max]]` of the top view actually drawn.
    pub bounds_m: [[f64; 2]; 2],
    pub crush: Option<CrushComparison>,
}

/// The two pictures and the record.
pub struct Overlay {
    /// The true-scale top view with the contours, legend and scale bar.
    pub rectified: RgbaImage,
    /// The original (upright) photo with the contours projected back onto it.
    pub photo: RgbaImage,
    pub record: OverlayRecord,
}

/// Colours of the drawn items (on photos: saturated and distinct from car paint and asphalt).
pub const UNDEFORMED: Rgba<u8> = Rgba([0, 176, 255, 255]);
pub const MAX_INTRUSION: Rgba<u8> = Rgba([255, 152, 0, 255]);
pub const FINAL: Rgba<u8> = Rgba([230, 0, 0, 255]);
pub const POINTS: Rgba<u8> = Rgba([255, 235, 0, 255]);
pub const MEASURED: Rgba<u8> = Rgba([0, 230, 118, 255]);

/// Parses a points document; `file` names it in messages.
pub fn parse_spec(text: &str, file: &str) -> Result<PointsSpec, String> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let spec: PointsSpec = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        format!("{file}: at {}: {}", if path == "." { "the top level".into() } else { path }, e.inner())
    })?;
    if spec.format != POINTS_FORMAT {
        return Err(format!("{file}: at format: expected \"{POINTS_FORMAT}\", found \"{}\"", spec.format));
    }
    if !(spec.view.px_per_m > 0.0 && spec.view.px_per_m <= 2000.0) {
        return Err(format!("{file}: at view.px_per_m: a resolution above 0 and up to 2000 pixels per metre expected"));
    }
    if !(spec.view.margin_m >= 0.0 && spec.view.margin_m.is_finite()) {
        return Err(format!("{file}: at view.margin_m: a margin of 0 m or more expected"));
    }
    spec.view.check_bounds().map_err(|e| format!("{file}: at {e}"))?;
    if let Some(c) = &spec.crush {
        c.check("crush.").map_err(|e| format!("{file}: at {e}"))?;
    }
    if !(0.0..=1.0).contains(&spec.opacity) {
        return Err(format!("{file}: at opacity: a number from 0 to 1 expected"));
    }
    if spec.plane == Plane::Vehicle && spec.pose.is_some() {
        return Err(format!(
            "{file}: at pose: a pose places the vehicle on the ground plane; remove it or set plane to \"ground\""
        ));
    }
    Ok(spec)
}

fn place(pose: Option<Pose>, pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    match pose {
        None => pts.to_vec(),
        Some(p) => {
            let (s, c) = p.heading_deg.to_radians().sin_cos();
            pts.iter().map(|q| [p.x_m + c * q[0] - s * q[1], p.y_m + s * q[0] + c * q[1]]).collect()
        }
    }
}

/// Maps plane metres to top-view pixels: x to the right, y up (so a vehicle heading +x points
/// right and its left side is at the top, as on a scene plan).
#[derive(Clone, Copy, Debug)]
pub struct TopView {
    pub x_min: f64,
    pub y_max: f64,
    pub px_per_m: f64,
    pub width_px: u32,
    pub height_px: u32,
}

impl TopView {
    pub fn to_px(&self, p: [f64; 2]) -> [f64; 2] {
        [(p[0] - self.x_min) * self.px_per_m, (self.y_max - p[1]) * self.px_per_m]
    }
    pub fn to_plane(&self, q: [f64; 2]) -> [f64; 2] {
        [self.x_min + q[0] / self.px_per_m, self.y_max - q[1] / self.px_per_m]
    }
}

/// Warps `photo` to the top view `tv`: each output pixel centre → plane → photo pixel, bilinear.
/// Parts of the view the photo does not cover are dark grey.
pub fn rectify(photo: &RgbaImage, h: &Homography, tv: &TopView) -> RgbaImage {
    let mut out = RgbaImage::new(tv.width_px, tv.height_px);
    warp_into_with(
        photo,
        |x, y| {
            let p = tv.to_plane([f64::from(x), f64::from(y)]);
            h.to_photo(p).map_or((-1e9, -1e9), |q| (q[0] as f32, q[1] as f32))
        },
        Interpolation::Bilinear,
        NO_PHOTO,
        &mut out,
    );
    out
}

/// Where the top view lies outside the photo.
pub const NO_PHOTO: Rgba<u8> = Rgba([40, 40, 40, 255]);

/// Draws the overlay of vehicle `v` (from the result with SHA-256 `result_sha256`) on `photo`.
pub fn render(
    photo: &RgbaImage,
    photo_sha256: &str,
    v: &VehicleResult,
    result_sha256: &str,
    spec: &PointsSpec,
    title: &str,
) -> Result<Overlay, String> {
    let fit = fit(&spec.points)?;
    for (i, p) in spec.points.iter().enumerate() {
        let (w, h) = (f64::from(photo.width()), f64::from(photo.height()));
        if !(-0.5..w - 0.5 + 1e-9).contains(&p.px[0]) || !(-0.5..h - 0.5 + 1e-9).contains(&p.px[1]) {
            return Err(format!(
                "points[{i}] ('{}'): pixel ({:.1}, {:.1}) lies outside the {} × {} photo",
                p.name,
                p.px[0],
                p.px[1],
                photo.width(),
                photo.height()
            ));
        }
    }
    let pose = match spec.plane {
        Plane::Vehicle => None,
        Plane::Ground => Some(match (spec.pose, &v.rest) {
            (Some(p), _) => p,
            (None, Some(r)) => Pose { x_m: r.x_m, y_m: r.y_m, heading_deg: r.heading_deg },
            (None, None) => {
                return Err(format!(
                    "vehicle {} did not come to rest in this run; give a pose to place it on the ground plane",
                    v.id
                ));
            }
        }),
    };
    let undeformed = place(pose, &v.contour_undeformed_m);
    let max_intr = place(pose, &v.contour_max_intrusion_m);
    let fin = place(pose, &v.contour_final_m);
    let crush = spec.crush.as_ref().map(|m| compare(v, m)).transpose()?;
    let edge = spec.crush.as_ref().and_then(|m| m.edge_m.as_deref()).map(|e| place(pose, e));

    spec.view.check_bounds()?;
    let bounds = match spec.view.bounds_m {
        Some(b) => b,
        None => {
            let all = undeformed.iter().chain(spec.points.iter().map(|p| &p.m));
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for p in all {
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            let m = spec.view.margin_m;
            [[lo[0] - m, lo[1] - m], [hi[0] + m, hi[1] + m]]
        }
    };
    let s = spec.view.px_per_m;
    let (wf, hf) = ((bounds[1][0] - bounds[0][0]) * s, (bounds[1][1] - bounds[0][1]) * s);
    if wf > f64::from(MAX_VIEW_SIDE_PX) || hf > f64::from(MAX_VIEW_SIDE_PX) {
        return Err(format!(
            "the top view would be {wf:.0} × {hf:.0} pixels, more than {MAX_VIEW_SIDE_PX} a side; lower view.px_per_m \
             or narrow view.bounds_m"
        ));
    }
    let tv = TopView {
        x_min: bounds[0][0],
        y_max: bounds[1][1],
        px_per_m: s,
        width_px: (wf.ceil() as u32).max(1),
        height_px: (hf.ceil() as u32).max(1),
    };

    let h = fit.homography.clone();
    let mut rectified = rectify(photo, &h, &tv);
    let font = FontRef::try_from_slice(DEJAVU_SANS).map_err(|e| format!("the bundled font cannot be read: {e}"))?;
    let line = (s * 0.025).clamp(2.0, 8.0);
    let layers = |to_px: &dyn Fn([f64; 2]) -> Option<[f64; 2]>, img: &mut RgbaImage, line: f64| {
        let mut layer = RgbaImage::new(img.width(), img.height());
        let proj = |pts: &[[f64; 2]]| pts.iter().filter_map(|p| to_px(*p)).collect::<Vec<_>>();
        polyline(&mut layer, &proj(&undeformed), true, UNDEFORMED, line, Some(4.0 * line));
        polyline(&mut layer, &proj(&max_intr), true, MAX_INTRUSION, line, None);
        polyline(&mut layer, &proj(&fin), true, FINAL, line, None);
        if let Some(e) = &edge {
            polyline(&mut layer, &proj(e), false, MEASURED, line, None);
            for q in proj(e) {
                draw_filled_circle_mut(&mut layer, (q[0] as i32, q[1] as i32), (1.5 * line) as i32, MEASURED);
            }
        }
        blend(img, &layer, spec.opacity);
    };
    let plane_to_top = |p: [f64; 2]| Some(tv.to_px(p));
    layers(&plane_to_top, &mut rectified, line);
    for p in &spec.points {
        cross(&mut rectified, tv.to_px(p.m), 3.0 * line, (line * 0.6).max(1.5), POINTS);
    }
    let rectified = legend(&rectified, &font, title, edge.is_some(), &fit, Some(s));

    let mut back = photo.clone();
    let photo_line = (f64::from(photo.width().max(photo.height())) / 400.0).clamp(2.0, 10.0);
    let plane_to_photo = |p: [f64; 2]| h.to_photo(p);
    layers(&plane_to_photo, &mut back, photo_line);
    for p in &spec.points {
        cross(&mut back, p.px, 3.0 * photo_line, (photo_line * 0.6).max(1.5), POINTS);
    }
    let back = legend(&back, &font, title, edge.is_some(), &fit, None);

    let record = OverlayRecord {
        format: "recontour-overlay/1".into(),
        photo_sha256: photo_sha256.into(),
        result_sha256: result_sha256.into(),
        vehicle: v.id.clone(),
        spec: spec.clone(),
        fit,
        pose,
        bounds_m: bounds,
        crush,
    };
    Ok(Overlay { rectified, photo: back, record })
}

impl Overlay {
    /// The top view as PNG, carrying its record.
    pub fn rectified_png(&self) -> Vec<u8> {
        let json = serde_json::to_string(&self.record).expect("a record serialises");
        crate::png::encode(&self.rectified, &[(PNG_KEYWORD, &json)])
    }
    /// The back-projected photo as PNG, carrying its record.
    pub fn photo_png(&self) -> Vec<u8> {
        let json = serde_json::to_string(&self.record).expect("a record serialises");
        crate::png::encode(&self.photo, &[(PNG_KEYWORD, &json)])
    }
}

/// `layer` over `img`, the layer's alpha scaled by `opacity`.
fn blend(img: &mut RgbaImage, layer: &RgbaImage, opacity: f64) {
    for (d, s) in img.pixels_mut().zip(layer.pixels()) {
        let a = f64::from(s[3]) / 255.0 * opacity;
        if a > 0.0 {
            for k in 0..3 {
                d[k] = (f64::from(d[k]) * (1.0 - a) + f64::from(s[k]) * a).round() as u8;
            }
        }
    }
}

/// The part of the segment `a`–`b` inside the box `lo`..`hi`, as fractions `(t0, t1)` of its
/// length (Liang–Barsky), or `None` if it misses the box.
fn clip(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> Option<(f64, f64)> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..2 {
        let d = b[k] - a[k];
        for (p, q) in [(-d, a[k] - lo[k]), (d, hi[k] - a[k])] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else if p < 0.0 {
                t0 = t0.max(q / p);
            } else {
                t1 = t1.min(q / p);
            }
        }
    }
    (t0 < t1).then_some((t0, t1))
}

/// A thick polyline: a quadrilateral per segment and a disc at every joint; with `dash`, the
/// segments are cut into dashes of that length (in pixels) with equal gaps. Only what falls on
/// the image (grown by the width) is drawn: a contour point near the photo's horizon projects
/// to 1e10 pixels, and cutting the whole segment into dashes took memory and time without end.
fn polyline(img: &mut RgbaImage, pts: &[[f64; 2]], closed: bool, color: Rgba<u8>, width: f64, dash: Option<f64>) {
    if pts.len() < 2 {
        return;
    }
    let n = pts.len();
    let segs = if closed { n } else { n - 1 };
    let lo = [-width, -width];
    let hi = [f64::from(img.width()) + width, f64::from(img.height()) + width];
    let mut phase = 0.0;
    for i in 0..segs {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        if !(len >= 1e-9 && len.is_finite()) {
            continue;
        }
        let seen = clip(a, b, lo, hi).map(|(t0, t1)| (t0 * len, t1 * len));
        let pieces: Vec<(f64, f64)> = match (dash, seen) {
            (_, None) => Vec::new(),
            (None, Some(seen)) => vec![seen],
            (Some(d), Some((from, to))) => {
                let mut v = Vec::new();
                // The dashes start at -phase, one every 2d: from the last one that starts
                // before what is seen.
                let mut t = -phase + ((from + phase) / (2.0 * d)).floor() * 2.0 * d;
                while t < to {
                    let (s, e) = (t.max(from), (t + d).min(to));
                    if e > s {
                        v.push((s, e));
                    }
                    t += 2.0 * d;
                }
                v
            }
        };
        if let Some(d) = dash {
            phase = (phase + len) % (2.0 * d);
        }
        for (s, e) in pieces {
            let p = [a[0] + (b[0] - a[0]) * s / len, a[1] + (b[1] - a[1]) * s / len];
            let q = [a[0] + (b[0] - a[0]) * e / len, a[1] + (b[1] - a[1]) * e / len];
            segment(img, p, q, color, width);
        }
        if dash.is_none() && (0..2).all(|k| (lo[k]..=hi[k]).contains(&a[k])) {
            draw_filled_circle_mut(
                img,
                (a[0].round() as i32, a[1].round() as i32),
                (width / 2.0).round() as i32,
                color,
            );
        }
    }
}

fn segment(img: &mut RgbaImage, a: [f64; 2], b: [f64; 2], color: Rgba<u8>, width: f64) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len = dx.hypot(dy);
    if len < 0.5 {
        return;
    }
    let (nx, ny) = (-dy / len * width / 2.0, dx / len * width / 2.0);
    let corners = [[a[0] + nx, a[1] + ny], [b[0] + nx, b[1] + ny], [b[0] - nx, b[1] - ny], [a[0] - nx, a[1] - ny]];
    // Far off-image points (a perspective projection near the horizon) would make the filler
    // walk millions of rows; they are clipped to a generous frame first.
    let lim = 4.0 * f64::from(img.width().max(img.height())) + 1000.0;
    let mut poly: Vec<Point<i32>> = corners
        .iter()
        .map(|c| Point::new(c[0].clamp(-lim, lim).round() as i32, c[1].clamp(-lim, lim).round() as i32))
        .collect();
    poly.dedup();
    if poly.len() >= 3 && poly.first() != poly.last() {
        draw_polygon_mut(img, &poly, color);
    }
}

fn cross(img: &mut RgbaImage, c: [f64; 2], size: f64, width: f64, color: Rgba<u8>) {
    let dark = Rgba([0, 0, 0, 255]);
    for (col, w) in [(dark, width + 2.0), (color, width)] {
        segment(img, [c[0] - size, c[1]], [c[0] + size, c[1]], col, w);
        segment(img, [c[0], c[1] - size], [c[0], c[1] + size], col, w);
    }
}

/// `text` in lines no wider than `width` pixels, broken at spaces (a single over-long word is
/// cut).
fn wrap(text: &str, scale: PxScale, font: &FontRef, width: u32) -> Vec<String> {
    let fits = |t: &str| imageproc::drawing::text_size(scale, font, t).0 <= width;
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let candidate = if line.is_empty() { word.to_string() } else { format!("{line} {word}") };
        if fits(&candidate) || line.is_empty() {
            line = candidate;
        } else {
            lines.push(std::mem::take(&mut line));
            line = word.to_string();
        }
    }
    lines.push(line);
    for l in &mut lines {
        while !fits(l) && l.chars().count() > 1 {
            l.pop();
        }
    }
    lines
}

/// `img` with a white band below it holding the legend and, on a top view, the scale bar; the
/// band keeps the picture itself uncovered and its pixel coordinates unchanged.
fn legend(img: &RgbaImage, font: &FontRef, title: &str, measured: bool, fit: &Fit, px_per_m: Option<f64>) -> RgbaImage {
    let scale = PxScale::from((f64::from(img.width()) / 45.0).clamp(12.0, 26.0) as f32);
    let mut rows: Vec<(Option<Rgba<u8>>, String)> =
        wrap(title, scale, font, img.width().saturating_sub(16)).into_iter().map(|l| (None, l)).collect();
    rows.push((Some(UNDEFORMED), "undeformed contour (dashed)".into()));
    rows.push((Some(MAX_INTRUSION), "maximum intrusion".into()));
    rows.push((Some(FINAL), "final (permanent) contour".into()));
    if measured {
        rows.push((Some(MEASURED), "measured damaged edge".into()));
    }
    rows.push((
        Some(POINTS),
        format!("control points: RMS {:.2} px, max {:.2} px", fit.rms_error_px, fit.max_error_px),
    ));
    let line_h = (scale.y * 1.35).ceil() as i32;
    let swatch = (scale.y * 1.6) as i32;
    let bar_rows = if px_per_m.is_some() { 2 } else { 0 };
    let band = (line_h * (rows.len() as i32 + bar_rows) + 16) as u32;
    let mut out = RgbaImage::from_pixel(img.width(), img.height() + band, Rgba([255, 255, 255, 255]));
    image::imageops::replace(&mut out, img, 0, 0);
    let y0 = img.height() as i32 + 8;
    for (i, (c, t)) in rows.iter().enumerate() {
        let y = y0 + line_h * i as i32;
        let tx = match c {
            Some(c) => {
                let cy = y + line_h / 2;
                draw_filled_rect_mut(&mut out, Rect::at(8, cy - 3).of_size(swatch as u32, 6), *c);
                16 + swatch
            }
            None => 8,
        };
        draw_text_mut(&mut out, Rgba([0, 0, 0, 255]), tx, y, scale, font, t);
    }
    if let Some(s) = px_per_m {
        let target = f64::from(img.width()) * 0.25 / s;
        let len_m = [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0].into_iter().rfind(|l| *l <= target).unwrap_or(0.1);
        let len_px = (len_m * s).round() as i32;
        let y = y0 + line_h * rows.len() as i32 + 4;
        let bar_h = (scale.y / 2.0).max(6.0) as u32;
        let half = len_px / 2;
        draw_filled_rect_mut(&mut out, Rect::at(8, y).of_size(half.max(1) as u32, bar_h), Rgba([0, 0, 0, 255]));
        draw_filled_rect_mut(
            &mut out,
            Rect::at(8 + half, y).of_size((len_px - half).max(1) as u32, bar_h),
            Rgba([150, 150, 150, 255]),
        );
        let label = if len_m < 1.0 { format!("{:.0} cm", len_m * 100.0) } else { format!("{len_m:.0} m") };
        let label = format!("{label}   (1 px = {:.1} mm)", 1000.0 / s);
        draw_text_mut(
            &mut out,
            Rgba([0, 0, 0, 255]),
            16 + len_px,
            y - (scale.y as i32 - bar_h as i32) / 2,
            scale,
            font,
            &label,
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_are_clipped_to_the_box() {
        let (lo, hi) = ([0.0, 0.0], [10.0, 10.0]);
        assert_eq!(clip([-10.0, 5.0], [20.0, 5.0], lo, hi), Some((1.0 / 3.0, 2.0 / 3.0)));
        assert_eq!(clip([1.0, 1.0], [2.0, 3.0], lo, hi), Some((0.0, 1.0)));
        assert_eq!(clip([-1.0, -1.0], [-5.0, 20.0], lo, hi), None);
        assert_eq!(clip([5.0, 12.0], [5.0, 12.0], lo, hi), None);
    }

    /// A dashed outline whose corner projects near the horizon, at 1e10 pixels, is drawn where it
    /// crosses the picture, dash by dash as before, without cutting the rest of its length.
    #[test]
    fn a_far_corner_is_drawn_where_it_crosses_the_picture() {
        let red = Rgba([255, 0, 0, 255]);
        let mut far = RgbaImage::new(200, 100);
        polyline(&mut far, &[[10.0, 50.0], [1e10, 50.0]], false, red, 2.0, Some(8.0));
        let mut near = RgbaImage::new(200, 100);
        polyline(&mut near, &[[10.0, 50.0], [260.0, 50.0]], false, red, 2.0, Some(8.0));
        let lit = |img: &RgbaImage| (0..200).filter(|&x| img.get_pixel(x, 50)[0] == 255).count();
        assert!(lit(&far) > 80, "{} pixels of the line lit", lit(&far));
        assert_eq!(far, near, "the same dashes over the picture");
    }
}
