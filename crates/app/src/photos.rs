//! Photos of a case: the upright display copy, and the overlay of a run's contours on a photo,
//! shared by `recontour overlay` (files) and the desktop app (the case store).

use recontour_engine::SimResult;
use recontour_photo::overlay::{Overlay, OverlayRecord, PointsSpec, parse_spec, render};
use recontour_photo::{Limits, decode, thumbnail_png};
use recontour_store::{CasePhoto, NewPhoto, PhotoMeta, Store};
use serde::Serialize;

use crate::{AppError, Result, run_view};

/// A display copy of a stored photo, upright and at most `max_side_px` on its longer side.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct PhotoImage {
    /// `data:image/png;base64,…`, ready for an `<img>` (a byte array would cost four times the
    /// size in the IPC's JSON).
    pub data_url: String,
    /// The full upright size, in which every clicked pixel coordinate is given.
    pub width_px: u32,
    pub height_px: u32,
    /// Full-size pixels per pixel of this copy.
    pub scale: f64,
}

async fn case_photo(store: &Store, case: &str, photo_uuid: &str) -> Result<CasePhoto> {
    let d = store.case_detail(case).await?;
    d.photos
        .into_iter()
        .find(|p| p.uuid == photo_uuid)
        .ok_or_else(|| AppError::Input(vec![format!("case '{case}' has no photo {photo_uuid}")]))
}

/// Decodes a stored photo (its bytes checked against their hash by the store).
async fn stored_photo(store: &Store, p: &CasePhoto) -> Result<recontour_photo::Photo> {
    let bytes = store.blob(&p.sha256).await?;
    decode(&bytes, &p.original_name, &Limits::default()).map_err(|e| AppError::Input(vec![e.to_string()]))
}

/// The upright display copy of a case photo.
pub async fn photo_image(store: &Store, case: &str, photo_uuid: &str, max_side_px: u32) -> Result<PhotoImage> {
    let p = case_photo(store, case, photo_uuid).await?;
    display_copy(store, &p, display_side(max_side_px)).await
}

/// The longest side of a display copy, for the one asked for: from a 32 px icon to 8192 px,
/// beyond which no screen shows more and a data URL only grows.
fn display_side(max_side_px: u32) -> u32 {
    max_side_px.clamp(32, 8192)
}

async fn display_copy(store: &Store, p: &CasePhoto, side: u32) -> Result<PhotoImage> {
    let photo = stored_photo(store, p).await?;
    let (w, h) = photo.upright.dimensions();
    Ok(PhotoImage {
        data_url: data_url(&thumbnail_png(&photo.upright, side)),
        width_px: w,
        height_px: h,
        scale: f64::from(w.max(h).max(side)) / f64::from(side),
    })
}

/// Display copies already made, by the photo's content (its SHA-256) and size. The case page asks
/// for a thumbnail of every photo each time it is shown, and each one meant decoding the whole
/// photo again (a quarter of a second for ten megapixels). Stored photos never change (they are
/// content-addressed), so a copy stays right; the oldest go first once the copies together pass
/// `max_bytes`.
#[derive(Debug)]
pub struct DisplayCache {
    max_bytes: usize,
    inner: std::sync::Mutex<CacheInner>,
}

#[derive(Debug, Default)]
struct CacheInner {
    copies: std::collections::HashMap<(String, u32), PhotoImage>,
    /// Keys in the order they were made, oldest first.
    order: std::collections::VecDeque<(String, u32)>,
    bytes: usize,
    hits: u64,
}

impl Default for DisplayCache {
    /// 64 MB: a few hundred thumbnails and a dozen overlay-sized copies.
    fn default() -> Self {
        DisplayCache::new(64 << 20)
    }
}

impl DisplayCache {
    pub fn new(max_bytes: usize) -> Self {
        DisplayCache { max_bytes, inner: Default::default() }
    }

    /// [`photo_image`], from the cache when the same photo was shown at the same size before.
    pub async fn photo_image(
        &self,
        store: &Store,
        case: &str,
        photo_uuid: &str,
        max_side_px: u32,
    ) -> Result<PhotoImage> {
        let p = case_photo(store, case, photo_uuid).await?;
        let key = (p.sha256.clone(), display_side(max_side_px));
        {
            let mut c = self.lock();
            if let Some(img) = c.copies.get(&key).cloned() {
                c.hits += 1;
                return Ok(img);
            }
        }
        let img = display_copy(store, &p, key.1).await?;
        let mut c = self.lock();
        if !c.copies.contains_key(&key) {
            c.bytes += img.data_url.len();
            c.order.push_back(key.clone());
            c.copies.insert(key, img.clone());
            while c.bytes > self.max_bytes && c.order.len() > 1 {
                if let Some(old) = c.order.pop_front()
                    && let Some(gone) = c.copies.remove(&old)
                {
                    c.bytes -= gone.data_url.len();
                }
            }
        }
        Ok(img)
    }

    /// How many copies are kept, and how many requests they answered.
    pub fn stats(&self) -> (usize, u64) {
        let c = self.lock();
        (c.copies.len(), c.hits)
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, CacheInner> {
        // A panic while holding the lock leaves only whole entries behind: the cache stays usable.
        self.inner.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

fn data_url(png: &[u8]) -> String {
    use base64::Engine as _;
    format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(png))
}

/// Draws the overlay of vehicle `vehicle` of `result` on a photo; every name is for messages.
pub fn overlay(
    photo_bytes: &[u8],
    photo_name: &str,
    spec: &PointsSpec,
    result: &SimResult,
    result_sha256: &str,
    vehicle: &str,
    title: &str,
) -> Result<Overlay> {
    let photo =
        decode(photo_bytes, photo_name, &Limits::default()).map_err(|e| AppError::Input(vec![e.to_string()]))?;
    let v = result.vehicles.iter().find(|v| v.id == vehicle).ok_or_else(|| {
        let ids: Vec<&str> = result.vehicles.iter().map(|v| v.id.as_str()).collect();
        AppError::Input(vec![format!("the result has no vehicle '{vehicle}' (it has {})", ids.join(", "))])
    })?;
    let sha = recontour_store::sha256_hex(photo_bytes);
    render(&photo.upright, &sha, v, result_sha256, spec, title).map_err(|e| AppError::Input(vec![e]))
}

/// An overlay of a case photo: both pictures and the record, and the two case photos they were
/// stored as when asked to.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "ts", derive(ts_rs::TS))]
pub struct CaseOverlay {
    pub top_view_url: String,
    pub on_photo_url: String,
    pub record: OverlayRecord,
    /// The stored top view and photo view (empty for a preview).
    pub stored: Vec<CasePhoto>,
}

/// Draws the overlay of vehicle `vehicle` of run `run_uuid` on case photo `photo_uuid` from the
/// points document `spec_json`; with `save`, stores both pictures in the case as photos tagged
/// `overlay` (each PNG carries its record, see docs/photos.md).
pub async fn case_overlay(
    store: &Store,
    case: &str,
    photo_uuid: &str,
    run_uuid: &str,
    vehicle: &str,
    spec_json: &str,
    save: bool,
) -> Result<CaseOverlay> {
    let spec = parse_spec(spec_json, "the points").map_err(|e| AppError::Input(vec![e]))?;
    let d = store.case_detail(case).await?;
    if !d.runs.iter().any(|r| r.uuid == run_uuid) {
        return Err(AppError::Input(vec![format!("case '{case}' has no run {run_uuid}")]));
    }
    let p = case_photo(store, case, photo_uuid).await?;
    let rv = run_view(store, run_uuid).await?;
    let bytes = store.blob(&p.sha256).await?;
    let short: String = run_uuid.chars().take(8).collect();
    let title = format!(
        "Case {case}: vehicle {vehicle}, run {short} ({} v{}), on {}",
        rv.run.scenario_name, rv.run.scenario_version, p.original_name
    );
    let o = overlay(&bytes, &p.original_name, &spec, &rv.result, &rv.run.result_sha256, vehicle, &title)?;
    let (top, on) = (o.rectified_png(), o.photo_png());
    let mut stored = Vec::new();
    if save {
        let label = d.vehicles.iter().find(|v| v.label == vehicle).map(|v| v.label.clone());
        let stem = p.original_name.rsplit_once('.').map_or(p.original_name.as_str(), |(s, _)| s);
        let mut views = Vec::new();
        for (kind, png, caption) in
            [("top-view", &top, "true-scale top view"), ("on-photo", &on, "contours projected on the photo")]
        {
            views.push(NewPhoto {
                bytes: png,
                meta: image_meta(png)?,
                original_name: format!("{stem}-overlay-{vehicle}-{short}-{kind}.png"),
                caption: format!("Overlay of vehicle {vehicle}, run {short}, on {}: {caption}", p.original_name),
                vehicle_label: label.clone(),
                tags: vec![
                    "overlay".into(),
                    kind.into(),
                    format!("run:{run_uuid}"),
                    format!("vehicle:{vehicle}"),
                    format!("source:{photo_uuid}"),
                ],
            });
        }
        // Both views or neither: they are one overlay.
        stored = store.import_photos(case, &views).await?.into_iter().map(|i| i.photo).collect();
    }
    Ok(CaseOverlay { top_view_url: data_url(&top), on_photo_url: data_url(&on), record: o.record, stored })
}

fn image_meta(png: &[u8]) -> Result<PhotoMeta> {
    let i = recontour_photo::probe(png, "overlay.png", &Limits::default())
        .map_err(|e| AppError::Input(vec![e.to_string()]))?;
    Ok(PhotoMeta {
        mime: i.mime,
        width_px: i.width_px,
        height_px: i.height_px,
        orientation: i.orientation,
        exif_time: None,
        camera: None,
    })
}
