//! Semantic checks of a parsed scenario: values in range, keys that fit the
//! kinds they are given with, targets in front of the camera. Each problem
//! names its key path; `locate` turns it into a line.

mod effect;
mod estimation;
mod feature;
mod feature_relations;
mod image;
mod pose;
mod robot;
mod stack;
mod target;

pub use feature::{accepted_targets, component_names, task_rows};
pub use pose::{plane_normal, uses_pose};
pub use stack::{MAX_LEVELS, level_count};

use super::{Issue, spec::*};
use feature::{check_feature, check_moments};
use image::check_image;
use pose::check_pose;
use robot::{check_control, check_robot};
use target::{check_in_front, check_target};
use vservo_core::Pose;

type Check = Result<(), Issue>;

pub(super) fn issue(key: impl Into<String>, message: impl Into<String>) -> Issue {
    Issue { key: key.into(), message: message.into() }
}

pub(super) fn positive(key: &str, x: f64) -> Check {
    if x.is_finite() && x > 0.0 { Ok(()) } else { Err(issue(key, format!("must be a finite number > 0, got {x}"))) }
}

pub(super) fn non_negative(key: &str, x: f64) -> Check {
    if x.is_finite() && x >= 0.0 { Ok(()) } else { Err(issue(key, format!("must be a finite number ≥ 0, got {x}"))) }
}

pub(super) fn finite(key: &str, xs: &[f64]) -> Check {
    if xs.iter().all(|x| x.is_finite()) { Ok(()) } else { Err(issue(key, "must hold finite numbers")) }
}

/// The pose a (validated) [`PoseSpec`] describes.
pub fn pose(p: &PoseSpec) -> Pose {
    p.to_pose().unwrap_or_else(|_| Pose::identity())
}

/// The desired pose `cd_m_o`, when given (and valid).
pub fn desired_pose(d: &DesiredSpec) -> Option<Pose> {
    pose_from(d.t, d.tu_deg, d.rpy_deg, d.quaternion, d.matrix).ok().flatten()
}

/// Checks a pose table at `key` (`initial`, `target[1].pose`...).
pub(super) fn check_pose_spec(key: &str, p: &PoseSpec) -> Check {
    p.to_pose().map(|_| ()).map_err(|(k, m)| issue(format!("{key}.{k}"), m))
}

pub(super) fn kind_name<T: serde::Serialize>(k: &T) -> String {
    toml::Value::try_from(k).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

/// Every semantic check, first problem first. `needs_features`: at least
/// one `[[feature]]` is required (not when the user adds features of their
/// own to the simulation).
pub(super) fn validate(s: &Scenario, needs_features: bool) -> Check {
    if s.name.trim().is_empty() {
        return Err(issue("name", "must not be empty"));
    }
    positive("dt", s.dt)?;
    if s.max_iterations == 0 {
        return Err(issue("max_iterations", "must be at least 1"));
    }
    if s.max_iterations > super::MAX_ITERATIONS {
        return Err(issue(
            "max_iterations",
            format!(
                "{} is more than the {} iterations a run may record (about 0.4 GB); split a longer study into runs",
                s.max_iterations,
                super::MAX_ITERATIONS
            ),
        ));
    }
    non_negative("stop_error", s.stop_error)?;
    positive("divergence_error", s.divergence_error)?;
    let c = &s.camera;
    positive("camera.px", c.px)?;
    positive("camera.py", c.py)?;
    finite("camera.u0", &[c.u0])?;
    finite("camera.v0", &[c.v0])?;
    match (c.width, c.height) {
        (ImageExtent::Pixels(w), Some(ImageExtent::Pixels(h))) => {
            if w == 0 || h == 0 {
                return Err(issue("camera.width", "image width and height must be at least 1 px"));
            }
        }
        (ImageExtent::Pixels(_), None) => return Err(issue("camera.height", "missing: the image height (px)")),
        (ImageExtent::Unbounded, None | Some(ImageExtent::Unbounded)) => {
            if s.image.is_some() {
                return Err(issue("image", "a rendered frame needs a finite image: give width and height in pixels"));
            }
        }
        _ => {
            return Err(issue("camera.height", "an image is unbounded in both directions or in none"));
        }
    }
    finite("camera.kud", &[c.kud, c.kdu])?;
    non_negative("camera.xi", c.xi)?;
    if c.model == CameraModelKind::Pinhole && c.xi != 0.0 {
        return Err(issue("camera.xi", "is only used with model = \"unified\""));
    }
    check_robot(&s.robot)?;
    // An absent [initial] is the empty pose: required, except when the
    // camera is placed by [robot] f_m_c (the start follows from q0).
    let placed = matches!(s.robot, RobotSpec::EyeToHand { f_m_c: Some(_), .. });
    match (s.initial == PoseSpec::default(), placed) {
        (true, false) => {
            return Err(issue(
                "initial",
                "missing field `initial`: add an [initial] table with the pose c_m_o: t = [x, y, z] (m) and tu_deg = [θux, θuy, θuz] (°)",
            ));
        }
        (false, true) => {
            return Err(issue(
                "initial",
                "the camera is placed by [robot] f_m_c: the start c_m_o follows from q0_deg, e_m_o and f_m_c, remove [initial]",
            ));
        }
        _ => check_pose_spec("initial", &s.initial)?,
    }
    if s.targets.is_empty() {
        return Err(issue("target", "the scenario needs at least one [[target]]"));
    }
    for (i, t) in s.targets.iter().enumerate() {
        check_target(i, t)?;
        if t.motion.is_some() && matches!(s.robot, RobotSpec::EyeToHand { .. }) {
            return Err(issue(
                format!("target[{i}].motion"),
                "an eye-to-hand target is carried by the arm: it cannot have its own motion",
            ));
        }
    }
    if needs_features && s.features.is_empty() {
        return Err(issue("feature", "the scenario needs at least one [[feature]]"));
    }
    for (i, f) in s.features.iter().enumerate() {
        check_feature(i, f, &s.targets)?;
        if c.model == CameraModelKind::Unified
            && !matches!(
                f.kind(),
                FeatureKind::Point | FeatureKind::Point3d | FeatureKind::Translation | FeatureKind::ThetaU
            )
        {
            return Err(issue(
                format!("feature[{i}].kind"),
                format!(
                    "a `{}` feature is not available with the unified camera model, which takes point (omnidirectional image points), point3d, translation and theta-u",
                    kind_name(&f.kind())
                ),
            ));
        }
    }
    let d = &s.desired;
    pose_from(d.t, d.tu_deg, d.rpy_deg, d.quaternion, d.matrix).map_err(|(k, m)| issue(format!("desired.{k}"), m))?;
    let cd_m_o = desired_pose(d);
    match (&cd_m_o, &d.values) {
        (None, None) => {
            return Err(issue("desired", "give the desired pose (t, tu_deg) or the desired feature values (values)"));
        }
        (Some(_), Some(_)) => {
            return Err(issue("desired.values", "give either the desired pose (t, tu_deg) or values, not both"));
        }
        (None, Some(v)) => {
            finite("desired.values", v)?;
            let rows: usize = s.features.iter().map(|f| task_rows(f, &s.targets)).sum();
            if v.len() != rows {
                return Err(issue(
                    "desired.values",
                    format!(
                        "needs one value per task component ({rows}: the selected components of every feature instance, in order), got {}",
                        v.len()
                    ),
                ));
            }
            if s.control.interaction != InteractionChoice::Current {
                return Err(issue(
                    "control.interaction",
                    "with [desired] values the desired interaction matrix L* is unknown: only \"current\" is accepted",
                ));
            }
            if let Some(i) = s.features.iter().position(|f| f.family.depth() == DepthSpec::Desired) {
                return Err(issue(
                    format!("feature[{i}].depth"),
                    "with [desired] values the desired depth is unknown: use \"current\" or { constant = Z }",
                ));
            }
            if let Some(i) = s.features.iter().position(|f| {
                matches!(
                    f.kind(),
                    FeatureKind::Translation | FeatureKind::ThetaU | FeatureKind::Depth | FeatureKind::Moments
                )
            }) {
                return Err(issue(
                    format!("feature[{i}].kind"),
                    "this feature needs the desired pose: give [desired] t and tu_deg instead of values",
                ));
            }
        }
        (Some(_), None) => {}
    }
    check_control(&s.control)?;
    robot::check_zoom(s)?;
    stack::check_levels(s)?;
    let n = &s.noise;
    non_negative("noise.pixel_sigma", n.pixel_sigma)?;
    if let Some(e) = &n.estimated_camera {
        positive("noise.estimated_camera.px", e.px)?;
        positive("noise.estimated_camera.py", e.py)?;
        finite("noise.estimated_camera.u0", &[e.u0, e.v0])?;
    }
    if s.control.saturation != SaturationSpec::default() && !matches!(s.robot, RobotSpec::FreeCamera { .. }) {
        return Err(issue(
            "control.saturation",
            "the saturation rule applies to the speed limits of the free-camera robot (max_linear_speed, max_angular_speed_deg)",
        ));
    }
    estimation::check_estimation(s)?;
    estimation::check_secondary(s)?;
    check_pose(s)?;
    check_image(s)?;
    effect::check_effects(s)?;
    // With `[robot] f_m_c` a sweep moves the arm to each drawn start
    // (`Scenario::reaching`).
    if let Some(w) = &s.sweep {
        non_negative("sweep.translation", w.translation)?;
        non_negative("sweep.rotation_deg", w.rotation_deg)?;
    }
    check_in_front(if placed { "robot.f_m_c" } else { "initial" }, &s.initial_pose(), &s.targets)?;
    feature_relations::check_rig_in_front(s, &[("initial", s.initial_pose())])?;
    if let Some(cd) = cd_m_o {
        check_in_front("desired", &cd, &s.targets)?;
        feature_relations::check_rig_in_front(s, &[("desired", cd)])?;
        for (i, f) in s.features.iter().enumerate() {
            if f.kind() == FeatureKind::Moments {
                check_moments(i, f, &s.targets, &cd)?;
            }
            feature::check_polar_signature(i, f, &s.targets, &cd)?;
        }
    }
    Ok(())
}
