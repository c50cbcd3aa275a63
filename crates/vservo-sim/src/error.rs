//! The error type of the simulation crate.

use crate::command::CommandFrame;
use thiserror::Error;

/// Result alias for fallible operations of `vservo-sim`.
pub type Result<T, E = SimError> = core::result::Result<T, E>;

/// Everything that can go wrong when building or driving a simulated robot
/// or target.
///
/// Every robot validates its inputs before changing its state: when a call
/// returns an error, the robot is left exactly as it was (no partial step,
/// no NaN stored).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// An error of the mathematics layer (`vservo-core`).
    #[error(transparent)]
    Core(#[from] vservo_core::Error),
    /// A scenario that breaks a rule of the schema (a scenario built in
    /// code: files are checked when they are parsed).
    #[error(transparent)]
    Scenario(#[from] Box<crate::scenario::error::ScenarioError>),
    /// The robot cannot take a velocity command expressed in this frame
    /// (for instance a fixed-frame screw for a pan-tilt head).
    #[error("the {robot} robot cannot take a command in the {frame:?} frame")]
    UnsupportedCommand {
        /// Kind of robot that rejected the command.
        robot: &'static str,
        /// Frame of the rejected command.
        frame: CommandFrame,
    },
    /// A joint vector (positions or velocities) has the wrong length.
    #[error("wrong length for {what}: expected {expected}, got {got}")]
    JointCount {
        /// Which vector.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A value is NaN or infinite where a finite number is required (a
    /// velocity command is never integrated when it is not finite).
    #[error("non-finite value in {what}")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A Denavit-Hartenberg table is not usable.
    #[error("invalid DH table at joint {joint}: {reason}")]
    InvalidDh {
        /// Index of the offending joint (0-based; 0 also for table-level
        /// problems such as an empty table).
        joint: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A URDF arm cannot be built (`[robot] model = { urdf = ... }`).
    #[error(transparent)]
    Urdf(#[from] crate::robot::UrdfError),
    /// A joint position lies outside the joint's limits.
    #[error("joint {joint} position {value} outside its limits [{min}, {max}]")]
    OutsideJointLimits {
        /// Index of the joint (in the robot's joint-position vector).
        joint: usize,
        /// Requested position (rad or m).
        value: f64,
        /// Lower limit.
        min: f64,
        /// Upper limit.
        max: f64,
    },
    /// No joint configuration within the limits puts the end-effector at
    /// the requested pose ([`crate::SerialArm::inverse_kinematics`]).
    #[error(
        "no joint configuration within the limits reaches the pose (closest: {position:.3e} m, {angle_deg:.3e}° away)"
    )]
    Unreachable {
        /// Remaining position error (m).
        position: f64,
        /// Remaining rotation error (°).
        angle_deg: f64,
    },
    /// A scalar or structural parameter is outside its valid domain.
    #[error("invalid {what}: {reason}")]
    InvalidParameter {
        /// Which parameter.
        what: &'static str,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// An error of the image layer (`vservo-image`: rendering, a frame
    /// that cannot be measured at all).
    /// (The image error's message: `ImageError` holds an `io::Error`,
    /// which is neither `Clone` nor `PartialEq`.)
    #[error("image: {0}")]
    Image(String),
    /// The desired features of a camera-in-the-loop run cannot be measured
    /// on the frame rendered at the desired pose.
    #[error("the desired frame cannot be measured: {reason}")]
    DesiredFrame {
        /// Why (which dot, or the region).
        reason: String,
    },
    /// A caller-owned output matrix does not have the required shape.
    #[error("output matrix for {what} must be {rows}x{cols}, got {got_rows}x{got_cols}")]
    OutputShape {
        /// Which output.
        what: &'static str,
        /// Required number of rows.
        rows: usize,
        /// Required number of columns.
        cols: usize,
        /// Rows of the given matrix.
        got_rows: usize,
        /// Columns of the given matrix.
        got_cols: usize,
    },
}

impl From<vservo_image::ImageError> for SimError {
    fn from(e: vservo_image::ImageError) -> Self {
        match e {
            vservo_image::ImageError::Core(e) => SimError::Core(e),
            e => SimError::Image(e.to_string()),
        }
    }
}

/// `Err(SimError::NonFinite)` unless every value is finite.
pub(crate) fn ensure_finite(what: &'static str, values: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) { Ok(()) } else { Err(SimError::NonFinite { what }) }
}

/// `Err(SimError::InvalidParameter)` unless `dt` is finite and positive.
pub(crate) fn ensure_dt(dt: f64) -> Result<()> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidParameter { what: "dt", reason: "the time step must be finite and > 0 s" })
    }
}
