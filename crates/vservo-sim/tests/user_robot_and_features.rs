//! `Simulation::builder`: a user's own robot (any `Robot`) and own feature
//! (any `FeatureSource`) run in the scenario loop without forking the crate.

use nalgebra::{DMatrix, Point3, Vector3};
use vservo_core::{
    Pose,
    control::{Selection, Task},
    feature::PointFeature,
};
use vservo_sim::runner::{FeatureSource, Outcome, RunOptions, Simulation};
use vservo_sim::scenario::{Scenario, builtin};
use vservo_sim::{Command, CommandFrame, JointLimit, Mounting, Robot, SimError, Singularity, StepReport};

/// A gantry: three prismatic joints that translate the camera along its own
/// axes, `f_m_c(q) = f_m_c0 · T(q)`, so that `c_J = [I₃; 0]` exactly.
struct Gantry {
    f_m_c0: Pose,
    q: [f64; 3],
    limits: [JointLimit; 3],
}

impl Robot for Gantry {
    fn name(&self) -> &str {
        "gantry"
    }
    fn mounting(&self) -> Mounting {
        Mounting::EyeInHand
    }
    fn dof(&self) -> usize {
        3
    }
    fn joint_positions(&self) -> &[f64] {
        &self.q
    }
    fn set_joint_positions(&mut self, q: &[f64]) -> Result<(), SimError> {
        if q.len() != 3 {
            return Err(SimError::JointCount { what: "gantry joints", expected: 3, got: q.len() });
        }
        self.q.copy_from_slice(q);
        Ok(())
    }
    fn joint_limits(&self) -> &[JointLimit] {
        &self.limits
    }
    fn accepts(&self, frame: CommandFrame) -> bool {
        frame == CommandFrame::Joints
    }
    fn step(&mut self, command: &Command<'_>, dt: f64) -> Result<StepReport, SimError> {
        let Command::Joints(qd) = command else {
            return Err(SimError::UnsupportedCommand { robot: "gantry", frame: command.frame() });
        };
        if qd.len() != 3 || qd.iter().any(|v| !v.is_finite()) {
            return Err(SimError::NonFinite { what: "gantry joint velocities" });
        }
        for (q, v) in self.q.iter_mut().zip(qd.iter()) {
            *q += v * dt;
        }
        let applied = vservo_core::Screw::new(qd[0], qd[1], qd[2], 0.0, 0.0, 0.0);
        Ok(StepReport {
            applied_camera_screw: applied,
            saturation: 1.0,
            joint_limits: Default::default(),
            singular: false,
        })
    }
    fn f_m_c(&self) -> Pose {
        self.f_m_c0 * Pose::from_translation(Vector3::from(self.q))
    }
    fn camera_jacobian(&self, out: &mut DMatrix<f64>) -> Result<(), SimError> {
        out.fill(0.0);
        for i in 0..3 {
            out[(i, i)] = 1.0;
        }
        Ok(())
    }
    fn singularity(&self) -> Singularity {
        Singularity { measure: 1.0, threshold: 0.0 }
    }
}

/// The image of the target's centre, a feature the user computes.
struct Centre;

impl FeatureSource for Centre {
    fn push(&mut self, task: &mut Task, current: &[Pose], desired: &[Pose]) -> vservo_core::Result<()> {
        let o = Point3::origin();
        let s = PointFeature::from_object_point(&current[0], &o)?;
        let s_star = PointFeature::from_object_point(&desired[0], &o)?;
        task.push(&s, &s_star, Selection::all())
    }
}

/// The 4-point scenario with a pure translation to the goal (a gantry
/// cannot rotate the camera).
fn translation_only() -> Scenario {
    let text = builtin::get("ibvs-4-points").map(|b| b.text).unwrap_or_default();
    let mut s = Scenario::from_toml(text, "ibvs-4-points").expect("built-in");
    s.initial.tu_deg = Some([0.0; 3]);
    s.initial.t = Some([0.08, -0.05, 0.9]);
    s
}

fn gantry() -> Gantry {
    Gantry { f_m_c0: Pose::identity(), q: [0.0; 3], limits: [JointLimit::UNLIMITED; 3] }
}

#[test]
fn a_user_robot_with_a_user_feature_converges() {
    let s = translation_only();
    let mut sim = Simulation::builder(&s).robot(gantry()).feature(Centre).build().expect("valid");
    let r = sim.run(RunOptions { record: true, analysis: false, frames_every: 0 }).expect("runs");
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    let rec = r.recording.expect("recorded");
    // 8 rows of the four points, then 2 of the user's centre.
    assert_eq!(rec.task_dim(), 10);
    // The gantry's joints are recorded: q moved by the camera's translation.
    let last = rec.last().expect("rows");
    assert_eq!(last.q.len(), 3);
    let t = r.final_c_m_o.translation;
    assert!((t - Vector3::new(0.0, 0.0, 0.75)).norm() < 1e-5, "{t:?}");
    assert!((last.q[2] - 0.15).abs() < 1e-4, "{:?}", last.q);
}

#[test]
fn user_features_may_replace_the_scenario_features() {
    let mut s = translation_only();
    s.features.clear();
    assert!(Simulation::new(&s).is_err(), "a scenario alone needs a feature");
    // The centre alone constrains 2 of 3 joints; with it the loop runs.
    let mut sim = Simulation::builder(&s).robot(gantry()).feature(Centre).build().expect("valid");
    let r = sim.run(RunOptions::default()).expect("runs");
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
}

/// A user feature has no priority level: with a scenario whose features
/// are on several levels the build is a typed error, not a guess.
#[test]
fn user_features_are_refused_with_a_priority_stack() {
    let b = builtin::get("stack-tracking-kalman").expect("built in");
    let s = Scenario::from_toml(b.text, b.name).expect("valid");
    Simulation::new(&s).expect("the stack alone builds");
    let r = Simulation::builder(&s).feature(Centre).build();
    assert!(matches!(r, Err(SimError::InvalidParameter { what: "features", .. })), "{:?}", r.err());
}
