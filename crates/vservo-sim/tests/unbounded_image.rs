//! Issue 10, catalogue item 7: `width = "unbounded"` removes the image
//! border for studies that must see what a law does after the features
//! would have left a real sensor.

use vservo_sim::{
    runner::{Outcome, RunOptions, RunResult, Simulation},
    scenario::{Scenario, builtin},
};

fn text(name: &str) -> String {
    builtin::get(name).unwrap_or_else(|| panic!("{name} is built in")).text.to_string()
}

fn unbounded(base: &str) -> String {
    base.replace("width = 640\nheight = 480", "width = \"unbounded\"")
}

fn run(text: &str) -> RunResult {
    let s = Scenario::from_toml(text, "test").unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(&s).unwrap_or_else(|e| panic!("{e}"));
    sim.run(RunOptions { record: false, analysis: false, frames_every: 0 }).unwrap_or_else(|e| panic!("{e}"))
}

/// L = L* at 180°: on a 640x480 sensor the points leave the image at
/// Z < 0.35 m; without a border the camera keeps advancing until the
/// points pass behind it (Z → 0), which is the law's real behaviour.
#[test]
fn unbounded_image_lets_the_run_go_on_after_the_points_leave_the_sensor() {
    let base = text("rotation-180-desired");
    let bounded = run(&base);
    assert_eq!(bounded.outcome, Outcome::FeatureLeftImage);
    assert!(bounded.message.contains("left the image"), "{}", bounded.message);
    let free = run(&unbounded(&base));
    assert!(free.iterations > bounded.iterations, "{} vs {}", free.iterations, bounded.iterations);
    let (zb, zf) = (bounded.final_c_m_o.translation.z, free.final_c_m_o.translation.z);
    assert!(zf < 0.5 * zb, "the camera went further: {zf} vs {zb}");
    assert!(!free.message.contains("left the image"), "{}", free.message);
}

/// A run that converges on a bounded image converges identically on an
/// unbounded one (the border only stops runs, it never changes them).
#[test]
fn unbounded_image_does_not_change_a_run_that_stays_inside() {
    let base = text("ibvs-4-points");
    let (a, b) = (run(&base), run(&unbounded(&base)));
    assert_eq!(a.outcome, Outcome::Converged);
    assert_eq!((a.outcome, a.iterations), (b.outcome, b.iterations));
    assert_eq!(a.final_error.to_bits(), b.final_error.to_bits());
}

#[test]
fn unbounded_image_is_checked() {
    let base = text("ibvs-4-points");
    let refuse = |t: &str, key: &str| {
        let e = Scenario::from_toml(t, "test").expect_err("refused");
        assert!(e.to_string().contains(key), "{e}");
    };
    refuse(&base.replace("width = 640", "width = \"unbounded\""), "camera.height");
    refuse(&base.replace("height = 480", "height = \"unbounded\""), "camera.height");
    refuse(&base.replace("height = 480\n", ""), "camera.height");
    refuse(&base.replace("width = 640", "width = \"infinite\""), "unbounded");
    // A rendered frame needs a finite image.
    refuse(&unbounded(&text("ibvs-4-points-images")), "image");
    // Both spellings of an unbounded image are accepted and kept.
    let s =
        Scenario::from_toml(&unbounded(&base).replace("\"unbounded\"", "\"unbounded\"\nheight = \"unbounded\""), "t")
            .expect("valid");
    assert!(s.camera.image_size().is_none());
    assert!(s.to_toml().contains("width = \"unbounded\""));
}
