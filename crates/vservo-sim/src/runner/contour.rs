//! Lines and ellipses measured the way a camera measures them, when pixel
//! noise or a coarse calibration is in effect: points are sampled along
//! the exact image primitive, taken to true pixels (with the true
//! distortion), perturbed by the pixel noise, converted to metres through
//! the intrinsics the controller believes, and the primitive is fitted
//! back — a total-least-squares line, an algebraic conic. A sphere is
//! measured from its outline ellipse ([`measure_sphere`]), a cylinder from
//! its two limb lines ([`measure_cylinder`]).
//!
//! Without noise and with the true intrinsics the exact primitive is used
//! unchanged (so every exact run stays bit-identical).

use super::world::Cameras;
use nalgebra::{Matrix2, Matrix3, SMatrix, SymmetricEigen, Vector2};
use vservo_core::{
    Error, Result,
    feature::{CylinderFeature, SphereFeature},
    primitive::{ImageEllipse, ImageLine},
    testing::Lcg,
};

/// Samples along a line (the visible part) or around an ellipse.
pub const LINE_SAMPLES: usize = 20;
/// Samples around an ellipse.
pub const ELLIPSE_SAMPLES: usize = 36;

/// Whether the contour path applies: noise, or other intrinsics than the
/// true ones.
pub fn applies(cams: &Cameras, noise: &Option<(f64, &mut Lcg)>) -> bool {
    cams.estimated != cams.truth || noise.as_ref().is_some_and(|(s, _)| *s > 0.0)
}

/// A sample in true normalised coordinates → true pixel → noise →
/// estimated normalised coordinates.
fn measure_point(cams: &Cameras, p: Vector2<f64>, noise: &mut Option<(f64, &mut Lcg)>) -> Result<Vector2<f64>> {
    let (mut u, mut v) = cams.truth.meter_to_pixel(p.x, p.y);
    if let Some((sigma, rng)) = noise
        && *sigma > 0.0
    {
        u += *sigma * rng.normal();
        v += *sigma * rng.normal();
    }
    let (x, y) = cams.estimated.pixel_to_meter_exact(u, v)?;
    Ok(Vector2::new(x, y))
}

/// The image rectangle in true normalised coordinates (distortion
/// ignored: it only bounds where samples are taken). An unbounded image
/// samples the 2×2 square centred on `foot`, the line's point closest to
/// the optical axis.
fn normalised_bounds(cams: &Cameras, foot: Vector2<f64>) -> (Vector2<f64>, Vector2<f64>) {
    let c = &cams.truth;
    let Some(size) = cams.image else {
        return (foot - Vector2::new(1.0, 1.0), foot + Vector2::new(1.0, 1.0));
    };
    let (w, h) = (f64::from(size.width), f64::from(size.height));
    let lo = Vector2::new((-0.5 - c.u0) / c.px, (-0.5 - c.v0) / c.py);
    let hi = Vector2::new((w - 0.5 - c.u0) / c.px, (h - 0.5 - c.v0) / c.py);
    (lo, hi)
}

/// The line `exact` measured from [`LINE_SAMPLES`] points spread over its
/// visible part.
///
/// Errors: [`Error::Degenerate`] when the line does not cross the image.
pub fn measure_line(cams: &Cameras, exact: ImageLine, noise: &mut Option<(f64, &mut Lcg)>) -> Result<ImageLine> {
    let (s, c) = exact.theta.sin_cos();
    let p0 = Vector2::new(c, s) * exact.rho;
    let d = Vector2::new(-s, c);
    // Liang–Barsky clipping of p0 + t d to the image rectangle.
    let (lo, hi) = normalised_bounds(cams, p0);
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..2 {
        if d[k].abs() < 1e-15 {
            if p0[k] < lo[k] || p0[k] > hi[k] {
                t1 = f64::NEG_INFINITY;
            }
            continue;
        }
        let (a, b) = ((lo[k] - p0[k]) / d[k], (hi[k] - p0[k]) / d[k]);
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    if t1.is_nan() || t1 <= t0 {
        return Err(Error::Degenerate("the line does not cross the image".into()));
    }
    let mut pts = [Vector2::zeros(); LINE_SAMPLES];
    for (k, p) in pts.iter_mut().enumerate() {
        let t = t0 + (t1 - t0) * (k as f64 + 0.5) / LINE_SAMPLES as f64;
        *p = measure_point(cams, p0 + d * t, noise)?;
    }
    let mean = pts.iter().sum::<Vector2<f64>>() / LINE_SAMPLES as f64;
    let mut scatter = Matrix2::zeros();
    for p in &pts {
        let q = p - mean;
        scatter += q * q.transpose();
    }
    // The normal is the eigenvector of the smallest eigenvalue.
    let eig = SymmetricEigen::new(scatter);
    let k = if eig.eigenvalues[0] <= eig.eigenvalues[1] { 0 } else { 1 };
    let mut n = Vector2::new(eig.eigenvectors[(0, k)], eig.eigenvectors[(1, k)]);
    // The orientation of the exact line: (ρ, θ) and (−ρ, θ + π) are the
    // same line; keep the one continuous with the feature.
    if n.dot(&Vector2::new(c, s)) < 0.0 {
        n = -n;
    }
    ImageLine::new(n.dot(&mean), n.y.atan2(n.x))
}

/// The ellipse `exact` measured from [`ELLIPSE_SAMPLES`] points of its
/// boundary (algebraic conic fit in centred, scaled coordinates).
///
/// Errors: [`Error::Degenerate`] when the fitted conic is not an ellipse
/// (noise large against the ellipse).
pub fn measure_ellipse(
    cams: &Cameras,
    exact: &ImageEllipse,
    noise: &mut Option<(f64, &mut Lcg)>,
) -> Result<ImageEllipse> {
    let mut pts = [Vector2::zeros(); ELLIPSE_SAMPLES];
    for (k, p) in pts.iter_mut().enumerate() {
        let phi = core::f64::consts::TAU * k as f64 / ELLIPSE_SAMPLES as f64;
        *p = measure_point(cams, exact.boundary_point(phi), noise)?;
    }
    // Conditioning: centre on the mean, scale to unit mean distance.
    let mean = pts.iter().sum::<Vector2<f64>>() / ELLIPSE_SAMPLES as f64;
    let scale = pts.iter().map(|p| (p - mean).norm()).sum::<f64>() / ELLIPSE_SAMPLES as f64;
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(Error::Degenerate("ellipse samples collapsed to a point".into()));
    }
    // a·(x², xy, y², x, y, 1) = 0: the eigenvector of the smallest
    // eigenvalue of the scatter matrix (‖a‖ = 1).
    let mut scatter = SMatrix::<f64, 6, 6>::zeros();
    for p in &pts {
        let q = (p - mean) / scale;
        let row = SMatrix::<f64, 6, 1>::from_column_slice(&[q.x * q.x, q.x * q.y, q.y * q.y, q.x, q.y, 1.0]);
        scatter += row * row.transpose();
    }
    let eig = SymmetricEigen::new(scatter);
    let k = eig.eigenvalues.imin();
    let a = eig.eigenvectors.column(k);
    // The conic in scaled coordinates, then back: p = mean + scale q.
    let q = Matrix3::new(a[0], a[1] / 2.0, a[3] / 2.0, a[1] / 2.0, a[2], a[4] / 2.0, a[3] / 2.0, a[4] / 2.0, a[5]);
    let t = Matrix3::new(1.0 / scale, 0.0, -mean.x / scale, 0.0, 1.0 / scale, -mean.y / scale, 0.0, 0.0, 1.0);
    ImageEllipse::from_conic_matrix(&(t.transpose() * q * t))
}

/// The sphere feature as a camera measures it: the outline of the sphere
/// (its image, an ellipse — seed 000 "case of the sphere") is sampled and
/// fitted back by [`measure_ellipse`], and the feature is computed from
/// the fitted ellipse: `(xg, yg)` its centre (the centre of gravity of an
/// ellipse is its centre) and `a = 4π √(n20 n02 − n11²)` its area
/// ([`ImageEllipse::area`], `= π α β`), exactly the quantities
/// [`SphereFeature`] defines. The 3D data of the interaction matrix stay
/// the true sphere (as the true plane stays with a measured line).
///
/// Errors: those of [`measure_ellipse`].
pub fn measure_sphere(
    cams: &Cameras,
    exact: &SphereFeature,
    noise: &mut Option<(f64, &mut Lcg)>,
) -> Result<SphereFeature> {
    let m = measure_ellipse(cams, &exact.ellipse()?, noise)?;
    let a = m.area();
    if !(a > 0.0 && a.is_finite()) {
        return Err(Error::Degenerate("the fitted outline of the sphere has no area".into()));
    }
    Ok(SphereFeature { xg: m.xg, yg: m.yg, a, sphere: exact.sphere })
}

/// The cylinder feature `(ρ1, θ1, ρ2, θ2)` as a camera measures it: each
/// limb line is sampled over its visible part and fitted back by
/// [`measure_line`] (orientation kept continuous with the exact limb);
/// the limb surface of the interaction matrix stays the true one.
///
/// Errors: those of [`measure_line`] (a limb outside the image).
pub fn measure_cylinder(
    cams: &Cameras,
    exact: &CylinderFeature,
    noise: &mut Option<(f64, &mut Lcg)>,
) -> Result<CylinderFeature> {
    let l1 = measure_line(cams, exact.limb1, noise)?;
    let l2 = measure_line(cams, exact.limb2, noise)?;
    CylinderFeature::new(l1, l2, exact.limb_plane)
}

#[cfg(test)]
mod tests {
    use super::*;
    use vservo_core::camera::{ImageSize, PinholeCamera};

    fn cams(estimated: PinholeCamera) -> Cameras {
        let truth = PinholeCamera::new(800.0, 800.0, 320.0, 240.0).expect("valid");
        Cameras { truth, estimated, xi: 0.0, image: Some(ImageSize::new(640, 480)) }
    }

    #[test]
    fn without_noise_the_fits_return_the_exact_primitives() {
        let truth = PinholeCamera::new(800.0, 800.0, 320.0, 240.0).expect("valid");
        let c = cams(truth);
        for (rho, theta) in [(0.1, 0.3), (-0.05, 2.5), (0.2, -1.2), (0.0, 0.0)] {
            let exact = ImageLine::new(rho, theta).expect("line");
            let m = measure_line(&c, exact, &mut None).expect("measured");
            assert!((m.rho - exact.rho).abs() < 1e-12 && (m.theta - exact.theta).abs() < 1e-12, "{m:?} {exact:?}");
        }
        let e = ImageEllipse::from_axes(0.05, -0.03, 0.12, 0.07, 0.4).expect("ellipse");
        let m = measure_ellipse(&c, &e, &mut None).expect("measured");
        for (a, b) in [(m.xg, e.xg), (m.yg, e.yg), (m.n20, e.n20), (m.n11, e.n11), (m.n02, e.n02)] {
            assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()), "{a} vs {b}");
        }
    }

    #[test]
    fn noise_moves_the_fits_by_about_its_size_and_other_intrinsics_scale_them() {
        let truth = PinholeCamera::new(800.0, 800.0, 320.0, 240.0).expect("valid");
        let c = cams(truth);
        let exact = ImageLine::new(0.1, 0.3).expect("line");
        let mut rng = Lcg::new(3);
        let mut noise = Some((1.0, &mut rng));
        let m = measure_line(&c, exact, &mut noise).expect("measured");
        let d_rho_px = (m.rho - exact.rho).abs() * 800.0;
        assert!(d_rho_px > 1e-4 && d_rho_px < 1.0, "{d_rho_px} px");
        // a camera believed to have a 10 % longer focal length sees the
        // line 10 % closer to the centre
        let coarse = cams(PinholeCamera::new(880.0, 880.0, 320.0, 240.0).expect("valid"));
        let m = measure_line(&coarse, exact, &mut None).expect("measured");
        assert!((m.rho - exact.rho / 1.1).abs() < 1e-12 && (m.theta - exact.theta).abs() < 1e-12);
        // a line outside the image cannot be measured
        let far = ImageLine::new(2.0, 0.0).expect("line");
        assert!(measure_line(&c, far, &mut None).is_err());
        let e = ImageEllipse::from_axes(0.0, 0.0, 0.1, 0.05, 0.0).expect("ellipse");
        let mut rng = Lcg::new(4);
        let m = measure_ellipse(&c, &e, &mut Some((1.0, &mut rng))).expect("measured");
        assert!((m.xg - e.xg).abs() * 800.0 < 1.0 && (m.xg - e.xg).abs() > 0.0);
    }

    #[test]
    fn sphere_and_cylinder_without_noise_are_the_exact_features() {
        use nalgebra::{Point3, Vector3};
        use vservo_core::{
            Pose,
            primitive::{Cylinder, Sphere},
        };
        let truth = PinholeCamera::new(800.0, 800.0, 320.0, 240.0).expect("valid");
        let c = cams(truth);
        let mut rng = Lcg::new(11);
        let (mut worst_s, mut worst_c) = (0.0_f64, 0.0_f64);
        for _ in 0..100 {
            let t = Vector3::new(rng.range(-0.15, 0.15), rng.range(-0.1, 0.1), rng.range(0.5, 1.5));
            let c_m_o = Pose::from_translation(t);
            let ball = Sphere::new(Point3::origin(), rng.range(0.02, 0.08)).expect("sphere");
            let exact = SphereFeature::from_sphere(&c_m_o, &ball).expect("visible");
            let m = measure_sphere(&c, &exact, &mut None).expect("measured");
            worst_s = worst_s.max((m.xg - exact.xg).abs()).max((m.yg - exact.yg).abs());
            worst_s = worst_s.max((m.a - exact.a).abs() / exact.a);
            let dir = Vector3::new(rng.range(-0.3, 0.3), 1.0, rng.range(-0.3, 0.3));
            let cyl = Cylinder::new(Point3::origin(), dir, rng.range(0.02, 0.06)).expect("cylinder");
            let exact = CylinderFeature::from_cylinder(&c_m_o, &cyl).expect("visible");
            let m = measure_cylinder(&c, &exact, &mut None).expect("measured");
            for (a, b) in [(m.limb1, exact.limb1), (m.limb2, exact.limb2)] {
                worst_c = worst_c.max((a.rho - b.rho).abs()).max((a.theta - b.theta).abs());
            }
            assert_eq!(m.limb_plane, exact.limb_plane);
        }
        assert!(worst_s < 1e-9 && worst_c < 1e-9, "sphere {worst_s:e}, cylinder {worst_c:e}");
        // noise of a pixel moves the measured sphere by a fraction of a pixel
        let ball = Sphere::new(Point3::origin(), 0.05).expect("sphere");
        let exact =
            SphereFeature::from_sphere(&Pose::from_translation(Vector3::new(0.0, 0.0, 0.8)), &ball).expect("ok");
        let mut rng = Lcg::new(5);
        let m = measure_sphere(&c, &exact, &mut Some((1.0, &mut rng))).expect("measured");
        let d = (m.xg - exact.xg).abs() * 800.0;
        assert!(d > 1e-4 && d < 1.0, "{d} px");
    }
}
