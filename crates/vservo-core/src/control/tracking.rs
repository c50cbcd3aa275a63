//! Target tracking: the feed-forward term for a moving target, the integral
//! (PI) term and the Kalman estimate of the target motion (seed 000,
//! "Target tracking", "PI controller", "Target tracking by estimating the
//! target velocity").

use crate::{Error, Result};

/// Noises of the Kalman filter that smooths the measured target motion
/// `∂ê/∂t` (see [`TargetMotionFilter`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalmanConfig {
    /// Variance added to each component's state per iteration (its
    /// random-walk step, (units of e / s)²): small for a target whose
    /// velocity is nearly constant, larger to follow accelerations.
    pub process_variance: f64,
    /// Variance of one measurement of `∂e/∂t` ((units of e / s)²): the
    /// noise of `(e_k − e_{k−1})/Δt − L̂ v`.
    pub measurement_variance: f64,
}

impl Default for KalmanConfig {
    fn default() -> Self {
        Self { process_variance: 1e-6, measurement_variance: 1e-4 }
    }
}

impl KalmanConfig {
    /// Checks both variances are finite, the process one `≥ 0` and the
    /// measurement one `> 0`.
    pub fn validate(&self) -> Result<()> {
        if !(self.process_variance.is_finite() && self.process_variance >= 0.0) {
            return Err(Error::InvalidParameter {
                what: "Kalman process variance",
                reason: format!("must be finite and ≥ 0, got {}", self.process_variance),
            });
        }
        if !(self.measurement_variance.is_finite() && self.measurement_variance > 0.0) {
            return Err(Error::InvalidParameter {
                what: "Kalman measurement variance",
                reason: format!("must be finite and > 0, got {}", self.measurement_variance),
            });
        }
        Ok(())
    }
}

/// How a control law accounts for the motion of the target, the term
/// `−L̂⁺ ∂ê/∂t` of `v = −λ L̂⁺ e − L̂⁺ ∂ê/∂t` (seed 000, "Control law").
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum TargetMotion {
    /// A static target: `∂ê/∂t = 0`.
    #[default]
    Static,
    /// A known target motion: `∂ê/∂t` (`k` values) is given every
    /// iteration by `Servo::set_target_motion`.
    Known,
    /// Estimated from successive measurements, `∂ê/∂t = ė − L̂ v_c` with
    /// `ė ≈ (e_k − e_{k−1})/Δt` and `v_c` the velocity applied during the
    /// last period, filtered by a [`TargetMotionFilter`].
    Estimated(KalmanConfig),
}

/// A Kalman filter of the target motion `∂e/∂t` (`k` components) with a
/// constant-velocity model of the target: a target moving at constant
/// velocity produces a (locally) constant `∂e/∂t`, so each component
/// follows a random walk `x_{k+1} = x_k + w_k` (`Var w = q`) and is
/// measured as `z_k = x_k + n_k` (`Var n = r`). The components are
/// independent, so the filter is `k` scalar filters (no allocation after
/// the first call at a given `k`).
///
/// Seed 000, "Target tracking by estimating the target velocity": "A
/// Kalman filter may then be used" (Chaumette & Santos, "Tracking a moving
/// object by visual servoing", IFAC 1993).
#[derive(Debug, Clone)]
pub struct TargetMotionFilter {
    config: KalmanConfig,
    x: Vec<f64>,
    p: Vec<f64>,
    dim: usize,
    initialised: bool,
}

impl TargetMotionFilter {
    /// A filter with the given noises.
    pub fn new(config: KalmanConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self { config, x: Vec::new(), p: Vec::new(), dim: 0, initialised: false })
    }

    /// Forgets the state (next measurement initialises it).
    pub fn reset(&mut self) {
        self.initialised = false;
    }

    /// One predict/update step with the measurement `z` of `∂e/∂t`. A
    /// change of dimension resets the filter. Non-finite measurements are
    /// skipped (prediction only).
    pub fn update(&mut self, z: &[f64]) {
        let k = z.len();
        if k != self.dim || !self.initialised {
            if self.x.len() < k {
                self.x.resize(k, 0.0);
                self.p.resize(k, 0.0);
            }
            self.dim = k;
            if z.iter().all(|v| v.is_finite()) {
                self.x[..k].copy_from_slice(z);
                self.p[..k].fill(self.config.measurement_variance);
                self.initialised = true;
            }
            return;
        }
        let (q, r) = (self.config.process_variance, self.config.measurement_variance);
        for ((x, p), z) in self.x.iter_mut().zip(self.p.iter_mut()).zip(z) {
            *p += q;
            if z.is_finite() {
                let gain = *p / (*p + r);
                *x += gain * (z - *x);
                *p *= 1.0 - gain;
            }
        }
    }

    /// The current estimate of `∂e/∂t` (empty before the first
    /// measurement).
    pub fn estimate(&self) -> &[f64] {
        if self.initialised { &self.x[..self.dim] } else { &[] }
    }

    /// The variance of each component of the estimate.
    pub fn variance(&self) -> &[f64] {
        if self.initialised { &self.p[..self.dim] } else { &[] }
    }
}

/// Stores the finite values `src` in `dst` (exactly `src.len()` values; no
/// allocation once `dst` has the capacity): the known-motion and
/// measured-command setters of [`Servo`](super::Servo) and
/// [`PriorityStack`](super::PriorityStack).
///
/// Errors: [`Error::NonFinite`](crate::Error::NonFinite), `dst` unchanged.
pub(crate) fn store_finite(what: &'static str, src: &[f64], dst: &mut Vec<f64>) -> crate::Result<()> {
    crate::error::ensure_finite(what, src)?;
    dst.clear();
    dst.extend_from_slice(src);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_converges_to_a_constant_rate_through_noise() {
        let mut f = TargetMotionFilter::new(KalmanConfig { process_variance: 1e-8, measurement_variance: 1e-2 })
            .expect("valid");
        assert!(f.estimate().is_empty());
        let mut rng = crate::testing::Lcg::new(4);
        for _ in 0..2000 {
            let z = [0.3 + 0.1 * rng.normal(), -0.2 + 0.1 * rng.normal()];
            f.update(&z);
        }
        let x = f.estimate();
        assert!((x[0] - 0.3).abs() < 0.01 && (x[1] + 0.2).abs() < 0.01, "{x:?}");
        f.update(&[1.0]);
        assert_eq!(f.estimate(), &[1.0]);
        assert!(TargetMotionFilter::new(KalmanConfig { process_variance: -1.0, measurement_variance: 1.0 }).is_err());
    }
}
