//! Checks of `[robot]` and `[control]`.

use super::{Check, finite, issue, positive};
use crate::robot::Robot;
use crate::scenario::spec::*;

pub(super) fn check_robot(r: &RobotSpec) -> Check {
    match r {
        RobotSpec::FreeCamera { max_linear_speed, max_angular_speed_deg, .. } => {
            if let Some(v) = max_linear_speed {
                positive("robot.max_linear_speed", *v)?;
            }
            if let Some(w) = max_angular_speed_deg {
                positive("robot.max_angular_speed_deg", *w)?;
            }
        }
        RobotSpec::PanTilt { q0_deg, max_joint_speed_deg } => {
            finite("robot.q0_deg", q0_deg)?;
            if !(-180.0..=180.0).contains(&q0_deg[0]) || !(-90.0..=90.0).contains(&q0_deg[1]) {
                return Err(issue(
                    "robot.q0_deg",
                    format!(
                        "[pan, tilt] = {q0_deg:?}° is outside the head's limits: pan in [-180, 180]°, tilt in [-90, 90]°"
                    ),
                ));
            }
            if let Some(m) = max_joint_speed_deg {
                for v in m {
                    positive("robot.max_joint_speed_deg", *v)?;
                }
            }
        }
        RobotSpec::Arm { model, q0_deg, max_joint_speed_deg, e_m_c: extra, .. }
        | RobotSpec::EyeToHand { model, q0_deg, max_joint_speed_deg, e_m_o: extra, .. } => {
            let arm = model.build().map_err(|e| issue("robot.model", e.to_string()))?;
            let n = arm.n_joints();
            if q0_deg.len() != n {
                return Err(issue(
                    "robot.q0_deg",
                    format!("needs {n} joint values (° for revolute joints, m for prismatic), got {}", q0_deg.len()),
                ));
            }
            finite("robot.q0_deg", q0_deg)?;
            let prismatic = |j: usize| arm.joints()[j].kind() == crate::robot::JointKind::Prismatic;
            for (j, (q, l)) in q0_deg.iter().zip(arm.joint_limits()).enumerate() {
                let (lo, hi) = if prismatic(j) { (l.min, l.max) } else { (l.min.to_degrees(), l.max.to_degrees()) };
                if !(lo - 1e-9..=hi + 1e-9).contains(q) {
                    return Err(issue(
                        "robot.q0_deg",
                        format!("joint {j} at {q} is outside the {} limits [{lo:.1}, {hi:.1}]", arm.name()),
                    ));
                }
            }
            if let Some(m) = max_joint_speed_deg {
                if m.len() != n {
                    return Err(issue("robot.max_joint_speed_deg", format!("needs {n} values (°/s), got {}", m.len())));
                }
                for v in m {
                    positive("robot.max_joint_speed_deg", *v)?;
                }
            }
            if let Some(p) = extra {
                let k = if matches!(r, RobotSpec::Arm { .. }) { "robot.e_m_c" } else { "robot.e_m_o" };
                super::check_pose_spec(k, p)?;
            }
            if let RobotSpec::Arm { estimated_e_m_c: Some(p), .. } = r {
                super::check_pose_spec("robot.estimated_e_m_c", p)?;
            }
            if let RobotSpec::EyeToHand { f_m_c, estimated_f_m_c, .. } = r {
                if let Some(p) = f_m_c {
                    super::check_pose_spec("robot.f_m_c", p)?;
                }
                if let Some(p) = estimated_f_m_c {
                    super::check_pose_spec("robot.estimated_f_m_c", p)?;
                }
            }
        }
        RobotSpec::Unicycle { pan, pan0_deg, e_m_c, max_speed, .. } => {
            finite("robot.pan0_deg", &[*pan0_deg])?;
            if !(-180.0..=180.0).contains(pan0_deg) {
                return Err(issue("robot.pan0_deg", format!("{pan0_deg}° is outside the pan limits [-180, 180]°")));
            }
            if !*pan && *pan0_deg != 0.0 {
                return Err(issue("robot.pan0_deg", "a unicycle without the pan joint (pan = false) has no pan angle"));
            }
            if let Some(p) = e_m_c {
                super::check_pose_spec("robot.e_m_c", p)?;
            }
            if let Some(m) = max_speed {
                let n = if *pan { 3 } else { 2 };
                if m.len() != n {
                    return Err(issue(
                        "robot.max_speed",
                        format!(
                            "needs {n} values (forward m/s, yaw °/s{}), got {}",
                            if *pan { ", pan °/s" } else { "" },
                            m.len()
                        ),
                    ));
                }
                for v in m {
                    positive("robot.max_speed", *v)?;
                }
            }
        }
    }
    Ok(())
}

/// Checks a gain at `key`.
pub(super) fn check_gain(key: &str, g: GainSpec) -> Check {
    match g {
        GainSpec::Constant(l) => positive(key, l),
        GainSpec::Adaptive([l0, linf, lp0]) => {
            if !(l0.is_finite() && linf.is_finite() && lp0.is_finite() && l0 > linf && linf > 0.0 && lp0 > 0.0) {
                return Err(issue(
                    key,
                    format!("adaptive = [λ0, λinf, λ'0] needs λ0 > λinf > 0 and λ'0 > 0, got [{l0}, {linf}, {lp0}]"),
                ));
            }
            Ok(())
        }
    }
}

pub(super) fn check_control(c: &ControlSpec) -> Check {
    if c.interaction == InteractionChoice::Supplied {
        return Err(issue(
            "control.interaction",
            "\"supplied\" needs a matrix given in code (Task::set_supplied_interaction); a file takes \"current\", \"desired\" or \"mean\"",
        ));
    }
    check_gain("control.gain", c.gain)?;
    if let Some(r) = c.rank_threshold {
        positive("control.rank_threshold", r)?;
        if c.inverse != InverseSpec::PseudoInverse {
            return Err(issue("control.rank_threshold", "is only used with inverse = \"pseudo-inverse\""));
        }
    }
    if let Some(d) = c.damping {
        positive("control.damping", d)?;
        if c.inverse != InverseSpec::DampedLeastSquares {
            return Err(issue("control.damping", "is only used with inverse = \"damped-least-squares\""));
        }
    }
    if let Some(mu) = c.integral {
        positive("control.integral", mu)?;
    }
    if let Some(mu) = c.continuity {
        positive("control.continuity", mu)?;
    }
    if let Some(k) = &c.kalman {
        positive("control.kalman.process_noise", k.process_noise)?;
        positive("control.kalman.measurement_noise", k.measurement_noise)?;
        if c.feed_forward != FeedForwardSpec::Kalman {
            return Err(issue("control.kalman", "is only used with feed_forward = \"kalman\""));
        }
    }
    Ok(())
}

/// Checks `[robot] zoom` (a free camera's focal factor) and what it may be
/// combined with: `pixel-point` features only (the only ones whose
/// `∂s/∂ρ` column the runner computes), on one priority level, without a
/// rendered image, secondary tasks, a unified camera or an `L*`-based law.
pub(super) fn check_zoom(s: &Scenario) -> Check {
    let RobotSpec::FreeCamera { zoom: Some(z), .. } = &s.robot else { return Ok(()) };
    positive("robot.zoom.min", z.min)?;
    positive("robot.zoom.max", z.max)?;
    positive("robot.zoom.initial", z.initial)?;
    if let Some(r) = z.max_rate {
        positive("robot.zoom.max_rate", r)?;
    }
    if !(z.min < z.initial && z.initial < z.max) {
        return Err(issue(
            "robot.zoom",
            format!(
                "needs min < initial < max (focal factors f/f0), got min = {}, initial = {}, max = {}",
                z.min, z.initial, z.max
            ),
        ));
    }
    if let Some(i) = s.features.iter().position(|f| f.kind() != FeatureKind::PixelPoint) {
        return Err(issue(
            format!("feature[{i}].kind"),
            format!(
                "a `{}` feature has no focal-length column: with [robot] zoom every feature must be `pixel-point` (seed 000, \"when focal length is an available supplementary dof\")",
                super::kind_name(&s.features[i].kind())
            ),
        ));
    }
    if let Some(i) = s.features.iter().position(|f| f.level != 0) {
        return Err(issue(
            format!("feature[{i}].level"),
            "priority levels are not available with [robot] zoom (the stack has no extra control column)",
        ));
    }
    if s.camera.model == CameraModelKind::Unified {
        return Err(issue("camera.model", "the zoom scales the pinhole intrinsics: use model = \"pinhole\""));
    }
    if s.image.is_some() {
        return Err(issue(
            "image",
            "rendered frames are not available with [robot] zoom (the renderer has fixed intrinsics)",
        ));
    }
    if !s.secondary.is_empty() {
        return Err(issue("secondary", "secondary tasks are not available with [robot] zoom"));
    }
    if s.control.interaction != InteractionChoice::Current {
        return Err(issue(
            "control.interaction",
            "with [robot] zoom the desired image is taught at the nominal focal length and L* is not kept: only \"current\" is accepted",
        ));
    }
    Ok(())
}
