//! The estimated interaction matrices of `[control] interaction =
//! "broyden" | "learned"` (seed 000, "Other approach: direct numerical
//! estimation", pp. 46-47), handed to the law each iteration as core's
//! supplied `L̂` (`Task::set_supplied_interaction`).
//!
//! Both estimate `L_s` itself (`k x 6`, the feature velocity per unit
//! camera screw, camera frame); for a robot the law then inverts
//! `Ĵ = L̂ c_J` with the robot's (modelled) camera Jacobian `c_J`.
//!
//! * **Broyden** (Jägersand 1997; Hosoda & Asada 1994): before the law of
//!   iteration `k ≥ 1`, `L̂ ← L̂ + α (ṡ − L̂ v) vᵀ / (vᵀv)` with
//!   `ṡ = (s_k − s_{k−1}) / dt` (angles wrapped) and `v` the camera screw
//!   the robot applied over the last step (for a robot, `c_J q̇` of the
//!   true robot, its limits included). `L̂` is corrected only along the
//!   screws the robot makes, so for a pan-tilt head it learns the two
//!   columns `Ĵ` uses. A target motion enters `Δs` and is absorbed in
//!   `L̂`.
//! * **Learned**: before the loop, `N` displacements `±δ_j` of the camera
//!   about the sampling pose (the robot is not moved: the simulator places
//!   the camera), each feature measured with the scenario's noise model;
//!   `B` holds `Δs_j = (s(+δ_j) − s(−δ_j))/2`, `A` the `δ_j`, and
//!   `L̂ = B A⁺` (core's `learn_interaction`), then constant.

use super::{MeasureInto, Simulation};
use crate::SimError;
use crate::scenario::{BroydenInitial, InteractionSpec, LearningPose, Scenario};
use nalgebra::DMatrix;
use vservo_core::{
    Pose, Screw,
    feature::{BroydenEstimator, InteractionSamples, wrap_angle},
    geometry::exp_map,
    testing::Lcg,
};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// The state of an estimated `L̂`.
#[derive(Debug, Clone)]
pub(super) enum Estimation {
    /// On-line Broyden update.
    Broyden {
        /// `α`.
        alpha: f64,
        /// Where it starts.
        initial: BroydenInitial,
        /// Built at the first iteration from its initial matrix.
        estimator: Option<BroydenEstimator>,
        /// `s` at the last iteration.
        previous: Vec<f64>,
        /// The camera screw applied since the last iteration.
        applied: Screw,
    },
    /// Learned off-line, constant.
    Learned(DMatrix<f64>),
}

impl Estimation {
    /// The empty state for the scenario's `[control] interaction` (`None`
    /// for the modelled choices); the learning itself is
    /// [`Simulation::learn_interaction`].
    pub(super) fn new(s: &Scenario) -> Option<Self> {
        match s.control.interaction {
            InteractionSpec::Broyden => {
                let b = s.control.broyden.unwrap_or_default();
                Some(Self::Broyden {
                    alpha: b.alpha,
                    initial: b.initial,
                    estimator: None,
                    previous: Vec::with_capacity(32),
                    applied: Screw::zeros(),
                })
            }
            InteractionSpec::Learned => Some(Self::Learned(DMatrix::zeros(0, 6))),
            _ => None,
        }
    }

    /// The current estimate `L̂` (`k x 6`); `None` before the first Broyden
    /// iteration.
    pub(super) fn matrix(&self) -> Option<&DMatrix<f64>> {
        match self {
            Self::Broyden { estimator, .. } => estimator.as_ref().map(BroydenEstimator::matrix),
            Self::Learned(l) => Some(l),
        }
    }

    /// Records the camera screw applied over the last step.
    pub(super) fn applied(&mut self, v: &Screw) {
        if let Self::Broyden { applied, .. } = self {
            *applied = *v;
        }
    }
}

impl Simulation {
    /// Updates the estimate with this iteration's measured task and
    /// supplies it to the task. Broyden: the first iteration starts the
    /// estimator from `L_s*` or `L_s`.
    pub(super) fn supply_estimate(&mut self) -> Result<(), SimError> {
        let dt = self.scenario.dt;
        let Some(est) = &mut self.estimation else { return Ok(()) };
        let task = &mut self.task;
        match est {
            Estimation::Broyden { alpha, initial, estimator, previous, applied } => {
                match estimator {
                    None => {
                        let l0 = match initial {
                            BroydenInitial::Desired => task.desired_interaction()?.clone_owned(),
                            BroydenInitial::Current => task.interaction().clone_owned(),
                        };
                        *estimator = Some(BroydenEstimator::new(l0, *alpha)?);
                    }
                    Some(e) if previous.len() == task.dim() => {
                        for (i, (p, s)) in previous.iter_mut().zip(task.values()).enumerate() {
                            let d = s - *p;
                            *p = if task.is_angle(i) { wrap_angle(d) } else { d } / dt;
                        }
                        // A skipped sample (no motion, non-finite) leaves L̂ as it is.
                        e.update(previous, applied);
                    }
                    Some(_) => {}
                }
                previous.clear();
                previous.extend_from_slice(task.values());
                if let Some(e) = estimator {
                    task.set_supplied_interaction(e.matrix())?;
                }
            }
            Estimation::Learned(l) => task.set_supplied_interaction(&*l)?,
        }
        Ok(())
    }

    /// The off-line learning of `interaction = "learned"` (see the module
    /// documentation); nothing for the other choices.
    ///
    /// Errors: a feature that cannot be measured at a displaced pose, and
    /// core's `learn_interaction` errors (`Error::Singular` when the
    /// displacements do not span the six camera motions).
    pub(super) fn learn_interaction(&mut self) -> Result<(), SimError> {
        if !matches!(self.estimation, Some(Estimation::Learned(_))) {
            return Ok(());
        }
        let spec = self.scenario.control.learning.unwrap_or_default();
        let mut base = std::mem::take(&mut self.c_m_o);
        match spec.at {
            LearningPose::Desired => base.copy_from_slice(&self.desired_c_m_o),
            LearningPose::Start => self.target_poses(0.0, &mut base)?,
        }
        let mut rng = Lcg::new(spec.seed);
        let mut plus = vec![0.0; 0];
        let mut samples: Option<InteractionSamples> = None;
        let mut result = Ok(());
        for _ in 0..spec.samples {
            let mut d = Screw::zeros();
            for i in 0..3 {
                d[i] = spec.translation * rng.normal();
                d[i + 3] = spec.rotation_deg * DEG * rng.normal();
            }
            let step = |sign: f64, sim: &mut Self| -> Result<(), SimError> {
                let m_inv = exp_map(&d, sign).inverse();
                sim.c_m_o = base.iter().map(|c| m_inv * *c).collect::<Vec<Pose>>();
                sim.measure(MeasureInto::Task)?;
                Ok(())
            };
            if let Err(e) = step(1.0, self) {
                result = Err(e);
                break;
            }
            plus.clear();
            plus.extend_from_slice(self.task.values());
            if let Err(e) = step(-1.0, self) {
                result = Err(e);
                break;
            }
            for (i, (p, m)) in plus.iter_mut().zip(self.task.values()).enumerate() {
                let diff = *p - m;
                *p = 0.5 * if self.task.is_angle(i) { wrap_angle(diff) } else { diff };
            }
            let set = match &mut samples {
                Some(set) => set,
                None => samples.insert(InteractionSamples::new(plus.len())?),
            };
            set.push(&plus, &d)?;
        }
        self.c_m_o = base;
        result?;
        let l = samples.ok_or(SimError::InvalidParameter {
            what: "control.learning.samples",
            reason: "no exploratory motion was made",
        })?;
        self.estimation = Some(Estimation::Learned(l.learn_interaction()?));
        Ok(())
    }

    /// The estimated `L̂` (`k x 6`, camera screw) of `interaction =
    /// "broyden" | "learned"`: the learned matrix, or the Broyden estimate
    /// as it stands after the last iteration run; `None` for the other
    /// choices (and for Broyden before the first iteration).
    pub fn estimated_interaction(&self) -> Option<&DMatrix<f64>> {
        self.estimation.as_ref().and_then(Estimation::matrix)
    }
}
