//! A strict-priority stack of visual tasks (seed 000, "Task sequencing";
//! Siciliano & Slotine, "A general framework for managing multiple tasks
//! in highly redundant robotic systems", ICAR 1991; Mansard & Chaumette,
//! "Task sequencing for high-level sensor-based control", IEEE T-RO 23(1),
//! 2007).
//!
//! Level `i` (task `e_i`, Jacobian `Ĵ_i = L̂_i M`) is solved in the null
//! space of all the levels above it:
//!
//! ```text
//! u_0 = 0,  P_0 = I_n,
//! u_i = u_{i−1} + (Ĵ_i P_{i−1})⁺ (−λ_i e_i − Ĵ_i u_{i−1}),
//! P_i = P_{i−1} − (Ĵ_i P_{i−1})⁺ (Ĵ_i P_{i−1}),
//! ```
//!
//! so that a level never disturbs the ones above it (`Ĵ_j u` for `j < i`
//! does not depend on levels `≥ i`). Adding or removing a task makes the
//! command jump; the continuity term of Mansard & Chaumette (2007) removes
//! the jump.
//!
//! Each level tracks a moving target as [`Servo`](super::Servo) does
//! (seed 000, "Target tracking", "PI controller", "Target tracking by
//! estimating the target velocity"): its reference rate becomes
//!
//! ```text
//! ė_i* = −λ_i e_i − ∂ê_i/∂t,   ∂ê_i/∂t = known_i + I_i + x̂_i,
//! u_i  = u_{i−1} + (Ĵ_i P_{i−1})⁺ (ė_i* − Ĵ_i u_{i−1}),
//! ```
//!
//! with `known_i` the known target motion of level `i`
//! ([`PriorityStack::set_target_motion`]), `I_i` its integral term
//! (`I_{k+1} = I_k + μ_i e_{i,k}`, [`Level::integral`]) and `x̂_i` the
//! Kalman estimate ([`TargetMotion::Estimated`]) of
//! `(e_{i,k} − e_{i,k−1})/Δt − Ĵ_i u_{k−1}`, one [`TargetMotionFilter`](super::TargetMotionFilter) per
//! level. Since `Ĵ_i u = ė_i* ` whenever level `i` keeps the rank it needs,
//! each level's closed loop is `ė_i = −λ_i e_i + (∂e_i/∂t − ∂ê_i/∂t)`, and the
//! compensation of a lower level still lives in the null space of the
//! levels above it.

use super::{
    InteractionChoice, InverseMethod, JacobiSvd, Mounting, Saturation, SecondaryTask, TargetMotion, Task,
    command::{apply_secondary, finish_command},
    continuity::Transition,
    gain::Gain,
    interaction::{empty_task, ensure_capacity, mul_into, write_l_hat},
    mounting::ControlMap,
    stack_rate::{LevelState, level_rate},
};
use crate::{Error, Result, Screw};
use nalgebra::{DMatrix, Dim, Matrix, Matrix6, RawStorage};

/// One level of a [`PriorityStack`]: a task with its own gain,
/// interaction-matrix choice, integral term and target-motion handling.
#[derive(Debug, Clone, Copy)]
pub struct Level<'a> {
    /// The task of this level.
    pub task: &'a Task,
    /// Its gain.
    pub gain: Gain,
    /// Its interaction-matrix choice.
    pub interaction: InteractionChoice,
    /// Integral (PI) term `I_{k+1} = I_k + μ e_k` of this level with this
    /// `μ` (per iteration), as in [`ServoConfig::integral`](super::ServoConfig::integral).
    pub integral: Option<f64>,
    /// How the target motion `∂ê_i/∂t` of this level is obtained:
    /// [`TargetMotion::Known`] reads the values given by
    /// [`PriorityStack::set_target_motion`], [`TargetMotion::Estimated`]
    /// needs [`StackConfig::period`].
    pub target_motion: TargetMotion,
}

impl<'a> Level<'a> {
    /// A level with `L̂ = L_s`, `λ = 0.5`, no integral term and a static
    /// target.
    pub fn new(task: &'a Task) -> Self {
        Self {
            task,
            gain: Gain::default(),
            interaction: InteractionChoice::Current,
            integral: None,
            target_motion: TargetMotion::Static,
        }
    }
    /// With an integral term of rate `μ` per iteration.
    pub fn integral(mut self, mu: f64) -> Self {
        self.integral = Some(mu);
        self
    }
    /// With this target-motion handling.
    pub fn target_motion(mut self, t: TargetMotion) -> Self {
        self.target_motion = t;
        self
    }
    /// With this gain.
    pub fn gain(mut self, gain: Gain) -> Self {
        self.gain = gain;
        self
    }
    /// With a constant gain `λ`.
    pub fn lambda(self, lambda: f64) -> Self {
        self.gain(Gain::Constant(lambda))
    }
    /// With this interaction choice.
    pub fn interaction(mut self, c: InteractionChoice) -> Self {
        self.interaction = c;
        self
    }
}

/// Settings shared by all levels of a [`PriorityStack`].
#[derive(Debug, Clone, PartialEq)]
pub struct StackConfig {
    /// How each projected Jacobian `Ĵ_i P_{i−1}` is inverted.
    pub inverse: InverseMethod,
    /// Output mounting.
    pub mounting: Mounting,
    /// Optional saturation of the final command.
    pub saturation: Option<Saturation>,
    /// Hold every level's integral term while the command is saturated, by
    /// `saturation` or by the actuator
    /// ([`PriorityStack::report_applied_scale`]): conditional integration,
    /// as [`ServoConfig::anti_windup`](super::ServoConfig::anti_windup).
    pub anti_windup: bool,
    /// Control period `Δt` (s), needed by the continuity term and by the
    /// estimated target motion.
    pub period: Option<f64>,
    /// Rate `μ` (1/s) of the continuity term at start and at switches.
    pub continuity: Option<f64>,
}

impl Default for StackConfig {
    fn default() -> Self {
        Self {
            inverse: InverseMethod::default(),
            mounting: Mounting::FreeCamera,
            saturation: None,
            anti_windup: false,
            period: None,
            continuity: None,
        }
    }
}

/// The result of one iteration of a [`PriorityStack`].
#[derive(Debug, Clone, Default)]
pub struct StackOutput {
    command: Vec<f64>,
    velocity: Screw,
    ranks: Vec<usize>,
    error_norms: Vec<f64>,
    range_fractions: Vec<f64>,
    saturation_scale: f64,
    transition_weight: f64,
    switched: bool,
}

impl StackOutput {
    /// The command `u` (camera screw or `q̇`).
    pub fn command(&self) -> &[f64] {
        &self.command
    }
    /// The camera screw `M u`.
    pub fn velocity(&self) -> &Screw {
        &self.velocity
    }
    /// Rank of each projected Jacobian `Ĵ_i P_{i−1}` (the number of degrees
    /// of freedom level `i` actually got).
    pub fn ranks(&self) -> &[usize] {
        &self.ranks
    }
    /// `‖e_i‖` of each level.
    pub fn error_norms(&self) -> &[f64] {
        &self.error_norms
    }
    /// Fraction `‖U_r U_rᵀ e_i‖ / ‖e_i‖` of each level's error in the range
    /// of its projected Jacobian `Ĵ_i P_{i−1}` (1 when `e_i = 0`): the
    /// part level `i` can act on. Near 0 for level 0 with `e_0 ≠ 0` is a
    /// local minimum of the highest-priority task.
    pub fn range_fractions(&self) -> &[f64] {
        &self.range_fractions
    }
    /// Factor applied by the saturation.
    pub fn saturation_scale(&self) -> f64 {
        self.saturation_scale
    }
    /// Weight of the continuity term (0 when none).
    pub fn transition_weight(&self) -> f64 {
        self.transition_weight
    }
    /// True when this iteration started a switch (the stack changed).
    pub fn switched(&self) -> bool {
        self.switched
    }
}

/// A strict-priority stack of tasks (see the module documentation).
#[derive(Debug, Clone)]
pub struct PriorityStack {
    config: StackConfig,
    map: ControlMap,
    svd: JacobiSvd,
    l_hat: DMatrix<f64>,
    j: DMatrix<f64>,
    jp: DMatrix<f64>,
    proj: DMatrix<f64>,
    u: Vec<f64>,
    du: Vec<f64>,
    r: Vec<f64>,
    g: Vec<f64>,
    dg: Vec<f64>,
    layout: Vec<usize>,
    levels: Vec<LevelState>,
    measured: Vec<f64>,
    measured_set: bool,
    transition: Transition,
    output: StackOutput,
}

impl PriorityStack {
    /// A stack with these settings.
    pub fn new(config: StackConfig) -> Result<Self> {
        config.inverse.validate()?;
        if let Some(s) = &config.saturation {
            s.validate()?;
        }
        for (what, x) in [("control period", config.period), ("continuity rate", config.continuity)] {
            if let Some(x) = x
                && !(x.is_finite() && x > 0.0)
            {
                return Err(Error::InvalidParameter { what, reason: format!("must be finite and > 0, got {x}") });
            }
        }
        if config.continuity.is_some() && config.period.is_none() {
            return Err(Error::InvalidParameter {
                what: "continuity rate",
                reason: "the continuity term needs the control period".into(),
            });
        }
        Ok(Self {
            map: ControlMap::new(config.mounting),
            transition: Transition::new(config.continuity, config.period.unwrap_or(0.0)),
            svd: JacobiSvd::with_capacity(8, 6),
            l_hat: DMatrix::zeros(8, 6),
            j: DMatrix::zeros(8, 6),
            jp: DMatrix::zeros(8, 6),
            proj: DMatrix::zeros(0, 0),
            u: Vec::new(),
            du: Vec::new(),
            r: Vec::new(),
            g: Vec::new(),
            dg: Vec::new(),
            layout: Vec::with_capacity(16),
            levels: Vec::new(),
            measured: Vec::new(),
            measured_set: false,
            output: StackOutput {
                ranks: Vec::with_capacity(16),
                error_norms: Vec::with_capacity(16),
                range_fractions: Vec::with_capacity(16),
                ..StackOutput::default()
            },
            config,
        })
    }

    /// Robot kinematics for a robot mounting (as `Servo::set_robot_jacobian`).
    pub fn set_robot_jacobian<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
        &mut self,
        twist: &Matrix6<f64>,
        jacobian: &Matrix<f64, R, C, S>,
    ) -> Result<()> {
        self.map.set(twist, jacobian)
    }

    /// Requests a continuous switch at the next iteration. A change in the
    /// number of levels or in their dimensions is detected by itself; call
    /// this when a task was replaced by another of the same size.
    pub fn notify_switch(&mut self) {
        self.transition.switch();
    }

    /// Forgets the last command: with continuity the next iteration starts
    /// from rest.
    pub fn restart(&mut self) {
        self.transition.restart();
    }

    /// Tells the stack the scale `s ∈ [0, 1]` the actuator applied to the
    /// last command (as [`Servo::report_applied_scale`](super::Servo::report_applied_scale)):
    /// with [`StackConfig::anti_windup`], `s < 1` takes back that
    /// iteration's update of every level's integral.
    ///
    /// Errors: `s` outside `[0, 1]` or not finite.
    pub fn report_applied_scale(&mut self, s: f64) -> Result<()> {
        if super::integral::saturated(s)? && self.config.anti_windup {
            self.levels.iter_mut().for_each(|l| l.integral.undo());
        }
        Ok(())
    }

    /// Resets every level's integral term and target-motion estimate, and
    /// the last command (as [`Servo::reset`](super::Servo::reset)).
    pub fn reset(&mut self) {
        self.levels.iter_mut().for_each(LevelState::reset);
        self.measured_set = false;
        self.transition.restart();
    }

    /// Sets the known target motion `∂ê_i/∂t` of level `level` (`k_i`
    /// values, units of `e_i` per second), used when that level has
    /// [`TargetMotion::Known`].
    ///
    /// Errors: [`Error::NonFinite`].
    pub fn set_target_motion(&mut self, level: usize, de_dt: &[f64]) -> Result<()> {
        let state = self.level_state(level);
        super::tracking::store_finite("target motion", de_dt, &mut state.known)?;
        state.known_dim = Some(de_dt.len());
        Ok(())
    }

    /// Sets the command `u` actually executed during the last period (`n`
    /// values), for the target-motion estimates; without it the last
    /// computed command is assumed to have been executed.
    ///
    /// Errors: [`Error::NonFinite`].
    pub fn set_measured_velocity(&mut self, u: &[f64]) -> Result<()> {
        super::tracking::store_finite("measured velocity", u, &mut self.measured)?;
        self.measured_set = true;
        Ok(())
    }

    /// The current estimate of level `level`'s target motion `∂ê_i/∂t`
    /// (empty when not estimated or not yet available).
    pub fn target_motion_estimate(&self, level: usize) -> &[f64] {
        self.levels.get(level).and_then(|s| s.filter.as_ref()).map_or(&[], |(_, f)| f.estimate())
    }

    fn level_state(&mut self, level: usize) -> &mut LevelState {
        if self.levels.len() <= level {
            self.levels.resize_with(level + 1, LevelState::default);
        }
        &mut self.levels[level]
    }

    /// The output of the last iteration.
    pub fn output(&self) -> &StackOutput {
        &self.output
    }

    /// One iteration over the levels, highest priority first.
    pub fn compute(&mut self, levels: &[Level<'_>]) -> Result<&StackOutput> {
        self.iterate(levels, None)
    }

    /// One iteration with a gradient secondary task below the last level
    /// (its `λ g_s` uses the gain value of the first level).
    pub fn compute_with_secondary(
        &mut self,
        levels: &[Level<'_>],
        secondary: &dyn SecondaryTask,
    ) -> Result<&StackOutput> {
        self.iterate(levels, Some(secondary))
    }

    /// Checks a level's own parameters (gain, integral rate, filter
    /// noises, and the period the estimate needs).
    fn check_level(&self, level: &Level<'_>) -> Result<()> {
        level.gain.validate()?;
        if level.task.extra_column_count() > 0 {
            return Err(Error::InvalidParameter {
                what: "priority level",
                reason: "extra control columns (Task::set_extra_columns) are supported by Servo only".into(),
            });
        }
        if let Some(mu) = level.integral
            && !(mu.is_finite() && mu > 0.0)
        {
            return Err(Error::InvalidParameter {
                what: "integral gain",
                reason: format!("must be finite and > 0, got {mu}"),
            });
        }
        if let TargetMotion::Estimated(k) = &level.target_motion {
            k.validate()?;
            if self.config.period.is_none() {
                return Err(Error::InvalidParameter {
                    what: "target motion",
                    reason: "estimating the target motion needs the control period".into(),
                });
            }
        }
        Ok(())
    }

    fn iterate(&mut self, levels: &[Level<'_>], secondary: Option<&dyn SecondaryTask>) -> Result<&StackOutput> {
        if levels.is_empty() {
            return Err(empty_task());
        }
        for level in levels {
            if level.task.dim() == 0 {
                return Err(empty_task());
            }
            self.check_level(level)?;
            crate::error::ensure_finite("task error", level.task.error())?;
        }
        let n = self.map.dim()?;
        let changed =
            levels.len() != self.layout.len() || levels.iter().zip(&self.layout).any(|(l, &d)| l.task.dim() != d);
        if changed {
            if !self.layout.is_empty() {
                self.transition.switch();
            }
            self.layout.clear();
            self.layout.extend(levels.iter().map(|l| l.task.dim()));
        }
        if self.levels.len() < levels.len() {
            self.levels.resize_with(levels.len(), LevelState::default);
        }
        for b in [&mut self.u, &mut self.du, &mut self.g, &mut self.dg] {
            if b.len() != n {
                b.resize(n, 0.0);
            }
        }
        if self.proj.shape() != (n, n) {
            self.proj = DMatrix::zeros(n, n);
        }
        self.proj.fill_with_identity();
        self.u.fill(0.0);
        self.output.ranks.clear();
        self.output.error_norms.clear();
        self.output.range_fractions.clear();
        let inverse = self.config.inverse;
        let threshold = inverse.rank_threshold();
        let period = self.config.period;
        // The command executed during the last period, for the estimates.
        let prev_u: Option<&[f64]> = if self.measured_set {
            Some(&self.measured)
        } else if self.transition.has_previous {
            Some(&self.transition.previous)
        } else {
            None
        };
        let prev_u = prev_u.filter(|p| p.len() == n);
        let mut first_lambda = None;
        for (index, level) in levels.iter().enumerate() {
            let task = level.task;
            let k = task.dim();
            let e = task.error();
            ensure_capacity(&mut self.l_hat, k, 6);
            ensure_capacity(&mut self.j, k, n);
            ensure_capacity(&mut self.jp, k, n);
            if self.r.len() < k {
                self.r.resize(k, 0.0);
            }
            write_l_hat(task, level.interaction, self.l_hat.view_mut((0, 0), (k, 6)))?;
            self.map.jacobian(self.l_hat.view((0, 0), (k, 6)), self.j.view_mut((0, 0), (k, n)));
            let j = self.j.view((0, 0), (k, n));
            let state = &mut self.levels[index];
            let has_rate = level_rate(state, level, j, prev_u, period)?;
            mul_into(j, self.proj.view((0, 0), (n, n)), self.jp.view_mut((0, 0), (k, n)));
            self.svd.compute(&self.jp.view((0, 0), (k, n)))?;
            // Gain from ‖(ĴP)⁺ e‖∞.
            self.svd.solve(inverse, e, &mut self.du);
            let x = self.du.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let lambda = level.gain.value(x);
            first_lambda.get_or_insert(lambda);
            // r = −λ e − ∂ê/∂t − Ĵ u.
            for i in 0..k {
                let mut ju = 0.0;
                for c in 0..n {
                    ju += j[(i, c)] * self.u[c];
                }
                let rate = if has_rate { state.rate[i] } else { 0.0 };
                self.r[i] = -lambda * e[i] - rate - ju;
            }
            self.svd.solve(inverse, &self.r[..k], &mut self.du);
            for (u, d) in self.u.iter_mut().zip(&self.du) {
                *u += d;
            }
            self.output.range_fractions.push(self.svd.range_fraction(threshold, e));
            self.svd.subtract_range_projector(threshold, &mut self.proj);
            self.output.ranks.push(self.svd.rank(threshold));
            self.output.error_norms.push(task.error_norm());
        }
        self.measured_set = false;
        if let Some(sec) = secondary {
            let lambda = first_lambda.unwrap_or(0.0);
            apply_secondary(sec, lambda, &self.proj, &mut self.g, &mut self.dg, &mut self.u)?;
        }
        let switched = self.transition_pending_hint(changed);
        let (velocity, scale, transition_weight) =
            finish_command(&mut self.transition, &self.map, self.config.saturation.as_ref(), &mut self.u)?;
        // State for the next iteration: integrals (held while saturated
        // under anti-windup) and last errors.
        let hold = self.config.anti_windup && scale < 1.0;
        for (state, level) in self.levels.iter_mut().zip(levels) {
            let e = level.task.error();
            let k = e.len();
            if let Some(mu) = level.integral {
                state.integral.update(mu, e, hold);
            }
            if state.prev_e.len() < k {
                state.prev_e.resize(k, 0.0);
            }
            state.prev_e[..k].copy_from_slice(e);
            state.prev_dim = Some(k);
        }
        let out = &mut self.output;
        if out.command.len() != n {
            out.command.resize(n, 0.0);
        }
        out.command.copy_from_slice(&self.u);
        out.velocity = velocity;
        out.saturation_scale = scale;
        out.transition_weight = transition_weight;
        out.switched = switched;
        Ok(&self.output)
    }

    fn transition_pending_hint(&self, changed: bool) -> bool {
        changed || self.transition.is_pending()
    }
}
