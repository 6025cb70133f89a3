//! The report of a case: gathered from the store, built by `recontour-report`, recorded in the
//! case. Shared by `recontour report` and the desktop app.

use rayon::prelude::*;
use recontour_photo::overlay::{OverlayRecord, PNG_KEYWORD};
use recontour_report::studies::ReportStudy;
use recontour_report::{Paper, ReportImage, ReportInput, ReportOptions};
use recontour_store::{CasePhoto, Report, Store};

use crate::{AppError, Result, run_view};

/// Longest side of a photo as printed: 170 mm at 240 dpi.
const PHOTO_PRINT_PX: u32 = 1600;

/// A built report and, when it was recorded, its entry in the case.
pub struct BuiltReport {
    pub pdf: Vec<u8>,
    pub report: Option<Report>,
    pub report_id: String,
    /// The run it reports and its title in the case, for [`record_built`].
    pub run_uuid: String,
    pub title: String,
}

fn now_unix() -> i64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs() as i64)
}

/// Builds the report of `run_uuid` (default: the case's latest RODM run) and, with `record`,
/// stores it in the case.
pub async fn build_report(
    store: &Store,
    case: &str,
    run_uuid: Option<&str>,
    paper: Paper,
    qualification: Option<String>,
    record: bool,
) -> Result<BuiltReport> {
    let detail = store.case_detail(case).await?;
    if record {
        detail.case.writable()?;
    }
    let run = match run_uuid {
        Some(u) => detail
            .runs
            .iter()
            .find(|r| r.uuid == u)
            .ok_or_else(|| AppError::Input(vec![format!("case '{case}' has no run {u}")]))?,
        None => {
            detail.runs.iter().filter(|r| r.model == "rodm").max_by(|a, b| a.created_at.cmp(&b.created_at)).ok_or_else(
                || AppError::Input(vec![format!("case '{case}' has no RODM run to report: run its scenario first")]),
            )?
        }
    }
    .clone();
    let view = run_view(store, &run.uuid).await?;
    let (_, scenario_json, result_json) = store.run_data(&run.uuid).await?;

    // The blobs first (the store is async), then every photo decoded and downsampled in
    // parallel: that is most of a report's time.
    let mut chosen = Vec::new();
    for p in &detail.photos {
        let is_overlay = p.tags.iter().any(|t| t == "overlay");
        if is_overlay && !p.tags.iter().any(|t| *t == format!("run:{}", run.uuid)) {
            continue; // an overlay of another run
        }
        chosen.push((p, is_overlay, store.blob(&p.sha256).await?));
    }
    let images: Vec<(bool, ReportImage)> = chosen
        .par_iter()
        .map(|(p, is_overlay, bytes)| report_image(p, *is_overlay, bytes).map(|img| (*is_overlay, img)))
        .collect::<Result<_>>()?;
    let (overlays, photos): (Vec<_>, Vec<_>) = images.into_iter().partition(|(o, _)| *o);
    let overlays = overlays.into_iter().map(|(_, i)| i).collect();
    let photos = photos.into_iter().map(|(_, i)| i).collect();

    let studies = crate::studies::studies_of(store, case, &run.scenario_uuid)
        .await?
        .into_iter()
        .map(|s| match s {
            crate::studies::StudyView::Montecarlo { run, input, result } => ReportStudy::Montecarlo {
                run_uuid: run.uuid,
                created_at: run.created_at,
                measured_rest: input
                    .scenario
                    .vehicles
                    .iter()
                    .map(|v| v.measured.as_ref().and_then(|m| m.rest).map(|r| [r.x_m, r.y_m]))
                    .collect(),
                result,
            },
            crate::studies::StudyView::Fit { run, result, .. } => {
                ReportStudy::Fit { run_uuid: run.uuid, created_at: run.created_at, result }
            }
        })
        .collect();

    let t = now_unix();
    // To the second, and numbered on when the case holds a report of that second already: the
    // minute alone gave two reports made in one minute the same identifier.
    let report_id = unique_id(&format!("{case}-R{}", recontour_report::utc_stamp(t)), |id| {
        detail.reports.iter().any(|r| r.title.starts_with(&format!("Report {id} ")))
    });
    let input = ReportInput {
        detail: &detail,
        run: &run,
        scenario: &view.scenario,
        scenario_json: &scenario_json,
        result: &view.result,
        result_json: &result_json,
        overlays,
        photos,
        studies,
        options: ReportOptions { paper, qualification },
        report_id: report_id.clone(),
        created_unix_s: t,
        created_text: recontour_report::utc_text(t),
    };
    let pdf = recontour_report::build(&input).map_err(|e| AppError::Input(vec![e.to_string()]))?;
    let title = format!("Report {report_id} ({} v{})", run.scenario_name, run.scenario_version);
    let mut built = BuiltReport { pdf, report: None, report_id, run_uuid: run.uuid.clone(), title };
    if record {
        record_built(store, case, &mut built).await?;
    }
    Ok(built)
}

/// `stamp`, or `stamp-2`, `stamp-3` … : the first that is not `taken`.
fn unique_id(stamp: &str, taken: impl Fn(&str) -> bool) -> String {
    std::iter::once(stamp.to_string())
        .chain((2..).map(|k| format!("{stamp}-{k}")))
        .find(|id| !taken(id))
        .unwrap_or_else(|| stamp.to_string())
}

/// Records a report built with `record` false in its case (the command line writes the file
/// first, so that a case never lists a report whose file could not be written).
pub async fn record_built(store: &Store, case: &str, built: &mut BuiltReport) -> Result<()> {
    built.report = Some(store.record_report(case, Some(&built.run_uuid), &built.title, &built.pdf).await?);
    Ok(())
}

async fn stored_pdf(store: &Store, case: &str, report_uuid: &str) -> Result<Vec<u8>> {
    let d = store.case_detail(case).await?;
    let rep = d
        .reports
        .iter()
        .find(|r| r.uuid == report_uuid)
        .ok_or_else(|| AppError::Input(vec![format!("case '{case}' has no report {report_uuid}")]))?;
    Ok(store.blob(&rep.pdf_sha256).await?)
}

/// Verifies a report stored in the case (its bytes are checked against their hash by the store).
pub async fn verify_stored(
    store: &Store,
    case: &str,
    report_uuid: &str,
) -> Result<recontour_report::verify::Verification> {
    let pdf = stored_pdf(store, case, report_uuid).await?;
    recontour_report::verify::verify(&pdf).map_err(|e| AppError::Input(vec![format!("report {report_uuid}: {e}")]))
}

/// Writes a stored report to `path` (a new `.pdf` file in an existing folder; written whole or
/// not at all, never over an existing file).
pub async fn save_stored(store: &Store, case: &str, report_uuid: &str, path: &std::path::Path) -> Result<()> {
    let pdf = stored_pdf(store, case, report_uuid).await?;
    let bad = |m: &str| AppError::Input(vec![format!("{}: {m}", path.display())]);
    if !path.is_absolute() {
        return Err(bad("give the full path of the file to write"));
    }
    if path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() != Some("pdf") {
        return Err(bad("the file name must end in .pdf"));
    }
    if path.exists() {
        return Err(bad("a file of that name exists already; choose another name"));
    }
    let dir = path.parent().filter(|d| d.is_dir()).ok_or_else(|| bad("the folder does not exist"))?;
    let tmp =
        dir.join(format!(".{}.part", path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()));
    let written = (|| {
        use std::io::Write;
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(&pdf)?;
        // On the disk before it takes the name: a crash after the rename must not leave an empty file.
        f.sync_all()
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(bad(&format!("cannot write: {e}")));
    }
    // A hard link takes the name only if no file has it (a rename would replace one that
    // appeared since the check above); where the file system has no links (FAT on a USB stick),
    // the rename.
    let named = match std::fs::hard_link(&tmp, path) {
        Ok(()) => std::fs::remove_file(&tmp).or(Ok(())),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            Err(std::io::Error::new(e.kind(), "a file of that name appeared meanwhile; choose another name"))
        }
        Err(_) => std::fs::rename(&tmp, path),
    };
    named.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        bad(&format!("cannot write: {e}"))
    })
}

/// A case photo as the report prints it: upright, photos (not overlays) downsampled for print.
fn report_image(p: &CasePhoto, is_overlay: bool, bytes: &[u8]) -> Result<ReportImage> {
    let photo = recontour_photo::decode(bytes, &p.original_name, &recontour_photo::Limits::default())
        .map_err(|e| AppError::Input(vec![e.to_string()]))?;
    let mut image = photo.upright;
    if !is_overlay && image.width().max(image.height()) > PHOTO_PRINT_PX {
        let k = f64::from(PHOTO_PRINT_PX) / f64::from(image.width().max(image.height()));
        let (w, h) = ((f64::from(image.width()) * k).round() as u32, (f64::from(image.height()) * k).round() as u32);
        // Area averaging: the right filter for a large reduction, and a tenth of Lanczos's
        // time (which was two thirds of a ten-photo report).
        image = image::imageops::thumbnail(&image, w.max(1), h.max(1));
    }
    let crush = recontour_photo::png::text(bytes, PNG_KEYWORD)
        .and_then(|t| serde_json::from_str::<OverlayRecord>(&t).ok())
        .filter(|_| p.tags.iter().any(|t| t == "top-view"))
        .and_then(|r| r.crush);
    let img = ReportImage {
        title: p.original_name.clone(),
        caption: [p.caption.as_str(), p.exif_time.as_deref().unwrap_or("")]
            .into_iter()
            .filter(|s| !s.is_empty())
            .collect::<Vec<_>>()
            .join(", taken "),
        sha256: p.sha256.clone(),
        image,
        crush,
    };
    Ok(img)
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_report_id_taken_in_the_case_is_numbered_on() {
        let taken = ["C-R20261224160500", "C-R20261224160500-2"];
        assert_eq!(super::unique_id("C-R20261224160500", |id| taken.contains(&id)), "C-R20261224160500-3");
        assert_eq!(super::unique_id("C-R20261224160501", |id| taken.contains(&id)), "C-R20261224160501");
    }
}
