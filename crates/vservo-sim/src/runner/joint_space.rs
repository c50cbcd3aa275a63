//! Configuration coordinates `q` of the robots for joint-limit avoidance,
//! and the map `G` with `q̇ = G(q) u` from the control variables `u` to
//! them, so that the gradient of a cost `h(q)` in the control variables is
//! `∂h/∂u = Gᵀ ∂h/∂q` (Marchand, Chaumette & Rizzo 1996, in the
//! variables the law commands).
//!
//! * arms and pan-tilt heads: `q` the joints, `G = I`;
//! * unicycle `[x, y, θ, pan]` commanded by `(v, ω, ṗ)`:
//!   `ẋ = v cos θ`, `ẏ = v sin θ`, `θ̇ = ω`, `pan' = ṗ`;
//! * free camera: `q = (x, y, z, a, b, c)`, the camera position in the
//!   world `f_t_c` (m) and the Rxyz angles of `f_R_c = Rx(a) Ry(b) Rz(c)`
//!   (rad), commanded by the camera screw `(v, ω)` (camera frame):
//!   `ḟ_t_c = f_R_c v` and, from `f_R_cᵀ ḟ_R_c = [ω]×`,
//!   `ω = ȧ Rz(c)ᵀRy(b)ᵀ e_x + ḃ Rz(c)ᵀ e_y + ċ e_z = M(b, c) (ȧ, ḃ, ċ)`,
//!
//!   ```text
//!   M = [ cb·cc  sc  0 ]        ȧ = (cc ω_x − sc ω_y) / cb
//!       [−cb·sc  cc  0 ]   ⇒    ḃ = sc ω_x + cc ω_y
//!       [ sb     0   1 ]        ċ = ω_z − sb ȧ
//!   ```
//!
//!   (`det M = cos b`: the angles are singular at `b = ±90°`), so
//!   `E(q) = diag(f_R_c, M⁻¹)`. Test `rxyz_rate_matrix_matches_finite_differences`.

use vservo_core::Pose;

/// Below this `|cos b|` the Rxyz rates of `a` and `c` are undefined: the
/// free camera's avoidance of `a` and `c` contributes no gradient there.
pub(crate) const RXYZ_SINGULAR_COS: f64 = 1e-3;

/// The Rxyz angles `(a, b, c)` (rad) of a rotation `R = Rx(a) Ry(b) Rz(c)`.
pub(crate) fn rxyz(p: &Pose) -> [f64; 3] {
    let r = p.rotation.matrix();
    let b = r[(0, 2)].clamp(-1.0, 1.0).asin();
    let a = (-r[(1, 2)]).atan2(r[(2, 2)]);
    let c = (-r[(0, 1)]).atan2(r[(0, 0)]);
    [a, b, c]
}

/// The free camera's `q = (f_t_c, a, b, c)` (m, rad).
pub(crate) fn camera_coordinates(f_m_c: &Pose) -> [f64; 6] {
    let [a, b, c] = rxyz(f_m_c);
    let t = f_m_c.translation;
    [t.x, t.y, t.z, a, b, c]
}

/// `q̇ = E(q) u` for the free camera (`u` the camera screw, camera frame),
/// `None` at the Rxyz singularity `|cos b| < RXYZ_SINGULAR_COS` for the
/// angle rates (the translation rates are then still written).
pub(crate) fn camera_rates(f_m_c: &Pose, u: &[f64; 6], q_dot: &mut [f64; 6]) -> bool {
    let v = nalgebra::Vector3::new(u[0], u[1], u[2]);
    let t = f_m_c.rotation * v;
    q_dot[..3].copy_from_slice(t.as_slice());
    let [_, b, c] = rxyz(f_m_c);
    let (sb, cb, sc, cc) = (b.sin(), b.cos(), c.sin(), c.cos());
    if cb.abs() < RXYZ_SINGULAR_COS {
        q_dot[3..].fill(0.0);
        return false;
    }
    let a_dot = (cc * u[3] - sc * u[4]) / cb;
    q_dot[3] = a_dot;
    q_dot[4] = sc * u[3] + cc * u[4];
    q_dot[5] = u[5] - sb * a_dot;
    true
}

/// `Eᵀ g` for the free camera: the gradient `g` (per coordinate of `q`)
/// mapped to the camera screw. At the Rxyz singularity the angle part is
/// dropped (see [`RXYZ_SINGULAR_COS`]).
pub(crate) fn camera_gradient(f_m_c: &Pose, g_q: &[f64; 6], g_u: &mut [f64]) {
    // Eᵀ g = Σ_i g_i (row i of E), each row being E's action transposed:
    // column j of Eᵀ is E applied to the unit screw e_j.
    let mut col = [0.0; 6];
    for (j, out) in g_u.iter_mut().enumerate().take(6) {
        let mut e = [0.0; 6];
        e[j] = 1.0;
        camera_rates(f_m_c, &e, &mut col);
        *out = col.iter().zip(g_q).map(|(a, b)| a * b).sum();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vservo_core::{Screw, geometry::exp_map, testing::Lcg};

    fn random_pose(rng: &mut Lcg) -> Pose {
        let t = [rng.normal(), rng.normal(), rng.normal()];
        // Rxyz angles away from the singularity (|b| ≤ 80°).
        let a = std::f64::consts::PI * (2.0 * rng.uniform() - 1.0);
        let b = 80f64.to_radians() * (2.0 * rng.uniform() - 1.0);
        let c = std::f64::consts::PI * (2.0 * rng.uniform() - 1.0);
        let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), a)
            * nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::y_axis(), b)
            * nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), c);
        let p = Pose::from_parts(nalgebra::Vector3::from(t), r);
        let q = camera_coordinates(&p);
        assert!((q[3] - a).abs() < 1e-9 && (q[4] - b).abs() < 1e-9 && (q[5] - c).abs() < 1e-9, "{q:?}");
        p
    }

    fn angle_diff(x: f64, y: f64) -> f64 {
        vservo_core::feature::wrap_angle(x - y)
    }

    /// `E(q) u` against the central difference of `q(f_m_c · exp(±u h))`
    /// (`h = 1e-6`) at 200 random poses and screws: worst error below 1e-7
    /// (the angles are recovered exactly by `rxyz` first). Measured: 2.5e-10.
    #[test]
    fn rxyz_rate_matrix_matches_finite_differences() {
        let mut rng = Lcg::new(77);
        let h = 1e-6;
        let mut worst = 0.0f64;
        for _ in 0..200 {
            let f_m_c = random_pose(&mut rng);
            let u: [f64; 6] = std::array::from_fn(|_| rng.normal());
            let s = Screw::from_column_slice(&u);
            let qp = camera_coordinates(&(f_m_c * exp_map(&s, h)));
            let qm = camera_coordinates(&(f_m_c * exp_map(&s, -h)));
            let mut q_dot = [0.0; 6];
            assert!(camera_rates(&f_m_c, &u, &mut q_dot));
            for i in 0..6 {
                let d = if i < 3 { qp[i] - qm[i] } else { angle_diff(qp[i], qm[i]) };
                let num = d / (2.0 * h);
                worst = worst.max((num - q_dot[i]).abs() / (1.0 + q_dot[i].abs()));
            }
        }
        eprintln!("Rxyz rates: worst relative error {worst:.2e} over 200 configurations");
        assert!(worst < 1e-7, "{worst:e}");
    }

    /// `Eᵀ g` is the adjoint of `E`: `gᵀ (E u) = (Eᵀ g)ᵀ u` at 100 poses.
    #[test]
    fn camera_gradient_is_the_transpose() {
        let mut rng = Lcg::new(78);
        for _ in 0..100 {
            let f_m_c = random_pose(&mut rng);
            let u: [f64; 6] = std::array::from_fn(|_| rng.normal());
            let g: [f64; 6] = std::array::from_fn(|_| rng.normal());
            let mut q_dot = [0.0; 6];
            camera_rates(&f_m_c, &u, &mut q_dot);
            let mut gu = [0.0; 6];
            camera_gradient(&f_m_c, &g, &mut gu);
            let lhs: f64 = g.iter().zip(&q_dot).map(|(a, b)| a * b).sum();
            let rhs: f64 = gu.iter().zip(&u).map(|(a, b)| a * b).sum();
            assert!((lhs - rhs).abs() < 1e-9 * (1.0 + lhs.abs()), "{lhs} vs {rhs}");
        }
    }

    /// At `b = 90°` the angle rates are refused and their gradient dropped.
    #[test]
    fn rxyz_singularity_is_safe() {
        let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::y_axis(), std::f64::consts::FRAC_PI_2);
        let p = Pose::from_parts(nalgebra::Vector3::zeros(), r);
        let mut q_dot = [0.0; 6];
        assert!(!camera_rates(&p, &[1.0; 6], &mut q_dot));
        assert!(q_dot.iter().all(|x| x.is_finite()) && q_dot[3..].iter().all(|x| *x == 0.0));
        let mut gu = [0.0; 6];
        camera_gradient(&p, &[0.0, 0.0, 0.0, 1.0, 1.0, 1.0], &mut gu);
        assert!(gu.iter().all(|x| *x == 0.0), "{gu:?}");
    }
}
