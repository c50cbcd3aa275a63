//! Checks of `[[feature]]` tables: the target each is measured on, indices, names.

use super::{Check, issue, kind_name, pose, positive};
use crate::scenario::spec::*;
use nalgebra::Point3;
use vservo_core::{Pose, feature::MAX_CAMERAS};

/// The target kinds a feature kind can be measured on.
pub fn accepted_targets(kind: FeatureKind) -> &'static [TargetKind] {
    use FeatureKind as F;
    use TargetKind as T;
    match kind {
        F::Point | F::PixelPoint | F::Polar | F::Point3d | F::Depth | F::PointLineDistance | F::MultiCameraPoint => {
            &[T::Points]
        }
        F::Segment => &[T::Segments],
        F::Line | F::VanishingPoint | F::LineAngle => &[T::Lines],
        F::Ellipse => &[T::Circle, T::Sphere],
        F::Sphere => &[T::Sphere],
        F::Cylinder => &[T::Cylinder],
        F::Moments => &[T::Polygon, T::Points],
        F::PolarSignature => &[T::Polygon],
        F::Translation | F::ThetaU => {
            &[T::Points, T::Segments, T::Lines, T::Circle, T::Sphere, T::Cylinder, T::Polygon]
        }
    }
}

/// Component names of one instance of a feature kind (the names `select`
/// accepts).
pub fn component_names(f: &FeatureSpec) -> &'static [&'static str] {
    match f.kind() {
        FeatureKind::Point => &["x", "y"],
        FeatureKind::PixelPoint => &["u", "v"],
        FeatureKind::Polar => &["rho", "theta"],
        FeatureKind::Point3d => &["X", "Y", "Z"],
        FeatureKind::Depth => &["logZ"],
        FeatureKind::Segment => match f.family {
            FeatureFamily::Segment { param: SegmentParamSpec::Normalized, .. } => &["xc/l", "yc/l", "1/l", "alpha"],
            _ => &["xc", "yc", "l", "alpha"],
        },
        FeatureKind::Line => &["rho", "theta"],
        FeatureKind::VanishingPoint => match f.family {
            FeatureFamily::VanishingPoint { form: vservo_core::feature::VanishingPointForm::InversePolar, .. } => {
                &["inv_rho", "alpha"]
            }
            FeatureFamily::VanishingPoint { form: vservo_core::feature::VanishingPointForm::AtanPolar, .. } => {
                &["atan_inv_rho", "alpha"]
            }
            _ => &["x", "y"],
        },
        FeatureKind::PointLineDistance => &["d"],
        FeatureKind::LineAngle => &["angle"],
        FeatureKind::MultiCameraPoint => match &f.family {
            FeatureFamily::MultiCameraPoint { rig, .. } => &RIG_NAMES[..2 * (rig.len() + 1).min(MAX_CAMERAS)],
            _ => &RIG_NAMES[..2],
        },
        FeatureKind::Ellipse => &["xg", "yg", "n20", "n11", "n02"],
        FeatureKind::Sphere => &["xg", "yg", "a"],
        FeatureKind::Cylinder => &["rho1", "theta1", "rho2", "theta2"],
        FeatureKind::Moments => match f.family {
            FeatureFamily::Moments { invariants } => invariants.choice().six_names(),
            _ => &["xn", "yn", "an", "sx", "sy", "alpha"],
        },
        FeatureKind::PolarSignature => match f.family {
            FeatureFamily::PolarSignature { harmonics, .. } => &SIGNATURE_NAMES[..2 * harmonics.min(MAX_HARMONICS) + 1],
            _ => &SIGNATURE_NAMES[..1],
        },
        FeatureKind::Translation => &["tx", "ty", "tz"],
        FeatureKind::ThetaU => &["tux", "tuy", "tuz"],
    }
}

/// Component names of a multi-camera point: `x0, y0` for the robot's
/// camera, then `xi, yi` for rig camera `i`.
const RIG_NAMES: [&str; 2 * MAX_CAMERAS] =
    ["x0", "y0", "x1", "y1", "x2", "y2", "x3", "y3", "x4", "y4", "x5", "y5", "x6", "y6", "x7", "y7"];

/// Component names of a polar signature: `a0`, then `ak, bk` for harmonic
/// `k` (core's table covers [`MAX_HARMONICS`]).
const SIGNATURE_NAMES: [&str; 2 * MAX_HARMONICS + 1] = vservo_core::feature::SIGNATURE_COMPONENT_NAMES;

/// Number of instances of a feature (one per point, segment or line of its
/// target, or one), assuming a validated target.
fn instances(f: &FeatureSpec, targets: &[TargetSpec]) -> usize {
    let Some(t) = targets.get(f.target) else { return 0 };
    match (&f.family, &t.shape) {
        (
            FeatureFamily::Depth { .. }
            | FeatureFamily::VanishingPoint { .. }
            | FeatureFamily::PointLineDistance { .. }
            | FeatureFamily::LineAngle { .. },
            _,
        ) => 1,
        (_, TargetShape::Points { points }) if f.kind() != FeatureKind::Moments => {
            if f.family.point().is_some() {
                1
            } else {
                points.len()
            }
        }
        (_, TargetShape::Segments { segments }) => segments.len(),
        (_, TargetShape::Lines { lines }) => lines.len(),
        _ => 1,
    }
}

/// Number of task rows a feature contributes (instances × selected
/// components).
pub fn task_rows(f: &FeatureSpec, targets: &[TargetSpec]) -> usize {
    let per = f.select.as_ref().map_or(component_names(f).len(), Vec::len);
    instances(f, targets) * per
}

pub(super) fn check_feature(i: usize, f: &FeatureSpec, targets: &[TargetSpec]) -> Check {
    let key = |k: &str| format!("feature[{i}].{k}");
    let kind = kind_name(&f.kind());
    let target = targets.get(f.target).ok_or_else(|| {
        issue(
            key("target"),
            format!("there is no target {} (the scenario has {} target(s), numbered from 0)", f.target, targets.len()),
        )
    })?;
    let accepted = accepted_targets(f.kind());
    if !accepted.contains(&target.kind()) {
        let names: Vec<String> = accepted.iter().map(kind_name).collect();
        return Err(issue(
            key("target"),
            format!(
                "a `{kind}` feature is measured on a {} target, but target {} is `{}`",
                names.join(" or "),
                f.target,
                kind_name(&target.kind())
            ),
        ));
    }
    if let (FeatureFamily::Moments { .. }, TargetShape::Points { points }) = (&f.family, &target.shape) {
        if points.len() < 3 {
            return Err(issue(
                key("target"),
                format!("discrete moments need at least 3 points, target {} has {}", f.target, points.len()),
            ));
        }
        // Discrete moments need the plane of the points: the same check as a polygon.
        if let Err(e) = vservo_core::primitive::PlanarPolygon::new(points.iter().copied().map(Point3::from).collect()) {
            return Err(issue(
                key("target"),
                format!("discrete moments need coplanar points (target {}): {e}", f.target),
            ));
        }
    }
    if let (Some(p), Some(points)) = (f.family.point(), target.shape.points()) {
        let n = points.len();
        if p >= n {
            return Err(issue(key("point"), format!("target {} has {n} point(s), numbered from 0; got {p}", f.target)));
        }
    }
    super::feature_relations::check_relations(i, f, targets)?;
    if let (
        FeatureFamily::VanishingPoint { lines: [a, b], .. } | FeatureFamily::LineAngle { lines: [a, b] },
        TargetShape::Lines { lines },
    ) = (&f.family, &target.shape)
    {
        let n = lines.len();
        if a == b || *a >= n || *b >= n {
            return Err(issue(
                key("lines"),
                format!(
                    "needs two different lines of target {} (it has {n}, numbered from 0); got [{a}, {b}]",
                    f.target
                ),
            ));
        }
    }
    if let FeatureFamily::PolarSignature { harmonics, samples } = f.family {
        if !(1..=MAX_HARMONICS).contains(&harmonics) {
            return Err(issue(key("harmonics"), format!("takes 1 to {MAX_HARMONICS} harmonics, got {harmonics}")));
        }
        if samples <= 2 * harmonics || samples > MAX_SIGNATURE_SAMPLES {
            return Err(issue(
                key("samples"),
                format!(
                    "needs more than 2 × harmonics = {} directions (no aliasing) and at most {MAX_SIGNATURE_SAMPLES}, got {samples}",
                    2 * harmonics
                ),
            ));
        }
    }
    if let DepthSpec::Constant(z) = f.family.depth() {
        positive(&key("depth"), z)?;
    }
    if let Some(sel) = &f.select {
        let names = component_names(f);
        if sel.is_empty() {
            return Err(issue(key("select"), format!("selects nothing; accepted names: {}", names.join(", "))));
        }
        for s in sel {
            if !names.contains(&s.as_str()) {
                return Err(issue(
                    key("select"),
                    format!("unknown component `{s}` of a `{kind}` feature; accepted: {}", names.join(", ")),
                ));
            }
        }
    }
    Ok(())
}

/// The six moment features must be defined at the desired pose (a square
/// or a disc has no principal axis, hence no orientation α).
pub(super) fn check_moments(i: usize, f: &FeatureSpec, targets: &[TargetSpec], cd_m_o: &Pose) -> Check {
    use vservo_core::feature::{InvariantChoice, MomentKind, MomentNormalization, SixMomentFeatures};
    let Some(t) = targets.get(f.target) else { return Ok(()) };
    let kind = if t.kind() == TargetKind::Polygon { MomentKind::Region } else { MomentKind::Discrete };
    let choice = match f.family {
        FeatureFamily::Moments { invariants } => invariants.choice(),
        _ => InvariantChoice::Symmetric,
    };
    let o0_m_oi = t.pose.as_ref().map(pose).unwrap_or_default();
    let cd = *cd_m_o * o0_m_oi;
    let points = t.shape.points().unwrap_or_default();
    let result = vservo_core::primitive::PlanarPolygon::new(points.iter().copied().map(Point3::from).collect())
        .and_then(|poly| {
            let norm = MomentNormalization::from_desired_polygon(&cd, &poly, kind)?;
            SixMomentFeatures::from_polygon(&cd, &poly, kind, &norm, choice)
        });
    result.map(|_| ()).map_err(|e| {
        issue(
            format!("feature[{i}].kind"),
            format!(
                "the moment features of target {} are undefined at the desired pose: {e} (use a shape with a principal axis: not a square, not a disc)",
                f.target
            ),
        )
    })
}

/// The polar signature must be defined at the desired pose: the polygon's
/// image star-shaped about its centre of gravity, every ray meeting it once.
pub(super) fn check_polar_signature(i: usize, f: &FeatureSpec, targets: &[TargetSpec], cd_m_o: &Pose) -> Check {
    let (FeatureFamily::PolarSignature { harmonics, samples }, Some(t)) = (&f.family, targets.get(f.target)) else {
        return Ok(());
    };
    let cd = *cd_m_o * t.pose.as_ref().map(pose).unwrap_or_default();
    let points = t.shape.points().unwrap_or_default();
    vservo_core::primitive::PlanarPolygon::new(points.iter().copied().map(Point3::from).collect())
        .and_then(|poly| vservo_core::feature::PolarSignatureFeature::from_polygon(&cd, &poly, *harmonics, *samples))
        .map(|_| ())
        .map_err(|e| {
            issue(
                format!("feature[{i}].kind"),
                format!(
                    "the polar signature of target {} is undefined at the desired pose: {e} (the contour must be star-shaped about its centre of gravity)",
                    f.target
                ),
            )
        })
}
