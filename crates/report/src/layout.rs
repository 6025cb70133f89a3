//! A small flowing layout over printpdf's page operations: headings that feed the table of
//! contents, wrapped paragraphs, tables that break across pages with their header repeated,
//! figures and images. printpdf 0.12 draws but does not lay out (its layout engine comes with a
//! whole HTML stack), and a report needs only these few shapes.

use printpdf::{
    Color, FontId, LinePoint, Op, ParsedFont, PdfFontHandle, Point, Pt, Rect, Rgb, TextItem, TextMatrix, XObjectId,
    XObjectTransform,
};

/// Paper sizes, in points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Paper {
    A4,
    Letter,
}

impl Paper {
    pub fn size_pt(self) -> (f32, f32) {
        match self {
            Paper::A4 => (595.28, 841.89),
            Paper::Letter => (612.0, 792.0),
        }
    }
    pub fn parse(s: &str) -> Option<Paper> {
        match s.to_ascii_lowercase().as_str() {
            "a4" => Some(Paper::A4),
            "letter" | "us-letter" => Some(Paper::Letter),
            _ => None,
        }
    }
}

pub const MARGIN: f32 = 56.7;
const TOP: f32 = 64.0;
const BOTTOM: f32 = 64.0;
pub const BODY: f32 = 9.5;

/// A font with the metrics to measure what it writes.
pub struct Face<'a> {
    pub id: FontId,
    pub font: &'a ParsedFont,
}

impl Face<'_> {
    /// Width in points, computed as printpdf writes the widths (advance · 1000 / em, per glyph).
    pub fn width(&self, text: &str, size: f32) -> f32 {
        let upm = f32::from(self.font.pdf_font_metrics.units_per_em);
        let w: i64 = text
            .chars()
            .map(|c| {
                let gid = self.font.lookup_glyph_index(c as u32).unwrap_or(0);
                (f32::from(self.font.get_glyph_width(gid).unwrap_or(0)) * 1000.0 / upm) as i64
            })
            .sum();
        w as f32 / 1000.0 * size
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    Left,
    Right,
}

/// A table column: title, share of the content width, alignment.
pub struct Col<'a> {
    pub title: &'a str,
    pub share: f32,
    pub align: Align,
}

pub struct TocEntry {
    pub level: u8,
    pub title: String,
    /// Index into the content pages.
    pub page: usize,
}

pub struct Layout<'a> {
    pub regular: Face<'a>,
    pub bold: Face<'a>,
    pub w: f32,
    pub h: f32,
    pub pages: Vec<Vec<Op>>,
    pub y: f32,
    pub toc: Vec<TocEntry>,
    /// Section numbers of the current heading levels.
    numbers: [u32; 3],
}

pub fn rgb(r: f32, g: f32, b: f32) -> Color {
    Color::Rgb(Rgb::new(r, g, b, None))
}

pub fn pt(x: f32, y: f32) -> LinePoint {
    LinePoint { p: Point { x: Pt(x), y: Pt(y) }, bezier: false }
}

impl<'a> Layout<'a> {
    pub fn new(regular: Face<'a>, bold: Face<'a>, paper: Paper) -> Layout<'a> {
        let (w, h) = paper.size_pt();
        Layout { regular, bold, w, h, pages: vec![Vec::new()], y: h - TOP, toc: Vec::new(), numbers: [0; 3] }
    }

    pub fn content_width(&self) -> f32 {
        self.w - 2.0 * MARGIN
    }

    fn ops(&mut self) -> &mut Vec<Op> {
        self.pages.last_mut().expect("a page")
    }

    pub fn new_page(&mut self) {
        self.pages.push(Vec::new());
        self.y = self.h - TOP;
    }

    /// Starts a new page unless `height` points fit above the bottom margin.
    pub fn ensure(&mut self, height: f32) {
        if self.y - height < BOTTOM {
            self.new_page();
        }
    }

    /// Text at an absolute position (baseline), on the current page.
    pub fn text_at(&mut self, x: f32, y: f32, size: f32, bold: bool, color: Color, s: &str) {
        let id = if bold { self.bold.id.clone() } else { self.regular.id.clone() };
        text_ops(self.ops(), &id, x, y, size, color, s);
    }

    pub fn width(&self, s: &str, size: f32, bold: bool) -> f32 {
        if bold { self.bold.width(s, size) } else { self.regular.width(s, size) }
    }

    /// `s` broken into lines no wider than `width` at spaces; a longer word is broken anywhere.
    pub fn wrap(&self, s: &str, size: f32, bold: bool, width: f32) -> Vec<String> {
        let mut out = Vec::new();
        for para in s.split('\n') {
            let mut line = String::new();
            for word in para.split(' ') {
                let cand = if line.is_empty() { word.to_string() } else { format!("{line} {word}") };
                if self.width(&cand, size, bold) <= width {
                    line = cand;
                    continue;
                }
                if !line.is_empty() {
                    out.push(std::mem::take(&mut line));
                }
                // A word wider than the line (a hash): cut it into pieces that fit.
                let mut piece = String::new();
                for c in word.chars() {
                    piece.push(c);
                    if self.width(&piece, size, bold) > width {
                        piece.pop();
                        out.push(std::mem::take(&mut piece));
                        piece.push(c);
                    }
                }
                line = piece;
            }
            out.push(line);
        }
        out
    }

    /// A numbered heading (levels 1 and 2), kept with the next 60 points, entered in the contents.
    pub fn heading(&mut self, level: u8, title: &str) {
        let lvl = usize::from(level.clamp(1, 2)) - 1;
        self.numbers[lvl] += 1;
        for n in &mut self.numbers[lvl + 1..] {
            *n = 0;
        }
        let number =
            if lvl == 0 { format!("{}", self.numbers[0]) } else { format!("{}.{}", self.numbers[0], self.numbers[1]) };
        let size = if lvl == 0 { 14.0 } else { 11.0 };
        if lvl == 0 && self.y < self.h - TOP - 1.0 {
            self.y -= 10.0;
        }
        self.ensure(size + 70.0);
        self.y -= size + 4.0;
        let full = format!("{number}  {title}");
        self.text_at(MARGIN, self.y, size, true, rgb(0.05, 0.15, 0.35), &full);
        self.y -= 8.0;
        let page = self.pages.len() - 1;
        self.toc.push(TocEntry { level: level.clamp(1, 2), title: full, page });
    }

    /// A paragraph of body text.
    pub fn para(&mut self, s: &str) {
        self.para_sized(s, BODY, false);
    }

    pub fn para_sized(&mut self, s: &str, size: f32, bold: bool) {
        let lh = size * 1.35;
        for line in self.wrap(s, size, bold, self.content_width()) {
            self.ensure(lh);
            self.y -= lh;
            self.text_at(MARGIN, self.y + 0.25 * size, size, bold, rgb(0.0, 0.0, 0.0), &line);
        }
        self.y -= 0.5 * size;
    }

    /// A table; rows that do not fit go to the next page with the header repeated.
    pub fn table(&mut self, cols: &[Col], rows: &[Vec<String>]) {
        let size = 8.5;
        let lh = size * 1.3;
        let cw = self.content_width();
        let total: f32 = cols.iter().map(|c| c.share).sum();
        let widths: Vec<f32> = cols.iter().map(|c| c.share / total * cw).collect();
        let cells = |l: &Layout, row: &[String], bold: bool| -> Vec<Vec<String>> {
            row.iter().zip(&widths).map(|(t, w)| l.wrap(t, size, bold, w - 6.0)).collect()
        };
        let header: Vec<String> = cols.iter().map(|c| c.title.to_string()).collect();
        let head_cells = cells(self, &header, true);
        let head_h = head_cells.iter().map(Vec::len).max().unwrap_or(1) as f32 * lh + 4.0;
        let draw_row = |l: &mut Layout, lines: &[Vec<String>], h: f32, bold: bool, shade: Option<f32>| {
            let top = l.y;
            if let Some(g) = shade {
                let r = Rect {
                    mode: Some(printpdf::PaintMode::Fill),
                    ..Rect::from_xywh(Pt(MARGIN), Pt(top - h), Pt(cw), Pt(h))
                };
                l.ops().push(Op::SetFillColor { col: rgb(g, g, g) });
                l.ops().push(Op::DrawRectangle { rectangle: r });
            }
            let mut x = MARGIN;
            for ((cell, w), col) in lines.iter().zip(&widths).zip(cols) {
                for (k, line) in cell.iter().enumerate() {
                    let y = top - lh * (k as f32 + 1.0) + 0.3 * size - 1.0;
                    let tx = match col.align {
                        Align::Left => x + 3.0,
                        Align::Right => x + w - 3.0 - l.width(line, size, bold),
                    };
                    l.text_at(tx, y, size, bold, rgb(0.0, 0.0, 0.0), line);
                }
                x += w;
            }
            l.y -= h;
            l.hline(l.y, 0.3, 0.75);
        };
        self.ensure(head_h + lh * 2.0);
        draw_row(self, &head_cells, head_h, true, Some(0.88));
        for (i, row) in rows.iter().enumerate() {
            let lines = cells(self, row, false);
            let h = lines.iter().map(Vec::len).max().unwrap_or(1) as f32 * lh + 3.0;
            if self.y - h < BOTTOM {
                self.new_page();
                draw_row(self, &head_cells, head_h, true, Some(0.88));
            }
            draw_row(self, &lines, h, false, (i % 2 == 1).then_some(0.96));
        }
        self.y -= 8.0;
    }

    pub fn hline(&mut self, y: f32, width: f32, grey: f32) {
        let (x0, x1) = (MARGIN, self.w - MARGIN);
        let ops = self.ops();
        ops.push(Op::SetOutlineColor { col: rgb(grey, grey, grey) });
        ops.push(Op::SetOutlineThickness { pt: Pt(width) });
        ops.push(Op::DrawLine { line: printpdf::Line { points: vec![pt(x0, y), pt(x1, y)], is_closed: false } });
    }

    /// Reserves `height` points of the content width for a drawing and hands its box
    /// (x, y of the lower-left corner, width, height) with the page's operations to `draw`.
    pub fn figure(&mut self, height: f32, caption: &str, draw: impl FnOnce(&mut Layout, [f32; 4])) {
        self.ensure(height + 24.0);
        let area = [MARGIN, self.y - height, self.content_width(), height];
        draw(self, area);
        self.y -= height + 4.0;
        self.para_sized(caption, 8.0, false);
    }

    /// An image `id` of `px` pixels, `width` points wide, with a caption.
    pub fn image(&mut self, id: &XObjectId, px: (u32, u32), width: f32, caption: &str) {
        let height = width * px.1 as f32 / px.0 as f32;
        let (width, height) = if height > self.h - TOP - BOTTOM - 40.0 {
            let h = self.h - TOP - BOTTOM - 40.0;
            (h * px.0 as f32 / px.1 as f32, h)
        } else {
            (width, height)
        };
        self.ensure(height + 24.0);
        let y = self.y - height;
        self.ops().push(Op::UseXobject {
            id: id.clone(),
            transform: XObjectTransform {
                translate_x: Some(Pt(MARGIN)),
                translate_y: Some(Pt(y)),
                dpi: Some(72.0),
                scale_x: Some(width / px.0 as f32),
                scale_y: Some(height / px.1 as f32),
                ..Default::default()
            },
        });
        self.y = y - 4.0;
        self.para_sized(caption, 8.0, false);
    }

    /// Raw operations on the current page (drawings inside a figure box).
    pub fn push(&mut self, op: Op) {
        self.ops().push(op);
    }
}

pub fn text_ops(ops: &mut Vec<Op>, font: &FontId, x: f32, y: f32, size: f32, color: Color, s: &str) {
    ops.push(Op::StartTextSection);
    ops.push(Op::SetFillColor { col: color });
    ops.push(Op::SetFont { font: PdfFontHandle::External(font.clone()), size: Pt(size) });
    ops.push(Op::SetTextMatrix { matrix: TextMatrix::Translate(Pt(x), Pt(y)) });
    ops.push(Op::ShowText { items: vec![TextItem::Text(s.to_string())] });
    ops.push(Op::EndTextSection);
}
