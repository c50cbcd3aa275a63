//! The report of `vservo calibrate camera`, `--distortion brown`, and
//! `vservo calibrate study` through to a scenario run with the calibrated
//! camera (the worked example of docs/calibration.md).

#![allow(clippy::unwrap_used)] // tests may unwrap

mod common;

use common::{fresh_dir, vservo};
use vservo::Pose;
use vservo::image::GrayImage;
use vservo::nalgebra::{Point2, Point3, Rotation3, Vector3};
use vservo::vision::calibration::{BrownDistortion, CalibrationOptions, PlanarView, calibrate_camera};
use vservo::vision::rng::SplitMix64;

/// Writes six views of a 9 × 7 grid (30 mm) as `points/view-K.csv`, pixels
/// through `(px, py, u0, v0) = (800, 790, 322, 241)` and `distort`, with
/// Gaussian noise of `sigma` px (view 5: `5·sigma`); returns the views.
fn write_views(dir: &std::path::Path, distort: impl Fn(f64, f64) -> (f64, f64), sigma: f64) -> Vec<PlanarView> {
    let points = dir.join("points");
    std::fs::create_dir_all(&points).unwrap();
    let mut rng = SplitMix64::new(5);
    let tilts = [(0.5, 0.1), (-0.4, 0.3), (0.2, -0.5), (0.6, 0.6), (-0.3, -0.4), (0.1, 0.7)];
    let mut views = Vec::new();
    for (k, &(a, b)) in tilts.iter().enumerate() {
        let r = Rotation3::new(Vector3::new(a, b, 0.1 * k as f64));
        let pose = Pose::from_parts(Vector3::new(0.0, 0.0, 0.55) - r * Vector3::new(0.12, 0.09, 0.0), r);
        let s = if k == 5 { 5.0 * sigma } else { sigma };
        let mut csv = String::from("X,Y,u,v\n");
        let mut view = PlanarView { object: Vec::new(), pixels: Vec::new() };
        for i in 0..7 {
            for j in 0..9 {
                let (x, y) = (0.03 * f64::from(j), 0.03 * f64::from(i));
                let c = pose.transform_point(&Point3::new(x, y, 0.0));
                let (xd, yd) = distort(c.x / c.z, c.y / c.z);
                let (u, v) = (322.0 + 800.0 * xd + s * rng.gaussian(), 241.0 + 790.0 * yd + s * rng.gaussian());
                csv.push_str(&format!("{x:?},{y:?},{u:?},{v:?}\n"));
                view.object.push(Point2::new(x, y));
                view.pixels.push(Point2::new(u, v));
            }
        }
        std::fs::write(points.join(format!("view-{k}.csv")), csv).unwrap();
        views.push(view);
    }
    views
}

/// The report: `views.csv` lists exactly the library's per-view RMS and
/// outliers, every `residuals-K.png` decodes at the image size, and
/// `report.html` shows them.
#[test]
fn calibrate_camera_report_lists_view_rms_and_draws_residuals() {
    let dir = fresh_dir("calibrate-report");
    let views = write_views(&dir, |x, y| (x * (1.0 - 0.15 * (x * x + y * y)), y * (1.0 - 0.15 * (x * x + y * y))), 0.1);
    let r = vservo(&dir, &["calibrate", "camera", "--points", "points", "--out", "calib"]).ok();
    assert!(r.stdout.contains("report.html") && r.stdout.contains("view 5 (view-5.csv)"), "{}", r.stdout);
    let lib = calibrate_camera(&views, 640, 480, &CalibrationOptions::default()).unwrap();
    assert_eq!(lib.outliers, vec![5], "the noisy view is the outlier");
    let csv = std::fs::read_to_string(dir.join("calib/views.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 6);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[1], format!("view-{k}.csv"));
        assert_eq!(row[3].parse::<f64>().unwrap(), lib.view_rms[k], "view {k}");
        assert_eq!(row[4] == "true", k == 5);
        let img = GrayImage::load(dir.join(format!("calib/residuals-{k}.png"))).unwrap();
        assert_eq!((img.width(), img.height()), (640, 480));
        // something drawn on the white canvas
        assert!(img.as_slice().iter().any(|&g| g < 200), "view {k}");
    }
    let html = std::fs::read_to_string(dir.join("calib/report.html")).unwrap();
    assert!(html.contains("residuals-5.png") && html.contains("outlier") && html.contains("magnified 50"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--distortion brown`: the Brown coefficients in `[brown_distortion]`
/// (noise-free: within 1e-8), `[camera]` without distortion, and the
/// summary says that scenarios use the kud model only.
#[test]
fn calibrate_camera_brown_writes_its_own_table() {
    let dir = fresh_dir("calibrate-brown");
    let b = BrownDistortion { k1: -0.2, k2: 0.08, p1: 1.2e-3, p2: -7e-4 };
    write_views(&dir, |x, y| b.distort(x, y), 0.0);
    let r =
        vservo(&dir, &["calibrate", "camera", "--points", "points", "--out", "calib", "--distortion", "brown"]).ok();
    assert!(r.stdout.contains("scenarios use the kud model only"), "{}", r.stdout);
    let table: toml::Table = std::fs::read_to_string(dir.join("calib/camera.toml")).unwrap().parse().unwrap();
    let bt = &table["brown_distortion"];
    for (key, want) in [("k1", b.k1), ("k2", b.k2), ("p1", b.p1), ("p2", b.p2)] {
        let got = bt[key].as_float().unwrap();
        assert!((got - want).abs() <= 1e-8 * want.abs(), "{key}: {got}");
    }
    let c = &table["camera"];
    assert_eq!((c["kud"].as_float(), c["kdu"].as_float()), (Some(0.0), Some(0.0)));
    assert!((c["px"].as_float().unwrap() - 800.0).abs() < 1e-6);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The worked example: `calibrate study --out` writes the rendered views and
/// the six runs; `calibrate camera` on those images gives camera.toml, whose
/// `[camera]` table replaces that of the `arm-eye-in-hand` scenario, and
/// `vservo run` converges with it.
#[test]
fn calibrate_study_then_camera_then_run() {
    let dir = fresh_dir("calibrate-study");
    let r = vservo(&dir, &["calibrate", "study", "--out", "study"]).ok();
    assert!(r.stdout.contains("calibration: 8 of 8 views"), "{}", r.stdout);
    let csv = std::fs::read_to_string(dir.join("study/study.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 6);
    assert!(rows.iter().all(|r| r[2] == "converged"), "{csv}");
    // run 3 of each law: the flange ends 5 mm / 1° off (the hand-eye error)
    for row in rows.iter().filter(|r| r[1] == "calibrated + hand-eye error") {
        let (t, th): (f64, f64) = (row[7].parse().unwrap(), row[8].parse().unwrap());
        assert!((t - 5e-3).abs() < 1e-3 && (th - 1f64.to_radians()).abs() < 1e-3, "{row:?}");
    }
    let mut args = vec!["calibrate", "camera", "--grid", "chessboard:8x5:0.03", "--out", "calib"];
    let names: Vec<String> = (0..8).map(|k| format!("study/view-{k}.png")).collect();
    args.extend(names.iter().map(String::as_str));
    vservo(&dir, &args).ok();
    let camera = std::fs::read_to_string(dir.join("calib/camera.toml")).unwrap();
    let table: toml::Table = camera.parse().unwrap();
    for (key, want) in [("px", 800.0), ("py", 790.0), ("u0", 322.0), ("v0", 241.0)] {
        let got = table["camera"][key].as_float().unwrap();
        assert!((got - want).abs() < 2e-3 * want, "{key}: {got}");
    }
    assert!(GrayImage::load(dir.join("calib/residuals-0.png")).is_ok());
    let text = vservo(&dir, &["show", "arm-eye-in-hand"]).ok().stdout;
    // drop the built-in [camera] table (up to the next blank line), append camera.toml
    let mut scenario = String::new();
    let mut skip = false;
    for line in text.lines() {
        if line.trim() == "[camera]" {
            skip = true;
        } else if skip && line.trim().is_empty() {
            skip = false;
            continue;
        }
        if !skip {
            scenario.push_str(line);
            scenario.push('\n');
        }
    }
    scenario.push('\n');
    scenario.push_str(&camera);
    std::fs::write(dir.join("calibrated.toml"), scenario).unwrap();
    let r = vservo(&dir, &["run", "calibrated.toml", "--out", "run"]).ok();
    assert!(r.stdout.contains("outcome:    converged"), "{}", r.stdout);
    // bad options: one-line errors
    let msg = vservo(&dir, &["calibrate", "study", "--hand-eye-error", "1"]).failed();
    assert!(msg.contains("bad --hand-eye-error"), "{msg}");
    let msg = vservo(&dir, &["calibrate", "study", "--noise=-1"]).failed();
    assert!(msg.contains("--noise"), "{msg}");
    std::fs::remove_dir_all(&dir).unwrap();
}
