//! A unicycle (differential-drive) mobile base carrying a camera on a pan
//! platform (seed 000, "Navigation of mobile robots").

use super::common::{
    PaddedJacobian, check_joint_command, check_positions, check_screw, check_speed_limit, integrate_joints,
    joint_saturation, least_squares, manipulability, padded, write_padded,
};
use super::{Command, CommandFrame, JointLimit, Mounting, Robot, Singularity, StepReport};
use crate::error::{Result, SimError, ensure_dt};
use core::f64::consts::PI;
use nalgebra::{DMatrix, Matrix3, Rotation3, Vector3};
use vservo_core::geometry::{exp_map, velocity_twist};
use vservo_core::{Pose, Screw};

/// Rotation `p_R_c` of a camera looking along the platform's forward axis:
/// `z_c = x_p`, `x_c = −y_p`, `y_c = −z_p` (columns are the camera axes in
/// the platform frame).
fn forward_camera_rotation() -> Rotation3<f64> {
    #[rustfmt::skip]
    let m = Matrix3::new(
        0.0, 0.0, 1.0,
        -1.0, 0.0, 0.0,
        0.0, -1.0, 0.0,
    );
    Rotation3::from_matrix_unchecked(m)
}

/// How the base motion is integrated over a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BaseIntegration {
    /// The exact arc of a circle, `f_m_b ← f_m_b exp(v_b dt)`.
    #[default]
    Exact,
    /// One explicit Euler step on `(x, y, θ)`.
    Euler,
}

/// A unicycle base with a pan camera: 3 velocity inputs
/// `(v, ω, q̇) = (forward speed m/s, yaw rate rad/s, pan rate rad/s)` and
/// configuration `[x, y, θ, pan]` (m, m, rad, rad).
///
/// Frames (all right-handed):
///
/// * `f`, the world, with `z` up; the robot moves in the plane `z = 0`;
/// * `b`, the base: origin at the middle of the wheel axle on the ground,
///   `x_b` forward, `z_b` up; `f_m_b = (x, y, 0) · Rz(θ)`;
/// * `p`, the pan platform: `b_m_p = Tr(b_t_p) · Rz(pan)`, the pan axis is
///   vertical through `b_t_p` ([`Unicycle::with_pan_axis`]; default
///   `(0.1, 0, 0.4)` m: 10 cm ahead of the axle, 40 cm high);
/// * `c`, the camera: `p_m_c` ([`Unicycle::with_camera`]; default 5 cm in
///   front of the pan axis, looking forward: `z_c = x_p`, `x_c = −y_p`,
///   `y_c = −z_p`).
///
/// So `f_m_c = f_m_b · b_m_p(pan) · p_m_c`. The base screw (in `b`) is
/// `(v, 0, 0, 0, 0, ω)` (non-holonomic: no lateral velocity); its motion is
/// integrated with the exponential map, `f_m_b ← f_m_b exp(v_b dt)` (an
/// exact arc of a circle for constant inputs), and `pan ← pan + q̇ dt`.
///
/// Camera Jacobian (6 x 3, camera frame):
///
/// ```text
/// c_J = [ c_V_b (1,0,0,0,0,0)ᵀ   c_V_b (0,0,0,0,0,1)ᵀ   c_V_p (0,0,0,0,0,1)ᵀ ]
/// ```
///
/// with `c_V_b`, `c_V_p` the velocity twists of `c_m_b` and `c_m_p`. The
/// yaw and pan columns differ by the lever arm of the pan axis; the
/// Jacobian loses rank when the pan axis lies on the axle line (`x` of
/// `b_t_p` equal to 0), which [`Robot::singularity`] reports.
///
/// Without the pan joint ([`Unicycle::without_pan`]) the robot has the two
/// inputs `(v, ω)` of a real differential drive, configuration `[x, y, θ]`,
/// and the platform stays at pan 0 (the camera is fixed on the base through
/// `b_t_p` and `p_m_c`); the Jacobian is then 6 x 2. The base motion is
/// integrated exactly by default, or by one explicit Euler step
/// ([`BaseIntegration::Euler`]: `x += v cos θ dt`, `y += v sin θ dt`,
/// `θ += ω dt`), as many controllers and simulators do.
///
/// Limits: pan `[−π, π]` by default, `x, y, θ` unlimited; velocity bounds
/// `[v, ω, q̇]` `+∞` by default, applied as one common factor. Commands:
/// joints `[v, ω, q̇]` and camera screw (`c_J⁺`, least squares); end-effector
/// and fixed-frame commands are rejected.
#[derive(Debug, Clone, PartialEq)]
pub struct Unicycle {
    state: [f64; 4],
    pan: bool,
    integration: BaseIntegration,
    limits: [JointLimit; 4],
    max_velocity: [f64; 3],
    b_t_p: Vector3<f64>,
    p_m_c: Pose,
    singularity_threshold: f64,
}

impl Default for Unicycle {
    fn default() -> Self {
        Self {
            state: [0.0; 4],
            pan: true,
            integration: BaseIntegration::Exact,
            limits: [
                JointLimit::UNLIMITED,
                JointLimit::UNLIMITED,
                JointLimit::UNLIMITED,
                JointLimit { min: -PI, max: PI },
            ],
            max_velocity: [f64::INFINITY; 3],
            b_t_p: Vector3::new(0.1, 0.0, 0.4),
            p_m_c: Pose::from_parts(Vector3::new(0.05, 0.0, 0.0), forward_camera_rotation()),
            singularity_threshold: 1e-6,
        }
    }
}

impl Unicycle {
    /// A unicycle at the world origin heading along `x_f`, pan at 0, with
    /// the default geometry.
    pub fn new() -> Self {
        Self::default()
    }

    /// The same robot with the pan axis through `b_t_p` (m, base frame);
    /// rejects non-finite values.
    pub fn with_pan_axis(mut self, b_t_p: Vector3<f64>) -> Result<Self> {
        crate::error::ensure_finite("pan axis position", b_t_p.as_slice())?;
        self.b_t_p = b_t_p;
        Ok(self)
    }

    /// The same robot with the camera at `p_m_c` on the pan platform;
    /// rejects a non-finite pose.
    pub fn with_camera(mut self, p_m_c: Pose) -> Result<Self> {
        if !p_m_c.is_finite() {
            return Err(SimError::NonFinite { what: "camera mounting p_m_c" });
        }
        self.p_m_c = p_m_c;
        Ok(self)
    }

    /// A camera looking forward along the platform's `x` axis, with its
    /// optical centre at `p_t_c` (m) in the platform frame.
    pub fn forward_camera(p_t_c: Vector3<f64>) -> Pose {
        Pose::from_parts(p_t_c, forward_camera_rotation())
    }

    /// The same robot without the pan joint: two inputs `(v, ω)`,
    /// configuration `[x, y, θ]`, the platform fixed at its current pan.
    pub fn without_pan(mut self) -> Self {
        self.pan = false;
        self
    }

    /// Whether the camera is on a pan joint (3 inputs) or fixed (2).
    pub fn has_pan(&self) -> bool {
        self.pan
    }

    /// The same robot with another integration of the base motion.
    pub fn with_integration(mut self, integration: BaseIntegration) -> Self {
        self.integration = integration;
        self
    }

    /// The same robot with another pan limit (the current pan must lie in it).
    pub fn with_pan_limit(mut self, limit: JointLimit) -> Result<Self> {
        JointLimit::new(limit.min, limit.max)?;
        let mut limits = self.limits;
        limits[3] = limit;
        check_positions(&self.state, &limits)?;
        self.limits = limits;
        Ok(self)
    }

    /// The same robot with velocity bounds `[v (m/s), ω (rad/s), q̇ (rad/s)]`
    /// (each `> 0` or `+∞`).
    pub fn with_max_velocities(mut self, max: [f64; 3]) -> Result<Self> {
        for v in max {
            check_speed_limit("unicycle velocity limit", v)?;
        }
        self.max_velocity = max;
        Ok(self)
    }

    /// The same robot with another singularity threshold on the product of
    /// the singular values of `c_J` (finite, `≥ 0`; default `1e-6`).
    pub fn with_singularity_threshold(mut self, threshold: f64) -> Result<Self> {
        if !(threshold.is_finite() && threshold >= 0.0) {
            return Err(SimError::InvalidParameter {
                what: "singularity threshold",
                reason: "must be finite and >= 0",
            });
        }
        self.singularity_threshold = threshold;
        Ok(self)
    }

    /// Velocity bounds `[v, ω, q̇]`.
    pub fn max_velocities(&self) -> [f64; 3] {
        self.max_velocity
    }

    /// The base pose in the world, `f_m_b = (x, y, 0) · Rz(θ)`.
    pub fn f_m_b(&self) -> Pose {
        Self::base_pose(self.state[0], self.state[1], self.state[2])
    }

    fn base_pose(x: f64, y: f64, theta: f64) -> Pose {
        Pose::from_parts(Vector3::new(x, y, 0.0), Rotation3::from_axis_angle(&Vector3::z_axis(), theta))
    }

    /// The camera pose in the base frame, `b_m_c = Tr(b_t_p) Rz(pan) p_m_c`.
    pub fn b_m_c(&self) -> Pose {
        self.b_m_p(self.state[3]) * self.p_m_c
    }

    fn b_m_p(&self, pan: f64) -> Pose {
        Pose::from_parts(self.b_t_p, Rotation3::from_axis_angle(&Vector3::z_axis(), pan))
    }

    fn c_j_padded(&self) -> PaddedJacobian {
        let b_m_c = self.b_m_c();
        let c_v_b = velocity_twist(&b_m_c.inverse());
        let c_v_p = velocity_twist(&self.p_m_c.inverse());
        let mut j = PaddedJacobian::zeros();
        j.fixed_view_mut::<6, 1>(0, 0).copy_from(&c_v_b.column(0));
        j.fixed_view_mut::<6, 1>(0, 1).copy_from(&c_v_b.column(5));
        if self.pan {
            j.fixed_view_mut::<6, 1>(0, 2).copy_from(&c_v_p.column(5));
        }
        j
    }

    fn inputs(&self) -> usize {
        if self.pan { 3 } else { 2 }
    }

    fn coordinates(&self) -> usize {
        if self.pan { 4 } else { 3 }
    }
}

impl Robot for Unicycle {
    fn name(&self) -> &str {
        "Unicycle"
    }

    fn mounting(&self) -> Mounting {
        Mounting::EyeInHand
    }

    /// 3 inputs `(v, ω, q̇)`, or 2 `(v, ω)` without the pan joint.
    fn dof(&self) -> usize {
        self.inputs()
    }

    /// `[x, y, θ, pan]`, or `[x, y, θ]` without the pan joint.
    fn joint_positions(&self) -> &[f64] {
        &self.state[..self.coordinates()]
    }

    /// Sets `[x, y, θ, pan]` (pan within its limit), or `[x, y, θ]`.
    fn set_joint_positions(&mut self, q: &[f64]) -> Result<()> {
        let n = self.coordinates();
        check_positions(q, &self.limits[..n])?;
        self.state[..n].copy_from_slice(q);
        Ok(())
    }

    fn joint_limits(&self) -> &[JointLimit] {
        &self.limits[..self.coordinates()]
    }

    /// Joints and camera only.
    fn accepts(&self, frame: CommandFrame) -> bool {
        matches!(frame, CommandFrame::Joints | CommandFrame::Camera)
    }

    fn step(&mut self, command: &Command<'_>, dt: f64) -> Result<StepReport> {
        ensure_dt(dt)?;
        let cj = self.c_j_padded();
        let n = self.inputs();
        let mut u = match command {
            Command::Joints(v) => {
                check_joint_command(v, n)?;
                padded(v)
            }
            Command::CameraScrew(v) => {
                check_screw(v)?;
                least_squares(&cj, v)?
            }
            other => {
                return Err(SimError::UnsupportedCommand { robot: "Unicycle", frame: other.frame() });
            }
        };
        if !self.pan {
            u[2] = 0.0;
        }
        let k = joint_saturation(&u.as_slice()[..n], &self.max_velocity[..n]);
        u *= k;
        // Pan joint with its limit.
        let mut pan = [self.state[3]];
        let mut pan_rate = [u[2]];
        let pan_hit = if self.pan {
            let hit = integrate_joints(&mut pan, &mut pan_rate, dt, &self.limits[3..4]);
            u[2] = pan_rate[0];
            hit
        } else {
            super::JointSet::EMPTY
        };
        let theta = vservo_core::feature::wrap_angle(self.state[2] + u[1] * dt);
        let (x, y) = match self.integration {
            // Base: exact arc through the exponential map.
            BaseIntegration::Exact => {
                let base_screw = Screw::new(u[0], 0.0, 0.0, 0.0, 0.0, u[1]);
                let f_m_b = self.f_m_b() * exp_map(&base_screw, dt);
                (f_m_b.translation.x, f_m_b.translation.y)
            }
            BaseIntegration::Euler => {
                let (s, c) = self.state[2].sin_cos();
                (self.state[0] + u[0] * c * dt, self.state[1] + u[0] * s * dt)
            }
        };
        let next = [x, y, theta, pan[0]];
        if !next.iter().all(|v| v.is_finite()) {
            return Err(SimError::NonFinite { what: "integrated unicycle state" });
        }
        self.state = next;
        let mut hit = super::JointSet::EMPTY;
        if !pan_hit.is_empty() {
            hit.insert(3);
        }
        Ok(StepReport {
            applied_camera_screw: cj * u,
            saturation: k,
            joint_limits: hit,
            singular: manipulability(&cj, n) < self.singularity_threshold,
        })
    }

    /// `f_m_c = f_m_b · b_m_p(pan) · p_m_c`.
    fn f_m_c(&self) -> Pose {
        self.f_m_b() * self.b_m_c()
    }

    /// The 6 x 3 camera Jacobian for `(v, ω, q̇)` (see the type docs), or
    /// 6 x 2 for `(v, ω)` without the pan joint.
    fn camera_jacobian(&self, out: &mut DMatrix<f64>) -> Result<()> {
        write_padded(out, "camera Jacobian", &self.c_j_padded(), self.inputs())
    }

    /// Product of the singular values of `c_J`.
    fn singularity(&self) -> Singularity {
        Singularity {
            measure: manipulability(&self.c_j_padded(), self.inputs()),
            threshold: self.singularity_threshold,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use vservo_core::ThetaU;
    use vservo_core::geometry::log_map;
    use vservo_core::testing::Lcg;

    /// Camera pose computed directly from the configuration (independent of
    /// the stepping code).
    fn camera_pose(r: &Unicycle, s: [f64; 4]) -> Pose {
        Unicycle::base_pose(s[0], s[1], s[2]) * r.b_m_p(s[3]) * r.p_m_c
    }

    /// Without the pan joint: 2 inputs, `[x, y, θ]`, the Jacobian is the
    /// first two columns of the pan robot's at pan 0; an Euler step and the
    /// exact arc agree to O(dt²).
    #[test]
    fn without_pan_the_robot_has_two_inputs() {
        let with = Unicycle::new();
        let mut without = Unicycle::new().without_pan();
        assert_eq!((without.dof(), without.joint_positions().len(), without.joint_limits().len()), (2, 3, 3));
        let (mut j3, mut j2) = (DMatrix::zeros(6, 3), DMatrix::zeros(6, 2));
        with.camera_jacobian(&mut j3).expect("shape");
        without.camera_jacobian(&mut j2).expect("shape");
        assert_eq!(j2, j3.columns(0, 2).into_owned());
        assert!(without.step(&Command::Joints(&[0.1, 0.2, 0.3]), 0.01).is_err(), "3 inputs refused");
        let mut euler = Unicycle::new().without_pan().with_integration(BaseIntegration::Euler);
        let dt = 1e-3;
        without.step(&Command::Joints(&[0.5, 0.8]), dt).expect("step");
        euler.step(&Command::Joints(&[0.5, 0.8]), dt).expect("step");
        let (a, b) = (without.joint_positions(), euler.joint_positions());
        assert!((a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6 && a[1] != b[1], "{a:?} {b:?}");
        assert_eq!(a[2], b[2]);
    }

    /// Column i of c_J against a central difference of the camera pose
    /// along input i: forward motion moves (x, y) along the heading, yaw
    /// changes θ, pan changes the pan angle.
    #[test]
    fn camera_jacobian_matches_finite_differences() {
        let mut rng = Lcg::new(51);
        let mut j = DMatrix::zeros(6, 3);
        let mut worst: f64 = 0.0;
        for _ in 0..150 {
            let cam =
                Pose::new(rng.vector3(0.1), ThetaU(rng.vector3(0.5))) * Unicycle::forward_camera(Vector3::zeros());
            let mut r =
                Unicycle::new().with_pan_axis(rng.vector3(0.3)).expect("axis").with_camera(cam).expect("camera");
            let s = [rng.range(-2.0, 2.0), rng.range(-2.0, 2.0), rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)];
            r.set_joint_positions(&s).expect("limits");
            r.camera_jacobian(&mut j).expect("shape");
            let h = 1e-6;
            let (c, sn) = (s[2].cos(), s[2].sin());
            let dirs = [[c, sn, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];
            for (i, d) in dirs.iter().enumerate() {
                let sp: [f64; 4] = core::array::from_fn(|k| s[k] + h * d[k]);
                let sm: [f64; 4] = core::array::from_fn(|k| s[k] - h * d[k]);
                let fd = log_map(&(camera_pose(&r, sm).inverse() * camera_pose(&r, sp)), 2.0 * h);
                for row in 0..6 {
                    worst = worst.max((fd[row] - j[(row, i)]).abs());
                }
            }
        }
        assert!(worst < 1e-8, "{worst}");
    }

    /// Constant inputs: N small steps equal one step of N·dt (the base
    /// follows the same exact arc), and the arc is the closed form.
    #[test]
    fn integration_consistency() {
        let mut rng = Lcg::new(52);
        for _ in 0..100 {
            let mut a = Unicycle::new();
            a.set_joint_positions(&[rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-3.0, 3.0), 0.0])
                .expect("limits");
            let mut b = a.clone();
            let u = [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-0.2, 0.2)];
            for _ in 0..50 {
                a.step(&Command::Joints(&u), 0.02).expect("step");
            }
            let s0 = b.joint_positions().to_vec();
            b.step(&Command::Joints(&u), 1.0).expect("step");
            let d = a.f_m_c().inverse() * b.f_m_c();
            assert!(d.translation.norm() < 1e-12 && d.theta_u().angle() < 1e-12);
            // Closed-form arc: x += v/ω (sin(θ+ω) − sin θ), y −= v/ω (cos(θ+ω) − cos θ).
            let (v, w, th) = (u[0], u[1], s0[2]);
            let x = s0[0] + v / w * ((th + w).sin() - th.sin());
            let y = s0[1] - v / w * ((th + w).cos() - th.cos());
            assert_relative_eq!(b.joint_positions()[0], x, epsilon = 1e-12);
            assert_relative_eq!(b.joint_positions()[1], y, epsilon = 1e-12);
        }
    }

    #[test]
    fn limits_saturation_and_singularity() {
        let mut r = Unicycle::new().with_max_velocities([0.5, 1.0, 0.2]).expect("limits");
        let rep = r.step(&Command::Joints(&[1.0, 0.5, 0.1]), 0.1).expect("step");
        assert_relative_eq!(rep.saturation, 0.5, epsilon = 1e-15);
        let mut j = DMatrix::zeros(6, 3);
        let r0 = Unicycle::new();
        r0.camera_jacobian(&mut j).expect("shape");
        let expected = &j * nalgebra::DVector::from_vec(vec![0.5, 0.25, 0.05]);
        for k in 0..6 {
            assert_relative_eq!(rep.applied_camera_screw[k], expected[k], epsilon = 1e-15);
        }
        // Pan runs into +π/2 and stops; index 3 of the configuration.
        let mut r =
            Unicycle::new().with_pan_limit(JointLimit { min: -1.0, max: core::f64::consts::FRAC_PI_2 }).expect("limit");
        let mut hit = None;
        for _ in 0..100 {
            let rep = r.step(&Command::Joints(&[0.1, 0.0, 1.0]), 0.1).expect("step");
            if rep.joint_limit_reached().is_some() {
                hit = rep.joint_limit_reached();
                break;
            }
        }
        assert_eq!(hit, Some(3));
        assert_eq!(r.joint_positions()[3], core::f64::consts::FRAC_PI_2);
        // Pan axis on the axle line → rank 2.
        let r = Unicycle::new().with_pan_axis(Vector3::new(0.0, 0.1, 0.4)).expect("axis");
        assert!(r.singularity().is_singular());
        assert!(!Unicycle::new().singularity().is_singular());
        // A camera screw that the robot can produce is realised exactly.
        let mut r = Unicycle::new();
        r.set_joint_positions(&[0.0, 0.0, 0.0, 0.7]).expect("limits");
        r.camera_jacobian(&mut j).expect("shape");
        let v = &j * nalgebra::DVector::from_vec(vec![0.3, -0.2, 0.1]);
        let rep = r.step(&Command::CameraScrew(Screw::from_column_slice(v.as_slice())), 0.01).expect("step");
        for k in 0..6 {
            assert_relative_eq!(rep.applied_camera_screw[k], v[k], epsilon = 1e-12);
        }
    }

    #[test]
    fn bad_input() {
        let mut r = Unicycle::new();
        for cmd in [Command::EndEffectorScrew(Screw::zeros()), Command::FixedFrameScrew(Screw::zeros())] {
            assert!(!r.accepts(cmd.frame()));
            assert!(matches!(r.step(&cmd, 0.1), Err(SimError::UnsupportedCommand { .. })));
        }
        assert!(r.step(&Command::Joints(&[0.0; 4]), 0.1).is_err());
        assert!(r.step(&Command::Joints(&[0.0, f64::NAN, 0.0]), 0.1).is_err());
        assert!(r.step(&Command::CameraScrew(Screw::repeat(f64::NAN)), 0.1).is_err());
        assert!(r.step(&Command::Joints(&[0.0; 3]), f64::INFINITY).is_err());
        assert!(r.set_joint_positions(&[0.0, 0.0, 0.0, 4.0]).is_err());
        assert!(r.set_joint_positions(&[f64::NAN, 0.0, 0.0, 0.0]).is_err());
        assert!(Unicycle::new().with_pan_axis(Vector3::new(f64::NAN, 0.0, 0.0)).is_err());
        assert!(Unicycle::new().with_max_velocities([1.0, -1.0, 1.0]).is_err());
        assert!(Unicycle::new().with_singularity_threshold(f64::NAN).is_err());
        assert_eq!(r.joint_positions(), &[0.0; 4]);
    }
}
