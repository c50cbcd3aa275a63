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
#[path = "serial_arm_tests.rs"]
mod tests;
