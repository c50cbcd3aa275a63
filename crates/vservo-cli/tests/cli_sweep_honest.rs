//! Sweeps that measure what they claim (issue #10, item 4): samples drawn
//! in the robot's own degrees of freedom, invalid starts counted apart,
//! success rates coloured by value, `--compare` over several keys.

#![allow(clippy::unwrap_used)] // tests may unwrap

mod common;

use common::{fresh_dir, vservo};
use vservo::report::model::rate_colour_hex;

const PAN_TILT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pan-tilt-4-points.toml");

/// The rows of a `sweep.csv` after its header.
fn rows(path: &std::path::Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().skip(1).map(|l| l.split(',').map(String::from).collect()).collect()
}

/// `(converged, invalid starts, samples)` of a one-scheme `sweep.csv`
/// (outcome in column 9).
fn counts(rows: &[Vec<String>]) -> (usize, usize, usize) {
    let n = |o: &str| rows.iter().filter(|r| r[9] == o).count();
    (n("converged"), n("invalid-start"), rows.len())
}

/// The success rate printed for `scheme` (`NAME  12.5 %  ...`).
fn printed_rate(stdout: &str, scheme: &str) -> f64 {
    let line = stdout.lines().find(|l| l.starts_with(scheme) && l.contains('%')).unwrap();
    line[scheme.len()..].split('%').next().unwrap().trim().parse().unwrap()
}

#[test]
fn a_unicycle_sweep_moves_the_base_on_the_ground_and_converges() {
    let dir = fresh_dir("sweep-unicycle");
    let r = vservo(&dir, &["sweep", "mobile-robot", "-n", "40", "--seed", "1", "--out", "u"]).ok();
    assert!(r.stdout.contains("along the camera x and z (ground plane)"), "{}", r.stdout);
    let rows = rows(&dir.join("u/sweep.csv"));
    let (ok, invalid, n) = counts(&rows);
    assert_eq!(n, 40);
    // Drawn in 6 dof (the old sweep), no unicycle sample converged.
    assert!(ok > 0, "{}", r.stdout);
    let rate = printed_rate(&r.stdout, "mobile-robot");
    assert!((rate - 100.0 * ok as f64 / (n - invalid) as f64).abs() < 0.051, "{rate} vs {ok}/{}", n - invalid);
    assert!(rate >= 90.0, "{}", r.stdout);
    // Measured (docs/cli.md): 8 of 8 valid starts converge, 32 of the 40
    // samples start with a point outside the image (±45° about the vertical
    // with a 44° wide field of view).
    assert_eq!((ok, invalid), (8, 32), "{}", r.stdout);
    // The camera stays level: every initial pose keeps the target at the
    // desired height (y) — the pose of target in camera frame has t_y = 0.
    for row in &rows {
        let ty: f64 = row[2].parse().unwrap();
        assert!(ty.abs() < 1e-9, "{row:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_pan_tilt_sweep_only_rotates_the_head_and_converges() {
    let dir = fresh_dir("sweep-pan-tilt");
    let r = vservo(&dir, &["sweep", PAN_TILT, "-n", "40", "--seed", "2", "--out", "p"]).ok();
    assert!(r.stdout.contains("a pan-tilt head cannot translate"), "{}", r.stdout);
    let rows = rows(&dir.join("p/sweep.csv"));
    let (ok, invalid, n) = counts(&rows);
    assert!(ok > 0, "{}", r.stdout);
    let rate = printed_rate(&r.stdout, "pan-tilt-4-points");
    assert!(rate >= 90.0, "{}", r.stdout);
    // Measured (docs/cli.md): 16 of 16 valid starts converge, 24 invalid.
    assert_eq!((ok, invalid, n), (16, 24, 40), "{}", r.stdout);
    // Pure rotations of the camera about its centre: the distance column
    // is 0 for every sample.
    for row in &rows {
        let d: f64 = row[8].parse().unwrap();
        assert!(d < 1e-9, "{row:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn invalid_starts_are_counted_apart_and_left_out_of_the_rate() {
    let dir = fresh_dir("sweep-invalid");
    let args = ["sweep", "ibvs-4-points", "-n", "40", "--seed", "4", "--translation", "0.3", "--rotation-deg", "80"];
    let r = vservo(&dir, &[&args[..], &["--out", "w"]].concat()).ok();
    let rows = rows(&dir.join("w/sweep.csv"));
    let (ok, invalid, n) = counts(&rows);
    assert!(invalid > 0 && ok > 0, "{}", r.stdout);
    // An invalid start is not run, and no run fails at iteration 0 with
    // feature-left-image any more.
    for row in &rows {
        if row[9] == "invalid-start" {
            assert_eq!(row[10], "0", "{row:?}");
        }
        assert!(!(row[9] == "feature-left-image" && row[10] == "0"), "{row:?}");
    }
    let rate = printed_rate(&r.stdout, "ibvs-4-points");
    let expected = 100.0 * ok as f64 / (n - invalid) as f64;
    assert!((rate - expected).abs() < 0.051, "{rate} vs {expected}");
    assert!(rate > 100.0 * ok as f64 / n as f64 + 0.1, "the invalid starts are out of the denominator");
    // Measured (docs/cli.md): 12 of 12 valid starts converge, 28 invalid.
    assert_eq!((ok, invalid), (12, 28), "{}", r.stdout);
    // The report counts them apart and colours the rate by its value.
    let html = std::fs::read_to_string(dir.join("w/report.html")).unwrap();
    assert!(html.contains("<th>invalid starts</th>"), "table header");
    assert!(html.contains(&format!("<td>{}</td>", n - invalid)), "valid starts cell");
    let colour = rate_colour_hex(ok as f64 / (n - invalid) as f64);
    assert!(html.contains(&format!("background:{colour};")), "{colour}");
    let scatter = std::fs::read_to_string(dir.join("w/sweep_scatter.svg")).unwrap();
    assert!(scatter.contains("invalid-start"), "own legend entry");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn compare_over_two_keys_runs_the_grid_with_short_names_and_the_users_text() {
    let dir = fresh_dir("compare-grid");
    let grid = ["--compare", "control.gain=0.2,0.5", "--compare", "control.interaction=current,mean"];
    let r = vservo(&dir, &[&["run", "ibvs-4-points"][..], &grid, &["--out", "g"]].concat()).ok();
    let builtin = vservo::sim::scenario::builtin::get("ibvs-4-points").unwrap().text;
    for (gain, interaction) in [("0.2", "current"), ("0.2", "mean"), ("0.5", "current"), ("0.5", "mean")] {
        let label = format!("gain={gain} interaction={interaction}");
        assert!(r.stdout.lines().any(|l| l.starts_with(&label)), "{label}: {}", r.stdout);
        let slug = format!("gain_{gain}-interaction_{interaction}");
        for f in [format!("trajectory-{slug}.csv"), format!("image_points-{slug}.csv")] {
            assert!(dir.join("g").join(&f).is_file(), "{f}");
        }
        // The stored scenario is the user's text with the two values changed.
        let text = std::fs::read_to_string(dir.join("g").join(format!("scenario-{slug}.toml"))).unwrap();
        let expected = builtin
            .replace("gain = 0.5                #", &format!("gain = {gain}                #"))
            .replace("interaction = \"current\"   #", &format!("interaction = \"{interaction}\"   #"));
        assert_eq!(text, expected, "{slug}");
    }
    let r = vservo(&dir, &[&["sweep", "ibvs-4-points", "-n", "6"][..], &grid, &["--out", "s"]].concat()).ok();
    assert!(r.stdout.lines().any(|l| l.starts_with("gain=0.5 interaction=mean") && l.contains('%')), "{}", r.stdout);
    let csv = std::fs::read_to_string(dir.join("s/sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 4 * 6);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn duplicate_compare_values_are_refused() {
    let dir = fresh_dir("compare-dup");
    let e = vservo(&dir, &["run", "--compare", "control.gain=0.5,0.50"]).failed();
    assert!(e.contains("twice") && e.contains("0.50"), "{e}");
    let e = vservo(&dir, &["sweep", "-n", "2", "--compare", "control.interaction=mean,mean"]).failed();
    assert!(e.contains("twice"), "{e}");
    let e = vservo(&dir, &["run", "--compare", "control.gain=0.2", "--compare", "control.gain=0.5"]).failed();
    assert!(e.contains("twice"), "{e}");
    assert!(std::fs::read_dir(&dir).unwrap().next().is_none(), "nothing written");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The documented default sweep: 1000 samples of `ibvs-4-points` (±0.1 m,
/// ≤ 45°, seed 0): 43 invalid starts, and every valid start converges.
#[test]
fn the_documented_default_sweep() {
    let dir = fresh_dir("sweep-1000");
    let r = vservo(&dir, &["sweep", "ibvs-4-points", "--samples", "1000", "--out", "d"]).ok();
    let rows = rows(&dir.join("d/sweep.csv"));
    assert_eq!(counts(&rows), (957, 43, 1000), "{}", r.stdout);
    assert_eq!(printed_rate(&r.stdout, "ibvs-4-points"), 100.0);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The built-in `arm-eye-to-hand` with its camera fixed by `[robot] f_m_c`
/// where the built-in's `[initial]` puts it (the `[initial]` removed).
fn eye_to_hand_with_fixed_camera() -> String {
    use vservo::sim::scenario::{RobotSpec, Scenario, builtin};
    let base = builtin::get("arm-eye-to-hand").unwrap().text;
    let s = Scenario::from_toml(base, "arm-eye-to-hand").unwrap();
    let RobotSpec::EyeToHand { model, q0_deg, e_m_o, .. } = &s.robot else { panic!("eye-to-hand") };
    let e_m_o = e_m_o.as_ref().map(|p| p.to_pose().unwrap()).unwrap_or_default();
    let m = (model.build_at(q0_deg, None).unwrap().f_m_e() * e_m_o * s.initial_pose().inverse()).to_homogeneous();
    let rows: Vec<String> =
        (0..4).map(|i| format!("[{:?}, {:?}, {:?}, {:?}]", m[(i, 0)], m[(i, 1)], m[(i, 2)], m[(i, 3)])).collect();
    let (start, end) = (base.find("[initial]").unwrap(), base.find("[desired]").unwrap());
    let text = format!("{}{}", &base[..start], &base[end..]);
    text.replacen("[robot]\n", &format!("[robot]\nf_m_c = {{ matrix = [{}] }}\n", rows.join(", ")), 1)
}

#[test]
fn an_eye_to_hand_sweep_with_a_fixed_camera_moves_the_arm() {
    let dir = fresh_dir("sweep-fixed-camera");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("fixed.toml");
    std::fs::write(&file, eye_to_hand_with_fixed_camera()).unwrap();
    let args = ["sweep", file.to_str().unwrap(), "-n", "24", "--seed", "5", "--out", "e"];
    let r = vservo(&dir, &args).ok();
    let rows = rows(&dir.join("e/sweep.csv"));
    // Every sample either runs (the arm's joints solved for the drawn
    // start) or is an invalid start; none fails as an error any more.
    assert!(rows.iter().all(|row| row[9] != "error"), "{}", r.stdout);
    let (ok, invalid, n) = counts(&rows);
    assert_eq!(n, 24);
    assert!(ok > 0, "{}", r.stdout);
    let rate = printed_rate(&r.stdout, "arm-eye-to-hand");
    assert!((rate - 100.0 * ok as f64 / (n - invalid) as f64).abs() < 0.051, "{rate}");
    // Measured (docs/cli.md): 22 of 22 valid starts converge, 2 invalid.
    assert_eq!((ok, invalid), (22, 2), "{}", r.stdout);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_sweep_of_a_tracking_scenario_says_why_nothing_converges() {
    let dir = fresh_dir("sweep-tracking");
    let r = vservo(&dir, &["sweep", "stack-tracking-kalman", "-n", "4", "--seed", "1", "--out", "t"]).ok();
    // stop_error = 0: every run goes to max_iterations, whatever its error.
    let rows = rows(&dir.join("t/sweep.csv"));
    assert!(rows.iter().all(|row| row[9] == "iteration-limit"), "{rows:?}");
    assert!(r.stderr.contains("key `stop_error`") && r.stderr.contains("0 by construction"), "{}", r.stderr);
    let html = std::fs::read_to_string(dir.join("t/report.html")).unwrap();
    assert!(html.contains("0 by construction"), "the report carries the warning");
    // A scenario's own warnings reach the sweep too (λ·dt ≥ 2 here).
    let r = vservo(&dir, &["sweep", "ibvs-4-points", "-n", "2", "--compare", "control.gain=0.5,60", "--out", "g"]).ok();
    assert!(r.stderr.contains("gain=60: key `control.gain`"), "{}", r.stderr);
    std::fs::remove_dir_all(&dir).unwrap();
}
