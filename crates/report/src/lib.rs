//! # recontour-report
//!
//! The court-ready PDF of a case's run: cover, contents, summary of findings, case facts,
//! vehicles with their sources, the scenario's inputs, the method statement, results and balances,
//! vector figures (impact configuration, maximum intrusion, rest positions computed against
//! measured, deformed contours, kinematic plots, COCA), the photos and overlays, and an appendix
//! with the engine, the hashes and the case's audit trail. The scenario and result are embedded
//! as file attachments with a manifest of their hashes, so [`verify`] can re-run the one and
//! compare with the other.
//!
//! printpdf writes the pages (DejaVu Sans embedded whole, so every name in the case renders);
//! lopdf adds what printpdf lacks: the attachments, a fixed document identifier, PDF 1.7.

pub mod figures;
pub mod layout;
mod sections;
pub mod studies;
pub mod verify;

use lopdf::{Object, Stream, StringFormat, dictionary};
use printpdf::{FontId, OffsetDateTime, ParsedFont, PdfDocument, PdfFont, PdfPage, PdfSaveOptions, XObject, XObjectId};
use rayon::prelude::*;
use recontour_engine::{Scenario, SimResult};
use recontour_store::{CaseDetail, Run};
use serde::{Deserialize, Serialize};

pub use layout::Paper;

pub const MANIFEST_FORMAT: &str = "recontour-report-manifest/1";
pub const SCENARIO_ATTACHMENT: &str = "scenario.json";
pub const RESULT_ATTACHMENT: &str = "result.json";
pub const MANIFEST_ATTACHMENT: &str = "manifest.json";

static REGULAR: &[u8] = recontour_photo::overlay::DEJAVU_SANS;
static BOLD: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans-Bold.ttf");

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{0}")]
    Input(String),
    #[error("the PDF could not be written: {0}")]
    Pdf(String),
}

/// A picture for the report, already decoded upright.
pub struct ReportImage {
    pub title: String,
    pub caption: String,
    pub sha256: String,
    pub image: image::RgbaImage,
    /// An overlay's crush comparison, printed under it.
    pub crush: Option<recontour_photo::crush::CrushComparison>,
}

/// Choices of the expert for this report.
#[derive(Clone, Debug)]
pub struct ReportOptions {
    pub paper: Paper,
    /// The expert's qualification as it should stand on the cover.
    pub qualification: Option<String>,
}

/// Everything a report is built from.
pub struct ReportInput<'a> {
    pub detail: &'a CaseDetail,
    pub run: &'a Run,
    /// The scenario as simulated (library vehicles resolved) and its stored text.
    pub scenario: &'a Scenario,
    pub scenario_json: &'a str,
    pub result: &'a SimResult,
    pub result_json: &'a str,
    pub overlays: Vec<ReportImage>,
    pub photos: Vec<ReportImage>,
    /// Monte Carlo studies and fits recorded for the run's scenario version, oldest first.
    pub studies: Vec<studies::ReportStudy>,
    pub options: ReportOptions,
    pub report_id: String,
    /// Creation time: seconds since 1970 (UTC) and as printed.
    pub created_unix_s: i64,
    pub created_text: String,
}

/// What the report promises about its attachments; embedded beside them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct Manifest {
    pub format: String,
    pub report_id: String,
    pub case_number: String,
    pub run_uuid: String,
    pub engine: String,
    pub engine_version: String,
    /// SHA-256 of the attached files' bytes.
    pub scenario_file_sha256: String,
    pub result_file_sha256: String,
    /// The result's own `scenario_sha256` (of the canonical scenario, docs/formats.md).
    pub scenario_sha256: String,
    pub history: bool,
}

/// Deflate level of the pictures' pixels. printpdf deflates them at the best level (9), one after
/// the other: 1.35 s of a ten-photo report's 2.4 s. Here they are deflated in parallel, at a
/// level that suits photographs, whose sensor noise no level removes: on a 1600 × 1067 test
/// picture with noise of 3 grey levels (zlib, measured), levels 6 and 9 leave 77.7 % of the
/// bytes, level 3 leaves 74.3 % in two thirds of the time. Flat drawings deflate less at level 3
/// (1.7 % against 0.8 %), which on such pictures is a few tens of kilobytes.
const PICTURE_DEFLATE_LEVEL: u32 = 3;

/// A picture as a PDF image XObject with its pixels deflated. Photos are evidence: lossless, so a
/// photo prints with the pixels the case holds (downsampled for print by the caller, never
/// recoloured or re-encoded lossily).
/// An opaque picture goes in as RGB alone; one with transparency gets its alpha as a soft mask.
fn image_xobject(img: &image::RgbaImage) -> std::io::Result<XObject> {
    use printpdf::{DictItem, ExternalStream, ExternalXObject, Px};
    let (w, h) = img.dimensions();
    let rgb: Vec<u8> = img.pixels().flat_map(|p| [p.0[0], p.0[1], p.0[2]]).collect();
    let picture = |colour_space: &str, pixels: &[u8]| {
        let mut dict = std::collections::BTreeMap::new();
        for (k, v) in [
            ("Type", DictItem::Name(b"XObject".to_vec())),
            ("Subtype", DictItem::Name(b"Image".to_vec())),
            ("Width", DictItem::Int(i64::from(w))),
            ("Height", DictItem::Int(i64::from(h))),
            ("ColorSpace", DictItem::Name(colour_space.as_bytes().to_vec())),
            ("BitsPerComponent", DictItem::Int(8)),
            ("Filter", DictItem::Name(b"FlateDecode".to_vec())),
        ] {
            dict.insert(k.to_string(), v);
        }
        Ok::<_, std::io::Error>(ExternalStream { dict, content: deflate(pixels)?, compress: false })
    };
    let mut stream = picture("DeviceRGB", &rgb)?;
    if img.pixels().any(|p| p.0[3] != 255) {
        let alpha: Vec<u8> = img.pixels().map(|p| p.0[3]).collect();
        stream.dict.insert("SMask".into(), DictItem::Stream { stream: picture("DeviceGray", &alpha)? });
    }
    Ok(XObject::External(ExternalXObject {
        stream,
        width: Some(Px(w as usize)),
        height: Some(Px(h as usize)),
        dpi: None,
    }))
}

fn deflate(bytes: &[u8]) -> std::io::Result<Vec<u8>> {
    use std::io::Write;
    let mut e = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::new(PICTURE_DEFLATE_LEVEL));
    e.write_all(bytes)?;
    e.finish()
}

/// Builds the PDF.
pub fn build(input: &ReportInput) -> Result<Vec<u8>, ReportError> {
    let mut warnings = Vec::new();
    let regular = ParsedFont::from_bytes(REGULAR, 0, &mut warnings).ok_or(ReportError::Pdf("the font".into()))?;
    let bold = ParsedFont::from_bytes(BOLD, 0, &mut warnings).ok_or(ReportError::Pdf("the bold font".into()))?;
    let case = &input.detail.case;
    let mut doc = PdfDocument::new(&format!("{} — {}", case.case_number, case.fields.title));
    // Fixed resource names (printpdf's are random) so that the same input gives the same bytes.
    let (rid, bid) = (FontId("FDejaVuSans".into()), FontId("FDejaVuSansBold".into()));
    doc.resources.fonts.map.insert(rid.clone(), PdfFont::new(regular.clone()));
    doc.resources.fonts.map.insert(bid.clone(), PdfFont::new(bold.clone()));
    let pictures: Vec<&ReportImage> = input.overlays.iter().chain(&input.photos).collect();
    let xobjects: Vec<XObject> = pictures
        .par_iter()
        .map(|img| image_xobject(&img.image).map_err(|e| ReportError::Pdf(format!("image '{}': {e}", img.title))))
        .collect::<Result<_, _>>()?;
    let mut image_ids = Vec::new();
    for (k, x) in xobjects.into_iter().enumerate() {
        let id = XObjectId(format!("Im{k}"));
        doc.resources.xobjects.map.insert(id.clone(), x);
        image_ids.push(id);
    }

    let mut l = layout::Layout::new(
        layout::Face { id: rid.clone(), font: &regular },
        layout::Face { id: bid.clone(), font: &bold },
        input.options.paper,
    );
    sections::content(&mut l, input, &image_ids);
    let content = std::mem::take(&mut l.pages);
    let toc = std::mem::take(&mut l.toc);
    // Cover and contents come first; content page k is page k + 3.
    let front = 2;
    let total = content.len() + front;
    let mut pages = Vec::with_capacity(total);
    l.pages = vec![Vec::new()];
    sections::cover(&mut l, input);
    pages.push(std::mem::take(&mut l.pages).remove(0));
    l.pages = vec![Vec::new()];
    sections::contents(&mut l, &toc, front);
    pages.push(std::mem::take(&mut l.pages).remove(0));
    pages.extend(content);
    let (w, h) = input.options.paper.size_pt();
    let pdf_pages: Vec<PdfPage> = pages
        .into_iter()
        .enumerate()
        .map(|(i, mut ops)| {
            sections::footer(&mut ops, &l, input, i + 1, total);
            PdfPage::new(printpdf::Pt(w).into(), printpdf::Pt(h).into(), ops)
        })
        .collect();
    doc.with_pages(pdf_pages);
    for e in toc.iter().filter(|e| e.level == 1) {
        doc.add_bookmark(&e.title, e.page + front + 1);
    }

    let t = OffsetDateTime::from_unix_timestamp(input.created_unix_s).map_err(|e| ReportError::Pdf(e.to_string()))?;
    let info = &mut doc.metadata.info;
    info.document_title = format!("Accident reconstruction report {} — {}", case.case_number, case.fields.title);
    info.author = case.fields.expert.clone().unwrap_or_default();
    info.subject = format!(
        "Reconstruction of case {} with the RODM impact model, run {}, report {}",
        case.case_number, input.run.uuid, input.report_id
    );
    info.keywords = vec!["accident reconstruction".into(), "RODM".into(), case.case_number.clone()];
    info.creator = "Recontour".into();
    info.producer = format!("Recontour {} (printpdf)", env!("CARGO_PKG_VERSION"));
    info.creation_date = t;
    info.modification_date = t;

    let opts = PdfSaveOptions {
        optimize: true,
        subset_fonts: false,
        secure: true,
        // The pictures come deflated (`image_xobject`): printpdf has none of its own to optimise.
        image_optimization: None,
    };
    let mut save_warnings = Vec::new();
    let mut lo = doc.to_lopdf_document(&opts, &mut save_warnings);
    let manifest = manifest(input);
    let manifest_json = serde_json::to_string_pretty(&manifest).map_err(|e| ReportError::Pdf(e.to_string()))?;
    let date = pdf_date(input.created_unix_s);
    attach(
        &mut lo,
        &[
            (MANIFEST_ATTACHMENT, manifest_json.as_bytes(), "What the report promises: the attachments' hashes"),
            (RESULT_ATTACHMENT, input.result_json.as_bytes(), "The recontour-result/1 of the run, as stored"),
            (SCENARIO_ATTACHMENT, input.scenario_json.as_bytes(), "The recontour-scenario/1 as simulated"),
        ],
        &date,
    )
    .map_err(|e| ReportError::Pdf(e.to_string()))?;
    let id = Object::string_literal(input.report_id.clone());
    lo.trailer.set("ID", vec![id.clone(), id]);
    lo.compress();
    let mut out = Vec::new();
    lo.save_to(&mut out).map_err(|e| ReportError::Pdf(e.to_string()))?;
    Ok(out)
}

pub fn manifest(input: &ReportInput) -> Manifest {
    Manifest {
        format: MANIFEST_FORMAT.into(),
        report_id: input.report_id.clone(),
        case_number: input.detail.case.case_number.clone(),
        run_uuid: input.run.uuid.clone(),
        engine: input.result.engine.name.clone(),
        engine_version: input.result.engine.version.clone(),
        scenario_file_sha256: recontour_store::sha256_hex(input.scenario_json.as_bytes()),
        result_file_sha256: recontour_store::sha256_hex(input.result_json.as_bytes()),
        scenario_sha256: input.result.scenario_sha256.clone(),
        history: input.result.history.is_some(),
    }
}

/// `YYYY-MM-DD HH:MM UTC` of a time in seconds since 1970.
pub fn utc_text(unix_s: i64) -> String {
    let d = pdf_date(unix_s);
    format!("{}-{}-{} {}:{} UTC", &d[2..6], &d[6..8], &d[8..10], &d[10..12], &d[12..14])
}

/// `YYYYMMDDHHMMSS` in UTC, for identifiers.
pub fn utc_stamp(unix_s: i64) -> String {
    pdf_date(unix_s)[2..16].to_string()
}

fn pdf_date(unix_s: i64) -> String {
    let (days, secs) = (unix_s.div_euclid(86_400), unix_s.rem_euclid(86_400));
    // Civil date from days since 1970 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("D:{y:04}{m:02}{d:02}{:02}{:02}{:02}Z", secs / 3600, secs / 60 % 60, secs % 60)
}

fn text_string(s: &str) -> Object {
    if s.is_ascii() {
        Object::string_literal(s)
    } else {
        let mut b = vec![0xFE, 0xFF];
        for u in s.encode_utf16() {
            b.extend(u.to_be_bytes());
        }
        Object::String(b, StringFormat::Hexadecimal)
    }
}

/// Adds files as document attachments (an `/EmbeddedFiles` name tree and `/AF`).
fn attach(doc: &mut lopdf::Document, files: &[(&str, &[u8], &str)], date: &str) -> lopdf::Result<()> {
    let mut files = files.to_vec();
    files.sort_by(|a, b| a.0.cmp(b.0));
    let (mut names, mut af) = (Vec::new(), Vec::new());
    for (name, data, desc) in files {
        let ef = doc.add_object(Stream::new(
            dictionary! {
                "Type" => "EmbeddedFile",
                "Subtype" => "application/json",
                "Params" => dictionary! { "Size" => data.len() as i64, "ModDate" => Object::string_literal(date) },
            },
            data.to_vec(),
        ));
        let fs = doc.add_object(dictionary! {
            "Type" => "Filespec", "F" => Object::string_literal(name), "UF" => text_string(name),
            "Desc" => text_string(desc), "AFRelationship" => "Data", "EF" => dictionary! { "F" => ef, "UF" => ef },
        });
        names.push(text_string(name));
        names.push(Object::Reference(fs));
        af.push(Object::Reference(fs));
    }
    let tree = doc.add_object(dictionary! { "Names" => names });
    let cat = doc.catalog_mut()?;
    let mut nd = cat.get(b"Names").and_then(Object::as_dict).cloned().unwrap_or_default();
    nd.set("EmbeddedFiles", tree);
    cat.set("Names", nd);
    cat.set("AF", af);
    cat.set("PageMode", "UseOutlines");
    doc.version = "1.7".into();
    Ok(())
}
