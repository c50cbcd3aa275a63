//! Serial arms from URDF files (the ROS Unified Robot Description Format,
//! <http://wiki.ros.org/urdf/XML/joint>): the joints on the path from a
//! base link to a tip link become a chain of [`AxisJoint`]s
//! (`parent_m_child(q) = origin(xyz, rpy) · motion(axis, q)`), fixed joints
//! folded into the next moving joint's origin (or into the tip pose after
//! the last one). The XML is read by `urdf-rs`; the chain, its forward
//! kinematics and its Jacobian are [`SerialArm`]'s.

use super::joint::{ArmJoint, AxisJoint, JointKind};
use super::{JointLimit, MAX_JOINTS, SerialArm};
use crate::error::SimError;
use nalgebra::Vector3;
use vservo_core::Pose;

/// What is wrong with a URDF arm.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UrdfError {
    /// The text is not a URDF document `urdf-rs` can read.
    #[error("cannot read the URDF: {0}")]
    Parse(String),
    /// The base or tip link is not in the file.
    #[error("no link `{0}` in the URDF")]
    MissingLink(String),
    /// Walking up from the tip never reaches the base.
    #[error("no chain of joints from `{base}` down to `{tip}`: `{tip}` is not a descendant of `{base}`")]
    NoChain {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },
    /// A joint on the chain is not usable (its name and why).
    #[error("joint `{joint}`: {reason}")]
    Joint {
        /// The joint's name.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// The chain has no moving joint or more than [`MAX_JOINTS`].
    #[error("the chain from `{base}` to `{tip}` has {count} moving joints: a serial arm needs 1 to {MAX_JOINTS}")]
    JointCount {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
        /// Moving joints found.
        count: usize,
    },
}

fn joint_error(joint: &str, reason: impl Into<String>) -> UrdfError {
    UrdfError::Joint { joint: joint.to_string(), reason: reason.into() }
}

/// The pose `<origin xyz rpy>`: `Tr(xyz) · Rz(yaw) Ry(pitch) Rx(roll)` (URDF
/// convention, rad and m).
fn origin(j: &urdf_rs::Joint) -> Result<Pose, UrdfError> {
    let (t, r) = (j.origin.xyz.0, j.origin.rpy.0);
    if !t.iter().chain(&r).all(|v| v.is_finite()) {
        return Err(joint_error(&j.name, "non-finite <origin> xyz or rpy"));
    }
    Ok(Pose::from_rpy(Vector3::from(t), r[0], r[1], r[2]))
}

/// The moving joint of `j` (`None` for a fixed joint), its limits and
/// velocity bound from `<limit>`.
fn moving(j: &urdf_rs::Joint, origin: Pose) -> Result<Option<AxisJoint>, UrdfError> {
    use urdf_rs::JointType as T;
    let kind = match j.joint_type {
        T::Fixed => return Ok(None),
        T::Revolute | T::Continuous => JointKind::Revolute,
        T::Prismatic => JointKind::Prismatic,
        ref other => {
            return Err(joint_error(
                &j.name,
                format!("type {other:?}: a serial arm takes revolute, continuous, prismatic and fixed joints"),
            ));
        }
    };
    let axis = Vector3::from(j.axis.xyz.0);
    if !(axis.iter().all(|v| v.is_finite()) && axis.norm() > 1e-12) {
        return Err(joint_error(&j.name, "the <axis> must be a finite non-zero vector"));
    }
    let l = &j.limit;
    let limit = if j.joint_type == T::Continuous {
        JointLimit::UNLIMITED
    } else {
        let ordered = l.lower < l.upper;
        if !ordered {
            return Err(joint_error(
                &j.name,
                format!("needs <limit lower upper> with lower < upper, got [{}, {}]", l.lower, l.upper),
            ));
        }
        JointLimit { min: l.lower, max: l.upper }
    };
    // URDF 1.0 gives velocity = 0 when <limit> is absent (continuous
    // joints): no bound.
    let v = l.velocity;
    if v.is_nan() || v < 0.0 {
        return Err(joint_error(&j.name, format!("<limit velocity> must be ≥ 0, got {v}")));
    }
    let max_velocity = if v > 0.0 { v } else { f64::INFINITY };
    Ok(Some(AxisJoint::new(kind, origin, axis).with_limit(limit).with_max_velocity(max_velocity)))
}

/// The serial arm of `text` (URDF XML) from link `base` to link `tip`:
/// `f` is the base link frame, `e` the tip link frame, each moving joint
/// one arm joint (revolute and continuous in rad, prismatic in m), with
/// its `<limit>` (position limits; `velocity` as the speed bound, none
/// when 0 or absent). The arm is named after the `<robot name>`.
///
/// Errors ([`SimError::Urdf`]): unreadable XML, a missing link, a tip
/// that does not descend from the base, a joint of another type
/// (floating, planar, spherical), a non-finite origin or axis, missing or
/// inverted limits, no moving joint or more than [`MAX_JOINTS`].
pub fn arm_from_urdf(text: &str, base: &str, tip: &str) -> Result<SerialArm, SimError> {
    Ok(chain(text, base, tip)?)
}

fn chain(text: &str, base: &str, tip: &str) -> Result<SerialArm, UrdfError> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| UrdfError::Parse(e.to_string()))?;
    for link in [base, tip] {
        if !robot.links.iter().any(|l| l.name == link) {
            return Err(UrdfError::MissingLink(link.to_string()));
        }
    }
    // Up from the tip: each link has at most one parent joint in a tree.
    let mut path = Vec::new();
    let mut link = tip;
    while link != base {
        let Some(j) = robot.joints.iter().find(|j| j.child.link == link) else {
            return Err(UrdfError::NoChain { base: base.into(), tip: tip.into() });
        };
        if path.len() > robot.joints.len() {
            return Err(UrdfError::NoChain { base: base.into(), tip: tip.into() });
        }
        path.push(j);
        link = &j.parent.link;
    }
    path.reverse();
    let mut joints: Vec<ArmJoint> = Vec::new();
    let mut fixed = Pose::identity();
    let mut any_fixed = false;
    for j in path {
        let o = origin(j)?;
        match moving(j, o)? {
            None => {
                fixed = fixed * o;
                any_fixed = true;
            }
            Some(mut a) => {
                a.origin = fixed * a.origin;
                (fixed, any_fixed) = (Pose::identity(), false);
                joints.push(a.into());
            }
        }
    }
    if joints.is_empty() || joints.len() > MAX_JOINTS {
        return Err(UrdfError::JointCount { base: base.into(), tip: tip.into(), count: joints.len() });
    }
    let name = if robot.name.is_empty() { "URDF arm".to_string() } else { robot.name.clone() };
    SerialArm::from_joints(name, &joints, any_fixed.then_some(fixed))
        .map_err(|e| UrdfError::Parse(format!("the chain is not a valid arm: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Robot;
    use nalgebra::DMatrix;
    use vservo_core::ThetaU;
    use vservo_core::geometry::log_map;
    use vservo_core::testing::Lcg;

    fn ur5e_urdf() -> &'static str {
        crate::scenario::builtin::urdf("ur5e").expect("built in")
    }

    fn random_q(rng: &mut Lcg, arm: &SerialArm) -> Vec<f64> {
        arm.joints()
            .iter()
            .map(|j| {
                let l = j.limit();
                let (lo, hi) = if l.min.is_finite() { (l.min, l.max) } else { (-3.0, 3.0) };
                rng.range(lo, hi)
            })
            .collect()
    }

    /// The UR5e URDF (written from the published DH parameters) is the
    /// built-in DH `ur5e`: forward kinematics and camera Jacobian agree to
    /// round-off at 200 random configurations; limits and speeds too.
    #[test]
    fn ur5e_urdf_is_the_dh_ur5e() {
        let e_m_c = Pose::new(Vector3::new(0.03, -0.02, 0.08), ThetaU::new(0.1, -0.2, 0.7));
        let mut urdf = arm_from_urdf(ur5e_urdf(), "base_link", "tool0").expect("valid").with_camera(e_m_c).expect("ok");
        let mut dh = SerialArm::ur5e().with_camera(e_m_c).expect("ok");
        assert_eq!(urdf.name(), "ur5e");
        assert_eq!(urdf.n_joints(), 6);
        assert_eq!(urdf.joint_limits(), dh.joint_limits());
        assert_eq!(urdf.max_velocities(), dh.max_velocities());
        let mut rng = Lcg::new(41);
        let (mut ju, mut jd) = (DMatrix::zeros(6, 6), DMatrix::zeros(6, 6));
        let (mut worst_t, mut worst_r, mut worst_j) = (0.0_f64, 0.0_f64, 0.0_f64);
        for _ in 0..200 {
            let q = random_q(&mut rng, &dh);
            urdf.set_joint_positions(&q).expect("in limits");
            dh.set_joint_positions(&q).expect("in limits");
            let (a, b) = (urdf.f_m_c(), dh.f_m_c());
            worst_t = worst_t.max((a.translation - b.translation).amax());
            worst_r = worst_r.max((a.rotation.matrix() - b.rotation.matrix()).amax());
            urdf.camera_jacobian(&mut ju).expect("shape");
            dh.camera_jacobian(&mut jd).expect("shape");
            worst_j = worst_j.max((&ju - &jd).amax());
        }
        println!("UR5e URDF vs DH: f_m_c {worst_t:.1e} m, {worst_r:.1e}; c_J {worst_j:.1e}");
        assert!(worst_t < 1e-12 && worst_r < 1e-12 && worst_j < 1e-12, "{worst_t:e} {worst_r:e} {worst_j:e}");
    }

    /// A URDF chain with fixed joints before, between and after the
    /// moving ones, tilted axes, a prismatic and a continuous joint.
    const MIXED: &str = r#"<?xml version="1.0"?>
<robot name="mixed">
  <link name="world"/> <link name="base"/> <link name="l1"/> <link name="l1b"/> <link name="l2"/>
  <link name="l3"/> <link name="l4"/> <link name="flange"/> <link name="tool"/> <link name="other"/>
  <joint name="mount" type="fixed"><parent link="world"/><child link="base"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.1 0.2 -0.3"/></joint>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.2" rpy="0 0 0.5"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="2"/></joint>
  <joint name="bracket" type="fixed"><parent link="l1"/><child link="l1b"/>
    <origin xyz="0.05 0 0.1" rpy="0.3 0 0"/></joint>
  <joint name="j2" type="revolute"><parent link="l1b"/><child link="l2"/>
    <origin xyz="0 0.1 0.3" rpy="1.4 0 0"/><axis xyz="0.3 1 -0.2"/>
    <limit lower="-2" upper="2" effort="1" velocity="1.5"/></joint>
  <joint name="slide" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.4 0 0" rpy="0 -0.4 0.2"/><axis xyz="1 0 0.5"/>
    <limit lower="-0.2" upper="0.3" effort="1" velocity="0.5"/></joint>
  <joint name="j4" type="continuous"><parent link="l3"/><child link="l4"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/></joint>
  <joint name="j5" type="revolute"><parent link="l4"/><child link="flange"/>
    <origin xyz="0.1 0.05 0" rpy="-0.7 0.1 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="3"/></joint>
  <joint name="tool" type="fixed"><parent link="flange"/><child link="tool"/>
    <origin xyz="0 0 0.12" rpy="0 0.5 0"/></joint>
  <joint name="side" type="fixed"><parent link="base"/><child link="other"/></joint>
</robot>"#;

    /// The geometric Jacobian of URDF chains matches a central difference
    /// of the forward kinematics (body screw of `f_m_e`) at 200 random
    /// configurations, and the chain is the product of its joints' URDF
    /// transforms.
    #[test]
    fn urdf_jacobian_matches_numerical_derivative() {
        let mut rng = Lcg::new(42);
        let arms = [
            arm_from_urdf(MIXED, "world", "tool").expect("valid"),
            arm_from_urdf(MIXED, "l1", "flange").expect("valid"),
            arm_from_urdf(ur5e_urdf(), "base_link", "tool0").expect("valid"),
        ];
        assert_eq!(arms[0].n_joints(), 5);
        assert_eq!(arms[1].n_joints(), 4);
        assert_eq!(arms[0].max_velocities(), &[2.0, 1.5, 0.5, f64::INFINITY, 3.0]);
        assert_eq!(arms[0].joints()[2].kind(), JointKind::Prismatic);
        assert_eq!(arms[0].joint_limits()[3], JointLimit::UNLIMITED);
        // f_m_e at q = 0 of the mixed chain, composed by hand from the file.
        let p = |x: f64, y: f64, z: f64, r: f64, pi: f64, ya: f64| Pose::from_rpy(Vector3::new(x, y, z), r, pi, ya);
        let by_hand = p(0.1, -0.2, 0.3, 0.1, 0.2, -0.3)
            * p(0.0, 0.0, 0.2, 0.0, 0.0, 0.5)
            * p(0.05, 0.0, 0.1, 0.3, 0.0, 0.0)
            * p(0.0, 0.1, 0.3, 1.4, 0.0, 0.0)
            * p(0.4, 0.0, 0.0, 0.0, -0.4, 0.2)
            * p(0.0, 0.0, 0.1, 0.0, 0.0, 0.0)
            * p(0.1, 0.05, 0.0, -0.7, 0.1, 0.0)
            * p(0.0, 0.0, 0.12, 0.0, 0.5, 0.0);
        let fk0 = arms[0].fk(&[0.0; 5]).expect("fk");
        assert!((fk0.translation - by_hand.translation).amax() < 1e-14);
        assert!((fk0.rotation.matrix() - by_hand.rotation.matrix()).amax() < 1e-14);
        let h = 1e-6;
        let mut worst = 0.0_f64;
        let mut count = 0;
        for arm in &arms {
            let mut arm = arm.clone();
            let n = arm.n_joints();
            let mut jg = DMatrix::zeros(6, n);
            for _ in 0..200 {
                let q = random_q(&mut rng, &arm);
                arm.set_joint_positions(&q).expect("in limits");
                arm.e_j_e(&mut jg).expect("shape");
                let f_m_e = arm.f_m_e();
                for i in 0..n {
                    let (mut qp, mut qm) = (q.clone(), q.clone());
                    qp[i] += h;
                    qm[i] -= h;
                    let (tp, tm) = (arm.fk(&qp).expect("fk"), arm.fk(&qm).expect("fk"));
                    let body = log_map(&(f_m_e.inverse() * tp), 1.0) - log_map(&(f_m_e.inverse() * tm), 1.0);
                    for r in 0..6 {
                        worst = worst.max((jg[(r, i)] - body[r] / (2.0 * h)).abs());
                    }
                }
                count += 1;
            }
        }
        println!("URDF e_J_e vs central differences at {count} configurations: {worst:.1e}");
        assert!(worst < 1e-7, "{worst:e}");
    }

    #[test]
    fn bad_urdf_gives_typed_errors() {
        let err = |text: &str, base: &str, tip: &str| match arm_from_urdf(text, base, tip) {
            Err(SimError::Urdf(e)) => e,
            other => panic!("expected a URDF error, got {other:?}"),
        };
        assert!(matches!(err("<robot name=\"x\"><link", "a", "b"), UrdfError::Parse(_)));
        assert_eq!(err(MIXED, "world", "nowhere"), UrdfError::MissingLink("nowhere".into()));
        assert!(matches!(err(MIXED, "l2", "other"), UrdfError::NoChain { .. }));
        assert!(matches!(err(MIXED, "tool", "world"), UrdfError::NoChain { .. }));
        assert!(matches!(err(MIXED, "base", "other"), UrdfError::JointCount { count: 0, .. }));
        let edit = |from: &str, to: &str| {
            assert!(MIXED.contains(from), "{from}");
            MIXED.replacen(from, to, 1)
        };
        let joint = |e: UrdfError, name: &str, what: &str| match e {
            UrdfError::Joint { joint, reason } => {
                assert_eq!(joint, name);
                assert!(reason.contains(what), "{reason}");
            }
            other => panic!("{other:?}"),
        };
        joint(err(&edit("xyz=\"0.4 0 0\"", "xyz=\"0.4 NaN 0\""), "world", "tool"), "slide", "non-finite");
        joint(err(&edit("rpy=\"0.3 0 0\"", "rpy=\"0.3 inf 0\""), "world", "tool"), "bracket", "non-finite");
        joint(err(&edit("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 0 0\"/>"), "world", "tool"), "j4", "axis");
        joint(err(&edit("type=\"continuous\"", "type=\"floating\""), "world", "tool"), "j4", "Floating");
        joint(
            err(&edit("lower=\"-2\" upper=\"2\"", "lower=\"2\" upper=\"-2\""), "world", "tool"),
            "j2",
            "lower < upper",
        );
        joint(err(&edit("type=\"continuous\"", "type=\"revolute\""), "world", "tool"), "j4", "<limit");
        joint(err(&edit("velocity=\"1.5\"", "velocity=\"-1\""), "world", "tool"), "j2", "velocity");
    }
}
