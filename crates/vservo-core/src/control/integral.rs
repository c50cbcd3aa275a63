//! The integral (PI) term `I_{k+1} = I_k + μ e_k` of a servo or of one
//! level of a priority stack, used as an estimate of `∂e/∂t` (seed 000,
//! "PI controller"), and its anti-windup: conditional integration, the
//! term held while the command is saturated (Åström & Hägglund, *PID
//! Controllers: Theory, Design and Tuning*, 1995, "Integrator windup").

/// One integral term: `k` values (the task's rows), zeroed whenever `k`
/// changes or on reset. Buffers grow once; no allocation afterwards.
#[derive(Debug, Clone, Default)]
pub(super) struct IntegralTerm {
    value: Vec<f64>,
    /// Rows of `value` in use; 0 after a reset.
    dim: usize,
    /// `value` before the last update, restored by [`Self::undo`].
    before: Vec<f64>,
    /// Whether the last update can still be undone.
    undoable: bool,
}

impl IntegralTerm {
    /// `I_k` for a task of `k` rows (zeros after a reset or a change of
    /// `k`).
    pub(super) fn current(&mut self, k: usize) -> &[f64] {
        if self.dim != k {
            if self.value.len() < k {
                self.value.resize(k, 0.0);
            }
            self.value[..k].fill(0.0);
            self.dim = k;
            self.undoable = false;
        }
        &self.value[..k]
    }

    /// `I_{k+1} = I_k + μ e_k`, or `I_{k+1} = I_k` when `hold` (the
    /// command of this iteration was saturated). `e` has the `k` rows of
    /// the last [`Self::current`].
    pub(super) fn update(&mut self, mu: f64, e: &[f64], hold: bool) {
        let k = self.dim.min(e.len());
        if hold {
            self.undoable = false;
            return;
        }
        if self.before.len() < k {
            self.before.resize(k, 0.0);
        }
        self.before[..k].copy_from_slice(&self.value[..k]);
        for (x, v) in self.value[..k].iter_mut().zip(e) {
            *x += mu * v;
        }
        self.undoable = true;
    }

    /// Takes back the last update (the command turned out saturated by
    /// the actuator): `I_{k+1} = I_k`, bit for bit. Once per update.
    pub(super) fn undo(&mut self) {
        if self.undoable {
            let k = self.dim;
            self.value[..k].copy_from_slice(&self.before[..k]);
            self.undoable = false;
        }
    }

    /// Forgets the term: the next [`Self::current`] is zeros.
    pub(super) fn reset(&mut self) {
        self.dim = 0;
        self.undoable = false;
    }
}

/// Checks the scale an actuator applied to the last command (in `[0, 1]`,
/// 1 when not saturated) and tells whether it saturated.
pub(super) fn saturated(scale: f64) -> crate::Result<bool> {
    if (0.0..=1.0).contains(&scale) {
        Ok(scale < 1.0)
    } else {
        Err(crate::Error::InvalidParameter {
            what: "applied command scale",
            reason: format!("must be in [0, 1], got {scale}"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_holds_and_undoes_bit_for_bit() {
        let mut i = IntegralTerm::default();
        assert_eq!(i.current(2), &[0.0, 0.0]);
        i.update(0.1, &[1.0, -2.0], false);
        assert_eq!(i.current(2), &[0.1, -0.2]);
        let before = i.current(2).to_vec();
        i.update(0.1, &[0.3, 0.7], false);
        i.undo();
        assert_eq!(i.current(2), &before[..], "undo restores the previous bits");
        i.undo();
        assert_eq!(i.current(2), &before[..], "a second undo changes nothing");
        i.update(0.1, &[5.0, 5.0], true);
        assert_eq!(i.current(2), &before[..], "held while saturated");
        i.undo();
        assert_eq!(i.current(2), &before[..], "nothing to undo after a hold");
        assert_eq!(i.current(3), &[0.0, 0.0, 0.0], "a new task size restarts from zero");
        i.update(1.0, &[1.0, 1.0, 1.0], false);
        i.reset();
        assert_eq!(i.current(3), &[0.0, 0.0, 0.0]);
    }

    #[test]
    fn an_applied_scale_outside_0_1_is_refused() {
        assert!(!saturated(1.0).expect("valid"));
        assert!(saturated(0.25).expect("valid"));
        assert!(saturated(0.0).expect("valid"));
        for bad in [1.5, -0.1, f64::NAN, f64::INFINITY] {
            assert!(saturated(bad).is_err(), "{bad}");
        }
    }
}
