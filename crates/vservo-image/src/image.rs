//! 8-bit grey images, RGB images for display, sub-rectangle views and
//! PNG/PGM files.
//!
//! Pixel convention (the whole crate): the pixel of row `i`, column `j` is
//! the unit square centred on `(u, v) = (j, i)`, i.e. it covers
//! `[j − ½, j + ½) × [i − ½, i + ½)`; `u` grows to the right, `v`
//! downwards. Buffers are row-major: the pixel `(j, i)` is at index
//! `i · width + j`.

use crate::{ImageError, Result};
use std::io::Cursor;
use std::path::Path;
use vservo_core::camera::ImageSize;

/// A rectangle of pixels: columns `x .. x + width`, rows `y .. y + height`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Rect {
    /// First column.
    pub x: u32,
    /// First row.
    pub y: u32,
    /// Number of columns.
    pub width: u32,
    /// Number of rows.
    pub height: u32,
}

impl Rect {
    /// The rectangle of `width x height` pixels whose top-left pixel is
    /// `(x, y)`.
    pub const fn new(x: u32, y: u32, width: u32, height: u32) -> Self {
        Self { x, y, width, height }
    }

    /// `true` when the rectangle holds no pixel.
    pub const fn is_empty(&self) -> bool {
        self.width == 0 || self.height == 0
    }

    /// `true` when the pixel `(column, row)` is inside.
    pub const fn contains(&self, column: u32, row: u32) -> bool {
        column >= self.x && column - self.x < self.width && row >= self.y && row - self.y < self.height
    }
}

fn check_size(width: u32, height: u32) -> Result<usize> {
    if width == 0 || height == 0 {
        return Err(ImageError::ZeroSize { width, height });
    }
    usize::try_from(u64::from(width) * u64::from(height))
        .map_err(|_| ImageError::InvalidParameter { what: "image size", reason: "too many pixels".into() })
}

/// An 8-bit grey image: `width x height` pixels, row-major.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GrayImage {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

impl GrayImage {
    /// A black image (all pixels 0). The only allocation: render, track and
    /// refill into it afterwards.
    ///
    /// Error [`ImageError::ZeroSize`] if `width` or `height` is 0.
    pub fn new(width: u32, height: u32) -> Result<Self> {
        Self::filled(width, height, 0)
    }

    /// An image with every pixel equal to `value`.
    ///
    /// Error [`ImageError::ZeroSize`] if `width` or `height` is 0.
    pub fn filled(width: u32, height: u32, value: u8) -> Result<Self> {
        let n = check_size(width, height)?;
        Ok(Self { width, height, data: vec![value; n] })
    }

    /// An image from a row-major buffer of `width · height` bytes.
    ///
    /// Errors: [`ImageError::ZeroSize`], [`ImageError::BufferLength`].
    pub fn from_vec(width: u32, height: u32, data: Vec<u8>) -> Result<Self> {
        let n = check_size(width, height)?;
        if data.len() != n {
            return Err(ImageError::BufferLength { expected: n, got: data.len() });
        }
        Ok(Self { width, height, data })
    }

    /// Number of columns.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The size, as the camera models of `vservo-core` use it.
    pub fn size(&self) -> ImageSize {
        ImageSize::new(self.width, self.height)
    }

    /// The pixels, row-major.
    pub fn as_slice(&self) -> &[u8] {
        &self.data
    }

    /// The pixels, row-major, mutable.
    pub fn as_mut_slice(&mut self) -> &mut [u8] {
        &mut self.data
    }

    /// The grey level of the pixel of column `column` and row `row`, or
    /// `None` outside the image.
    pub fn get(&self, column: u32, row: u32) -> Option<u8> {
        (column < self.width && row < self.height).then(|| self.data[self.index(column, row)])
    }

    /// Sets the pixel `(column, row)`; returns `false` (and changes
    /// nothing) outside the image.
    pub fn set(&mut self, column: u32, row: u32, value: u8) -> bool {
        if column < self.width && row < self.height {
            let k = self.index(column, row);
            self.data[k] = value;
            true
        } else {
            false
        }
    }

    #[inline]
    fn index(&self, column: u32, row: u32) -> usize {
        row as usize * self.width as usize + column as usize
    }

    /// Row `row` (panics if `row ≥ height`, like slice indexing).
    pub fn row(&self, row: u32) -> &[u8] {
        let w = self.width as usize;
        &self.data[row as usize * w..(row as usize + 1) * w]
    }

    /// Row `row`, mutable (panics if `row ≥ height`).
    pub fn row_mut(&mut self, row: u32) -> &mut [u8] {
        let w = self.width as usize;
        &mut self.data[row as usize * w..(row as usize + 1) * w]
    }

    /// Sets every pixel to `value`.
    pub fn fill(&mut self, value: u8) {
        self.data.fill(value);
    }

    /// Copies `other` into `self` without allocating.
    ///
    /// Error [`ImageError::SizeMismatch`] when the sizes differ.
    pub fn copy_from(&mut self, other: &GrayImage) -> Result<()> {
        check_same(self.width, self.height, other.width, other.height)?;
        self.data.copy_from_slice(&other.data);
        Ok(())
    }

    /// The whole image as a rectangle.
    pub fn rect(&self) -> Rect {
        Rect::new(0, 0, self.width, self.height)
    }

    /// A read-only view of the sub-rectangle `rect`.
    ///
    /// Error [`ImageError::OutOfBounds`] if `rect` is empty or does not fit.
    pub fn view(&self, rect: Rect) -> Result<GrayView<'_>> {
        let fits = !rect.is_empty()
            && u64::from(rect.x) + u64::from(rect.width) <= u64::from(self.width)
            && u64::from(rect.y) + u64::from(rect.height) <= u64::from(self.height);
        if !fits {
            return Err(ImageError::OutOfBounds { x: rect.x, y: rect.y, width: rect.width, height: rect.height });
        }
        Ok(GrayView { image: self, rect })
    }

    /// Bilinear interpolation at the continuous pixel coordinates `(u, v)`
    /// (pixel centres at integers), with the border pixels repeated
    /// outside the image.
    pub fn bilinear(&self, u: f64, v: f64) -> f64 {
        let (wm, hm) = (f64::from(self.width - 1), f64::from(self.height - 1));
        let u = if u.is_nan() { 0.0 } else { u.clamp(0.0, wm) };
        let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, hm) };
        let (j0, i0) = (u.floor(), v.floor());
        let (fu, fv) = (u - j0, v - i0);
        let (j0, i0) = (j0 as u32, i0 as u32);
        let (j1, i1) = ((j0 + 1).min(self.width - 1), (i0 + 1).min(self.height - 1));
        let p = |j: u32, i: u32| f64::from(self.data[self.index(j, i)]);
        let top = p(j0, i0) * (1.0 - fu) + p(j1, i0) * fu;
        let bottom = p(j0, i1) * (1.0 - fu) + p(j1, i1) * fu;
        top * (1.0 - fv) + bottom * fv
    }

    /// Decodes a PNG or PNM (PGM, PPM, PBM, PAM) byte stream; colour images
    /// are converted to grey (ITU-R BT.709 luma, as the `image` crate does).
    ///
    /// Error [`ImageError::Decode`] for an unknown or malformed stream.
    pub fn decode(bytes: &[u8]) -> Result<Self> {
        let reader = image::ImageReader::new(Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| ImageError::Decode(e.to_string()))?;
        if reader.format().is_none() {
            return Err(ImageError::Decode("unrecognised image format (PNG and PNM are supported)".into()));
        }
        let img = reader.decode().map_err(|e| ImageError::Decode(e.to_string()))?;
        let luma = img.into_luma8();
        let (w, h) = luma.dimensions();
        Self::from_vec(w, h, luma.into_raw())
    }

    /// Reads a PNG or PNM file (the format is recognised from its content).
    ///
    /// Errors: [`ImageError::Io`], [`ImageError::Decode`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let bytes = std::fs::read(path)?;
        Self::decode(&bytes)
    }

    /// The image encoded in `format` into `out` (cleared first; reuse it
    /// to avoid allocating).
    ///
    /// Error [`ImageError::Encode`] if the encoder fails.
    pub fn encode_into(&self, format: FileFormat, out: &mut Vec<u8>) -> Result<()> {
        out.clear();
        encode(&self.data, self.width, self.height, image::ExtendedColorType::L8, format, out)
    }

    /// The image encoded as PNG.
    pub fn to_png(&self) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        self.encode_into(FileFormat::Png, &mut out)?;
        Ok(out)
    }

    /// The image encoded as binary PGM (`P5`).
    pub fn to_pgm(&self) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        self.encode_into(FileFormat::Pgm, &mut out)?;
        Ok(out)
    }

    /// Writes the image to `path`, as PNG for a `.png` extension and as
    /// binary PGM for `.pgm` (case-insensitive).
    ///
    /// Errors: [`ImageError::Encode`] for another extension,
    /// [`ImageError::Io`].
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let format = FileFormat::from_path(path.as_ref())?;
        let mut out = Vec::new();
        self.encode_into(format, &mut out)?;
        std::fs::write(path, out)?;
        Ok(())
    }
}

fn check_same(w: u32, h: u32, w2: u32, h2: u32) -> Result<()> {
    if (w, h) == (w2, h2) { Ok(()) } else { Err(ImageError::SizeMismatch { expected: (w, h), got: (w2, h2) }) }
}

fn encode(
    data: &[u8],
    width: u32,
    height: u32,
    color: image::ExtendedColorType,
    format: FileFormat,
    out: &mut Vec<u8>,
) -> Result<()> {
    let mut cursor = Cursor::new(out);
    let result = match format {
        FileFormat::Png => {
            image::write_buffer_with_format(&mut cursor, data, width, height, color, image::ImageFormat::Png)
        }
        FileFormat::Pgm => {
            use image::ImageEncoder;
            use image::codecs::pnm::{PnmEncoder, PnmSubtype, SampleEncoding};
            let subtype = if color == image::ExtendedColorType::L8 {
                PnmSubtype::Graymap(SampleEncoding::Binary)
            } else {
                PnmSubtype::Pixmap(SampleEncoding::Binary)
            };
            PnmEncoder::new(&mut cursor).with_subtype(subtype).write_image(data, width, height, color)
        }
    };
    result.map_err(|e| ImageError::Encode(e.to_string()))
}

/// The file formats this crate writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileFormat {
    /// Portable Network Graphics.
    Png,
    /// Binary portable grey map (`P5`) for grey images, binary pixmap
    /// (`P6`) for RGB ones.
    Pgm,
}

impl FileFormat {
    /// The format named by the extension of `path` (`png`; `pgm`, `ppm`,
    /// `pnm`).
    ///
    /// Error [`ImageError::Encode`] for another or a missing extension.
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Self::Png),
            Some("pgm" | "ppm" | "pnm") => Ok(Self::Pgm),
            _ => Err(ImageError::Encode(format!("unsupported file extension in {}", path.display()))),
        }
    }
}

/// A read-only view of a rectangle of a [`GrayImage`] (no copy).
#[derive(Debug, Clone, Copy)]
pub struct GrayView<'a> {
    image: &'a GrayImage,
    rect: Rect,
}

impl<'a> GrayView<'a> {
    /// The rectangle of the parent image this view shows.
    pub fn rect(&self) -> Rect {
        self.rect
    }

    /// Number of columns of the view.
    pub fn width(&self) -> u32 {
        self.rect.width
    }

    /// Number of rows of the view.
    pub fn height(&self) -> u32 {
        self.rect.height
    }

    /// The pixel of column `column`, row `row` of the view (coordinates
    /// relative to its top-left pixel), or `None` outside it.
    pub fn get(&self, column: u32, row: u32) -> Option<u8> {
        if column < self.rect.width && row < self.rect.height {
            self.image.get(self.rect.x + column, self.rect.y + row)
        } else {
            None
        }
    }

    /// Row `row` of the view (panics if `row ≥ height`).
    pub fn row(&self, row: u32) -> &'a [u8] {
        assert!(row < self.rect.height, "row {row} outside a view of {} rows", self.rect.height);
        let r = self.image.row(self.rect.y + row);
        &r[self.rect.x as usize..(self.rect.x + self.rect.width) as usize]
    }

    /// A copy of the view as an image of its own.
    pub fn to_image(&self) -> GrayImage {
        let mut data = Vec::with_capacity(self.rect.width as usize * self.rect.height as usize);
        for i in 0..self.rect.height {
            data.extend_from_slice(self.row(i));
        }
        GrayImage { width: self.rect.width, height: self.rect.height, data }
    }
}

/// An 8-bit RGB image for display and overlays: `width x height` pixels,
/// row-major, 3 bytes per pixel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbImage {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

/// An RGB colour.
pub type Rgb = [u8; 3];

impl RgbImage {
    /// A black image.
    ///
    /// Error [`ImageError::ZeroSize`].
    pub fn new(width: u32, height: u32) -> Result<Self> {
        let n = check_size(width, height)?;
        Ok(Self { width, height, data: vec![0; 3 * n] })
    }

    /// The grey image in colour (R = G = B).
    pub fn from_gray(gray: &GrayImage) -> Self {
        let mut out = Self { width: gray.width, height: gray.height, data: vec![0; 3 * gray.data.len()] };
        for (px, &g) in out.data.chunks_exact_mut(3).zip(&gray.data) {
            px.fill(g);
        }
        out
    }

    /// Overwrites the image with the grey image `gray`, without allocating.
    ///
    /// Error [`ImageError::SizeMismatch`].
    pub fn copy_gray(&mut self, gray: &GrayImage) -> Result<()> {
        check_same(self.width, self.height, gray.width, gray.height)?;
        for (px, &g) in self.data.chunks_exact_mut(3).zip(&gray.data) {
            px.fill(g);
        }
        Ok(())
    }

    /// Number of columns.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Number of rows.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The bytes, row-major, `R G B` per pixel.
    pub fn as_slice(&self) -> &[u8] {
        &self.data
    }

    /// The colour of pixel `(column, row)`, or `None` outside.
    pub fn get(&self, column: u32, row: u32) -> Option<Rgb> {
        (column < self.width && row < self.height).then(|| {
            let k = 3 * (row as usize * self.width as usize + column as usize);
            [self.data[k], self.data[k + 1], self.data[k + 2]]
        })
    }

    /// Sets pixel `(column, row)`; `false` outside the image.
    pub fn set(&mut self, column: u32, row: u32, color: Rgb) -> bool {
        if column < self.width && row < self.height {
            let k = 3 * (row as usize * self.width as usize + column as usize);
            self.data[k..k + 3].copy_from_slice(&color);
            true
        } else {
            false
        }
    }

    fn set_f(&mut self, u: f64, v: f64, color: Rgb) {
        let (j, i) = (u.round(), v.round());
        if j >= 0.0 && i >= 0.0 && j < f64::from(self.width) && i < f64::from(self.height) {
            self.set(j as u32, i as u32, color);
        }
    }

    /// Draws a cross of half-size `half` pixels centred on `(u, v)`
    /// (continuous pixel coordinates), clipped to the image.
    pub fn draw_cross(&mut self, u: f64, v: f64, half: u32, color: Rgb) {
        let h = f64::from(half);
        let mut d = -h;
        while d <= h {
            self.set_f(u + d, v, color);
            self.set_f(u, v + d, color);
            d += 1.0;
        }
    }

    /// Draws the segment from `(u1, v1)` to `(u2, v2)` (continuous pixel
    /// coordinates), one pixel wide, clipped to the image: samples every
    /// `1/⌈L⌉` of its length `L` (pixels) and sets the nearest pixel. A
    /// non-finite end draws nothing.
    pub fn draw_line(&mut self, u1: f64, v1: f64, u2: f64, v2: f64, color: Rgb) {
        if !(u1.is_finite() && v1.is_finite() && u2.is_finite() && v2.is_finite()) {
            return;
        }
        let len = (u2 - u1).hypot(v2 - v1);
        // bounded so that a far-off end cannot make the loop unbounded
        let n = (len.ceil() as usize).clamp(1, 1 << 16);
        for k in 0..=n {
            let s = k as f64 / n as f64;
            self.set_f(u1 + s * (u2 - u1), v1 + s * (v2 - v1), color);
        }
    }

    /// Draws the outline of the ellipse of centre `(u, v)`, semi-axes `a`,
    /// `b` (pixels) and orientation `theta` (angle of the `a` axis from the
    /// `u` axis, rad), clipped to the image.
    pub fn draw_ellipse(&mut self, u: f64, v: f64, a: f64, b: f64, theta: f64, color: Rgb) {
        let n = ((a.max(b) * 8.0).ceil() as usize).clamp(16, 4096);
        let (st, ct) = theta.sin_cos();
        for k in 0..n {
            let phi = core::f64::consts::TAU * k as f64 / n as f64;
            let (sp, cp) = phi.sin_cos();
            let (x, y) = (a * cp, b * sp);
            self.set_f(u + ct * x - st * y, v + st * x + ct * y, color);
        }
    }

    /// Draws the outline of a rectangle of pixels.
    pub fn draw_rect(&mut self, rect: Rect, color: Rgb) {
        if rect.is_empty() {
            return;
        }
        let (x1, y1) = (rect.x + rect.width - 1, rect.y + rect.height - 1);
        for j in rect.x..=x1 {
            self.set(j, rect.y, color);
            self.set(j, y1, color);
        }
        for i in rect.y..=y1 {
            self.set(rect.x, i, color);
            self.set(x1, i, color);
        }
    }

    /// The image encoded in `format` (PNG, or binary PPM for
    /// [`FileFormat::Pgm`]) into `out`, cleared first.
    pub fn encode_into(&self, format: FileFormat, out: &mut Vec<u8>) -> Result<()> {
        out.clear();
        encode(&self.data, self.width, self.height, image::ExtendedColorType::Rgb8, format, out)
    }

    /// Writes the image as PNG (`.png`) or binary PPM (`.ppm`, `.pnm`,
    /// `.pgm`).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let format = FileFormat::from_path(path.as_ref())?;
        let mut out = Vec::new();
        self.encode_into(format, &mut out)?;
        std::fs::write(path, out)?;
        Ok(())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn ramp(w: u32, h: u32) -> GrayImage {
        let data = (0..w * h).map(|k| ((k * 7 + k / w * 13) % 256) as u8).collect();
        GrayImage::from_vec(w, h, data).unwrap()
    }

    #[test]
    fn png_and_pgm_round_trip() {
        let img = ramp(37, 23);
        let png = img.to_png().unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert_eq!(GrayImage::decode(&png).unwrap(), img);
        let pgm = img.to_pgm().unwrap();
        assert_eq!(&pgm[..2], b"P5");
        assert_eq!(GrayImage::decode(&pgm).unwrap(), img);
        // through files in a temporary directory
        let dir = std::env::temp_dir().join(format!("vservo-image-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for name in ["a.png", "a.PGM"] {
            let p = dir.join(name);
            img.save(&p).unwrap();
            assert_eq!(GrayImage::load(&p).unwrap(), img);
        }
        let mut rgb = RgbImage::from_gray(&img);
        rgb.draw_cross(5.0, 5.0, 3, [255, 0, 0]);
        assert_eq!(rgb.get(5, 8), Some([255, 0, 0]));
        rgb.save(dir.join("c.png")).unwrap();
        rgb.save(dir.join("c.ppm")).unwrap();
        assert_eq!(GrayImage::load(dir.join("c.ppm")).unwrap(), GrayImage::load(dir.join("c.png")).unwrap());
        // a colour PNG decodes to grey
        let grey = GrayImage::load(dir.join("c.png")).unwrap();
        assert_eq!(grey.get(0, 0), img.get(0, 0));
        assert_ne!(grey.get(5, 8), img.get(5, 8));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn draw_line_sets_the_pixels_between_its_ends_only() {
        let mut rgb = RgbImage::new(10, 8).unwrap();
        let red = [255, 0, 0];
        rgb.draw_line(1.0, 2.0, 7.0, 2.0, red);
        for j in 0..10 {
            assert_eq!(rgb.get(j, 2) == Some(red), (1..=7).contains(&j), "column {j}");
        }
        // a diagonal ending outside the image is clipped, its ends included
        rgb.draw_line(0.0, 0.0, 20.0, 20.0, red);
        assert_eq!(rgb.get(0, 0), Some(red));
        assert_eq!(rgb.get(7, 7), Some(red));
        assert_eq!(rgb.get(7, 6), Some([0, 0, 0]));
        // non-finite ends draw nothing
        let before = rgb.clone();
        rgb.draw_line(f64::NAN, 0.0, 3.0, 3.0, red);
        assert_eq!(rgb, before);
    }

    #[test]
    fn malformed_files_are_typed_errors() {
        let img = ramp(8, 8);
        let png = img.to_png().unwrap();
        // truncated PNG, garbage, empty, a PGM header with too few bytes
        assert!(matches!(GrayImage::decode(&png[..png.len() / 2]), Err(ImageError::Decode(_))));
        assert!(matches!(GrayImage::decode(b"hello, not an image"), Err(ImageError::Decode(_))));
        assert!(matches!(GrayImage::decode(b""), Err(ImageError::Decode(_))));
        assert!(matches!(GrayImage::decode(b"P5\n4 4\n255\nab"), Err(ImageError::Decode(_))));
        // a header of zero width: a typed error either way
        assert!(matches!(
            GrayImage::decode(b"P5\n0 4\n255\n"),
            Err(ImageError::Decode(_) | ImageError::ZeroSize { .. })
        ));
        assert!(matches!(GrayImage::load("/nonexistent/dir/x.png"), Err(ImageError::Io(_))));
        assert!(matches!(img.save(std::env::temp_dir().join("x.jpg")), Err(ImageError::Encode(_))));
    }

    #[test]
    fn sizes_are_checked() {
        assert!(matches!(GrayImage::new(0, 10), Err(ImageError::ZeroSize { width: 0, height: 10 })));
        assert!(matches!(GrayImage::new(10, 0), Err(ImageError::ZeroSize { .. })));
        assert!(matches!(RgbImage::new(0, 0), Err(ImageError::ZeroSize { .. })));
        assert!(matches!(
            GrayImage::from_vec(4, 4, vec![0; 15]),
            Err(ImageError::BufferLength { expected: 16, got: 15 })
        ));
        let mut a = GrayImage::new(4, 4).unwrap();
        let b = GrayImage::new(4, 5).unwrap();
        assert!(matches!(a.copy_from(&b), Err(ImageError::SizeMismatch { expected: (4, 4), got: (4, 5) })));
        let mut rgb = RgbImage::new(4, 4).unwrap();
        assert!(matches!(rgb.copy_gray(&b), Err(ImageError::SizeMismatch { .. })));
        assert!(matches!(a.view(Rect::new(2, 2, 3, 1)), Err(ImageError::OutOfBounds { .. })));
        assert!(matches!(a.view(Rect::new(0, 0, 0, 1)), Err(ImageError::OutOfBounds { .. })));
        assert!(a.set(3, 3, 9) && !a.set(4, 0, 9));
        assert_eq!(a.get(3, 3), Some(9));
        assert_eq!(a.get(0, 4), None);
    }

    #[test]
    fn views_and_bilinear() {
        let img = ramp(10, 6);
        let v = img.view(Rect::new(2, 1, 5, 3)).unwrap();
        assert_eq!(v.get(0, 0), img.get(2, 1));
        assert_eq!(v.get(4, 2), img.get(6, 3));
        assert_eq!(v.get(5, 0), None);
        assert_eq!(v.row(1), &img.row(2)[2..7]);
        let c = v.to_image();
        assert_eq!((c.width(), c.height()), (5, 3));
        assert_eq!(c.get(4, 2), img.get(6, 3));
        // pixel centres at integer coordinates
        assert_eq!(img.bilinear(3.0, 2.0), f64::from(img.get(3, 2).unwrap()));
        let mid = (f64::from(img.get(3, 2).unwrap()) + f64::from(img.get(4, 2).unwrap())) / 2.0;
        assert!((img.bilinear(3.5, 2.0) - mid).abs() < 1e-12);
        assert_eq!(img.bilinear(-5.0, -5.0), f64::from(img.get(0, 0).unwrap()));
    }
}
