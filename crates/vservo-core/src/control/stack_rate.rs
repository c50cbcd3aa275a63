//! The per-level state of a [`PriorityStack`](super::PriorityStack) and
//! each level's `∂ê_i/∂t`: known target motion, integral (PI) term and
//! Kalman estimate (seed 000, "Target tracking", "PI controller", "Target
//! tracking by estimating the target velocity").

use super::{Level, TargetMotion, TargetMotionFilter, integral::IntegralTerm};
use crate::{Error, Result};

/// What a [`PriorityStack`] keeps of one level from one iteration to the
/// next: its integral, its known target motion, its filter and its last
/// error (buffers grown once, no allocation afterwards).
#[derive(Debug, Clone, Default)]
pub(super) struct LevelState {
    pub(super) integral: IntegralTerm,
    pub(super) known: Vec<f64>,
    pub(super) known_dim: Option<usize>,
    pub(super) filter: Option<(super::KalmanConfig, TargetMotionFilter)>,
    pub(super) prev_e: Vec<f64>,
    pub(super) prev_dim: Option<usize>,
    pub(super) rate: Vec<f64>,
    pub(super) meas: Vec<f64>,
}

impl LevelState {
    /// Clears the integral, the filter and the last error.
    pub(super) fn reset(&mut self) {
        self.integral.reset();
        self.prev_dim = None;
        if let Some((_, f)) = &mut self.filter {
            f.reset();
        }
    }
}

/// Fills `state.rate[..k]` with level `level`'s `∂ê_i/∂t` (the sum of the
/// known motion, the integral and the Kalman estimate, whichever it has)
/// and returns whether it has any.
/// The estimate is updated first with the measurement
/// `(e_k − e_{k−1})/Δt − Ĵ_i u_{k−1}` (`j` = `Ĵ_i`, `k x n`; `prev_u` the
/// command executed during the last period).
pub(super) fn level_rate(
    state: &mut LevelState,
    level: &Level<'_>,
    j: nalgebra::DMatrixView<'_, f64>,
    prev_u: Option<&[f64]>,
    period: Option<f64>,
) -> Result<bool> {
    let task = level.task;
    let e = task.error();
    let k = e.len();
    for b in [&mut state.rate, &mut state.meas] {
        if b.len() < k {
            b.resize(k, 0.0);
        }
    }
    // The filter follows the level's configuration.
    match level.target_motion {
        TargetMotion::Estimated(config) => {
            if state.filter.as_ref().is_none_or(|(c, _)| *c != config) {
                state.filter = Some((config, TargetMotionFilter::new(config)?));
            }
        }
        _ => state.filter = None,
    }
    if let (Some((_, filter)), Some(dt)) = (&mut state.filter, period) {
        match (state.prev_dim, prev_u) {
            (Some(pk), Some(pu)) if pk == k => {
                for (i, m) in state.meas[..k].iter_mut().enumerate() {
                    let jv: f64 = (0..pu.len()).map(|c| j[(i, c)] * pu[c]).sum();
                    *m = task.wrapped_difference(i, e[i], state.prev_e[i]) / dt - jv;
                }
                filter.update(&state.meas[..k]);
            }
            (Some(pk), _) if pk != k => filter.reset(),
            _ => {}
        }
    }
    let rate = &mut state.rate[..k];
    rate.fill(0.0);
    let mut has_rate = false;
    if level.target_motion == TargetMotion::Known {
        match state.known_dim {
            Some(d) if d == k => {
                rate.iter_mut().zip(&state.known).for_each(|(r, x)| *r += x);
                has_rate = true;
            }
            _ => {
                return Err(Error::DimensionMismatch {
                    what: "known target motion of the level (set_target_motion)",
                    expected: k,
                    got: state.known_dim.unwrap_or(0),
                });
            }
        }
    }
    if level.integral.is_some() {
        rate.iter_mut().zip(state.integral.current(k)).for_each(|(r, x)| *r += x);
        has_rate = true;
    }
    if let Some((_, f)) = &state.filter {
        let est = f.estimate();
        if est.len() == k {
            rate.iter_mut().zip(est).for_each(|(r, x)| *r += x);
            has_rate = true;
        }
    }
    Ok(has_rate)
}
