//! Every built-in scenario runs through the library API and shows the
//! outcome `docs/scenarios.md` documents for it, asserted in numbers (seed
//! 000, pp. 59-94: the behaviours of the control laws).

use nalgebra::Vector3;
use vservo_core::Pose;
use vservo_sim::{
    runner::{Outcome, Recording, RunOptions, RunResult, Simulation},
    scenario::{InteractionChoice, Scenario, builtin},
};

/// The parsed built-in `name`.
fn scenario(name: &str) -> Scenario {
    let b = builtin::get(name).unwrap_or_else(|| panic!("{name} is built in"));
    Scenario::from_toml(b.text, b.name).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs a scenario with recording.
fn run_scenario(s: &Scenario) -> (RunResult, Recording) {
    let mut sim = Simulation::new(s).unwrap_or_else(|e| panic!("{}: {e}", s.name));
    let mut r = sim
        .run(RunOptions { record: true, analysis: false, frames_every: 0 })
        .unwrap_or_else(|e| panic!("{}: {e}", s.name));
    let rec = r.recording.take().expect("recorded");
    println!("{}: {} after {} iterations: {}", s.name, r.outcome, r.iterations, r.message);
    (r, rec)
}

fn run(name: &str) -> (RunResult, Recording) {
    run_scenario(&scenario(name))
}

/// `c_m_o` of target 0 recorded in row `i` (before that iteration's motion).
fn c_m_o(rec: &Recording, i: usize) -> Pose {
    rec.rows()[i].c_m_o
}

/// The commanded camera screw of row `i`.
fn velocity(rec: &Recording, i: usize) -> [f64; 6] {
    rec.rows()[i].commanded.into()
}

/// Translation (m) and rotation (rad) errors of the final pose against the
/// scenario's desired pose.
fn pose_error(s: &Scenario, r: &RunResult) -> (f64, f64) {
    let cd_m_c = s.desired_pose().expect("desired pose") * r.final_c_m_o.inverse();
    (cd_m_c.translation.norm(), cd_m_c.theta_u().angle())
}

/// Largest distance (same unit as the points) of a path from the segment
/// joining its ends, and the length of that segment.
fn deviation_from_segment(path: &[Vector3<f64>]) -> (f64, f64) {
    let (a, b) = (path[0], path[path.len() - 1]);
    let d = b - a;
    let len = d.norm();
    let worst = path
        .iter()
        .map(|p| {
            let t = ((p - a).dot(&d) / (len * len)).clamp(0.0, 1.0);
            (p - (a + d * t)).norm()
        })
        .fold(0.0, f64::max);
    (worst, len)
}

/// The camera centre in the desired camera frame at every row.
fn camera_path(s: &Scenario, rec: &Recording) -> Vec<Vector3<f64>> {
    let cd_m_o = s.desired_pose().expect("desired pose");
    (0..rec.len()).map(|i| (cd_m_o * c_m_o(rec, i).inverse()).translation).collect()
}

/// Pixel trajectory of tracked point `j`.
fn image_path(rec: &Recording, j: usize) -> Vec<Vector3<f64>> {
    rec.image_points.iter().filter(|p| p.point == j).map(|p| Vector3::new(p.u, p.v, 0.0)).collect()
}

fn assert_converged_to_desired(name: &str) -> (Scenario, RunResult, Recording) {
    let s = scenario(name);
    let (r, rec) = run_scenario(&s);
    assert_eq!(r.outcome, Outcome::Converged, "{name}: {}", r.message);
    assert!(r.final_error < s.stop_error);
    let (dt, dr) = pose_error(&s, &r);
    println!("{name}: final pose error {dt:.2e} m, {:.2e}°", dr.to_degrees());
    assert!(dt < 1e-5 && dr < 1e-5, "{name}: {dt:e} m, {dr:e} rad");
    (s, r, rec)
}

#[test]
fn every_builtin_is_listed_parses_round_trips_and_is_documented() {
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/scenarios.md"))
        .expect("docs/scenarios.md");
    assert_eq!(builtin::ALL[0].name, builtin::DEFAULT);
    assert!(builtin::ALL.len() >= 24);
    for b in builtin::ALL {
        assert!(
            b.name.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-'),
            "{} is not kebab-case",
            b.name
        );
        assert!(!b.summary.is_empty());
        let s = Scenario::from_toml(b.text, b.name).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.name, b.name, "the file's name key matches the built-in's name");
        // The README example is kept exactly as the issue gives it.
        assert!(b.name == builtin::DEFAULT || !s.description.is_empty(), "{} has a description", b.name);
        let back = Scenario::from_toml(&s.to_toml(), "round-trip").unwrap_or_else(|e| panic!("{}: {e}", b.name));
        assert_eq!(back, s, "{}", b.name);
        assert!(docs.contains(&format!("`{}`", b.name)), "docs/scenarios.md lists {}", b.name);
        Simulation::new(&s).unwrap_or_else(|e| panic!("{}: {e}", b.name));
    }
    assert_eq!(builtin::names().count(), builtin::ALL.len());
}

/// Seed 000, "In practice": the three choices of `L̂` all converge from the
/// README pose; the mean gives the straightest camera path, `L*` the most
/// curved one.
#[test]
fn four_points_with_current_desired_and_mean() {
    let mut deviation = Vec::new();
    for name in ["ibvs-4-points", "ibvs-4-points-desired", "ibvs-4-points-mean"] {
        let (s, _, rec) = assert_converged_to_desired(name);
        assert!(rec.rows().iter().map(|r| r.rank).all(|r| r == 6));
        let (dev, len) = deviation_from_segment(&camera_path(&s, &rec));
        println!("{name}: camera path deviates {dev:.4} m from the 3D segment of length {len:.3} m");
        deviation.push(dev);
    }
    // Measured: 0.037 (current), 0.084 (desired), 0.029 m (mean).
    assert!(deviation[2] < deviation[0] && deviation[0] < deviation[1], "{deviation:?}");
    assert!(deviation[2] < 0.035 && deviation[1] > 0.07, "{deviation:?}");
}

/// Seed 000, "Reaching a singularity of L_s": 180° about the optical axis,
/// `L = L_s` — the camera retreats straight along its optical axis, without
/// rotating.
#[test]
fn rotation_180_current_retreats() {
    let (r, rec) = run("rotation-180-current");
    assert_eq!(r.outcome, Outcome::IterationLimit);
    let z0 = c_m_o(&rec, 0).translation.z;
    let z1 = r.final_c_m_o.translation.z;
    println!("tz of c_m_o: {z0:.3} -> {z1:.3} m in {} iterations", r.iterations);
    assert!((z0 - 0.75).abs() < 1e-12);
    assert!(z1 > 2.5, "the camera retreated by 2 m (0.5 m/s speed limit, 4 s): {z1}");
    for i in 0..rec.len() {
        let v = velocity(&rec, i);
        let p = c_m_o(&rec, i);
        assert!(v[2] < 0.0, "always backwards");
        assert!(v[0].abs() + v[1].abs() < 1e-9 && v[3..].iter().all(|w| w.abs() < 1e-9), "a pure retreat: {v:?}");
        assert!(p.translation.x.abs() + p.translation.y.abs() < 1e-9);
        assert!((p.theta_u().angle() - std::f64::consts::PI).abs() < 1e-9, "the 180° rotation is never corrected");
    }
}

/// `L = L_s*` at 180°: the camera advances into the target until the points
/// leave the image.
#[test]
fn rotation_180_desired_advances_into_the_target() {
    let (r, rec) = run("rotation-180-desired");
    assert_eq!(r.outcome, Outcome::FeatureLeftImage);
    let z: Vec<f64> = (0..rec.len()).map(|i| c_m_o(&rec, i).translation.z).collect();
    println!(
        "tz of c_m_o: {:.3} -> {:.3} m, points left at iteration {}",
        z[0], r.final_c_m_o.translation.z, r.iterations
    );
    assert!(z.windows(2).all(|w| w[1] < w[0]), "monotonically closer");
    assert!((0..rec.len()).all(|i| velocity(&rec, i)[2] > 0.0), "always forwards");
    assert!(r.final_c_m_o.translation.z < 0.35 && r.iterations < 40, "{:?}", r.final_c_m_o.translation);
}

/// `½(L + L*)` at 180°: singular (rank 4), zero velocity, reported as a
/// local minimum at the first iteration.
#[test]
fn rotation_180_mean_is_singular() {
    let (r, rec) = run("rotation-180-mean");
    assert_eq!(r.outcome, Outcome::LocalMinimum);
    assert_eq!(r.iterations, 1);
    assert_eq!(rec.rows()[0].rank, 4);
    assert!(rec.rows()[0].condition > 1e12);
    let v = velocity(&rec, 0);
    assert!(v.iter().all(|x| x.abs() < 1e-12), "{v:?}");
    assert!((r.final_error - 0.754).abs() < 1e-3, "‖e‖ = {}", r.final_error);
    assert!(r.message.contains("rank 4"), "{}", r.message);
}

/// At 150° the mean converges by a near-pure rotation about the optical axis.
#[test]
fn rotation_150_mean_converges_by_rotation() {
    let (s, r, rec) = assert_converged_to_desired("rotation-150-mean");
    let path = camera_path(&s, &rec);
    let excursion = path.iter().map(|p| (p - path[0]).norm()).fold(0.0, f64::max);
    let max_v = (0..rec.len()).map(|i| Vector3::from_row_slice(&velocity(&rec, i)[..3]).norm()).fold(0.0, f64::max);
    println!("largest camera displacement {excursion:.2e} m, largest |v| {max_v:.2e} m/s, {} iterations", r.iterations);
    assert!(excursion < 1e-3, "near-pure rotation: {excursion}");
}

/// Seed 000, "Reaching a local minimum using L_s": `L = L_s` stops with
/// `e ≠ 0` and `L⁺e = 0`; from the same start `L*` and the mean reach the
/// global minimum ("Reaching the global minimum using L_s*").
#[test]
fn local_minimum_with_current_global_with_desired() {
    let mut s = scenario("ibvs-local-minimum");
    let (r, rec) = run_scenario(&s);
    assert_eq!(r.outcome, Outcome::LocalMinimum, "{}", r.message);
    let n = rec.len();
    let v = velocity(&rec, n - 1);
    let v_norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let e_before = rec.rows()[n - 200].e_norm;
    println!(
        "local minimum: ‖e‖ = {:.4e} (≈ {:.0} px), ‖v‖ = {v_norm:.1e}, ‖e‖ 200 iterations before {e_before:.6e}",
        r.final_error,
        r.final_error * 800.0
    );
    // Measured: ‖e‖ = 2.866e-2 (normalised), ‖v‖ ≈ 2.6e-5.
    assert!((0.025..0.032).contains(&r.final_error), "{}", r.final_error);
    assert!(v_norm < 1e-4);
    assert!((e_before - r.final_error).abs() < 1e-5 * r.final_error, "‖e‖ is stuck");
    assert!(rec.rows().iter().map(|r| r.rank).all(|k| k == 6), "not a singularity: L has full rank");
    let (dt, _) = pose_error(&s, &r);
    assert!(dt > 0.01, "the camera is away from the goal: {dt} m");
    for l in [InteractionChoice::Desired, InteractionChoice::Mean] {
        s.control.interaction = l.into();
        let (r, _) = run_scenario(&s);
        assert_eq!(r.outcome, Outcome::Converged, "{l:?}: {}", r.message);
        let (dt, dr) = pose_error(&s, &r);
        assert!(dt < 1e-5 && dr < 1e-5, "{l:?}");
    }
}

/// PBVS with `(cd_t_c, θu)`: the camera centre moves on a straight line.
#[test]
fn pbvs_cdtc_straight_camera_path() {
    let (s, _, rec) = assert_converged_to_desired("pbvs-cdtc-tu");
    let (dev, len) = deviation_from_segment(&camera_path(&s, &rec));
    let (ibvs, _) = {
        let s = scenario("ibvs-4-points");
        let (_, rec) = run_scenario(&s);
        deviation_from_segment(&camera_path(&s, &rec))
    };
    println!("PBVS cd_t_c: camera path deviates {dev:.2e} m over {len:.3} m (IBVS: {ibvs:.3} m)");
    // Measured 4.6e-4 m over 0.350 m: the discretisation (a constant screw
    // over each period is a helix step); the continuous law is exactly straight.
    assert!(dev < 1e-3 && dev < ibvs / 50.0, "{dev}");
}

/// PBVS with `(c_t_o, θu)`: the target origin moves on a straight line in
/// the camera frame.
#[test]
fn pbvs_cto_straight_target_path() {
    let (_, _, rec) = assert_converged_to_desired("pbvs-cto-tu");
    let path: Vec<Vector3<f64>> = (0..rec.len()).map(|i| c_m_o(&rec, i).translation).collect();
    let (dev, len) = deviation_from_segment(&path);
    println!("PBVS c_t_o: c_t_o deviates {dev:.2e} m over {len:.3} m");
    assert!(dev < 1e-3 * len, "{dev}");
}

/// 2½D: `(x, y, log Z/Z*, θu)` of point 0 — its image trajectory is a
/// straight line.
#[test]
fn two_half_d_straight_image_trajectory() {
    let (_, _, rec) = assert_converged_to_desired("ibvs-2half-d");
    let (dev, len) = deviation_from_segment(&image_path(&rec, 0));
    let (other, _) = deviation_from_segment(&image_path(&rec, 2));
    println!("2½D: point 0 deviates {dev:.2} px over {len:.0} px (point 2: {other:.1} px)");
    // Measured 0.54 px over 258 px.
    assert!(dev < 1.0 && dev < 0.005 * len, "{dev}");
    assert!(other > 10.0 * dev, "only the controlled point moves straight: {other}");
}

#[test]
fn lines_and_segments_converge_to_the_pose() {
    for name in ["lines", "segments"] {
        let (_, _, rec) = assert_converged_to_desired(name);
        assert!(rec.rows().iter().map(|r| r.rank).all(|r| r == 6));
    }
}

/// A circle's ellipse controls 5 dof: the rotation about the circle's normal
/// is free, the rest of the pose is reached.
#[test]
fn ellipse_of_a_circle_controls_five_dof() {
    let s = scenario("ellipse-circle");
    let (r, rec) = run_scenario(&s);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    assert!(rec.rows().iter().map(|r| r.rank).all(|k| k == 5), "rank 5 all along");
    let t = r.final_c_m_o.translation;
    let normal = r.final_c_m_o.rotation * Vector3::z();
    println!("final c_t_o {t:?}, normal in the camera frame {normal:?}");
    // Measured: 1.1e-5 m and 6.4e-4 rad when ‖e‖ < 1e-6: near the
    // fronto-parallel view a tilt changes the ellipse only to second order
    // (weakly observable), so the pose is reached less tightly than e.
    assert!((t - Vector3::new(0.0, 0.0, 0.6)).norm() < 5e-5, "{t:?}");
    assert!((normal - Vector3::z()).norm() < 2e-3, "facing the circle: {normal:?}");
}

/// The sphere feature controls 3 dof: distance and direction of the centre.
#[test]
fn sphere_controls_three_dof() {
    let s = scenario("sphere");
    let (r, rec) = run_scenario(&s);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    assert!(rec.rows().iter().map(|r| r.rank).all(|k| k == 3));
    let t = r.final_c_m_o.translation;
    println!("final c_t_o {t:?}");
    assert!((t - Vector3::new(0.0, 0.0, 0.6)).norm() < 1e-5, "{t:?}");
}

/// Seed 000 p. 45, "Interest of cooking visual features": on the same
/// planar rectangle, the six moment features give an interaction matrix far
/// better conditioned than the 4 image points.
#[test]
fn moments_condition_far_lower_than_points() {
    let (_, _, moments) = assert_converged_to_desired("moments");
    let (_, _, points) = assert_converged_to_desired("moments-vs-points");
    let max = |c: &[f64]| c.iter().copied().fold(0.0, f64::max);
    let min = |c: &[f64]| c.iter().copied().fold(f64::INFINITY, f64::min);
    let condition = |rec: &Recording| rec.rows().iter().map(|r| r.condition).collect::<Vec<f64>>();
    let (moments, points) = (condition(&moments), condition(&points));
    let (m_end, p_end) = (moments[moments.len() - 1], points[points.len() - 1]);
    println!(
        "cond(L): moments {:.1} -> {m_end:.2} (max {:.1}), points {:.1} -> {p_end:.2} (min {:.1}); ratio at the goal {:.1}",
        moments[0],
        max(&moments),
        points[0],
        min(&points),
        p_end / m_end
    );
    // Measured: moments 23.4 -> 8.42, points 83.3 -> 80.4 (ratio 9.55).
    assert!(p_end / m_end > 9.0);
    assert!(max(&moments) < 25.0 && min(&points) > 75.0);
    assert!(max(&moments) < min(&points) / 3.0);
}

/// `invariants = ["c6", "c9"]`: two of the ten invariants of Tahri &
/// Chaumette 2005 in place of `(sx, sy)`, on a non-symmetric pentagon:
/// the six moment features converge to the pose. Not every pair does:
/// with `(c4, c6)` the image error also vanishes, but at a pose 0.2 m and
/// 16° from the desired one (measured 2.03e-1 m, 0.274 rad), where the
/// six features take their desired values again; they do not determine
/// the pose of this shape.
#[test]
fn moments_with_c6_c9_converge_to_the_pose_c4_c6_to_another_pose() {
    let (s, r, _) = assert_converged_to_desired("moments-c-invariants");
    println!("moments-c-invariants: {} iterations", r.iterations);
    assert!(s.to_toml().contains("invariants = [\"c6\", \"c9\"]"), "{}", s.to_toml());
    let text = builtin::ALL.iter().find(|b| b.name == "moments-c-invariants").expect("listed").text;
    let other = Scenario::from_toml(&text.replace("[\"c6\", \"c9\"]", "[\"c4\", \"c6\"]"), "c4-c6").expect("valid");
    let (r, _) = run_scenario(&other);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    let (dt, dr) = pose_error(&other, &r);
    println!("(c4, c6): image error {:.2e}, pose error {dt:.3} m, {:.1}°", r.final_error, dr.to_degrees());
    assert!(r.final_error < other.stop_error && dt > 0.1 && dr > 0.2, "{dt} m, {dr} rad");
}

/// `[control] saturation = "scale-components"` with limits 0.05 m/s and
/// 10°/s: every applied component stays within its bound, the bound is
/// met while saturated, the direction of the command is kept, and the run
/// converges; with the default `scale-norms` the norms are bounded instead
/// (a smaller factor, `‖v‖ ≥ max |v_i|`).
#[test]
fn saturation_per_component_bounds_every_component() {
    let (s, _, rec) = assert_converged_to_desired("ibvs-4-points-saturated");
    let (vmax, wmax) = (0.05, 10f64.to_radians());
    let mut met = 0;
    for row in rec.rows() {
        let (v, w) = (row.applied.fixed_rows::<3>(0).amax(), row.applied.fixed_rows::<3>(3).amax());
        assert!(v <= vmax * (1.0 + 1e-12) && w <= wmax * (1.0 + 1e-12), "{v} {w}");
        if (v - vmax).abs() < 1e-12 || (w - wmax).abs() < 1e-12 {
            met += 1;
        }
        let (c, a) = (row.commanded / row.commanded.amax(), row.applied / row.applied.amax());
        assert!((c - a).norm() < 1e-9 || row.applied.amax() == 0.0);
    }
    assert!(met > 10, "the bound was met at {met} iterations only");
    let mut norms = s.clone();
    norms.control.saturation = vservo_sim::scenario::SaturationSpec::ScaleNorms;
    let (_, rec_n) = run_scenario(&norms);
    let (first_c, first_n) = (rec.rows()[0], rec_n.rows()[0]);
    assert!(first_n.applied.fixed_rows::<3>(0).norm() <= vmax * (1.0 + 1e-12));
    assert!(first_n.applied.norm() < first_c.applied.norm(), "{} vs {}", first_n.applied, first_c.applied);
}

/// Mean `‖e‖` over the last `seconds` of a recording.
fn tail_error(rec: &Recording, dt: f64, seconds: f64) -> f64 {
    let n = (seconds / dt) as usize;
    (rec.len() - n..rec.len()).map(|i| rec.rows()[i].e_norm).sum::<f64>() / n as f64
}

/// Seed 000, pp. 76-78, "Target tracking", "PI controller", "Target
/// tracking by estimating the target velocity": a pan-tilt head tracks a
/// target orbiting it at 3°/s. P leaves a constant error ≈ ‖∂e/∂t‖/λ; the
/// integral term, the known motion and the Kalman estimate remove it.
#[test]
fn pan_tilt_tracking_p_pi_known_kalman() {
    let mut tails = Vec::new();
    for v in ["p", "pi", "known", "kalman"] {
        let name = format!("pan-tilt-tracking-{v}");
        let s = scenario(&name);
        let (r, rec) = run_scenario(&s);
        assert_eq!(r.outcome, Outcome::IterationLimit, "{}", r.message);
        assert!(rec.rows().iter().map(|r| r.rank).all(|k| k == 2));
        let tail = tail_error(&rec, s.dt, 5.0);
        println!("{name}: mean ‖e‖ over the last 5 s {tail:.3e}");
        tails.push(tail);
    }
    let p = tails[0];
    // ∂x/∂t = (1 + x²) ω with ω = 3°/s at x = 0, λ = 1: e ≈ 0.0524.
    let expected = 3.0f64.to_radians();
    assert!((p - expected).abs() < 0.05 * expected, "P: {p}");
    assert!(tails[1] < 1e-3 * p, "PI: {}", tails[1]);
    assert!(tails[2] < 1e-6 * p, "known: {}", tails[2]);
    assert!(tails[3] < 1e-3 * p, "Kalman: {}", tails[3]);
}

/// Integrator windup (Åström & Hägglund 1995) on a robot's own speed
/// limits: the pan-tilt head starts 14° from a target orbiting at 3°/s
/// with 5°/s joint limits. Without anti-windup the PI integral charges
/// while the head is saturated and the error swings back to most of its
/// start once caught up; `anti_windup = true` holds it while the robot
/// scales the command, the swing stays small and the error settles sooner.
/// Both end with the tracking error removed (the held one the closer).
#[test]
fn pan_tilt_pi_anti_windup_on_the_joint_speed_limits() {
    let held = scenario("pan-tilt-tracking-pi-saturated");
    assert!(held.control.anti_windup);
    let mut wound = held.clone();
    wound.control.anti_windup = false;
    let summary = |s: &Scenario| {
        let (r, rec) = run_scenario(s);
        assert_eq!(r.outcome, Outcome::IterationLimit, "{}", r.message);
        let e: Vec<f64> = rec.rows().iter().map(|r| r.e_norm).collect();
        let first_min = (1..e.len()).find(|&i| e[i] > e[i - 1]).expect("a minimum");
        let swing = e[first_min..].iter().fold(0.0f64, |m, x| m.max(*x));
        let settled = e.iter().rposition(|x| *x >= 1e-3).expect("above 1e-3 at the start") + 1;
        (e[0], swing, settled, tail_error(&rec, s.dt, 5.0))
    };
    let (e0, swing_wound, settled_wound, tail_wound) = summary(&wound);
    let (_, swing_held, settled_held, tail_held) = summary(&held);
    println!(
        "‖e₀‖ {e0:.3e}; PI: swing back to {swing_wound:.3e}, below 1e-3 from iteration {settled_wound}, tail {tail_wound:.1e}; \
         anti-windup: {swing_held:.3e}, {settled_held}, {tail_held:.1e}"
    );
    assert!(swing_wound > 0.5 * e0, "the wound-up integral swings back: {swing_wound} of {e0}");
    assert!(swing_held < 0.1 * swing_wound, "held, far less: {swing_held}");
    assert!(settled_held < settled_wound, "{settled_held} against {settled_wound}");
    // P leaves 5.2e-2 (`pan_tilt_tracking_p_pi_known_kalman`).
    assert!(tail_held < 1e-4 && tail_wound < 1e-4, "both track: {tail_held} {tail_wound}");
    assert!(tail_held < tail_wound);
}

/// Seed 000 p. 70, "Coarse calibration": intrinsics 15% and 30 px wrong,
/// IBVS still converges in the image — and, since the desired image was
/// taken with the same camera, to the desired pose.
#[test]
fn coarse_calibration_still_converges() {
    let (_, r, rec) = assert_converged_to_desired("coarse-calibration");
    let (exact, _) = run("ibvs-4-points");
    println!("coarse calibration: {} iterations (calibrated: {})", r.iterations, exact.iterations);
    assert!(r.iterations != exact.iterations, "a different path");
    // The ideal exponential decrease no longer holds exactly.
    let e0 = rec.rows()[0].e_norm;
    let worst = (0..rec.len())
        .map(|i| (rec.rows()[i].e_norm - e0 * 0.98f64.powi(i as i32)).abs() / (e0 * 0.98f64.powi(i as i32)))
        .fold(0.0, f64::max);
    println!("worst relative deviation from e0 (1 − λ dt)^k: {worst:.3}");
    assert!(worst > 0.05);
}

#[test]
fn arms_eye_in_hand_and_eye_to_hand_converge() {
    for name in ["arm-eye-in-hand", "arm-eye-to-hand"] {
        let (_, _, rec) = assert_converged_to_desired(name);
        assert!(rec.rows().iter().map(|r| r.rank).all(|k| k == 6), "{name}");
    }
}

/// The UR5e read from its URDF (`builtin:ur5e`, base_link → tool0) runs
/// the arm-eye-in-hand servo: it converges, and its trajectory is that of
/// the DH model to round-off.
#[test]
fn arm_from_urdf_converges_like_the_dh_arm() {
    let (_, urdf, rec) = assert_converged_to_desired("arm-urdf");
    let (dh, dh_rec) = run_scenario(&scenario("arm-eye-in-hand"));
    assert_eq!(urdf.iterations, dh.iterations);
    let worst = rec
        .rows()
        .iter()
        .zip(dh_rec.rows())
        .map(|(a, b)| (a.e_norm - b.e_norm).abs().max((a.c_m_o.translation - b.c_m_o.translation).amax()))
        .fold(0.0, f64::max);
    println!("arm-urdf vs arm-eye-in-hand: {} iterations, largest difference {worst:.1e}", urdf.iterations);
    assert!(worst < 1e-9, "{worst:e}");
}

/// The unicycle with a pan camera: 3 inputs, the 3 planar dof of the camera
/// (x, z, yaw) are reached.
#[test]
fn mobile_robot_converges() {
    let (_, _, rec) = assert_converged_to_desired("mobile-robot");
    assert!(rec.rows().iter().map(|r| r.rank).all(|k| k == 3));
    // The camera stays horizontal and at its height: no motion along y,
    // no rotation about x or z.
    for i in 0..rec.len() {
        let a = rec.rows()[i].applied;
        assert!(a[1].abs() < 1e-12 && a[3].abs() < 1e-12 && a[5].abs() < 1e-12, "{a:?}");
    }
}

/// PBVS with `c_m_o` estimated by VVS from the 4 noisy image points
/// (0.5 px): converges to the goal, within 5 mm and 0.5°.
#[test]
fn pbvs_estimated_converges() {
    let s = scenario("pbvs-estimated");
    let (r, _) = run_scenario(&s);
    let (dt, dr) = pose_error(&s, &r);
    println!("pbvs-estimated: final error {dt:.3e} m, {:.3e} deg", dr.to_degrees());
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    assert!(dt < 5e-3 && dr.to_degrees() < 0.5, "{dt} m, {dr} rad");
}

/// The seeds' point that 3D VS is sensitive to calibration errors: with the
/// same 0.5 px noise and the same coarse intrinsics (focal 10 % and principal point 20/15 px wrong),
/// IBVS ends at the true goal (the image is the reference) while PBVS with
/// the estimated pose ends where the wrong intrinsics put the goal.
#[test]
fn pbvs_estimated_coarse_ends_farther_than_ibvs() {
    let s = scenario("pbvs-estimated-coarse");
    let (r, _) = run_scenario(&s);
    let (pbvs_t, pbvs_r) = pose_error(&s, &r);
    let mut ibvs = scenario("coarse-calibration");
    ibvs.noise.pixel_sigma = s.noise.pixel_sigma;
    ibvs.noise.seed = s.noise.seed;
    ibvs.noise.estimated_camera = s.noise.estimated_camera;
    ibvs.stop_error = s.stop_error;
    ibvs.max_iterations = s.max_iterations;
    ibvs.initial = s.initial;
    let (ri, _) = run_scenario(&ibvs);
    let (ibvs_t, ibvs_r) = pose_error(&ibvs, &ri);
    println!(
        "coarse: PBVS-estimated {pbvs_t:.4} m {:.3} deg, IBVS {ibvs_t:.4} m {:.3} deg",
        pbvs_r.to_degrees(),
        ibvs_r.to_degrees()
    );
    // Both run every iteration (stop_error = 0): the end pose is the steady state.
    assert_eq!(r.outcome, Outcome::IterationLimit, "{}", r.message);
    assert_eq!(ri.outcome, Outcome::IterationLimit, "{}", ri.message);
    // Measured: PBVS-estimated 0.0713 m from the goal, IBVS 0.0003 m
    // (rotation errors 0.035° and 0.028°).
    assert!(pbvs_t > 0.05, "{pbvs_t}");
    assert!(ibvs_t < 1e-3, "{ibvs_t}");
    assert!(pbvs_t > 50.0 * ibvs_t, "{pbvs_t} vs {ibvs_t}");
}

/// 2½D VS with θu and Z/Z* from the homography: converges to the goal.
#[test]
fn homography_2half_d_converges() {
    let s = scenario("ibvs-2half-d-homography");
    let (r, _) = run_scenario(&s);
    let (dt, dr) = pose_error(&s, &r);
    println!("ibvs-2half-d-homography: {} iterations, final error {dt:.3e} m, {dr:.3e} rad", r.iterations);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    assert!(dt < 1e-5 && dr < 1e-5, "{dt} m, {dr} rad");
}

/// Mean `‖e[rows]‖` over the last `seconds` of a recording.
fn tail_rows_error(rec: &Recording, rows: std::ops::Range<usize>, dt: f64, seconds: f64) -> f64 {
    let n = (seconds / dt) as usize;
    let norm = |i: usize| rec.get(i).map_or(f64::NAN, |r| r.e[rows.clone()].iter().map(|x| x * x).sum::<f64>().sqrt());
    (rec.len() - n..rec.len()).map(norm).sum::<f64>() / n as f64
}

/// Seed 000, "Task sequencing" with "Target tracking" (Mansard & Chaumette
/// 2007): a priority stack on a target moving at constant velocity. Level
/// 0 (rows 0-1) centres the centre point, level 1 (rows 2-9) the corners
/// in the 4 dof left. Plain P leaves a level-0 error ≈ ‖∂e_0/∂t‖/λ_0; the
/// per-level Kalman estimate (the built-in), the level-0 integral term and
/// the known motion remove it (more than 10x smaller, asserted 1000x).
#[test]
fn stack_tracking_kalman_pi_known_against_p() {
    use vservo_sim::scenario::FeedForwardSpec;
    let kalman = scenario("stack-tracking-kalman");
    let mut p = kalman.clone();
    p.control.feed_forward = FeedForwardSpec::None;
    p.control.kalman = None;
    let mut pi = p.clone();
    pi.control.levels[0].integral = Some(0.05);
    let mut known = p.clone();
    known.control.feed_forward = FeedForwardSpec::Known;
    let mut tails = Vec::new();
    for (name, s) in [("P", &p), ("PI (level 0)", &pi), ("known", &known), ("Kalman", &kalman)] {
        let (r, rec) = run_scenario(s);
        assert_eq!(r.outcome, Outcome::IterationLimit, "{name}: {}", r.message);
        assert!(rec.rows().iter().all(|r| r.rank == 6), "{name}: levels get 2 + 4 dof");
        let (t0, t1) = (tail_rows_error(&rec, 0..2, s.dt, 5.0), tail_rows_error(&rec, 2..10, s.dt, 5.0));
        println!("stack {name}: mean ‖e_0‖ over the last 5 s {t0:.3e}, ‖e_1‖ {t1:.3e}");
        tails.push((t0, t1));
    }
    let p0 = tails[0].0;
    // ∂x/∂t ≈ v/Z = 0.054 /s for the centre at 0.75 m, λ_0 = 1.
    assert!(p0 > 0.03, "P: {p0}");
    for (name, (t0, _)) in ["PI", "known", "Kalman"].iter().zip(&tails[1..]) {
        println!("stack {name}: level-0 error {:.2e} times smaller than with P", p0 / t0);
        assert!(*t0 < 1e-3 * p0, "{name}: {t0}");
    }
    // With the known or estimated motion level 1 is tracked too; with the
    // integral on level 0 only, level 1 keeps a P-like error.
    assert!(tails[2].1 < 1e-6 * tails[0].1 && tails[3].1 < 1e-3 * tails[0].1);
    assert!(tails[1].1 > 0.1 * tails[0].1);
}

/// A static target, level 0 = the centre point at the image centre, level
/// 1 = the corners where a camera 5 cm to the side sees them: the two
/// cannot both hold. Level 0's error decreases exponentially at its own
/// rate (`‖e_0‖_{k+1}/‖e_0‖_k = 1 − λ_0 Δt`) and vanishes; level 1 keeps
/// what the null space of level 0 cannot remove.
#[test]
fn stack_level_0_decreases_exponentially_level_1_is_partly_met() {
    use vservo_sim::scenario::{DesiredSpec, FeedForwardSpec, PoseSpec};
    let mut s = scenario("stack-tracking-kalman");
    s.targets[0].motion = None;
    s.control.feed_forward = FeedForwardSpec::None;
    s.control.kalman = None;
    s.max_iterations = 400;
    s.initial = PoseSpec { t: Some([0.15, -0.1, 1.0]), tu_deg: Some([10.0, -10.0, 30.0]), ..PoseSpec::default() };
    // The corners seen from c_m_o = (0.05, 0, 0.75): their centre is at
    // x = 0.0667, not at the image centre level 0 wants.
    let corners = [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]];
    let mut values = vec![0.0, 0.0];
    for [x, y] in corners {
        values.extend([(x + 0.05) / 0.75, y / 0.75]);
    }
    s.desired = DesiredSpec { values: Some(values), ..DesiredSpec::default() };
    let (r, rec) = run_scenario(&s);
    assert_eq!(r.outcome, Outcome::IterationLimit, "{}", r.message);
    let norm = |i: usize, rows: std::ops::Range<usize>| {
        rec.get(i).map_or(f64::NAN, |r| r.e[rows].iter().map(|x| x * x).sum::<f64>().sqrt())
    };
    let lambda0 = 1.0;
    let expected = 1.0 - lambda0 * s.dt;
    let worst = (0..150).map(|i| (norm(i + 1, 0..2) / norm(i, 0..2) - expected).abs()).fold(0.0, f64::max);
    let (e0, e1) = (norm(rec.len() - 1, 0..2), norm(rec.len() - 1, 2..10));
    let e1_before = norm(rec.len() - 51, 2..10);
    println!(
        "stack, incompatible levels: ‖e_0‖ ratio within {worst:.1e} of {expected} over 150 iterations; final ‖e_0‖ {e0:.2e}, ‖e_1‖ {e1:.3e} (2 s before {e1_before:.3e})"
    );
    assert!(worst < 5e-3, "{worst}");
    assert!(e0 < 1e-6, "{e0}");
    assert!(e1 > 0.05, "level 1 cannot be met: {e1}");
    assert!((e1 - e1_before).abs() < 1e-3 * e1, "level 1 has settled: {e1_before} -> {e1}");
}

/// The relation features and the stereo pair (issue 10): the point ends on
/// the line, the image angle at its desired value, the rig at the pose
/// (the noise, calibration and key checks: `tests/relation_features.rs`).
#[test]
fn point_line_distance_line_angle_and_stereo_points() {
    for name in ["point-line-distance", "line-angle", "stereo-points"] {
        let s = scenario(name);
        let (r, rec) = run_scenario(&s);
        assert_eq!(r.outcome, Outcome::Converged, "{name}: {}", r.message);
        let (ranks, n) = (rec.rows().iter().map(|r| r.rank), if name == "stereo-points" { 6 } else { 1 });
        assert!(ranks.clone().all(|k| k == n), "{name}: rank {n} all along");
        match name {
            // Measured 619, 561 and 634 iterations.
            "point-line-distance" => assert!((600..640).contains(&r.iterations), "{}", r.iterations),
            "line-angle" => assert!((540..580).contains(&r.iterations), "{}", r.iterations),
            _ => {
                assert!((615..655).contains(&r.iterations), "{}", r.iterations);
                let (dt, dr) = pose_error(&s, &r);
                assert!(dt < 1e-5 && dr < 1e-5, "{dt} {dr}");
            }
        }
    }
}

/// The stacked `L` of the four points of the README target seen from
/// `c_m_o` (the oracle of the estimated `L̂`).
fn four_points_interaction(c_m_o: &Pose) -> nalgebra::DMatrix<f64> {
    use vservo_core::feature::{PointFeature, VisualFeature, rows_mut};
    let pts = [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]].map(|[x, y]| nalgebra::Point3::new(x, y, 0.0));
    let mut l = nalgebra::DMatrix::zeros(8, 6);
    for (i, p) in pts.iter().enumerate() {
        PointFeature::from_object_point(c_m_o, p).expect("in front").interaction(rows_mut(&mut l, 2 * i, 2));
    }
    l
}

/// `ibvs-broyden`: started from `L̂₀ = L(start)`, 25% (relative Frobenius)
/// away from `L*`, the Broyden estimate converges to the goal (measured:
/// 645 iterations), where the same `L̂₀` kept constant (`learned` at the
/// start pose, within 1e-3 of `L(start)`) has not converged after 1000
/// iterations (measured ‖e‖ = 7.8e-3).
#[test]
fn broyden_converges_where_its_frozen_start_does_not() {
    let s = scenario("ibvs-broyden");
    let mut sim = Simulation::new(&s).expect("valid");
    let r = sim.run(RunOptions::default()).expect("runs");
    println!("ibvs-broyden: {} after {} iterations", r.outcome, r.iterations);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    assert!((600..700).contains(&r.iterations), "{}", r.iterations);
    let (dt, dr) = pose_error(&s, &r);
    assert!(dt < 1e-5 && dr < 1e-5, "{dt:e} m, {dr:e} rad");
    let l_star = four_points_interaction(&s.desired_pose().expect("pose"));
    let l0 = four_points_interaction(&s.initial_pose());
    let rel0 = (&l0 - &l_star).norm() / l_star.norm();
    assert!((0.2..0.3).contains(&rel0), "{rel0}");
    let estimate = sim.estimated_interaction().expect("Broyden estimate");
    assert!((estimate - &l0).norm() > 1e-3 * l0.norm(), "the estimate moved away from L̂₀");
    // The same L̂₀, constant.
    let mut frozen = scenario("ibvs-learned");
    frozen.control.learning.as_mut().expect("learning").at = vservo_sim::scenario::LearningPose::Start;
    let mut sim = Simulation::new(&frozen).expect("valid");
    let learned = sim.estimated_interaction().expect("learned").clone();
    assert!((&learned - &l0).norm() < 1e-3 * l0.norm());
    let rf = sim.run(RunOptions::default()).expect("runs");
    println!("constant L(start): {} after {} iterations, ‖e‖ = {:.2e}", rf.outcome, rf.iterations, rf.final_error);
    assert_eq!(rf.outcome, Outcome::IterationLimit, "{}", rf.message);
    assert!(rf.final_error > 1e-3, "{}", rf.final_error);
}

/// `ibvs-learned`: 12 exploratory motions (±5 mm, ±0.5°) at the goal
/// learn `L*` to a relative Frobenius error below 1e-3 (measured 1.5e-4,
/// the finite-difference error), and the servo converges (668
/// iterations). With the scenario's noise model the same learning gives
/// 8.0e-3 at 0.1 px and 4.0e-2 at 0.5 px (bounds 2e-2 and 8e-2).
#[test]
fn learned_interaction_matches_l_star_and_converges() {
    let s = scenario("ibvs-learned");
    let l_star = four_points_interaction(&s.desired_pose().expect("pose"));
    let mut sim = Simulation::new(&s).expect("valid");
    let rel = |l: &nalgebra::DMatrix<f64>| (l - &l_star).norm() / l_star.norm();
    let e = rel(sim.estimated_interaction().expect("learned"));
    println!("learned L̂: relative error {e:.2e}");
    assert!(e < 1e-3, "{e}");
    let r = sim.run(RunOptions::default()).expect("runs");
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    let (dt, dr) = pose_error(&s, &r);
    assert!(dt < 1e-5 && dr < 1e-5, "{dt:e} m, {dr:e} rad");
    for (sigma, bound) in [(0.1, 2e-2), (0.5, 8e-2)] {
        let mut noisy = s.clone();
        noisy.noise.pixel_sigma = sigma;
        let e = rel(Simulation::new(&noisy).expect("valid").estimated_interaction().expect("learned"));
        println!("learned L̂ at {sigma} px: relative error {e:.2e}");
        assert!(e < bound && e > 1e-3, "{sigma} px: {e}");
    }
    // Too few motions, or too small ones, are refused.
    let mut few = s.clone();
    few.control.learning.as_mut().expect("learning").samples = 5;
    let err = Simulation::new(&few).err().expect("refused").to_string();
    assert!(err.contains("control.learning.samples"), "{err}");
}

/// `secondary-large-projector`: the 4-point task has rank 6, so the
/// classical projector lets none of the secondary motion through (the
/// first command with and without it differ by < 1e-12; measured 3e-17),
/// while the large projector (σ = 1 at ‖e‖ = 0.47 ≥ e1) lets 82% of it
/// act (bound > 0.5; measured 0.823) and still decreases the norm as
/// `d‖e‖/dt = −λ‖e‖` (first-step ratio 0.980 = 1 − λ dt, to 1e-3). Both
/// converge to the goal.
#[test]
fn large_projector_lets_the_secondary_motion_act() {
    use vservo_sim::scenario::{ProjectorSpec, SecondarySpec};
    let s = scenario("secondary-large-projector");
    let first_command = |s: &Scenario, u2: [f64; 6]| {
        let mut one = s.clone();
        one.max_iterations = 1;
        if let SecondarySpec::Motion { velocity, .. } = &mut one.secondary[0] {
            *velocity = Some(u2);
        }
        let mut sim = Simulation::new(&one).expect("valid");
        let r = sim.run(RunOptions { record: true, ..RunOptions::default() }).expect("runs");
        (r.recording.expect("recorded").rows()[0].commanded, sim.last_projection())
    };
    let u2 = [0.05, 0.0, 0.0, 0.0, 0.0, 0.0];
    let (with, p) = first_command(&s, u2);
    let (without, _) = first_command(&s, [0.0; 6]);
    let p = p.expect("large projector");
    println!("large: σ = {}, fraction {:.3}, ‖Δv‖ = {:.3e}", p.switch, p.secondary_fraction, (with - without).norm());
    assert_eq!(p.switch, 1.0);
    assert!(p.secondary_fraction > 0.5, "{}", p.secondary_fraction);
    assert!((with - without).norm() > 0.5 * 0.05, "{}", (with - without).norm());
    let mut classical = s.clone();
    classical.control.projector = ProjectorSpec::Classical;
    let (with, p) = first_command(&classical, u2);
    let (without, _) = first_command(&classical, [0.0; 6]);
    println!("classical: ‖Δv‖ = {:.3e}", (with - without).norm());
    assert!(p.is_none());
    assert!((with - without).norm() < 1e-12, "{}", (with - without).norm());
    for sc in [&s, &classical] {
        let (r, rec) = run_scenario(sc);
        assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
        let (dt, dr) = pose_error(sc, &r);
        assert!(dt < 1e-5 && dr < 1e-5, "{dt:e} m, {dr:e} rad");
        if sc.control.projector != ProjectorSpec::Classical {
            let ratio = rec.rows()[1].e_norm / rec.rows()[0].e_norm;
            assert!((ratio - 0.98).abs() < 1e-3, "{ratio}");
        }
    }
}

/// `free-camera-joint-limits`: centring one point (rank 2) moves the free
/// camera 9.7 cm along the world x axis without avoidance; with x bounded
/// to ±5 cm (activation 20%, weight 20) the avoidance keeps it below its
/// bound (measured 3.1 cm: the camera rotates instead). Both converge.
#[test]
fn free_camera_joint_limits_keep_x_inside_its_bound() {
    let s = scenario("free-camera-joint-limits");
    let mut free = s.clone();
    free.secondary.clear();
    let mut x_max = [0.0; 2];
    for (i, sc) in [&s, &free].into_iter().enumerate() {
        let (r, rec) = run_scenario(sc);
        assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
        // The world frame is the camera's start frame: f_m_c = c0_m_o · c_m_o⁻¹.
        let c0_m_o = c_m_o(&rec, 0);
        x_max[i] = rec.rows().iter().map(|row| (c0_m_o * row.c_m_o.inverse()).translation.x).fold(f64::MIN, f64::max);
    }
    println!("free camera x: max {:.4} m with avoidance, {:.4} m without", x_max[0], x_max[1]);
    assert!(x_max[0] < 0.05, "{x_max:?}");
    assert!(x_max[1] > 0.05, "{x_max:?}");
}

/// Seed 000, "Image point expressed in pixels — when focal length is an
/// available supplementary dof": with the zoom the error vanishes, the
/// focal factor ρ (recorded as `q`) ends above 1 and the camera travels
/// less along its optical axis than the same scenario without `zoom`
/// (which must cover the whole 0.5 m); ρ̇ (recorded as `q̇`) respects
/// `max_rate`.
#[test]
fn zoom_shares_the_approach_with_the_camera() {
    let s = scenario("zoom-pixel-point");
    let (r, rec) = run_scenario(&s);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    assert!(r.final_error < s.stop_error);
    assert_eq!((rec.joint_count(), rec.input_count()), (1, 1));
    let rho = rec.last().expect("rows").q[0] + rec.last().expect("rows").q_dot[0] * s.dt;
    assert!(rec.iter().all(|row| row.q_dot[0].abs() <= 1.0 + 1e-12), "max_rate = 1/s");
    let z0 = c_m_o(&rec, 0).translation.z;
    let zoom_travel = z0 - r.final_c_m_o.translation.z;
    let mut fixed = s.clone();
    if let vservo_sim::scenario::RobotSpec::FreeCamera { zoom, .. } = &mut fixed.robot {
        *zoom = None;
    }
    let (rf, recf) = run_scenario(&fixed);
    assert_eq!(rf.outcome, Outcome::Converged, "{}", rf.message);
    assert_eq!(recf.joint_count(), 0);
    let fixed_travel = z0 - rf.final_c_m_o.translation.z;
    println!(
        "zoom-pixel-point: ρ = {rho:.4}, axial travel {zoom_travel:.4} m with zoom, {fixed_travel:.4} m without, {} vs {} iterations",
        r.iterations, rf.iterations
    );
    assert!(rho > 1.1, "ρ = {rho}");
    assert!((fixed_travel - 0.5).abs() < 1e-4, "{fixed_travel}");
    assert!(zoom_travel > 0.0 && zoom_travel < fixed_travel - 0.05, "{zoom_travel} vs {fixed_travel}");
    // Same image: ρ / Z at the end equals 1 / Z* = 2.
    assert!((rho / r.final_c_m_o.translation.z - 2.0).abs() < 1e-3, "{rho} {}", r.final_c_m_o.translation.z);
}
