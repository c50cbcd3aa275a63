//! Checks of the features relating several primitives or cameras:
//! `point-line-distance` (a point and a line of two targets) and
//! `multi-camera-point` (a rig of extra cameras).

use super::{Check, issue, kind_name, pose};
use crate::scenario::spec::*;
use nalgebra::Point3;
use vservo_core::{Pose, feature::MAX_CAMERAS};

/// The line target and line of a `point-line-distance`, the size and poses
/// of a `multi-camera-point` rig.
pub(super) fn check_relations(i: usize, f: &FeatureSpec, targets: &[TargetSpec]) -> Check {
    let key = |k: &str| format!("feature[{i}].{k}");
    match &f.family {
        FeatureFamily::PointLineDistance { line_target, line, .. } => {
            let t = targets.get(*line_target).ok_or_else(|| {
                issue(
                    key("line_target"),
                    format!(
                        "there is no target {line_target} (the scenario has {} target(s), numbered from 0)",
                        targets.len()
                    ),
                )
            })?;
            let TargetShape::Lines { lines } = &t.shape else {
                return Err(issue(
                    key("line_target"),
                    format!("must be a `lines` target, but target {line_target} is `{}`", kind_name(&t.kind())),
                ));
            };
            if *line >= lines.len() {
                return Err(issue(
                    key("line"),
                    format!("target {line_target} has {} line(s), numbered from 0; got {line}", lines.len()),
                ));
            }
        }
        FeatureFamily::MultiCameraPoint { rig, .. } => {
            if rig.is_empty() || rig.len() >= MAX_CAMERAS {
                return Err(issue(
                    key("rig"),
                    format!(
                        "needs 1 to {} extra cameras (with the robot's camera at most {MAX_CAMERAS}), got {}",
                        MAX_CAMERAS - 1,
                        rig.len()
                    ),
                ));
            }
            for (j, p) in rig.iter().enumerate() {
                super::check_pose_spec(&key(&format!("rig[{j}]")), p)?;
            }
        }
        _ => {}
    }
    Ok(())
}

/// Every point a `multi-camera-point` uses must be in front of every rig
/// camera at the initial and desired poses (`at`: the pose table's name
/// and `c_m_o` of target 0).
pub(super) fn check_rig_in_front(s: &Scenario, at: &[(&str, Pose)]) -> Check {
    for (i, f) in s.features.iter().enumerate() {
        let FeatureFamily::MultiCameraPoint { rig, point, .. } = &f.family else { continue };
        let Some(t) = s.targets.get(f.target) else { continue };
        let Some(points) = t.shape.points() else { continue };
        let o0_m_oi = t.pose.as_ref().map(pose).unwrap_or_default();
        for (name, c_m_o0) in at {
            for (j, ci_m_c) in rig.iter().map(pose).enumerate() {
                for (k, p) in points.iter().enumerate().filter(|(k, _)| point.is_none_or(|q| q == *k)) {
                    let ci_p = (ci_m_c * *c_m_o0 * o0_m_oi).transform_point(&Point3::from(*p));
                    if ci_p.z.is_nan() || ci_p.z <= 0.0 {
                        return Err(issue(
                            format!("feature[{i}].rig[{j}]"),
                            format!(
                                "point {k} of target {} is behind rig camera {} at the {name} pose (Z = {:.4} m)",
                                f.target,
                                j + 1,
                                ci_p.z
                            ),
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}
