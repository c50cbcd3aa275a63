//! From a simulation run to what the report draws.

use vservo::Pose;
use vservo::sim::runner::{RunResult, Simulation};
use vservo::sim::scenario::{
    DepthSpec, FeedForwardSpec, GainSpec, InteractionSpec, InverseSpec, RobotSpec, Scenario, TargetKind,
};

use vservo::report::JointSeries;
use vservo::report::{IterationRecord, PoseRecord, RunData};

/// A pose as the report stores it.
pub fn pose_record(p: &Pose) -> PoseRecord {
    let t = p.translation;
    let tu = p.theta_u().0;
    PoseRecord::new([t.x, t.y, t.z], [tu.x, tu.y, tu.z])
}

/// Unique component names: a name that occurs more than once gets its
/// occurrence number (`x1, y1, x2, y2, ...`).
pub fn unique_names(names: &[&str]) -> Vec<String> {
    let mut seen: Vec<(&str, usize)> = Vec::new();
    names
        .iter()
        .map(|n| {
            let total = names.iter().filter(|m| *m == n).count();
            if total == 1 {
                return n.to_string();
            }
            let k = match seen.iter_mut().find(|(m, _)| m == n) {
                Some((_, c)) => {
                    *c += 1;
                    *c
                }
                None => {
                    seen.push((n, 1));
                    1
                }
            };
            format!("{n}{k}")
        })
        .collect()
}

/// The report's data for the run `result` of `sim` (built from `scenario`,
/// whose text is `text`). Without a recording only the summary is filled.
pub fn run_data(sim: &Simulation, scenario: &Scenario, text: &str, result: &RunResult) -> RunData {
    // (0, 0): an unbounded image (the plot then draws no border).
    let image = sim.cameras().image.unwrap_or(vservo::core::camera::ImageSize::new(0, 0));
    let mut data = RunData {
        name: scenario.name.clone(),
        scenario_toml: text.to_string(),
        dt: scenario.dt,
        outcome: Some(result.outcome),
        summary: summary(scenario, result),
        desired_image_points: sim.desired_image_points(),
        image_size: (image.width, image.height),
        desired_pose: scenario.desired_pose().as_ref().map(pose_record),
        ..Default::default()
    };
    data.fixed_camera = matches!(scenario.robot, RobotSpec::EyeToHand { .. });
    let Some(rec) = &result.recording else { return data };
    data.error_names = unique_names(&rec.names);
    data.error_levels = rec.levels.clone();
    let (nq, nqd) = rec.iter().next().map_or((0, 0), |r| (r.q.len(), r.q_dot.len()));
    if nq + nqd > 0 {
        let (q_names, q_dot_names) = joint_names(&scenario.robot, nq, nqd);
        data.joints = Some(JointSeries {
            q_names,
            q_dot_names,
            q: rec.iter().map(|r| r.q.to_vec()).collect(),
            q_dot: rec.iter().map(|r| r.q_dot.to_vec()).collect(),
        });
    }
    let tracked = sim.tracked_points();
    let mut iterations: Vec<IterationRecord> = rec
        .iter()
        .map(|r| IterationRecord {
            iter: r.iter,
            time: r.time,
            e_norm: r.e_norm,
            v: r.commanded.into(),
            a: r.applied.into(),
            c_m_o: pose_record(&r.c_m_o),
            s: r.s.to_vec(),
            e: r.e.to_vec(),
            cond_l_hat: Some(r.condition).filter(|c| c.is_finite()),
            min_eig_l_hat_pinv_l: r.stability_margin,
            image_points: vec![None; tracked],
        })
        .collect();
    // Image points are recorded by iteration number; rows are in order.
    let first = iterations.first().map_or(0, |r| r.iter);
    for p in &rec.image_points {
        let Some(row) = p.iter.checked_sub(first).and_then(|i| iterations.get_mut(i)) else { continue };
        if row.iter != p.iter {
            continue;
        }
        if p.point >= row.image_points.len() {
            row.image_points.resize(p.point + 1, None);
        }
        row.image_points[p.point] = Some([p.u, p.v]);
    }
    data.iterations = std::mem::take(&mut iterations);
    data
}

/// Names of the configuration variables and joint velocities of a robot.
fn joint_names(r: &RobotSpec, nq: usize, nqd: usize) -> (Vec<String>, Vec<String>) {
    let own = |q: &[&str], qd: &[&str]| {
        (q.iter().map(|s| s.to_string()).collect(), qd.iter().map(|s| s.to_string()).collect())
    };
    match r {
        RobotSpec::Unicycle { .. } if (nq, nqd) == (4, 3) => {
            own(&["x (m)", "y (m)", "θ", "pan"], &["v (m/s)", "ω", "pan rate"])
        }
        RobotSpec::Unicycle { .. } if (nq, nqd) == (3, 2) => own(&["x (m)", "y (m)", "θ"], &["v (m/s)", "ω"]),
        RobotSpec::PanTilt { .. } if (nq, nqd) == (2, 2) => own(&["pan", "tilt"], &["pan rate", "tilt rate"]),
        // `[robot] zoom`: the focal factor ρ = f/f0 and its rate.
        RobotSpec::FreeCamera { zoom: Some(_), .. } if (nq, nqd) == (1, 1) => own(&["ρ = f/f0"], &["ρ̇ (1/s)"]),
        _ => ((1..=nq).map(|i| format!("q{i}")).collect(), (1..=nqd).map(|i| format!("q̇{i}")).collect()),
    }
}

fn robot_name(r: &RobotSpec) -> String {
    match r {
        RobotSpec::FreeCamera { .. } => "free-flying camera".into(),
        RobotSpec::PanTilt { .. } => "pan-tilt head".into(),
        RobotSpec::Arm { model, .. } => format!("arm {model:?} (eye-in-hand)"),
        RobotSpec::EyeToHand { model, .. } => format!("arm {model:?} (eye-to-hand)"),
        RobotSpec::Unicycle { pan: true, .. } => "unicycle with pan camera".into(),
        RobotSpec::Unicycle { pan: false, .. } => "unicycle (differential drive), fixed camera".into(),
    }
}

fn target_name(k: TargetKind) -> &'static str {
    match k {
        TargetKind::Points => "points",
        TargetKind::Segments => "segments",
        TargetKind::Lines => "lines",
        TargetKind::Circle => "circle",
        TargetKind::Sphere => "sphere",
        TargetKind::Cylinder => "cylinder",
        TargetKind::Polygon => "polygon",
    }
}

/// The settings rows of the summary table.
pub fn summary(s: &Scenario, result: &RunResult) -> Vec<(String, String)> {
    let mut rows = Vec::new();
    rows.push(("stopped because".to_string(), result.message.clone()));
    if let Some(s) = result.singular_start {
        rows.push((
            "start".into(),
            format!(
                "singular configuration (singularity measure {:.2e} < threshold {:.2e}): one direction of motion is lost at the start",
                s.measure, s.threshold
            ),
        ));
    }
    if let Some(k) = result.local_minimum_at {
        rows.push((
            "local minimum".into(),
            format!(
                "run through (run_through_local_minimum): first at iteration {k}, {} iterations in one",
                result.local_minimum_iterations
            ),
        ));
    }
    if !s.description.is_empty() {
        rows.push(("description".into(), s.description.clone()));
    }
    rows.push(("robot".into(), robot_name(&s.robot)));
    let targets: Vec<String> = s.targets.iter().map(|t| target_name(t.kind()).to_string()).collect();
    rows.push(("targets".into(), targets.join(", ")));
    let features: Vec<String> = s
        .features
        .iter()
        .map(|f| {
            let mut d = format!("{:?}", f.kind()).to_lowercase();
            if let Some(sel) = &f.select {
                d.push_str(&format!(" [{}]", sel.join(", ")));
            }
            match f.family.depth() {
                DepthSpec::Current => {}
                DepthSpec::Desired => d.push_str(" (Z = Z*)"),
                DepthSpec::Constant(z) => d.push_str(&format!(" (Z = {z} m)")),
            }
            d
        })
        .collect();
    rows.push(("features".into(), features.join(", ")));
    let c = &s.control;
    let l_hat = match c.interaction {
        InteractionSpec::Current => "L̂ = L (current)".to_string(),
        InteractionSpec::Desired => "L̂ = L* (desired)".to_string(),
        InteractionSpec::Mean => "L̂ = ½ (L + L*) (mean)".to_string(),
        InteractionSpec::Supplied => "L̂ supplied by the caller".to_string(),
        InteractionSpec::Broyden => {
            use vservo::sim::scenario::BroydenInitial;
            let b = c.broyden.unwrap_or_default();
            let from = match b.initial {
                BroydenInitial::Desired => "L*",
                BroydenInitial::Current => "L at the start",
            };
            format!("L̂ estimated on-line (Broyden, α = {}, from {from})", b.alpha)
        }
        InteractionSpec::Learned => {
            use vservo::sim::scenario::LearningPose;
            let l = c.learning.unwrap_or_default();
            let at = match l.at {
                LearningPose::Desired => "desired",
                LearningPose::Start => "start",
            };
            format!("L̂ learned off-line from {} exploratory motions at the {at} pose", l.samples)
        }
    };
    rows.push(("interaction matrix".into(), l_hat));
    if let vservo::sim::scenario::ProjectorSpec::Large([e0, e1]) = c.projector {
        rows.push(("projector".into(), format!("large (Marey & Chaumette 2010), σ from 0 at ‖e‖ = {e0} to 1 at {e1}")));
    }
    rows.push((
        "gain λ".into(),
        match c.gain {
            GainSpec::Constant(l) => format!("{l} (1/s)"),
            GainSpec::Adaptive([a, b, p]) => format!("adaptive: λ(0) = {a}, λ(∞) = {b}, λ'(0) = {p}"),
        },
    ));
    let inverse = match c.inverse {
        InverseSpec::PseudoInverse => "pseudo-inverse",
        InverseSpec::DampedLeastSquares => "damped least squares",
        InverseSpec::Transpose => "transpose",
    };
    rows.push(("inverse".into(), inverse.into()));
    if c.feed_forward != FeedForwardSpec::None {
        rows.push(("target motion".into(), format!("{:?}", c.feed_forward).to_lowercase()));
    }
    if s.noise.pixel_sigma > 0.0 {
        rows.push(("pixel noise σ".into(), format!("{} px (seed {})", s.noise.pixel_sigma, s.noise.seed)));
    }
    if s.noise.estimated_camera.is_some() {
        rows.push(("calibration".into(), "coarse (noise.estimated_camera)".into()));
    }
    rows.push(("stop at ‖e‖ <".into(), format!("{:e}", s.stop_error)));
    rows.push(("iteration cap".into(), s.max_iterations.to_string()));
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_made_unique() {
        assert_eq!(unique_names(&["x", "y", "x", "y", "z"]), ["x1", "y1", "x2", "y2", "z"]);
    }

    /// The built-in `zoom-pixel-point` reports its focal factor under its
    /// own name, in the joint columns of the report.
    #[test]
    fn the_zoom_is_reported_as_rho() {
        let b = vservo::sim::scenario::builtin::get("zoom-pixel-point").expect("built in");
        let s = Scenario::from_toml(b.text, b.name).expect("valid");
        let mut sim = Simulation::new(&s).expect("builds");
        let r = sim.run(vservo::sim::runner::RunOptions { record: true, ..Default::default() }).expect("runs");
        let data = run_data(&sim, &s, b.text, &r);
        let joints = data.joints.expect("ρ recorded");
        assert_eq!((joints.q_names, joints.q_dot_names), (vec!["ρ = f/f0".to_string()], vec!["ρ̇ (1/s)".to_string()]));
        assert_eq!(joints.q[0], [1.0]);
        assert!(joints.q.last().expect("rows")[0] > 1.1);
    }
}
