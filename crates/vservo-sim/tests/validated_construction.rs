//! A scenario built or edited in code is validated when the simulation is
//! built: bad indices, unknown names and absurd sizes are typed errors,
//! never a panic; and absurd magnitudes end a run at once with a clear
//! result instead of hanging or silently freezing the camera.

use std::time::{Duration, Instant};
use vservo_sim::SimError;
use vservo_sim::runner::{Outcome, RunOptions, Simulation};
use vservo_sim::scenario::{GainSpec, MAX_ITERATIONS, RobotSpec, Scenario, builtin};

fn example() -> Scenario {
    let text = builtin::get("ibvs-4-points").map(|b| b.text).unwrap_or_default();
    Scenario::from_toml(text, "ibvs-4-points").expect("the built-in parses")
}

fn rejected_key(s: &Scenario) -> String {
    match Simulation::new(s) {
        Err(SimError::Scenario(e)) => e.key.clone().unwrap_or_default(),
        Err(e) => panic!("expected a scenario error, got {e}"),
        Ok(_) => panic!("accepted"),
    }
}

#[test]
fn a_bad_target_index_is_a_typed_error() {
    let mut s = example();
    s.features[0].target = 7;
    assert_eq!(rejected_key(&s), "feature[0].target");
}

#[test]
fn an_unknown_component_name_is_a_typed_error() {
    let mut s = example();
    s.features[0].select = Some(vec!["x".into(), "bogus".into()]);
    assert!(rejected_key(&s).starts_with("feature[0].select"));
}

#[test]
fn an_unbounded_recording_is_refused_before_running() {
    let mut s = example();
    s.max_iterations = usize::MAX;
    assert_eq!(rejected_key(&s), "max_iterations");
    s.max_iterations = MAX_ITERATIONS;
    assert!(Simulation::new(&s).is_ok());
}

#[test]
fn a_non_finite_initial_pose_is_refused() {
    let s = example();
    let bad = vservo_core::Pose::from_translation_tu_deg([f64::NAN, 0.0, 1.0], [0.0; 3]);
    assert!(matches!(Simulation::with_initial_pose(&s, &bad), Err(SimError::NonFinite { .. })));
}

/// `dt` and the gain around 1e155 used to pass the checks and then spin
/// forever in the free camera's step. Now the run ends at its first
/// iteration with an error naming the non-finite pose.
#[test]
fn huge_time_steps_and_gains_end_the_run_at_once() {
    for (dt, gain) in [(1e155, 0.5), (0.04, 1e300), (1e155, 1e155)] {
        let mut s = example();
        s.dt = dt;
        s.control.gain = GainSpec::Constant(gain);
        s.robot = RobotSpec::FreeCamera { max_linear_speed: None, max_angular_speed_deg: None, zoom: None };
        let t0 = Instant::now();
        let result = Simulation::new(&s).and_then(|mut sim| sim.run(RunOptions::default()));
        assert!(t0.elapsed() < Duration::from_secs(5), "dt {dt}, gain {gain}: took {:?}", t0.elapsed());
        match result {
            Err(SimError::Core(vservo_core::Error::NonFinite { .. }) | SimError::NonFinite { .. }) => {}
            Ok(r) => assert!(matches!(r.outcome, Outcome::Diverged | Outcome::FeatureLeftImage), "{r:?}"),
            Err(e) => panic!("dt {dt}, gain {gain}: unexpected error {e}"),
        }
    }
}

/// A huge gain with speed limits used to overflow ‖v‖ to ∞, the scale
/// factor to 0 and the applied velocity to 0: the camera froze and the run
/// reported `iteration-limit`. The saturated camera now moves at its speed
/// limit, in the direction of the command, and the error falls.
#[test]
fn a_huge_gain_with_speed_limits_moves_at_the_limit() {
    let mut s = example();
    s.control.gain = GainSpec::Constant(1e200);
    s.max_iterations = 1000;
    let mut sim = Simulation::new(&s).expect("valid");
    let r = sim.run(RunOptions { record: true, analysis: false, frames_every: 0 }).expect("runs");
    let rec = r.recording.as_ref().expect("recorded");
    let first = rec.rows()[0];
    let v = first.applied.fixed_rows::<3>(0).norm();
    let w = first.applied.fixed_rows::<3>(3).norm();
    // Limits of the built-in: 1 m/s and 90°/s; the binding one is met.
    assert!(v <= 1.0 + 1e-12 && w <= 90f64.to_radians() + 1e-12, "v {v}, ω {w}");
    assert!((v - 1.0).abs() < 1e-9 || (w - 90f64.to_radians()).abs() < 1e-9, "v {v}, ω {w}");
    // Same direction as the command.
    let (c, a) = (first.commanded / first.commanded.amax(), first.applied / first.applied.amax());
    assert!((c - a).norm() < 1e-9, "{c:?} vs {a:?}");
    // It does not freeze: at the speed limit every step (a bang-bang loop
    // that chatters about the goal, measured ‖e‖ 0.35 -> 9e-3) the error
    // falls far below its start.
    assert!(r.final_error < 0.1 * first.e_norm, "{} -> {}: {}", first.e_norm, r.final_error, r.message);
}
