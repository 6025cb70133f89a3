//! PNG output with provenance: an overlay carries, inside the file, the exact inputs it was drawn
//! from (as UTF-8 `iTXt` chunks), so a copy that leaves the case can still be checked and redrawn.

use std::io::Cursor;

use image::RgbaImage;

/// Encodes RGBA pixels as PNG with the given `(keyword, text)` chunks.
pub fn encode(img: &RgbaImage, texts: &[(&str, &str)]) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, img.width(), img.height());
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        for (k, t) in texts {
            // Keywords are ours (short ASCII) and texts are JSON; the encoder refuses neither.
            enc.add_itxt_chunk((*k).to_string(), (*t).to_string()).expect("valid iTXt keyword");
        }
        let mut w = enc.write_header().expect("PNG header into memory");
        w.write_image_data(img.as_raw()).expect("PNG data into memory");
    }
    out
}

/// The UTF-8 text chunk `keyword` of a PNG, if present.
pub fn text(bytes: &[u8], keyword: &str) -> Option<String> {
    // `encode` writes the chunks before the image data, so the header read finds them.
    let reader = png::Decoder::new(Cursor::new(bytes)).read_info().ok()?;
    reader.info().utf8_text.iter().find(|c| c.keyword == keyword).and_then(|c| c.get_text().ok())
}

#[cfg(test)]
mod tests {
    #[test]
    fn text_chunks_round_trip() {
        let img = image::RgbaImage::from_pixel(3, 2, image::Rgba([9, 8, 7, 255]));
        let bytes = super::encode(&img, &[("recontour-overlay", "{\"a\":\"Škoda\"}")]);
        assert_eq!(super::text(&bytes, "recontour-overlay").as_deref(), Some("{\"a\":\"Škoda\"}"));
        assert_eq!(super::text(&bytes, "other"), None);
        assert_eq!(image::load_from_memory(&bytes).expect("png").to_rgba8(), img);
    }
}
