//! The plain data a simulated (or real) run hands to the report: one record
//! per control iteration plus what is constant over the run.
//!
//! Nothing here computes control quantities; the runner fills the records and
//! the report only draws them. Non-finite values (NaN, ±∞) are allowed
//! anywhere and are skipped by the plots.

use vservo_core::ThetaU;
use vservo_sim::runner::Outcome;

/// Names of the six components of a camera velocity screw `(v, ω)`, in the
/// order of the convention of the crate: `vx vy vz` (m/s) then `wx wy wz`
/// (rad/s), camera frame.
pub const VELOCITY_NAMES: [&str; 6] = ["vx", "vy", "vz", "wx", "wy", "wz"];

/// A rigid transform `a_m_b` stored as a translation `a_t_b` (m) and a
/// rotation `θu` (rad) of `a_R_b`, so that `X_a = a_R_b X_b + a_t_b`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PoseRecord {
    /// Translation `a_t_b` (m).
    pub translation: [f64; 3],
    /// Rotation `a_R_b` as the vector `θu` (rad): unit axis times angle.
    pub theta_u: [f64; 3],
}

impl PoseRecord {
    /// A pose from its translation (m) and its `θu` rotation vector (rad).
    pub fn new(translation: [f64; 3], theta_u: [f64; 3]) -> Self {
        Self { translation, theta_u }
    }

    /// `true` when all six numbers are finite.
    pub fn is_finite(&self) -> bool {
        self.translation.iter().chain(&self.theta_u).all(|x| x.is_finite())
    }

    /// The rotation matrix `a_R_b` (row-major: `r[i][j]`), from `θu` by the
    /// Rodrigues formula (seed 000, "Change of frames"; computed by
    /// [`vservo_core::ThetaU::to_rotation`]).
    pub fn rotation(&self) -> [[f64; 3]; 3] {
        let [x, y, z] = self.theta_u;
        let r = ThetaU::new(x, y, z).to_rotation();
        let m = r.matrix();
        let mut out = [[0.0; 3]; 3];
        for (i, row) in out.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = m[(i, j)];
            }
        }
        out
    }

    /// For a camera pose `c_m_o`: the position of the camera centre in the
    /// object frame, `o_t_c = −c_R_oᵀ c_t_o` (m) (the translation of the
    /// inverse transform `o_m_c`).
    pub fn camera_centre_in_object(&self) -> [f64; 3] {
        let r = self.rotation();
        let t = self.translation;
        let mut out = [0.0; 3];
        for (j, o) in out.iter_mut().enumerate() {
            *o = -(r[0][j] * t[0] + r[1][j] * t[1] + r[2][j] * t[2]);
        }
        out
    }

    /// For a camera pose `c_m_o`: the camera's x, y and z axes expressed in
    /// the object frame, i.e. the columns of `o_R_c = c_R_oᵀ` (the rows of
    /// `c_R_o`), each a unit vector: `[x_axis, y_axis, z_axis]`.
    pub fn camera_axes_in_object(&self) -> [[f64; 3]; 3] {
        self.rotation()
    }
}

/// What the runner recorded at one control iteration.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct IterationRecord {
    /// Iteration number (0 for the first control step).
    pub iter: usize,
    /// Time since the start of the run (s).
    pub time: f64,
    /// Norm of the task error `‖e‖`.
    pub e_norm: f64,
    /// The task error `e = C (s − s*)`, one value per component (units of
    /// the features). Its length may change along a run (a lost feature).
    pub e: Vec<f64>,
    /// The current feature vector `s`.
    pub s: Vec<f64>,
    /// The commanded camera velocity screw `(v, ω)` (m/s, rad/s), camera
    /// frame.
    pub v: [f64; 6],
    /// The camera velocity screw actually applied (after robot limits,
    /// saturation, joint mapping), same units and frame as [`Self::v`].
    pub a: [f64; 6],
    /// The camera pose `c_m_o` (object frame seen from the camera).
    pub c_m_o: PoseRecord,
    /// Condition number of the interaction matrix estimate `L̂` used by
    /// the control law, when the runner computed it.
    pub cond_l_hat: Option<f64>,
    /// Smallest eigenvalue (real part) of `L̂⁺ L`, whose positivity gives
    /// local stability (seed 000, "Stability analysis"), when computed.
    pub min_eig_l_hat_pinv_l: Option<f64>,
    /// Image points `(u, v)` in pixels (u to the right, v down), by point
    /// index; `None` for a point that is not seen at this iteration.
    pub image_points: Vec<Option<[f64; 2]>>,
}

/// Everything the report shows about one run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunData {
    /// Short name of the run (scenario name), used in titles.
    pub name: String,
    /// The scenario file that produced the run (TOML text, shown verbatim).
    pub scenario_toml: String,
    /// Control period (s).
    pub dt: f64,
    /// How the run ended (`None` for data that does not come from a run).
    pub outcome: Option<Outcome>,
    /// Extra rows of the summary table (setting name, value): control law,
    /// gain, features, noise...
    pub summary: Vec<(String, String)>,
    /// Names of the error components (e.g. `x1`, `y1`, ...); missing names
    /// are shown as `e0`, `e1`, ...
    pub error_names: Vec<String>,
    /// One record per iteration, in order.
    pub iterations: Vec<IterationRecord>,
    /// Desired image points `(u, v)` in pixels, by point index (`None`: no
    /// desired position for that point).
    pub desired_image_points: Vec<Option<[f64; 2]>>,
    /// Image size `(width, height)` in pixels; `(0, 0)` when unknown.
    pub image_size: (u32, u32),
    /// The desired camera pose `c*_m_o`, when the scenario defines one.
    pub desired_pose: Option<PoseRecord>,
    /// Camera in the loop: the first and last rendered frames and an
    /// animation of the run.
    pub camera: Option<CameraFrames>,
    /// Joint space, for robots with joints: `q` and `q̇` at every
    /// iteration (same order as [`iterations`](Self::iterations)).
    pub joints: Option<JointSeries>,
    /// The camera is fixed (eye-to-hand): no camera velocity or camera
    /// path is drawn for it.
    pub fixed_camera: bool,
    /// With a priority stack, the level of each error component (`0` the
    /// highest); empty for a single task.
    pub error_levels: Vec<usize>,
}

/// The joint positions and velocities of a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointSeries {
    /// Names of the configuration variables (`q0`, ... or the robot's own,
    /// e.g. `x, y, θ, pan` for a unicycle), with their unit.
    pub q_names: Vec<String>,
    /// Names of the joint velocities (one per robot input).
    pub q_dot_names: Vec<String>,
    /// `q` at each iteration, before the motion (rad or m).
    pub q: Vec<Vec<f64>>,
    /// `q̇` applied during each step (rad/s or m/s).
    pub q_dot: Vec<Vec<f64>>,
}

/// The frames of a camera-in-the-loop run, as the PNG files the report
/// embeds and writes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CameraFrames {
    /// The first frame with the tracked features overlaid (PNG).
    pub first_png: Vec<u8>,
    /// Its iteration.
    pub first_iteration: usize,
    /// The last frame with the tracked features overlaid (PNG).
    pub last_png: Vec<u8>,
    /// Its iteration.
    pub last_iteration: usize,
    /// Size `(width, height)` of the two frames (pixels).
    pub frame_size: (u32, u32),
    /// The animation of the run (animated PNG).
    pub animation_png: Vec<u8>,
    /// Size of the animation's frames (pixels).
    pub animation_size: (u32, u32),
    /// Number of frames of the animation.
    pub animation_frames: usize,
    /// What the overlay shows, in words (legend of the marks).
    pub legend: String,
}

impl RunData {
    /// The name of error component `i`: `error_names[i]` or `e{i}`.
    pub fn error_name(&self, i: usize) -> String {
        match self.error_names.get(i) {
            Some(n) if !n.is_empty() => n.clone(),
            _ => format!("e{i}"),
        }
    }

    /// Number of priority levels (1 for a single task).
    pub fn level_count(&self) -> usize {
        self.error_levels.iter().max().map_or(1, |l| l + 1)
    }

    /// `‖e_level‖` of one iteration: the norm of the error components of
    /// that priority level (`None` for a single task).
    pub fn level_error_norm(&self, it: &IterationRecord, level: usize) -> Option<f64> {
        if self.error_levels.is_empty() || level >= self.level_count() {
            return None;
        }
        Some(it.e.iter().zip(&self.error_levels).filter(|(_, l)| **l == level).map(|(e, _)| e * e).sum::<f64>().sqrt())
    }

    /// `‖e‖` at the last iteration where it is finite.
    pub fn final_error_norm(&self) -> Option<f64> {
        self.iterations.iter().rev().map(|r| r.e_norm).find(|x| x.is_finite())
    }

    /// Time (s) of the last iteration, when finite.
    pub fn final_time(&self) -> Option<f64> {
        self.iterations.last().map(|r| r.time).filter(|t| t.is_finite())
    }

    /// Largest number of error components over the run.
    pub fn error_dim(&self) -> usize {
        self.iterations.iter().map(|r| r.e.len()).max().unwrap_or(0)
    }

    /// Largest number of image points over the run and the desired points.
    pub fn point_count(&self) -> usize {
        self.iterations.iter().map(|r| r.image_points.len()).max().unwrap_or(0).max(self.desired_image_points.len())
    }

    /// `true` when the applied screw differs from the commanded one at some
    /// iteration (by more than 1e-12 relative), so that it deserves a plot.
    pub fn applied_differs(&self) -> bool {
        self.iterations.iter().any(|r| {
            r.v.iter().zip(&r.a).any(|(v, a)| {
                if v.is_finite() && a.is_finite() {
                    (v - a).abs() > 1e-12 * v.abs().max(a.abs()).max(1e-300)
                } else {
                    v.is_finite() != a.is_finite()
                }
            })
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn camera_centre_is_inverse_translation() {
        // c_m_o: rotation of 90° about z, translation (1, 0, 2).
        let p = PoseRecord::new([1.0, 0.0, 2.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let c = p.camera_centre_in_object();
        // c_R_o = Rz(90°): c_R_oᵀ (1,0,2) = (0,-1,2) -> o_t_c = (0, 1, -2).
        assert!((c[0] - 0.0).abs() < 1e-12 && (c[1] - 1.0).abs() < 1e-12 && (c[2] + 2.0).abs() < 1e-12, "{c:?}");
        // Transforming o_t_c back into the camera frame gives the origin.
        let r = p.rotation();
        for (row, t) in r.iter().zip(p.translation) {
            let x: f64 = row.iter().zip(&c).map(|(a, b)| a * b).sum::<f64>() + t;
            assert!(x.abs() < 1e-12);
        }
        // The camera x axis in the object frame is the first row of c_R_o.
        let ax = p.camera_axes_in_object();
        assert!((ax[0][1] + 1.0).abs() < 1e-12, "{ax:?}");
    }

    #[test]
    fn helpers_on_empty_and_degenerate_runs() {
        let mut r = RunData::default();
        assert_eq!(r.final_error_norm(), None);
        assert_eq!(r.final_time(), None);
        assert_eq!(r.error_dim(), 0);
        assert!(!r.applied_differs());
        assert_eq!(r.error_name(3), "e3");
        r.iterations.push(IterationRecord { e_norm: 0.5, time: 1.0, ..Default::default() });
        r.iterations.push(IterationRecord { e_norm: f64::NAN, time: f64::INFINITY, ..Default::default() });
        assert_eq!(r.final_error_norm(), Some(0.5));
        assert_eq!(r.final_time(), None);
        r.iterations[1].a[2] = 1.0;
        assert!(r.applied_differs());
    }
}
