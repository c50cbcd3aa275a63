//! Issue 10: the point-to-line distance, the angle between two lines and
//! the multi-camera (stereo) point in scenario files — their built-ins'
//! outcomes, pixel noise and coarse intrinsics applied to them, and the
//! keys `vservo check` refuses.

use nalgebra::Point3;
use vservo_core::{
    Pose,
    feature::{LineAngleFeature, PointLineDistanceFeature},
    primitive::Line3,
};
use vservo_sim::{
    runner::{Outcome, RunOptions, RunResult, Simulation},
    scenario::{Scenario, builtin},
};

fn text(name: &str) -> String {
    builtin::get(name).unwrap_or_else(|| panic!("{name} is built in")).text.to_string()
}

fn parse(text: &str) -> Scenario {
    Scenario::from_toml(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

fn run(text: &str) -> RunResult {
    let s = parse(text);
    let mut sim = Simulation::new(&s).unwrap_or_else(|e| panic!("{e}"));
    let r = sim.run(RunOptions { record: false, analysis: false, frames_every: 0 }).unwrap_or_else(|e| panic!("{e}"));
    println!("{}: {} after {} iterations: {}", s.name, r.outcome, r.iterations, r.message);
    r
}

/// The key `text` is refused at.
fn refused_at(text: &str) -> String {
    let e = Scenario::from_toml(text, "t").expect_err("refused");
    println!("{e}");
    e.key.unwrap_or_default()
}

/// With 0.5 px of noise and stop_error = 0 (the noisy error never falls
/// below 1e-6), over the scenario's iterations.
fn noisy(text: &str) -> String {
    format!("{}\n[noise]\nseed = 3\npixel_sigma = 0.5\n", text.replace("stop_error = 1e-6", "stop_error = 0.0"))
}

/// A coarse calibration: px, py 15 % off, u0, v0 by 30 / 25 px.
fn coarse(text: &str) -> String {
    format!("{text}\n[noise]\nestimated_camera = {{ px = 920.0, py = 680.0, u0 = 350.0, v0 = 215.0 }}\n")
}

/// The true distance of the point to the line at the final pose of
/// `point-line-distance` (both targets in target 0's frame).
fn true_distance(c_m_o: &Pose) -> f64 {
    let line = Line3::from_point_direction(&Point3::new(0.0, -0.1, 0.0), &nalgebra::Vector3::x()).expect("line");
    PointLineDistanceFeature::from_object(c_m_o, &Point3::new(0.05, 0.1, 0.0), &line).expect("visible").distance()
}

#[test]
fn the_point_reaches_the_line() {
    let base = text("point-line-distance");
    let initial = parse(&base).initial.to_pose().expect("pose");
    let r = run(&base);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    let (d0, d) = (true_distance(&initial), true_distance(&r.final_c_m_o));
    println!("true distance {d0:.4} -> {d:.2e}");
    assert!(d.abs() < 1e-6 && d0.abs() > 0.1, "{d0} -> {d}");
    // Noise changes the final error: the point ends off the line.
    let noisy_run = run(&noisy(&base));
    let dn = true_distance(&noisy_run.final_c_m_o);
    println!("with 0.5 px noise: {dn:.2e}");
    assert!(dn.abs() > 1e-5 && dn.abs() < 5e-3, "{dn}");
    // A coarse calibration is applied (another path), and since incidence
    // is invariant under the affine pixel-to-metre map, the point still
    // ends on the line.
    let c = run(&coarse(&base));
    assert_eq!(c.outcome, Outcome::Converged, "{}", c.message);
    let dc = true_distance(&c.final_c_m_o);
    assert!(dc.abs() < 1e-6, "{dc}");
    assert_ne!(c.iterations, r.iterations);
    // The keys are checked where they are.
    assert_eq!(refused_at(&base.replace("line_target = 1", "line_target = 0")), "feature[0].line_target");
    assert_eq!(refused_at(&base.replace("line_target = 1", "line_target = 2")), "feature[0].line_target");
    assert_eq!(refused_at(&base.replace("line = 0", "line = 1")), "feature[0].line");
    assert_eq!(refused_at(&base.replace("point = 0\n", "point = 1\n")), "feature[0].point");
    assert_eq!(refused_at(&base.replace("line = 0", "line = 0\nlines = [0, 1]")), "feature[0].lines");
}

/// The true angle between the two edges' images at `c_m_o`.
fn true_angle(c_m_o: &Pose) -> f64 {
    let p = Point3::new(-0.1, -0.1, 0.0);
    let a = Line3::from_point_direction(&p, &nalgebra::Vector3::x()).expect("line");
    let b = Line3::from_point_direction(&p, &nalgebra::Vector3::y()).expect("line");
    LineAngleFeature::from_lines3(c_m_o, &a, &b).expect("visible").angle()
}

#[test]
fn the_line_angle_reaches_its_desired_value() {
    let base = text("line-angle");
    let s = parse(&base);
    let (initial, goal) =
        (true_angle(&s.initial.to_pose().expect("pose")), true_angle(&s.desired_pose().expect("pose")));
    let r = run(&base);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    let end = true_angle(&r.final_c_m_o);
    println!("angle {:.3}° -> {:.6}° (goal {:.3}°)", initial.to_degrees(), end.to_degrees(), goal.to_degrees());
    assert!((end - goal).abs() < 1e-6 && (initial - goal).abs() > 0.05, "{initial} {end} {goal}");
    let n = run(&noisy(&base));
    let en = (true_angle(&n.final_c_m_o) - goal).abs();
    println!("with 0.5 px noise: {en:.2e} rad");
    assert!(en > 1e-6 && en < 1e-2, "{en}");
    // A coarse calibration distorts angles (px ≠ py): the measured angle
    // reaches its (distorted) goal, the true one does not.
    let c = run(&coarse(&base));
    assert_eq!(c.outcome, Outcome::Converged, "{}", c.message);
    let ec = (true_angle(&c.final_c_m_o) - goal).abs();
    println!("with a coarse calibration: {ec:.2e} rad");
    assert!(ec > 1e-4, "{ec}");
    assert_eq!(refused_at(&base.replace("lines = [0, 1]\n", "lines = [1, 1]\n")), "feature[0].lines");
    assert_eq!(refused_at(&base.replace("lines = [0, 1]\n", "lines = [0, 2]\n")), "feature[0].lines");
}

fn pose_error(s: &Scenario, c_m_o: &Pose) -> (f64, f64) {
    let d = s.desired_pose().expect("pose") * c_m_o.inverse();
    (d.translation.norm(), d.theta_u().angle())
}

#[test]
fn the_stereo_pair_converges_to_the_pose() {
    let base = text("stereo-points");
    let s = parse(&base);
    let r = run(&base);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    let (et, er) = pose_error(&s, &r.final_c_m_o);
    println!("pose error {et:.2e} m {er:.2e} rad");
    assert!(et < 1e-5 && er < 1e-5, "{et} {er}");
    // Noise in both cameras changes the final error.
    let n = run(&noisy(&base));
    let (nt, nr) = pose_error(&s, &n.final_c_m_o);
    println!("with 0.5 px noise: {nt:.2e} m {nr:.2e} rad");
    assert!(nt > 1e-5 && nt < 5e-3, "{nt} {nr}");
    // The coarse calibration applies to both cameras: another path, the
    // same goal (s* is measured through it too).
    let c = run(&coarse(&base));
    assert_eq!(c.outcome, Outcome::Converged, "{}", c.message);
    let (ct, cr) = pose_error(&s, &c.final_c_m_o);
    assert!(ct < 1e-4 && cr < 1e-4, "{ct} {cr}");
    assert_ne!(c.iterations, r.iterations);
    // Three cameras: six components per point; a rig of 8 extra cameras,
    // an empty rig, a bad pose and a rig camera looking away are refused.
    let three = base.replace(
        "rig = [{ t = [-0.1, 0.0, 0.0] }]",
        "rig = [{ t = [-0.1, 0.0, 0.0] }, { t = [0.0, 0.05, 0.0] }]\nselect = [\"x2\", \"y2\", \"x0\"]",
    );
    assert_ne!(three, base);
    let t = run(&three);
    assert_eq!(t.outcome, Outcome::Converged, "{}", t.message);
    let (tt, tr) = pose_error(&s, &t.final_c_m_o);
    assert!(tt < 1e-5 && tr < 1e-5, "{tt} {tr}");
    let rig = |r: &str| base.replace("rig = [{ t = [-0.1, 0.0, 0.0] }]", r);
    assert_eq!(refused_at(&rig("rig = []")), "feature[0].rig");
    assert_eq!(refused_at(&rig(&format!("rig = [{}]", ["{ t = [0.1, 0.0, 0.0] }"; 8].join(", ")))), "feature[0].rig");
    assert_eq!(
        refused_at(&rig("rig = [{ tu_deg = [0.0, 1.0, 0.0], rpy_deg = [0.0, 0.0, 0.0] }]")),
        "feature[0].rig[0].tu_deg"
    );
    assert_eq!(refused_at(&rig("rig = [{ tu_deg = [0.0, 180.0, 0.0] }]")), "feature[0].rig[0]");
    assert_eq!(refused_at(&rig("rig = [{ t = [0.1, 0.0, 0.0] }]\nselect = [\"x2\"]")), "feature[0].select");
    // The camera in the loop renders the reference camera only.
    let images = format!("{base}\n[image]\nrender = true\n\n[tracker]\nkind = \"dots\"\n");
    assert_eq!(refused_at(&images), "feature[0].kind");
}
