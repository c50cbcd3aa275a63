//! Image dimensions and pixel-coordinate bounds checks.
//!
//! Source: seed 001, "Sampling: from meters to pixels" (pixel coordinates
//! `(u, v)` with the origin at the top-left corner of the image).

/// The size of an image in pixels, and the domain of its continuous pixel
/// coordinates.
///
/// Convention (seed 001, "Sampling: from meters to pixels"; the one of
/// ViSP and OpenCV, and of every crate of vservo): `u` is the column
/// coordinate (to the right), `v` the row coordinate (down), in pixels. The
/// pixel of column `j`, row `i` is the unit square **centred** on
/// `(u, v) = (j, i)`; the image covers `[−½, width − ½) × [−½, height − ½)`
/// and the pixel containing `(u, v)` is `(⌊u + ½⌋, ⌊v + ½⌋)`. The
/// principal point `(u0, v0)` and every projected point are read in these
/// coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct ImageSize {
    /// Number of columns (pixels along `u`).
    pub width: u32,
    /// Number of rows (pixels along `v`).
    pub height: u32,
}

impl ImageSize {
    /// An image of `width` columns and `height` rows (pixels).
    pub const fn new(width: u32, height: u32) -> Self {
        Self { width, height }
    }

    /// `true` when the image has no pixel (`width = 0` or `height = 0`).
    pub const fn is_empty(&self) -> bool {
        self.width == 0 || self.height == 0
    }

    /// Number of pixels, `width · height` (as `u64`, no overflow).
    pub const fn pixel_count(&self) -> u64 {
        self.width as u64 * self.height as u64
    }

    /// Aspect ratio `width / height`; `None` for an empty image.
    pub fn aspect_ratio(&self) -> Option<f64> {
        if self.is_empty() { None } else { Some(f64::from(self.width) / f64::from(self.height)) }
    }

    /// `true` when the pixel coordinates `(u, v)` lie inside the image:
    /// `−½ ≤ u < width − ½` and `−½ ≤ v < height − ½`. `false` for NaN or
    /// infinite coordinates.
    pub fn contains(&self, u: f64, v: f64) -> bool {
        self.contains_with_margin(u, v, 0.0)
    }

    /// `true` when `(u, v)` lies inside the image shrunk by `margin` pixels
    /// on every side: `margin − ½ ≤ u < width − ½ − margin` and the same
    /// for `v`, e.g. to keep a tracking window or an
    /// interpolation stencil inside the image. A negative margin enlarges
    /// the domain. `false` for NaN coordinates or a NaN margin.
    pub fn contains_with_margin(&self, u: f64, v: f64, margin: f64) -> bool {
        let (w, h) = (f64::from(self.width) - 0.5, f64::from(self.height) - 0.5);
        let lo = margin - 0.5;
        u >= lo && u < w - margin && v >= lo && v < h - margin
    }

    /// The pixel `(column, row)` containing `(u, v)`, i.e.
    /// `(⌊u + ½⌋, ⌊v + ½⌋)` as integers (the pixel whose centre is
    /// nearest), or `None` outside the image (see
    /// [`contains`](Self::contains)).
    pub fn pixel_at(&self, u: f64, v: f64) -> Option<(u32, u32)> {
        if self.contains(u, v) {
            // In range by `contains`: 0 ≤ ⌊u + ½⌋ < width ≤ u32::MAX.
            Some(((u + 0.5).floor() as u32, (v + 0.5).floor() as u32))
        } else {
            None
        }
    }

    /// Row-major index `row · width + column` of the pixel containing
    /// `(u, v)` in a buffer of `pixel_count()` elements, or `None` outside
    /// the image (or if the index does not fit a `usize`).
    pub fn linear_index(&self, u: f64, v: f64) -> Option<usize> {
        let (i, j) = self.pixel_at(u, v)?;
        let index = u64::from(j) * u64::from(self.width) + u64::from(i);
        usize::try_from(index).ok()
    }

    /// The centre of the image domain, `((width − 1)/2, (height − 1)/2)`
    /// in pixels (pixel centres at integers): the principal point of an
    /// ideal, centred lens.
    pub fn center(&self) -> (f64, f64) {
        ((f64::from(self.width) - 1.0) / 2.0, (f64::from(self.height) - 1.0) / 2.0)
    }

    /// The four corners of the image domain in pixels, clockwise from the
    /// top-left one: `(−½, −½)`, `(width − ½, −½)`, `(width − ½, height − ½)`,
    /// `(−½, height − ½)`. The last three lie on the excluded boundary of
    /// [`contains`](Self::contains); see
    /// [`corner_pixels`](Self::corner_pixels) for the centres of the corner
    /// pixels.
    pub fn corners(&self) -> [(f64, f64); 4] {
        let (w, h) = (f64::from(self.width) - 0.5, f64::from(self.height) - 0.5);
        [(-0.5, -0.5), (w, -0.5), (w, h), (-0.5, h)]
    }

    /// The centres of the four corner pixels, clockwise from the
    /// top-left one: `(0, 0)`, `(width − 1, 0)`, `(width − 1, height − 1)`,
    /// `(0, height − 1)` (pixels), all inside the image; `None` for an empty
    /// image. These are the most distorted samples of a lens, e.g. for
    /// [`PinholeCamera::fit_kdu`](super::PinholeCamera::fit_kdu).
    pub fn corner_pixels(&self) -> Option<[(f64, f64); 4]> {
        if self.is_empty() {
            return None;
        }
        let (w, h) = (f64::from(self.width - 1), f64::from(self.height - 1));
        Some([(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)])
    }
}

impl From<(u32, u32)> for ImageSize {
    /// From `(width, height)` in pixels.
    fn from((width, height): (u32, u32)) -> Self {
        Self { width, height }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests fail loudly on purpose
mod tests {
    use super::*;
    use proptest::prelude::*;

    const VGA: ImageSize = ImageSize::new(640, 480);

    #[test]
    fn contains_bounds() {
        assert!(VGA.contains(0.0, 0.0));
        assert!(VGA.contains(-0.5, -0.5));
        assert!(VGA.contains(639.499, 479.499));
        assert!(!VGA.contains(639.5, 10.0));
        assert!(!VGA.contains(10.0, 479.5));
        assert!(!VGA.contains(-0.5 - 1e-12, 10.0));
        assert!(!VGA.contains(f64::NAN, 10.0));
        assert!(!VGA.contains(10.0, f64::NAN));
        assert!(!VGA.contains(f64::INFINITY, 10.0));
        assert!(!VGA.contains(f64::NEG_INFINITY, 10.0));
        assert!(!ImageSize::new(0, 480).contains(0.0, 0.0));
    }

    #[test]
    fn margins() {
        assert!(VGA.contains_with_margin(4.5, 4.5, 5.0));
        assert!(!VGA.contains_with_margin(4.4, 5.0, 5.0));
        assert!(!VGA.contains_with_margin(634.5, 5.0, 5.0));
        assert!(VGA.contains_with_margin(634.4, 474.4, 5.0));
        assert!(VGA.contains_with_margin(-2.0, 481.0, -3.0));
        assert!(!VGA.contains_with_margin(10.0, 10.0, f64::NAN));
        assert!(!VGA.contains_with_margin(10.0, 10.0, 400.0));
    }

    #[test]
    fn geometry_helpers() {
        assert_eq!(VGA.center(), (319.5, 239.5));
        assert_eq!(ImageSize::new(5, 3).center(), (2.0, 1.0));
        assert_eq!(VGA.corners(), [(-0.5, -0.5), (639.5, -0.5), (639.5, 479.5), (-0.5, 479.5)]);
        assert_eq!(VGA.corner_pixels(), Some([(0.0, 0.0), (639.0, 0.0), (639.0, 479.0), (0.0, 479.0)]));
        assert_eq!(ImageSize::new(0, 3).corner_pixels(), None);
        assert_eq!(VGA.pixel_count(), 307_200);
        assert_eq!(ImageSize::new(u32::MAX, u32::MAX).pixel_count(), u64::from(u32::MAX) * u64::from(u32::MAX));
        assert_eq!(VGA.aspect_ratio(), Some(4.0 / 3.0));
        assert_eq!(ImageSize::new(4, 0).aspect_ratio(), None);
        assert!(ImageSize::default().is_empty());
        assert!(!VGA.is_empty());
        assert_eq!(ImageSize::from((640, 480)), VGA);
        // pixel centres at integers: (3.7, 2.2) is nearest to pixel (4, 2)
        assert_eq!(VGA.pixel_at(3.7, 2.2), Some((4, 2)));
        assert_eq!(VGA.pixel_at(3.49, 2.5), Some((3, 3)));
        assert_eq!(VGA.pixel_at(-0.5, -0.5), Some((0, 0)));
        assert_eq!(VGA.linear_index(3.7, 2.2), Some(2 * 640 + 4));
        assert_eq!(VGA.linear_index(639.5, 2.2), None);
        for (u, v) in VGA.corner_pixels().unwrap() {
            assert!(VGA.contains(u, v));
        }
    }

    proptest! {
        /// `contains` ⇔ a pixel index exists, and that index is in range.
        #[test]
        fn contains_matches_index(w in 0u32..2000, h in 0u32..2000, u in -10.0..2010.0f64, v in -10.0..2010.0f64) {
            let s = ImageSize::new(w, h);
            prop_assert_eq!(s.contains(u, v), s.linear_index(u, v).is_some());
            if let Some(i) = s.linear_index(u, v) {
                prop_assert!((i as u64) < s.pixel_count());
            }
            // a zero margin is `contains`; a positive margin only shrinks
            prop_assert_eq!(s.contains_with_margin(u, v, 0.0), s.contains(u, v));
            if s.contains_with_margin(u, v, 3.0) {
                prop_assert!(s.contains(u, v));
            }
        }
    }
}
