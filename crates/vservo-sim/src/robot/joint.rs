//! The joints of a serial arm: one joint's transform from its parent
//! link frame to its child link frame at joint position `q`, either from a
//! standard Denavit-Hartenberg row ([`DhJoint`]) or, as in a URDF file,
//! from a fixed origin and a motion along or about an axis
//! ([`AxisJoint`]). [`ArmJoint`] is either; a
//! [`SerialArm`](super::SerialArm) is a chain of them.

use super::JointLimit;
use crate::error::{Result, SimError};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use vservo_core::Pose;

/// Kind of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rotation about `z_{i−1}` by `θ = q + theta` (rad).
    Revolute,
    /// Translation along `z_{i−1}` by `d = q + d` (m).
    Prismatic,
}

/// One row of a standard (distal) Denavit-Hartenberg table, with the
/// joint's position and velocity limits.
///
/// The transform from link frame `i−1` to link frame `i` is
///
/// ```text
/// (i−1)_m_i = Rz(θ) · Tz(d) · Tx(a) · Rx(α)
/// ```
///
/// (Denavit & Hartenberg 1955; the convention of Corke, *Robotics, Vision
/// and Control*, §7.2). For a revolute joint `θ = q + theta` and `d` is
/// constant; for a prismatic joint `d = q + d` and `θ = theta` is constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhJoint {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Link length `a` (m), along `x_i`.
    pub a: f64,
    /// Link twist `α` (rad), about `x_i`.
    pub alpha: f64,
    /// Link offset `d` (m) along `z_{i−1}`: constant for a revolute joint,
    /// added to `q` for a prismatic one.
    pub d: f64,
    /// Joint angle `θ` (rad) about `z_{i−1}`: the offset added to `q` for a
    /// revolute joint, constant for a prismatic one.
    pub theta: f64,
    /// Position limits of `q` (rad or m).
    pub limit: JointLimit,
    /// Bound on `|q̇|` (rad/s or m/s); `+∞` for none.
    pub max_velocity: f64,
}

impl DhJoint {
    /// A revolute joint `(a, α, d, θ offset)`, unlimited.
    pub fn revolute(a: f64, alpha: f64, d: f64, theta_offset: f64) -> Self {
        Self {
            kind: JointKind::Revolute,
            a,
            alpha,
            d,
            theta: theta_offset,
            limit: JointLimit::UNLIMITED,
            max_velocity: f64::INFINITY,
        }
    }

    /// A prismatic joint `(a, α, θ, d offset)`, unlimited.
    pub fn prismatic(a: f64, alpha: f64, theta: f64, d_offset: f64) -> Self {
        Self {
            kind: JointKind::Prismatic,
            a,
            alpha,
            d: d_offset,
            theta,
            limit: JointLimit::UNLIMITED,
            max_velocity: f64::INFINITY,
        }
    }

    /// The same joint with position limits.
    pub fn with_limit(mut self, limit: JointLimit) -> Self {
        self.limit = limit;
        self
    }

    /// The same joint with a velocity bound (rad/s or m/s).
    pub fn with_max_velocity(mut self, max_velocity: f64) -> Self {
        self.max_velocity = max_velocity;
        self
    }

    /// The link transform `(i−1)_m_i` at joint position `q`.
    pub fn transform(&self, q: f64) -> Pose {
        let (theta, d) = match self.kind {
            JointKind::Revolute => (q + self.theta, self.d),
            JointKind::Prismatic => (self.theta, q + self.d),
        };
        let (st, ct) = theta.sin_cos();
        let (sa, ca) = self.alpha.sin_cos();
        #[rustfmt::skip]
        let r = Matrix3::new(
            ct, -st * ca,  st * sa,
            st,  ct * ca, -ct * sa,
            0.0,      sa,       ca,
        );
        Pose::from_parts(Vector3::new(self.a * ct, self.a * st, d), Rotation3::from_matrix_unchecked(r))
    }
}

/// A joint given as in a URDF file (`<joint>`, ROS REP 103/URDF spec):
/// the child link frame is `parent_m_child(q) = origin · motion(q)`, with
/// `origin` the fixed pose of the joint frame in the parent link frame
/// (`<origin xyz rpy>`) and `motion(q)` a rotation by `q` about the unit
/// `axis` (revolute, continuous) or a translation by `q·axis` (prismatic),
/// `axis` expressed in the joint frame (`<axis xyz>`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisJoint {
    /// Revolute (continuous joints are revolute without limits) or prismatic.
    pub kind: JointKind,
    /// Pose of the joint frame in the parent link frame (m, rotation).
    pub origin: Pose,
    /// Unit axis of the motion, in the joint frame.
    pub axis: Vector3<f64>,
    /// Position limits of `q` (rad or m).
    pub limit: JointLimit,
    /// Bound on `|q̇|` (rad/s or m/s); `+∞` for none.
    pub max_velocity: f64,
}

impl AxisJoint {
    /// A joint of `kind` at `origin` moving about/along `axis` (normalised
    /// here; a zero or non-finite axis is refused by
    /// [`SerialArm::from_joints`](super::SerialArm::from_joints)),
    /// unlimited.
    pub fn new(kind: JointKind, origin: Pose, axis: Vector3<f64>) -> Self {
        let n = axis.norm();
        let axis = if n > 0.0 { axis / n } else { axis };
        Self { kind, origin, axis, limit: JointLimit::UNLIMITED, max_velocity: f64::INFINITY }
    }

    /// The same joint with position limits.
    pub fn with_limit(mut self, limit: JointLimit) -> Self {
        self.limit = limit;
        self
    }

    /// The same joint with a velocity bound (rad/s or m/s).
    pub fn with_max_velocity(mut self, max_velocity: f64) -> Self {
        self.max_velocity = max_velocity;
        self
    }

    /// The motion of the joint at `q` (in the joint frame).
    fn motion(&self, q: f64) -> Pose {
        match self.kind {
            JointKind::Revolute => {
                Pose::from_parts(Vector3::zeros(), Rotation3::from_axis_angle(&Unit::new_unchecked(self.axis), q))
            }
            JointKind::Prismatic => Pose::from_translation(self.axis * q),
        }
    }

    /// The link transform `parent_m_child = origin · motion(q)`.
    pub fn transform(&self, q: f64) -> Pose {
        self.origin * self.motion(q)
    }
}

/// One joint of a [`SerialArm`](super::SerialArm): a DH row or a URDF-style
/// origin-and-axis joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArmJoint {
    /// A standard DH row: the motion is about / along `z` of the parent
    /// link frame.
    Dh(DhJoint),
    /// A fixed origin, then the motion about / along an axis.
    Axis(AxisJoint),
}

impl From<DhJoint> for ArmJoint {
    fn from(j: DhJoint) -> Self {
        ArmJoint::Dh(j)
    }
}

impl From<AxisJoint> for ArmJoint {
    fn from(j: AxisJoint) -> Self {
        ArmJoint::Axis(j)
    }
}

impl ArmJoint {
    /// Revolute or prismatic.
    pub fn kind(&self) -> JointKind {
        match self {
            ArmJoint::Dh(j) => j.kind,
            ArmJoint::Axis(j) => j.kind,
        }
    }

    /// Position limits of `q` (rad or m).
    pub fn limit(&self) -> JointLimit {
        match self {
            ArmJoint::Dh(j) => j.limit,
            ArmJoint::Axis(j) => j.limit,
        }
    }

    /// Bound on `|q̇|` (rad/s or m/s).
    pub fn max_velocity(&self) -> f64 {
        match self {
            ArmJoint::Dh(j) => j.max_velocity,
            ArmJoint::Axis(j) => j.max_velocity,
        }
    }

    pub(crate) fn set_max_velocity(&mut self, v: f64) {
        match self {
            ArmJoint::Dh(j) => j.max_velocity = v,
            ArmJoint::Axis(j) => j.max_velocity = v,
        }
    }

    /// The link transform `parent_m_child` at `q`.
    pub fn transform(&self, q: f64) -> Pose {
        match self {
            ArmJoint::Dh(j) => j.transform(q),
            ArmJoint::Axis(j) => j.transform(q),
        }
    }

    /// From the parent link pose `f_m_parent`: the joint axis and a point
    /// on it, both in `f`, and the child link pose `f_m_child(q)` — what
    /// one column of the geometric Jacobian needs.
    pub(crate) fn chain_step(&self, f_m_parent: &Pose, q: f64) -> (Vector3<f64>, Vector3<f64>, Pose) {
        match self {
            ArmJoint::Dh(j) => {
                (f_m_parent.rotation * Vector3::z(), f_m_parent.translation, *f_m_parent * j.transform(q))
            }
            ArmJoint::Axis(j) => {
                let f_m_j = *f_m_parent * j.origin;
                (f_m_j.rotation * j.axis, f_m_j.translation, f_m_j * j.motion(q))
            }
        }
    }

    pub(crate) fn validate(&self, i: usize) -> Result<()> {
        let bad = |reason| Err(SimError::InvalidDh { joint: i, reason });
        match self {
            ArmJoint::Dh(j) => {
                if ![j.a, j.alpha, j.d, j.theta].iter().all(|v| v.is_finite()) {
                    return bad("non-finite DH parameter");
                }
            }
            ArmJoint::Axis(j) => {
                if !j.origin.is_finite() {
                    return bad("non-finite joint origin");
                }
                let unit = (j.axis.norm() - 1.0).abs() < 1e-9;
                if !unit {
                    return bad("the joint axis must be a non-zero finite vector");
                }
            }
        }
        let l = self.limit();
        if l.min.is_nan() || l.max.is_nan() || l.min > l.max {
            return bad("joint limits must satisfy min <= max (no NaN)");
        }
        let v = self.max_velocity();
        if v.is_nan() || v <= 0.0 {
            return bad("max velocity must be > 0 (+inf for none)");
        }
        Ok(())
    }
}
