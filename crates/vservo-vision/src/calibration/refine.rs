//! Levenberg–Marquardt bundle adjustment of a planar-grid calibration
//! (Zhang 2000, §3.2 and §3.3, "complete maximum likelihood estimation";
//! damping of Marquardt 1963): the intrinsics `(px, py, u0, v0)`, the
//! distortion and the pose of every view minimise the pixel reprojection
//! error. The projection is Brown–Conrady's radial–tangential model
//! (`k1, k2, p1, p2`, see [`super::BrownDistortion`]); the seed's `kud`
//! model of [`vservo_core::camera::PinholeCamera::meter_to_pixel`] is its
//! special case `k1 = kud`, `k2 = p1 = p2 = 0`, so the first `k` of the 8
//! parameters `(px, py, u0, v0, k1, k2, p1, p2)` are estimated (4: no
//! distortion, 5: `kud`, 8: Brown) and the others stay 0.
//!
//! Normal equations are built block by block (each point touches the
//! intrinsics block, its view's 6 × 6 block and their cross block) into a
//! dense matrix of size `k + 6·views`, solved by Cholesky: for the grids of
//! a calibration (≤ a few dozen views) this is a few hundred unknowns.

use super::PlanarView;
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector, Matrix2, Matrix2x3, Point3, SMatrix, Vector3};
use vservo_core::camera::PinholeCamera;
use vservo_core::geometry::skew;
use vservo_core::{Pose, ThetaU};

/// The state of the adjustment.
#[derive(Debug, Clone)]
pub(crate) struct Bundle {
    /// `(px, py, u0, v0, k1, k2, p1, p2)` (`k1 = kud` for the seed model);
    /// the parameters not estimated stay 0.
    pub intr: [f64; 8],
    /// `c_m_o` of every view.
    pub poses: Vec<Pose>,
}

/// Result of [`adjust`].
#[derive(Debug, Clone)]
pub(crate) struct Adjusted {
    pub bundle: Bundle,
    /// Residual sum of squares, px².
    pub rss: f64,
    /// Inverse of `JᵀJ` at the solution (size `k + 6·views`).
    pub jtj_inv: DMatrix<f64>,
    pub iterations: usize,
}

/// Pixel projection of object point `(X, Y, 0)` and its Jacobians: 2 × 8
/// w.r.t. `(px, py, u0, v0, k1, k2, p1, p2)` and 2 × 6 w.r.t. the pose
/// perturbation `(δt, δω)` with `R ← exp([δω]×) R`, `t ← t + δt`.
#[allow(clippy::type_complexity)]
fn project(
    intr: &[f64; 8],
    pose: &Pose,
    o: &Point3<f64>,
) -> Option<([f64; 2], SMatrix<f64, 2, 8>, SMatrix<f64, 2, 6>)> {
    let [px, py, u0, v0, k1, k2, p1, p2] = *intr;
    let ro = pose.rotation * o.coords;
    let c = ro + pose.translation;
    if !(c.z > 0.0) {
        return None;
    }
    let iz = 1.0 / c.z;
    let (x, y) = (c.x * iz, c.y * iz);
    let r2 = x * x + y * y;
    let d = 1.0 + k1 * r2 + k2 * r2 * r2;
    let xd = x * d + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    let yd = y * d + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    let uv = [u0 + px * xd, v0 + py * yd];
    #[rustfmt::skip]
    let ji = SMatrix::<f64, 2, 8>::from_row_slice(&[
        xd, 0.0, 1.0, 0.0, px * x * r2, px * x * r2 * r2, px * 2.0 * x * y, px * (r2 + 2.0 * x * x),
        0.0, yd, 0.0, 1.0, py * y * r2, py * y * r2 * r2, py * (r2 + 2.0 * y * y), py * 2.0 * x * y,
    ]);
    // ∂(u, v)/∂(x, y) of the distorted model
    let dd = k1 + 2.0 * k2 * r2; // ∂d/∂(r²)
    let cross = 2.0 * x * y * dd + 2.0 * p1 * x + 2.0 * p2 * y;
    let jd = Matrix2::new(
        px * (d + 2.0 * x * x * dd + 2.0 * p1 * y + 6.0 * p2 * x),
        px * cross,
        py * cross,
        py * (d + 2.0 * y * y * dd + 6.0 * p1 * y + 2.0 * p2 * x),
    );
    let jp = Matrix2x3::new(iz, 0.0, -x * iz, 0.0, iz, -y * iz);
    let jc: Matrix2x3<f64> = jd * jp;
    let jw: Matrix2x3<f64> = -(jc * skew(&ro));
    let mut jpose = SMatrix::<f64, 2, 6>::zeros();
    jpose.fixed_view_mut::<2, 3>(0, 0).copy_from(&jc);
    jpose.fixed_view_mut::<2, 3>(0, 3).copy_from(&jw);
    Some((uv, ji, jpose))
}

/// Pixel of the grid point `o` (plane `Z = 0`) seen from `pose` through
/// `intr`; `None` behind the camera.
pub(crate) fn reproject(intr: &[f64; 8], pose: &Pose, o: &nalgebra::Point2<f64>) -> Option<nalgebra::Point2<f64>> {
    project(intr, pose, &Point3::new(o.x, o.y, 0.0)).map(|(uv, _, _)| nalgebra::Point2::new(uv[0], uv[1]))
}

/// Residual sum of squares of a bundle (px²); `None` if a point is behind
/// its camera.
pub(crate) fn rss(b: &Bundle, views: &[PlanarView]) -> Option<f64> {
    let mut s = 0.0;
    for (view, pose) in views.iter().zip(&b.poses) {
        for (o, p) in view.object.iter().zip(&view.pixels) {
            let (uv, _, _) = project(&b.intr, pose, &Point3::new(o.x, o.y, 0.0))?;
            s += (uv[0] - p.x).powi(2) + (uv[1] - p.y).powi(2);
        }
    }
    Some(s)
}

/// Per-view RMS reprojection error (px).
pub(crate) fn view_rms(b: &Bundle, views: &[PlanarView]) -> Vec<f64> {
    views
        .iter()
        .zip(&b.poses)
        .map(|(view, pose)| {
            let s: f64 = view
                .object
                .iter()
                .zip(&view.pixels)
                .map(|(o, p)| match project(&b.intr, pose, &Point3::new(o.x, o.y, 0.0)) {
                    Some((uv, _, _)) => (uv[0] - p.x).powi(2) + (uv[1] - p.y).powi(2),
                    None => f64::INFINITY,
                })
                .sum();
            (s / view.object.len().max(1) as f64).sqrt()
        })
        .collect()
}

/// Normal equations `JᵀJ`, `Jᵀr` (r = observed − predicted) for `k`
/// estimated intrinsics.
fn normal_equations(b: &Bundle, views: &[PlanarView], k: usize) -> Option<(DMatrix<f64>, DVector<f64>)> {
    let n = k + 6 * views.len();
    let mut a = DMatrix::zeros(n, n);
    let mut g = DVector::zeros(n);
    for (vi, (view, pose)) in views.iter().zip(&b.poses).enumerate() {
        let off = k + 6 * vi;
        let mut aii = DMatrix::<f64>::zeros(k, k);
        let mut app = SMatrix::<f64, 6, 6>::zeros();
        let mut aip = DMatrix::<f64>::zeros(k, 6);
        for (o, p) in view.object.iter().zip(&view.pixels) {
            let (uv, ji, jp) = project(&b.intr, pose, &Point3::new(o.x, o.y, 0.0))?;
            let ji = ji.columns(0, k);
            let r = nalgebra::Vector2::new(p.x - uv[0], p.y - uv[1]);
            aii += ji.transpose() * ji;
            app += jp.transpose() * jp;
            aip += ji.transpose() * jp;
            let gi = ji.transpose() * r;
            for q in 0..k {
                g[q] += gi[q];
            }
            let gp = jp.transpose() * r;
            for q in 0..6 {
                g[off + q] += gp[q];
            }
        }
        let mut top = a.view_mut((0, 0), (k, k));
        top += &aii;
        a.view_mut((off, off), (6, 6)).copy_from(&app);
        a.view_mut((0, off), (k, 6)).copy_from(&aip);
        a.view_mut((off, 0), (6, k)).copy_from(&aip.transpose());
    }
    Some((a, g))
}

fn apply(b: &Bundle, delta: &DVector<f64>, k: usize) -> Bundle {
    let mut intr = b.intr;
    for (q, v) in intr.iter_mut().take(k).enumerate() {
        *v += delta[q];
    }
    let poses = b
        .poses
        .iter()
        .enumerate()
        .map(|(vi, pose)| {
            let d = delta.rows(k + 6 * vi, 6);
            let w = ThetaU(Vector3::new(d[3], d[4], d[5])).to_rotation();
            Pose::from_parts(pose.translation + Vector3::new(d[0], d[1], d[2]), w * pose.rotation)
        })
        .collect();
    Bundle { intr, poses }
}

/// Levenberg–Marquardt from `start`, estimating the first `k` parameters
/// of [`Bundle::intr`] (4, 5 or 8) and every pose.
///
/// Errors: [`Error::BehindCamera`]-free by construction (steps putting a
/// point behind its camera are rejected); [`Error::Singular`] if `JᵀJ` is
/// not invertible at the solution; [`Error::NotConverged`] if no finite
/// solution is reached.
pub(crate) fn adjust(start: Bundle, views: &[PlanarView], k: usize, max_iterations: usize) -> Result<Adjusted> {
    let mut b = start;
    let mut cost = rss(&b, views).ok_or(Error::NoSolution("initial guess puts the grid behind the camera"))?;
    let mut mu = 1e-3;
    let mut iterations = 0;
    while iterations < max_iterations {
        iterations += 1;
        let (a, g) = normal_equations(&b, views, k).ok_or(Error::NoSolution("grid behind the camera"))?;
        let mut improved = false;
        let mut converged = false;
        for _ in 0..20 {
            let mut damped = a.clone();
            for q in 0..damped.nrows() {
                damped[(q, q)] += mu * a[(q, q)].max(1e-12);
            }
            let Some(ch) = damped.cholesky() else {
                mu *= 10.0;
                continue;
            };
            let delta = ch.solve(&g);
            let trial = apply(&b, &delta, k);
            match rss(&trial, views) {
                Some(c) if c.is_finite() && c <= cost => {
                    let small_step = delta.norm() <= 1e-14 * (1.0 + b.intr[0].abs());
                    let small_gain = cost - c <= 1e-15 * cost.max(1e-300);
                    converged = small_step || small_gain || c == 0.0;
                    b = trial;
                    cost = c;
                    mu = (mu / 10.0).max(1e-12);
                    improved = true;
                    break;
                }
                _ => mu *= 10.0,
            }
        }
        if !improved || converged {
            break;
        }
    }
    if !(cost.is_finite() && b.intr.iter().all(|v| v.is_finite())) {
        return Err(Error::NotConverged { method: "calibration bundle adjustment", iterations });
    }
    let (a, _) = normal_equations(&b, views, k).ok_or(Error::NoSolution("grid behind the camera"))?;
    let jtj_inv = a.cholesky().ok_or(Error::Singular("JᵀJ of the calibration at the solution"))?.inverse();
    Ok(Adjusted { bundle: b, rss: cost, jtj_inv, iterations })
}

/// A camera from the adjusted intrinsics, `kud = k1` (with `kdu` left to
/// the caller).
pub(crate) fn camera_of(intr: &[f64; 8]) -> Result<PinholeCamera> {
    Ok(PinholeCamera::new(intr[0], intr[1], intr[2], intr[3])?.with_distortion(intr[4], 0.0)?)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// The analytic Jacobians of `project` agree with central differences.
    #[test]
    fn projection_jacobians_match_finite_differences() {
        let intr = [800.0, 780.0, 320.0, 240.0, -0.2, 0.05, 1.5e-3, -8e-4];
        let pose = Pose::new(Vector3::new(0.05, -0.02, 0.7), ThetaU::new(0.3, -0.2, 0.1));
        let o = Point3::new(0.08, -0.05, 0.0);
        let (_, ji, jp) = project(&intr, &pose, &o).unwrap();
        let h = 1e-6;
        for q in 0..8 {
            let (mut a, mut b) = (intr, intr);
            a[q] += h;
            b[q] -= h;
            let (ua, _, _) = project(&a, &pose, &o).unwrap();
            let (ub, _, _) = project(&b, &pose, &o).unwrap();
            for r in 0..2 {
                let fd = (ua[r] - ub[r]) / (2.0 * h);
                assert!((fd - ji[(r, q)]).abs() <= 1e-6 * (1.0 + fd.abs()), "intrinsic {q}");
            }
        }
        for q in 0..6 {
            let mut d = DVector::zeros(6);
            d[q] = h;
            let b0 = Bundle { intr, poses: vec![pose] };
            let (ua, _, _) = project(&intr, &apply(&b0, &d, 0).poses[0], &o).unwrap();
            let (ub, _, _) = project(&intr, &apply(&b0, &(-d), 0).poses[0], &o).unwrap();
            for r in 0..2 {
                let fd = (ua[r] - ub[r]) / (2.0 * h);
                assert!((fd - jp[(r, q)]).abs() <= 1e-5 * (1.0 + fd.abs()), "pose {q}: {fd} vs {}", jp[(r, q)]);
            }
        }
    }
}
