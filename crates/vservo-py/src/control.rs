//! `vservo.Task` and `vservo.Servo`: the task function `e = s − s*` with
//! its interaction matrices, the control law `v = −λ Ĵ⁺ e (− Ĵ⁺ ∂ê/∂t)`
//! with every interaction choice, inverse, gain and secondary task, and
//! `Servo.step_points`, features and law of an IBVS on points in one call.

use crate::arrays::{matrix, out1, out2, scalar, vector};
use crate::errors::{Kind, core, err};
use crate::features::PyFeature;
use crate::geometry::PyPose;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use std::sync::Mutex;
use vservo_core::control::{
    AxialTrajectory, Gain, InteractionChoice, InverseMethod, JointLimitAvoidance, Mounting, Saturation, SecondaryTask,
    Selection, Servo, ServoConfig, TargetMotion, Task,
};
use vservo_core::feature::PointFeature;

/// The visual task (seed 000): stacked features `s` (k), desired values
/// `s*`, error `e = s − s*` (angles wrapped), `L_s` and `L_s*` (k, 6).
/// Call `clear()` then `push(...)` each iteration.
#[pyclass(name = "Task", module = "vservo")]
pub struct PyTask(pub Task);

fn selection(select: Option<Vec<usize>>, dim: usize) -> PyResult<Selection> {
    match select {
        None => Ok(Selection::all()),
        Some(idx) => {
            if let Some(&bad) = idx.iter().find(|&&i| i >= dim) {
                return Err(err(Kind::Shape, format!("select: component {bad} out of range for a feature of {dim}")));
            }
            Ok(Selection::only(&idx))
        }
    }
}

#[pymethods]
impl PyTask {
    /// An empty task.
    #[new]
    fn new() -> Self {
        Self(Task::with_capacity(16))
    }

    /// Removes every feature (and a supplied `L`); buffers are kept.
    fn clear(&mut self) {
        self.0.clear();
    }

    /// Appends `current` with its desired value: a `Feature` of the same
    /// family (then `L_s*` is known) or an array of `current.dim` values.
    /// `select` lists the components kept (all by default).
    #[pyo3(signature = (current, desired, select = None))]
    fn push(
        &mut self,
        current: PyRef<'_, PyFeature>,
        desired: &Bound<'_, PyAny>,
        select: Option<Vec<usize>>,
    ) -> PyResult<()> {
        let sel = selection(select, current.inner.dim())?;
        match desired.cast::<PyFeature>() {
            Ok(d) => self.0.push(&*current.inner, &*d.get().inner, sel),
            Err(_) => self.0.push_values(&*current.inner, &vector(desired, "desired")?, sel),
        }
        .map_err(core)
    }

    /// Supplies `L̂` (k, 6) for `interaction="supplied"`.
    fn set_interaction(&mut self, l: &Bound<'_, PyAny>) -> PyResult<()> {
        let (_, d) = matrix(l, Some(self.0.dim()), 6, "L")?;
        self.0.set_supplied_interaction(&nalgebra::DMatrix::from_row_slice(self.0.dim(), 6, &d)).map_err(core)
    }

    /// Number of rows `k`.
    #[getter]
    fn dim(&self) -> usize {
        self.0.dim()
    }
    /// `s`, shape (k,).
    #[getter]
    fn s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.0.values())
    }
    /// `s*`, shape (k,).
    #[getter]
    fn s_star<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.0.desired_values())
    }
    /// `e = s − s*`, shape (k,).
    #[getter]
    fn error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.0.error())
    }
    /// `‖e‖`.
    #[getter]
    fn error_norm(&self) -> f64 {
        self.0.error_norm()
    }
    /// Component names, task order.
    #[getter]
    fn names(&self) -> Vec<String> {
        (0..self.0.dim()).map(|i| self.0.component_label(i).to_string()).collect()
    }
    /// `L_s`, shape (k, 6).
    #[getter(L)]
    fn l<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::arrays::out_matrix(py, &self.0.interaction())
    }
    /// `L_s*`, shape (k, 6); `ControlError` when a row was pushed with
    /// desired values only.
    #[getter(L_star)]
    fn l_star<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::arrays::out_matrix(py, &self.0.desired_interaction().map_err(core)?)
    }
}

/// Trajectory following along the optical axis at `v_z` (m/s): a
/// secondary task (seed 000, "Example of secondary tasks").
#[pyclass(name = "AxialTrajectory", module = "vservo")]
pub struct PyAxial(AxialTrajectory);

#[pymethods]
impl PyAxial {
    /// AxialTrajectory(v_z).
    #[new]
    fn new(v_z: f64) -> PyResult<Self> {
        Ok(Self(AxialTrajectory::new(v_z).map_err(core)?))
    }
    /// Advances the reference by the applied screw over `dt` s.
    fn advance(&mut self, applied: &Bound<'_, PyAny>, dt: f64) -> PyResult<()> {
        let v = crate::geometry::screw(applied, "applied")?;
        self.0.advance(&v, scalar(dt, "dt")?);
        Ok(())
    }
    /// The cost `h_s`.
    #[getter]
    fn cost(&self) -> f64 {
        self.0.cost()
    }
}

/// Joint-limit avoidance (Marchand & Hager; Chaumette & Marchand 2001) as
/// a secondary task on `n` joints with limits `q_min`, `q_max`, activation
/// fraction `rho` and gain `beta`. Set the joints with `set_joints(q)`.
#[pyclass(name = "JointLimitAvoidance", module = "vservo")]
pub struct PyJointLimits(JointLimitAvoidance);

#[pymethods]
impl PyJointLimits {
    /// JointLimitAvoidance(q_min, q_max, rho=0.1, beta=1.0).
    #[new]
    #[pyo3(signature = (q_min, q_max, rho = 0.1, beta = 1.0))]
    fn new(q_min: &Bound<'_, PyAny>, q_max: &Bound<'_, PyAny>, rho: f64, beta: f64) -> PyResult<Self> {
        let (lo, hi) = (vector(q_min, "q_min")?, vector(q_max, "q_max")?);
        Ok(Self(JointLimitAvoidance::new(&lo, &hi, rho, beta).map_err(core)?))
    }
    /// Current joint positions (n,).
    fn set_joints(&mut self, q: &Bound<'_, PyAny>) -> PyResult<()> {
        self.0.set_joints(&vector(q, "q")?).map_err(core)
    }
    /// The cost `h_s`.
    #[getter]
    fn cost(&self) -> f64 {
        self.0.cost()
    }
}

/// The control law (seed 000): `v = −λ Ĵ⁺ e` with `Ĵ = L̂` for a free
/// camera (or `L̂ c_V_e e_J_e` for a robot), plus the optional target-motion,
/// integral, continuity and secondary-task terms.
#[pyclass(name = "Servo", module = "vservo", frozen)]
pub struct PyServo {
    inner: Mutex<Inner>,
}

/// The law and the task reused by `step_points` (behind a mutex: the law
/// keeps lazily computed diagnostics in cells, so it is not `Sync`).
struct Inner {
    servo: Servo,
    points: Task,
}

impl PyServo {
    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, Inner>> {
        self.inner.lock().map_err(|_| err(Kind::Control, "servo state poisoned by an earlier failure"))
    }
}

fn gain(obj: &Bound<'_, PyAny>) -> PyResult<Gain> {
    if let Ok(l) = obj.extract::<f64>() {
        return Ok(Gain::Constant(scalar(l, "gain")?));
    }
    let v = vector(obj, "gain")?;
    match v[..] {
        [a, b, c] => Gain::adaptive(a, b, c).map_err(core),
        _ => Err(err(Kind::Input, "gain: a number λ or (λ(0), λ(∞), λ'(0)) for the adaptive gain")),
    }
}

#[pymethods]
impl PyServo {
    /// Servo(gain=0.5, interaction="current", inverse="pinv",
    /// rank_threshold=1e-6, damping=None, saturation=None,
    /// mounting="free", integral=None, anti_windup=False,
    /// target_motion="static", period=None, continuity=None).
    ///
    /// * gain: λ (1/s), or `(λ0, λ∞, λ'0)` for the adaptive gain
    ///   `λ(x) = (λ0 − λ∞) exp(−λ'0 x / (λ0 − λ∞)) + λ∞` with
    ///   `x = ‖L̂⁺e‖∞` (ViSP's `vpAdaptiveGain`).
    /// * interaction: `"current"` (`L_s`), `"desired"` (`L_s*`), `"mean"`
    ///   (`(L_s + L_s*)/2`) or `"supplied"` (`Task.set_interaction`).
    /// * inverse: `"pinv"` (SVD pseudo-inverse with relative
    ///   `rank_threshold`), `"dls"` (damped least squares with `damping`
    ///   μ) or `"transpose"`.
    /// * saturation: `(max_linear m/s, max_angular rad/s)`: the whole
    ///   command is scaled down to respect both.
    /// * mounting: `"free"` (the command is the camera screw),
    ///   `"eye_in_hand"` or `"eye_to_hand"` (joint velocities; call
    ///   `set_robot_jacobian`).
    /// * integral μ: PI term; anti_windup: hold it while the command is
    ///   saturated (by `saturation`, or by the robot: `report_applied_scale`);
    ///   target_motion `"known"`
    ///   (`set_target_motion`) or `"static"`; period Δt (s); continuity μ (1/s).
    #[new]
    #[pyo3(signature = (gain = None, interaction = "current", inverse = "pinv", rank_threshold = None, damping = None,
        saturation = None, mounting = "free", integral = None, anti_windup = false, target_motion = "static", period = None,
        continuity = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        gain: Option<&Bound<'_, PyAny>>,
        interaction: &str,
        inverse: &str,
        rank_threshold: Option<f64>,
        damping: Option<f64>,
        saturation: Option<(f64, f64)>,
        mounting: &str,
        integral: Option<f64>,
        anti_windup: bool,
        target_motion: &str,
        period: Option<f64>,
        continuity: Option<f64>,
    ) -> PyResult<Self> {
        let interaction = match interaction {
            "current" => InteractionChoice::Current,
            "desired" => InteractionChoice::Desired,
            "mean" => InteractionChoice::Mean,
            "supplied" => InteractionChoice::Supplied,
            _ => {
                return Err(err(
                    Kind::Input,
                    format!("interaction: expected current, desired, mean or supplied, got {interaction:?}"),
                ));
            }
        };
        let inverse = match (inverse, damping) {
            ("pinv", None) => InverseMethod::PseudoInverse {
                threshold: rank_threshold.unwrap_or(vservo_core::control::DEFAULT_RANK_THRESHOLD),
            },
            ("dls", Some(mu)) if rank_threshold.is_none() => InverseMethod::DampedLeastSquares { mu },
            ("dls", None) => return Err(err(Kind::Input, "inverse='dls' needs damping=μ")),
            ("transpose", None) if rank_threshold.is_none() => InverseMethod::Transpose,
            ("pinv" | "transpose", Some(_)) => return Err(err(Kind::Input, "damping is only for inverse='dls'")),
            ("dls" | "transpose", _) => return Err(err(Kind::Input, "rank_threshold is only for inverse='pinv'")),
            _ => return Err(err(Kind::Input, format!("inverse: expected pinv, dls or transpose, got {inverse:?}"))),
        };
        let mounting = match mounting {
            "free" => Mounting::FreeCamera,
            "eye_in_hand" => Mounting::EyeInHand,
            "eye_to_hand" => Mounting::EyeToHand,
            _ => {
                return Err(err(
                    Kind::Input,
                    format!("mounting: expected free, eye_in_hand or eye_to_hand, got {mounting:?}"),
                ));
            }
        };
        let target_motion = match target_motion {
            "static" => TargetMotion::Static,
            "known" => TargetMotion::Known,
            _ => {
                return Err(err(
                    Kind::Input,
                    format!("target_motion: expected static or known, got {target_motion:?}"),
                ));
            }
        };
        let config = ServoConfig {
            interaction,
            inverse,
            gain: gain.map(self::gain).transpose()?.unwrap_or_default(),
            saturation: saturation.map(|(l, a)| Saturation::screw(l, a)),
            mounting,
            integral,
            anti_windup,
            target_motion,
            period,
            continuity,
            ..ServoConfig::default()
        };
        Ok(Self {
            inner: Mutex::new(Inner { servo: Servo::new(config).map_err(core)?, points: Task::with_capacity(16) }),
        })
    }

    /// The command for `task`: the camera screw `(v, ω)` (6,) (m/s, rad/s,
    /// camera frame) for a free camera, the joint velocities (n,) for a
    /// robot. `secondary` is an `AxialTrajectory` or a
    /// `JointLimitAvoidance` projected in the null space of the task.
    #[pyo3(signature = (task, secondary = None))]
    fn compute<'py>(
        &self,
        py: Python<'py>,
        task: PyRef<'_, PyTask>,
        secondary: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut guard = self.lock()?;
        let servo = &mut guard.servo;
        let out = match secondary {
            None => servo.compute(&task.0),
            Some(obj) => {
                if let Ok(a) = obj.cast::<PyAxial>() {
                    let a = a.borrow();
                    servo.compute_with_secondary(&task.0, &a.0 as &dyn SecondaryTask)
                } else if let Ok(j) = obj.cast::<PyJointLimits>() {
                    let j = j.borrow();
                    servo.compute_with_secondary(&task.0, &j.0 as &dyn SecondaryTask)
                } else {
                    return Err(err(Kind::Input, "secondary: expected an AxialTrajectory or a JointLimitAvoidance"));
                }
            }
        }
        .map_err(core)?;
        Ok(out1(py, out.command()))
    }

    /// IBVS on points in one call (features + law, nothing allocated on
    /// the Rust side): current points `xy` (N, 2, normalised), their depths
    /// `z` (N,), desired points `xy_star` (N, 2) and, for
    /// `interaction="desired"`/`"mean"`, desired depths `z_star` (N,).
    /// Returns the command (6,) as `compute`.
    #[pyo3(signature = (xy, z, xy_star, z_star = None))]
    fn step_points<'py>(
        &self,
        py: Python<'py>,
        xy: PyArrayLike2<'py, f64, AllowTypeChange>,
        z: PyArrayLike1<'py, f64, AllowTypeChange>,
        xy_star: PyArrayLike2<'py, f64, AllowTypeChange>,
        z_star: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (xy, z, xs) = (xy.as_array(), z.as_array(), xy_star.as_array());
        let n = xy.nrows();
        if xy.ncols() != 2 || xs.dim() != (n, 2) || z.len() != n {
            return Err(err(
                Kind::Shape,
                format!(
                    "step_points: xy and xy_star must be (N, 2) and z (N,), got {:?}, {:?}, {:?}",
                    xy.dim(),
                    xs.dim(),
                    z.len()
                ),
            ));
        }
        let zs = z_star.as_ref().map(|a| a.as_array());
        if zs.as_ref().is_some_and(|a| a.len() != n) {
            return Err(err(Kind::Shape, "step_points: z_star must have N values"));
        }
        let mut guard = self.lock()?;
        let Inner { servo, points: task } = &mut *guard;
        task.clear();
        for i in 0..n {
            let s = PointFeature::new(xy[(i, 0)], xy[(i, 1)], z[i]).map_err(core)?;
            match &zs {
                Some(zs) => {
                    let d = PointFeature::new(xs[(i, 0)], xs[(i, 1)], zs[i]).map_err(core)?;
                    task.push(&s, &d, Selection::all())
                }
                None => task.push_values(&s, &[xs[(i, 0)], xs[(i, 1)]], Selection::all()),
            }
            .map_err(core)?;
        }
        let out = servo.compute(task).map_err(core)?;
        Ok(out1(py, out.command()))
    }

    /// The robot kinematics for a robot mounting: `twist` (6, 6) `c_V_e`
    /// and `jacobian` (6, n) `e_J_e` (eye-in-hand), or `c_V_f` and `f_J_e`
    /// (eye-to-hand).
    fn set_robot_jacobian(&self, twist: &Bound<'_, PyAny>, jacobian: &Bound<'_, PyAny>) -> PyResult<()> {
        let (_, t) = matrix(twist, Some(6), 6, "twist")?;
        let j: numpy::PyArrayLike2<'_, f64, AllowTypeChange> =
            jacobian.extract().map_err(|_| err(Kind::Shape, "jacobian: expected a (6, n) array"))?;
        let j = j.as_array();
        if j.nrows() != 6 {
            return Err(err(Kind::Shape, format!("jacobian: expected 6 rows, got {}", j.nrows())));
        }
        let jm = nalgebra::DMatrix::from_fn(6, j.ncols(), |r, c| j[(r, c)]);
        let tm = nalgebra::Matrix6::from_row_slice(&t);
        self.lock()?.servo.set_robot_jacobian(&tm, &jm).map_err(core)
    }

    /// The known target motion `∂ê/∂t` (k,) for `target_motion="known"`.
    fn set_target_motion(&self, de_dt: &Bound<'_, PyAny>) -> PyResult<()> {
        self.lock()?.servo.set_target_motion(&vector(de_dt, "de_dt")?).map_err(core)
    }

    /// Tells the servo the scale `s` in [0, 1] the robot applied to the
    /// last command (its own speed limits; 1 when run as given): with
    /// `anti_windup`, `s < 1` takes back that iteration's integral update.
    fn report_applied_scale(&self, s: f64) -> PyResult<()> {
        self.lock()?.servo.report_applied_scale(s).map_err(core)
    }

    /// Forgets the integral, continuity and estimator states.
    fn reset(&self) -> PyResult<()> {
        self.lock()?.servo.reset();
        Ok(())
    }

    /// The last command (6,) or (n,).
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(out1(py, self.lock()?.servo.output().command()))
    }
    /// The gain λ used at the last iteration.
    #[getter]
    fn gain_value(&self) -> PyResult<f64> {
        Ok(self.lock()?.servo.output().gain())
    }
    /// `‖e‖` at the last iteration.
    #[getter]
    fn error_norm(&self) -> PyResult<f64> {
        Ok(self.lock()?.servo.output().error_norm())
    }
    /// Rank of `Ĵ` at the last iteration.
    #[getter]
    fn rank(&self) -> PyResult<usize> {
        Ok(self.lock()?.servo.output().rank())
    }
    /// Condition number of `Ĵ` at the last iteration.
    #[getter]
    fn condition_number(&self) -> PyResult<f64> {
        Ok(self.lock()?.servo.output().condition_number())
    }
    /// Singular values of `Ĵ`, decreasing.
    #[getter]
    fn singular_values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(out1(py, self.lock()?.servo.output().singular_values()))
    }
    /// Whether the last iteration looked like a local minimum (`e` mostly
    /// in the kernel of `Ĵ⁺`).
    #[getter]
    fn local_minimum(&self) -> PyResult<bool> {
        Ok(self.lock()?.servo.output().local_minimum())
    }
    /// The saturation scale applied (1 when not saturated).
    #[getter]
    fn saturation_scale(&self) -> PyResult<f64> {
        Ok(self.lock()?.servo.output().saturation_scale())
    }
}

/// Normalised image points (N, 2) and depths (N,).
pub type ImagePoints<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// The point features' desired and current values for the object points
/// (N, 3) seen from `c_m_o`: `(xy (N, 2), z (N,))`, for `Servo.step_points`.
#[pyfunction]
pub fn project_points<'py>(
    py: Python<'py>,
    c_m_o: PyRef<'_, PyPose>,
    o_points: &Bound<'py, PyAny>,
) -> PyResult<ImagePoints<'py>> {
    let pts = crate::arrays::points3(o_points, "o_points")?;
    let mut xy = Vec::with_capacity(2 * pts.len());
    let mut z = Vec::with_capacity(pts.len());
    for p in &pts {
        let c = c_m_o.0.transform_point(p);
        let m = vservo_core::camera::project_normalized(&c).map_err(core)?;
        xy.extend([m.x, m.y]);
        z.push(c.z);
    }
    Ok((out2(py, pts.len(), 2, xy)?, out1(py, &z)))
}
