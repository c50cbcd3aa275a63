//! `vservo calibrate study`: the "calibrate then servo" study of
//! `vservo::study` (see `docs/calibration.md`), printed as a table; with
//! `--out DIR`, the rendered calibration images (`view-K.png`, input for
//! `vservo calibrate camera`) and `study.csv`.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};
use vservo::study::{StudyOptions, calibrate_then_servo, render_views};

/// Parses `DEG,MM`.
fn parse_hand_eye(spec: &str) -> Result<(f64, f64)> {
    let bad = || anyhow::anyhow!("bad --hand-eye-error `{spec}`: expected DEG,MM, e.g. 1,5");
    let (a, b) = spec.split_once(',').ok_or_else(bad)?;
    let (deg, mm): (f64, f64) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
    if !(deg.is_finite() && mm.is_finite()) {
        return Err(bad());
    }
    Ok((deg, mm))
}

/// Runs the study and prints (and optionally writes) its results.
pub fn study(out: Option<&Path>, noise: f64, blur: f64, hand_eye_error: &str, seed: u64) -> Result<()> {
    let (deg, mm) = parse_hand_eye(hand_eye_error)?;
    if !(noise.is_finite() && noise >= 0.0 && blur.is_finite() && blur >= 0.0) {
        bail!("--noise and --blur must be finite and ≥ 0");
    }
    let opts = StudyOptions { noise_grey: noise, blur_px: blur, hand_eye_error_deg: deg, hand_eye_error_mm: mm, seed };
    let r = calibrate_then_servo(&opts).context("calibrate-then-servo study")?;
    let (c, t) = (r.calibration.camera, r.truth);
    println!(
        "calibration: {} of {} views, RMS {:.4} px\n  true       px {:.3}  py {:.3}  u0 {:.3}  v0 {:.3}\n  calibrated px {:.3}  py {:.3}  u0 {:.3}  v0 {:.3}",
        r.views_used.len(),
        r.views_rendered,
        r.calibration.rms,
        t.px,
        t.py,
        t.u0,
        t.v0,
        c.px,
        c.py,
        c.u0,
        c.v0
    );
    println!("servo (UR5e, camera on the flange; hand-eye error {deg}°, {mm} mm in run 3):");
    println!(
        "  {:<5} {:<28} {:<18} {:>6} {:>11} {:>11} {:>11} {:>11} {:>11}",
        "law", "controller", "outcome", "iter", "|e|", "cam t (mm)", "cam θ (°)", "flange t", "flange θ"
    );
    let mut csv = String::from(
        "law,controller,outcome,iterations,final_error,camera_t_m,camera_theta_rad,flange_t_m,flange_theta_rad,predicted_flange_t_m,predicted_flange_theta_rad\n",
    );
    for run in &r.runs {
        let law = format!("{:?}", run.law).to_lowercase();
        println!(
            "  {:<5} {:<28} {:<18} {:>6} {:>11.3e} {:>11.4} {:>11.4} {:>11.4} {:>11.4}",
            law,
            run.belief.name(),
            run.outcome.name(),
            run.iterations,
            run.final_feature_error,
            run.camera_error.0 * 1e3,
            run.camera_error.1.to_degrees(),
            run.flange_error.0 * 1e3,
            run.flange_error.1.to_degrees()
        );
        let _ = writeln!(
            csv,
            "{law},{},{},{},{:?},{:?},{:?},{:?},{:?},{:?},{:?}",
            run.belief.name(),
            run.outcome.name(),
            run.iterations,
            run.final_feature_error,
            run.camera_error.0,
            run.camera_error.1,
            run.flange_error.0,
            run.flange_error.1,
            run.predicted_flange_error.0,
            run.predicted_flange_error.1
        );
    }
    println!("  (camera errors against the true goal; flange errors in mm and degrees against the task)");
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        for (k, img) in render_views(&opts)?.iter().enumerate() {
            let file = dir.join(format!("view-{k}.png"));
            img.save(&file).with_context(|| format!("cannot write {}", file.display()))?;
        }
        std::fs::write(dir.join("study.csv"), csv).context("cannot write study.csv")?;
        println!("{}: view-*.png (the calibration images, chessboard:8x5:0.03) and study.csv", dir.display());
    }
    Ok(())
}
