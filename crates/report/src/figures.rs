//! Vector figures: true-to-scale plans of contours and line plots of time histories. Drawn as
//! PDF paths so they print sharply at any size and their numbers can be measured off the page.

use printpdf::{Color, LineDashPattern, Op, Pt};

use crate::layout::{Layout, pt, rgb};

/// One polyline on a plan, in metres.
pub struct Shape {
    pub points: Vec<[f64; 2]>,
    pub closed: bool,
    pub color: Color,
    pub width: f32,
    pub dash: bool,
}

/// A legend line: colour, dashed, text.
pub type Key = (Color, bool, String);

pub const PALETTE: [(f32, f32, f32); 4] =
    [(0.0, 0.30, 0.75), (0.80, 0.10, 0.10), (0.0, 0.55, 0.25), (0.50, 0.20, 0.65)];

pub fn color(i: usize) -> Color {
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    rgb(r, g, b)
}

fn stroke(l: &mut Layout, pts: Vec<printpdf::LinePoint>, closed: bool, c: &Color, width: f32, dash: bool) {
    if pts.len() < 2 {
        return;
    }
    l.push(Op::SetOutlineColor { col: c.clone() });
    l.push(Op::SetOutlineThickness { pt: Pt(width) });
    l.push(Op::SetLineDashPattern {
        dash: if dash { LineDashPattern::new(0.0, &[3.0, 2.0]) } else { LineDashPattern::solid() },
    });
    l.push(Op::DrawLine { line: printpdf::Line { points: pts, is_closed: closed } });
    l.push(Op::SetLineDashPattern { dash: LineDashPattern::solid() });
}

fn frame(l: &mut Layout, a: [f32; 4]) {
    stroke(
        l,
        vec![pt(a[0], a[1]), pt(a[0] + a[2], a[1]), pt(a[0] + a[2], a[1] + a[3]), pt(a[0], a[1] + a[3])],
        true,
        &rgb(0.6, 0.6, 0.6),
        0.5,
        false,
    );
}

/// A text on a plan, at a point in metres (a vehicle's name at its centre of gravity).
pub type Label = ([f64; 2], String, Color);

/// A plan (x right, y up) of `shapes` at one scale in both directions, with a coordinate grid
/// labelled in metres (so the positions in the tables can be found on it; the axes through the
/// origin drawn darker), a scale bar, `labels` and the legend in the box's top-left corner.
/// `frame` names the coordinates: the scene's, or a vehicle's.
pub fn plan(l: &mut Layout, a: [f32; 4], shapes: &[Shape], keys: &[Key], labels: &[Label], frame_name: &str) {
    frame(l, a);
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in shapes.iter().flat_map(|s| &s.points) {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if !lo[0].is_finite() {
        return;
    }
    let legend_h = 12.0 * keys.len() as f32 + 8.0;
    // Room on the left and below for the grid's numbers.
    let (pad, pad_left, pad_below) = (14.0f32, 26.0f32, 26.0f32);
    let (bw, bh) = (a[2] - pad - pad_left, a[3] - pad - pad_below - legend_h);
    let (dx, dy) = ((hi[0] - lo[0]).max(0.5), (hi[1] - lo[1]).max(0.5));
    let s = (f64::from(bw) / dx).min(f64::from(bh) / dy);
    let (cx, cy) = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]));
    let (ox, oy) = (a[0] + pad_left + bw / 2.0, a[1] + pad_below + bh / 2.0);
    let map = |p: &[f64; 2]| pt(ox + ((p[0] - cx) * s) as f32, oy + ((p[1] - cy) * s) as f32);
    // The grid over the drawing area, one spacing for both axes.
    let (hx, hy) = (f64::from(bw) / 2.0 / s, f64::from(bh) / 2.0 / s);
    let (x0, x1, y0, y1) = (cx - hx, cx + hx, cy - hy, cy + hy);
    let t = tick((x1 - x0).max(y1 - y0), false);
    let (light, axis) = (rgb(0.88, 0.88, 0.88), rgb(0.6, 0.6, 0.6));
    let grey = rgb(0.35, 0.35, 0.35);
    for (along_x, lo_m, hi_m) in [(true, x0, x1), (false, y0, y1)] {
        let mut v = (lo_m / t).ceil() * t;
        while v <= hi_m + 1e-9 {
            let (c, w) = if v.abs() < 1e-9 * t.max(1.0) { (&axis, 0.5) } else { (&light, 0.3) };
            let (p, q) = if along_x { ([v, y0], [v, y1]) } else { ([x0, v], [x1, v]) };
            stroke(l, vec![map(&p), map(&q)], false, c, w, false);
            let label = num(v);
            let lw = l.width(&label, 6.0, false);
            if along_x {
                let px = ox + ((v - cx) * s) as f32;
                l.text_at(px - lw / 2.0, a[1] + pad_below - 9.0, 6.0, false, grey.clone(), &label);
            } else {
                let py = oy + ((v - cy) * s) as f32;
                l.text_at(a[0] + pad_left - 3.0 - lw, py - 2.0, 6.0, false, grey.clone(), &label);
            }
            v += t;
        }
    }
    for sh in shapes {
        stroke(l, sh.points.iter().map(map).collect(), sh.closed, &sh.color, sh.width, sh.dash);
    }
    for (p, text, c) in labels {
        let q = map(p);
        let w = l.width(text, 7.0, true);
        l.text_at(q.p.x.0 - w / 2.0, q.p.y.0 - 2.5, 7.0, true, c.clone(), text);
    }
    // Scale bar: the largest of 0.5, 1, 2, 5, 10, 20, 50 m that fits in a fifth of the box.
    let len_m =
        [0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0].into_iter().rfind(|m| m * s <= f64::from(a[2]) / 5.0).unwrap_or(0.5);
    let (x0, y0) = (a[0] + a[2] - pad - (len_m * s) as f32, a[1] + 5.0);
    stroke(l, vec![pt(x0, y0), pt(x0 + (len_m * s) as f32, y0)], false, &rgb(0.0, 0.0, 0.0), 1.5, false);
    let label = format!("{len_m} m");
    let w = l.width(&label, 7.0, false);
    l.text_at(x0 + (len_m * s) as f32 / 2.0 - w / 2.0, y0 + 3.0, 7.0, false, rgb(0.0, 0.0, 0.0), &label);
    l.text_at(a[0] + 6.0, a[1] + 4.0, 7.0, false, rgb(0.3, 0.3, 0.3), &format!("x →  y ↑  ({frame_name}, metres)"));
    legend(l, a, keys);
}

fn legend(l: &mut Layout, a: [f32; 4], keys: &[Key]) {
    let mut y = a[1] + a[3] - 12.0;
    for (c, dash, text) in keys {
        stroke(l, vec![pt(a[0] + 8.0, y + 2.5), pt(a[0] + 26.0, y + 2.5)], false, c, 1.2, *dash);
        l.text_at(a[0] + 30.0, y, 7.5, false, rgb(0.0, 0.0, 0.0), text);
        y -= 12.0;
    }
}

/// Tick spacing near `range / 5` from 1, 2, 5 × 10^k; at least 1 for whole numbers (counts of
/// runs in a histogram), where a tick at 0.5 would label a count that cannot occur.
fn tick(range: f64, whole: bool) -> f64 {
    let raw = range.abs().max(1e-9) / 5.0;
    let p = 10f64.powf(raw.log10().floor());
    let t = [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * p).find(|t| *t >= raw).unwrap_or(10.0 * p);
    if whole { t.max(1.0) } else { t }
}

/// An axis's range `lo..hi`, or for a constant quantity, which has none (a Monte Carlo study whose
/// inputs do not vary it), ±5 % about its value (±1 about zero): its ticks come from the range,
/// and a tick every 2e-10 drew five thousand grid lines and labels over the figure.
fn span(lo: f64, hi: f64) -> (f64, f64) {
    if hi - lo > 1e-9 * lo.abs().max(hi.abs()).max(1.0) {
        return (lo, hi);
    }
    let pad = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
    (lo - pad, hi + pad)
}

fn num(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    if s == "-0" { "0".into() } else { s }
}

/// A line plot of `series` (label, x values, y values) with axes, ticks and a legend.
pub fn plot(l: &mut Layout, a: [f32; 4], series: &[(String, Vec<f64>, Vec<f64>)], x_label: &str, y_label: &str) {
    let (left, bottom, right, top) = (42.0f32, 26.0f32, 8.0f32, 12.0 * series.len() as f32 + 12.0);
    let b = [a[0] + left, a[1] + bottom, a[2] - left - right, a[3] - bottom - top];
    frame(l, b);
    let finite = |v: &&f64| v.is_finite();
    let xs = series.iter().flat_map(|s| s.1.iter()).filter(finite);
    let ys = series.iter().flat_map(|s| s.2.iter()).filter(finite);
    let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    let (mut y0, mut y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    if !x0.is_finite() || !y0.is_finite() {
        return;
    }
    let (x0, x1) = span(x0, x1);
    (y0, y1) = span(y0.min(0.0), y1);
    let whole = series.iter().flat_map(|s| s.2.iter()).filter(finite).all(|v| v.fract() == 0.0);
    let (tx, ty) = (tick(x1 - x0, false), tick(y1 - y0, whole));
    let (y0, y1) = ((y0 / ty).floor() * ty, (y1 / ty).ceil() * ty);
    let mx = |x: f64| b[0] + ((x - x0) / (x1 - x0)) as f32 * b[2];
    let my = |y: f64| b[1] + ((y - y0) / (y1 - y0)) as f32 * b[3];
    let grey = rgb(0.85, 0.85, 0.85);
    let mut t = (x0 / tx).ceil() * tx;
    while t <= x1 + 1e-9 {
        stroke(l, vec![pt(mx(t), b[1]), pt(mx(t), b[1] + b[3])], false, &grey, 0.3, false);
        let s = num(t);
        let w = l.width(&s, 7.0, false);
        l.text_at(mx(t) - w / 2.0, b[1] - 9.0, 7.0, false, rgb(0.0, 0.0, 0.0), &s);
        t += tx;
    }
    let mut t = y0;
    while t <= y1 + 1e-9 {
        stroke(l, vec![pt(b[0], my(t)), pt(b[0] + b[2], my(t))], false, &grey, 0.3, false);
        let s = num(t);
        let w = l.width(&s, 7.0, false);
        l.text_at(b[0] - 4.0 - w, my(t) - 2.5, 7.0, false, rgb(0.0, 0.0, 0.0), &s);
        t += ty;
    }
    let w = l.width(x_label, 7.5, false);
    l.text_at(b[0] + b[2] / 2.0 - w / 2.0, a[1] + 3.0, 7.5, false, rgb(0.0, 0.0, 0.0), x_label);
    l.text_at(a[0], b[1] + b[3] + 4.0, 7.5, false, rgb(0.0, 0.0, 0.0), y_label);
    let mut keys = Vec::new();
    for (i, (name, xs, ys)) in series.iter().enumerate() {
        let pts = xs
            .iter()
            .zip(ys)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|(x, y)| pt(mx(*x), my(*y)))
            .collect();
        stroke(l, pts, false, &color(i), 1.0, false);
        keys.push((color(i), false, name.clone()));
    }
    let la = [b[0] + b[2] * 0.55, a[1], b[2] * 0.45, a[3]];
    legend(l, la, &keys);
}

#[cfg(test)]
mod tests {
    use super::{span, tick};

    /// A constant quantity's axis gets a range and a handful of ticks; a real range is kept.
    #[test]
    fn a_constant_quantity_gets_an_axis_of_a_few_ticks() {
        for v in [42.3, -7.5, 0.0, 1.2e5, 3e-4] {
            let (a, b) = span(v, v);
            assert!(a < v && v < b, "{v}: {a}..{b}");
            let ticks = (b - a) / tick(b - a, false);
            assert!((2.0..=12.0).contains(&ticks), "{v}: {ticks} ticks over {a}..{b}");
        }
        assert_eq!(span(1.0, 2.0), (1.0, 2.0));
        assert_eq!(span(0.0, 1e-6), (0.0, 1e-6));
    }

    #[test]
    fn ticks_are_round_and_counts_get_whole_ones() {
        assert_eq!(tick(2.0, false), 0.5);
        assert_eq!(tick(2.0, true), 1.0);
        assert_eq!(tick(40.0, true), 10.0);
        assert_eq!(tick(0.7, false), 0.2);
        assert!((tick(0.03, false) - 0.01).abs() < 1e-15);
    }
}
