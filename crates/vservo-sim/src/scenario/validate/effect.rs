//! Settings that are valid on their own but would have no effect on this
//! scenario's run: refused with the reason, so that a study never
//! believes it varied something it did not (issue 10, "`check` never
//! accepts a key that the run ignores"). The audit
//! `tests/no_ignored_keys.rs` mutates every built-in scenario by every
//! setting and fails on an accepted setting that leaves the run unchanged.
//! (A `[noise] seed` with nothing random only gets a warning: a
//! `--compare noise.pixel_sigma=0,0.5` grid keeps its seed in every
//! variant.)

use super::{Check, issue};
use crate::scenario::spec::*;

/// The structural no-effect rules.
pub(super) fn check_effects(s: &Scenario) -> Check {
    if s.control.feed_forward == FeedForwardSpec::Known && s.targets.iter().all(|t| t.motion.is_none()) {
        return Err(issue(
            "control.feed_forward",
            "\"known\" compensates the target's motion, but no [[target]] has a motion: it has no effect",
        ));
    }
    // Defaults of a priority stack that every level overrides.
    let n_levels = s.features.iter().map(|f| f.level + 1).max().unwrap_or(1);
    let levels = &s.control.levels;
    if levels.len() >= n_levels && n_levels > 0 {
        let every = |has: &dyn Fn(&LevelSpec) -> bool| levels[..n_levels].iter().all(has);
        let overridden = [
            ("control.gain", s.control.gain != GainSpec::default() && every(&|l| l.gain.is_some())),
            (
                "control.interaction",
                s.control.interaction != InteractionChoice::default() && every(&|l| l.interaction.is_some()),
            ),
            ("control.integral", s.control.integral.is_some() && every(&|l| l.integral.is_some())),
        ];
        if let Some((key, _)) = overridden.iter().find(|(_, o)| *o) {
            return Err(issue(
                *key,
                "every [[control.level]] sets its own value, so this default is never used: it has no effect",
            ));
        }
    }
    if s.control.anti_windup {
        let integral =
            s.control.integral.is_some() || s.control.levels.iter().any(|l| l.integral.is_some_and(|m| m > 0.0));
        if !integral {
            return Err(issue(
                "control.anti_windup",
                "it holds the integral term while the robot saturates, and there is none (control.integral): it has no effect",
            ));
        }
        let limited = match &s.robot {
            RobotSpec::FreeCamera { max_linear_speed, max_angular_speed_deg, .. } => {
                max_linear_speed.is_some() || max_angular_speed_deg.is_some()
            }
            RobotSpec::PanTilt { max_joint_speed_deg, .. } => max_joint_speed_deg.is_some(),
            RobotSpec::Unicycle { max_speed, .. } => max_speed.is_some(),
            // An arm always has its model's joint speed limits.
            RobotSpec::Arm { .. } | RobotSpec::EyeToHand { .. } => true,
        };
        if !limited {
            return Err(issue(
                "control.anti_windup",
                "it holds the integral term while the robot's speed limits scale the command, and [robot] sets none: it has no effect",
            ));
        }
    }
    // (Robots other than the free camera are refused by `validate`.)
    if s.control.saturation != SaturationSpec::default()
        && matches!(s.robot, RobotSpec::FreeCamera { max_linear_speed: None, max_angular_speed_deg: None, .. })
    {
        return Err(issue(
            "control.saturation",
            "the rule scales the screw by the speed limits, and [robot] sets none (max_linear_speed, max_angular_speed_deg): it has no effect",
        ));
    }
    // The depth of the model `L`: unused when `L̂` never reads the current
    // model (`L*`, a learned `L̂`, Broyden started from `L*`).
    let broyden_from_goal = s.control.interaction == InteractionSpec::Broyden
        && s.control.broyden.unwrap_or_default().initial == BroydenInitial::Desired;
    let model_unused = match s.control.interaction {
        InteractionSpec::Desired => Some("interaction = \"desired\" uses only L* (computed at the desired depth)"),
        InteractionSpec::Learned => {
            Some("interaction = \"learned\" fits L̂ from measured motions, not from the model L")
        }
        _ if broyden_from_goal => {
            Some("the Broyden estimate starts from L* (broyden.initial = \"desired\") and never reads L")
        }
        _ => None,
    };
    if let Some(i) = s.features.iter().position(|f| f.family.depth() != DepthSpec::Current)
        && let Some(why) = model_unused
    {
        return Err(issue(
            format!("feature[{i}].depth"),
            format!("the depth of the current L, but {why}: it has no effect"),
        ));
    }
    if let Some(img) = &s.image
        && img.dot_radius != 0.01
        && s.targets.iter().all(|t| t.kind() != TargetKind::Points)
    {
        return Err(issue(
            "image.dot_radius",
            "dots are drawn for `points` targets only, and there is none: it has no effect",
        ));
    }
    if matches!(s.robot, RobotSpec::PanTilt { .. })
        && let Some(i) = s.features.iter().position(|f| f.family.depth() != DepthSpec::Current)
    {
        return Err(issue(
            format!("feature[{i}].depth"),
            "a pan-tilt head only rotates the camera, and the rotation columns of L do not depend on depth: the setting has no effect",
        ));
    }
    let from_image = s
        .features
        .iter()
        .any(|f| !matches!(f.kind(), FeatureKind::Translation | FeatureKind::ThetaU | FeatureKind::Point3d));
    if !from_image && s.pose.is_true() {
        let key = if s.noise.pixel_sigma > 0.0 {
            Some("noise.pixel_sigma")
        } else if s.noise.estimated_camera.is_some() {
            Some("noise.estimated_camera")
        } else {
            None
        };
        if let Some(key) = key {
            return Err(issue(
                key,
                "every feature comes from the true pose ([pose] source = \"true\"), none from the image: pixel noise and intrinsics have no effect (use [pose] source = \"estimated\")",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::scenario::{Scenario, builtin};

    /// The message of the error a built-in gets once edited (the edit must
    /// change its text).
    fn refusal(name: &str, edit: impl Fn(&str) -> String) -> String {
        let original = builtin::get(name).expect("built in").text;
        let text = edit(original);
        assert_ne!(text, original, "{name}: the edit changed nothing");
        Scenario::from_toml(&text, "test").expect_err("refused").to_string()
    }

    #[test]
    fn settings_without_effect_are_refused_with_the_reason() {
        let point_depth =
            |d: &'static str| move |t: &str| t.replace("kind = \"point\"", &format!("kind = \"point\"\n{d}"));
        let cases: Vec<(String, &str)> = vec![
            (
                refusal("ibvs-4-points", |t| t.replace("[control]", "[control]\nfeed_forward = \"known\"")),
                "feed_forward",
            ),
            (
                refusal("ibvs-local-minimum", |t| {
                    t.replace("[control]", "[control]\nsaturation = \"scale-components\"")
                }),
                "control.saturation",
            ),
            (refusal("pan-tilt-tracking-p", point_depth("depth = { constant = 0.5 }")), "depth"),
            (refusal("ibvs-4-points-desired", point_depth("depth = { constant = 0.5 }")), "depth"),
            (refusal("ibvs-learned", point_depth("depth = \"desired\"")), "depth"),
            (refusal("pbvs-cdtc-tu", |t| format!("{t}\n[noise]\npixel_sigma = 0.5\n")), "noise.pixel_sigma"),
            (refusal("stack-tracking-kalman", |t| t.replace("[control]\n", "[control]\ngain = 0.7\n")), "control.gain"),
            (refusal("moments-images", |t| t.replace("[image]", "[image]\ndot_radius = 0.02")), "image.dot_radius"),
            (
                refusal("ibvs-4-points-saturated", |t| t.replace("[control]", "[control]\nanti_windup = true")),
                "control.anti_windup",
            ),
            (
                refusal("pan-tilt-tracking-pi", |t| t.replace("[control]", "[control]\nanti_windup = true")),
                "control.anti_windup",
            ),
        ];
        for (message, key) in &cases {
            assert!(message.contains(key), "names its key `{key}`: {message}");
            assert!(message.contains("no effect"), "gives the reason: {message}");
        }
    }

    #[test]
    fn the_same_settings_are_accepted_where_they_act() {
        let ok = |name: &str, edit: &dyn Fn(&str) -> String| {
            let text = edit(builtin::get(name).expect("built in").text);
            Scenario::from_toml(&text, "test").unwrap_or_else(|e| panic!("{name}: {e}"));
        };
        ok("ibvs-4-points", &|t| format!("{t}\n[noise]\nseed = 3\npixel_sigma = 0.5\n"));
        ok("pan-tilt-tracking-known", &|t| t.to_string());
        ok("ibvs-4-points-saturated", &|t| t.to_string());
        ok("pbvs-estimated", &|t| t.to_string());
    }
}
