//! Decoding a photo completely, upright, within memory limits.
//!
//! The probe reads only the header, so a truncated or corrupted file would pass it; the import
//! therefore decodes every pixel once before anything is stored. The `image` crate's own limits
//! are set from [`Limits`] as a second guard, for formats whose header could understate the
//! allocation (TIFF strips, WebP animation).

use std::io::Cursor;

use image::metadata::Orientation;
use image::{DynamicImage, ImageFormat, ImageReader, RgbaImage};

use crate::probe::{Limits, PhotoError, PhotoInfo, probe};

/// A decoded photo: what the probe found and the pixels turned for display.
#[derive(Clone, Debug)]
pub struct Photo {
    pub info: PhotoInfo,
    /// The pixels with the EXIF orientation applied: row 0 is the top of the scene as the
    /// photographer saw it. Every pixel coordinate in this crate refers to this image.
    pub upright: RgbaImage,
}

/// Decodes `bytes` fully and turns the pixels upright. `file` names the photo in messages.
pub fn decode(bytes: &[u8], file: &str, limits: &Limits) -> Result<Photo, PhotoError> {
    let info = probe(bytes, file, limits)?;
    let fail = |m: String| PhotoError { file: file.to_string(), message: m };
    let format = ImageFormat::from_mime_type(&info.mime).ok_or_else(|| fail(format!("{} is not read", info.mime)))?;
    if format == ImageFormat::Jpeg && !jpeg_is_complete(bytes) {
        // The JPEG decoder fills a cut-off scan with grey rather than failing; a photo used as
        // evidence must not be silently completed, so the end-of-image marker is required.
        return Err(fail("the JPEG data ends before the end-of-image marker (a truncated file)".into()));
    }
    let mut reader = ImageReader::with_format(Cursor::new(bytes), format);
    let mut lim = image::Limits::default();
    lim.max_image_width = Some(limits.max_side_px);
    lim.max_image_height = Some(limits.max_side_px);
    // RGBA at 8 bits per channel plus the decoder's own buffers.
    lim.max_alloc = Some(limits.max_pixels.saturating_mul(8));
    reader.limits(lim);
    let kind = info.mime.trim_start_matches("image/").to_uppercase();
    let mut img: DynamicImage = reader
        .decode()
        .map_err(|e| fail(format!("the {kind} data cannot be decoded (corrupted or truncated): {e}")))?;
    if (img.width(), img.height()) != (info.width_px, info.height_px) {
        return Err(fail(format!(
            "the header declares {} × {} pixels but the data holds {} × {}",
            info.width_px,
            info.height_px,
            img.width(),
            img.height()
        )));
    }
    if let Some(o) = Orientation::from_exif(info.orientation) {
        img.apply_orientation(o);
    }
    Ok(Photo { info, upright: img.to_rgba8() })
}

/// Whether a JPEG stream ends with its EOI marker (trailing padding after it is allowed).
fn jpeg_is_complete(bytes: &[u8]) -> bool {
    let tail = &bytes[bytes.len().saturating_sub(4096)..];
    tail.windows(2).any(|w| w == [0xFF, 0xD9])
}

/// A reduced copy for lists and the case page: the longer side at most `max_side_px`, PNG.
pub fn thumbnail_png(photo: &RgbaImage, max_side_px: u32) -> Vec<u8> {
    let (w, h) = photo.dimensions();
    let scale = f64::from(max_side_px) / f64::from(w.max(h));
    let small = if scale < 1.0 {
        let tw = ((f64::from(w) * scale).round() as u32).max(1);
        let th = ((f64::from(h) * scale).round() as u32).max(1);
        image::imageops::thumbnail(photo, tw, th)
    } else {
        photo.clone()
    };
    crate::png::encode(&small, &[])
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{ImageEncoder, Rgb, RgbImage};

    /// A 6 × 4 picture whose top-left pixel is red and the rest grey: after orientation the red
    /// pixel must be at the top left of the upright image whatever the EXIF tag says.
    fn stored_for(orientation: u8) -> RgbImage {
        // The camera stores pixels such that applying `orientation` makes them upright; build the
        // stored image by applying the inverse transform to the upright picture.
        let mut upright = RgbImage::from_pixel(6, 4, Rgb([128, 128, 128]));
        upright.put_pixel(0, 0, Rgb([255, 0, 0]));
        upright.put_pixel(5, 0, Rgb([0, 255, 0]));
        let all = [
            Orientation::NoTransforms,
            Orientation::FlipHorizontal,
            Orientation::Rotate180,
            Orientation::FlipVertical,
            Orientation::Rotate90FlipH,
            Orientation::Rotate90,
            Orientation::Rotate270FlipH,
            Orientation::Rotate270,
        ];
        let display = Orientation::from_exif(orientation).expect("1..=8");
        all.iter()
            .map(|&inv| {
                let mut d = DynamicImage::ImageRgb8(upright.clone());
                d.apply_orientation(inv);
                d.to_rgb8()
            })
            .find(|stored| {
                let mut d = DynamicImage::ImageRgb8(stored.clone());
                d.apply_orientation(display);
                d.to_rgb8() == upright
            })
            .expect("an inverse exists")
    }

    /// A minimal little-endian EXIF block with one Orientation entry.
    fn exif_orientation(o: u8) -> Vec<u8> {
        let mut e = b"II*\0\x08\0\0\0".to_vec();
        e.extend_from_slice(&1u16.to_le_bytes());
        e.extend_from_slice(&0x0112u16.to_le_bytes());
        e.extend_from_slice(&3u16.to_le_bytes());
        e.extend_from_slice(&1u32.to_le_bytes());
        e.extend_from_slice(&u32::from(o).to_le_bytes());
        e.extend_from_slice(&0u32.to_le_bytes());
        e
    }

    fn jpeg(img: &RgbImage, exif: Option<Vec<u8>>) -> Vec<u8> {
        let mut out = Vec::new();
        let mut enc = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 100);
        if let Some(e) = exif {
            enc.set_exif_metadata(e).expect("exif");
        }
        enc.write_image(img.as_raw(), img.width(), img.height(), image::ExtendedColorType::Rgb8).expect("jpeg");
        out
    }

    #[test]
    fn every_exif_orientation_displays_upright() {
        for o in 1..=8u8 {
            let bytes = jpeg(&stored_for(o), Some(exif_orientation(o)));
            let p = decode(&bytes, "o.jpg", &Limits::default()).expect("decoded");
            assert_eq!(p.info.orientation, o);
            assert_eq!(p.upright.dimensions(), (6, 4), "orientation {o}");
            let red = p.upright.get_pixel(0, 0);
            let green = p.upright.get_pixel(5, 0);
            assert!(red[0] > 200 && red[1] < 80, "orientation {o}: top-left {red:?}");
            assert!(green[1] > 200 && green[0] < 80, "orientation {o}: top-right {green:?}");
        }
    }

    #[test]
    fn truncated_and_corrupted_files_are_refused() {
        let img = RgbImage::from_fn(64, 48, |x, y| Rgb([(x * 4) as u8, (y * 5) as u8, 90]));
        let full = jpeg(&img, None);
        let cut = &full[..full.len() * 2 / 3];
        let e = decode(cut, "cut.jpg", &Limits::default()).expect_err("truncated JPEG");
        assert!(e.to_string().starts_with("cut.jpg: ") && e.message.contains("truncated"), "{e}");

        let mut png = Vec::new();
        image::codecs::png::PngEncoder::new(&mut png)
            .write_image(img.as_raw(), 64, 48, image::ExtendedColorType::Rgb8)
            .expect("png");
        let e = decode(&png[..png.len() - 40], "cut.png", &Limits::default()).expect_err("truncated PNG");
        assert!(e.message.contains("cannot be decoded"), "{e}");
        let mut bad = png.clone();
        for b in &mut bad[60..120] {
            *b ^= 0x5A;
        }
        let e = decode(&bad, "bad.png", &Limits::default()).expect_err("corrupted PNG");
        assert!(e.to_string().starts_with("bad.png: "), "{e}");
    }

    #[test]
    fn every_imported_format_decodes() {
        let img = RgbImage::from_fn(20, 10, |x, y| Rgb([(x * 12) as u8, (y * 25) as u8, 77]));
        let mut tiff = std::io::Cursor::new(Vec::new());
        image::codecs::tiff::TiffEncoder::new(&mut tiff)
            .write_image(img.as_raw(), 20, 10, image::ExtendedColorType::Rgb8)
            .expect("tiff");
        let mut webp = Vec::new();
        image::codecs::webp::WebPEncoder::new_lossless(&mut webp)
            .write_image(img.as_raw(), 20, 10, image::ExtendedColorType::Rgb8)
            .expect("webp");
        for (bytes, mime) in [(tiff.into_inner(), "image/tiff"), (webp, "image/webp"), (jpeg(&img, None), "image/jpeg")]
        {
            let p = decode(&bytes, "f", &Limits::default()).expect(mime);
            assert_eq!((p.info.mime.as_str(), p.upright.dimensions()), (mime, (20, 10)));
            // Lossless formats come back exactly.
            if mime != "image/jpeg" {
                assert_eq!(p.upright.get_pixel(7, 3).0[..3], img.get_pixel(7, 3).0);
            }
        }
    }

    #[test]
    fn a_thumbnail_keeps_the_aspect_ratio() {
        let img = RgbaImage::from_pixel(1000, 500, image::Rgba([1, 2, 3, 255]));
        let t = thumbnail_png(&img, 200);
        let back = image::load_from_memory(&t).expect("png");
        assert_eq!((back.width(), back.height()), (200, 100));
    }
}
