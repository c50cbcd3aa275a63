//! # vservo-sim
//!
//! Simulation for vservo: robots that carry a camera (or move an object in
//! front of a fixed one) and targets that move in the world. This crate
//! integrates the motion; the scenario files, the loop runner and the
//! recorder are built on top of it.
//!
//! * [`robot`]: the [`Robot`] trait and its implementations —
//!   [`FreeCamera`] (free-flying camera, exponential map),
//!   [`PanTilt`] (2 joints), [`SerialArm`] (Denavit-Hartenberg arms, with
//!   the Puma 560 and UR5e models), [`EyeToHand`] (fixed camera, object on
//!   an arm) and [`Unicycle`] (mobile base with a pan camera).
//! * [`target`]: the motion `f_m_o(t)` of an observed object (static,
//!   constant velocity, sinusoidal).
//!
//! ## Conventions
//!
//! Those of `vservo-core`: a transform `a_m_b` maps coordinates from frame
//! `b` to frame `a`; a screw is `(v, ω)` in m/s and rad/s, expressed in the
//! camera frame at the camera origin unless its name says otherwise;
//! frames are `f` (fixed/world), `e` (end-effector), `c` (camera), `o`
//! (object). Every robot exposes `f_m_c()` and a camera Jacobian `c_J`
//! with `ṡ = L_s c_J q̇ + ∂s/∂t`, so one control pipeline drives them all.
//!
//! ## Example
//!
//! ```
//! use vservo_core::{Pose, Screw};
//! use vservo_sim::robot::{Command, Robot, SerialArm};
//!
//! let mut arm = SerialArm::ur5e();
//! arm.set_joint_positions(&[0.3, -1.2, 1.5, -0.8, 1.1, 0.4])?;
//! let v = Screw::new(0.0, 0.0, 0.05, 0.0, 0.0, 0.1); // camera screw
//! let report = arm.step(&Command::CameraScrew(v), 0.01)?;
//! assert!(!report.saturated() && report.joint_limits.is_empty());
//! let f_m_c: Pose = arm.f_m_c();
//! # let _ = f_m_c;
//! # Ok::<(), vservo_sim::SimError>(())
//! ```

pub mod command;
pub mod error;
pub mod robot;
pub mod runner;
pub mod scenario;
pub mod target;

pub use error::{Result, SimError};
pub use robot::{
    ArmJoint, AxisJoint, Command, CommandFrame, DhJoint, EyeToHand, FreeCamera, JointKind, JointLimit, JointSet,
    MAX_JOINTS, Mounting, PanTilt, Robot, SerialArm, Singularity, StepReport, Unicycle,
};
pub use target::{Motion, SinusoidKind, Target, VelocityFrame};
