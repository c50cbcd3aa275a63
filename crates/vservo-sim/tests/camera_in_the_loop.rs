//! The camera in the loop (`[image] render = true`, `[tracker]`): the
//! servo closed through rendered frames and trackers reaches the pose the
//! exact-geometry run reaches, a lost dot is a typed outcome, and the
//! scenario checks refuse what the image path cannot measure.

use vservo_core::Pose;
use vservo_sim::{
    SimError,
    runner::{Outcome, RunOptions, RunResult, Simulation},
    scenario::{Scenario, builtin},
};

fn builtin_text(name: &str) -> String {
    builtin::get(name).unwrap_or_else(|| panic!("{name} is built in")).text.to_string()
}

fn parse(text: &str) -> Scenario {
    Scenario::from_toml(text, "test").unwrap_or_else(|e| panic!("{e}"))
}

fn run(s: &Scenario, frames_every: usize) -> RunResult {
    let mut sim = Simulation::new(s).unwrap_or_else(|e| panic!("{}: {e}", s.name));
    let r = sim.run(RunOptions { record: true, analysis: false, frames_every }).unwrap_or_else(|e| panic!("{e}"));
    println!("{}: {} after {} iterations: {}", s.name, r.outcome, r.iterations, r.message);
    r
}

/// Translation (m) and rotation angle (°) between two poses.
fn pose_gap(a: &Pose, b: &Pose) -> (f64, f64) {
    let d = a.inverse() * *b;
    (d.translation.norm(), d.theta_u().angle().to_degrees())
}

/// Issue 15: the loop closed on rendered dots converges to the pose of the
/// exact-geometry run within 1 mm and 0.1°.
#[test]
fn rendered_dots_reach_the_exact_runs_pose() {
    let exact = run(&parse(&builtin_text("ibvs-4-points")), 0);
    let images = run(&parse(&builtin_text("ibvs-4-points-images")), 0);
    assert_eq!(exact.outcome, Outcome::Converged);
    assert_eq!(images.outcome, Outcome::Converged);
    let (dt, dr) = pose_gap(&exact.final_c_m_o, &images.final_c_m_o);
    println!("final pose gap: {:.3e} m, {:.3e}°", dt, dr);
    assert!(dt < 1e-3 && dr < 0.1, "gap {dt} m, {dr}°");
    // and the run really went through the images: the trajectories differ
    // (the centre of a dot's image is not the projected centre)
    assert_ne!(exact.iterations, images.iterations);
}

/// With σ = 2 grey levels of noise and a blur, the loop still converges
/// near the goal (to a looser stop error: the noise sets a floor).
#[test]
fn rendered_dots_with_noise_and_blur_converge_near_the_goal() {
    let text = builtin_text("ibvs-4-points-images")
        .replace("stop_error = 1e-6", "stop_error = 1e-4")
        .replace("foreground = 30\n", "foreground = 30\nnoise_sigma = 2.0\nblur_sigma = 0.5\n");
    let s = parse(&text);
    assert_eq!(s.image.map(|i| i.noise_sigma), Some(2.0));
    let r = run(&s, 0);
    assert_eq!(r.outcome, Outcome::Converged);
    let desired = Pose::from_translation_tu_deg([0.0, 0.0, 0.75], [0.0; 3]);
    let (dt, dr) = pose_gap(&desired, &r.final_c_m_o);
    println!("noisy run: {:.3e} m, {:.3e}° from the goal", dt, dr);
    assert!(dt < 2e-3 && dr < 0.2, "gap {dt} m, {dr}°");
}

/// Issue 15: the six-moment servo runs on images (grey-level region
/// moments of each frame) and reaches the exact run's pose.
#[test]
fn six_moment_servo_runs_on_images() {
    let exact = run(&parse(&builtin_text("moments")), 0);
    let images = run(&parse(&builtin_text("moments-images")), 0);
    assert_eq!(exact.outcome, Outcome::Converged);
    assert_eq!(images.outcome, Outcome::Converged);
    let (dt, dr) = pose_gap(&exact.final_c_m_o, &images.final_c_m_o);
    println!("moments: final pose gap {:.3e} m, {:.3e}°", dt, dr);
    assert!(dt < 1e-3 && dr < 0.1, "gap {dt} m, {dr}°");
}

/// Issue 15: a dot that leaves the image ends the run in the typed
/// outcome (L = L* at 180°: the camera advances until the dots leave).
#[test]
fn a_dot_leaving_the_image_is_a_lost_track() {
    let text = builtin_text("rotation-180-desired") + "\n[image]\nrender = true\n\n[tracker]\nkind = \"dots\"\n";
    let r = run(&parse(&text), 0);
    assert_eq!(r.outcome, Outcome::TrackLost, "{}", r.message);
    assert!(r.message.contains("touches the image border"), "{}", r.message);
    // the exact run ends one iteration later, when a centre leaves
    let exact = run(&parse(&builtin_text("rotation-180-desired")), 0);
    assert_eq!(exact.outcome, Outcome::FeatureLeftImage);
    assert!(r.iterations <= exact.iterations);
}

/// The recorded image points are what the tracker measured, not the
/// projections.
#[test]
fn recorded_image_points_are_the_tracked_centres() {
    let s = parse(&builtin_text("ibvs-4-points-images"));
    let mut sim = Simulation::new(&s).unwrap_or_else(|e| panic!("{e}"));
    let r = sim.run(RunOptions { record: true, analysis: false, frames_every: 100 }).unwrap_or_else(|e| panic!("{e}"));
    let rec = r.recording.as_ref().expect("recorded");
    let first = &r.frames[0];
    assert_eq!(first.iteration, 0);
    assert_eq!(first.marks.len(), 4);
    for (k, m) in first.marks.iter().enumerate() {
        let p = rec.image_points.iter().find(|p| p.iter == 0 && p.point == k).expect("point recorded");
        assert_eq!([p.u, p.v], *m);
    }
    // frames every 100 iterations, and the last rendered one
    let its: Vec<usize> = r.frames.iter().map(|f| f.iteration).collect();
    assert_eq!(its[..its.len() - 1], (0..r.iterations).step_by(100).collect::<Vec<_>>()[..]);
    assert_eq!(its.last().copied(), Some(r.iterations - 1));
    assert!(r.frames.iter().all(|f| (f.image.width(), f.image.height()) == (640, 480)));
    // the taught marks are the tracked centres at convergence (to noise-free
    // rendering precision)
    let cl = sim.camera_loop().expect("camera in the loop");
    let last = r.frames.last().expect("a frame");
    for (m, d) in last.marks.iter().zip(cl.desired_marks()) {
        assert!((m[0] - d[0]).abs() < 1e-3 && (m[1] - d[1]).abs() < 1e-3, "{m:?} vs {d:?}");
    }
}

/// Frames are refused without the camera in the loop and beyond the cap.
#[test]
fn frames_need_the_camera_in_the_loop() {
    let mut sim = Simulation::new(&parse(&builtin_text("ibvs-4-points"))).unwrap_or_else(|e| panic!("{e}"));
    let e = sim.run(RunOptions { record: false, analysis: false, frames_every: 10 }).unwrap_err();
    assert!(matches!(e, SimError::InvalidParameter { what: "frames", .. }), "{e}");
    let long = builtin_text("ibvs-4-points-images").replace("max_iterations = 1000", "max_iterations = 5000");
    let mut sim = Simulation::new(&parse(&long)).unwrap_or_else(|e| panic!("{e}"));
    let e = sim.run(RunOptions { record: false, analysis: false, frames_every: 4 }).unwrap_err();
    assert!(matches!(e, SimError::InvalidParameter { what: "frames", .. }), "{e}");
    let r = sim.run(RunOptions { record: false, analysis: false, frames_every: 5 }).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.frames.first().map(|f| f.iteration), Some(0));
}

/// What the image path cannot measure is refused by the scenario checks,
/// each at its key.
#[test]
fn checks_refuse_what_images_cannot_measure() {
    let base = builtin_text("ibvs-4-points");
    let with = |extra: &str| base.clone() + extra;
    let refused = |text: String, key: &str| {
        let e = Scenario::from_toml(&text, "t").expect_err("refused");
        assert_eq!(e.key.as_deref(), Some(key), "{e}");
        println!("{e}");
    };
    refused(with("\n[tracker]\nkind = \"dots\"\n"), "tracker");
    refused(with("\n[image]\nrender = true\n"), "image");
    refused(with("\n[image]\nrender = false\n[tracker]\nkind = \"dots\"\n"), "image.render");
    refused(with("\n[image]\nrender = true\nforeground = 220\n[tracker]\nkind = \"dots\"\n"), "image.foreground");
    refused(
        with("\n[image]\nrender = true\n[tracker]\nkind = \"dots\"\n[noise]\npixel_sigma = 0.5\n"),
        "noise.pixel_sigma",
    );
    refused(with("\n[image]\nrender = true\n[tracker]\nkind = \"moments\"\n"), "feature[0].kind");
    refused(
        with("\n[image]\nrender = true\n[tracker]\nkind = \"moments\"\nmax_area_ratio = 2.0\n"),
        "tracker.max_area_ratio",
    );
    let lines = builtin_text("lines") + "\n[image]\nrender = true\n[tracker]\nkind = \"dots\"\n";
    refused(lines, "feature[0].kind");
    let distorted = builtin_text("moments-images").replace("height = 480\n", "height = 480\nkud = 0.1\nkdu = -0.1\n");
    refused(distorted, "camera.kud");
}
