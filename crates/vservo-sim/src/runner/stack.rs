//! The control law of one iteration: the single-task [`Servo`] or, when
//! the features are on more than one `level`, the strict-priority stack
//! ([`PriorityStack`], seed 000 "Task sequencing"; Mansard & Chaumette
//! 2007).
//!
//! With a stack the measured task (every feature, in file order) is split
//! into one task per level; level `i` gets its gain, `L̂` and integral term
//! from `[[control.level]]` entry `i` (each key defaulting to its
//! `[control]` value), and every level gets the `[control]` inverse,
//! continuity and target-motion compensation: the known `∂e_i/∂t` rows of
//! its features, or its own Kalman estimate. The robot's speed limits
//! scale the whole command, as for the servo.

use super::Simulation;
use super::law::LawOutput;
use crate::{
    SimError,
    scenario::{FeedForwardSpec, MAX_LEVELS, Scenario},
};
use core::ops::Range;
use nalgebra::Matrix6;
use vservo_core::control::{
    Gain, InteractionChoice, Level, PriorityStack, SecondaryTask, ServoConfig, StackConfig, TargetMotion, Task,
    stability,
};

/// The settings of one level.
#[derive(Debug, Clone, Copy)]
struct LevelSettings {
    gain: Gain,
    interaction: InteractionChoice,
    integral: Option<f64>,
}

/// A scenario's priority stack: the law, each level's settings, where each
/// level's rows are in the measured task, and the level tasks.
#[derive(Debug, Clone)]
pub(super) struct StackLaw {
    stack: PriorityStack,
    settings: Vec<LevelSettings>,
    target_motion: TargetMotion,
    /// `(level, rows)` of every feature of the scenario, in file order.
    blocks: Vec<(usize, Range<usize>)>,
    rows: usize,
    tasks: Vec<Task>,
    known: Vec<Vec<f64>>,
}

impl StackLaw {
    /// The priority level of every row of the measured task (file order).
    pub(super) fn row_levels(&self) -> Vec<usize> {
        let mut levels = vec![0; self.rows];
        for (level, rows) in &self.blocks {
            levels[rows.clone()].iter_mut().for_each(|l| *l = *level);
        }
        levels
    }

    /// The command (camera screw or `q̇`) of the last iteration.
    pub(super) fn command(&self) -> &[f64] {
        self.stack.output().command()
    }

    /// The stack of `scenario`, `None` when all its features are on
    /// level 0. `config` is the servo's configuration (its inverse,
    /// continuity, period, mounting and defaults); `custom` the number of
    /// the user's own features.
    ///
    /// Errors: [`SimError::InvalidParameter`] for user features with a
    /// stack (their level is not known), the core's for bad values.
    pub(super) fn new(config: &ServoConfig, scenario: &Scenario, custom: usize) -> Result<Option<Self>, SimError> {
        let count = crate::scenario::level_count(scenario);
        if count < 2 {
            return Ok(None);
        }
        if count > MAX_LEVELS {
            return Err(SimError::InvalidParameter {
                what: "levels",
                reason: "a stack has at most MAX_LEVELS (64) levels",
            });
        }
        if custom > 0 {
            return Err(SimError::InvalidParameter {
                what: "features",
                reason: "the user's own features (FeatureSource) have no priority level: they cannot be added to a scenario whose features are on several levels",
            });
        }
        let settings = (0..count)
            .map(|i| {
                let spec = scenario.control.levels.get(i).copied().unwrap_or_default();
                Ok(LevelSettings {
                    gain: match spec.gain {
                        Some(g) => super::builder::gain(g)?,
                        None => config.gain,
                    },
                    interaction: spec.interaction.unwrap_or(config.interaction),
                    integral: match spec.integral {
                        Some(0.0) => None,
                        Some(mu) => Some(mu),
                        None => config.integral,
                    },
                })
            })
            .collect::<Result<Vec<_>, SimError>>()?;
        let mut start = 0;
        let blocks = scenario
            .features
            .iter()
            .map(|f| {
                let rows = crate::scenario::task_rows(f, &scenario.targets);
                start += rows;
                (f.level, start - rows..start)
            })
            .collect();
        let stack = PriorityStack::new(StackConfig {
            inverse: config.inverse,
            mounting: config.mounting,
            saturation: config.saturation,
            anti_windup: scenario.control.anti_windup,
            period: config.period,
            continuity: config.continuity,
        })?;
        Ok(Some(Self {
            stack,
            settings,
            target_motion: config.target_motion,
            blocks,
            rows: start,
            tasks: (0..count).map(|_| Task::with_capacity(32)).collect(),
            known: (0..count).map(|_| Vec::with_capacity(32)).collect(),
        }))
    }

    /// Splits `task` into the level tasks (and, with `de_dt`, the known
    /// target motion into the levels).
    fn split(&mut self, task: &Task, de_dt: Option<&[f64]>) -> Result<(), SimError> {
        if task.dim() != self.rows {
            return Err(SimError::InvalidParameter {
                what: "levels",
                reason: "the measured task does not have the rows its features declare",
            });
        }
        self.tasks.iter_mut().for_each(Task::clear);
        self.known.iter_mut().for_each(Vec::clear);
        for (level, rows) in &self.blocks {
            self.tasks[*level].extend_from(task, rows.clone())?;
            if let Some(d) = de_dt {
                self.known[*level].extend_from_slice(&d[rows.clone()]);
            }
        }
        if de_dt.is_some() {
            for (i, k) in self.known.iter().enumerate() {
                self.stack.set_target_motion(i, k)?;
            }
        }
        Ok(())
    }

    /// One iteration of the stack on the measured `task`.
    fn compute(
        &mut self,
        task: &Task,
        de_dt: Option<&[f64]>,
        secondary: Option<&dyn SecondaryTask>,
    ) -> Result<LawOutput, SimError> {
        self.split(task, de_dt)?;
        let mut levels = [Level::new(&self.tasks[0]); MAX_LEVELS];
        let count = self.tasks.len();
        for ((slot, t), s) in levels.iter_mut().zip(&self.tasks).zip(&self.settings) {
            *slot = Level {
                task: t,
                gain: s.gain,
                interaction: s.interaction,
                integral: s.integral,
                target_motion: self.target_motion,
            };
        }
        let out = match secondary {
            Some(sec) => self.stack.compute_with_secondary(&levels[..count], sec)?,
            None => self.stack.compute(&levels[..count])?,
        };
        let defaults = ServoConfig::default();
        let local_minimum = out.error_norms()[0] > defaults.error_tolerance
            && out.range_fractions()[0] < defaults.local_minimum_tolerance;
        Ok(LawOutput {
            e_norm: task.error_norm(),
            v: *out.velocity(),
            local_minimum,
            condition: f64::NAN,
            rank: out.ranks().iter().sum(),
            secondary_cost: secondary.map(|s| s.cost()),
        })
    }
}

impl Simulation {
    /// Step 3 of the loop: the robot's camera Jacobian, then the servo or
    /// the stack.
    pub(super) fn control_law(&mut self, recording: bool) -> Result<LawOutput, SimError> {
        let free = self.robot.mounting() == vservo_core::control::Mounting::FreeCamera;
        if !free {
            match &mut self.controller_arm {
                Some(model) => {
                    model.set_joint_positions(self.robot.joint_positions())?;
                    model.camera_jacobian(&mut self.jacobian)?;
                }
                None => self.robot.camera_jacobian(&mut self.jacobian)?,
            }
            match &mut self.stack {
                Some(s) => s.stack.set_robot_jacobian(&Matrix6::identity(), &self.jacobian)?,
                None => self.servo.set_robot_jacobian(&Matrix6::identity(), &self.jacobian)?,
            }
        }
        if let Some(sec) = &mut self.secondary {
            sec.observe(self.robot.as_ref())?;
        }
        let secondary = self.secondary.as_ref().map(|s| s as &dyn SecondaryTask);
        if let Some(stack) = &mut self.stack {
            let known = self.scenario.control.feed_forward == FeedForwardSpec::Known;
            return stack.compute(&self.task, known.then_some(&self.de_dt[..]), secondary);
        }
        self.servo_law(recording)
    }

    /// The command executed during the last period, for the
    /// target-motion estimate.
    pub(super) fn set_measured_velocity(&mut self, u: &[f64]) -> Result<(), SimError> {
        match &mut self.stack {
            Some(s) => s.stack.set_measured_velocity(u)?,
            None => self.servo.set_measured_velocity(u)?,
        }
        Ok(())
    }

    /// The scale `k ∈ (0, 1]` the robot's speed limits applied to the last
    /// command: with `[control] anti_windup`, `k < 1` holds the integral
    /// terms (conditional integration). Without it nothing is read (a
    /// user's `Robot` is not held to its report there).
    pub(super) fn report_applied_scale(&mut self, k: f64) -> Result<(), SimError> {
        if !self.scenario.control.anti_windup {
            return Ok(());
        }
        match &mut self.stack {
            Some(s) => s.stack.report_applied_scale(k)?,
            None => self.servo.report_applied_scale(k)?,
        }
        Ok(())
    }

    /// Smallest real part of the eigenvalues of `L̂⁺ L` (the seed's
    /// stability condition: positive means `‖e‖` decreases), for the
    /// current task and the configured `L̂` and inverse; `None` when it
    /// cannot be computed, and for a priority stack (whose levels are not
    /// one `L̂⁺ L`). With extra control columns `E` (the zoom) it is the
    /// margin of the camera part `L̂⁺ L`: the zoom column is redundant with
    /// `v_z` for a target parallel to the image, so `Ĵ⁺ J` of the whole
    /// `J = [L | E]` has a zero eigenvalue whatever the law (a motion the
    /// error does not see, not an instability).
    pub(super) fn stability_margin(&self) -> Option<f64> {
        if self.stack.is_some() {
            return None;
        }
        let l = self.task.interaction();
        let l_hat = self.servo.config().interaction.l_hat(&self.task).ok()?;
        let margin = stability(&l, &l_hat, self.servo.config().inverse).ok()?.min_real_part();
        margin.is_finite().then_some(margin)
    }
}
