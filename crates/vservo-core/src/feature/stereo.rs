//! One 3D point seen by a stereo pair or by N rigidly attached cameras,
//! controlled through the screw of a reference camera (seed 000, "Image
//! point for a stereovision system").

use super::{FixedFeature, InteractionViewMut, PointFeature, VisualFeature, point_interaction};
use crate::{Error, Pose, Result, error::ensure_finite, geometry::velocity_twist};
use nalgebra::{Const, DMatrix, Matrix3, Matrix6, Point3, SMatrix, Vector2, Vector3};

/// Largest number of cameras of a [`MultiCameraPointFeature`] (the number
/// of default component names).
pub const MAX_CAMERAS: usize = 8;

const NAMES: [&str; 2 * MAX_CAMERAS] =
    ["x0", "y0", "x1", "y1", "x2", "y2", "x3", "y3", "x4", "y4", "x5", "y5", "x6", "y6", "x7", "y7"];

/// Relative conditioning threshold of the ray intersection of
/// [`MultiCameraPointFeature::triangulate`]: the rays are reported as
/// (nearly) parallel when the smallest eigenvalue of `Σ (I − uᵢuᵢᵀ)` is
/// below this fraction of the largest.
pub const TRIANGULATION_MIN_CONDITION: f64 = 1e-12;

/// `L_xi · ci_V_c` (2x6): the point's image motion in camera `i` caused by
/// the reference screw.
#[inline]
fn view_block(p: &PointFeature, ci_v_c: &Matrix6<f64>) -> SMatrix<f64, 2, 6> {
    point_interaction(p.x, p.y, 1.0 / p.z) * ci_v_c
}

/// Checks `2 ≤ N ≤ MAX_CAMERAS` views and one rig transform per view;
/// returns `N`.
fn check_rig_size(views: usize, transforms: usize) -> Result<usize> {
    if !(2..=MAX_CAMERAS).contains(&views) {
        return Err(Error::InvalidParameter {
            what: "number of cameras",
            reason: format!("a multi-camera point needs 2..={MAX_CAMERAS} cameras, got {views}"),
        });
    }
    if transforms != views {
        return Err(Error::DimensionMismatch {
            what: "rig transforms (one per camera)",
            expected: views,
            got: transforms,
        });
    }
    Ok(views)
}

/// Checks a rig transform (finite, proper rotation is guaranteed by
/// `Pose`).
fn check_rig_pose(ci_m_c: &Pose) -> Result<()> {
    if ci_m_c.is_finite() { Ok(()) } else { Err(Error::NonFinite { what: "camera rig transform ci_m_c" }) }
}

/// One 3D point seen by `N` cameras (`2 ≤ N ≤ MAX_CAMERAS`) rigidly
/// attached to each other: `s = (x₀, y₀, x₁, y₁, ...)` stacks the
/// normalised coordinates of the point in each camera, and the controlled
/// screw `v_c` is that of a reference frame `c` of the rig (usually camera
/// 0 itself). Camera `i` moves with `v_i = ci_V_c v_c` (the velocity twist
/// of the rig transform `ci_m_c`, see
/// [`velocity_twist`](crate::geometry::velocity_twist)), so
///
/// ```text
/// L_s = [ L_x0 · c0_V_c ]
///       [ L_x1 · c1_V_c ]
///       [      ...      ]
/// ```
///
/// (seed 000, "Image point for a stereovision system", "generalization to
/// multi-cameras systems immediate"). Each block needs the point's depth
/// `Zᵢ` in its camera; [`triangulate`](Self::triangulate) obtains them from
/// the images alone.
///
/// `L_s` has rank 3 for a single point whatever `N` (the point has three
/// degrees of freedom: for two cameras the fourth direction is forbidden
/// by the epipolar constraint).
///
/// Storage: a `Vec` of per-camera data built once at construction;
/// [`interaction`](VisualFeature::interaction) does not allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiCameraPointFeature {
    points: Vec<PointFeature>,
    ci_m_c: Vec<Pose>,
    ci_v_c: Vec<Matrix6<f64>>,
}

impl MultiCameraPointFeature {
    /// From the point measured in each camera (normalised coordinates and
    /// a depth estimate, as [`PointFeature`]s) and the rig: `ci_m_c[i]`
    /// maps coordinates of the reference frame `c` into camera `i`
    /// (`ci_m_c[0]` is the identity when camera 0 is the reference).
    ///
    /// Errors: [`Error::InvalidParameter`] unless
    /// `2 ≤ N ≤ MAX_CAMERAS`, [`Error::DimensionMismatch`] when
    /// `points.len() ≠ ci_m_c.len()`, [`Error::NonFinite`] for a rig
    /// transform with NaN/inf.
    pub fn new(points: &[PointFeature], ci_m_c: &[Pose]) -> Result<Self> {
        check_rig_size(points.len(), ci_m_c.len())?;
        ci_m_c.iter().try_for_each(check_rig_pose)?;
        for p in points {
            // Re-validate: the fields of PointFeature are public.
            PointFeature::new(p.x, p.y, p.z)?;
        }
        Ok(Self {
            points: points.to_vec(),
            ci_m_c: ci_m_c.to_vec(),
            ci_v_c: ci_m_c.iter().map(velocity_twist).collect(),
        })
    }

    /// From the 3D point `c_p` given in the reference frame `c` (m): exact
    /// projection and true depth in each camera.
    ///
    /// Errors: as [`new`](Self::new), and [`Error::BehindCamera`] /
    /// [`Error::NonFinite`] when the point is not in front of every camera.
    pub fn from_reference_point(c_p: &Point3<f64>, ci_m_c: &[Pose]) -> Result<Self> {
        if !(2..=MAX_CAMERAS).contains(&ci_m_c.len()) {
            return Err(Error::InvalidParameter {
                what: "number of cameras",
                reason: format!("a multi-camera point needs 2..={MAX_CAMERAS} cameras, got {}", ci_m_c.len()),
            });
        }
        let mut points = [PointFeature { x: 0.0, y: 0.0, z: 1.0 }; MAX_CAMERAS];
        for (p, m) in points.iter_mut().zip(ci_m_c) {
            check_rig_pose(m)?;
            *p = PointFeature::from_camera_point(&m.transform_point(c_p))?;
        }
        Self::new(&points[..ci_m_c.len()], ci_m_c)
    }

    /// From a point `o_p` of the object frame, the reference frame being
    /// at `c_m_o`; camera `i` sees the object at `ci_m_c[i] · c_m_o`.
    ///
    /// Errors: as [`from_reference_point`](Self::from_reference_point).
    pub fn from_object_point(c_m_o: &Pose, ci_m_c: &[Pose], o_p: &Point3<f64>) -> Result<Self> {
        Self::from_reference_point(&c_m_o.transform_point(o_p), ci_m_c)
    }

    /// From the image measurements alone: the normalised coordinates
    /// `xy[i]` of the point in camera `i`, and the rig. The depths are
    /// obtained by the midpoint triangulation of the `N` rays: the point of
    /// the reference frame minimising the sum of squared distances to the
    /// rays, `X = (Σ Pᵢ)⁻¹ Σ Pᵢ Cᵢ` with `Pᵢ = I − uᵢuᵢᵀ`, `Cᵢ` the centre
    /// and `uᵢ` the unit ray of camera `i` in frame `c`. `L_s` is built
    /// with the measured `xy` and the triangulated depths.
    ///
    /// Errors: as [`new`](Self::new); [`Error::NonFinite`] for a NaN/inf
    /// measurement; [`Error::Singular`] when the rays are (nearly) parallel
    /// (no baseline, or the point on the baseline; threshold
    /// [`TRIANGULATION_MIN_CONDITION`]); [`Error::BehindCamera`] when the
    /// triangulated point is not in front of every camera.
    pub fn triangulate(xy: &[Vector2<f64>], ci_m_c: &[Pose]) -> Result<Self> {
        let n = check_rig_size(xy.len(), ci_m_c.len())?;
        let mut sum_p = Matrix3::<f64>::zeros();
        let mut sum_pc = Vector3::<f64>::zeros();
        for (m, ci_xy) in ci_m_c.iter().zip(xy) {
            check_rig_pose(m)?;
            ensure_finite("image point (x, y)", ci_xy.as_slice())?;
            let c_m_ci = m.inverse();
            let u = c_m_ci.transform_vector(&Vector3::new(ci_xy.x, ci_xy.y, 1.0));
            let u = u.normalize();
            let p = Matrix3::identity() - u * u.transpose();
            sum_p += p;
            sum_pc += p * c_m_ci.translation;
        }
        let eig = sum_p.symmetric_eigenvalues();
        let (lo, hi) = (eig.min(), eig.max());
        if lo.is_nan() || lo <= TRIANGULATION_MIN_CONDITION * hi {
            return Err(Error::Singular(
                "the camera rays are parallel: no baseline or point on the baseline".to_owned(),
            ));
        }
        let c_p = sum_p.try_inverse().ok_or_else(|| Error::Singular("ray intersection matrix".to_owned()))? * sum_pc;
        let mut points = [PointFeature { x: 0.0, y: 0.0, z: 1.0 }; MAX_CAMERAS];
        for ((p, m), ci_xy) in points.iter_mut().zip(ci_m_c).zip(xy) {
            let z = m.transform_point(&Point3::from(c_p)).z;
            *p = PointFeature::new(ci_xy.x, ci_xy.y, z)?;
        }
        Self::new(&points[..n], ci_m_c)
    }

    /// Replaces the point's measurements in every camera (normalised
    /// coordinates and depth estimates, as in [`new`](Self::new)), keeping
    /// the rig: a loop re-measures the feature each iteration without
    /// allocating.
    ///
    /// Errors: [`Error::DimensionMismatch`] unless `points.len()` is the
    /// number of cameras; [`Error::NonFinite`] / [`Error::BehindCamera`]
    /// for an invalid point (the feature is then left unchanged).
    pub fn set_views(&mut self, points: &[PointFeature]) -> Result<()> {
        if points.len() != self.points.len() {
            return Err(Error::DimensionMismatch {
                what: "views (one per camera)",
                expected: self.points.len(),
                got: points.len(),
            });
        }
        for p in points {
            PointFeature::new(p.x, p.y, p.z)?;
        }
        self.points.copy_from_slice(points);
        Ok(())
    }

    /// Number of cameras `N`.
    pub fn n_cameras(&self) -> usize {
        self.points.len()
    }

    /// The point as seen by camera `i` (normalised coordinates and depth).
    pub fn view(&self, i: usize) -> Option<&PointFeature> {
        self.points.get(i)
    }

    /// The rig transform `ci_m_c` of camera `i`.
    pub fn rig_transform(&self, i: usize) -> Option<&Pose> {
        self.ci_m_c.get(i)
    }

    /// The block `L_xi · ci_V_c` (2x6) of camera `i`.
    pub fn block(&self, i: usize) -> Option<SMatrix<f64, 2, 6>> {
        Some(view_block(self.points.get(i)?, self.ci_v_c.get(i)?))
    }

    /// The stacked interaction matrix (`2N x 6`). Allocates; the
    /// [`VisualFeature::interaction`] form writes into a caller buffer.
    pub fn interaction_matrix(&self) -> DMatrix<f64> {
        let mut l = DMatrix::zeros(2 * self.n_cameras(), 6);
        self.interaction(super::rows_mut(&mut l, 0, 2 * self.n_cameras()));
        l
    }
}

impl VisualFeature for MultiCameraPointFeature {
    fn dim(&self) -> usize {
        2 * self.points.len()
    }
    fn value(&self, out: &mut [f64]) {
        for (i, p) in self.points.iter().enumerate() {
            out[2 * i] = p.x;
            out[2 * i + 1] = p.y;
        }
    }
    fn interaction(&self, mut out: InteractionViewMut<'_>) {
        for (i, (p, v)) in self.points.iter().zip(&self.ci_v_c).enumerate() {
            out.fixed_rows_mut::<2>(2 * i).copy_from(&view_block(p, v));
        }
    }
    /// `"x0", "y0", "x1", "y1", ...`
    fn component_names(&self) -> &'static [&'static str] {
        &NAMES[..2 * self.points.len()]
    }
}

/// One 3D point seen by a stereo pair: `s = (x₀, y₀, x₁, y₁)` (normalised
/// coordinates in camera 0 then camera 1), controlled through the screw of
/// camera 0, the reference `c` (seed 000, "Image point for a stereovision
/// system"):
///
/// ```text
/// L_s = [ L_x0          ]     (camera 0 is c: c0_V_c = I)
///       [ L_x1 · c1_V_c ]
/// ```
///
/// with `c1_m_c` the fixed transform from camera 0 to camera 1. `L_s` has
/// rank 3 because of the epipolar constraint. Fixed-size form of
/// [`MultiCameraPointFeature`] with `N = 2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StereoPointFeature {
    /// The point in camera 0 (the reference camera `c`).
    pub p0: PointFeature,
    /// The point in camera 1.
    pub p1: PointFeature,
    /// `c1_m_c`: maps camera-0 coordinates into camera 1.
    pub c1_m_c: Pose,
    c1_v_c: Matrix6<f64>,
}

impl StereoPointFeature {
    /// From the point measured in each camera (normalised coordinates and
    /// depth estimates) and the rig transform `c1_m_c`.
    ///
    /// Errors: [`Error::NonFinite`], [`Error::BehindCamera`] (revalidated
    /// from the public fields of the points).
    pub fn new(p0: PointFeature, p1: PointFeature, c1_m_c: Pose) -> Result<Self> {
        check_rig_pose(&c1_m_c)?;
        let p0 = PointFeature::new(p0.x, p0.y, p0.z)?;
        let p1 = PointFeature::new(p1.x, p1.y, p1.z)?;
        Ok(Self { p0, p1, c1_m_c, c1_v_c: velocity_twist(&c1_m_c) })
    }

    /// From a point `c_p` given in camera 0 (m): exact projections and
    /// depths.
    ///
    /// Errors: [`Error::BehindCamera`] / [`Error::NonFinite`] when the
    /// point is not in front of both cameras.
    pub fn from_reference_point(c_p: &Point3<f64>, c1_m_c: &Pose) -> Result<Self> {
        check_rig_pose(c1_m_c)?;
        Self::new(
            PointFeature::from_camera_point(c_p)?,
            PointFeature::from_camera_point(&c1_m_c.transform_point(c_p))?,
            *c1_m_c,
        )
    }

    /// From a point `o_p` of the object frame, camera 0 being at `c_m_o`
    /// (camera 1 at `c1_m_c · c_m_o`).
    ///
    /// Errors: as [`from_reference_point`](Self::from_reference_point).
    pub fn from_object_point(c_m_o: &Pose, c1_m_c: &Pose, o_p: &Point3<f64>) -> Result<Self> {
        Self::from_reference_point(&c_m_o.transform_point(o_p), c1_m_c)
    }

    /// From the image measurements `xy0`, `xy1` alone, with depths from
    /// the midpoint triangulation (see
    /// [`MultiCameraPointFeature::triangulate`]).
    ///
    /// Errors: those of `MultiCameraPointFeature::triangulate`.
    pub fn triangulate(xy0: Vector2<f64>, xy1: Vector2<f64>, c1_m_c: &Pose) -> Result<Self> {
        let m = MultiCameraPointFeature::triangulate(&[xy0, xy1], &[Pose::identity(), *c1_m_c])?;
        Self::new(m.points[0], m.points[1], *c1_m_c)
    }

    /// The interaction matrix `[L_x0; L_x1 · c1_V_c]` (4x6).
    pub fn interaction_matrix(&self) -> SMatrix<f64, 4, 6> {
        let mut l = SMatrix::<f64, 4, 6>::zeros();
        l.fixed_rows_mut::<2>(0).copy_from(&point_interaction(self.p0.x, self.p0.y, 1.0 / self.p0.z));
        l.fixed_rows_mut::<2>(2).copy_from(&view_block(&self.p1, &self.c1_v_c));
        l
    }
}

impl FixedFeature for StereoPointFeature {
    type Dim = Const<4>;
    fn values(&self) -> [f64; 4] {
        [self.p0.x, self.p0.y, self.p1.x, self.p1.y]
    }
    fn interaction_matrix(&self) -> SMatrix<f64, 4, 6> {
        StereoPointFeature::interaction_matrix(self)
    }
    fn names(&self) -> &'static [&'static str; 4] {
        &["x0", "y0", "x1", "y1"]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ThetaU;
    use crate::testing::{Lcg, check_interaction, random_pose_facing};

    /// A random rigid rig transform `ci_m_c`: baseline 0.05..0.5 m,
    /// rotation up to 25°.
    fn random_rig_pose(rng: &mut Lcg) -> Pose {
        let b = rng.vector3(1.0).normalize() * rng.range(0.05, 0.5);
        let axis = rng.vector3(1.0).normalize();
        Pose::new(b, ThetaU(axis * rng.range(0.0, 25f64.to_radians())))
    }

    /// A rig of `n` cameras (camera 0 the reference), a pose `c_m_o` and a
    /// point with depth ≥ 0.2 m in every camera.
    fn random_config(rng: &mut Lcg, n: usize) -> (Vec<Pose>, Pose, Point3<f64>) {
        loop {
            let mut rig = vec![Pose::identity()];
            rig.extend((1..n).map(|_| random_rig_pose(rng)));
            let c_m_o = random_pose_facing(rng, 0.8, 2.5);
            let o_p = Point3::from(rng.vector3(0.3));
            let c_p = c_m_o.transform_point(&o_p);
            if rig.iter().all(|m| m.transform_point(&c_p).z > 0.2) {
                return (rig, c_m_o, o_p);
            }
        }
    }

    fn rank(l: &DMatrix<f64>, rel: f64) -> usize {
        let sv = l.clone().singular_values();
        let max = sv.max();
        sv.iter().filter(|&&s| s > rel * max).count()
    }

    /// 100 random stereo rigs and points: the stereo feature and the
    /// N = 2 multi-camera feature agree with the numerical derivative to
    /// 1e-6 (scaled), and with each other exactly.
    #[test]
    fn stereo_matches_numerical_derivative_at_100_rigs() {
        let mut rng = Lcg::new(51);
        let mut worst: f64 = 0.0;
        for _ in 0..100 {
            let (rig, c_m_o, o_p) = random_config(&mut rng, 2);
            let check = check_interaction(&c_m_o, |m| StereoPointFeature::from_object_point(m, &rig[1], &o_p))
                .expect("in front of both cameras");
            worst = worst.max(check.max_scaled_error());
            assert!(check.agrees(1e-6), "{check}");
            let check = check_interaction(&c_m_o, |m| MultiCameraPointFeature::from_object_point(m, &rig, &o_p))
                .expect("in front of both cameras");
            assert!(check.agrees(1e-6), "{check}");
            let s = StereoPointFeature::from_object_point(&c_m_o, &rig[1], &o_p).expect("valid");
            let m = MultiCameraPointFeature::from_object_point(&c_m_o, &rig, &o_p).expect("valid");
            assert!((m.interaction_matrix() - s.interaction_matrix()).amax() < 1e-14);
        }
        eprintln!("stereo point: worst scaled error {worst:.2e}");
    }

    /// 100 random rigs of 3..=8 cameras against the checker (1e-6), with a
    /// non-identity reference (`ci_m_c[0] ≠ I`) every other time.
    #[test]
    fn multi_camera_matches_numerical_derivative() {
        let mut rng = Lcg::new(52);
        let mut worst: f64 = 0.0;
        for t in 0..100 {
            let n = 3 + t % 6;
            let (mut rig, c_m_o, o_p) = random_config(&mut rng, n);
            if t % 2 == 1 {
                let c0_m_c = random_rig_pose(&mut rng);
                let c_p = c_m_o.transform_point(&o_p);
                if c0_m_c.transform_point(&c_p).z > 0.2 {
                    rig[0] = c0_m_c;
                }
            }
            let check = check_interaction(&c_m_o, |m| MultiCameraPointFeature::from_object_point(m, &rig, &o_p))
                .expect("in front of all cameras");
            worst = worst.max(check.max_scaled_error());
            assert!(check.agrees(1e-6), "n = {n}: {check}");
        }
        eprintln!("multi-camera point: worst scaled error {worst:.2e}");
    }

    /// Rank 3 for one point, whatever N (relative SVD threshold 1e-9): the
    /// epipolar constraint for N = 2; in general rank ≤ min(3, 2N).
    #[test]
    fn rank_is_three() {
        let mut rng = Lcg::new(53);
        for t in 0..100 {
            let n = 2 + t % 7;
            let (rig, c_m_o, o_p) = random_config(&mut rng, n);
            let m = MultiCameraPointFeature::from_object_point(&c_m_o, &rig, &o_p).expect("valid");
            let l = m.interaction_matrix();
            assert_eq!(rank(&l, 1e-9), 3, "n = {n}");
            assert!(rank(&l, 1e-9) <= 2 * n);
            if n == 2 {
                let s =
                    StereoPointFeature::from_object_point(&c_m_o, &rig[1], &o_p).expect("valid").interaction_matrix();
                let svd = s.svd(false, false);
                let sv = svd.singular_values;
                assert!(sv[3] < 1e-9 * sv[0] && sv[2] > 1e-6 * sv[0], "{sv}");
            }
        }
    }

    /// Triangulation from exact image points recovers the depths.
    #[test]
    fn triangulation_recovers_depths() {
        let mut rng = Lcg::new(54);
        for t in 0..100 {
            let n = 2 + t % 7;
            let (rig, c_m_o, o_p) = random_config(&mut rng, n);
            let truth = MultiCameraPointFeature::from_object_point(&c_m_o, &rig, &o_p).expect("valid");
            let xy: Vec<Vector2<f64>> = (0..n)
                .map(|i| {
                    let p = truth.view(i).expect("view");
                    Vector2::new(p.x, p.y)
                })
                .collect();
            let tri = MultiCameraPointFeature::triangulate(&xy, &rig).expect("baseline");
            for i in 0..n {
                let (a, b) = (tri.view(i).expect("view"), truth.view(i).expect("view"));
                assert!((a.z - b.z).abs() < 1e-9 * b.z, "{} vs {}", a.z, b.z);
            }
            if n == 2 {
                let s = StereoPointFeature::triangulate(xy[0], xy[1], &rig[1]).expect("baseline");
                assert!((s.p1.z - truth.view(1).expect("view").z).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn bad_input_is_typed() {
        let p = PointFeature::new(0.1, 0.0, 1.0).expect("valid");
        let id = Pose::identity();
        let shift = Pose::from_translation(Vector3::new(0.1, 0.0, 0.0));
        assert!(matches!(MultiCameraPointFeature::new(&[p], &[id]), Err(Error::InvalidParameter { .. })));
        assert!(matches!(MultiCameraPointFeature::new(&[p; 9], &[id; 9]), Err(Error::InvalidParameter { .. })));
        assert!(matches!(MultiCameraPointFeature::new(&[p, p], &[id]), Err(Error::DimensionMismatch { .. })));
        let bad_point = PointFeature { z: -1.0, ..p };
        assert!(matches!(MultiCameraPointFeature::new(&[p, bad_point], &[id, shift]), Err(Error::BehindCamera { .. })));
        assert!(matches!(StereoPointFeature::new(p, bad_point, shift), Err(Error::BehindCamera { .. })));
        let nan_pose = Pose::from_translation(Vector3::new(f64::NAN, 0.0, 0.0));
        assert!(matches!(StereoPointFeature::new(p, p, nan_pose), Err(Error::NonFinite { .. })));
        assert!(matches!(
            MultiCameraPointFeature::from_reference_point(&Point3::new(0.0, 0.0, 1.0), &[id, nan_pose]),
            Err(Error::NonFinite { .. })
        ));
        // Behind the second camera (which looks backwards).
        let flipped = Pose::new(Vector3::zeros(), ThetaU::new(0.0, core::f64::consts::PI, 0.0));
        assert!(matches!(
            StereoPointFeature::from_reference_point(&Point3::new(0.0, 0.0, 1.0), &flipped),
            Err(Error::BehindCamera { .. })
        ));
        // No baseline: parallel rays.
        let xy = Vector2::new(0.1, 0.2);
        assert!(matches!(StereoPointFeature::triangulate(xy, xy, &id), Err(Error::Singular(_))));
        // Point (almost) on the baseline: both rays along x.
        let far = Vector2::new(1e8, 0.0);
        assert!(matches!(StereoPointFeature::triangulate(far, far, &shift), Err(Error::Singular(_))));
        assert!(matches!(
            MultiCameraPointFeature::triangulate(&[xy, Vector2::new(f64::NAN, 0.0)], &[id, shift]),
            Err(Error::NonFinite { .. })
        ));
        // Triangulated point behind the cameras: diverging rays meet behind.
        assert!(matches!(
            StereoPointFeature::triangulate(Vector2::new(0.1, 0.0), Vector2::new(-0.1, 0.0), &shift),
            Err(Error::BehindCamera { .. })
        ));
    }

    /// `set_views` re-measures in place: the same feature as a fresh
    /// construction, and bad views are refused without a change.
    #[test]
    fn set_views_matches_a_fresh_feature() {
        let mut rng = Lcg::new(56);
        let (rig, c_m_o, o_p) = random_config(&mut rng, 3);
        let mut m = MultiCameraPointFeature::from_object_point(&Pose::identity(), &rig, &Point3::new(0.0, 0.0, 2.0))
            .expect("valid");
        let fresh = MultiCameraPointFeature::from_object_point(&c_m_o, &rig, &o_p).expect("valid");
        let views: Vec<PointFeature> = (0..3).map(|i| *fresh.view(i).expect("view")).collect();
        m.set_views(&views).expect("valid");
        assert_eq!(m, fresh);
        assert!(matches!(m.set_views(&views[..2]), Err(Error::DimensionMismatch { .. })));
        let mut bad = views.clone();
        bad[1].z = -1.0;
        assert!(matches!(m.set_views(&bad), Err(Error::BehindCamera { .. })));
        assert_eq!(m, fresh);
    }

    #[test]
    fn names_and_accessors() {
        let (rig, c_m_o, o_p) = random_config(&mut Lcg::new(55), 3);
        let m = MultiCameraPointFeature::from_object_point(&c_m_o, &rig, &o_p).expect("valid");
        assert_eq!(m.component_names(), &["x0", "y0", "x1", "y1", "x2", "y2"]);
        assert_eq!(m.n_cameras(), 3);
        assert_eq!(m.rig_transform(1), Some(&rig[1]));
        assert!(m.view(3).is_none() && m.block(3).is_none());
        let l = m.interaction_matrix();
        let b = m.block(2).expect("camera 2");
        assert_eq!(l.fixed_view::<2, 6>(4, 0), b);
        let s = StereoPointFeature::from_object_point(&c_m_o, &rig[1], &o_p).expect("valid");
        assert_eq!(s.component_names(), &["x0", "y0", "x1", "y1"]);
    }
}
