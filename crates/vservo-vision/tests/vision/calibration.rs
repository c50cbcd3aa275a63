//! Camera calibration from synthetic planar-grid views.

use nalgebra::{Point2, Point3, Rotation3, Vector3};
use vservo_core::Pose;
use vservo_core::camera::PinholeCamera;
use vservo_vision::Error;
use vservo_vision::calibration::{BrownDistortion, CalibrationOptions, DistortionModel, PlanarView, calibrate_camera};
use vservo_vision::rng::SplitMix64;

/// The true camera: 640 × 480, barrel distortion.
fn truth() -> PinholeCamera {
    PinholeCamera::new(800.0, 790.0, 322.0, 241.0).unwrap().with_distortion(-0.15, 0.0).unwrap()
}

/// A 9 × 7 grid of 30 mm pitch, origin at a corner.
fn grid() -> Vec<Point2<f64>> {
    (0..7).flat_map(|r| (0..9).map(move |c| Point2::new(0.03 * c as f64, 0.03 * r as f64))).collect()
}

/// Pose of the grid: centred at `(dx, dy, z)` in the camera, rotated by `tilt`.
fn grid_pose(tilt: Rotation3<f64>, dx: f64, dy: f64, z: f64) -> Pose {
    let centre = Vector3::new(0.12, 0.09, 0.0);
    Pose::from_parts(Vector3::new(dx, dy, z) - tilt * centre, tilt)
}

/// `n` views tilted up to ~45° about random in-plane axes, 0.45–0.7 m away.
fn poses(rng: &mut SplitMix64, n: usize) -> Vec<Pose> {
    (0..n)
        .map(|_| {
            let a = rng.range(0.0, std::f64::consts::TAU);
            let tilt = rng.range(0.3, 0.8);
            let spin = rng.range(-0.5, 0.5);
            let r = Rotation3::new(Vector3::new(a.cos(), a.sin(), 0.0) * tilt) * Rotation3::new(Vector3::z() * spin);
            grid_pose(r, rng.range(-0.04, 0.04), rng.range(-0.03, 0.03), rng.range(0.45, 0.7))
        })
        .collect()
}

fn views(cam: &PinholeCamera, poses: &[Pose], rng: &mut SplitMix64, sigma: f64) -> Vec<PlanarView> {
    poses
        .iter()
        .map(|pose| {
            let object = grid();
            let pixels = object
                .iter()
                .map(|o| {
                    let (u, v) = cam.project(&pose.transform_point(&Point3::new(o.x, o.y, 0.0))).unwrap();
                    Point2::new(u + sigma * rng.gaussian(), v + sigma * rng.gaussian())
                })
                .collect();
            PlanarView { object, pixels }
        })
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn calibration_noise_free_recovers_intrinsics_to_1e8() {
    let mut rng = SplitMix64::new(14);
    let t = truth();
    let p = poses(&mut rng, 6);
    let v = views(&t, &p, &mut rng, 0.0);
    let c = calibrate_camera(&v, 640, 480, &CalibrationOptions::default()).unwrap();
    let e = c.camera;
    for (name, a, b) in
        [("px", e.px, t.px), ("py", e.py, t.py), ("u0", e.u0, t.u0), ("v0", e.v0, t.v0), ("kud", e.kud, t.kud)]
    {
        eprintln!("{name}: relative error {:.2e}", rel(a, b));
        assert!(rel(a, b) < 1e-8, "{name}: {a} vs {b}");
    }
    assert!(c.rms < 1e-8, "rms {}", c.rms);
    assert!(c.outliers.is_empty());
    assert_eq!(c.camera.kdu, c.camera.fit_kdu(640, 480));
    for (est, tru) in c.poses.iter().zip(&p) {
        assert!((est.translation - tru.translation).norm() < 1e-9);
    }
}

#[test]
fn calibration_without_distortion_model() {
    let mut rng = SplitMix64::new(3);
    let t = PinholeCamera::new(600.0, 610.0, 300.0, 250.0).unwrap();
    let p = poses(&mut rng, 4);
    let v = views(&t, &p, &mut rng, 0.0);
    let opts = CalibrationOptions { distortion: DistortionModel::None, ..CalibrationOptions::default() };
    let c = calibrate_camera(&v, 640, 480, &opts).unwrap();
    assert!(rel(c.camera.px, 600.0) < 1e-8 && rel(c.camera.v0, 250.0) < 1e-8);
    assert_eq!((c.camera.kud, c.camera.kdu, c.std_dev.kud), (0.0, 0.0, 0.0));
}

/// With 0.2 px Gaussian noise, the reported σ of every intrinsic matches the
/// spread of the estimates over 200 seeded repetitions within 20 %.
#[test]
fn calibration_reported_std_matches_spread_over_200_runs() {
    let t = truth();
    let mut rng = SplitMix64::new(2000);
    let p = poses(&mut rng, 8);
    let reps = 200;
    let mut est = vec![[0.0; 5]; reps];
    let mut reported = [0.0; 5];
    for e in est.iter_mut() {
        let v = views(&t, &p, &mut rng, 0.2);
        let c = calibrate_camera(&v, 640, 480, &CalibrationOptions::default()).unwrap();
        let cam = c.camera;
        *e = [cam.px, cam.py, cam.u0, cam.v0, cam.kud];
        let s = c.std_dev;
        for (r, x) in reported.iter_mut().zip([s.px, s.py, s.u0, s.v0, s.kud]) {
            *r += x / reps as f64;
        }
        assert!((c.sigma2.sqrt() - 0.2).abs() < 0.02, "σ̂ = {}", c.sigma2.sqrt());
    }
    for q in 0..5 {
        let mean = est.iter().map(|e| e[q]).sum::<f64>() / reps as f64;
        let spread = (est.iter().map(|e| (e[q] - mean).powi(2)).sum::<f64>() / (reps - 1) as f64).sqrt();
        let ratio = reported[q] / spread;
        eprintln!("intrinsic {q}: reported σ {:.4e}, spread {spread:.4e}, ratio {ratio:.3}", reported[q]);
        assert!((0.8..1.2).contains(&ratio), "intrinsic {q}: reported {} vs spread {spread}", reported[q]);
    }
}

#[test]
fn calibration_flags_outlier_view() {
    let t = truth();
    let mut rng = SplitMix64::new(77);
    let p = poses(&mut rng, 7);
    let mut v = views(&t, &p, &mut rng, 0.2);
    let noisy = views(&t, &p[4..5], &mut rng, 3.0);
    v[4] = noisy[0].clone();
    let c = calibrate_camera(&v, 640, 480, &CalibrationOptions::default()).unwrap();
    assert_eq!(c.outliers, vec![4]);
    assert!(c.view_rms[4] > 2.0 && c.view_rms[0] < 0.3, "{:?}", c.view_rms);
}

#[test]
fn calibration_typed_errors() {
    let t = truth();
    let mut rng = SplitMix64::new(5);
    let p = poses(&mut rng, 4);
    let v = views(&t, &p, &mut rng, 0.0);
    let o = CalibrationOptions::default();
    assert!(matches!(calibrate_camera(&v[..2], 640, 480, &o), Err(Error::NotEnoughPoints { needed: 3, got: 2, .. })));
    let mut bad = v.clone();
    bad[1].pixels[7].x = f64::NAN;
    assert!(matches!(calibrate_camera(&bad, 640, 480, &o), Err(Error::NonFinite { index: 7, .. })));
    let mut short = v.clone();
    short[2].pixels.pop();
    assert!(matches!(calibrate_camera(&short, 640, 480, &o), Err(Error::LengthMismatch { .. })));
    // all grid planes parallel (same tilt, different positions): B is not unique
    let tilt = Rotation3::new(Vector3::new(0.4, 0.2, 0.1));
    let parallel: Vec<Pose> = [(0.0, 0.0, 0.5), (0.03, -0.02, 0.6), (-0.02, 0.03, 0.7), (0.01, 0.01, 0.55)]
        .iter()
        .map(|&(x, y, z)| grid_pose(tilt, x, y, z))
        .collect();
    let pv = views(&t.with_distortion(0.0, 0.0).unwrap(), &parallel, &mut rng, 0.0);
    assert!(matches!(calibrate_camera(&pv, 640, 480, &o), Err(Error::DegenerateViews(_))));
}

/// The Brown–Conrady model `(k1, k2, p1, p2)`: noise-free views of a camera
/// with all four coefficients non-zero recover every parameter to 1e-8
/// relative, and `reproject` gives the measured pixels.
#[test]
fn calibration_brown_model_noise_free_recovers_k1_k2_p1_p2_to_1e8() {
    let (px, py, u0, v0) = (800.0, 790.0, 322.0, 241.0);
    let b = BrownDistortion { k1: -0.2, k2: 0.08, p1: 1.2e-3, p2: -7e-4 };
    let mut rng = SplitMix64::new(41);
    let p = poses(&mut rng, 8);
    let v: Vec<PlanarView> = p
        .iter()
        .map(|pose| {
            let object = grid();
            let pixels = object
                .iter()
                .map(|o| {
                    let c = pose.transform_point(&Point3::new(o.x, o.y, 0.0));
                    let (xd, yd) = b.distort(c.x / c.z, c.y / c.z);
                    Point2::new(u0 + px * xd, v0 + py * yd)
                })
                .collect();
            PlanarView { object, pixels }
        })
        .collect();
    let opts = CalibrationOptions { distortion: DistortionModel::Brown, ..CalibrationOptions::default() };
    let c = calibrate_camera(&v, 640, 480, &opts).unwrap();
    let e = c.brown.unwrap();
    let k = c.camera;
    for (name, a, t) in [
        ("px", k.px, px),
        ("py", k.py, py),
        ("u0", k.u0, u0),
        ("v0", k.v0, v0),
        ("k1", e.k1, b.k1),
        ("k2", e.k2, b.k2),
        ("p1", e.p1, b.p1),
        ("p2", e.p2, b.p2),
    ] {
        eprintln!("{name}: relative error {:.2e}", rel(a, t));
        assert!(rel(a, t) < 1e-8, "{name}: {a} vs {t}");
    }
    assert_eq!((k.kud, k.kdu, c.std_dev.kud), (0.0, 0.0, 0.0));
    assert_eq!(c.model, DistortionModel::Brown);
    assert!(c.std_dev.brown.is_some() && c.rms < 1e-8, "rms {}", c.rms);
    let r = c.reproject(3, &v[3].object[10]).unwrap();
    assert!((r - v[3].pixels[10]).norm() < 1e-8);
    assert!(c.reproject(8, &v[3].object[10]).is_none());
    // The seed's model cannot fit this lens (no k2, p1, p2): a residual
    // far above the Brown model's (measured 0.029 px).
    let kud = calibrate_camera(&v, 640, 480, &CalibrationOptions::default()).unwrap();
    assert!(kud.rms > 0.01, "kud model rms {}", kud.rms);
}

/// With 0.2 px noise the Brown model's reported σ of `k1, k2, p1, p2`
/// matches the spread over 200 seeded repetitions within 20 %.
#[test]
fn calibration_brown_reported_std_matches_spread_over_200_runs() {
    let (px, py, u0, v0) = (800.0, 790.0, 322.0, 241.0);
    let b = BrownDistortion { k1: -0.2, k2: 0.08, p1: 1.2e-3, p2: -7e-4 };
    let mut rng = SplitMix64::new(77);
    let p = poses(&mut rng, 8);
    let opts = CalibrationOptions { distortion: DistortionModel::Brown, ..CalibrationOptions::default() };
    let mut est = Vec::new();
    let mut reported = [0.0; 4];
    let runs = 200;
    for _ in 0..runs {
        let v: Vec<PlanarView> = p
            .iter()
            .map(|pose| {
                let object = grid();
                let pixels = object
                    .iter()
                    .map(|o| {
                        let c = pose.transform_point(&Point3::new(o.x, o.y, 0.0));
                        let (xd, yd) = b.distort(c.x / c.z, c.y / c.z);
                        Point2::new(u0 + px * xd + 0.2 * rng.gaussian(), v0 + py * yd + 0.2 * rng.gaussian())
                    })
                    .collect();
                PlanarView { object, pixels }
            })
            .collect();
        let c = calibrate_camera(&v, 640, 480, &opts).unwrap();
        let (e, s) = (c.brown.unwrap(), c.std_dev.brown.unwrap());
        est.push([e.k1, e.k2, e.p1, e.p2]);
        for (r, x) in reported.iter_mut().zip([s.k1, s.k2, s.p1, s.p2]) {
            *r += x / runs as f64;
        }
    }
    for (q, name) in ["k1", "k2", "p1", "p2"].iter().enumerate() {
        let mean = est.iter().map(|e| e[q]).sum::<f64>() / runs as f64;
        let spread = (est.iter().map(|e| (e[q] - mean).powi(2)).sum::<f64>() / (runs - 1) as f64).sqrt();
        let ratio = reported[q] / spread;
        eprintln!("{name}: reported σ {:.3e}, spread {:.3e}, ratio {ratio:.3}", reported[q], spread);
        assert!((0.8..=1.2).contains(&ratio), "{name}: ratio {ratio}");
    }
}
