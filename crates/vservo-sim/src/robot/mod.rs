//! Simulated robots behind one trait, [`Robot`].
//!
//! A robot carries a camera (eye-in-hand) or moves an object in front of a
//! fixed camera (eye-to-hand). It takes a velocity [`Command`] in a named
//! frame, applies its velocity limits, integrates over a time step and
//! reports what it actually did in a [`StepReport`].
//!
//! # Frames and conventions
//!
//! * `f`: the fixed frame (world or robot base), `e`: the end-effector,
//!   `c`: the camera, `o`: an object. A transform `a_m_b` maps coordinates
//!   from `b` to `a` (see [`vservo_core::geometry`]).
//! * A screw is `(v, ω)`: linear velocity (m/s) then angular velocity
//!   (rad/s).
//! * The *camera Jacobian* `c_J` ([`Robot::camera_jacobian`], `6 x n`) maps
//!   the robot's velocity inputs `q̇` to the **camera screw relative to the
//!   observed scene, expressed in the camera frame at the camera origin**,
//!   so that for every robot
//!
//!   ```text
//!   ṡ = L_s c_J q̇ + ∂s/∂t
//!   ```
//!
//!   (seed 000, "Eye-in-Hand system / Eye-to-Hand system"). Eye-in-hand:
//!   `c_J = c_V_e e_J_e`. Eye-to-hand: `c_J = −c_V_f f_J_e` (the camera is
//!   still and the object moves, hence the sign change of the seed).
//!
//! # Allocation
//!
//! A step performs no heap allocation: joint vectors live in fixed arrays of
//! [`MAX_JOINTS`] entries and Jacobians in fixed-size matrices padded with
//! zero columns. Only the caller-owned output of
//! [`Robot::camera_jacobian`] is a `DMatrix`, which the caller builds once.

mod common;
mod eye_to_hand;
mod free_camera;
mod inverse_kinematics;
mod joint;
mod pan_tilt;
mod serial_arm;
mod unicycle;
mod urdf;

pub use eye_to_hand::EyeToHand;
pub use free_camera::FreeCamera;
pub use joint::{ArmJoint, AxisJoint, DhJoint, JointKind};
pub use pan_tilt::PanTilt;
pub use serial_arm::SerialArm;
pub use unicycle::{BaseIntegration, Unicycle};
pub use urdf::{UrdfError, arm_from_urdf};

pub use crate::command::{Command, CommandFrame};
use crate::error::{Result, SimError};
use nalgebra::DMatrix;
use vservo_core::{Pose, Screw};

/// The largest number of joints (velocity inputs and joint positions) a
/// simulated robot may have. Joint vectors are stored in `[f64; MAX_JOINTS]`
/// so that a step never allocates.
pub const MAX_JOINTS: usize = 8;

/// Position limits of one joint: `min ≤ q ≤ max` (rad or m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimit {
    /// Lower limit (rad or m), possibly `-∞`.
    pub min: f64,
    /// Upper limit (rad or m), possibly `+∞`.
    pub max: f64,
}

impl JointLimit {
    /// No limit: `(-∞, +∞)`.
    pub const UNLIMITED: JointLimit = JointLimit { min: f64::NEG_INFINITY, max: f64::INFINITY };

    /// Limits `[min, max]`; rejects NaN and `min > max`. Infinite bounds are
    /// allowed.
    pub fn new(min: f64, max: f64) -> Result<Self> {
        if min.is_nan() || max.is_nan() {
            return Err(SimError::NonFinite { what: "joint limit" });
        }
        if min > max {
            return Err(SimError::InvalidParameter { what: "joint limit", reason: "min must not exceed max" });
        }
        Ok(Self { min, max })
    }

    /// Symmetric limits `[-bound, bound]`.
    pub fn symmetric(bound: f64) -> Result<Self> {
        Self::new(-bound, bound)
    }

    /// Limits given in degrees, stored in radians.
    pub fn from_degrees(min_deg: f64, max_deg: f64) -> Result<Self> {
        Self::new(min_deg.to_radians(), max_deg.to_radians())
    }

    /// True when `min ≤ q ≤ max`.
    pub fn contains(&self, q: f64) -> bool {
        q >= self.min && q <= self.max
    }

    /// `q` clamped into `[min, max]`.
    pub fn clamp(&self, q: f64) -> f64 {
        q.max(self.min).min(self.max)
    }
}

/// A small set of joint indices (`0..32`), used to report which joints hit
/// a limit during a step. Indices refer to [`Robot::joint_positions`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct JointSet(u32);

impl JointSet {
    /// The empty set.
    pub const EMPTY: JointSet = JointSet(0);

    /// Adds joint `i` (ignored if `i ≥ 32`).
    pub fn insert(&mut self, i: usize) {
        if i < 32 {
            self.0 |= 1 << i;
        }
    }

    /// True when joint `i` is in the set.
    pub fn contains(&self, i: usize) -> bool {
        i < 32 && self.0 & (1 << i) != 0
    }

    /// True when no joint is in the set.
    pub fn is_empty(&self) -> bool {
        self.0 == 0
    }

    /// Number of joints in the set.
    pub fn len(&self) -> usize {
        self.0.count_ones() as usize
    }

    /// The lowest joint index in the set.
    pub fn first(&self) -> Option<usize> {
        (self.0 != 0).then(|| self.0.trailing_zeros() as usize)
    }

    /// The joint indices in increasing order.
    pub fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        (0..32).filter(|i| self.contains(*i))
    }
}

/// What a robot actually did during one [`Robot::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// The camera screw actually applied during the step, after velocity
    /// saturation and joint-limit stops, in the camera frame at the camera
    /// origin (m/s, rad/s): `c_J q̇_applied`, with `c_J` evaluated at the
    /// configuration at the start of the step (for a free camera: the
    /// saturated screw itself). For an eye-to-hand robot it is the camera
    /// motion relative to the carried object.
    pub applied_camera_screw: Screw,
    /// The common factor `k ∈ (0, 1]` by which the whole command was scaled
    /// to respect the velocity limits (`applied = k · commanded`, direction
    /// kept); `1` when no limit was active.
    pub saturation: f64,
    /// Joints that reached a position limit during the step and were
    /// stopped there.
    pub joint_limits: JointSet,
    /// True when the configuration at the start of the step is singular
    /// (see [`Robot::singularity`]).
    pub singular: bool,
}

impl StepReport {
    /// True when the velocity limits scaled the command down.
    pub fn saturated(&self) -> bool {
        self.saturation < 1.0
    }

    /// The lowest-index joint that reached a limit, if any.
    pub fn joint_limit_reached(&self) -> Option<usize> {
        self.joint_limits.first()
    }
}

/// A singularity measure and the threshold below which the configuration is
/// reported as singular.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Singularity {
    /// The measure: for arms the manipulability `√det(J Jᵀ)` of `e_J_e`
    /// (Yoshikawa 1985; the product of the singular values, `√det(JᵀJ)` when
    /// `n < 6`); for other robots the product of the singular values of the
    /// camera Jacobian. `0` at a singularity.
    pub measure: f64,
    /// Threshold; the configuration is singular when `measure < threshold`.
    pub threshold: f64,
}

impl Singularity {
    /// True when `measure < threshold`.
    pub fn is_singular(&self) -> bool {
        self.measure < self.threshold
    }
}

/// How the camera is mounted: the one type of `vservo-core`
/// ([`vservo_core::control::Mounting`]), which the control law also takes.
pub use vservo_core::control::Mounting;

/// A simulated robot (seed 000, "Robot kinematics", "Eye-in-Hand system /
/// Eye-to-Hand system").
///
/// The trait is object-safe, so scenario code can hold a `Box<dyn Robot>`.
/// Every method that changes the state validates its inputs first and
/// leaves the robot untouched on error.
pub trait Robot {
    /// Kind of robot, for messages and records (`"FreeCamera"`,
    /// `"PanTilt"`, or the arm's model name).
    fn name(&self) -> &str;

    /// Whether the camera is carried by the robot or fixed.
    fn mounting(&self) -> Mounting;

    /// Number of velocity inputs `n` (length of a [`Command::Joints`]
    /// vector and number of columns of [`Robot::camera_jacobian`]).
    fn dof(&self) -> usize;

    /// The configuration variables (rad or m). For arms these are the `n`
    /// joint positions; a unicycle has `[x, y, θ, pan]` (4 values for 3
    /// inputs); a free camera has none (its state is [`Robot::f_m_c`]).
    fn joint_positions(&self) -> &[f64];

    /// Sets the configuration variables (same layout as
    /// [`Robot::joint_positions`]); rejects a wrong length, non-finite
    /// values and positions outside [`Robot::joint_limits`].
    fn set_joint_positions(&mut self, q: &[f64]) -> Result<()>;

    /// Position limits, one per entry of [`Robot::joint_positions`].
    fn joint_limits(&self) -> &[JointLimit];

    /// True when [`Robot::step`] takes a command in `frame`.
    fn accepts(&self, frame: CommandFrame) -> bool;

    /// Applies `command` for `dt` seconds: validates it (frame accepted,
    /// length, finiteness, `dt > 0`), maps it to joint velocities, scales
    /// the whole vector by one common factor `≤ 1` to respect the velocity
    /// limits, integrates (joints: `q ← q + q̇ dt`, stopping at position
    /// limits; Cartesian bodies: the exponential map) and reports what was
    /// applied.
    fn step(&mut self, command: &Command<'_>, dt: f64) -> Result<StepReport>;

    /// The current camera pose in the fixed frame, `f_m_c`.
    fn f_m_c(&self) -> Pose;

    /// Writes the `6 x n` camera Jacobian `c_J` into `out` (which must be
    /// `6 x dof()`): the camera screw relative to the scene, in the camera
    /// frame, produced by unit joint velocities, so that
    /// `ṡ = L_s c_J q̇ + ∂s/∂t`. Eye-in-hand: `c_V_e e_J_e`; eye-to-hand:
    /// `−c_V_f f_J_e`.
    fn camera_jacobian(&self, out: &mut DMatrix<f64>) -> Result<()>;

    /// The singularity measure of the current configuration.
    fn singularity(&self) -> Singularity;

    /// For an eye-to-hand robot, the pose `f_m_o` of the object it carries;
    /// `None` for eye-in-hand robots.
    fn carried_object(&self) -> Option<Pose> {
        None
    }
}
