//! The control law of one visual task: `u = −λ Ĵ⁺ e − Ĵ⁺ ∂ê/∂t`
//! (+ a secondary task in the null space), with its report.

pub use super::servo_config::{ServoBuilder, ServoConfig};
use super::{
    InteractionChoice, InverseMethod, JacobiSvd, Mounting, SecondaryTask, TargetMotion, TargetMotionFilter, Task,
    command::{apply_secondary, finish_command},
    continuity::Transition,
    extra_columns::write_extra,
    integral::IntegralTerm,
    interaction::{empty_task, ensure_capacity, write_l_hat},
    mounting::ControlMap,
    normal::{MAX_COLS, MAX_ROWS, NormalEquations},
};
use crate::{Error, Result, Screw};
use nalgebra::{DMatrix, Dim, Dyn, Matrix, Matrix6, MatrixView, RawStorage};
use std::cell::{OnceCell, RefCell};

/// What one control iteration computed, with the diagnostics the seed's
/// analysis needs (rank, singular values, conditioning, local minimum).
#[derive(Debug, Clone, Default)]
pub struct ServoOutput {
    command: Vec<f64>,
    velocity: Screw,
    gain: f64,
    error_norm: f64,
    rank: usize,
    singular_values: Vec<f64>,
    condition_number: f64,
    range_fraction: f64,
    error_tolerance: f64,
    local_minimum_tolerance: f64,
    saturation_scale: f64,
    transition_weight: f64,
    secondary_cost: Option<f64>,
    deferred: Deferred,
}

/// The singular values and condition number of an iteration that took the
/// fast path (normal equations): computed only when a caller asks, by a
/// warm-started [`JacobiSvd`] of the retained `Ĵ` (a copy of the rows of the
/// servo's [`NormalEquations`], made only when the iteration succeeds, so
/// that the output of a failed iteration stays the last successful one).
#[derive(Debug, Clone, Default)]
struct Deferred {
    /// True when this iteration took the fast path.
    active: bool,
    normal: NormalEquations,
    /// `e` and `x = Ĵ⁺ e` of the iteration, for the range fraction.
    e: [f64; MAX_ROWS],
    x: [f64; MAX_COLS],
    svd: RefCell<JacobiSvd>,
    values: OnceCell<Diagnostics>,
    range: OnceCell<f64>,
}

#[derive(Debug, Clone, Copy)]
struct Diagnostics {
    singular_values: [f64; MAX_COLS],
    len: usize,
    condition_number: f64,
}

impl Deferred {
    /// Marks the factored `normal` as this iteration's (diagnostics not yet
    /// computed).
    fn activate(&mut self, e: &[f64], x: &[f64]) {
        self.active = true;
        self.e[..e.len()].copy_from_slice(e);
        self.x[..x.len()].copy_from_slice(x);
        self.values.take();
        self.range.take();
    }

    fn range_fraction(&self) -> Option<f64> {
        let (_, k, n) = self.normal.matrix();
        self.active.then(|| *self.range.get_or_init(|| self.normal.range_fraction(&self.e[..k], &self.x[..n])))
    }

    fn get(&self) -> Option<&Diagnostics> {
        self.active.then(|| self.values.get_or_init(|| self.compute()))
    }

    fn compute(&self) -> Diagnostics {
        let (rows, k, n) = self.normal.matrix();
        // The row-major rows seen as a `k x n` matrix (row stride MAX_COLS).
        let view = MatrixView::<f64, Dyn, Dyn, Dyn, Dyn>::from_slice_with_strides_generic(
            rows.as_flattened(),
            Dyn(k),
            Dyn(n),
            Dyn(MAX_COLS),
            Dyn(1),
        );
        let mut svd = self.svd.borrow_mut();
        let mut out = Diagnostics { singular_values: [f64::NAN; MAX_COLS], len: n, condition_number: f64::NAN };
        // `Ĵ` is finite and of full rank (checked by the fast path), so the
        // decomposition cannot fail but by non-convergence, reported as NaN.
        if svd.compute_warm(&view).is_ok() {
            let sv = svd.singular_values();
            out.len = sv.len();
            out.singular_values[..sv.len()].copy_from_slice(sv);
            out.condition_number = svd.condition_number();
        }
        out
    }
}

impl ServoOutput {
    /// The command `u`: the camera screw for a free camera, `q̇` for a
    /// robot mounting, followed by one entry per extra control column of
    /// the task ([`Task::set_extra_columns`]; for a zoom, `ḟ`).
    pub fn command(&self) -> &[f64] {
        &self.command
    }
    /// The camera screw `v_c = M u` (camera frame; for eye-to-hand the
    /// camera's screw relative to the end-effector-carried target).
    pub fn velocity(&self) -> &Screw {
        &self.velocity
    }
    /// The gain `λ` used this iteration.
    pub fn gain(&self) -> f64 {
        self.gain
    }
    /// `‖e‖`.
    pub fn error_norm(&self) -> f64 {
        self.error_norm
    }
    /// Rank of `Ĵ` (relative threshold of the inverse method).
    pub fn rank(&self) -> usize {
        self.rank
    }
    /// Singular values of `Ĵ`, decreasing (`min(k, n)` of them). After an
    /// iteration on the fast path (normal equations) they are computed at
    /// the first call, by a warm-started SVD (NaN only if it fails to
    /// converge).
    pub fn singular_values(&self) -> &[f64] {
        match self.deferred.get() {
            Some(d) => &d.singular_values[..d.len],
            None => &self.singular_values,
        }
    }
    /// `σ_max / σ_min` of `Ĵ` (`+∞` when singular); computed at the first
    /// call after a fast-path iteration, as
    /// [`singular_values`](Self::singular_values).
    pub fn condition_number(&self) -> f64 {
        match self.deferred.get() {
            Some(d) => d.condition_number,
            None => self.condition_number,
        }
    }
    /// True when the iteration solved the normal equations (the fast,
    /// exact path of a well-conditioned, full-rank `Ĵ`) rather than the
    /// SVD.
    pub fn fast_path(&self) -> bool {
        self.deferred.active
    }
    /// Fraction `‖U_r U_rᵀ e‖ / ‖e‖` of the error the law can act on.
    /// After a fast-path iteration it is computed at the first call (as
    /// `‖Ĵ Ĵ⁺ e‖ / ‖e‖`, the same value).
    pub fn range_fraction(&self) -> f64 {
        self.deferred.range_fraction().unwrap_or(self.range_fraction)
    }
    /// True when `e ≠ 0` but `Ĵ⁺ e ≈ 0`: a local minimum (or a
    /// singularity that stops the camera), reported rather than silent:
    /// `‖e‖` above the servo's error tolerance and the
    /// [`range_fraction`](Self::range_fraction) below its local-minimum
    /// tolerance.
    pub fn local_minimum(&self) -> bool {
        self.error_norm > self.error_tolerance && self.range_fraction() < self.local_minimum_tolerance
    }
    /// Factor applied by the saturation (1 when not saturated).
    pub fn saturation_scale(&self) -> f64 {
        self.saturation_scale
    }
    /// Weight `exp(−μ(t − t_s))` of the continuity term (0 when none).
    pub fn transition_weight(&self) -> f64 {
        self.transition_weight
    }
    /// Cost `h_s` of the secondary task, when there is one.
    pub fn secondary_cost(&self) -> Option<f64> {
        self.secondary_cost
    }
}

/// The control law of seed 000 ("Control law", "In practice", "Target
/// tracking") for one visual [`Task`]:
///
/// ```text
/// u = −λ Ĵ⁺ e − Ĵ⁺ ∂ê/∂t − (I − Ĵ⁺Ĵ)(λ g_s + ∂g_s/∂t),     Ĵ = L̂ M,
/// ```
///
/// (`Ĵ = [L̂ M | E]` when the task has extra control columns `E`, see
/// [`Task::set_extra_columns`]; the fast path is then not taken)
///
/// with `∂ê/∂t` the sum of the known target motion, the integral term and
/// the Kalman estimate (whichever are configured), `M` the mounting map,
/// then the continuity term and the saturation. One iteration performs no
/// heap allocation once the buffers have the task's size.
///
/// Never lets NaN through: non-finite `e` or `L̂` are errors, a singular
/// `L̂` is handled by the rank-thresholded inverse (the dropped directions
/// get no motion) and reported, together with local minima.
#[derive(Debug, Clone)]
pub struct Servo {
    config: ServoConfig,
    map: ControlMap,
    svd: JacobiSvd,
    normal: NormalEquations,
    fast_path_enabled: bool,
    l_hat: DMatrix<f64>,
    j: DMatrix<f64>,
    proj: DMatrix<f64>,
    u1: Vec<f64>,
    uff: Vec<f64>,
    u: Vec<f64>,
    g: Vec<f64>,
    dg: Vec<f64>,
    rate: Vec<f64>,
    meas: Vec<f64>,
    known: Vec<f64>,
    known_dim: Option<usize>,
    integral: IntegralTerm,
    filter: Option<TargetMotionFilter>,
    prev_e: Vec<f64>,
    prev_dim: Option<usize>,
    measured: Vec<f64>,
    measured_set: bool,
    transition: Transition,
    output: ServoOutput,
}

impl Servo {
    /// A builder with the defaults.
    pub fn builder() -> ServoBuilder {
        ServoBuilder::default()
    }

    /// A servo from a validated configuration.
    pub fn new(config: ServoConfig) -> Result<Self> {
        config.validate()?;
        let filter = match &config.target_motion {
            TargetMotion::Estimated(k) => Some(TargetMotionFilter::new(*k)?),
            _ => None,
        };
        Ok(Self {
            map: ControlMap::new(config.mounting),
            transition: Transition::new(config.continuity, config.period.unwrap_or(0.0)),
            svd: JacobiSvd::with_capacity(8, 6),
            normal: NormalEquations::default(),
            fast_path_enabled: true,
            l_hat: DMatrix::zeros(8, 6),
            j: DMatrix::zeros(8, 6),
            proj: DMatrix::zeros(0, 0),
            u1: Vec::new(),
            uff: Vec::new(),
            u: Vec::new(),
            g: Vec::new(),
            dg: Vec::new(),
            rate: Vec::new(),
            meas: Vec::new(),
            known: Vec::new(),
            known_dim: None,
            integral: IntegralTerm::default(),
            filter,
            prev_e: Vec::new(),
            prev_dim: None,
            measured: Vec::new(),
            measured_set: false,
            output: ServoOutput::default(),
            config,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ServoConfig {
        &self.config
    }

    /// Sets the robot kinematics for a robot mounting: `twist = c_V_e`
    /// and `jacobian = e_J_e` (eye-in-hand) or `twist = c_V_f` and
    /// `jacobian = f_J_e` (eye-to-hand), `6 x n`. Call whenever the robot
    /// moved.
    ///
    /// Errors: wrong sizes, non-finite entries, or a free-camera servo.
    pub fn set_robot_jacobian<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
        &mut self,
        twist: &Matrix6<f64>,
        jacobian: &Matrix<f64, R, C, S>,
    ) -> Result<()> {
        self.map.set(twist, jacobian)
    }

    /// Sets the known target motion `∂ê/∂t` (`k` values, units of `e` per
    /// second) used with [`TargetMotion::Known`].
    pub fn set_target_motion(&mut self, de_dt: &[f64]) -> Result<()> {
        super::tracking::store_finite("target motion", de_dt, &mut self.known)?;
        self.known_dim = Some(de_dt.len());
        Ok(())
    }

    /// Sets the measured command `u` actually executed during the last
    /// period (`n` values, extra control variables included), for the
    /// target-motion estimate; without it the
    /// last computed command is assumed to have been executed.
    pub fn set_measured_velocity(&mut self, u: &[f64]) -> Result<()> {
        super::tracking::store_finite("measured velocity", u, &mut self.measured)?;
        self.measured_set = true;
        Ok(())
    }

    /// Requests a continuous switch at the next iteration (call when the
    /// task changed: features added or removed). No effect without
    /// [`ServoConfig::continuity`].
    pub fn notify_switch(&mut self) {
        self.transition.switch();
    }

    /// Tells the servo the scale `s ∈ [0, 1]` the actuator applied to the
    /// last command (a robot's own speed limits; 1 when it ran the command
    /// as given). With [`ServoConfig::anti_windup`], `s < 1` takes back the
    /// integral update of that iteration, bit for bit, as the servo's own
    /// saturation does; otherwise nothing happens.
    ///
    /// Errors: `s` outside `[0, 1]` or not finite.
    pub fn report_applied_scale(&mut self, s: f64) -> Result<()> {
        if super::integral::saturated(s)? && self.config.anti_windup {
            self.integral.undo();
        }
        Ok(())
    }

    /// Resets the integral term, the target-motion estimate and the last
    /// command; with continuity, the next iteration starts from rest.
    pub fn reset(&mut self) {
        self.integral.reset();
        self.prev_dim = None;
        self.measured_set = false;
        if let Some(f) = &mut self.filter {
            f.reset();
        }
        self.transition.restart();
    }

    /// The current estimate of the target motion `∂ê/∂t` (empty when not
    /// estimated or not yet available).
    pub fn target_motion_estimate(&self) -> &[f64] {
        self.filter.as_ref().map_or(&[], |f| f.estimate())
    }

    /// Enables (the default) or disables the fast path: with it, a
    /// pseudo-inverse law without secondary task or target-motion estimate
    /// whose `Ĵ` (`n ≤ 6` columns, `n ≤ k ≤ 12` rows) is well conditioned
    /// (`κ(ĴS)² ≤ 1e6` for the column-equilibrated `ĴS`, full rank for the
    /// threshold) solves the normal equations by Cholesky instead of an SVD.
    /// Both give the same command to rounding (test
    /// `fast_path_equals_svd_path_on_random_well_conditioned_tasks`);
    /// disabling it gives the SVD path's bits.
    pub fn set_fast_path(&mut self, enabled: bool) {
        self.fast_path_enabled = enabled;
    }

    /// The output of the last iteration.
    pub fn output(&self) -> &ServoOutput {
        &self.output
    }

    /// One iteration for the primary task only.
    pub fn compute(&mut self, task: &Task) -> Result<&ServoOutput> {
        self.iterate(task, None)
    }

    /// One iteration with a secondary task projected onto the null space
    /// of the primary one (its [`SecondaryTask::dim`] must be the number
    /// of control variables).
    pub fn compute_with_secondary(&mut self, task: &Task, secondary: &dyn SecondaryTask) -> Result<&ServoOutput> {
        self.iterate(task, Some(secondary))
    }

    /// Fills the dynamic `L̂` and `Ĵ = [L̂ M | E]` (`k x 6`, `k x (n + m)`,
    /// `E` the task's `m` extra control columns).
    fn fill_dense(&mut self, task: &Task, k: usize, n: usize) -> Result<()> {
        let m = task.extra_column_count();
        ensure_capacity(&mut self.l_hat, k, 6);
        ensure_capacity(&mut self.j, k, n + m);
        write_l_hat(task, self.config.interaction, self.l_hat.view_mut((0, 0), (k, 6)))?;
        self.map.jacobian(self.l_hat.view((0, 0), (k, 6)), self.j.view_mut((0, 0), (k, n)));
        write_extra(task, self.j.view_mut((0, 0), (k, n + m)), n);
        Ok(())
    }

    fn iterate(&mut self, task: &Task, secondary: Option<&dyn SecondaryTask>) -> Result<&ServoOutput> {
        let k = task.dim();
        if k == 0 {
            return Err(empty_task());
        }
        let n_map = self.map.dim()?;
        // Control variables: the map's, then the task's extra columns.
        let n = n_map + task.extra_column_count();
        let e = task.error();
        crate::error::ensure_finite("task error", e)?;
        let inverse = self.config.inverse;
        let threshold = inverse.rank_threshold();
        let choice = self.config.interaction;
        let eligible = self.fast_path_enabled
            && matches!(inverse, InverseMethod::PseudoInverse { .. })
            && secondary.is_none()
            && self.filter.is_none()
            && n == n_map
            && NormalEquations::fits(k, n);
        // A free camera with L̂ from the task's own matrices: Ĵ = L̂ is read
        // straight from the task's columns into the fast path's buffer; the
        // dynamic L̂ and Ĵ are filled only if the SVD path is needed.
        let direct = eligible
            && self.map.mounting == Mounting::FreeCamera
            && matches!(choice, InteractionChoice::Current | InteractionChoice::Desired | InteractionChoice::Mean);
        let mut dense = false;
        if direct {
            load_direct(&mut self.normal, task, choice)?;
        } else {
            self.fill_dense(task, k, n_map)?;
            dense = true;
            if eligible {
                let j = &self.j;
                self.normal.load(k, n, |r, c| j[(r, c)]);
            }
        }
        let fast = eligible && self.normal.factor(threshold);
        if !fast {
            if !dense {
                self.fill_dense(task, k, n_map)?;
            }
            self.svd.compute(&self.j.view((0, 0), (k, n)))?;
        }
        for b in [&mut self.u1, &mut self.uff, &mut self.u, &mut self.g, &mut self.dg] {
            if b.len() != n {
                b.resize(n, 0.0);
            }
        }
        for b in [&mut self.rate, &mut self.meas] {
            if b.len() < k {
                b.resize(k, 0.0);
            }
        }

        // Target-motion measurement ∂ê/∂t = (e_k − e_{k−1})/Δt − Ĵ u_{k−1}.
        if let (Some(filter), Some(dt)) = (&mut self.filter, self.config.period) {
            let prev_u = if self.measured_set {
                Some(&self.measured)
            } else if self.transition.has_previous {
                Some(&self.transition.previous)
            } else {
                None
            };
            match (self.prev_dim, prev_u) {
                (Some(pk), Some(pu)) if pk == k && pu.len() == n => {
                    self.svd.apply(pu, &mut self.meas[..k]);
                    for (i, (m, (now, before))) in self.meas[..k].iter_mut().zip(e.iter().zip(&self.prev_e)).enumerate()
                    {
                        *m = task.wrapped_difference(i, *now, *before) / dt - *m;
                    }
                    filter.update(&self.meas[..k]);
                }
                (Some(pk), _) if pk != k => filter.reset(),
                _ => {}
            }
        }
        self.measured_set = false;

        // ∂ê/∂t = known + integral + estimate.
        let rate = &mut self.rate[..k];
        rate.fill(0.0);
        let mut has_rate = false;
        if self.config.target_motion == TargetMotion::Known {
            match self.known_dim {
                Some(d) if d == k => {
                    for (r, x) in rate.iter_mut().zip(&self.known) {
                        *r += x;
                    }
                    has_rate = true;
                }
                _ => {
                    return Err(Error::DimensionMismatch {
                        what: "known target motion (set_target_motion)",
                        expected: k,
                        got: self.known_dim.unwrap_or(0),
                    });
                }
            }
        }
        if self.config.integral.is_some() {
            for (r, x) in rate.iter_mut().zip(self.integral.current(k)) {
                *r += x;
            }
            has_rate = true;
        }
        if let Some(f) = &self.filter {
            let est = f.estimate();
            if est.len() == k {
                for (r, x) in rate.iter_mut().zip(est) {
                    *r += x;
                }
                has_rate = true;
            }
        }

        // Primary law.
        if fast {
            self.normal.solve(e, &mut self.u1);
        } else {
            self.svd.solve(inverse, e, &mut self.u1);
        }
        let x = self.u1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let lambda = self.config.gain.value(x);
        if has_rate && fast {
            self.normal.solve(&self.rate[..k], &mut self.uff);
        } else if has_rate {
            self.svd.solve(inverse, &self.rate[..k], &mut self.uff);
        } else {
            self.uff.fill(0.0);
        }
        for i in 0..n {
            self.u[i] = -lambda * self.u1[i] - self.uff[i];
        }

        // Secondary task in Ker Ĵ.
        let secondary_cost = match secondary {
            None => None,
            Some(sec) => {
                if self.proj.shape() != (n, n) {
                    self.proj = DMatrix::zeros(n, n);
                }
                self.proj.fill_with_identity();
                self.svd.subtract_range_projector(threshold, &mut self.proj);
                Some(apply_secondary(sec, lambda, &self.proj, &mut self.g, &mut self.dg, &mut self.u)?)
            }
        };

        let (velocity, scale, transition_weight) =
            finish_command(&mut self.transition, &self.map, self.config.saturation.as_ref(), &mut self.u)?;

        // State for the next iteration (anti-windup: the integral is held
        // while saturated).
        if let Some(mu) = self.config.integral {
            self.integral.update(mu, e, self.config.anti_windup && scale < 1.0);
        }
        if self.prev_e.len() < k {
            self.prev_e.resize(k, 0.0);
        }
        self.prev_e[..k].copy_from_slice(e);
        self.prev_dim = Some(k);

        let error_norm = task.error_norm();
        // On the fast path the range fraction is computed on request.
        let range_fraction = if fast { f64::NAN } else { self.svd.range_fraction(threshold, e) };
        let out = &mut self.output;
        if out.command.len() != n {
            out.command.resize(n, 0.0);
        }
        out.command.copy_from_slice(&self.u);
        out.velocity = velocity;
        out.gain = lambda;
        out.error_norm = error_norm;
        if fast {
            out.rank = n;
            out.deferred.normal.copy_matrix_from(&self.normal);
            out.deferred.activate(e, &self.u1);
        } else {
            out.deferred.active = false;
            out.rank = self.svd.rank(threshold);
            let sv = self.svd.singular_values();
            if out.singular_values.len() != sv.len() {
                out.singular_values.resize(sv.len(), 0.0);
            }
            out.singular_values.copy_from_slice(sv);
            out.condition_number = self.svd.condition_number();
        }
        out.range_fraction = range_fraction;
        out.error_tolerance = self.config.error_tolerance;
        out.local_minimum_tolerance = self.config.local_minimum_tolerance;
        out.saturation_scale = scale;
        out.transition_weight = transition_weight;
        out.secondary_cost = secondary_cost;
        Ok(&self.output)
    }
}

/// Loads `Ĵ = L̂` of a free camera (`k x 6`) into the fast path's buffer
/// from the task's column-major `L_s` and `L_s*`: the same entries (and,
/// for `Mean`, the same `½ (L_s + L_s*)`) as
/// [`write_l_hat`](super::interaction::write_l_hat), with its errors.
fn load_direct(normal: &mut NormalEquations, task: &Task, choice: InteractionChoice) -> Result<()> {
    let k = task.dim();
    if choice != InteractionChoice::Current && !task.has_desired_interaction() {
        return Err(Error::DesiredInteractionUnknown);
    }
    let rows = normal.rows_mut(k, 6);
    for c in 0..6 {
        let l = task.interaction_column(c);
        let ls = task.desired_interaction_column(c);
        match choice {
            InteractionChoice::Current => rows.iter_mut().zip(l).for_each(|(row, x)| row[c] = *x),
            InteractionChoice::Desired => rows.iter_mut().zip(ls).for_each(|(row, x)| row[c] = *x),
            _ => rows.iter_mut().zip(l.iter().zip(ls)).for_each(|(row, (x, y))| row[c] = 0.5 * (x + y)),
        }
    }
    Ok(())
}

#[cfg(test)]
#[path = "servo_tests.rs"]
mod tests;
