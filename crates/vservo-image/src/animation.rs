//! Animations of a run: frames downsampled and written as one animated
//! PNG (APNG, played by every current browser in an `<img>`).

use crate::{GrayImage, ImageError, Result};

/// The image reduced by `factor` in each direction, each pixel the mean of
/// a `factor x factor` block (rounded); trailing rows and columns that do
/// not fill a block are dropped.
///
/// Error [`ImageError::InvalidParameter`] for `factor = 0` or a factor
/// larger than the image.
pub fn downsample(img: &GrayImage, factor: u32) -> Result<GrayImage> {
    if factor == 0 || factor > img.width() || factor > img.height() {
        return Err(ImageError::InvalidParameter {
            what: "downsampling factor",
            reason: format!("must be in 1..={}, got {factor}", img.width().min(img.height())),
        });
    }
    let (w, h) = (img.width() / factor, img.height() / factor);
    let mut out = GrayImage::new(w, h)?;
    let f = factor as usize;
    let n = (f * f) as u32;
    for i in 0..h {
        for j in 0..w {
            let mut acc = 0u32;
            for r in 0..factor {
                let row = img.row(i * factor + r);
                acc += row[j as usize * f..(j as usize + 1) * f].iter().map(|&g| u32::from(g)).sum::<u32>();
            }
            out.row_mut(i)[j as usize] = ((acc + n / 2) / n) as u8;
        }
    }
    Ok(out)
}

/// Encodes `frames` (all of one size) as an APNG that loops forever,
/// `delay_ms` milliseconds per frame.
///
/// Errors: [`ImageError::InvalidParameter`] for no frame,
/// [`ImageError::SizeMismatch`] for frames of different sizes,
/// [`ImageError::Encode`] from the encoder.
pub fn encode_apng(frames: &[GrayImage], delay_ms: u16) -> Result<Vec<u8>> {
    let first = frames
        .first()
        .ok_or_else(|| ImageError::InvalidParameter { what: "animation", reason: "needs at least one frame".into() })?;
    let (w, h) = (first.width(), first.height());
    if let Some(f) = frames.iter().find(|f| (f.width(), f.height()) != (w, h)) {
        return Err(ImageError::SizeMismatch { expected: (w, h), got: (f.width(), f.height()) });
    }
    let enc = |e: png::EncodingError| ImageError::Encode(e.to_string());
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, w, h);
        encoder.set_color(png::ColorType::Grayscale);
        encoder.set_depth(png::BitDepth::Eight);
        let count = u32::try_from(frames.len())
            .map_err(|_| ImageError::InvalidParameter { what: "animation", reason: "too many frames".into() })?;
        encoder.set_animated(count, 0).map_err(enc)?;
        encoder.set_frame_delay(delay_ms, 1000).map_err(enc)?;
        let mut writer = encoder.write_header().map_err(enc)?;
        for f in frames {
            writer.write_image_data(f.as_slice()).map_err(enc)?;
        }
        writer.finish().map_err(enc)?;
    }
    Ok(out)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn downsample_averages_blocks() {
        let data: Vec<u8> = (0..16).map(|k| (k * 10) as u8).collect();
        let img = GrayImage::from_vec(4, 4, data).unwrap();
        let half = downsample(&img, 2).unwrap();
        assert_eq!((half.width(), half.height()), (2, 2));
        // block (0,0): 0, 10, 40, 50 -> 25
        assert_eq!(half.as_slice(), &[25, 45, 105, 125]);
        assert!(downsample(&img, 0).is_err());
        assert!(downsample(&img, 5).is_err());
    }

    #[test]
    fn apng_has_an_animation_control_chunk_and_decodes() {
        let a = GrayImage::filled(8, 6, 10).unwrap();
        let b = GrayImage::filled(8, 6, 200).unwrap();
        let bytes = encode_apng(&[a.clone(), b, a], 100).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        // acTL: 3 frames, loop forever; one fcTL per frame
        let at = bytes.windows(4).position(|w| w == b"acTL").unwrap();
        assert_eq!(&bytes[at + 4..at + 12], &[0, 0, 0, 3, 0, 0, 0, 0]);
        assert_eq!(bytes.windows(4).filter(|w| *w == b"fcTL").count(), 3);
        // a still-PNG decoder reads the first frame
        let still = GrayImage::decode(&bytes).unwrap();
        assert_eq!(still.as_slice(), &[10; 48]);
        let wrong = GrayImage::filled(4, 6, 0).unwrap();
        assert!(matches!(
            encode_apng(&[GrayImage::filled(8, 6, 0).unwrap(), wrong], 100),
            Err(ImageError::SizeMismatch { .. })
        ));
        assert!(encode_apng(&[], 100).is_err());
    }
}
