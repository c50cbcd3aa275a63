//! A renderer of planar targets: perspective images, through the pinhole
//! camera of `vservo-core` and its radial distortion, of discs, rings,
//! polygons, thick segments, chessboards, square fiducial codes and
//! textured rectangles lying on the plane `Z = 0` of an object frame.
//!
//! Every sample of the image is traced back: the pixel `(u, v)` is
//! undistorted exactly (the inverse of
//! [`PinholeCamera::meter_to_pixel`], Newton on the radius) to normalised
//! coordinates, the ray is intersected with the target plane (the inverse
//! of the plane's homography `[r1 r2 t]` of `c_m_o`), and the shapes are
//! evaluated at the intersection. This handles perspective and distortion
//! exactly, at the sample positions.
//!
//! Anti-aliasing: a pixel whose centre is farther from every edge of a
//! shape than its footprint (the half-diagonal of the pixel mapped on the
//! plane, bounded over the shape's bounding box) is uniform and sampled
//! once; the others are supersampled with `N x N` samples
//! ([`RenderSettings::supersampling`]) on a sheared lattice (each sample
//! in its own row and column of an `N² x N²` sub-grid, the "n-rooks"
//! pattern), i.e. the grey level is the average over the pixel square
//! (box filter), an edge parallel to a pixel axis being resolved to
//! `1/N²` of a pixel. Shapes are composited in
//! order, each sub-sample replacing what lies under it (painter's
//! algorithm). Then, in this order: Gaussian blur, illumination change
//! `gain · I + offset`, additive Gaussian noise (seeded), rounding and
//! clamping to `0..=255`.

use crate::{GrayImage, ImageError, Result, rng::NoiseRng};
use nalgebra::{Matrix3, Point2, Point3, Vector3};
use vservo_core::{Pose, camera::PinholeCamera};

mod shape;

pub use shape::Shape;
#[allow(unused_imports)]
use shape::*;

/// Exact inverse of the radial distortion of [`PinholeCamera::meter_to_pixel`]:
/// normalised coordinates of the pixel `(u, v)`, or `None` beyond the fold
/// of a negative `kud` (no physical ray).
pub fn undistort(camera: &PinholeCamera, u: f64, v: f64) -> Option<(f64, f64)> {
    let xd = (u - camera.u0) / camera.px;
    let yd = (v - camera.v0) / camera.py;
    let k = camera.kud;
    if k == 0.0 {
        return Some((xd, yd));
    }
    let rd = xd.hypot(yd);
    if rd == 0.0 {
        return Some((0.0, 0.0));
    }
    let mut r = rd;
    for _ in 0..50 {
        let fp = 1.0 + 3.0 * k * r * r;
        if fp <= 0.0 {
            return None;
        }
        let dr = (r * (1.0 + k * r * r) - rd) / fp;
        r -= dr;
        if dr.abs() <= 1e-15 * rd {
            break;
        }
    }
    if !(r.is_finite() && r >= 0.0 && 1.0 + 3.0 * k * r * r > 0.0) {
        return None;
    }
    let s = r / rd;
    Some((xd * s, yd * s))
}

/// The map between pixels and the plane `Z = 0` of the object.
#[derive(Debug, Clone, Copy)]
pub struct PlaneMap {
    camera: PinholeCamera,
    c_m_o: Pose,
    /// Normalised homogeneous → plane homogeneous: the inverse of
    /// `[r1 r2 t]`.
    g: Matrix3<f64>,
}

impl PlaneMap {
    /// The map for this camera and pose; `None` when the camera centre
    /// lies on the target plane (the plane is seen edge-on).
    pub fn new(camera: &PinholeCamera, c_m_o: &Pose) -> Option<Self> {
        let r = c_m_o.rotation.matrix();
        let h = Matrix3::from_columns(&[r.column(0).into_owned(), r.column(1).into_owned(), c_m_o.translation]);
        let g = h.try_inverse()?;
        g.iter().all(|v| v.is_finite()).then_some(Self { camera: *camera, c_m_o: *c_m_o, g })
    }

    /// The plane point `(X, Y)` seen at pixel `(u, v)`, or `None` when the
    /// ray does not meet the plane in front of the camera.
    #[inline]
    pub fn pixel_to_plane(&self, u: f64, v: f64) -> Option<Point2<f64>> {
        let (x, y) = undistort(&self.camera, u, v)?;
        let q = self.g * Vector3::new(x, y, 1.0);
        (q.z > 1e-12).then(|| Point2::new(q.x / q.z, q.y / q.z))
    }

    /// The pixel where the plane point `(X, Y)` is seen, or `None` behind
    /// the camera.
    pub fn plane_to_pixel(&self, p: Point2<f64>) -> Option<(f64, f64)> {
        let c = self.c_m_o.transform_point(&Point3::new(p.x, p.y, 0.0));
        (c.z > vservo_core::camera::MIN_DEPTH).then(|| self.camera.meter_to_pixel(c.x / c.z, c.y / c.z))
    }
}

/// Shapes on the plane `Z = 0` of one frame, seen from the camera at
/// `c_m_o` (the frame's pose in the camera frame).
#[derive(Debug, Clone, Copy)]
pub struct Layer<'a> {
    /// The shapes, in the layer's plane coordinates (m).
    pub shapes: &'a [Shape],
    /// Pose of the layer's frame in the camera frame.
    pub c_m_o: Pose,
}

/// What the renderer does besides the geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderSettings {
    /// `N`: pixels near an edge are averaged over `N x N` samples
    /// (1 ..= 16).
    pub supersampling: u32,
    /// Grey level where no shape is seen.
    pub background: f64,
    /// Standard deviation (pixels) of the Gaussian blur; 0 for none.
    pub blur_sigma: f64,
    /// Illumination change: `I ← gain · I + offset`, after the blur.
    pub gain: f64,
    /// See [`gain`](Self::gain).
    pub offset: f64,
    /// Standard deviation (grey levels) of the additive Gaussian noise,
    /// independent per pixel; 0 for none.
    pub noise_sigma: f64,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self { supersampling: 8, background: 230.0, blur_sigma: 0.0, gain: 1.0, offset: 0.0, noise_sigma: 0.0 }
    }
}

/// Renders scenes into caller-owned images, reusing its buffers (no
/// allocation per frame once the image size is fixed).
#[derive(Debug, Clone)]
pub struct Renderer {
    settings: RenderSettings,
    rng: NoiseRng,
    buf: Vec<f32>,
    tmp: Vec<f32>,
    kernel: Vec<f32>,
    outline: Vec<Point2<f64>>,
    size: (usize, usize),
}

impl Renderer {
    /// A renderer with these settings; `seed` starts the noise generator
    /// (the sequence of frames is reproducible).
    ///
    /// Error [`ImageError::InvalidParameter`] for `supersampling` outside
    /// `1..=16` or a negative or non-finite value.
    pub fn new(settings: RenderSettings, seed: u64) -> Result<Self> {
        let s = settings;
        if !(1..=16).contains(&s.supersampling) {
            return Err(ImageError::InvalidParameter {
                what: "supersampling",
                reason: format!("must be in 1..=16, got {}", s.supersampling),
            });
        }
        finite("render settings", &[s.background, s.gain, s.offset])?;
        for (what, v) in [("blur sigma", s.blur_sigma), ("noise sigma", s.noise_sigma)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ImageError::InvalidParameter {
                    what, reason: format!("must be finite and ≥ 0, got {v}")
                });
            }
        }
        let mut kernel = Vec::new();
        if s.blur_sigma > 0.0 {
            let r = (3.0 * s.blur_sigma).ceil() as i64;
            kernel = (-r..=r).map(|k| (-(k * k) as f64 / (2.0 * s.blur_sigma * s.blur_sigma)).exp() as f32).collect();
            let sum: f32 = kernel.iter().sum();
            kernel.iter_mut().for_each(|k| *k /= sum);
        }
        Ok(Self {
            settings,
            rng: NoiseRng::new(seed),
            buf: Vec::new(),
            tmp: Vec::new(),
            kernel,
            outline: Vec::new(),
            size: (0, 0),
        })
    }

    /// The settings.
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// Restarts the noise generator.
    pub fn reseed(&mut self, seed: u64) {
        self.rng = NoiseRng::new(seed);
    }

    /// Renders `shapes` (in order, later ones on top) lying on the plane
    /// `Z = 0` of the object seen from `c_m_o` by `camera` into `out`
    /// (whose size is the image size).
    ///
    /// Errors: [`ImageError::InvalidParameter`] for an invalid shape,
    /// [`ImageError::Core`] for an invalid camera. A plane seen edge-on
    /// renders as background.
    pub fn render(
        &mut self,
        shapes: &[Shape],
        camera: &PinholeCamera,
        c_m_o: &Pose,
        out: &mut GrayImage,
    ) -> Result<()> {
        self.render_layers(&[Layer { shapes, c_m_o: *c_m_o }], camera, out)
    }

    /// Renders several planes into one image: each [`Layer`] is a set of
    /// shapes on the plane `Z = 0` of its own frame, seen from its pose;
    /// layers are drawn in order (later ones on top, no depth test), then
    /// blur, illumination and noise are applied once.
    ///
    /// Errors: as [`render`](Self::render).
    pub fn render_layers(&mut self, layers: &[Layer<'_>], camera: &PinholeCamera, out: &mut GrayImage) -> Result<()> {
        self.begin(out.width(), out.height());
        for layer in layers {
            self.draw_layer(layer.shapes, camera, &layer.c_m_o)?;
        }
        self.finish(out)
    }

    /// Starts a frame of `width x height` pixels filled with the
    /// background; then [`draw_layer`](Self::draw_layer) as many times as
    /// needed and [`finish`](Self::finish). (The same as
    /// [`render_layers`](Self::render_layers) without building a list of
    /// layers: nothing is allocated once the size is fixed.)
    pub fn begin(&mut self, width: u32, height: u32) {
        self.size = (width as usize, height as usize);
        self.buf.clear();
        self.buf.resize(self.size.0 * self.size.1, self.settings.background as f32);
    }

    /// Draws `shapes` on the plane `Z = 0` of the frame seen from `c_m_o`
    /// on top of what the frame holds.
    ///
    /// Errors: [`ImageError::InvalidParameter`] for an invalid shape,
    /// [`ImageError::Core`] for an invalid camera.
    pub fn draw_layer(&mut self, shapes: &[Shape], camera: &PinholeCamera, c_m_o: &Pose) -> Result<()> {
        camera.validate()?;
        for s in shapes {
            s.validate()?;
        }
        let (w, h) = self.size;
        if let Some(map) = PlaneMap::new(camera, c_m_o) {
            for s in shapes {
                self.draw(s, &map, w, h);
            }
        }
        Ok(())
    }

    /// Applies blur, illumination and noise to the frame and writes it
    /// into `out`.
    ///
    /// Error [`ImageError::InvalidParameter`] when `out` is not of the
    /// size given to [`begin`](Self::begin).
    pub fn finish(&mut self, out: &mut GrayImage) -> Result<()> {
        let (w, h) = self.size;
        if (out.width() as usize, out.height() as usize) != (w, h) {
            return Err(ImageError::InvalidParameter {
                what: "output image",
                reason: format!("is {}x{}, the frame was begun at {w}x{h}", out.width(), out.height()),
            });
        }
        self.post(w, h);
        for (o, &v) in out.as_mut_slice().iter_mut().zip(&self.buf) {
            // round half up; the saturating cast clamps to 0..=255
            *o = (v + 0.5) as u8;
        }
        Ok(())
    }

    fn draw(&mut self, shape: &Shape, map: &PlaneMap, w: usize, h: usize) {
        shape.outline(&mut self.outline);
        let (wf, hf) = (w as f64, h as f64);
        let (mut umin, mut umax, mut vmin, mut vmax) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        let mut full = false;
        for p in &self.outline {
            match map.plane_to_pixel(*p) {
                Some((u, v)) if u.is_finite() && v.is_finite() => {
                    umin = umin.min(u);
                    umax = umax.max(u);
                    vmin = vmin.min(v);
                    vmax = vmax.max(v);
                }
                _ => full = true,
            }
        }
        if full {
            (umin, umax, vmin, vmax) = (0.0, wf, 0.0, hf);
        }
        let j0 = (umin - 2.0).floor().max(0.0);
        let j1 = (umax + 2.0).ceil().min(wf - 1.0);
        let i0 = (vmin - 2.0).floor().max(0.0);
        let i1 = (vmax + 2.0).ceil().min(hf - 1.0);
        if j0 > j1 || i0 > i1 {
            return;
        }
        let (j0, j1, i0, i1) = (j0 as usize, j1 as usize, i0 as usize, i1 as usize);
        // footprint bound: plane length of one pixel, max over a 3x3 grid
        let mut foot: f64 = 0.0;
        for a in 0..3 {
            for b in 0..3 {
                let u = j0 as f64 + (j1 - j0) as f64 * f64::from(a) / 2.0;
                let v = i0 as f64 + (i1 - i0) as f64 * f64::from(b) / 2.0;
                match (map.pixel_to_plane(u, v), map.pixel_to_plane(u + 1.0, v), map.pixel_to_plane(u, v + 1.0)) {
                    (Some(p), Some(pu), Some(pv)) => foot = foot.max((pu - p).norm()).max((pv - p).norm()),
                    _ => foot = f64::INFINITY,
                }
            }
        }
        // pixel half-diagonal (0.7071) with a margin for the variation of
        // the footprint inside the box
        let pure_dist = 1.0 * foot;
        let n = self.settings.supersampling as usize;
        let inv_n2 = 1.0 / (n * n) as f64;
        let always = matches!(shape, Shape::Texture { .. });
        for i in i0..=i1 {
            for j in j0..=j1 {
                let (u, v) = (j as f64, i as f64);
                let cur = &mut self.buf[i * w + j];
                if !always
                    && let Some(p) = map.pixel_to_plane(u, v)
                    && shape.edge_distance(p) > pure_dist
                {
                    if let Some(g) = shape.sample(p) {
                        *cur = g as f32;
                    }
                    continue;
                }
                let under = f64::from(*cur);
                let mut acc = 0.0;
                // N x N samples on a sheared lattice: every sample has
                // its own column and row of the N² x N² sub-grid, so an
                // edge aligned with the pixel axes is resolved to 1/N²
                // (a plain N x N grid resolves it to 1/N only)
                for a in 0..n {
                    for b in 0..n {
                        let du = ((a * n + b) as f64 + 0.5) * inv_n2 - 0.5;
                        let dv = ((b * n + a) as f64 + 0.5) * inv_n2 - 0.5;
                        acc += map.pixel_to_plane(u + du, v + dv).and_then(|p| shape.sample(p)).unwrap_or(under);
                    }
                }
                *cur = (acc * inv_n2) as f32;
            }
        }
    }

    fn post(&mut self, w: usize, h: usize) {
        let s = self.settings;
        if !self.kernel.is_empty() {
            self.tmp.clear();
            self.tmp.resize(w * h, 0.0);
            let r = (self.kernel.len() / 2) as isize;
            let (wi, hi) = (w as isize, h as isize);
            for i in 0..h {
                let row = &self.buf[i * w..(i + 1) * w];
                for j in 0..w {
                    let mut acc = 0.0;
                    for (k, kv) in self.kernel.iter().enumerate() {
                        let jj = (j as isize + k as isize - r).clamp(0, wi - 1) as usize;
                        acc += kv * row[jj];
                    }
                    self.tmp[i * w + j] = acc;
                }
            }
            for i in 0..h {
                for j in 0..w {
                    let mut acc = 0.0;
                    for (k, kv) in self.kernel.iter().enumerate() {
                        let ii = (i as isize + k as isize - r).clamp(0, hi - 1) as usize;
                        acc += kv * self.tmp[ii * w + j];
                    }
                    self.buf[i * w + j] = acc;
                }
            }
        }
        if s.gain != 1.0 || s.offset != 0.0 {
            let (g, o) = (s.gain as f32, s.offset as f32);
            self.buf.iter_mut().for_each(|v| *v = g * *v + o);
        }
        if s.noise_sigma > 0.0 {
            for v in self.buf.iter_mut() {
                *v += (s.noise_sigma * self.rng.gaussian()) as f32;
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// Rendering frame after frame reuses the renderer's buffers.
    #[test]
    fn rendering_does_not_reallocate() {
        let cam = PinholeCamera::new(600.0, 600.0, 320.0, 240.0).unwrap();
        let settings = RenderSettings { blur_sigma: 1.0, noise_sigma: 1.0, ..RenderSettings::default() };
        let mut r = Renderer::new(settings, 5).unwrap();
        let mut img = GrayImage::new(640, 480).unwrap();
        let shapes = [Shape::Disc { center: Point2::new(0.0, 0.0), radius: 0.02, grey: 10.0 }];
        let c_m_o = Pose::from_translation_tu_deg([0.0, 0.0, 0.5], [0.0, 0.0, 0.0]);
        r.render(&shapes, &cam, &c_m_o, &mut img).unwrap();
        let ptrs = (r.buf.as_ptr(), r.tmp.as_ptr(), r.outline.as_ptr(), img.as_slice().as_ptr());
        for k in 0..5 {
            let c_m_o = Pose::from_translation_tu_deg([0.01 * f64::from(k), 0.0, 0.5], [5.0, 0.0, 0.0]);
            r.render(&shapes, &cam, &c_m_o, &mut img).unwrap();
        }
        assert_eq!(ptrs, (r.buf.as_ptr(), r.tmp.as_ptr(), r.outline.as_ptr(), img.as_slice().as_ptr()));
    }

    #[test]
    fn undistort_inverts_meter_to_pixel() {
        let cam = PinholeCamera::new(600.0, 580.0, 320.0, 240.0).unwrap().with_distortion(-0.3, 0.0).unwrap();
        for (x, y) in [(0.0, 0.0), (0.3, -0.2), (-0.5, 0.4), (0.01, 0.6)] {
            let (u, v) = cam.meter_to_pixel(x, y);
            let (x2, y2) = undistort(&cam, u, v).unwrap();
            assert!((x2 - x).abs() < 1e-12 && (y2 - y).abs() < 1e-12, "({x}, {y}) -> ({x2}, {y2})");
        }
        // beyond the fold of kud < 0 (r_d > 2/(3√(3·0.3)) ≈ 0.70): no ray
        assert!(undistort(&cam, 320.0 + 600.0 * 0.8, 240.0).is_none());
    }
}
