//! Step 3 of an iteration, the control law: core's [`Servo`] (with the
//! `[[secondary]]` tasks through the classical projector `I − Ĵ⁺Ĵ`), or,
//! with `[control] projector = { large = [e0, e1] }`, core's
//! [`ProjectedMotionLaw`] (Marey & Chaumette 2010).
//!
//! With the large projector the secondary tasks' terms give the desired
//! motion `u₂ = −(λ g_s + ∂g_s/∂t)` (for a constant motion `u₂` itself),
//! and the law is `u = −λ (σ J_‖e‖⁺‖e‖ + (1 − σ) Ĵ⁺e) + P_σ u₂` with
//! `Ĵ = L̂` (free camera) or `L̂ c_J` (robots): the same `u` as the
//! classical law's secondary part `P u₂` where `σ = 0`. It has a constant
//! gain, the pseudo-inverse, no feed-forward, integral or continuity term,
//! and no local-minimum test (`vservo check` refuses those settings with
//! it).
//!

use super::Simulation;
use crate::scenario::{GainSpec, ProjectorSpec, Scenario};
use crate::{MAX_JOINTS, SimError};
use nalgebra::DMatrix;
use vservo_core::{
    Screw,
    control::{InverseMethod, ProjectedMotion, ProjectedMotionLaw, Projector, SecondaryTask, Servo},
};

/// What the loop reads of one iteration of the law.
#[derive(Debug, Clone, Copy)]
pub(super) struct LawOutput {
    /// `‖e‖` of the whole task (every level of a stack).
    pub e_norm: f64,
    /// The commanded camera screw.
    pub v: Screw,
    /// `L̂⁺e ≈ 0` with `e ≠ 0` (for a stack: of level 0; always false with
    /// the large projector).
    pub local_minimum: bool,
    /// Condition number of `Ĵ` (NaN when not asked for, and for a stack).
    pub condition: f64,
    /// Rank of `Ĵ` (for a stack: the sum of the ranks the levels got).
    pub rank: usize,
    /// Cost of the secondary tasks.
    pub secondary_cost: Option<f64>,
}

/// The large projection law and its buffers.
#[derive(Debug, Clone)]
pub(super) struct LargeProjection {
    law: ProjectedMotionLaw,
    l_hat: DMatrix<f64>,
    j: DMatrix<f64>,
    u2: Vec<f64>,
    dg: Vec<f64>,
    u: Vec<f64>,
    last: Option<ProjectedMotion>,
}

impl LargeProjection {
    /// For `[control] projector = { large = [e0, e1] }` (`None` for the
    /// classical projector), `n` control variables.
    pub(super) fn new(s: &Scenario, n: usize) -> Result<Option<Self>, SimError> {
        let ProjectorSpec::Large([e0, e1]) = s.control.projector else { return Ok(None) };
        let GainSpec::Constant(lambda) = s.control.gain else {
            return Err(SimError::InvalidParameter {
                what: "control.gain",
                reason: "the large projector's law takes a constant gain",
            });
        };
        Ok(Some(Self {
            law: ProjectedMotionLaw::with_capacity(lambda, Projector::Large { e0, e1 }, 32, n)?,
            l_hat: DMatrix::zeros(32, 6),
            j: DMatrix::zeros(32, n),
            u2: vec![0.0; n],
            dg: vec![0.0; n],
            u: vec![0.0; n],
            last: None,
        }))
    }
}

/// The command (camera screw or `q̇`) of the law last computed: the
/// priority stack's, the large projection's, or the servo's.
pub(super) fn command<'a>(
    stack: &'a Option<super::stack::StackLaw>,
    large: &'a Option<LargeProjection>,
    servo: &'a Servo,
) -> &'a [f64] {
    match (stack, large) {
        (Some(s), _) => s.command(),
        (None, Some(lp)) => &lp.u,
        (None, None) => servo.output().command(),
    }
}

impl Simulation {
    /// The single-task law of this iteration (the robot's `c_J` already
    /// set, the secondary tasks observed): the servo or the large
    /// projection.
    pub(super) fn servo_law(&mut self, want_condition: bool) -> Result<LawOutput, SimError> {
        if self.large.is_some() {
            return self.large_projection(want_condition);
        }
        let out = match &self.secondary {
            Some(sec) => self.servo.compute_with_secondary(&self.task, sec)?,
            None => self.servo.compute(&self.task)?,
        };
        Ok(LawOutput {
            e_norm: out.error_norm(),
            v: *out.velocity(),
            local_minimum: out.local_minimum(),
            // Only the recording reads it (on the fast path it costs an SVD).
            condition: if want_condition { out.condition_number() } else { f64::NAN },
            rank: out.rank(),
            secondary_cost: out.secondary_cost(),
        })
    }

    /// `σ`, `‖e‖` and the fraction of `u₂` let through at the last
    /// iteration run with `[control] projector = { large = [e0, e1] }`.
    pub fn last_projection(&self) -> Option<ProjectedMotion> {
        self.large.as_ref().and_then(|l| l.last)
    }

    fn large_projection(&mut self, want_condition: bool) -> Result<LawOutput, SimError> {
        let (Some(lp), Some(sec)) = (&mut self.large, &self.secondary) else {
            return Err(SimError::InvalidParameter {
                what: "control.projector",
                reason: "the large projector needs a [[secondary]] task",
            });
        };
        let task = &self.task;
        let k = task.dim();
        let free = self.robot.mounting() == vservo_core::control::Mounting::FreeCamera;
        let n = if free { 6 } else { self.jacobian.ncols() };
        if lp.l_hat.nrows() < k {
            lp.l_hat = DMatrix::zeros(k, 6);
        }
        if lp.j.nrows() < k || lp.j.ncols() != n {
            lp.j = DMatrix::zeros(k, n);
        }
        {
            let mut l = lp.l_hat.view_mut((0, 0), (k, 6));
            match self.servo.config().interaction {
                vservo_core::control::InteractionChoice::Current => l.copy_from(&task.interaction()),
                vservo_core::control::InteractionChoice::Desired => l.copy_from(&task.desired_interaction()?),
                vservo_core::control::InteractionChoice::Supplied => l.copy_from(&task.supplied_interaction()?),
                vservo_core::control::InteractionChoice::Mean => {
                    let (now, goal) = (task.interaction(), task.desired_interaction()?);
                    l.zip_zip_apply(&now, &goal, |x, a, b| *x = 0.5 * (a + b));
                }
            }
        }
        for r in 0..k {
            for c in 0..n {
                lp.j[(r, c)] = if free {
                    lp.l_hat[(r, c)]
                } else {
                    (0..6).map(|i| lp.l_hat[(r, i)] * self.jacobian[(i, c)]).sum()
                };
            }
        }
        let lambda = lp.law.lambda;
        for b in [&mut lp.u2, &mut lp.dg, &mut lp.u] {
            b.resize(n, 0.0);
        }
        sec.terms(&mut lp.u2, &mut lp.dg);
        for (u2, dg) in lp.u2.iter_mut().zip(&lp.dg) {
            *u2 = -(lambda * *u2 + dg);
        }
        let report = lp.law.compute(&lp.j.view((0, 0), (k, n)), task.error(), &lp.u2, &mut lp.u)?;
        lp.last = Some(report);
        let v = if free {
            Screw::from_column_slice(&lp.u)
        } else {
            let mut v = Screw::zeros();
            for (i, vi) in v.iter_mut().enumerate() {
                *vi = (0..n.min(MAX_JOINTS)).map(|c| self.jacobian[(i, c)] * lp.u[c]).sum();
            }
            v
        };
        let svd = lp.law.svd();
        Ok(LawOutput {
            e_norm: report.error_norm,
            v,
            local_minimum: false,
            condition: if want_condition { svd.condition_number() } else { f64::NAN },
            rank: svd.rank(InverseMethod::default().rank_threshold()),
            secondary_cost: Some(sec.cost()),
        })
    }
}
