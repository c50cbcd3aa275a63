//! Issue 10: the eye-to-hand camera placed by `[robot] f_m_c`, and the
//! placement the controller believes (`estimated_f_m_c`).

use vservo_core::{Pose, ThetaU};
use vservo_sim::{
    runner::{Outcome, RunOptions, RunResult, Simulation},
    scenario::{Scenario, builtin},
};

fn run(text: &str) -> RunResult {
    let s = Scenario::from_toml(text, "test").unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(&s).unwrap_or_else(|e| panic!("{e}"));
    sim.run(RunOptions { record: true, analysis: false, frames_every: 0 }).unwrap_or_else(|e| panic!("{e}"))
}

fn rows(r: &RunResult) -> Vec<(f64, Pose)> {
    r.recording.as_ref().expect("recorded").rows().iter().map(|row| (row.e_norm, row.c_m_o)).collect()
}

fn scenario() -> Scenario {
    Scenario::from_toml(builtin::get("arm-eye-to-hand").expect("built in").text, "arm-eye-to-hand").expect("valid")
}

/// A pose as an exact TOML `matrix` (Rust's `{:?}` prints f64 round-trip).
fn matrix(p: &Pose) -> String {
    let m = p.to_homogeneous();
    let rows: Vec<String> =
        (0..4).map(|i| format!("[{:?}, {:?}, {:?}, {:?}]", m[(i, 0)], m[(i, 1)], m[(i, 2)], m[(i, 3)])).collect();
    format!("{{ matrix = [{}] }}", rows.join(", "))
}

/// The built-in `arm-eye-to-hand` with the camera placed by `f_m_c`
/// (its `[initial]` removed) and optionally a believed placement.
fn placed(f_m_c: &Pose, estimated: Option<&Pose>) -> String {
    let base = builtin::get("arm-eye-to-hand").expect("built in").text;
    let start = base.find("[initial]").expect("initial");
    let end = base.find("[desired]").expect("desired");
    let mut robot = format!("f_m_c = {}\n", matrix(f_m_c));
    if let Some(e) = estimated {
        robot += &format!("estimated_f_m_c = {}\n", matrix(e));
    }
    let text = format!("{}{}", &base[..start], &base[end..]);
    text.replacen("[robot]\n", &format!("[robot]\n{robot}"), 1)
}

/// Today's placement of the built-in: `f_m_c = f_m_e(q0) e_m_o c_m_o⁻¹`.
fn default_f_m_c() -> Pose {
    let s = scenario();
    let vservo_sim::scenario::RobotSpec::EyeToHand { model, q0_deg, e_m_o, .. } = &s.robot else {
        panic!("eye-to-hand")
    };
    let arm = model.build_at(q0_deg, None).expect("arm");
    let e_m_o = e_m_o.as_ref().map(|p| p.to_pose().expect("pose")).unwrap_or_default();
    arm.f_m_e() * e_m_o * s.initial_pose().inverse()
}

#[test]
fn the_key_places_the_camera_and_the_default_is_todays_placement() {
    let f_m_c0 = default_f_m_c();
    let today = rows(&run(builtin::get("arm-eye-to-hand").expect("built in").text));
    // The key at today's placement: the same run (to round-off: the
    // matrix goes through text).
    let same = rows(&run(&placed(&f_m_c0, None)));
    assert_eq!(same.len(), today.len());
    let worst = same.iter().zip(&today).map(|(a, b)| (a.0 - b.0).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "‖e‖ differs by {worst:e}");
    // Moving the camera by δ (5 cm along its x, 4 cm back, 3° about y)
    // moves the start to c_m_o = δ⁻¹ c_m_o(initial).
    let delta = Pose::new(nalgebra::Vector3::new(0.05, 0.0, -0.04), ThetaU::from_degrees(0.0, 3.0, 0.0));
    let moved = run(&placed(&(f_m_c0 * delta), None));
    let start = rows(&moved)[0].1;
    let expected = delta.inverse() * scenario().initial_pose();
    let gap = expected.inverse() * start;
    assert!(gap.translation.norm() < 1e-9 && gap.rotation.angle() < 1e-9, "{start} vs {expected}");
    assert!((start.translation - today[0].1.translation).norm() > 0.04);
    assert_eq!(moved.outcome, Outcome::Converged, "{}", moved.message);
}

#[test]
fn a_believed_placement_error_changes_the_trajectory_and_still_converges() {
    let f_m_c = default_f_m_c();
    let exact = run(&placed(&f_m_c, Some(&f_m_c)));
    // 1 cm and 2° of extrinsic calibration error
    let err = Pose::new(nalgebra::Vector3::new(0.01, 0.0, 0.0), ThetaU::from_degrees(2.0, 0.0, 0.0));
    let off = run(&placed(&f_m_c, Some(&(f_m_c * err))));
    let (a, b) = (rows(&exact), rows(&off));
    println!("exact placement: {} iterations, believed 1 cm / 2° off: {} iterations", a.len(), b.len());
    assert_eq!(exact.outcome, Outcome::Converged, "{}", exact.message);
    assert_eq!(off.outcome, Outcome::Converged, "{}", off.message);
    assert_eq!(a[0].0, b[0].0, "same start");
    assert_ne!(a[1].0, b[1].0, "the law used another c_J");
    // The believed placement is the true one: the run without the key.
    let plain = rows(&run(&placed(&f_m_c, None)));
    assert_eq!(a, plain);
}

#[test]
fn the_placement_keys_are_checked() {
    let f_m_c = default_f_m_c();
    let base = builtin::get("arm-eye-to-hand").expect("built in").text;
    // f_m_c with [initial]: the run would ignore [initial]
    let both = base.replacen("[robot]\n", &format!("[robot]\nf_m_c = {}\n", matrix(&f_m_c)), 1);
    let e = Scenario::from_toml(&both, "t").expect_err("refused");
    assert_eq!(e.key.as_deref(), Some("initial"), "{e}");
    // without either, [initial] is missing
    let text = placed(&f_m_c, None).replacen(&format!("f_m_c = {}\n", matrix(&f_m_c)), "", 1);
    let e = Scenario::from_toml(&text, "t").expect_err("refused");
    assert!(e.message.contains("missing field `initial`"), "{e}");
    // a non-finite or non-rigid placement is refused at its key
    let bad = placed(&f_m_c, None).replacen("f_m_c = { matrix", "f_m_c = { t = [0.0, 0.0, nan] }\n#", 1);
    let e = Scenario::from_toml(&bad, "t").expect_err("refused");
    assert!(e.key.as_deref().is_some_and(|k| k.starts_with("robot.f_m_c")), "{e}");
    let bad = placed(&f_m_c, Some(&f_m_c)).replacen(
        &format!("estimated_f_m_c = {}", matrix(&f_m_c)),
        "estimated_f_m_c = { t = [0.0, inf, 0.0] }",
        1,
    );
    let e = Scenario::from_toml(&bad, "t").expect_err("refused");
    assert!(e.key.as_deref().is_some_and(|k| k.starts_with("robot.estimated_f_m_c")), "{e}");
    // a camera that does not see the target at the start
    let behind = f_m_c * Pose::new(nalgebra::Vector3::new(0.0, 0.0, 2.0), ThetaU::from_degrees(0.0, 0.0, 0.0));
    let e = Scenario::from_toml(&placed(&behind, None), "t").expect_err("refused");
    assert_eq!(e.key.as_deref(), Some("robot.f_m_c"), "{e}");
}

#[test]
fn another_start_moves_the_arm_not_the_fixed_camera() {
    let f_m_c = default_f_m_c();
    let s = Scenario::from_toml(&placed(&f_m_c, None), "t").expect("valid");
    // The object 3 cm to the side and 4° about the optical axis from the
    // scenario's start, seen by the same fixed camera.
    let nudge = Pose::new(nalgebra::Vector3::new(0.03, -0.01, 0.02), ThetaU::from_degrees(0.0, 0.0, 4.0));
    let start = s.initial_pose() * nudge;
    let moved = s.reaching(&start).expect("reachable").expect("placed by f_m_c");
    let vservo_sim::scenario::RobotSpec::EyeToHand { q0_deg: q_moved, .. } = &moved.robot else { panic!() };
    let vservo_sim::scenario::RobotSpec::EyeToHand { q0_deg: q_base, .. } = &s.robot else { panic!() };
    assert!(q_moved.iter().zip(q_base).any(|(a, b)| (a - b).abs() > 0.5), "{q_moved:?} vs {q_base:?}");
    // The simulation started there sees the object at `start`, through the
    // camera that did not move, and converges.
    let mut sim = Simulation::with_initial_pose(&s, &start).expect("reachable start");
    let r = sim.run(RunOptions { record: true, analysis: false, frames_every: 0 }).expect("runs");
    let first = rows(&r)[0].1;
    let gap = start.inverse() * first;
    assert!(gap.translation.norm() < 1e-9 && ThetaU::from_rotation(&gap.rotation).angle() < 1e-9, "{first} vs {start}");
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    // A [sweep] table is accepted with f_m_c: a sweep moves the arm.
    let swept = format!("{}\n[sweep]\ntranslation = 0.02\nrotation_deg = 5.0\n", placed(&f_m_c, None));
    assert!(Scenario::from_toml(&swept, "t").is_ok());
    // An object 10 m away is out of the arm's reach: a typed error.
    let far = Pose::new(nalgebra::Vector3::new(0.0, 0.0, 10.0), ThetaU::from_degrees(0.0, 0.0, 0.0));
    let e = Simulation::with_initial_pose(&s, &far).err().expect("unreachable");
    assert!(matches!(e, vservo_sim::SimError::Unreachable { position, .. } if position > 8.0), "{e}");
}
