//! Extra control columns of a [`Task`]: control variables that do not come
//! from the camera's motion, such as the focal length of a zoom (seed 000,
//! "Image point expressed in pixels — when focal length is an available
//! supplementary dof").
//!
//! With `m` extra variables `w` (for a zoom, `w = ḟ`), the feature rate is
//! `ṡ = L_s v_c + E w`, so for the control `u = (q̇ or v_c, w)` the task
//! Jacobian is
//!
//! ```text
//! Ĵ = [ L̂ M | E ]      (k x (n + m))
//! ```
//!
//! with `M` the mounting map (`6 x n`) and `E` (`k x m`) supplied by the
//! caller each iteration. `E` is the same whatever the choice of `L̂`
//! (current, desired, mean or supplied): it is the caller's model of how
//! the features react to the extra variables, evaluated where the caller
//! chooses (the current image, for the zoom).

use super::Task;
use crate::{Error, Result};
use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut, Dim, Matrix, RawStorage};

impl Task {
    /// Sets `m` extra control columns `E` (`k x m`, `k` = [`dim`](Self::dim)):
    /// entry `(row, col)` is `fill(row, col)`, the rate of feature row `row`
    /// per unit of extra control variable `col` (for a zoom pixel point,
    /// [`ZoomPixelPointFeature::focal_column`](crate::feature::ZoomPixelPointFeature::focal_column)).
    /// Call after every feature is pushed: a push, [`extend_from`](Self::extend_from)
    /// or [`clear`](Self::clear) removes them. `m = 0` removes them too.
    /// Once the buffer has grown to `k x m`, no allocation.
    ///
    /// [`Servo`](super::Servo) then inverts `Ĵ = [L̂ M | E]` and its
    /// command has `n + m` entries (see the module documentation of
    /// `extra_columns`); a [`PriorityStack`](super::PriorityStack) refuses
    /// such a task.
    ///
    /// Errors: [`Error::EmptyTask`] when no feature was pushed and `m > 0`;
    /// [`Error::NonFinite`] when an entry is not finite (the task then has
    /// no extra column).
    pub fn set_extra_columns(&mut self, m: usize, mut fill: impl FnMut(usize, usize) -> f64) -> Result<()> {
        self.extra_cols = 0;
        if m == 0 {
            return Ok(());
        }
        let k = self.dim();
        if k == 0 {
            return Err(Error::EmptyTask);
        }
        if self.extra.nrows() < k || self.extra.ncols() < m {
            self.extra = DMatrix::zeros(k.max(self.extra.nrows()), m.max(self.extra.ncols()));
        }
        let mut finite = true;
        for c in 0..m {
            for r in 0..k {
                let x = fill(r, c);
                finite &= x.is_finite();
                self.extra[(r, c)] = x;
            }
        }
        if !finite {
            return Err(Error::NonFinite { what: "extra control columns" });
        }
        self.extra_cols = m;
        Ok(())
    }

    /// [`set_extra_columns`](Self::set_extra_columns) from a matrix (`k x m`).
    ///
    /// Errors: [`Error::DimensionMismatch`] unless it has `k` rows; as
    /// `set_extra_columns` otherwise.
    pub fn set_extra_columns_from<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
        &mut self,
        e: &Matrix<f64, R, C, S>,
    ) -> Result<()> {
        if e.nrows() != self.dim() {
            self.extra_cols = 0;
            return Err(Error::DimensionMismatch {
                what: "extra control column rows",
                expected: self.dim(),
                got: e.nrows(),
            });
        }
        self.set_extra_columns(e.ncols(), |r, c| e[(r, c)])
    }

    /// Number `m` of extra control columns (0 when none).
    pub fn extra_column_count(&self) -> usize {
        self.extra_cols
    }

    /// The extra control columns `E` (`k x m`, possibly `k x 0`).
    pub fn extra_columns(&self) -> DMatrixView<'_, f64> {
        if self.extra_cols == 0 {
            return self.extra.view((0, 0), (0, 0));
        }
        self.extra.view((0, 0), (self.dim(), self.extra_cols))
    }
}

/// Writes `E` into the last `m` columns of `j` (`k x (n + m)`).
pub(crate) fn write_extra(task: &Task, mut j: DMatrixViewMut<'_, f64>, n: usize) {
    let e = task.extra_columns();
    for c in 0..e.ncols() {
        for r in 0..e.nrows() {
            j[(r, n + c)] = e[(r, c)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        Pose,
        camera::PinholeCamera,
        control::{
            FreeCamera, InteractionChoice, JointLimitAvoidance, Level, PriorityStack, Saturation, Selection, Servo,
            StackConfig,
        },
        feature::{PixelPointFeature, PointFeature, ZoomPixelPointFeature},
        testing::{Lcg, random_points_in_front, random_pose_facing},
    };
    use nalgebra::Point3;

    const F0: PinholeCamera = PinholeCamera { px: 600.0, py: 600.0, u0: 320.0, v0: 240.0, kud: 0.0, kdu: 0.0 };

    fn camera_at(rho: f64) -> PinholeCamera {
        PinholeCamera { px: F0.px * rho, py: F0.py * rho, ..F0 }
    }

    /// Pushes the four corners of a centred square (side 0.2 m, depth
    /// `c_m_o`) as pixel points seen with the focal factor `rho`, desired
    /// pixels `desired`, and the zoom column `∂(u, v)/∂ρ`.
    fn zoom_task(task: &mut Task, c_m_o: &Pose, rho: f64, desired: &[[f64; 2]; 4]) -> Result<()> {
        task.clear();
        for (p, d) in square().iter().zip(desired) {
            let s = PixelPointFeature::from_object_point(c_m_o, p, &camera_at(rho))?;
            task.push_values(&s, d, Selection::all())?;
        }
        let cols: Vec<_> =
            task.values().chunks(2).flat_map(|uv| [(uv[0] - F0.u0) / rho, (uv[1] - F0.v0) / rho]).collect();
        task.set_extra_columns(1, |r, _| cols[r])
    }

    fn square() -> [Point3<f64>; 4] {
        [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]].map(|[x, y]| Point3::new(x, y, 0.0))
    }

    /// The desired image: the square seen at depth 1 m with the focal
    /// doubled (twice as large as the initial image).
    fn doubled() -> [[f64; 2]; 4] {
        let cd = Pose::from_translation_tu_deg([0.0, 0.0, 1.0], [0.0; 3]);
        square().map(|p| {
            let s = PixelPointFeature::from_object_point(&cd, &p, &camera_at(2.0)).expect("visible");
            [s.u, s.v]
        })
    }

    /// Closed loop, free camera + zoom (7 control variables): a centred
    /// square seen at 1 m, desired twice as large. The error vanishes, the
    /// focal factor grows and the camera moves less along its axis than
    /// the 0.5 m it needs without zoom.
    #[test]
    fn free_camera_plus_zoom_converges() {
        let mut camera = FreeCamera::new(Pose::from_translation_tu_deg([0.0, 0.0, 1.0], [0.0; 3]));
        let (mut rho, dt) = (1.0, 0.04);
        let mut task = Task::with_capacity(8);
        let mut servo = Servo::builder().lambda(1.0).build().expect("valid");
        let desired = doubled();
        for _ in 0..600 {
            zoom_task(&mut task, &camera.c_m_o, rho, &desired).expect("visible");
            let out = servo.compute(&task).expect("ok");
            assert_eq!(out.command().len(), 7);
            assert!(!out.fast_path());
            assert_eq!(out.velocity().as_slice(), &out.command()[..6]);
            rho += out.command()[6] * dt;
            camera.apply(out.velocity(), dt).expect("ok");
        }
        let z = camera.c_m_o.translation.z;
        eprintln!("zoom loop: ‖e‖ = {:.2e} px, ρ = {rho:.4}, Z = {z:.4}", task.error_norm());
        assert!(task.error_norm() < 1e-6, "{}", task.error_norm());
        assert!(rho > 1.1, "ρ = {rho}");
        assert!(z > 0.5 + 0.05, "Z = {z}: the camera moved as much as without zoom");
        // Same image from Z and ρ: ρ / Z = 2 / 1.
        assert!((rho / z - 2.0).abs() < 1e-6);
    }

    /// The zoom column as stored in the task against a central finite
    /// difference of `(u, v)` in the focal factor `ρ` (`px = ρ px0`,
    /// `py = ρ py0`), 100 random intrinsics, poses, points and `ρ`, half
    /// with radial distortion; tolerance 1e-7 relative.
    #[test]
    fn extra_column_matches_finite_difference_at_100_configurations() {
        let mut rng = Lcg::new(71);
        let mut task = Task::new();
        let mut worst: f64 = 0.0;
        for t in 0..100 {
            let base = PinholeCamera::new(
                rng.range(300.0, 1200.0),
                rng.range(300.0, 1200.0),
                rng.range(150.0, 500.0),
                rng.range(100.0, 400.0),
            )
            .expect("valid");
            let kud = if t % 2 == 0 { 0.0 } else { rng.range(-0.2, 0.2) };
            let at = |rho: f64| {
                PinholeCamera { px: base.px * rho, py: base.py * rho, ..base }.with_distortion(kud, -kud).expect("ok")
            };
            let rho = rng.range(0.5, 3.0);
            let c_m_o = random_pose_facing(&mut rng, 0.5, 2.0);
            let o_p = random_points_in_front(&mut rng, &c_m_o, 1, 0.3)[0];
            let s = PixelPointFeature::from_object_point(&c_m_o, &o_p, &at(rho)).expect("visible");
            let zoom = ZoomPixelPointFeature::new(s, rho).expect("valid");
            task.clear();
            task.push_values(&s, &[0.0, 0.0], Selection::all()).expect("ok");
            let col = zoom.focal_column();
            task.set_extra_columns(1, |r, _| col[r]).expect("finite");
            let h = 1e-6 * rho;
            let plus = PixelPointFeature::from_object_point(&c_m_o, &o_p, &at(rho + h)).expect("visible");
            let minus = PixelPointFeature::from_object_point(&c_m_o, &o_p, &at(rho - h)).expect("visible");
            let numeric = [(plus.u - minus.u) / (2.0 * h), (plus.v - minus.v) / (2.0 * h)];
            let e = task.extra_columns();
            let err = ((e[(0, 0)] - numeric[0]).powi(2) + (e[(1, 0)] - numeric[1]).powi(2)).sqrt();
            let scale = numeric[0].hypot(numeric[1]).max(1.0);
            worst = worst.max(err / scale);
            assert!(err <= 1e-7 * scale, "case {t}: {err} vs {scale}");
        }
        eprintln!("zoom column: worst relative error {worst:.2e}");
    }

    /// Wrong rows, NaN and an empty task are typed errors; pushes and
    /// `clear` remove the columns; a priority stack refuses them; a
    /// secondary task must have `n + m` entries.
    #[test]
    fn bad_input_is_typed() {
        let mut task = Task::new();
        assert_eq!(task.set_extra_columns(1, |_, _| 1.0), Err(Error::EmptyTask));
        let p = PointFeature::new(0.1, -0.2, 1.0).expect("valid");
        task.push_values(&p, &[0.0, 0.0], Selection::all()).expect("ok");
        assert!(matches!(
            task.set_extra_columns_from(&DMatrix::<f64>::zeros(3, 1)),
            Err(Error::DimensionMismatch { expected: 2, got: 3, .. })
        ));
        assert!(matches!(task.set_extra_columns(1, |_, _| f64::NAN), Err(Error::NonFinite { .. })));
        assert_eq!(task.extra_column_count(), 0);
        task.set_extra_columns_from(&DMatrix::from_row_slice(2, 1, &[0.5, -0.5])).expect("ok");
        assert_eq!(task.extra_columns().shape(), (2, 1));
        let mut stack = PriorityStack::new(StackConfig::default()).expect("valid");
        assert!(matches!(stack.compute(&[Level::new(&task)]), Err(Error::InvalidParameter { .. })));
        let mut servo = Servo::builder().build().expect("valid");
        let six = JointLimitAvoidance::new(&[0.0; 6], &[1.0; 6], 0.1, 1.0).expect("valid");
        assert!(matches!(servo.compute_with_secondary(&task, &six), Err(Error::DimensionMismatch { .. })));
        let seven = JointLimitAvoidance::new(&[0.0; 7], &[1.0; 7], 0.1, 1.0).expect("valid");
        assert_eq!(servo.compute_with_secondary(&task, &seven).expect("n + m").command().len(), 7);
        task.push_values(&p, &[0.0, 0.0], Selection::all()).expect("ok");
        assert_eq!(task.extra_column_count(), 0);
        task.set_extra_columns(2, |r, c| (r + c) as f64).expect("ok");
        task.clear();
        assert_eq!(task.extra_columns().shape(), (0, 0));
    }

    /// The extra columns are the same for every `L̂` choice; the saturation
    /// scales the whole `n + m` command by one factor; with continuity the
    /// smoothing acts on all `n + m` entries.
    #[test]
    fn choices_saturation_and_continuity_act_on_the_full_command() {
        let c_m_o = Pose::from_translation_tu_deg([0.0, 0.0, 1.0], [0.0; 3]);
        let mut task = Task::new();
        zoom_task(&mut task, &c_m_o, 1.0, &doubled()).expect("visible");
        for choice in [InteractionChoice::Current, InteractionChoice::Desired, InteractionChoice::Mean] {
            let mut t = Task::new();
            let cd = Pose::from_translation_tu_deg([0.0, 0.0, 0.5], [0.0; 3]);
            for p in square() {
                let s = PixelPointFeature::from_object_point(&c_m_o, &p, &F0).expect("visible");
                let d = PixelPointFeature::from_object_point(&cd, &p, &F0).expect("visible");
                t.push(&s, &d, Selection::all()).expect("ok");
            }
            let e = task.extra_columns().clone_owned();
            t.set_extra_columns_from(&e).expect("ok");
            let out = Servo::builder().interaction(choice).build().expect("ok").compute(&t).expect("ok").clone();
            assert_eq!(out.command().len(), 7, "{choice:?}");
            assert!(out.command()[6] > 0.0, "{choice:?}: the zoom must open");
        }
        let free = Servo::builder().lambda(1.0).build().expect("ok").compute(&task).expect("ok").clone();
        let mut sat = Servo::builder().lambda(1.0).saturation(Saturation::screw(1e-3, 1.0)).build().expect("ok");
        let out = sat.compute(&task).expect("ok");
        let s = out.saturation_scale();
        assert!(s < 1.0);
        for (a, b) in out.command().iter().zip(free.command()) {
            assert!((a - s * b).abs() <= 1e-12 * b.abs().max(1.0));
        }
        let mut smooth = Servo::builder().lambda(1.0).continuity(5.0).period(0.04).build().expect("ok");
        let first = smooth.compute(&task).expect("ok");
        // Started from rest: the continuity term cancels the whole command.
        assert!(first.command().iter().all(|x| x.abs() < 1e-12), "{:?}", first.command());
    }
}
