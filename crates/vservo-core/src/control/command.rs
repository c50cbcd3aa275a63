//! The end shared by the control laws of [`Servo`](super::Servo) and
//! [`PriorityStack`](super::PriorityStack): continuity term, camera screw,
//! saturation and the NaN guard; and the null-space projection of a
//! secondary task.

use super::{Mounting, Saturation, SecondaryTask, continuity::Transition, mounting::ControlMap};
use crate::{Error, Result, Screw};
use nalgebra::DMatrix;

/// The common end of every control law: the continuity term, the map to the
/// camera screw, the saturation (one factor for the whole command) and the
/// guard that keeps NaN out of a command. `u` may hold extra control
/// variables past the map's `n` (see [`Task::set_extra_columns`](super::Task::set_extra_columns)):
/// the continuity term and the saturation factor act on all of `u`, the
/// joint bound only on the first `n` entries. Returns the camera screw, the
/// saturation factor and the continuity weight.
pub(crate) fn finish_command(
    transition: &mut Transition,
    map: &ControlMap,
    saturation: Option<&Saturation>,
    u: &mut [f64],
) -> Result<(Screw, f64, f64)> {
    let transition_weight = transition.apply(u);
    let mut velocity = map.screw(u);
    let mut scale = 1.0;
    if let Some(sat) = saturation {
        let joints: &[f64] = if map.mounting == Mounting::FreeCamera { &[] } else { &u[..map.dim()?.min(u.len())] };
        scale = sat.scale(&velocity, joints);
        if scale < 1.0 {
            u.iter_mut().for_each(|x| *x *= scale);
            velocity *= scale;
        }
    }
    if u.iter().any(|x| !x.is_finite()) {
        return Err(Error::NonFinite { what: "control output" });
    }
    transition.record(u);
    Ok((velocity, scale, transition_weight))
}

/// Adds a secondary task in the null space of the primary ones:
/// `u ← u − P (λ g_s + ∂g_s/∂t)`, with `P` the projector onto that null
/// space (`n x n`) and `g`, `dg` buffers of `n` values. Returns the task's
/// cost `h_s`. Seed 000, "Global task function" and "Control law".
pub(crate) fn apply_secondary(
    sec: &dyn SecondaryTask,
    lambda: f64,
    proj: &DMatrix<f64>,
    g: &mut [f64],
    dg: &mut [f64],
    u: &mut [f64],
) -> Result<f64> {
    let n = u.len();
    if sec.dim() != n {
        return Err(Error::DimensionMismatch {
            what: "secondary task dimension (control variables)",
            expected: n,
            got: sec.dim(),
        });
    }
    sec.terms(g, dg);
    crate::error::ensure_finite("secondary task gradient", g)?;
    crate::error::ensure_finite("secondary task gradient rate", dg)?;
    for (r, ur) in u.iter_mut().enumerate() {
        let mut acc = 0.0;
        for c in 0..n {
            acc += proj[(r, c)] * (lambda * g[c] + dg[c]);
        }
        *ur -= acc;
    }
    Ok(sec.cost())
}
