//! `[image]` and `[tracker]`: a rendered frame must be measurable by the
//! tracker, and no setting of the exact-projection path may be silently
//! ignored.

use super::{Check, issue, kind_name, non_negative, positive};
use crate::scenario::spec::*;

/// The checks of the camera in the loop (nothing without `[image]` and
/// `[tracker]`).
pub(super) fn check_image(s: &Scenario) -> Check {
    let (img, tracker) = match (&s.image, &s.tracker) {
        (None, None) => return Ok(()),
        (None, Some(_)) => {
            return Err(issue("tracker", "a tracker measures rendered frames: add [image] with render = true"));
        }
        (Some(_), None) => {
            return Err(issue(
                "image",
                "rendered frames need a [tracker] (kind = \"dots\" or \"moments\") to measure the features",
            ));
        }
        (Some(i), Some(t)) => (i, t),
    };
    if !img.render {
        return Err(issue("image.render", "must be true (remove [image] and [tracker] for exact projection)"));
    }
    positive("image.dot_radius", img.dot_radius)?;
    for (key, v) in [("image.background", img.background), ("image.foreground", img.foreground)] {
        if !(0.0..=255.0).contains(&v) {
            return Err(issue(key, format!("must be a grey level in 0..=255, got {v}")));
        }
    }
    if (img.background - img.foreground).abs() < 20.0 {
        return Err(issue(
            "image.foreground",
            "must differ from the background by at least 20 grey levels (the trackers need the contrast)",
        ));
    }
    non_negative("image.noise_sigma", img.noise_sigma)?;
    non_negative("image.blur_sigma", img.blur_sigma)?;
    positive("image.gain", img.gain)?;
    super::finite("image.offset", &[img.offset])?;
    if !(1..=16).contains(&img.supersampling) {
        return Err(issue("image.supersampling", format!("must be in 1..=16, got {}", img.supersampling)));
    }
    if let Some(r) = tracker.max_area_ratio {
        if tracker.kind != TrackerKind::Dots {
            return Err(issue("tracker.max_area_ratio", "applies to the dots tracker only"));
        }
        if !(r.is_finite() && r > 1.0) {
            return Err(issue("tracker.max_area_ratio", format!("must be a finite number > 1, got {r}")));
        }
    }
    if s.camera.model != CameraModelKind::Pinhole {
        return Err(issue("camera.model", "rendered frames need the pinhole camera model"));
    }
    if s.noise.pixel_sigma != 0.0 {
        return Err(issue(
            "noise.pixel_sigma",
            "with rendered frames the noise is on the grey levels: use [image] noise_sigma (the trackers' centres are then noisy)",
        ));
    }
    if !s.pose.is_true() {
        return Err(issue(
            "pose.source",
            "pose estimation from rendered frames is not available: use source = \"true\"",
        ));
    }
    if tracker.kind == TrackerKind::Moments && (s.camera.kud != 0.0 || s.camera.kdu != 0.0) {
        return Err(issue(
            "camera.kud",
            "the moments tracker converts grey-level moments with a distortion-free camera: set kud = kdu = 0",
        ));
    }
    let mut moment_target = None;
    for (i, f) in s.features.iter().enumerate() {
        let kind = f.kind();
        let target = s.targets.get(f.target).map(TargetSpec::kind);
        let measurable = match tracker.kind {
            TrackerKind::Dots => {
                target == Some(TargetKind::Points)
                    && matches!(
                        kind,
                        FeatureKind::Point
                            | FeatureKind::PixelPoint
                            | FeatureKind::Polar
                            | FeatureKind::Depth
                            | FeatureKind::Moments
                    )
            }
            TrackerKind::Moments => target == Some(TargetKind::Polygon) && kind == FeatureKind::Moments,
        };
        if !measurable {
            let accepted = match tracker.kind {
                TrackerKind::Dots => "point, pixel-point, polar, depth and moments features of a points target",
                TrackerKind::Moments => "moments features of a polygon target",
            };
            return Err(issue(
                format!("feature[{i}].kind"),
                format!(
                    "a `{}` feature cannot be measured by the {} tracker, which measures {accepted}",
                    kind_name(&kind),
                    kind_name(&tracker.kind)
                ),
            ));
        }
        if tracker.kind == TrackerKind::Moments {
            if let Some(points) = s.targets[f.target].shape.points()
                && points.iter().any(|p| p[2] != 0.0)
            {
                return Err(issue(
                    format!("target[{}].points", f.target),
                    "the moments tracker renders the polygon in its target's plane Z = 0: give every vertex z = 0 (place the target with `pose`)",
                ));
            }
            match moment_target {
                None => moment_target = Some(f.target),
                Some(t) if t != f.target => {
                    return Err(issue(
                        format!("feature[{i}].target"),
                        "the moments tracker measures one region: every moments feature must use the same polygon",
                    ));
                }
                Some(_) => {}
            }
        }
    }
    Ok(())
}
