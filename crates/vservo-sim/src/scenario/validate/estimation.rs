//! Checks of the estimated interaction matrices (`[control] interaction =
//! "broyden" | "learned"`, `[control.broyden]`, `[control.learning]`), of
//! `[control] projector` and of the `[[secondary]]` tasks.

use super::{Check, finite, issue, positive};
use crate::scenario::spec::*;

/// The most exploratory motions `[control.learning] samples` may ask for.
pub(crate) const MAX_LEARNING_SAMPLES: usize = 10_000;

pub(super) fn check_estimation(s: &Scenario) -> Check {
    let c = &s.control;
    if c.broyden.is_some() && c.interaction != InteractionSpec::Broyden {
        return Err(issue("control.broyden", "is only used with interaction = \"broyden\""));
    }
    if c.learning.is_some() && c.interaction != InteractionSpec::Learned {
        return Err(issue("control.learning", "is only used with interaction = \"learned\""));
    }
    if let Some(b) = &c.broyden {
        finite("control.broyden.alpha", &[b.alpha])?;
        if !(b.alpha > 0.0 && b.alpha <= 1.0) {
            return Err(issue("control.broyden.alpha", format!("must be in (0, 1], got {}", b.alpha)));
        }
    }
    if c.interaction == InteractionSpec::Learned {
        let l = c.learning.unwrap_or_default();
        if l.samples < 6 {
            return Err(issue(
                "control.learning.samples",
                format!(
                    "{} exploratory motions cannot span the 6 camera motions: L̂ = B A⁺ needs A (6 x N) of rank 6, N ≥ 6",
                    l.samples
                ),
            ));
        }
        if l.samples > MAX_LEARNING_SAMPLES {
            return Err(issue(
                "control.learning.samples",
                format!("at most {MAX_LEARNING_SAMPLES} exploratory motions, got {}", l.samples),
            ));
        }
        positive("control.learning.translation", l.translation)?;
        positive("control.learning.rotation_deg", l.rotation_deg)?;
        let six_dof = match &s.robot {
            RobotSpec::FreeCamera { .. } => true,
            RobotSpec::Arm { model, .. } | RobotSpec::EyeToHand { model, .. } => {
                model.build().is_ok_and(|a| a.n_joints() >= 6)
            }
            RobotSpec::PanTilt { .. } | RobotSpec::Unicycle { .. } => false,
        };
        if !six_dof {
            return Err(issue(
                "control.interaction",
                "the exploratory motions of \"learned\" are 6-dof camera displacements, which this robot cannot make: use \"broyden\", which learns along the motions the robot makes",
            ));
        }
        if s.image.as_ref().is_some_and(|i| i.render) {
            return Err(issue(
                "control.interaction",
                "the exploratory motions of \"learned\" are measured from the projections, not from rendered frames: remove [image] render or use another interaction",
            ));
        }
        if !s.pose.is_true() {
            return Err(issue(
                "control.interaction",
                "the exploratory motions of \"learned\" are measured with the true pose: [pose] source = \"estimated\" is not simulated during the learning",
            ));
        }
    }
    if let ProjectorSpec::Large([e0, e1]) = c.projector {
        if !(e0.is_finite() && e1.is_finite() && e0 >= 0.0 && e1 > e0) {
            return Err(issue(
                "control.projector",
                format!("{{ large = [e0, e1] }} needs 0 ≤ e0 < e1, got [{e0}, {e1}]"),
            ));
        }
        if s.secondary.is_empty() {
            return Err(issue("control.projector", "projects the [[secondary]] tasks, and the scenario has none"));
        }
        let refused = [
            (!matches!(c.gain, GainSpec::Constant(_)), "control.gain", "a constant gain"),
            (c.inverse != InverseSpec::PseudoInverse, "control.inverse", "the pseudo-inverse"),
            (c.rank_threshold.is_some(), "control.rank_threshold", "the default rank threshold"),
            (c.integral.is_some(), "control.integral", "no integral term"),
            (c.feed_forward != FeedForwardSpec::None, "control.feed_forward", "no feed-forward"),
            (c.continuity.is_some(), "control.continuity", "no continuity term"),
            (s.run_through_local_minimum, "run_through_local_minimum", "no local-minimum test"),
        ];
        for (bad, key, what) in refused {
            if bad {
                return Err(issue(
                    key,
                    format!(
                        "the large projector's law (Marey & Chaumette 2010) takes {what}: this setting would be ignored"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Number of inputs of the robot (`None` for the free camera).
fn inputs(r: &RobotSpec) -> Option<usize> {
    match r {
        RobotSpec::FreeCamera { .. } => None,
        RobotSpec::PanTilt { .. } => Some(2),
        RobotSpec::Arm { model, .. } | RobotSpec::EyeToHand { model, .. } => {
            Some(model.build().map_or(0, |a| a.n_joints()))
        }
        RobotSpec::Unicycle { pan, .. } => Some(if *pan { 3 } else { 2 }),
    }
}

pub(super) fn check_secondary(s: &Scenario) -> Check {
    let free = matches!(s.robot, RobotSpec::FreeCamera { .. });
    for (i, sec) in s.secondary.iter().enumerate() {
        let key = |k: &str| format!("secondary[{i}].{k}");
        match sec {
            SecondarySpec::OpticalAxis { speed, weight } => {
                finite(&key("speed"), &[*speed])?;
                positive(&key("weight"), *weight)?;
                if !free {
                    return Err(issue(
                        key("kind"),
                        "motion along the optical axis is a camera-screw task: it needs the free-camera robot",
                    ));
                }
            }
            SecondarySpec::JointLimits { activation, weight, min, max } => {
                if !(*activation > 0.0 && *activation < 0.5) {
                    return Err(issue(key("activation"), "must be in (0, 0.5): a fraction of each joint range"));
                }
                positive(&key("weight"), *weight)?;
                match (&s.robot, min, max) {
                    (RobotSpec::FreeCamera { .. }, Some(lo), Some(hi)) => {
                        for (j, (a, b)) in lo.iter().zip(hi).enumerate() {
                            if a.is_nan() || b.is_nan() || a >= b || *a > 0.0 || *b < 0.0 {
                                return Err(issue(
                                    key("min"),
                                    format!(
                                        "coordinate {j}: needs min ≤ 0 ≤ max and min < max (the world frame is the camera's start frame, where q = 0), got [{a}, {b}]"
                                    ),
                                ));
                            }
                        }
                        if lo.iter().zip(hi).all(|(a, b)| a.is_infinite() && b.is_infinite()) {
                            return Err(issue(
                                key("min"),
                                "every coordinate is free: give at least one finite bound pair",
                            ));
                        }
                    }
                    (RobotSpec::FreeCamera { .. }, _, _) => {
                        return Err(issue(
                            key("kind"),
                            "the free camera's q = (x, y, z, a, b, c) has no model limits: give both min and max (m, °)",
                        ));
                    }
                    (_, Some(_), _) | (_, _, Some(_)) => {
                        let k = if min.is_some() { "min" } else { "max" };
                        return Err(issue(
                            key(k),
                            "is for the free camera only: arms, pan-tilt heads and unicycles use their model's joint limits",
                        ));
                    }
                    (RobotSpec::Unicycle { pan: false, .. }, _, _) => {
                        return Err(issue(
                            key("kind"),
                            "a unicycle without the pan joint has no bounded coordinate (x, y, θ are free)",
                        ));
                    }
                    _ => {}
                }
            }
            SecondarySpec::Motion { velocity, joint_velocity, weight } => {
                positive(&key("weight"), *weight)?;
                match (inputs(&s.robot), velocity, joint_velocity) {
                    (None, Some(v), None) => finite(&key("velocity"), v)?,
                    (None, _, Some(_)) => {
                        return Err(issue(
                            key("joint_velocity"),
                            "the free camera is commanded by its screw: give velocity = [vx, vy, vz, wx, wy, wz] (m/s, °/s)",
                        ));
                    }
                    (None, None, None) => {
                        return Err(issue(key("kind"), "needs velocity = [vx, vy, vz, wx, wy, wz] (m/s, °/s)"));
                    }
                    (Some(n), None, Some(q)) => {
                        finite(&key("joint_velocity"), q)?;
                        if q.len() != n {
                            return Err(issue(
                                key("joint_velocity"),
                                format!("needs one value per robot input ({n}), got {}", q.len()),
                            ));
                        }
                    }
                    (Some(n), _, _) => {
                        return Err(issue(
                            if velocity.is_some() { key("velocity") } else { key("kind") },
                            format!(
                                "a robot is commanded by its inputs: give joint_velocity with {n} values (°/s for revolute joints and angular rates, m/s otherwise)"
                            ),
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::scenario::{Scenario, ScenarioError};

    const EXAMPLE: &str = include_str!("../../../scenarios/ibvs-4-points.toml");

    fn err(text: &str) -> ScenarioError {
        Scenario::from_toml(text, "bad.toml").expect_err("must be rejected")
    }

    /// The key of the error and its line's text contains `needle`.
    fn at(text: &str, key: &str, needle: &str) -> String {
        let e = err(text);
        assert_eq!(e.key.as_deref(), Some(key), "{e}");
        let line = e.line.unwrap_or_else(|| panic!("no line: {e}"));
        assert!(text.lines().nth(line - 1).unwrap_or("").contains(needle), "{e}");
        e.message
    }

    fn with(interaction: &str, table: &str) -> String {
        EXAMPLE.replace("interaction = \"current\"", &format!("interaction = \"{interaction}\"")) + table
    }

    #[test]
    fn estimated_interactions_are_checked() {
        for ok in [
            with("broyden", ""),
            with("broyden", "\n[control.broyden]\nalpha = 1.0\ninitial = \"current\"\n"),
            with("learned", "\n[control.learning]\nsamples = 6\nat = \"start\"\n"),
        ] {
            let s = Scenario::from_toml(&ok, "ok.toml").expect("valid");
            let back = Scenario::from_toml(&s.to_toml(), "back.toml").expect("valid");
            assert_eq!(back, s);
        }
        let m = at(&with("broyden", "\n[control.broyden]\nalpha = 1.5\n"), "control.broyden.alpha", "alpha");
        assert!(m.contains("(0, 1]"), "{m}");
        let m = at(&with("current", "\n[control.broyden]\nalpha = 0.5\n"), "control.broyden", "broyden");
        assert!(m.contains("interaction = \"broyden\""), "{m}");
        let m = at(&with("mean", "\n[control.learning]\nsamples = 8\n"), "control.learning", "learning");
        assert!(m.contains("\"learned\""), "{m}");
        let m = at(&with("learned", "\n[control.learning]\nsamples = 5\n"), "control.learning.samples", "samples");
        assert!(m.contains("rank 6"), "{m}");
        at(
            &with("learned", "\n[control.learning]\ntranslation = 0.0\n"),
            "control.learning.translation",
            "translation",
        );
        let e = err(&with("learned", "\n[control.learning]\nat = \"midway\"\n"));
        assert!(e.message.contains("desired") && e.message.contains("start"), "{e}");
        // Learning needs 6-dof camera displacements.
        let head = with("learned", "").replace(
            "kind = \"free-camera\"\nmax_linear_speed = 1.0        # m/s\nmax_angular_speed_deg = 90.0  # deg/s",
            "kind = \"pan-tilt\"",
        );
        let m = at(&head, "control.interaction", "learned");
        assert!(m.contains("broyden"), "{m}");
        let e = err(&with("supplied", ""));
        assert_eq!(e.key.as_deref(), Some("control.interaction"), "{e}");
    }

    const MOTION: &str = "\n[[secondary]]\nkind = \"motion\"\nvelocity = [0.05, 0.0, 0.0, 0.0, 0.0, 10.0]\n";

    #[test]
    fn projector_and_motion_are_checked() {
        let large = EXAMPLE.replace("gain = 0.5", "gain = 0.5\nprojector = { large = [0.02, 0.2] }");
        let ok = format!("{large}{MOTION}");
        let s = Scenario::from_toml(&ok, "ok.toml").expect("valid");
        assert_eq!(Scenario::from_toml(&s.to_toml(), "b.toml").expect("valid"), s);
        let m = at(&large, "control.projector", "large");
        assert!(m.contains("[[secondary]]"), "{m}");
        let m = at(&ok.replace("[0.02, 0.2]", "[0.2, 0.02]"), "control.projector", "large");
        assert!(m.contains("e0 < e1"), "{m}");
        let e = err(&ok.replace("{ large = [0.02, 0.2] }", "\"huge\""));
        assert!(e.message.contains("classical"), "{e}");
        let adaptive = ok.replace("gain = 0.5", "gain = { adaptive = [4.0, 0.4, 30.0] }");
        let m = at(&adaptive, "control.gain", "adaptive");
        assert!(m.contains("constant gain"), "{m}");
        at(&ok.replace("gain = 0.5", "gain = 0.5\nintegral = 0.1"), "control.integral", "integral");
        // A motion in joints on the free camera, a screw on a robot, sizes.
        let m = at(
            &format!("{EXAMPLE}\n[[secondary]]\nkind = \"motion\"\njoint_velocity = [1.0, 2.0]\n"),
            "secondary[0].joint_velocity",
            "joint_velocity",
        );
        assert!(m.contains("velocity = ["), "{m}");
        let m = at(&format!("{EXAMPLE}\n[[secondary]]\nkind = \"motion\"\n"), "secondary[0].kind", "motion");
        assert!(m.contains("velocity"), "{m}");
        let head = EXAMPLE.replace(
            "kind = \"free-camera\"\nmax_linear_speed = 1.0        # m/s\nmax_angular_speed_deg = 90.0  # deg/s",
            "kind = \"pan-tilt\"",
        );
        let m = at(&format!("{head}{MOTION}"), "secondary[0].velocity", "velocity");
        assert!(m.contains("2 values"), "{m}");
        let m = at(
            &format!("{head}\n[[secondary]]\nkind = \"motion\"\njoint_velocity = [1.0]\n"),
            "secondary[0].joint_velocity",
            "joint_velocity",
        );
        assert!(m.contains("(2)"), "{m}");
        Scenario::from_toml(&format!("{head}\n[[secondary]]\nkind = \"motion\"\njoint_velocity = [1.0, -2.0]\n"), "ok")
            .expect("valid");
    }

    #[test]
    fn joint_limits_on_every_robot_with_coordinates() {
        let head = |robot: &str| {
            EXAMPLE.replace(
                "kind = \"free-camera\"\nmax_linear_speed = 1.0        # m/s\nmax_angular_speed_deg = 90.0  # deg/s",
                robot,
            ) + "\n[[secondary]]\nkind = \"joint-limits\"\n"
        };
        Scenario::from_toml(&head("kind = \"pan-tilt\""), "ok").expect("pan-tilt");
        Scenario::from_toml(&head("kind = \"unicycle\""), "ok").expect("unicycle with pan");
        let m = at(&head("kind = \"unicycle\"\npan = false"), "secondary[0].kind", "joint-limits");
        assert!(m.contains("pan"), "{m}");
        let m =
            at(&(head("kind = \"pan-tilt\"") + "min = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n"), "secondary[0].min", "min");
        assert!(m.contains("free camera only"), "{m}");
        let free = head("kind = \"free-camera\"");
        let m = at(&free, "secondary[0].kind", "joint-limits");
        assert!(m.contains("min and max"), "{m}");
        let bounds = |lo: &str, hi: &str| format!("{free}min = {lo}\nmax = {hi}\n");
        Scenario::from_toml(&bounds("[-0.1, -inf, -inf, -inf, -inf, -inf]", "[0.1, inf, inf, inf, inf, inf]"), "ok")
            .expect("valid");
        let m = at(
            &bounds("[0.1, -inf, -inf, -inf, -inf, -inf]", "[0.2, inf, inf, inf, inf, inf]"),
            "secondary[0].min",
            "min",
        );
        assert!(m.contains("q = 0"), "{m}");
        let m = at(
            &bounds("[-inf, -inf, -inf, -inf, -inf, -inf]", "[inf, inf, inf, inf, inf, inf]"),
            "secondary[0].min",
            "min",
        );
        assert!(m.contains("finite"), "{m}");
    }
}
