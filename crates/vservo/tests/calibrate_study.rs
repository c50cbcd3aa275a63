//! The "calibrate then servo" study (`vservo::study`).

#![allow(clippy::unwrap_used)] // tests may unwrap

use vservo::sim::runner::Outcome;
use vservo::study::{Belief, Law, StudyOptions, calibrate_then_servo};

/// Noise-free, blur-free rendering: the calibration is within 0.1 % of the
/// truth, the calibrated runs end where the true-camera runs end, and the
/// perturbed hand-eye run ends with the flange off by exactly the hand-eye
/// error.
#[test]
fn study_noise_free_calibrated_runs_match_truth_and_hand_eye_error_shows() {
    let opts = StudyOptions { noise_grey: 0.0, blur_px: 0.0, ..StudyOptions::default() };
    let r = calibrate_then_servo(&opts).unwrap();
    let (c, t) = (r.calibration.camera, r.truth);
    eprintln!("calibrated {c:?} rms {} used {:?}", r.calibration.rms, r.views_used);
    for run in &r.runs {
        eprintln!("{run:?}");
    }
    assert_eq!(r.views_used.len(), r.views_rendered);
    for (got, want) in [(c.px, t.px), (c.py, t.py), (c.u0, t.u0), (c.v0, t.v0)] {
        assert!((got - want).abs() < 1e-3 * want, "{got} vs {want}");
    }
    assert_eq!(r.runs.len(), 6);
    for run in &r.runs {
        assert_eq!(run.outcome, Outcome::Converged, "{run:?}");
    }
    let get = |law, belief| r.runs.iter().find(|x| x.law == law && x.belief == belief).unwrap();
    // IBVS takes its desired image from the true projection of the goal, so
    // its end point does not depend on the intrinsics: both runs stop at the
    // goal within the stop threshold (‖e‖ < 1e-7, i.e. ~1e-7 m and rad here)
    // and take the same number of iterations to within 2.
    let (a, b) = (get(Law::Ibvs, Belief::Truth), get(Law::Ibvs, Belief::Calibrated));
    for x in [a, b] {
        assert!(x.camera_error.0 < 1e-6 && x.camera_error.1 < 1e-6, "{x:?}");
    }
    assert!(a.iterations.abs_diff(b.iterations) <= 2, "{a:?} {b:?}");
    // PBVS estimates the pose through the calibrated intrinsics: VVS scales
    // the depth by f_est / f_true, so the camera stops off the goal by
    // z* · |f_true / f_est − 1| along its axis (f: mean of px and py);
    // asserted within 5 % (plus the stop threshold), rotation < 1e-6 rad.
    let (a, b) = (get(Law::Pbvs, Belief::Truth), get(Law::Pbvs, Belief::Calibrated));
    assert!(a.camera_error.0 < 1e-6 && a.camera_error.1 < 1e-6, "{a:?}");
    let depth = 0.6 * ((t.px / c.px + t.py / c.py) / 2.0 - 1.0).abs();
    eprintln!("PBVS calibrated: camera error {:.4e} m, predicted {depth:.4e} m", b.camera_error.0);
    assert!((b.camera_error.0 - depth).abs() < 0.05 * depth + 1e-6, "{b:?} vs {depth}");
    assert!(b.camera_error.1 < 1e-6, "{b:?}");
    // Hand-eye error: the flange ends off by exactly δ (IBVS, to the stop
    // threshold); PBVS adds its calibrated-camera error on top (triangle
    // inequality), the rotation within 1e-5 rad.
    for law in [Law::Ibvs, Law::Pbvs] {
        let p = get(law, Belief::CalibratedPerturbedHandEye);
        let (mm, rad) = p.predicted_flange_error;
        assert!((mm - 5e-3).abs() < 1e-15 && (rad - 1f64.to_radians()).abs() < 1e-15);
        let slack = if law == Law::Ibvs { 1e-6 } else { 1.1 * get(law, Belief::Calibrated).camera_error.0 + 1e-6 };
        assert!((p.flange_error.0 - mm).abs() < slack, "{p:?}");
        assert!((p.flange_error.1 - rad).abs() < 1e-5, "{p:?}");
        assert!(p.camera_error.0 > 4e-3, "the camera itself ends off the true goal: {p:?}");
    }
}

/// Bad options are typed errors, not panics or NaN runs.
#[test]
fn study_bad_options_are_typed_errors() {
    let bad_noise = StudyOptions { noise_grey: -1.0, ..StudyOptions::default() };
    assert!(matches!(calibrate_then_servo(&bad_noise), Err(vservo::Error::Image(_))));
    let bad_blur = StudyOptions { blur_px: f64::NAN, ..StudyOptions::default() };
    assert!(matches!(calibrate_then_servo(&bad_blur), Err(vservo::Error::Image(_))));
    let bad_hand_eye = StudyOptions { hand_eye_error_deg: f64::NAN, ..StudyOptions::default() };
    assert!(matches!(calibrate_then_servo(&bad_hand_eye), Err(vservo::Error::Sim(_))));
}
