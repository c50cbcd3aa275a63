//! `[robot] zoom`: the checks refuse it, at the offending key and with the
//! reason, wherever the runner could not honour it; the runner's bound and
//! rate limit act.

use super::*;
use crate::runner::{Outcome, RunOptions, Simulation};

const ZOOM: &str = include_str!("../../scenarios/zoom-pixel-point.toml");

fn err(text: &str) -> ScenarioError {
    Scenario::from_toml(text, "bad.toml").expect_err("must be rejected")
}

fn key(e: &ScenarioError) -> &str {
    e.key.as_deref().unwrap_or("")
}

#[test]
fn zoom_with_a_point_feature_is_refused_at_the_feature_kind() {
    let e = err(&ZOOM.replace("kind = \"pixel-point\"", "kind = \"point\""));
    assert_eq!(key(&e), "feature[0].kind", "{e}");
    assert!(e.message.contains("`point`") && e.message.contains("pixel-point"), "{e}");
    // Without the zoom the same file is valid.
    let no_zoom = ZOOM.replace("zoom = { min = 0.5, max = 3.0, max_rate = 1.0 }", "");
    Scenario::from_toml(&no_zoom.replace("kind = \"pixel-point\"", "kind = \"point\""), "ok.toml").expect("valid");
}

#[test]
fn bad_zoom_ranges_are_refused() {
    for (bad, at) in [
        ("zoom = { min = 1.5, max = 3.0 }", "robot.zoom"),
        ("zoom = { min = 0.5, max = 0.9 }", "robot.zoom"),
        ("zoom = { min = 0.5, max = 3.0, initial = 3.0 }", "robot.zoom"),
        ("zoom = { min = 0.0, max = 3.0 }", "robot.zoom.min"),
        ("zoom = { min = 0.5, max = inf }", "robot.zoom.max"),
        ("zoom = { min = 0.5, max = nan }", "robot.zoom.max"),
        ("zoom = { min = 0.5, max = 3.0, max_rate = 0.0 }", "robot.zoom.max_rate"),
        ("zoom = { min = 0.5, max = 3.0, max_rate = -1.0 }", "robot.zoom.max_rate"),
    ] {
        let e = err(&ZOOM.replace("zoom = { min = 0.5, max = 3.0, max_rate = 1.0 }", bad));
        assert_eq!(key(&e), at, "{bad}: {e}");
    }
    let e = err(&ZOOM.replace("max_rate = 1.0 }", "max_rate = 1.0, speed = 2.0 }"));
    assert!(e.message.contains("speed"), "{e}");
}

#[test]
fn zoom_is_refused_where_the_runner_cannot_honour_it() {
    let e = err(&ZOOM.replace("interaction = \"current\"", "interaction = \"desired\""));
    assert_eq!(key(&e), "control.interaction", "{e}");
    let e = err(&ZOOM
        .replace("target = 0\n", "target = 0\nlevel = 1\n")
        .replace("[control]", "[[feature]]\nkind = \"pixel-point\"\ntarget = 0\n\n[control]"));
    assert_eq!(key(&e), "feature[0].level", "{e}");
    let e = err(&format!("{ZOOM}\n[image]\nrender = true\n"));
    assert_eq!(key(&e), "image", "{e}");
    let e = err(&format!("{ZOOM}\n[[secondary]]\nkind = \"optical-axis\"\nspeed = 0.1\n"));
    assert_eq!(key(&e), "secondary", "{e}");
    let e = err(&ZOOM.replace("model = \"pinhole\"", "model = \"unified\"\nxi = 0.5"));
    assert!(key(&e).starts_with("camera") || key(&e).starts_with("feature"), "{e}");
}

fn run(text: &str) -> crate::runner::RunResult {
    let s = Scenario::from_toml(text, "zoom.toml").expect("valid");
    let mut sim = Simulation::new(&s).expect("builds");
    sim.run(RunOptions { record: true, analysis: false, frames_every: 0 }).expect("runs")
}

/// A zoom bound below the ρ ≈ 1.27 the law asks for stops the run like a
/// joint limit; a tighter rate limit slows ρ̇ to that limit.
#[test]
fn zoom_bound_and_rate_limit_act() {
    let r = run(&ZOOM.replace("max = 3.0", "max = 1.1"));
    assert_eq!(r.outcome, Outcome::JointLimit, "{}", r.message);
    assert!(r.message.contains("zoom"), "{}", r.message);
    let rec = r.recording.expect("recorded");
    let last = rec.last().expect("rows");
    assert!((last.q[0] + last.q_dot[0] * 0.04 - 1.1).abs() < 1e-12);
    let r = run(&ZOOM.replace("max_rate = 1.0", "max_rate = 0.01"));
    let rec = r.recording.expect("recorded");
    let peak = rec.iter().map(|row| row.q_dot[0].abs()).fold(0.0, f64::max);
    assert!((peak - 0.01).abs() < 1e-12, "peak ρ̇ = {peak}");
}

/// `initial` sets the starting focal factor (recorded in `q` at row 0),
/// and desired pixel values given in the file replace the taught image.
#[test]
fn initial_focal_factor_and_desired_values() {
    let r = run(&ZOOM.replace("max_rate = 1.0 }", "max_rate = 1.0, initial = 1.5 }"));
    let rec = r.recording.expect("recorded");
    assert_eq!(rec.get(0).expect("row 0").q[0], 1.5);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    // The doubled square as pixel values: corners at ±0.2 (normalised) · 600 px.
    let values = "values = [200.0, 120.0, 440.0, 120.0, 440.0, 360.0, 200.0, 360.0]";
    let text = ZOOM.replace("t = [0.0, 0.0, 0.5]\ntu_deg = [0.0, 0.0, 0.0]", values);
    let r = run(&text);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    let rec = r.recording.expect("recorded");
    assert!(rec.last().expect("rows").q[0] > 1.1);
}

/// The stability analysis of a zoom run is that of its camera part
/// `L̂⁺ L` (`I₆` with the pseudo-inverse of the current `L`: margin 1 at
/// every iteration), not of `Ĵ⁺ J` with `J = [L | E]`, which is singular:
/// for the square parallel to the image the zoom column is `v_z`'s up to
/// a factor, so `J` has rank 6 of 7 columns.
#[test]
fn stability_margin_is_the_camera_parts() {
    let s = Scenario::from_toml(ZOOM, "zoom.toml").expect("valid");
    let mut sim = Simulation::new(&s).expect("builds");
    let r = sim.run(RunOptions { record: true, analysis: true, frames_every: 0 }).expect("runs");
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    let rec = r.recording.expect("recorded");
    for row in rec.rows() {
        let m = row.stability_margin.expect("computed");
        assert!((m - 1.0).abs() < 1e-9, "{m}");
        // Ĵ = [L | E] has rank 6: the law's pseudo-inverse drops one direction.
        assert_eq!(row.rank, 6);
    }
}
