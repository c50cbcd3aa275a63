//! Camera calibration from views of a planar grid (Z. Zhang, "A flexible new
//! technique for camera calibration", IEEE TPAMI 22(11), 2000).
//!
//! The camera model is exactly [`PinholeCamera`] of `vservo-core`:
//! `u = u0 + px·x·(1 + kud·r²)`, `v = v0 + py·y·(1 + kud·r²)` with
//! `(x, y)` the normalised coordinates of the grid point in the camera frame
//! and `r² = x² + y²`; zero skew. [`calibrate_camera`] runs
//!
//! 1. the homography of each view (normalised DLT);
//! 2. Zhang's closed form for `B = K⁻ᵀK⁻¹` from the `v_ij` constraints (plus
//!    the zero-skew row) and each view's extrinsics;
//! 3. a linear estimate of `kud` (Zhang §3.3);
//! 4. Levenberg–Marquardt over `(px, py, u0, v0, kud)` and every view's
//!    pose, minimising the pixel reprojection error;
//! 5. the standard deviations `sqrt(diag σ̂²(JᵀJ)⁻¹)` with
//!    `σ̂² = RSS/(2N − p)`, and `kdu` fitted by [`PinholeCamera::fit_kdu`]
//!    so that the result drops into a scenario `[camera]` table.
//!
//! Instead of `kud`, [`DistortionModel::Brown`] estimates the
//! radial–tangential model `(k1, k2, p1, p2)` of [`BrownDistortion`]
//! (the steps are the same, `k1` starting from the linear `kud`).
//!
//! Accuracy figures (named tests) are in `docs/calibration.md`.

mod refine;
mod zhang;

use crate::geom::check_finite_2d;
use crate::{Error, Result};
use nalgebra::Point2;
use vservo_core::Pose;
use vservo_core::camera::PinholeCamera;

/// One view of a planar calibration grid: the grid points in the grid frame
/// (`(X, Y)` on the plane `Z = 0`, metres) and their measured pixels
/// `(u, v)` (the pixel convention of [`PinholeCamera`]), matched by index.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarView {
    /// Grid points `(X, Y)`, metres, on the grid plane `Z = 0`.
    pub object: Vec<Point2<f64>>,
    /// Measured pixels `(u, v)` of the same points.
    pub pixels: Vec<Point2<f64>>,
}

/// The lens distortion estimated by [`calibrate_camera`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DistortionModel {
    /// None: only `(px, py, u0, v0)`; `kud = kdu = 0`.
    None,
    /// The seed's one-coefficient radial model of [`PinholeCamera`]:
    /// `kud` estimated, `kdu` fitted to it (the default).
    #[default]
    Kud,
    /// Brown–Conrady radial–tangential `(k1, k2, p1, p2)`
    /// ([`BrownDistortion`]); the result's `camera` then has
    /// `kud = kdu = 0` and the coefficients are in
    /// [`Calibration::brown`].
    Brown,
}

impl DistortionModel {
    /// Number of estimated intrinsic parameters: 4, 5 or 8.
    fn parameters(self) -> usize {
        match self {
            DistortionModel::None => 4,
            DistortionModel::Kud => 5,
            DistortionModel::Brown => 8,
        }
    }
}

/// Brown–Conrady radial–tangential distortion (D. C. Brown, "Decentering
/// distortion of lenses", Photogrammetric Engineering 32(3), 1966; the
/// form of OpenCV's `k1, k2, p1, p2`). It maps **undistorted** normalised
/// coordinates `(x, y) = (X/Z, Y/Z)` to **distorted** ones, then pixels:
///
/// ```text
/// r² = x² + y²,   d = 1 + k1·r² + k2·r⁴
/// x_d = x·d + 2·p1·x·y + p2·(r² + 2x²)
/// y_d = y·d + p1·(r² + 2y²) + 2·p2·x·y
/// u = u0 + px·x_d,   v = v0 + py·y_d
/// ```
///
/// With `k2 = p1 = p2 = 0` and `k1 = kud` it is the seed's model of
/// [`PinholeCamera::meter_to_pixel`]. `vservo-core`'s camera (and so a
/// scenario's `[camera]`) has no tangential or `r⁴` term: this model lives
/// only in the calibration, whose result reprojects with it
/// ([`Calibration::reproject`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BrownDistortion {
    /// `r²` radial coefficient.
    pub k1: f64,
    /// `r⁴` radial coefficient.
    pub k2: f64,
    /// First tangential (decentering) coefficient.
    pub p1: f64,
    /// Second tangential (decentering) coefficient.
    pub p2: f64,
}

impl BrownDistortion {
    /// The distorted normalised coordinates `(x_d, y_d)` of the undistorted
    /// `(x, y)` (formula of the type's documentation).
    pub fn distort(&self, x: f64, y: f64) -> (f64, f64) {
        let r2 = x * x + y * y;
        let d = 1.0 + self.k1 * r2 + self.k2 * r2 * r2;
        (
            x * d + 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x),
            y * d + self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y,
        )
    }
}

/// Options of [`calibrate_camera`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationOptions {
    /// The distortion model estimated (default [`DistortionModel::Kud`]).
    pub distortion: DistortionModel,
    /// Maximum Levenberg–Marquardt iterations (default 100).
    pub max_iterations: usize,
    /// A view is an outlier when its RMS exceeds `outlier_ratio` times the
    /// median view RMS (default 3) …
    pub outlier_ratio: f64,
    /// … and exceeds this floor, px (default 0.05), so that noise-free views
    /// whose errors are all ~1e-12 px are not flagged.
    pub outlier_floor: f64,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        Self { distortion: DistortionModel::Kud, max_iterations: 100, outlier_ratio: 3.0, outlier_floor: 0.05 }
    }
}

/// Standard deviations of the estimated intrinsics (same units as the
/// [`PinholeCamera`] fields: px, px, px, px, m⁻²). `kud` is 0 when the
/// distortion is not estimated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntrinsicStd {
    /// σ of `px`, pixels.
    pub px: f64,
    /// σ of `py`, pixels.
    pub py: f64,
    /// σ of `u0`, pixels.
    pub u0: f64,
    /// σ of `v0`, pixels.
    pub v0: f64,
    /// σ of `kud`, inverse squared normalised radius (0 unless the model is
    /// [`DistortionModel::Kud`]).
    pub kud: f64,
    /// σ of `(k1, k2, p1, p2)` with [`DistortionModel::Brown`], `None`
    /// otherwise.
    pub brown: Option<BrownDistortion>,
}

/// Result of [`calibrate_camera`].
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The calibrated camera: `(px, py, u0, v0, kud)` from the adjustment and
    /// `kdu = fit_kdu(width, height)` (`kud = kdu = 0` with the Brown model).
    pub camera: PinholeCamera,
    /// The distortion model that was estimated.
    pub model: DistortionModel,
    /// `(k1, k2, p1, p2)` with [`DistortionModel::Brown`], `None` otherwise.
    pub brown: Option<BrownDistortion>,
    /// Standard deviations `sqrt(diag σ̂²(JᵀJ)⁻¹)` of the intrinsics, with
    /// `σ̂² = RSS/(2N − p)` (N points in all, p parameters).
    pub std_dev: IntrinsicStd,
    /// Estimated pixel noise variance `σ̂²`, px².
    pub sigma2: f64,
    /// Pose `c_m_o` of the grid (frame `o`) in each view's camera frame.
    pub poses: Vec<Pose>,
    /// RMS reprojection error of each view, px.
    pub view_rms: Vec<f64>,
    /// RMS reprojection error over all points, px.
    pub rms: f64,
    /// Indices of the outlier views (see [`CalibrationOptions::outlier_ratio`]).
    pub outliers: Vec<usize>,
    /// Levenberg–Marquardt iterations performed.
    pub iterations: usize,
    /// `(px, py, u0, v0, k1, k2, p1, p2)` as adjusted (`k1 = kud`).
    intr: [f64; 8],
}

impl Calibration {
    /// The pixel `(u, v)` of the grid point `object` (`(X, Y)`, metres, on
    /// `Z = 0`) in view `view`, through the estimated model and that view's
    /// pose (the reprojection whose residuals give [`view_rms`](Self::view_rms)).
    /// `None` for a view index out of range or a point behind the camera.
    pub fn reproject(&self, view: usize, object: &Point2<f64>) -> Option<Point2<f64>> {
        refine::reproject(&self.intr, self.poses.get(view)?, object)
    }
}

/// Calibrates a camera from ≥ 3 views of a planar grid (see the module
/// documentation for the method). `width` and `height` (pixels) are the
/// image size over which `kdu` is fitted to the estimated `kud`.
///
/// Errors: [`Error::NotEnoughPoints`] for fewer than 3 views or a view with
/// fewer than 4 points; [`Error::LengthMismatch`] within a view;
/// [`Error::NonFinite`] for a NaN/inf coordinate;
/// [`Error::DegenerateViews`] when the views do not determine the
/// intrinsics (all planes parallel, …); [`Error::DegenerateImage`] for a view
/// whose points do not determine a homography; [`Error::Singular`] /
/// [`Error::NotConverged`] when the adjustment fails.
pub fn calibrate_camera(
    views: &[PlanarView],
    width: u32,
    height: u32,
    opts: &CalibrationOptions,
) -> Result<Calibration> {
    if views.len() < 3 {
        return Err(Error::NotEnoughPoints { method: "camera calibration (views)", needed: 3, got: views.len() });
    }
    for v in views {
        if v.object.len() != v.pixels.len() {
            return Err(Error::LengthMismatch { first: v.object.len(), second: v.pixels.len() });
        }
        check_finite_2d("grid point", &v.object)?;
        check_finite_2d("pixel", &v.pixels)?;
    }
    if !(opts.outlier_ratio.is_finite() && opts.outlier_floor.is_finite()) {
        return Err(Error::InvalidParameter { what: "outlier options", reason: "must be finite" });
    }
    let hs = zhang::view_homographies(views)?;
    let cam0 = zhang::zhang_intrinsics(views, &hs)?;
    let k = cam0.k_matrix();
    let poses = hs.iter().map(|h| zhang::view_extrinsics(&k, h)).collect::<Result<Vec<_>>>()?;
    let model = opts.distortion;
    let kud0 = if model == DistortionModel::None { 0.0 } else { zhang::linear_distortion(&cam0, views, &poses) };
    let start = refine::Bundle { intr: [cam0.px, cam0.py, cam0.u0, cam0.v0, kud0, 0.0, 0.0, 0.0], poses };
    let k_intr = model.parameters();
    let adj = refine::adjust(start, views, k_intr, opts.max_iterations)?;

    let n_points: usize = views.iter().map(|v| v.object.len()).sum();
    let p = k_intr + 6 * views.len();
    let dof = (2 * n_points).saturating_sub(p).max(1);
    let sigma2 = adj.rss / dof as f64;
    let sd = |q: usize| if q < k_intr { (sigma2 * adj.jtj_inv[(q, q)]).max(0.0).sqrt() } else { 0.0 };
    let a = &adj.bundle.intr;
    let (brown, brown_std, kud_std) = match model {
        DistortionModel::Brown => (
            Some(BrownDistortion { k1: a[4], k2: a[5], p1: a[6], p2: a[7] }),
            Some(BrownDistortion { k1: sd(4), k2: sd(5), p1: sd(6), p2: sd(7) }),
            0.0,
        ),
        _ => (None, None, sd(4)),
    };
    let std_dev = IntrinsicStd { px: sd(0), py: sd(1), u0: sd(2), v0: sd(3), kud: kud_std, brown: brown_std };

    let camera = match model {
        DistortionModel::Brown => PinholeCamera::new(a[0], a[1], a[2], a[3])?,
        _ => {
            let cam = refine::camera_of(a)?;
            cam.with_distortion(cam.kud, cam.fit_kdu(width, height))?
        }
    };
    let view_rms = refine::view_rms(&adj.bundle, views);
    let rms = (adj.rss / n_points.max(1) as f64).sqrt();
    let mut sorted = view_rms.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let outliers = view_rms
        .iter()
        .enumerate()
        .filter(|&(_, &r)| r > opts.outlier_ratio * median && r > opts.outlier_floor)
        .map(|(i, _)| i)
        .collect();
    Ok(Calibration {
        camera,
        model,
        brown,
        intr: adj.bundle.intr,
        std_dev,
        sigma2,
        poses: adj.bundle.poses,
        view_rms,
        rms,
        outliers,
        iterations: adj.iterations,
    })
}
