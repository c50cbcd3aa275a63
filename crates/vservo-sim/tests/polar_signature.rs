//! Issue 10, catalogue item 3: the polar signature of a planar contour in
//! scenario files (`kind = "polar-signature"`), the built-in
//! `polar-signature` closed loop, its noise, and its checks.

use vservo_sim::{
    runner::{Outcome, Recording, RunOptions, RunResult, Simulation},
    scenario::{Scenario, builtin},
};

fn text() -> &'static str {
    builtin::get("polar-signature").expect("built in").text
}

fn run(text: &str) -> (Scenario, RunResult, Recording) {
    let s = Scenario::from_toml(text, "polar-signature").unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(&s).unwrap_or_else(|e| panic!("{e}"));
    let mut r =
        sim.run(RunOptions { record: true, analysis: false, frames_every: 0 }).unwrap_or_else(|e| panic!("{e}"));
    let rec = r.recording.take().expect("recorded");
    (s, r, rec)
}

/// Translation (m) and rotation (rad) between the final and desired poses.
fn pose_error(s: &Scenario, r: &RunResult) -> (f64, f64) {
    let cd_m_c = s.desired_pose().expect("desired pose") * r.final_c_m_o.inverse();
    (cd_m_c.translation.norm(), cd_m_c.theta_u().angle())
}

#[test]
fn the_shape_and_its_centre_servo_the_camera_to_the_pose() {
    let (s, r, rec) = run(text());
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    let (dt, dr) = pose_error(&s, &r);
    println!("polar-signature: {} iterations, pose error {dt:.2e} m, {:.2e}°", r.iterations, dr.to_degrees());
    // Measured: 2.3e-5 m and 3.0e-5 rad when ‖e‖ < 1e-6 (the harmonics
    // are small numbers: the same ‖e‖ means a larger pose error than with
    // points).
    assert!(dt < 1e-4 && dr < 1e-4, "{dt:e} m, {dr:e} rad");
    // (xn, yn) then (a0, a1, b1, …, a4, b4): 11 rows, full rank all along.
    assert_eq!(rec.names, ["xn", "yn", "a0", "a1", "b1", "a2", "b2", "a3", "b3", "a4", "b4"]);
    assert!(rec.rows().iter().all(|row| row.rank == 6));
    // Measured: 568 iterations.
    assert_eq!(r.iterations, 568);
}

#[test]
fn the_signature_alone_does_not_see_where_the_region_is() {
    // ρ(θ) is measured about the centre of gravity: an image translation of
    // the region does not change it (at a fronto-parallel goal, vx and vy
    // are its exact null directions: core test
    // `a_fronto_parallel_contour_does_not_see_vx_vy`). Without (xn, yn) the
    // law moves the camera fast along the directions it barely sees, and
    // the region leaves the image within a few iterations.
    let alone = text().replacen("[[feature]]\nkind = \"moments\"\nselect = [\"xn\", \"yn\"]\n", "", 1);
    assert_ne!(alone, text());
    let (_, r, _) = run(&alone);
    println!("signature alone: {} after {} iterations: {}", r.outcome, r.iterations, r.message);
    // Measured: the region leaves the image at iteration 3.
    assert_eq!(r.outcome, Outcome::FeatureLeftImage, "{}", r.message);
    assert!(r.iterations <= 5, "{}", r.iterations);
}

#[test]
fn pixel_noise_and_a_coarse_calibration_reach_the_signature() {
    let exact = run(text()).1;
    let noisy = run(&format!("{}\n[noise]\nseed = 7\npixel_sigma = 0.5\n", text())).1;
    assert_ne!(noisy.final_error, exact.final_error);
    assert!(noisy.final_error > 10.0 * exact.final_error, "{} vs {}", noisy.final_error, exact.final_error);
    let coarse =
        run(&format!("{}\n[noise]\nestimated_camera = {{ px = 760.0, py = 840.0, u0 = 330.0, v0 = 235.0 }}\n", text()));
    // A coarse calibration changes the path, not the goal reached in the
    // image (the desired signature is measured through the same intrinsics).
    assert_eq!(coarse.1.outcome, Outcome::Converged, "{}", coarse.1.message);
    assert_ne!(coarse.1.iterations, exact.iterations);
}

#[test]
fn bad_settings_are_refused_at_their_key() {
    let refused = |from: &str, to: &str, key: &str| {
        let t = text().replacen(from, to, 1);
        assert_ne!(t, text(), "{from}");
        let e = Scenario::from_toml(&t, "t").expect_err("refused");
        assert_eq!(e.key.as_deref(), Some(key), "{e}");
        println!("{e}");
    };
    refused("harmonics = 4", "harmonics = 0", "feature[1].harmonics");
    refused("harmonics = 4", "harmonics = 9", "feature[1].harmonics");
    refused("samples = 64", "samples = 8", "feature[1].samples");
    refused("samples = 64", "samples = 5000", "feature[1].samples");
    refused(
        "select = [\"xn\", \"yn\"]",
        "select = [\"xn\", \"yn\"]\n\n[[feature]]\nkind = \"polar-signature\"\nselect = [\"a5\"]",
        "feature[1].select",
    );
    // On a points target: refused, naming the polygon.
    refused("kind = \"polygon\"", "kind = \"points\"", "feature[1].target");
    // A contour that is not star-shaped about its centre of gravity (a thin
    // "C": rays from the centre cross it several times) at the desired pose.
    let c_shape = "points = [[0.2, 0.15, 0.0], [-0.2, 0.15, 0.0], [-0.2, -0.15, 0.0], [0.2, -0.15, 0.0], [0.2, -0.12, 0.0], [-0.17, -0.12, 0.0], [-0.17, 0.12, 0.0], [0.2, 0.12, 0.0]]";
    let start = text().find("points = ").expect("points");
    let end = start + text()[start..].find('\n').expect("line");
    let t = format!("{}{c_shape}{}", &text()[..start], &text()[end..]);
    let e = Scenario::from_toml(&t, "t").expect_err("refused");
    assert_eq!(e.key.as_deref(), Some("feature[1].kind"), "{e}");
    assert!(e.message.contains("star-shaped"), "{e}");
}
