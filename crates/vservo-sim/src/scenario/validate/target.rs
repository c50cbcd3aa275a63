//! Checks of `[[target]]` tables: geometry and motion, and targets in front of the camera.

use super::{Check, finite, issue, non_negative, pose, positive};
use crate::scenario::spec::*;
use nalgebra::Point3;
use vservo_core::Pose;

pub(super) fn non_zero(key: &str, v: &[f64; 3]) -> Check {
    finite(key, v)?;
    if v.iter().map(|x| x * x).sum::<f64>() < 1e-24 { Err(issue(key, "must be a non-zero vector")) } else { Ok(()) }
}

fn check_shape(i: usize, shape: &TargetShape) -> Check {
    let key = |k: &str| format!("target[{i}].{k}");
    match shape {
        TargetShape::Points { points } | TargetShape::Polygon { points } => {
            let polygon = matches!(shape, TargetShape::Polygon { .. });
            let min = if polygon { 3 } else { 1 };
            if points.len() < min {
                return Err(issue(key("points"), format!("needs at least {min} point(s), got {}", points.len())));
            }
            finite(&key("points"), &points.iter().flatten().copied().collect::<Vec<_>>())?;
            if polygon
                && let Err(e) =
                    vservo_core::primitive::PlanarPolygon::new(points.iter().copied().map(Point3::from).collect())
            {
                return Err(issue(key("points"), format!("not a planar polygon: {e}")));
            }
        }
        TargetShape::Segments { segments } => {
            if segments.is_empty() {
                return Err(issue(key("segments"), "needs at least one segment [[x, y, z], [x, y, z]]"));
            }
            finite(&key("segments"), &segments.iter().flatten().flatten().copied().collect::<Vec<_>>())?;
            for (j, [a, b]) in segments.iter().enumerate() {
                if a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() < 1e-24 {
                    return Err(issue(key("segments"), format!("segment {j} has zero length")));
                }
            }
        }
        TargetShape::Lines { lines } => {
            if lines.is_empty() {
                return Err(issue(key("lines"), "needs at least one line { point = [..], direction = [..] }"));
            }
            for line in lines {
                finite(&key("lines"), &line.point)?;
                non_zero(&key("lines"), &line.direction)
                    .map_err(|_| issue(key("lines"), "a line direction must be a finite, non-zero vector"))?;
            }
        }
        TargetShape::Circle { center, normal, radius } => {
            finite(&key("center"), center)?;
            non_zero(&key("normal"), normal)?;
            positive(&key("radius"), *radius)?;
        }
        TargetShape::Sphere { center, radius } => {
            finite(&key("center"), center)?;
            positive(&key("radius"), *radius)?;
        }
        TargetShape::Cylinder { center, direction, radius } => {
            finite(&key("center"), center)?;
            non_zero(&key("direction"), direction)?;
            positive(&key("radius"), *radius)?;
        }
    }
    Ok(())
}

pub(super) fn check_target(i: usize, t: &TargetSpec) -> Check {
    let key = |k: &str| format!("target[{i}].{k}");
    check_shape(i, &t.shape)?;
    if let Some(p) = &t.pose {
        super::check_pose_spec(&key("pose"), p)?;
    }
    if let Some(m) = &t.motion {
        match m {
            MotionSpec::ConstantVelocity { linear, angular_deg } => {
                finite(&key("motion"), &[*linear, *angular_deg].concat())?
            }
            MotionSpec::Orbit { center, axis, rate_deg } => {
                finite(&key("motion.center"), center)?;
                non_zero(&key("motion.axis"), axis)?;
                finite(&key("motion.rate_deg"), &[*rate_deg])?;
            }
            MotionSpec::Sinusoidal { axis, amplitude, frequency } => {
                non_zero(&key("motion.axis"), axis)?;
                non_negative(&key("motion.amplitude"), *amplitude)?;
                positive(&key("motion.frequency"), *frequency)?;
            }
        }
    }
    Ok(())
}

/// The 3D points of a target that must be in front of the camera at the
/// initial and desired poses (for lines and cylinders, the given point).
fn anchor_points(t: &TargetSpec) -> Vec<[f64; 3]> {
    match &t.shape {
        TargetShape::Points { points } | TargetShape::Polygon { points } => points.clone(),
        TargetShape::Segments { segments } => segments.iter().flatten().copied().collect(),
        TargetShape::Lines { lines } => lines.iter().map(|l| l.point).collect(),
        TargetShape::Circle { center, .. }
        | TargetShape::Sphere { center, .. }
        | TargetShape::Cylinder { center, .. } => {
            vec![*center]
        }
    }
}

pub(super) fn check_in_front(key: &str, c_m_o: &Pose, targets: &[TargetSpec]) -> Check {
    for (i, t) in targets.iter().enumerate() {
        let o0_m_oi = t.pose.as_ref().map(pose).unwrap_or_default();
        for (j, p) in anchor_points(t).iter().enumerate() {
            let c_p = (*c_m_o * o0_m_oi).transform_point(&nalgebra::Point3::from(*p));
            if c_p.z.is_nan() || c_p.z <= 0.0 {
                return Err(issue(
                    key,
                    format!(
                        "point {j} of target {i} is behind the camera at this pose (Z = {:.4} m); the camera looks along +z of its frame",
                        c_p.z
                    ),
                ));
            }
        }
    }
    Ok(())
}
