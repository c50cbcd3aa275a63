//! Serial arms: a chain of joints (standard Denavit-Hartenberg rows or
//! URDF-style origin-and-axis joints, [`super::joint`]), with a camera on
//! the flange; built-in Puma 560 and UR5e models.

use super::common::{
    JointVector, PaddedJacobian, check_joint_command, check_positions, check_screw, check_speed_limit,
    integrate_joints, joint_saturation, least_squares, manipulability, padded, rotation_twist, write_padded,
};
use super::joint::{ArmJoint, DhJoint, JointKind};
use super::{Command, CommandFrame, JointLimit, MAX_JOINTS, Mounting, Robot, Singularity, StepReport};
use crate::error::{Result, SimError, ensure_dt};
use core::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use nalgebra::{DMatrix, Matrix6, Vector3};
use vservo_core::Pose;
use vservo_core::geometry::velocity_twist;

/// Where the camera is, for the shared stepping code.
#[derive(Debug, Clone, Copy)]
pub(crate) enum CameraMount {
    /// Camera on the flange: `c_m_e` constant.
    InHand { c_m_e: Pose },
    /// Fixed camera `c_m_f`, object carried by the end-effector.
    ToHand { c_m_f: Pose },
}

impl CameraMount {
    /// The camera Jacobian (relative camera screw in the camera frame) from
    /// `e_J_e`: `c_V_e e_J_e` in hand, `−c_V_f f_V_e e_J_e` to hand.
    fn camera_jacobian(&self, f_m_e: &Pose, e_j_e: &PaddedJacobian) -> PaddedJacobian {
        match self {
            CameraMount::InHand { c_m_e } => velocity_twist(c_m_e) * e_j_e,
            CameraMount::ToHand { c_m_f } => -(velocity_twist(&(*c_m_f * *f_m_e)) * e_j_e),
        }
    }
}

/// An `n`-joint serial arm (`1 ≤ n ≤ MAX_JOINTS`) described by a standard
/// Denavit-Hartenberg table, carrying a camera on its flange (eye-in-hand).
///
/// Frames: `f` is the fixed frame; the arm base (link frame 0) sits at
/// `f_m_0` ([`SerialArm::with_base`], identity by default); the
/// end-effector `e` is the last link frame `n` (the flange); the camera is
/// at `e_m_c` ([`SerialArm::with_camera`], identity by default).
///
/// * Forward kinematics: `f_m_e(q) = f_m_0 · Π (i−1)_m_i(q_i)`.
/// * Geometric Jacobian `J_g` ([`SerialArm::geometric_jacobian`], 6 x n): rows 0..3
///   are the linear velocity of the origin of `e`, rows 3..6 the angular
///   velocity, **both expressed with the axes of `f`**. Column `i` is
///   `[z_{i−1} × (p_e − p_{i−1}); z_{i−1}]` for a revolute joint and
///   `[z_{i−1}; 0]` for a prismatic one, where `z_{i−1}`, `p_{i−1}` are the
///   axis and origin of link frame `i−1` in `f` (Siciliano et al.,
///   *Robotics: Modelling, Planning and Control*, §3.1.3; ViSP's `fJe`).
/// * End-effector Jacobian `e_J_e = [[e_R_f, 0], [0, e_R_f]] J_g`
///   ([`SerialArm::e_j_e`]): the end-effector screw in `e` at the origin
///   of `e`. Only the rotation of the velocity twist `e_V_f` appears
///   because `J_g` already gives the velocity *at the origin of `e`*.
/// * Fixed-frame Jacobian `f_J_e = f_V_e e_J_e` ([`SerialArm::f_j_e`]):
///   the end-effector screw expressed in `f` **at the origin of `f`**, the
///   quantity `vservo_core::control::Mounting::EyeToHand` names `f_J_e`
///   and the only one that name denotes in vservo.
/// * Camera Jacobian `c_J = c_V_e e_J_e` ([`Robot::camera_jacobian`]),
///   with `c_V_e` the full velocity twist of `c_m_e = e_m_c⁻¹`
///   ([`SerialArm::c_v_e`]); seed 000, "Eye-in-Hand system":
///   `ṡ = L_s c_V_e e_J_e q̇ + ∂s/∂t`.
///
/// Integration: `q ← q + q̇ dt` (exact for the joint vector), joints
/// stopped at their position limits; the whole `q̇` is scaled by one common
/// factor to respect the per-joint velocity bounds. Screw commands are
/// mapped through the pseudo-inverse of the matching Jacobian.
///
/// Singularities: the configuration is reported singular when the
/// manipulability `√det(e_J_e e_J_eᵀ)` (the product of the singular values
/// of `e_J_e`, the same for `J_g`) is below
/// [`SerialArm::singularity_threshold`] (default `1e-4`).
#[derive(Debug, Clone, PartialEq)]
pub struct SerialArm {
    name: String,
    n: usize,
    joints: [ArmJoint; MAX_JOINTS],
    /// Fixed pose of the end-effector in the last link frame (URDF fixed
    /// joints after the last moving one); `None` for the identity.
    tip: Option<Pose>,
    limits: [JointLimit; MAX_JOINTS],
    max_velocity: [f64; MAX_JOINTS],
    q: [f64; MAX_JOINTS],
    f_m_0: Pose,
    e_m_c: Pose,
    singularity_threshold: f64,
}

/// Default manipulability threshold below which an arm is reported singular.
const DEFAULT_SINGULARITY_THRESHOLD: f64 = 1e-4;

impl SerialArm {
    /// Puma 560 zero configuration `qz` (Corke's `mdl_puma560`), rad.
    pub const PUMA560_QZ: [f64; 6] = [0.0; 6];
    /// Puma 560 "ready" configuration `qr` (arm up), rad.
    pub const PUMA560_QR: [f64; 6] = [0.0, FRAC_PI_2, -FRAC_PI_2, 0.0, 0.0, 0.0];
    /// Puma 560 "stretched" configuration `qs`, rad.
    pub const PUMA560_QS: [f64; 6] = [0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, 0.0];
    /// Puma 560 nominal non-singular configuration `qn = [0, π/4, π, 0,
    /// π/4, 0]`, exactly as in Corke's `mdl_puma560`. Its joint 3 (`π`)
    /// lies outside the same model's limit `[−225°, 45°]`; the identical
    /// configuration `q3 = −π` is within the limits (use it with
    /// [`Robot::set_joint_positions`]; [`SerialArm::fk`] takes either).
    pub const PUMA560_QN: [f64; 6] = [0.0, FRAC_PI_4, PI, 0.0, FRAC_PI_4, 0.0];

    /// An arm from a DH table (one [`DhJoint`] per joint, base first).
    ///
    /// Rejects an empty table or more than [`MAX_JOINTS`] joints,
    /// non-finite parameters, limits with `min > max` or NaN, and velocity
    /// bounds that are NaN or `≤ 0`. The initial configuration is `q = 0`
    /// clamped into the limits. Base and camera are the identity.
    pub fn new(name: impl Into<String>, joints: &[DhJoint]) -> Result<Self> {
        let chain: Vec<ArmJoint> = joints.iter().map(|j| ArmJoint::Dh(*j)).collect();
        Self::from_joints(name, &chain, None)
    }

    /// An arm from any chain of joints (DH rows and origin-and-axis joints,
    /// base first) and the fixed pose `tip` of the end-effector in the last
    /// link frame (`None`: the last link frame is `e`). The rules of
    /// [`SerialArm::new`] apply; an origin-and-axis joint also needs a
    /// finite origin and a unit axis, and `tip` must be finite.
    pub fn from_joints(name: impl Into<String>, joints: &[ArmJoint], tip: Option<Pose>) -> Result<Self> {
        if joints.is_empty() {
            return Err(SimError::InvalidDh { joint: 0, reason: "the table has no joint" });
        }
        if joints.len() > MAX_JOINTS {
            return Err(SimError::InvalidDh { joint: MAX_JOINTS, reason: "more joints than MAX_JOINTS" });
        }
        for (i, j) in joints.iter().enumerate() {
            j.validate(i)?;
        }
        if tip.is_some_and(|t| !t.is_finite()) {
            return Err(SimError::NonFinite { what: "end-effector pose in the last link" });
        }
        let mut arm = Self::from_valid(name.into(), &[]);
        arm.n = joints.len();
        arm.tip = tip;
        for (i, j) in joints.iter().enumerate() {
            arm.set_joint(i, *j);
        }
        Ok(arm)
    }

    fn set_joint(&mut self, i: usize, j: ArmJoint) {
        self.joints[i] = j;
        self.limits[i] = j.limit();
        self.max_velocity[i] = j.max_velocity();
        self.q[i] = j.limit().clamp(0.0);
    }

    fn from_valid(name: String, joints: &[DhJoint]) -> Self {
        let mut arm = Self {
            name,
            n: joints.len(),
            joints: [ArmJoint::Dh(DhJoint::revolute(0.0, 0.0, 0.0, 0.0)); MAX_JOINTS],
            tip: None,
            limits: [JointLimit::UNLIMITED; MAX_JOINTS],
            max_velocity: [f64::INFINITY; MAX_JOINTS],
            q: [0.0; MAX_JOINTS],
            f_m_0: Pose::identity(),
            e_m_c: Pose::identity(),
            singularity_threshold: DEFAULT_SINGULARITY_THRESHOLD,
        };
        for (i, j) in joints.iter().enumerate() {
            arm.set_joint(i, ArmJoint::Dh(*j));
        }
        arm
    }

    /// The DH table of the Puma 560 (standard DH, Corke's `mdl_puma560`
    /// after Corke & Armstrong-Hélouvry 1994, joint limits from Wang & Chen
    /// 1991 as in that model), in m and rad:
    ///
    /// | j | a      | α     | d       | limits (deg)  |
    /// |---|--------|-------|---------|---------------|
    /// | 1 | 0      | π/2   | 0       | [−160, 160]   |
    /// | 2 | 0.4318 | 0     | 0       | [−45, 225]    |
    /// | 3 | 0.0203 | −π/2  | 0.15005 | [−225, 45]    |
    /// | 4 | 0      | π/2   | 0.4318  | [−110, 170]   |
    /// | 5 | 0      | −π/2  | 0       | [−100, 100]   |
    /// | 6 | 0      | 0     | 0       | [−266, 266]   |
    ///
    /// All joints revolute with zero θ offsets; no velocity bounds (the
    /// model gives none; set them with [`SerialArm::set_max_velocities`]).
    pub fn puma560_table() -> [DhJoint; 6] {
        let deg = |lo: f64, hi: f64| JointLimit { min: lo.to_radians(), max: hi.to_radians() };
        [
            DhJoint::revolute(0.0, FRAC_PI_2, 0.0, 0.0).with_limit(deg(-160.0, 160.0)),
            DhJoint::revolute(0.4318, 0.0, 0.0, 0.0).with_limit(deg(-45.0, 225.0)),
            DhJoint::revolute(0.0203, -FRAC_PI_2, 0.15005, 0.0).with_limit(deg(-225.0, 45.0)),
            DhJoint::revolute(0.0, FRAC_PI_2, 0.4318, 0.0).with_limit(deg(-110.0, 170.0)),
            DhJoint::revolute(0.0, -FRAC_PI_2, 0.0, 0.0).with_limit(deg(-100.0, 100.0)),
            DhJoint::revolute(0.0, 0.0, 0.0, 0.0).with_limit(deg(-266.0, 266.0)),
        ]
    }

    /// A Puma 560 ([`SerialArm::puma560_table`]) at `qz`, base and camera at
    /// the identity.
    pub fn puma560() -> Self {
        Self::from_valid("Puma 560".into(), &Self::puma560_table())
    }

    /// The DH table of the UR5e (Universal Robots' published standard DH
    /// parameters), in m and rad:
    /// `d = [0.1625, 0, 0, 0.1333, 0.0997, 0.0996]`,
    /// `a = [0, −0.425, −0.3922, 0, 0, 0]`,
    /// `α = [π/2, 0, 0, π/2, −π/2, 0]`, zero θ offsets, all revolute;
    /// limits `±2π` (datasheet: ±360° on every joint) and `|q̇| ≤ π` rad/s
    /// (datasheet: 180°/s on every joint).
    pub fn ur5e_table() -> [DhJoint; 6] {
        let d = [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996];
        let a = [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0];
        let alpha = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
        let lim = JointLimit { min: -2.0 * PI, max: 2.0 * PI };
        core::array::from_fn(|i| DhJoint::revolute(a[i], alpha[i], d[i], 0.0).with_limit(lim).with_max_velocity(PI))
    }

    /// A UR5e ([`SerialArm::ur5e_table`]) at `q = 0`, base and camera at the
    /// identity.
    pub fn ur5e() -> Self {
        Self::from_valid("UR5e".into(), &Self::ur5e_table())
    }

    /// The same arm with its base at `f_m_0` (pose of link frame 0 in the
    /// fixed frame). Rejects a non-finite pose.
    pub fn with_base(mut self, f_m_0: Pose) -> Result<Self> {
        if !f_m_0.is_finite() {
            return Err(SimError::NonFinite { what: "arm base pose" });
        }
        self.f_m_0 = f_m_0;
        Ok(self)
    }

    /// The same arm with the camera at `e_m_c` on the flange. Rejects a
    /// non-finite pose.
    pub fn with_camera(mut self, e_m_c: Pose) -> Result<Self> {
        if !e_m_c.is_finite() {
            return Err(SimError::NonFinite { what: "camera mounting e_m_c" });
        }
        self.e_m_c = e_m_c;
        Ok(self)
    }

    /// The same arm with another manipulability threshold (finite, `≥ 0`).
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

    /// Number of joints `n`.
    pub fn n_joints(&self) -> usize {
        self.n
    }

    /// The joints, base first.
    pub fn joints(&self) -> &[ArmJoint] {
        &self.joints[..self.n]
    }

    /// Per-joint velocity bounds (rad/s or m/s; `+∞` for none).
    pub fn max_velocities(&self) -> &[f64] {
        &self.max_velocity[..self.n]
    }

    /// Sets the per-joint velocity bounds (length `n`, each `> 0` or `+∞`).
    pub fn set_max_velocities(&mut self, max: &[f64]) -> Result<()> {
        if max.len() != self.n {
            return Err(SimError::JointCount { what: "velocity limits", expected: self.n, got: max.len() });
        }
        for v in max {
            check_speed_limit("joint velocity limit", *v)?;
        }
        self.max_velocity[..self.n].copy_from_slice(max);
        for (j, v) in self.joints[..self.n].iter_mut().zip(max) {
            j.set_max_velocity(*v);
        }
        Ok(())
    }

    /// The manipulability threshold of the singularity flag.
    pub fn singularity_threshold(&self) -> f64 {
        self.singularity_threshold
    }

    /// Pose of the arm base (link frame 0) in the fixed frame, `f_m_0`.
    pub fn base(&self) -> Pose {
        self.f_m_0
    }

    /// Camera mounting on the flange, `e_m_c`.
    pub fn e_m_c(&self) -> Pose {
        self.e_m_c
    }

    /// Forward kinematics `f_m_e(q)` for any `q` of length `n` (limits are
    /// not checked, so named configurations outside them can be evaluated).
    /// Rejects a wrong length or non-finite values.
    pub fn fk(&self, q: &[f64]) -> Result<Pose> {
        check_joint_command(q, self.n).map_err(|e| match e {
            SimError::JointCount { expected, got, .. } => {
                SimError::JointCount { what: "joint positions", expected, got }
            }
            _ => SimError::NonFinite { what: "joint positions" },
        })?;
        Ok(self.fk_unchecked(q))
    }

    fn fk_unchecked(&self, q: &[f64]) -> Pose {
        let t = self.joints[..self.n].iter().zip(q).fold(self.f_m_0, |t, (j, qi)| t * j.transform(*qi));
        match &self.tip {
            Some(tip) => t * *tip,
            None => t,
        }
    }

    /// The fixed pose of the end-effector in the last link frame
    /// (identity unless the chain ends with fixed joints).
    pub fn tip(&self) -> Pose {
        self.tip.unwrap_or_default()
    }

    /// The current end-effector pose in the fixed frame, `f_m_e(q)`.
    pub fn f_m_e(&self) -> Pose {
        self.fk_unchecked(&self.q[..self.n])
    }

    /// `f_m_e(q)` and the padded geometric Jacobian `J_g(q)`.
    pub(crate) fn kinematics(&self, q: &[f64]) -> (Pose, PaddedJacobian) {
        let mut z = [Vector3::zeros(); MAX_JOINTS];
        let mut p = [Vector3::zeros(); MAX_JOINTS];
        let mut t = self.f_m_0;
        for (i, (j, qi)) in self.joints[..self.n].iter().zip(q).enumerate() {
            (z[i], p[i], t) = j.chain_step(&t, *qi);
        }
        if let Some(tip) = &self.tip {
            t = t * *tip;
        }
        let pe = t.translation;
        let mut jac = PaddedJacobian::zeros();
        for i in 0..self.n {
            match self.joints[i].kind() {
                JointKind::Revolute => {
                    let lin = z[i].cross(&(pe - p[i]));
                    jac.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
                    jac.fixed_view_mut::<3, 1>(3, i).copy_from(&z[i]);
                }
                JointKind::Prismatic => {
                    jac.fixed_view_mut::<3, 1>(0, i).copy_from(&z[i]);
                }
            }
        }
        (t, jac)
    }

    /// `f_m_e`, `J_g` and `e_J_e` at the current configuration.
    pub(crate) fn jacobians(&self) -> (Pose, PaddedJacobian, PaddedJacobian) {
        let (f_m_e, fj) = self.kinematics(&self.q[..self.n]);
        let ej = rotation_twist(&f_m_e.rotation.inverse()) * fj;
        (f_m_e, fj, ej)
    }

    /// Writes the geometric Jacobian `J_g` (6 x n) at the current
    /// configuration into `out`: linear velocity of the origin of `e` and
    /// angular velocity, both with the axes of `f` (see the type docs).
    /// It is not `f_J_e` (see [`SerialArm::f_j_e`]).
    pub fn geometric_jacobian(&self, out: &mut DMatrix<f64>) -> Result<()> {
        let (_, fj, _) = self.jacobians();
        write_padded(out, "geometric Jacobian J_g", &fj, self.n)
    }

    /// Writes the end-effector Jacobian `e_J_e = [[e_R_f, 0], [0, e_R_f]]
    /// J_g` (6 x n): the end-effector screw in `e` at the origin of `e`.
    pub fn e_j_e(&self, out: &mut DMatrix<f64>) -> Result<()> {
        let (_, _, ej) = self.jacobians();
        write_padded(out, "e_J_e", &ej, self.n)
    }

    /// Writes `f_J_e = f_V_e e_J_e = [[I, [f_t_e]×], [0, I]] J_g` (6 x n):
    /// the end-effector screw expressed in `f` **at the origin of `f`**
    /// (the velocity of the point of the end-effector body that coincides
    /// with the origin of `f`). This is the form a velocity twist `c_V_f`
    /// acts on, and what `vservo_core::control::Mounting::EyeToHand` takes.
    pub fn f_j_e(&self, out: &mut DMatrix<f64>) -> Result<()> {
        let (f_m_e, _, ej) = self.jacobians();
        let sj = velocity_twist(&f_m_e) * ej;
        write_padded(out, "f_J_e", &sj, self.n)
    }

    /// The velocity twist `c_V_e` (6 x 6) of `c_m_e = e_m_c⁻¹`: it maps an
    /// end-effector screw (in `e` at its origin) to the camera screw (in `c`
    /// at its origin), `v_c = c_V_e v_e` (seed 000, "Kinematic screw").
    pub fn c_v_e(&self) -> Matrix6<f64> {
        velocity_twist(&self.e_m_c.inverse())
    }

    /// The manipulability `√det(e_J_e e_J_eᵀ)` of the current configuration
    /// (product of the singular values; 0 at a singularity).
    pub fn manipulability(&self) -> f64 {
        let (_, _, ej) = self.jacobians();
        manipulability(&ej, self.n)
    }

    /// Skew-symmetric helper kept for the spatial form in docs/tests.
    #[cfg(test)]
    fn spatial_from_geometric(f_m_e: &Pose, fj: &PaddedJacobian) -> PaddedJacobian {
        let mut m = Matrix6::identity();
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&vservo_core::geometry::skew(&f_m_e.translation));
        m * fj
    }

    /// Shared step of the eye-in-hand arm and of [`super::EyeToHand`].
    pub(crate) fn step_mounted(&mut self, command: &Command<'_>, dt: f64, mount: CameraMount) -> Result<StepReport> {
        ensure_dt(dt)?;
        let n = self.n;
        let (f_m_e, fj, ej) = self.jacobians();
        let cj = mount.camera_jacobian(&f_m_e, &ej);
        let mut qd: JointVector = match command {
            Command::Joints(v) => {
                check_joint_command(v, n)?;
                padded(v)
            }
            Command::EndEffectorScrew(v) => {
                check_screw(v)?;
                least_squares(&ej, v)?
            }
            Command::FixedFrameScrew(v) => {
                check_screw(v)?;
                least_squares(&fj, v)?
            }
            Command::CameraScrew(v) => {
                check_screw(v)?;
                least_squares(&cj, v)?
            }
        };
        let k = joint_saturation(&qd.as_slice()[..n], &self.max_velocity[..n]);
        qd *= k;
        let mut q = self.q;
        let hit = integrate_joints(&mut q[..n], &mut qd.as_mut_slice()[..n], dt, &self.limits[..n]);
        if !q.iter().all(|v| v.is_finite()) {
            return Err(SimError::NonFinite { what: "integrated joint positions" });
        }
        self.q = q;
        Ok(StepReport {
            applied_camera_screw: cj * qd,
            saturation: k,
            joint_limits: hit,
            singular: manipulability(&ej, n) < self.singularity_threshold,
        })
    }

    pub(crate) fn set_positions(&mut self, q: &[f64]) -> Result<()> {
        check_positions(q, &self.limits[..self.n])?;
        self.q[..self.n].copy_from_slice(q);
        Ok(())
    }

    pub(crate) fn limits(&self) -> &[JointLimit] {
        &self.limits[..self.n]
    }

    pub(crate) fn positions(&self) -> &[f64] {
        &self.q[..self.n]
    }
}

impl Robot for SerialArm {
    fn name(&self) -> &str {
        &self.name
    }

    fn mounting(&self) -> Mounting {
        Mounting::EyeInHand
    }

    fn dof(&self) -> usize {
        self.n
    }

    fn joint_positions(&self) -> &[f64] {
        self.positions()
    }

    fn set_joint_positions(&mut self, q: &[f64]) -> Result<()> {
        self.set_positions(q)
    }

    fn joint_limits(&self) -> &[JointLimit] {
        self.limits()
    }

    /// Every frame: joints, camera (`c_J⁺`), end-effector (`e_J_e⁺`) and
    /// fixed (`J_g⁺`: a fixed-frame command is the velocity of the origin
    /// of `e` and the angular velocity, both with the axes of `f`).
    fn accepts(&self, _frame: CommandFrame) -> bool {
        true
    }

    fn step(&mut self, command: &Command<'_>, dt: f64) -> Result<StepReport> {
        let mount = CameraMount::InHand { c_m_e: self.e_m_c.inverse() };
        self.step_mounted(command, dt, mount)
    }

    /// `f_m_c = f_m_e(q) · e_m_c`.
    fn f_m_c(&self) -> Pose {
        self.f_m_e() * self.e_m_c
    }

    /// `c_J = c_V_e e_J_e` (6 x n).
    fn camera_jacobian(&self, out: &mut DMatrix<f64>) -> Result<()> {
        let (_, _, ej) = self.jacobians();
        let cj = velocity_twist(&self.e_m_c.inverse()) * ej;
        write_padded(out, "camera Jacobian", &cj, self.n)
    }

    fn singularity(&self) -> Singularity {
        Singularity { measure: self.manipulability(), threshold: self.singularity_threshold }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use vservo_core::geometry::{exp_map, log_map};
    use vservo_core::testing::Lcg;
    use vservo_core::{Screw, ThetaU};

    /// A random configuration within the limits (clipped to ±π so that the
    /// UR5e samples are spread over one turn).
    fn random_q(rng: &mut Lcg, arm: &SerialArm) -> Vec<f64> {
        arm.limits().iter().map(|l| rng.range(l.min.max(-PI), l.max.min(PI))).collect()
    }

    /// Central difference of the forward kinematics through the log map:
    /// column i of e_J_e ≈ log(f_m_e(q − δeᵢ)⁻¹ f_m_e(q + δeᵢ)) / 2δ
    /// (second-order accurate). Returns the max abs error over all entries.
    fn jacobian_error(arm: &SerialArm, q: &[f64]) -> (f64, f64) {
        let n = arm.n_joints();
        let (f_m_e, fj) = arm.kinematics(q);
        let ej = rotation_twist(&f_m_e.rotation.inverse()) * fj;
        let h = 1e-6;
        let mut err_e: f64 = 0.0;
        let mut err_f: f64 = 0.0;
        for i in 0..n {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[i] += h;
            qm[i] -= h;
            let tp = arm.fk(&qp).expect("fk");
            let tm = arm.fk(&qm).expect("fk");
            let body = log_map(&(tm.inverse() * tp), 2.0 * h);
            // Independent check of f_J_e: finite difference of the position
            // for the linear rows, f_R_e ω_body for the angular rows.
            let dp = (tp.translation - tm.translation) / (2.0 * h);
            let w_f = f_m_e.rotation * body.fixed_rows::<3>(3).into_owned();
            for r in 0..6 {
                err_e = err_e.max((ej[(r, i)] - body[r]).abs());
            }
            for r in 0..3 {
                err_f = err_f.max((fj[(r, i)] - dp[r]).abs());
                err_f = err_f.max((fj[(3 + r, i)] - w_f[r]).abs());
            }
        }
        (err_e, err_f)
    }

    #[test]
    fn jacobians_match_finite_differences_puma_ur5e() {
        let mut rng = Lcg::new(21);
        let base = Pose::new(Vector3::new(0.3, -0.2, 0.5), ThetaU::new(0.2, -0.1, 0.4));
        for arm in [SerialArm::puma560(), SerialArm::ur5e(), SerialArm::ur5e().with_base(base).expect("base")] {
            let mut worst: (f64, f64) = (0.0, 0.0);
            for _ in 0..150 {
                let q = random_q(&mut rng, &arm);
                let (e, f) = jacobian_error(&arm, &q);
                worst = (worst.0.max(e), worst.1.max(f));
            }
            // Central differences with h = 1e-6 on O(1 m) arms: truncation
            // ~1e-12, rounding ~1e-10.
            assert!(worst.0 < 1e-7 && worst.1 < 1e-7, "{}: {worst:?}", arm.name());
        }
    }

    /// Random DH tables with 1..=8 joints, revolute and prismatic, random
    /// offsets and twists.
    #[test]
    fn jacobians_match_finite_differences_random_tables() {
        let mut rng = Lcg::new(22);
        let mut worst: (f64, f64) = (0.0, 0.0);
        for case in 0..150 {
            let n = 1 + case % MAX_JOINTS;
            let table: Vec<DhJoint> = (0..n)
                .map(|_| {
                    let (a, al, d, th) =
                        (rng.range(-0.5, 0.5), rng.range(-PI, PI), rng.range(-0.5, 0.5), rng.range(-PI, PI));
                    if rng.uniform() < 0.3 {
                        DhJoint::prismatic(a, al, th, d).with_limit(JointLimit { min: -0.5, max: 0.5 })
                    } else {
                        DhJoint::revolute(a, al, d, th)
                    }
                })
                .collect();
            let arm = SerialArm::new("random", &table).expect("valid table");
            let q = random_q(&mut rng, &arm);
            let (e, f) = jacobian_error(&arm, &q);
            worst = (worst.0.max(e), worst.1.max(f));
        }
        assert!(worst.0 < 1e-7 && worst.1 < 1e-7, "{worst:?}");
    }

    /// The public accessors agree with each other: e_J_e = [[e_R_f,0],[0,e_R_f]] J_g,
    /// f_J_e = [[I,[p]×],[0,I]] J_g, c_J = c_V_e e_J_e.
    #[test]
    fn jacobian_accessors_are_consistent() {
        let mut rng = Lcg::new(23);
        let e_m_c = Pose::new(Vector3::new(0.05, -0.02, 0.1), ThetaU::new(0.0, 0.3, 1.2));
        let mut arm = SerialArm::ur5e().with_camera(e_m_c).expect("camera");
        let (mut fj, mut ej, mut sj, mut cj) =
            (DMatrix::zeros(6, 6), DMatrix::zeros(6, 6), DMatrix::zeros(6, 6), DMatrix::zeros(6, 6));
        for _ in 0..100 {
            let q = random_q(&mut rng, &arm);
            arm.set_joint_positions(&q).expect("in limits");
            arm.geometric_jacobian(&mut fj).expect("shape");
            arm.e_j_e(&mut ej).expect("shape");
            arm.f_j_e(&mut sj).expect("shape");
            arm.camera_jacobian(&mut cj).expect("shape");
            let f_m_e = arm.f_m_e();
            let r = rotation_twist(&f_m_e.rotation.inverse());
            assert_relative_eq!(
                ej,
                DMatrix::from_fn(6, 6, |i, j| (r * fj.fixed_view::<6, 6>(0, 0))[(i, j)]),
                epsilon = 1e-12
            );
            let fjp = padded_of(&fj);
            let s = SerialArm::spatial_from_geometric(&f_m_e, &fjp);
            for c in 0..6 {
                for rr in 0..6 {
                    assert_relative_eq!(sj[(rr, c)], s[(rr, c)], epsilon = 1e-12);
                }
            }
            let cj2 = arm.c_v_e() * ej.fixed_view::<6, 6>(0, 0);
            assert_relative_eq!(cj.fixed_view::<6, 6>(0, 0).into_owned(), cj2, epsilon = 1e-12);
            // Camera motion over a small step is exp(c_J q̇ dt) to O(dt²).
            let qd: Vec<f64> = (0..6).map(|_| rng.range(-0.5, 0.5)).collect();
            let before = arm.f_m_c();
            let dt = 1e-4;
            let rep = arm.step(&Command::Joints(&qd), dt).expect("step");
            let predicted = before * exp_map(&rep.applied_camera_screw, dt);
            let d = predicted.inverse() * arm.f_m_c();
            assert!(d.translation.norm() < 1e-7 && d.theta_u().angle() < 1e-7);
        }
    }

    fn padded_of(m: &DMatrix<f64>) -> PaddedJacobian {
        let mut p = PaddedJacobian::zeros();
        for c in 0..m.ncols() {
            for r in 0..6 {
                p[(r, c)] = m[(r, c)];
            }
        }
        p
    }

    fn assert_pose(t: &Pose, pos: [f64; 3], rot: [[f64; 3]; 3], tol: f64) {
        for i in 0..3 {
            assert!((t.translation[i] - pos[i]).abs() < tol, "pos {i}: {}", t.translation);
            for (j, expected) in rot[i].iter().enumerate() {
                assert!((t.rotation[(i, j)] - expected).abs() < tol, "rot {i}{j}: {}", t.rotation.matrix());
            }
        }
    }

    /// Known poses. Puma 560 at qz: identity rotation, p = (a2 + a3, −d3,
    /// d4) = (0.4521, −0.15005, 0.4318) (Corke, RVC §7.2). At qn
    /// (computed here, agrees with RTB's `p560.fkine(qn)` to its 4 printed
    /// digits): p = (0.59630, −0.15005, −0.01435), R = [[0,0,1],[0,1,0],[−1,0,0]].
    /// UR5e at q = 0: p = (a2 + a3, −(d4 + d6), d1 − d5) =
    /// (−0.8172, −0.2329, 0.0628), R = Rx(π/2).
    #[test]
    fn forward_kinematics_known_poses() {
        let puma = SerialArm::puma560();
        let t = puma.fk(&SerialArm::PUMA560_QZ).expect("fk");
        assert_pose(&t, [0.4521, -0.15005, 0.4318], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], 1e-12);
        let t = puma.fk(&SerialArm::PUMA560_QN).expect("fk");
        let s = FRAC_PI_4.sin();
        // Wrist centre in the arm plane: s (a2 − a3 ± d4); d6 = 0.
        let x = s * (0.4318 - 0.0203 + 0.4318);
        let z = s * (0.4318 - 0.0203 - 0.4318);
        assert_pose(&t, [x, -0.15005, z], [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]], 1e-12);
        assert!((x - 0.59630).abs() < 1e-5 && (z + 0.01435).abs() < 1e-5, "{x} {z}");
        // qr: arm straight up: p = (a3, −d3, a2 + d4).
        let t = puma.fk(&SerialArm::PUMA560_QR).expect("fk");
        assert_pose(&t, [0.0203, -0.15005, 0.8636], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], 1e-12);
        // q3 = −π is the same configuration as Corke's qn, inside the limits.
        let mut qn = SerialArm::PUMA560_QN;
        let mut arm = puma.clone();
        assert!(matches!(arm.set_joint_positions(&qn), Err(SimError::OutsideJointLimits { joint: 2, .. })));
        qn[2] = -PI;
        arm.set_joint_positions(&qn).expect("in limits");
        let d = arm.f_m_e().inverse() * puma.fk(&SerialArm::PUMA560_QN).expect("fk");
        assert!(d.translation.norm() < 1e-12 && d.theta_u().angle() < 1e-12);

        let ur = SerialArm::ur5e();
        let t = ur.fk(&[0.0; 6]).expect("fk");
        assert_pose(&t, [-0.8172, -0.2329, 0.0628], [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]], 1e-12);
        // UR5e "up" pose q = (0, −π/2, 0, −π/2, 0, 0): arm vertical,
        // p = (0, −(d4 + d6), d1 − a2 − a3 + d5) = (0, −0.2329, 1.0794).
        let t = ur.fk(&[0.0, -FRAC_PI_2, 0.0, -FRAC_PI_2, 0.0, 0.0]).expect("fk");
        assert_pose(&t, [0.0, -0.2329, 1.0794], [[-1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]], 1e-12);
    }

    #[test]
    fn singularities_are_reported() {
        // Puma at qz: wrist singular (q5 = 0 aligns joints 4 and 6).
        let mut puma = SerialArm::puma560();
        assert!(puma.singularity().is_singular());
        assert!(puma.manipulability() < 1e-12);
        let rep = puma.step(&Command::Joints(&[0.0; 6]), 0.01).expect("step");
        assert!(rep.singular);
        let mut qn = SerialArm::PUMA560_QN;
        qn[2] = -PI;
        puma.set_joint_positions(&qn).expect("limits");
        let m = puma.manipulability();
        assert!(!puma.singularity().is_singular(), "{m}");
        // UR5e at zero: shoulder-elbow stretched and q5 = 0 → singular.
        let ur = SerialArm::ur5e();
        assert!(ur.singularity().is_singular());
        let mut ur = ur;
        ur.set_joint_positions(&[0.3, -1.2, 1.5, -0.8, 1.1, 0.4]).expect("limits");
        assert!(!ur.singularity().is_singular(), "{}", ur.manipulability());
        // Manipulability equals √det(J Jᵀ) for a 6-joint arm.
        let mut j = DMatrix::zeros(6, 6);
        ur.e_j_e(&mut j).expect("shape");
        let det = (&j * j.transpose()).determinant().sqrt();
        assert_relative_eq!(ur.manipulability(), det, max_relative = 1e-9);
    }

    /// Screw commands are realised exactly at regular configurations.
    #[test]
    fn screw_commands_are_realised() {
        let mut rng = Lcg::new(24);
        let e_m_c = Pose::new(Vector3::new(0.0, 0.05, 0.08), ThetaU::new(0.1, 0.0, 0.0));
        let mut arm = SerialArm::ur5e().with_camera(e_m_c).expect("camera");
        let mut j = DMatrix::zeros(6, 6);
        let mut count = 0;
        while count < 100 {
            let q = random_q(&mut rng, &arm);
            arm.set_joint_positions(&q).expect("limits");
            if arm.manipulability() < 1e-2 {
                continue;
            }
            count += 1;
            let v = Screw::from_fn(|_, _| rng.range(-0.05, 0.05));
            for cmd in [Command::CameraScrew(v), Command::EndEffectorScrew(v), Command::FixedFrameScrew(v)] {
                let mut a = arm.clone();
                let rep = a.step(&cmd, 1e-3).expect("step");
                assert_eq!(rep.saturation, 1.0);
                // The joint velocity applied, recovered from the motion.
                let qd: Vec<f64> = a.joint_positions().iter().zip(&q).map(|(x, y)| (x - y) / 1e-3).collect();
                let realised = match cmd {
                    Command::CameraScrew(_) => {
                        arm.camera_jacobian(&mut j).expect("shape");
                        &j * nalgebra::DVector::from_vec(qd)
                    }
                    Command::EndEffectorScrew(_) => {
                        arm.e_j_e(&mut j).expect("shape");
                        &j * nalgebra::DVector::from_vec(qd)
                    }
                    _ => {
                        arm.geometric_jacobian(&mut j).expect("shape");
                        &j * nalgebra::DVector::from_vec(qd)
                    }
                };
                for r in 0..6 {
                    assert!((realised[r] - v[r]).abs() < 1e-9, "{cmd:?}");
                }
                if let Command::CameraScrew(_) = cmd {
                    assert_relative_eq!(rep.applied_camera_screw, v, epsilon = 1e-9);
                }
            }
        }
    }

    /// Integration: joint-space Euler steps with a constant q̇ add up
    /// exactly; a joint reaching its limit stops there and is reported.
    #[test]
    fn integration_and_joint_limits() {
        let mut arm = SerialArm::puma560();
        let qd = [0.1, -0.2, 0.05, 0.3, -0.1, 0.2];
        let mut big = arm.clone();
        for _ in 0..10 {
            let rep = arm.step(&Command::Joints(&qd), 0.01).expect("step");
            assert!(rep.joint_limits.is_empty());
        }
        big.step(&Command::Joints(&qd), 0.1).expect("step");
        for (a, b) in arm.joint_positions().iter().zip(big.joint_positions()) {
            assert_relative_eq!(*a, *b, epsilon = 1e-15);
        }
        // Joint 5 (index 4) has limits ±100°: drive it there.
        let mut arm = SerialArm::puma560();
        let lim = 100f64.to_radians();
        let cmd = [0.0, 0.0, 0.0, 0.1, 1.0, 0.0];
        let mut steps = 0;
        let reached = loop {
            let rep = arm.step(&Command::Joints(&cmd), 0.1).expect("step");
            steps += 1;
            if let Some(j) = rep.joint_limit_reached() {
                break (j, rep);
            }
            assert!(steps < 100);
        };
        assert_eq!(reached.0, 4);
        assert_eq!(reached.1.joint_limits.len(), 1);
        assert_eq!(arm.joint_positions()[4], lim);
        // Still pushing: stays at the limit, reported again, others move.
        let q3 = arm.joint_positions()[3];
        let rep = arm.step(&Command::Joints(&cmd), 0.1).expect("step");
        assert!(rep.joint_limits.contains(4));
        assert_eq!(arm.joint_positions()[4], lim);
        assert_relative_eq!(arm.joint_positions()[3], q3 + 0.01, epsilon = 1e-15);
        // The applied screw only contains the moving joint.
        let mut j = DMatrix::zeros(6, 6);
        let mut before = arm.clone();
        before
            .set_joint_positions(&{
                let mut q = arm.joint_positions().to_vec();
                q[3] = q3;
                q
            })
            .expect("limits");
        before.camera_jacobian(&mut j).expect("shape");
        for r in 0..6 {
            assert_relative_eq!(rep.applied_camera_screw[r], j[(r, 3)] * 0.1, epsilon = 1e-12);
        }
        // Moving away from the limit is allowed.
        let rep = arm.step(&Command::Joints(&[0.0, 0.0, 0.0, 0.0, -1.0, 0.0]), 0.1).expect("step");
        assert!(rep.joint_limits.is_empty());
        assert!(arm.joint_positions()[4] < lim);
    }

    /// Per-joint velocity bounds scale the whole vector by one factor.
    #[test]
    fn velocity_saturation_keeps_direction() {
        let mut rng = Lcg::new(25);
        let mut arm = SerialArm::ur5e();
        arm.set_joint_positions(&[0.3, -1.2, 1.5, -0.8, 1.1, 0.4]).expect("limits");
        // Joint 2 at 2π rad/s against a bound of π: factor 1/2.
        let cmd = [1.0, 2.0 * PI, -0.5, 0.0, 0.2, 0.1];
        let mut a = arm.clone();
        let rep = a.step(&Command::Joints(&cmd), 0.01).expect("step");
        assert!(rep.saturated());
        assert_relative_eq!(rep.saturation, 0.5, epsilon = 1e-15);
        for ((q1, q0), c) in a.joint_positions().iter().zip(arm.joint_positions()).zip(cmd) {
            assert_relative_eq!((q1 - q0) / 0.01, 0.5 * c, epsilon = 1e-9);
        }
        for _ in 0..100 {
            let cmd: Vec<f64> = (0..6).map(|_| rng.range(-8.0, 8.0)).collect();
            let mut a = arm.clone();
            let rep = a.step(&Command::Joints(&cmd), 1e-3).expect("step");
            assert!(rep.saturation > 0.0 && rep.saturation <= 1.0);
            let qd: Vec<f64> =
                a.joint_positions().iter().zip(arm.joint_positions()).map(|(x, y)| (x - y) / 1e-3).collect();
            let peak = qd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(peak <= PI + 1e-9);
            for (v, c) in qd.iter().zip(&cmd) {
                assert!((v - rep.saturation * c).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn bad_input_is_rejected() {
        assert!(matches!(SerialArm::new("x", &[]), Err(SimError::InvalidDh { .. })));
        let j = DhJoint::revolute(0.1, 0.0, 0.0, 0.0);
        assert!(SerialArm::new("x", &[j; MAX_JOINTS + 1]).is_err());
        assert!(SerialArm::new("x", &[j; MAX_JOINTS]).is_ok());
        let mut bad = j;
        bad.a = f64::NAN;
        assert!(matches!(SerialArm::new("x", &[j, bad]), Err(SimError::InvalidDh { joint: 1, .. })));
        let bad = j.with_limit(JointLimit { min: 1.0, max: -1.0 });
        assert!(SerialArm::new("x", &[bad]).is_err());
        let bad = j.with_max_velocity(0.0);
        assert!(SerialArm::new("x", &[bad]).is_err());
        let bad = j.with_max_velocity(f64::NAN);
        assert!(SerialArm::new("x", &[bad]).is_err());
        assert!(SerialArm::new("puma", &SerialArm::puma560_table()).is_ok());
        assert!(SerialArm::new("ur5e", &SerialArm::ur5e_table()).is_ok());
        // Initial q clamped into the limits.
        let p = DhJoint::prismatic(0.0, 0.0, 0.0, 0.0).with_limit(JointLimit { min: 0.1, max: 0.5 });
        let arm = SerialArm::new("p", &[p]).expect("valid");
        assert_eq!(arm.joint_positions(), &[0.1]);

        let mut arm = SerialArm::ur5e();
        let q0 = arm.joint_positions().to_vec();
        assert!(matches!(arm.step(&Command::Joints(&[0.0; 5]), 0.1), Err(SimError::JointCount { .. })));
        assert!(matches!(
            arm.step(&Command::Joints(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]), 0.1),
            Err(SimError::NonFinite { .. })
        ));
        let nan = Screw::new(0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0);
        for cmd in [Command::CameraScrew(nan), Command::EndEffectorScrew(nan), Command::FixedFrameScrew(nan)] {
            assert!(matches!(arm.step(&cmd, 0.1), Err(SimError::NonFinite { .. })));
        }
        assert!(arm.step(&Command::Joints(&[0.0; 6]), f64::NAN).is_err());
        assert!(arm.step(&Command::Joints(&[0.0; 6]), 0.0).is_err());
        assert_eq!(arm.joint_positions(), q0.as_slice());
        assert!(arm.set_joint_positions(&[0.0; 7]).is_err());
        assert!(arm.set_joint_positions(&[7.0, 0.0, 0.0, 0.0, 0.0, 0.0]).is_err());
        assert!(arm.set_joint_positions(&[f64::INFINITY, 0.0, 0.0, 0.0, 0.0, 0.0]).is_err());
        assert!(arm.fk(&[0.0; 3]).is_err());
        assert!(arm.fk(&[f64::NAN; 6]).is_err());
        assert!(arm.set_max_velocities(&[1.0; 5]).is_err());
        assert!(arm.set_max_velocities(&[1.0, 1.0, 1.0, 1.0, 1.0, -1.0]).is_err());
        assert!(arm.set_max_velocities(&[f64::INFINITY; 6]).is_ok());
        let mut m = DMatrix::zeros(6, 5);
        assert!(matches!(arm.f_j_e(&mut m), Err(SimError::OutputShape { .. })));
        assert!(arm.e_j_e(&mut m).is_err());
        assert!(arm.camera_jacobian(&mut m).is_err());
        let mut badpose = Pose::identity();
        badpose.translation.y = f64::NAN;
        assert!(SerialArm::ur5e().with_camera(badpose).is_err());
        assert!(SerialArm::ur5e().with_base(badpose).is_err());
        assert!(SerialArm::ur5e().with_singularity_threshold(-1.0).is_err());
        // A singular configuration with a screw command does not blow up.
        let mut ur = SerialArm::ur5e();
        let rep = ur.step(&Command::CameraScrew(Screw::new(0.0, 0.0, 0.1, 0.0, 0.0, 0.0)), 0.01).expect("step");
        assert!(rep.singular);
        assert!(ur.joint_positions().iter().all(|q| q.is_finite()));
    }
}
