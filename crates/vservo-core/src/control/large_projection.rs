//! A secondary task given as a desired motion, and the large projection
//! operator of M. Marey and F. Chaumette, "A new large projection operator
//! for the redundancy framework", ICRA 2010.
//!
//! **Constant desired motion.** [`ConstantMotion`] is the secondary task
//! whose desired motion `u₂ = de₂/dt` is constant: in the global task
//! function of seed 000 ("Global task function") it contributes
//! `(I − W⁺W) u₂` to the command, so it moves the camera only in `Ker L̂`
//! and leaves `ė₁ = −λ e₁` unchanged.
//!
//! **Large projector.** When the primary task has full rank `n` (four image
//! points and a free camera: `L` is `8 x 6` of rank 6), `I − L⁺L = 0` and
//! no secondary task is possible. Marey & Chaumette regulate the *norm*
//! `‖e‖` instead: its Jacobian `J_‖e‖ = eᵀ J / ‖e‖` (`1 x n`) has rank 1,
//! so its projector
//!
//! ```text
//! P_‖e‖ = I_n − J_‖e‖⁺ J_‖e‖ = I_n − Jᵀ e eᵀ J / ‖Jᵀ e‖²
//! ```
//!
//! has rank `n − 1`. `J_‖e‖` is ill-conditioned near convergence (`e → 0`,
//! the direction `eᵀJ/‖e‖` becomes undefined), so the law switches to the
//! classical one as `‖e‖` decreases:
//!
//! ```text
//! u = −λ (σ J_‖e‖⁺ ‖e‖ + (1 − σ) J⁺ e) + P_σ u₂,   P_σ = σ P_‖e‖ + (1 − σ) P_e,
//! J_‖e‖⁺ ‖e‖ = ‖e‖² Jᵀe / ‖Jᵀe‖²,   P_e = I_n − J⁺J,
//! ```
//!
//! with `σ(‖e‖)` = 1 for `‖e‖ ≥ e₁`, 0 for `‖e‖ ≤ e₀`, and the logistic
//! `1 / (1 + exp(−12 (‖e‖ − e₀)/(e₁ − e₀) + 6))` in between
//! ([`large_projection_switch`]). Since `J_‖e‖ P_‖e‖ = 0` and
//! `J_‖e‖ P_e = eᵀ J P_e / ‖e‖ = 0`, the secondary motion never changes
//! `d‖e‖/dt`; with `σ = 1`, `d‖e‖/dt = −λ ‖e‖` exactly (an exponential
//! decrease of the norm, the individual components being free), which is
//! what the paper shows: far from convergence the secondary task gets
//! `n − 1` degrees of freedom instead of `n − rank J` (none for a rank-6
//! task), and near convergence the classical behaviour is recovered.

use super::InverseMethod;
use super::JacobiSvd;
use super::SecondaryTask;
use crate::{Error, Result};
use nalgebra::{DMatrix, Dim, Matrix, RawStorage};

/// A secondary task with a constant desired motion `u₂ = de₂/dt` of the
/// control variables (a camera screw `(v, ω)` in the camera frame, m/s and
/// rad/s, for a free camera; joint velocities for a robot mounting). Its
/// terms are `g_s = 0`, `∂g_s/∂t = −u₂`, so the control laws' secondary
/// part `−P(λ g_s + ∂g_s/∂t)` is `P u₂` with `P = I − W⁺W` (seed 000,
/// "Global task function"). Cost: 0 (nothing is minimised; a motion is
/// asked for).
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantMotion {
    motion: Vec<f64>,
}

impl ConstantMotion {
    /// From the desired motion `u₂` (its length is the number of control
    /// variables). Allocates once.
    ///
    /// Errors: [`Error::NonFinite`], [`Error::InvalidParameter`] when empty.
    pub fn new(motion: &[f64]) -> Result<Self> {
        if motion.is_empty() {
            return Err(Error::InvalidParameter { what: "constant motion", reason: "no component".into() });
        }
        crate::error::ensure_finite("constant secondary motion", motion)?;
        Ok(Self { motion: motion.to_vec() })
    }

    /// The desired motion `u₂`.
    pub fn motion(&self) -> &[f64] {
        &self.motion
    }
}

impl SecondaryTask for ConstantMotion {
    fn dim(&self) -> usize {
        self.motion.len()
    }
    fn terms(&self, g: &mut [f64], dg_dt: &mut [f64]) {
        g.fill(0.0);
        for (d, m) in dg_dt.iter_mut().zip(&self.motion) {
            *d = -m;
        }
    }
    fn cost(&self) -> f64 {
        0.0
    }
}

/// The switching function `σ(‖e‖)` of Marey & Chaumette 2010: 1 for
/// `‖e‖ ≥ e₁` (large projector), 0 for `‖e‖ ≤ e₀` (classical projector),
/// `1 / (1 + exp(−12 (‖e‖ − e₀)/(e₁ − e₀) + 6))` in between (a logistic
/// centred at `(e₀ + e₁)/2`, within `2.5e-3` of 0 and 1 at the ends).
pub fn large_projection_switch(e_norm: f64, e0: f64, e1: f64) -> f64 {
    if e_norm >= e1 {
        1.0
    } else if e_norm <= e0 {
        0.0
    } else {
        1.0 / (1.0 + (-12.0 * (e_norm - e0) / (e1 - e0) + 6.0).exp())
    }
}

/// Which projector [`ProjectedMotionLaw`] uses for the secondary motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projector {
    /// `u = −λ J⁺e + (I − J⁺J) u₂` (seed 000, "Global task function").
    Classical,
    /// The switched large projector of Marey & Chaumette 2010 with the
    /// thresholds `0 ≤ e₀ < e₁` on `‖e‖`.
    Large {
        /// Below it: the classical law.
        e0: f64,
        /// Above it: the norm-based law with `P_‖e‖`.
        e1: f64,
    },
}

/// What one [`ProjectedMotionLaw::compute`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProjectedMotion {
    /// `‖e‖`.
    pub error_norm: f64,
    /// `σ(‖e‖)` (0 for the classical projector).
    pub switch: f64,
    /// `‖P_σ u₂‖ / ‖u₂‖ ∈ [0, 1]`: the fraction of the desired secondary
    /// motion that the projector lets through (1 for `u₂ = 0`).
    pub secondary_fraction: f64,
}

/// The control law `u = −λ (σ J_‖e‖⁺‖e‖ + (1 − σ) J⁺ e) + P_σ u₂` of the
/// module documentation, for a task Jacobian `J` (`m x n`, for instance
/// `L̂` for a free camera) and error `e`, with a constant desired
/// secondary motion `u₂`. Buffers are sized at the first call (or by
/// [`with_capacity`](Self::with_capacity)); later calls of the same size
/// do not allocate (counting-allocator test in `tests/control_alloc.rs`).
#[derive(Debug, Clone)]
pub struct ProjectedMotionLaw {
    /// The gain `λ` (1/s).
    pub lambda: f64,
    /// The projector.
    pub projector: Projector,
    svd: JacobiSvd,
    proj: DMatrix<f64>,
    u1: Vec<f64>,
    jte: Vec<f64>,
    pu2: Vec<f64>,
}

impl ProjectedMotionLaw {
    /// From `λ > 0` and the projector (`0 ≤ e₀ < e₁` for the large one).
    ///
    /// Errors: [`Error::InvalidParameter`].
    pub fn new(lambda: f64, projector: Projector) -> Result<Self> {
        if !(lambda.is_finite() && lambda > 0.0) {
            return Err(Error::InvalidParameter { what: "gain", reason: format!("must be > 0, got {lambda}") });
        }
        if let Projector::Large { e0, e1 } = projector
            && !(e0.is_finite() && e1.is_finite() && e0 >= 0.0 && e1 > e0)
        {
            return Err(Error::InvalidParameter {
                what: "large projector thresholds",
                reason: format!("need 0 ≤ e0 < e1, got e0 = {e0}, e1 = {e1}"),
            });
        }
        Ok(Self {
            lambda,
            projector,
            svd: JacobiSvd::new(),
            proj: DMatrix::zeros(0, 0),
            u1: Vec::new(),
            jte: Vec::new(),
            pu2: Vec::new(),
        })
    }

    /// As [`new`](Self::new), with buffers for `m x n` Jacobians.
    pub fn with_capacity(lambda: f64, projector: Projector, m: usize, n: usize) -> Result<Self> {
        let mut s = Self::new(lambda, projector)?;
        s.svd = JacobiSvd::with_capacity(m, n);
        s.proj = DMatrix::zeros(n, n);
        s.u1 = vec![0.0; n];
        s.jte = vec![0.0; n];
        s.pu2 = vec![0.0; n];
        Ok(s)
    }

    /// The SVD of the last Jacobian `J` [`compute`](Self::compute) was
    /// given (its rank and condition number, for reports).
    pub fn svd(&self) -> &JacobiSvd {
        &self.svd
    }

    /// Writes the command `u` (`n` values) for the Jacobian `j` (`m x n`),
    /// the error `e` (`m`) and the desired secondary motion `u2` (`n`).
    ///
    /// Errors: [`Error::DimensionMismatch`], [`Error::NonFinite`] (inputs
    /// or the decomposition).
    pub fn compute<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
        &mut self,
        j: &Matrix<f64, R, C, S>,
        e: &[f64],
        u2: &[f64],
        out: &mut [f64],
    ) -> Result<ProjectedMotion> {
        let (m, n) = j.shape();
        for (what, expected, got) in
            [("task error", m, e.len()), ("secondary motion", n, u2.len()), ("command", n, out.len())]
        {
            if expected != got {
                return Err(Error::DimensionMismatch { what, expected, got });
            }
        }
        crate::error::ensure_finite("task error", e)?;
        crate::error::ensure_finite("secondary motion", u2)?;
        self.svd.compute(j)?;
        if self.proj.shape() != (n, n) {
            self.proj = DMatrix::zeros(n, n);
        }
        for b in [&mut self.u1, &mut self.jte, &mut self.pu2] {
            b.resize(n, 0.0);
        }
        let method = InverseMethod::default();
        let e_norm = e.iter().map(|x| x * x).sum::<f64>().sqrt();
        // Jᵀe.
        for c in 0..n {
            self.jte[c] = (0..m).map(|r| j[(r, c)] * e[r]).sum();
        }
        let jte2: f64 = self.jte.iter().map(|x| x * x).sum();
        let sigma = match self.projector {
            Projector::Classical => 0.0,
            // Jᵀe = 0 (a local minimum, or e = 0): ‖e‖ has no usable
            // Jacobian; fall back on the classical law.
            Projector::Large { e0, e1 } if jte2 > 0.0 => large_projection_switch(e_norm, e0, e1),
            Projector::Large { .. } => 0.0,
        };
        // Classical part: J⁺e and P_e = I − J⁺J.
        self.svd.solve(method, e, &mut self.u1);
        self.proj.fill_with_identity();
        self.svd.subtract_range_projector(method.rank_threshold(), &mut self.proj);
        if sigma > 0.0 {
            // P_σ = σ P_‖e‖ + (1 − σ) P_e, P_‖e‖ = I − Jᵀe eᵀJ / ‖Jᵀe‖².
            for c in 0..n {
                for r in 0..n {
                    let id = if r == c { 1.0 } else { 0.0 };
                    let large = id - self.jte[r] * self.jte[c] / jte2;
                    self.proj[(r, c)] = sigma * large + (1.0 - sigma) * self.proj[(r, c)];
                }
            }
        }
        let k = e_norm * e_norm / if jte2 > 0.0 { jte2 } else { 1.0 };
        for (r, o) in out.iter_mut().enumerate() {
            self.pu2[r] = (0..n).map(|c| self.proj[(r, c)] * u2[c]).sum();
            let primary = sigma * k * self.jte[r] + (1.0 - sigma) * self.u1[r];
            *o = -self.lambda * primary + self.pu2[r];
        }
        if out.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite { what: "projected-motion command" });
        }
        let n2: f64 = u2.iter().map(|x| x * x).sum::<f64>().sqrt();
        let p2: f64 = self.pu2.iter().map(|x| x * x).sum::<f64>().sqrt();
        let secondary_fraction = if n2 > 0.0 { (p2 / n2).min(1.0) } else { 1.0 };
        Ok(ProjectedMotion { error_norm: e_norm, switch: sigma, secondary_fraction })
    }
}

#[cfg(test)]
#[path = "large_projection_tests.rs"]
mod tests;
