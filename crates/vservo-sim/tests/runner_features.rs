//! The runner end to end on the scenario keys that no built-in exercises
//! alone: secondary tasks, the unified camera, desired values, discrete
//! moments, other point parametrisations, pixel noise, moving targets with
//! known feed-forward, the stability analysis.

use vservo_core::Pose;
use vservo_sim::{
    runner::{Outcome, Recording, RunOptions, RunResult, Simulation},
    scenario::{Scenario, builtin},
};

const EXAMPLE: &str = include_str!("../scenarios/ibvs-4-points.toml");

fn parse(text: &str) -> Scenario {
    Scenario::from_toml(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

fn run(s: &Scenario) -> (RunResult, Recording) {
    let mut sim = Simulation::new(s).unwrap_or_else(|e| panic!("{e}"));
    let mut r =
        sim.run(RunOptions { record: true, analysis: false, frames_every: 0 }).unwrap_or_else(|e| panic!("{e}"));
    println!("{}: {} after {} iterations: {}", s.name, r.outcome, r.iterations, r.message);
    let rec = r.recording.take().expect("recorded");
    (r, rec)
}

fn pose_error(s: &Scenario, final_c_m_o: &Pose) -> (f64, f64) {
    let d = s.desired_pose().expect("pose") * final_c_m_o.inverse();
    (d.translation.norm(), d.theta_u().angle())
}

fn assert_converges_to_pose(s: &Scenario) -> (RunResult, Recording) {
    let (r, rec) = run(s);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    let (dt, dr) = pose_error(s, &r.final_c_m_o);
    assert!(dt < 1e-5 && dr < 1e-5, "{}: {dt:e} m {dr:e} rad", s.name);
    (r, rec)
}

/// One point to keep at the image centre, 1 m ahead.
const CENTRE_POINT: &str = r#"
name = "centre"
dt = 0.04
max_iterations = 250
stop_error = 0.0

[camera]
px = 800.0
py = 800.0
u0 = 320.0
v0 = 240.0
width = 640
height = 480

[robot]
kind = "free-camera"

[initial]
t = [0.05, -0.03, 1.0]
tu_deg = [0.0, 0.0, 0.0]

[desired]
values = [0.0, 0.0]

[[target]]
kind = "points"
points = [[0.0, 0.0, 0.0]]

[[feature]]
kind = "point"

[control]
gain = 1.0
"#;

/// Seed 000, "Example of secondary tasks": centring a point (2 constraints)
/// while moving along the optical axis at 5 cm/s in the null space.
#[test]
fn secondary_motion_along_the_optical_axis() {
    let without = parse(CENTRE_POINT);
    let (_, rec0) = run(&without);
    let with = parse(&format!("{CENTRE_POINT}\n[[secondary]]\nkind = \"optical-axis\"\nspeed = 0.05\n"));
    let (r, rec) = run(&with);
    assert_eq!(r.outcome, Outcome::IterationLimit);
    let n = rec.len();
    let vz_without = rec0.rows()[n - 1].commanded[2];
    let vz: Vec<f64> = (n - 100..n).map(|i| rec.rows()[i].commanded[2]).collect();
    let travelled = 1.0 - r.final_c_m_o.translation.z;
    println!(
        "applied v_z: {vz_without:.1e} without, {:.5}..{:.5} m/s with; travelled {travelled:.3} m; final ‖e‖ {:.1e}; cost {:?}",
        vz.iter().copied().fold(f64::INFINITY, f64::min),
        vz.iter().copied().fold(0.0, f64::max),
        r.final_error,
        rec.rows()[n - 1].secondary_cost
    );
    assert!(vz_without.abs() < 1e-9);
    assert!(vz.iter().all(|v| (v - 0.05).abs() < 1e-3), "{vz:?}");
    let e_without = rec0.rows()[n - 1].e_norm;
    assert!(
        r.final_error < 1e-5 && r.final_error < 2.0 * e_without,
        "the primary task is not disturbed: {} vs {e_without}",
        r.final_error
    );
    assert!(travelled > 0.4, "{travelled}");
    assert!(
        rec.rows().iter().all(|r| r.secondary_cost.is_some()) && rec0.rows().iter().all(|r| r.secondary_cost.is_none())
    );
}

/// Joint-limit avoidance on a Puma 560 whose wrist joint 5 starts at 90°,
/// inside the top 10% of its range [−100°, 100°]: with a 2-row primary task
/// (centre one point), the secondary task brings it back below 80° while
/// the point stays centred.
#[test]
fn secondary_joint_limit_avoidance_on_an_arm() {
    let arm = CENTRE_POINT.replace(
        "[robot]\nkind = \"free-camera\"",
        "[robot]\nkind = \"arm\"\nmodel = \"puma560\"\nq0_deg = [0.0, 45.0, -180.0, 0.0, 90.0, 0.0]",
    );
    let without = parse(&arm.replace("max_iterations = 250", "max_iterations = 500"));
    let with = parse(&format!(
        "{}\n[[secondary]]\nkind = \"joint-limits\"\nactivation = 0.1\nweight = 5.0\n",
        arm.replace("max_iterations = 250", "max_iterations = 500")
    ));
    let (r0, _) = run(&without);
    let (r, rec) = run(&with);
    assert_eq!(r.outcome, Outcome::IterationLimit, "{}", r.message);
    let cost: Vec<f64> = rec.rows().iter().map(|r| r.secondary_cost.expect("cost")).collect();
    println!(
        "joint-limit cost {:.3e} -> {:.3e}, final ‖e‖ {:.1e} (without the secondary task {:.1e})",
        cost[0],
        cost[cost.len() - 1],
        r.final_error,
        r0.final_error
    );
    // Measured: 2.18e-2 -> 0 (joint 5 back inside its band), ‖e‖ 8e-11.
    assert!(cost[0] > 1e-2 && cost[cost.len() - 1] < 1e-9, "{} -> {}", cost[0], cost[cost.len() - 1]);
    assert!(r.final_error < 1e-8);
    assert!(rec.rows().iter().map(|r| r.rank).all(|k| k == 2));
}

/// The unified (omnidirectional) camera: image points of a paracatadioptric
/// camera converge as the perspective ones do.
#[test]
fn unified_camera_points_converge() {
    let text = EXAMPLE
        .replace("model = \"pinhole\"", "model = \"unified\"\nxi = 0.8")
        .replace("px = 800.0", "px = 300.0")
        .replace("py = 800.0", "py = 300.0");
    let s = parse(&text);
    let (_, rec) = assert_converges_to_pose(&s);
    assert!(rec.rows().iter().map(|r| r.rank).all(|k| k == 6));
}

/// `[desired] values`: the normalised coordinates of the 4 points at the
/// desired pose give the same goal as the pose.
#[test]
fn desired_values_reach_the_desired_pose() {
    let (a, b) = (0.1 / 0.75, -0.1 / 0.75);
    let values = format!("values = [{b}, {b}, {a}, {b}, {a}, {a}, {b}, {a}]");
    let text = EXAMPLE.replace("t = [0.0, 0.0, 0.75]\ntu_deg = [0.0, 0.0, 0.0]", &values);
    let s = parse(&text);
    let (r, _) = run(&s);
    assert_eq!(r.outcome, Outcome::Converged);
    let (dt, dr) = pose_error(&parse(EXAMPLE), &r.final_c_m_o);
    assert!(dt < 1e-5 && dr < 1e-5, "{dt} {dr}");
}

/// Discrete moments of a set of coplanar points (Tahri & Chaumette 2005).
#[test]
fn discrete_moments_of_points_converge() {
    let text = EXAMPLE
        .replace(
            "points = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]]",
            "points = [[-0.15, -0.1, 0.0], [0.15, -0.1, 0.0], [0.15, 0.1, 0.0], [-0.15, 0.1, 0.0]]",
        )
        .replace("kind = \"point\"     # one 2-D point feature per target point, in order", "kind = \"moments\"")
        .replace("max_iterations = 1000", "max_iterations = 1500");
    let s = parse(&text);
    let (_, rec) = assert_converges_to_pose(&s);
    assert_eq!(rec.names, ["xn", "yn", "an", "sx", "sy", "alpha"]);
}

/// Pixel points, polar points, 3D points and a selected single point.
#[test]
fn other_point_parametrisations_converge() {
    for kind in ["pixel-point", "polar", "point3d"] {
        let text = EXAMPLE
            .replace(
                "kind = \"point\"     # one 2-D point feature per target point, in order",
                &format!("kind = \"{kind}\""),
            )
            .replace("max_iterations = 1000", "max_iterations = 2000");
        let (_, rec) = assert_converges_to_pose(&parse(&text));
        assert_eq!(rec.task_dim(), if kind == "point3d" { 12 } else { 8 }, "{kind}");
    }
    // Points 0 and 2 only (4 rows), and a constant depth in L: the task
    // converges, the pose is not constrained.
    let text = EXAMPLE.replace(
        "target = 0\n",
        "target = 0\npoint = 0\ndepth = { constant = 0.75 }\n\n[[feature]]\nkind = \"point\"\npoint = 2\n",
    );
    let (r, rec) = run(&parse(&text));
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    assert_eq!(rec.task_dim(), 4);
}

/// Gaussian pixel noise: seeded and reproducible; the pose is reached to the
/// noise level.
#[test]
fn pixel_noise_is_reproducible() {
    let noisy = |seed: u64| {
        parse(&format!(
            "{}\n[noise]\nseed = {seed}\npixel_sigma = 0.5\n",
            EXAMPLE
                .replace("stop_error = 1e-6", "stop_error = 0.0")
                .replace("max_iterations = 1000", "max_iterations = 600")
        ))
    };
    let (a, ra) = run(&noisy(1));
    let (b, rb) = run(&noisy(1));
    let (c, _) = run(&noisy(2));
    assert_eq!(ra, rb, "same seed, same run");
    assert_ne!(a.final_c_m_o, c.final_c_m_o, "another seed, another run");
    let (dt, dr) = pose_error(&parse(EXAMPLE), &a.final_c_m_o);
    println!("σ = 0.5 px: final ‖e‖ {:.2e}, pose error {dt:.2e} m {:.3}°", a.final_error, dr.to_degrees());
    assert!(a.final_error < 5e-3 && dt < 5e-3 && dr < 1e-2);
    let _ = b;
}

/// A free camera tracking a target translating at constant velocity: the
/// known-motion feed-forward removes the tracking error, P alone does not.
#[test]
fn known_feed_forward_with_a_translating_target() {
    let base = EXAMPLE
        .replace("stop_error = 1e-6", "stop_error = 0.0")
        .replace("max_iterations = 1000", "max_iterations = 750")
        .replace("t = [0.15, -0.1, 1.0]\ntu_deg = [10.0, -10.0, 50.0]", "t = [0.0, 0.0, 0.75]\ntu_deg = [0.0, 0.0, 0.0]")
        .replace(
            "[[feature]]",
            "motion = { kind = \"constant-velocity\", linear = [0.03, -0.02, 0.01], angular_deg = [0.0, 0.0, 2.0] }\n\n[[feature]]",
        );
    let (p, _) = run(&parse(&base));
    let known = base.replace("gain = 0.5 ", "gain = 0.5\nfeed_forward = \"known\" ");
    let (k, _) = run(&parse(&known));
    println!("final ‖e‖: P {:.2e}, known feed-forward {:.2e}", p.final_error, k.final_error);
    assert!(p.final_error > 1e-2);
    // Measured: 0.184 (P) and 1.3e-4 (known): the residual is the
    // discretisation (the target and the camera both move during a period).
    assert!(k.final_error < 1e-3 * p.final_error);
    // A sinusoidal target: the known feed-forward follows it too.
    let sin = |text: &str| {
        text.replace(
            "motion = { kind = \"constant-velocity\", linear = [0.03, -0.02, 0.01], angular_deg = [0.0, 0.0, 2.0] }",
            "motion = { kind = \"sinusoidal\", axis = [1.0, 0.0, 0.0], amplitude = 0.05, frequency = 0.1 }",
        )
    };
    let (p, p_rec) = run(&parse(&sin(&base)));
    let (k, k_rec) = run(&parse(&sin(&known)));
    let worst = |rec: &Recording| (100..rec.len()).map(|i| rec.rows()[i].e_norm).fold(0.0, f64::max);
    println!("sinusoid, largest ‖e‖ after 4 s: P {:.2e}, known {:.2e}", worst(&p_rec), worst(&k_rec));
    assert_eq!((p.outcome, k.outcome), (Outcome::IterationLimit, Outcome::IterationLimit));
    // Measured: 0.108 (P) and 1.45e-3 (known): ∂e/∂t is sampled at the
    // start of each period (zero-order hold), so the target's acceleration
    // leaves a lag of order ‖∂²e/∂t²‖ dt / λ.
    assert!(worst(&k_rec) < 0.02 * worst(&p_rec));
}

/// The analysis option records the smallest eigenvalue of `L̂⁺L` (positive
/// along a converging run), and the accessors describe the world.
#[test]
fn analysis_and_accessors() {
    let s = parse(EXAMPLE);
    let mut sim = Simulation::new(&s).expect("builds");
    assert_eq!(sim.tracked_points(), 4);
    assert_eq!(sim.scenario().name, "ibvs-4-points");
    assert_eq!(sim.cameras().image.expect("bounded").width, 640);
    let desired = sim.desired_image_points();
    let [u, v] = desired[0].expect("visible");
    assert!((u - (320.0 - 800.0 * 0.1 / 0.75)).abs() < 1e-9 && (v - (240.0 - 800.0 * 0.1 / 0.75)).abs() < 1e-9);
    let r = sim.run(RunOptions { record: true, analysis: true, frames_every: 0 }).expect("runs");
    let rec = r.recording.expect("recorded");
    assert!(rec.rows().iter().all(|r| r.stability_margin.is_some_and(|m| m > 0.0)));
    // From another initial pose.
    let start = Pose::from_translation_tu_deg([0.05, 0.0, 0.9], [0.0, 0.0, 10.0]);
    let r = Simulation::with_initial_pose(&s, &start).expect("builds").run(RunOptions::default()).expect("runs");
    assert_eq!(r.outcome, Outcome::Converged);
    assert!(r.recording.is_none());
}

/// Every built-in also runs without recording, to the same outcome.
#[test]
fn builtins_without_recording() {
    for name in ["rotation-180-mean", "ibvs-local-minimum", "pan-tilt-tracking-pi"] {
        let b = builtin::get(name).expect("built in");
        let s = Scenario::from_toml(b.text, b.name).expect("valid");
        let with = Simulation::new(&s)
            .expect("b")
            .run(RunOptions { record: true, analysis: false, frames_every: 0 })
            .expect("r");
        let without = Simulation::new(&s).expect("b").run(RunOptions::default()).expect("r");
        assert_eq!((with.outcome, with.iterations), (without.outcome, without.iterations), "{name}");
        assert_eq!(with.final_c_m_o, without.final_c_m_o);
    }
}

/// A priority stack's recording knows the level of each task row, and
/// gives `‖e_i‖` per level: on `stack-tracking-kalman` (level 0 the centre
/// point, level 1 the four corners) the levels' norms make up `‖e‖`, and
/// level 0 is tracked far more tightly than level 1 at the end.
#[test]
fn a_stack_recording_gives_each_levels_error() {
    let s = parse(builtin::get("stack-tracking-kalman").expect("built in").text);
    let (_, rec) = run(&s);
    assert_eq!(rec.levels, [0, 0, 1, 1, 1, 1, 1, 1, 1, 1]);
    assert_eq!(rec.level_count(), 2);
    for i in [0, 10, rec.len() - 1] {
        let (e0, e1) = (rec.level_error_norm(i, 0), rec.level_error_norm(i, 1));
        let e = rec.get(i).expect("row").e_norm;
        assert!((e0.hypot(e1) - e).abs() <= 1e-12 * e.max(1e-300), "{e0} {e1} {e}");
    }
    let last = rec.len() - 1;
    assert!(rec.level_error_norm(last, 0) < 1e-9, "{}", rec.level_error_norm(last, 0));
    assert!(rec.level_error_norm(last, 2).is_nan() && rec.level_error_norm(rec.len(), 0).is_nan());
    // A single task: one level, its norm the whole ‖e‖.
    let (_, single) = run(&parse(EXAMPLE));
    assert!(single.levels.is_empty() && single.level_count() == 1);
    assert_eq!(single.level_error_norm(5, 0), single.get(5).expect("row").e_norm);
}
