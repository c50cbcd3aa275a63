//! The polar signature of a planar contour as Fourier coefficients (seed
//! 001, "2D visual features: planar object with complex shapes": "polar
//! signature ρ(θ) of edges as Fourier series"; C. Collewet and F.
//! Chaumette, "A contour approach for image-based control on objects with
//! complex shape", IROS 2000).

use super::{ComponentName, InteractionViewMut, VisualFeature, point_interaction};
use crate::{
    Error, Pose, Result,
    feature::Moments,
    primitive::{ImagePolygon, InverseDepthPlane, PlanarPolygon},
};
use nalgebra::{DMatrix, Point2, SMatrix};

/// Component names of the first eight harmonics, `a0, a1, b1, …, a8, b8`
/// (a signature with more harmonics names the rest through
/// [`VisualFeature::component_name`]).
pub const SIGNATURE_COMPONENT_NAMES: [&str; 17] =
    ["a0", "a1", "b1", "a2", "b2", "a3", "b3", "a4", "b4", "a5", "b5", "a6", "b6", "a7", "b7", "a8", "b8"];

/// `s = (a_0, a_1, b_1, …, a_K, b_K)`: the first `K` Fourier coefficients
/// of the polar signature `ρ(θ)` of an image polygon (normalised
/// coordinates) about the centre of gravity `g = (x_g, y_g)` of its region,
/// sampled at `N` directions `θ_j = 2πj/N`:
///
/// ```text
/// ρ_j = distance from g to the contour along (cos θ_j, sin θ_j),
/// a_0 = (1/N) Σ_j ρ_j,   a_k = (2/N) Σ_j ρ_j cos kθ_j,   b_k = (2/N) Σ_j ρ_j sin kθ_j.
/// ```
///
/// Interaction matrix (vservo): ray `j` meets edge `(P, Q)` at
/// `g + ρ_j u_j = P + t (Q − P)`. Each vertex moves as an image point with
/// the planar depth `1/Z = Ax + By + C` ([`point_interaction`]), the centre
/// of gravity with [`Moments::center_interaction`], and the directions
/// `u_j` are fixed in the image; differentiating and eliminating `ṫ` by a
/// cross product with `d = Q − P` gives
///
/// ```text
/// L_ρj = ((1 − t) L_P + t L_Q − L_g) ×₂ d / (u_j ×₂ d),   a ×₂ b = a_x b_y − a_y b_x,
/// ```
///
/// (only the motion normal to the edge matters, and it is the linear
/// interpolation of the vertices' normal motions since the edge stays a
/// straight segment), and `L_ak`, `L_bk` are the same sums of the `L_ρj`.
///
/// The contour must be star-shaped about `g` (each ray meets it once).
/// `ρ_j` is not differentiable where a ray passes through a vertex;
/// [`vertex_margin`](Self::vertex_margin) reports how far from that the
/// sampling is.
#[derive(Debug, Clone, PartialEq)]
pub struct PolarSignatureFeature {
    k: usize,
    samples: usize,
    moments: Moments,
    rho: Vec<f64>,
    rows: Vec<SMatrix<f64, 1, 6>>,
    values: Vec<f64>,
    interaction: DMatrix<f64>,
    margin: f64,
}

impl PolarSignatureFeature {
    /// Buffers for `K ≥ 1` harmonics and `N` samples (`N > 2K`, so the
    /// harmonics are not aliased). The only allocation of the type.
    ///
    /// Errors: [`Error::InvalidParameter`].
    pub fn new(harmonics: usize, samples: usize) -> Result<Self> {
        if harmonics == 0 || samples <= 2 * harmonics {
            return Err(Error::InvalidParameter {
                what: "polar signature",
                reason: format!("needs K ≥ 1 and N > 2K samples, got K = {harmonics}, N = {samples}"),
            });
        }
        let dim = 2 * harmonics + 1;
        Ok(Self {
            k: harmonics,
            samples,
            moments: Moments::new(2)?,
            rho: vec![0.0; samples],
            rows: vec![SMatrix::zeros(); samples],
            values: vec![0.0; dim],
            interaction: DMatrix::zeros(dim, 6),
            margin: 0.0,
        })
    }

    /// Recomputes the feature, without allocating, from the image polygon
    /// `vertices` (normalised, in order along the contour) and the object
    /// plane `1/Z = Ax + By + C`.
    ///
    /// Errors: those of [`Moments::fill_region`], [`Error::BehindCamera`]
    /// for a vertex with `1/Z ≤ 0`, [`Error::Degenerate`] when a ray does
    /// not meet the contour exactly once (not star-shaped about `g`).
    pub fn fill(&mut self, vertices: &[Point2<f64>], plane: &InverseDepthPlane) -> Result<()> {
        crate::error::ensure_finite("plane 1/Z = Ax + By + C", &[plane.a, plane.b, plane.c])?;
        self.moments.fill_region(vertices)?;
        let lg = self.moments.center_interaction(plane)?;
        let (gx, gy) = self.moments.center();
        for v in vertices {
            let iz = plane.inverse_depth(v.x, v.y);
            if iz.is_nan() || iz <= 0.0 {
                return Err(Error::BehindCamera { z: 1.0 / iz });
            }
        }
        let cross = |ax: f64, ay: f64, bx: f64, by: f64| ax * by - ay * bx;
        let n = vertices.len();
        self.margin = f64::INFINITY;
        for j in 0..self.samples {
            let th = 2.0 * core::f64::consts::PI * j as f64 / self.samples as f64;
            let (uy, ux) = th.sin_cos();
            let mut hit = None;
            let mut hits = 0;
            for a in 0..n {
                let (p, q) = (vertices[a], vertices[(a + 1) % n]);
                let (dx, dy) = (q.x - p.x, q.y - p.y);
                let den = cross(ux, uy, dx, dy);
                if den == 0.0 {
                    continue;
                }
                let (qx, qy) = (p.x - gx, p.y - gy);
                let rho = cross(qx, qy, dx, dy) / den;
                let t = cross(qx, qy, ux, uy) / den;
                if rho > 0.0 && (0.0..1.0).contains(&t) {
                    hits += 1;
                    hit = Some((a, rho, t, den));
                }
            }
            let Some((a, rho, t, den)) = hit.filter(|_| hits == 1) else {
                return Err(Error::Degenerate(format!(
                    "polar signature: ray {j} meets the contour {hits} times (contour not star-shaped about its centre)"
                )));
            };
            self.margin = self.margin.min(t.min(1.0 - t));
            let (p, q) = (vertices[a], vertices[(a + 1) % n]);
            let lp = point_interaction(p.x, p.y, plane.inverse_depth(p.x, p.y));
            let lq = point_interaction(q.x, q.y, plane.inverse_depth(q.x, q.y));
            let w = lp * (1.0 - t) + lq * t - lg;
            let (dx, dy) = (q.x - p.x, q.y - p.y);
            self.rho[j] = rho;
            self.rows[j] = (w.row(0) * dy - w.row(1) * dx) / den;
        }
        self.values.iter_mut().for_each(|v| *v = 0.0);
        self.interaction.fill(0.0);
        let nf = self.samples as f64;
        for j in 0..self.samples {
            let th = 2.0 * core::f64::consts::PI * j as f64 / nf;
            let (rho, row) = (self.rho[j], self.rows[j]);
            self.values[0] += rho / nf;
            add_row(&mut self.interaction, 0, &row, 1.0 / nf);
            for h in 1..=self.k {
                let (s, c) = (h as f64 * th).sin_cos();
                self.values[2 * h - 1] += 2.0 * c * rho / nf;
                self.values[2 * h] += 2.0 * s * rho / nf;
                add_row(&mut self.interaction, 2 * h - 1, &row, 2.0 * c / nf);
                add_row(&mut self.interaction, 2 * h, &row, 2.0 * s / nf);
            }
        }
        Ok(())
    }

    /// From a planar polygon seen from `c_m_o` (allocates its buffers).
    pub fn from_polygon(c_m_o: &Pose, polygon: &PlanarPolygon, harmonics: usize, samples: usize) -> Result<Self> {
        let image: ImagePolygon = polygon.project(c_m_o)?;
        let mut f = Self::new(harmonics, samples)?;
        f.fill(&image.vertices, &image.plane)?;
        Ok(f)
    }

    /// The number of harmonics `K`.
    pub fn harmonics(&self) -> usize {
        self.k
    }

    /// The sampled signature `ρ_j` (normalised units), `j = 0 … N−1`.
    pub fn signature(&self) -> &[f64] {
        &self.rho
    }

    /// The smallest `min(t, 1 − t)` over the rays' edge parameters: 0 when
    /// a ray passes through a vertex (where `ρ_j` has a kink).
    pub fn vertex_margin(&self) -> f64 {
        self.margin
    }

    /// The interaction matrix (`(2K+1) x 6`).
    pub fn interaction_matrix(&self) -> &DMatrix<f64> {
        &self.interaction
    }
}

fn add_row(m: &mut DMatrix<f64>, r: usize, row: &SMatrix<f64, 1, 6>, k: f64) {
    for c in 0..6 {
        m[(r, c)] += k * row[c];
    }
}

impl VisualFeature for PolarSignatureFeature {
    fn dim(&self) -> usize {
        2 * self.k + 1
    }
    fn value(&self, out: &mut [f64]) {
        out[..self.values.len()].copy_from_slice(&self.values);
    }
    fn interaction(&self, mut out: InteractionViewMut<'_>) {
        out.copy_from(&self.interaction);
    }
    fn component_names(&self) -> &'static [&'static str] {
        &SIGNATURE_COMPONENT_NAMES[..self.dim().min(SIGNATURE_COMPONENT_NAMES.len())]
    }
    fn component_name(&self, i: usize) -> ComponentName {
        match i {
            0 => ComponentName::word("a0"),
            i if i % 2 == 1 => ComponentName::indexed("a", i.div_ceil(2)),
            i => ComponentName::indexed("b", i / 2),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{Lcg, check_interaction, random_pose_facing};
    use core::f64::consts::PI;
    use nalgebra::Point3;

    /// A random star-shaped polygon about its centre, on `Z = 0`.
    fn star(rng: &mut Lcg) -> PlanarPolygon {
        let n = 5 + (rng.next_u64() % 8) as usize;
        let r = rng.range(0.08, 0.15);
        let v = (0..n)
            .map(|k| {
                let th = 2.0 * PI * (k as f64 + rng.range(0.0, 0.5)) / n as f64;
                let rad = r * rng.range(0.7, 1.0);
                Point3::new(rad * th.cos(), rad * th.sin(), 0.0)
            })
            .collect();
        PlanarPolygon::new(v).expect("valid")
    }

    #[test]
    fn interaction_matches_numerical_derivative_at_100_configurations() {
        let mut rng = Lcg::new(501);
        let (mut done, mut worst) = (0, 0.0f64);
        while done < 100 {
            let poly = star(&mut rng);
            let c_m_o = random_pose_facing(&mut rng, 0.5, 1.5);
            let build = |m: &Pose| PolarSignatureFeature::from_polygon(m, &poly, 4, 48);
            match build(&c_m_o) {
                Ok(f) if f.vertex_margin() > 1e-3 => {}
                _ => continue,
            }
            let check = check_interaction(&c_m_o, build).expect("defined around the pose");
            assert!(check.agrees(1e-6), "config {done}: {check}");
            worst = worst.max(check.max_scaled_error());
            done += 1;
        }
        println!("polar signature: worst scaled error {worst:.2e}");
    }

    /// A regular 2M-gon centred at the principal point, parallel to the
    /// image: `ρ(θ)` has the symmetry of order 2M, so only `a_0` and the
    /// harmonics multiple of 2M survive; `a_0` lies between the apothem
    /// and the circumradius. Under a rotation about the optical axis the
    /// coefficients of a disc-like shape are unchanged, and a pure `v_z`
    /// scales them all alike (`L` rows proportional to the values).
    #[test]
    fn regular_polygon_values_and_depth_motion() {
        let m = 8;
        let r = 0.1;
        let v = (0..m).map(|k| {
            let th = 2.0 * PI * (k as f64 + 0.5) / m as f64;
            Point3::new(r * th.cos(), r * th.sin(), 0.0)
        });
        let poly = PlanarPolygon::new(v.collect()).expect("valid");
        let z = 1.0;
        let c_m_o = Pose::from_translation_tu_deg([0.0, 0.0, z], [0.0; 3]);
        let f = PolarSignatureFeature::from_polygon(&c_m_o, &poly, 3, 64).expect("defined");
        let mut s = vec![0.0; f.dim()];
        f.value(&mut s);
        let (apothem, circum) = (r * (PI / m as f64).cos() / z, r / z);
        assert!(s[0] > apothem && s[0] < circum, "{s:?}");
        for x in &s[1..] {
            assert!(x.abs() < 1e-12, "{s:?}");
        }
        // ρ scales as 1/Z: L_vz = a_0 / Z for a plane parallel to the image.
        let l = f.interaction_matrix();
        assert!((l[(0, 2)] - s[0] / z).abs() < 1e-12, "{l}");
        assert_eq!(f.component_name(3).to_string(), "a2");
        assert_eq!(f.component_name(4).to_string(), "b2");
        assert_eq!(f.component_names(), &["a0", "a1", "b1", "a2", "b2", "a3", "b3"]);
    }

    /// A contour on a plane parallel to the image moves as a whole under
    /// `v_x`, `v_y` (every point by `−v/Z`), so its signature about the
    /// centre of gravity does not change: those two columns of `L` vanish,
    /// and the feature needs the centre of gravity beside it for a full
    /// task (the built-in scenario `polar-signature` pairs it with
    /// `(x_n, y_n)`).
    #[test]
    fn a_fronto_parallel_contour_does_not_see_vx_vy() {
        let mut rng = Lcg::new(77);
        for _ in 0..20 {
            let poly = star(&mut rng);
            let t = [rng.range(-0.1, 0.1), rng.range(-0.1, 0.1), rng.range(0.5, 1.5)];
            let c_m_o = Pose::from_translation_tu_deg(t, [0.0, 0.0, rng.range(-90.0, 90.0)]);
            let Ok(f) = PolarSignatureFeature::from_polygon(&c_m_o, &poly, 4, 48) else { continue };
            let l = f.interaction_matrix();
            let scale = l.amax();
            for r in 0..l.nrows() {
                assert!(l[(r, 0)].abs() < 1e-12 * scale && l[(r, 1)].abs() < 1e-12 * scale, "{l}");
            }
            // ... while v_z, ω_x, ω_y, ω_z are seen.
            assert!(l.column(2).amax() > 0.1 * scale && l.column(3).amax() > 1e-3 * scale, "{l}");
        }
    }

    #[test]
    fn bad_input_is_typed() {
        assert!(PolarSignatureFeature::new(0, 10).is_err());
        assert!(PolarSignatureFeature::new(4, 8).is_err());
        // A C-shaped contour: rays from its centre meet it three times.
        let c = [(0.0, 0.0), (0.3, 0.0), (0.3, 0.05), (0.05, 0.05), (0.05, 0.25), (0.3, 0.25), (0.3, 0.3), (0.0, 0.3)]
            .map(|(x, y)| Point2::new(x - 0.1, y - 0.15));
        let mut f = PolarSignatureFeature::new(2, 32).expect("valid");
        let plane = InverseDepthPlane::fronto_parallel(1.0).expect("valid");
        assert!(matches!(f.fill(&c, &plane), Err(Error::Degenerate(_))));
        let behind = InverseDepthPlane { a: 0.0, b: 0.0, c: -1.0 };
        let sq = [(0.1, 0.1), (-0.1, 0.1), (-0.1, -0.1), (0.1, -0.1)].map(|(x, y)| Point2::new(x, y));
        assert!(matches!(f.fill(&sq, &behind), Err(Error::BehindCamera { .. })));
    }
}
