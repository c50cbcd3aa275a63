//! Measurement models: from the simulated world to the features pushed in
//! the task.
//!
//! Image points follow the path of a real camera: true projection (true
//! intrinsics, distortion) → pixels → Gaussian pixel noise → metres through
//! the intrinsics the controller believes (`[noise] estimated_camera`,
//! coarse calibration). This applies to every feature measured from image
//! points (points, pixel points, polar points, log-depth, segments, moment
//! features and polar signatures of polygons, the point of a point-to-line distance, every camera
//! of a multi-camera point: `measure_relations`). Lines and ellipses are measured exactly from
//! their 3D primitive, or, with noise or a coarse calibration, sampled
//! along their image and fitted back (`contour`); so are the sphere
//! feature (from its outline ellipse) and the cylinder feature (from its
//! two limb lines). 3D features (translation, θu,
//! 3D point, the depth of `log Z/Z*`) use [`View::pose`]: the true pose, or
//! the pose estimated from the image points (`[pose]`, `pose_source`).
//! Depths in `L` are chosen per feature (`depth = current | desired |
//! { constant }`).

use super::{
    camera_loop::ImageMeasurements,
    contour,
    measure_relations::{Rig, push_line_angle, push_point_line_distance},
    polar_signature::SignatureBuffers,
    world::{Cameras, Geometry},
};
use crate::scenario::{
    DepthSpec, FeatureFamily, FeatureSpec, RotationSpec, SegmentParamSpec, TranslationSpec, component_names,
};
use nalgebra::{Point2, Point3};
use vservo_core::{
    Error, Pose, Result,
    camera::UnifiedCamera,
    control::{Selection, Task},
    feature::{
        CylinderFeature, DepthFeature, EllipseFeature, InvariantChoice, LineFeature, MomentKind, MomentNormalization,
        Moments, OmniPointFeature, PixelPointFeature, Point3dFeature, PointFeature, PolarPointFeature, SegmentFeature,
        SegmentParametrization, SixMomentFeatures, SphereFeature, ThetaUFeature, ThetaUKind, TranslationFeature,
        TranslationKind, VanishingPointFeature,
    },
    primitive::{ImagePolygon, InverseDepthPlane, PlanarPolygon},
    testing::Lcg,
};

/// What one view of the world is: where each target is seen from the
/// camera, and whether measurements are noisy.
pub struct View<'a> {
    /// `c_m_oi` for every target.
    pub c_m_o: &'a [Pose],
    /// `c_m_oi` the 3D features use: the true one, or the estimate of
    /// `[pose] source = "estimated"`.
    pub pose: &'a [Pose],
    /// Gaussian pixel noise (σ in px) and its generator, `None` for exact.
    pub noise: Option<(f64, &'a mut Lcg)>,
    /// With the camera in the loop, what the tracker measured on the frame
    /// (dot centres, region moments); they replace the projections.
    pub image: Option<&'a ImageMeasurements>,
}

impl View<'_> {
    /// Point `index` of target `target` seen at `c_p`: the tracked dot's
    /// centre when the frame is measured, else the (noisy) projection;
    /// `(x, y, u, v)` as [`image_point`].
    pub(super) fn point(
        &mut self,
        cams: &Cameras,
        target: usize,
        index: usize,
        c_p: &Point3<f64>,
    ) -> Result<(f64, f64, f64, f64)> {
        match self.image.and_then(|m| m.dots.get(target)).and_then(|d| d.get(index)) {
            Some(&(u, v)) => pixel_point(cams, u, v),
            None => image_point(cams, c_p, &mut self.noise),
        }
    }
}

/// Reused buffers of a moment feature.
#[derive(Debug, Clone)]
struct MomentBuffers {
    /// The planar shape: the polygon target itself (region moments), or
    /// the points of a `points` target taken as a polygon (discrete
    /// moments; only its plane is used).
    shape: PlanarPolygon,
    kind: MomentKind,
    polygon: ImagePolygon,
    vertices: Vec<Point2<f64>>,
    moments: Moments,
    normalization: MomentNormalization,
    choice: InvariantChoice,
}

/// One `[[feature]]` ready to measure.
#[derive(Debug, Clone)]
pub struct CompiledFeature {
    spec: FeatureSpec,
    selection: Selection,
    moments: Option<Box<MomentBuffers>>,
    /// The rig of a `multi-camera-point` (`measure_relations`).
    rig: Option<Box<Rig>>,
    /// The buffers of a `polar-signature` (`polar_signature`).
    signature: Option<Box<SignatureBuffers>>,
}

fn selection(spec: &FeatureSpec) -> Selection {
    match &spec.select {
        None => Selection::all(),
        Some(names) => {
            let all = component_names(spec);
            let idx: Vec<usize> = names.iter().filter_map(|n| all.iter().position(|a| a == n)).collect();
            Selection::only(&idx)
        }
    }
}

/// Pixel → metres through the estimated intrinsics, after noise.
pub(super) fn image_point(
    cams: &Cameras,
    c_p: &Point3<f64>,
    noise: &mut Option<(f64, &mut Lcg)>,
) -> Result<(f64, f64, f64, f64)> {
    let (mut u, mut v) = cams.project(c_p)?;
    if let Some((sigma, rng)) = noise
        && *sigma > 0.0
    {
        u += *sigma * rng.normal();
        v += *sigma * rng.normal();
    }
    pixel_point(cams, u, v)
}

/// A measured pixel `(u, v)` → `(x, y, u, v)`, `(x, y)` in metres through
/// the estimated intrinsics.
fn pixel_point(cams: &Cameras, u: f64, v: f64) -> Result<(f64, f64, f64, f64)> {
    if cams.xi != 0.0 {
        // Normalised coordinates of the unified model (before lifting).
        let c = &cams.estimated;
        return Ok(((u - c.u0) / c.px, (v - c.v0) / c.py, u, v));
    }
    let (x, y) = cams.estimated.pixel_to_meter_exact(u, v)?;
    Ok((x, y, u, v))
}

/// A line feature as the camera measures it ([`contour::measure_line`])
/// when noise or a coarse calibration applies; the exact one otherwise.
/// The plane of the interaction matrix stays the true one.
pub(super) fn measured_line(
    cams: &Cameras,
    exact: LineFeature,
    noise: &mut Option<(f64, &mut Lcg)>,
) -> Result<LineFeature> {
    if !contour::applies(cams, noise) {
        return Ok(exact);
    }
    LineFeature::from_image_line(contour::measure_line(cams, exact.image_line(), noise)?, exact.plane)
}

/// An ellipse feature as the camera measures it
/// ([`contour::measure_ellipse`]) when noise or a coarse calibration
/// applies; the exact one otherwise.
fn measured_ellipse(
    cams: &Cameras,
    exact: EllipseFeature,
    noise: &mut Option<(f64, &mut Lcg)>,
) -> Result<EllipseFeature> {
    if !contour::applies(cams, noise) {
        return Ok(exact);
    }
    EllipseFeature::from_ellipse(&contour::measure_ellipse(cams, &exact.ellipse(), noise)?, exact.plane)
}

/// The points a point-like feature uses: all of them, or the one `point`
/// names.
fn chosen(points: &[Point3<f64>], point: Option<usize>) -> Result<&[Point3<f64>]> {
    match point {
        None => Ok(points),
        Some(i) => points.get(i..=i).ok_or_else(|| Error::InvalidParameter {
            what: "point feature",
            reason: "point index out of range".into(),
        }),
    }
}

pub(super) fn depth_for(spec: DepthSpec, current: f64, desired: f64) -> f64 {
    match spec {
        DepthSpec::Current => current,
        DepthSpec::Desired => desired,
        DepthSpec::Constant(z) => z,
    }
}

impl CompiledFeature {
    /// Prepares a feature; moment features compute their normalisation
    /// `(a*, Z*)` from the desired view.
    pub fn new(spec: &FeatureSpec, geometry: &[Geometry], cams: &Cameras, desired_c_m_o: &[Pose]) -> Result<Self> {
        let mut compiled =
            Self { spec: spec.clone(), selection: selection(spec), moments: None, rig: None, signature: None };
        if let (FeatureFamily::MultiCameraPoint { rig, point, .. }, Some(Geometry::Points(points))) =
            (&spec.family, geometry.get(spec.target))
        {
            compiled.rig = Some(Box::new(Rig::new(rig, chosen(points, *point)?.len())?));
        }
        if let (FeatureFamily::PolarSignature { harmonics, samples }, Some(Geometry::Polygon(p))) =
            (&spec.family, geometry.get(spec.target))
        {
            compiled.signature = Some(Box::new(SignatureBuffers::new(p, *harmonics, *samples)?));
        }
        if let FeatureFamily::Moments { invariants } = spec.family {
            let (shape, kind) = match &geometry[spec.target] {
                Geometry::Polygon(p) => (p.clone(), MomentKind::Region),
                Geometry::Points(p) => (PlanarPolygon::new(p.clone())?, MomentKind::Discrete),
                _ => {
                    return Err(Error::InvalidParameter {
                        what: "moments feature",
                        reason: "needs a polygon or a points target".into(),
                    });
                }
            };
            let mut b = MomentBuffers {
                shape,
                kind,
                polygon: ImagePolygon { vertices: Vec::with_capacity(16), plane: InverseDepthPlane::default() },
                vertices: Vec::with_capacity(16),
                moments: Moments::new(invariants.choice().required_order())?,
                normalization: MomentNormalization::new(1.0, 1.0)?,
                choice: invariants.choice(),
            };
            Self::fill_moments(&mut b, cams, &desired_c_m_o[spec.target], &mut None, None)?;
            b.normalization = MomentNormalization::from_desired(&b.moments, &b.polygon.plane)?;
            // A shape whose features are undefined (a square or a disc has no
            // principal axis, so no α) fails here, before the run.
            SixMomentFeatures::from_moments(&b.moments, &b.polygon.plane, &b.normalization, b.choice)?;
            compiled.moments = Some(Box::new(b));
        }
        Ok(compiled)
    }

    /// Measures the moments seen from `c_m_o`: the plane from the true
    /// pose, the moments from the measured (noisy, coarsely calibrated)
    /// image points, or from the frame (`image`: the measurements and the
    /// target's index) with the camera in the loop.
    fn fill_moments(
        b: &mut MomentBuffers,
        cams: &Cameras,
        c_m_o: &Pose,
        noise: &mut Option<(f64, &mut Lcg)>,
        image: Option<(&ImageMeasurements, usize)>,
    ) -> Result<()> {
        b.shape.project_into(c_m_o, &mut b.polygon)?;
        if let Some((m, t)) = image
            && let Some((mt, region)) = &m.moments
            && *mt == t
        {
            return region.fill_core(&mut b.moments).map_err(|e| match e {
                vservo_image::ImageError::Core(e) => e,
                e => Error::InvalidParameter { what: "image moments", reason: e.to_string() },
            });
        }
        let dots = image.and_then(|(m, t)| m.dots.get(t)).filter(|d| !d.is_empty());
        b.vertices.clear();
        for (k, o_p) in b.shape.vertices().iter().enumerate() {
            let (x, y, _, _) = match dots.and_then(|d| d.get(k)) {
                Some(&(u, v)) => pixel_point(cams, u, v)?,
                None => image_point(cams, &c_m_o.transform_point(o_p), noise)?,
            };
            b.vertices.push(Point2::new(x, y));
        }
        match b.kind {
            MomentKind::Region => b.moments.fill_region(&b.vertices),
            MomentKind::Discrete => b.moments.fill_points(&b.vertices),
        }
    }

    /// Measures the feature in the current and desired views and pushes
    /// every instance (one per point, segment, line...) into `task`. 3D
    /// features (translation, θu, 3D point, depth) use `current.pose` and
    /// the desired pose.
    pub fn push(
        &mut self,
        task: &mut Task,
        geometry: &[Geometry],
        cams: &Cameras,
        current: &mut View<'_>,
        desired: &mut View<'_>,
    ) -> Result<()> {
        let t = self.spec.target;
        let sel = self.selection;
        let (c_m_o, cd_m_oi) = (current.c_m_o[t], desired.c_m_o[t]);
        // The pose of the 3D features (estimated or true); the desired view
        // is the desired pose.
        let c_m_o3 = current.pose[t];
        let depth = self.spec.family.depth();
        let unified = UnifiedCamera { xi: cams.xi, intrinsics: cams.estimated };
        match (&geometry[t], &self.spec.family) {
            (
                Geometry::Points(points),
                family @ (FeatureFamily::Point { point, .. }
                | FeatureFamily::PixelPoint { point, .. }
                | FeatureFamily::Polar { point, .. }),
            ) => {
                let base = point.unwrap_or(0);
                for (k, p) in chosen(points, *point)?.iter().enumerate() {
                    let c_p = c_m_o.transform_point(p);
                    let cd_p = cd_m_oi.transform_point(p);
                    let (x, y, u, v) = current.point(cams, t, base + k, &c_p)?;
                    let (xd, yd, ud, vd) = desired.point(cams, t, base + k, &cd_p)?;
                    if cams.xi != 0.0 {
                        let (rho, rho_d) = (c_p.coords.norm(), cd_p.coords.norm());
                        let s = OmniPointFeature::from_pixel(u, v, &unified, depth_for(depth, rho, rho_d))?;
                        let sd = OmniPointFeature::from_pixel(ud, vd, &unified, rho_d)?;
                        task.push(&s, &sd, sel)?;
                        continue;
                    }
                    let z = depth_for(depth, c_p.z, cd_p.z);
                    match family {
                        FeatureFamily::Point { .. } => {
                            task.push(&PointFeature::new(x, y, z)?, &PointFeature::new(xd, yd, cd_p.z)?, sel)?
                        }
                        FeatureFamily::PixelPoint { .. } => task.push(
                            &PixelPointFeature::from_pixel(u, v, &cams.estimated, z)?,
                            &PixelPointFeature::from_pixel(ud, vd, &cams.estimated, cd_p.z)?,
                            sel,
                        )?,
                        _ => task.push(
                            &PolarPointFeature::from_cartesian(x, y, z)?,
                            &PolarPointFeature::from_cartesian(xd, yd, cd_p.z)?,
                            sel,
                        )?,
                    }
                }
            }
            (Geometry::Points(_), FeatureFamily::PointLineDistance { point, line_target, line, .. }) => {
                push_point_line_distance(
                    task,
                    sel,
                    geometry,
                    cams,
                    (current, desired),
                    (t, *point, depth),
                    (*line_target, *line),
                )?
            }
            (Geometry::Points(points), FeatureFamily::MultiCameraPoint { point, .. }) => {
                let rig = self.rig.as_deref_mut().ok_or_else(|| Error::InvalidParameter {
                    what: "multi-camera point",
                    reason: "not prepared".into(),
                })?;
                let first = point.unwrap_or(0);
                rig.push(task, sel, cams, (current, desired), (t, chosen(points, *point)?, first), depth)?
            }
            (Geometry::Lines(lines), FeatureFamily::LineAngle { lines: pair }) => {
                push_line_angle(task, sel, cams, (current, desired), (t, lines), *pair)?
            }
            (Geometry::Points(points), FeatureFamily::Point3d { point }) => {
                for p in chosen(points, *point)? {
                    task.push(
                        &Point3dFeature::new(c_m_o3.transform_point(p))?,
                        &Point3dFeature::new(cd_m_oi.transform_point(p))?,
                        sel,
                    )?;
                }
            }
            (Geometry::Points(points), FeatureFamily::Depth { point }) => {
                let p = points.get(*point).ok_or_else(|| Error::InvalidParameter {
                    what: "depth feature",
                    reason: "point index out of range".into(),
                })?;
                let (c_p, cd_p) = (c_m_o.transform_point(p), cd_m_oi.transform_point(p));
                let (x, y, _, _) = current.point(cams, t, *point, &c_p)?;
                let (xd, yd, _, _) = desired.point(cams, t, *point, &cd_p)?;
                // log(Z/Z*) needs the ratio (true, or from the estimated
                // pose), so `depth` does not apply.
                let z = c_m_o3.transform_point(p).z;
                let s = DepthFeature::new(x, y, z, cd_p.z)?;
                task.push(&s, &DepthFeature::new(xd, yd, cd_p.z, cd_p.z)?, sel)?;
            }
            (Geometry::Segments(segments), FeatureFamily::Segment { param, .. }) => {
                let kind = match param {
                    SegmentParamSpec::CentreLengthAngle => SegmentParametrization::CentreLengthAngle,
                    SegmentParamSpec::Normalized => SegmentParametrization::Normalized,
                };
                for seg in segments {
                    let (c1, c2) = (c_m_o.transform_point(&seg.p1), c_m_o.transform_point(&seg.p2));
                    let (d1, d2) = (cd_m_oi.transform_point(&seg.p1), cd_m_oi.transform_point(&seg.p2));
                    let (x1, y1, _, _) = image_point(cams, &c1, &mut current.noise)?;
                    let (x2, y2, _, _) = image_point(cams, &c2, &mut current.noise)?;
                    let (xd1, yd1, _, _) = image_point(cams, &d1, &mut desired.noise)?;
                    let (xd2, yd2, _, _) = image_point(cams, &d2, &mut desired.noise)?;
                    let s = SegmentFeature::from_endpoints(
                        kind,
                        [x1, y1],
                        [x2, y2],
                        depth_for(depth, c1.z, d1.z),
                        depth_for(depth, c2.z, d2.z),
                    )?;
                    let sd = SegmentFeature::from_endpoints(kind, [xd1, yd1], [xd2, yd2], d1.z, d2.z)?;
                    task.push(&s, &sd, sel)?;
                }
            }
            (Geometry::Lines(lines), FeatureFamily::Line {}) => {
                for l in lines {
                    let s = measured_line(cams, LineFeature::from_line3(&c_m_o, l)?, &mut current.noise)?;
                    let sd = measured_line(cams, LineFeature::from_line3(&cd_m_oi, l)?, &mut desired.noise)?;
                    task.push(&s, &sd, sel)?;
                }
            }
            (Geometry::Lines(lines), FeatureFamily::VanishingPoint { form, lines: [a, b] }) => {
                let (Some(l1), Some(l2)) = (lines.get(*a), lines.get(*b)) else {
                    return Err(Error::InvalidParameter {
                        what: "vanishing point",
                        reason: "line index out of range".into(),
                    });
                };
                let view = |pose: &Pose, noise: &mut Option<(f64, &mut Lcg)>| -> Result<VanishingPointFeature> {
                    let m1 = measured_line(cams, LineFeature::from_line3(pose, l1)?, noise)?;
                    let m2 = measured_line(cams, LineFeature::from_line3(pose, l2)?, noise)?;
                    VanishingPointFeature::from_lines(m1, m2, *form)
                };
                let s = view(&c_m_o, &mut current.noise)?;
                let sd = view(&cd_m_oi, &mut desired.noise)?;
                task.push(&s, &sd, sel)?;
            }
            (Geometry::Circle(c), FeatureFamily::Ellipse {}) => {
                let s = measured_ellipse(cams, EllipseFeature::from_circle(&c_m_o, c)?, &mut current.noise)?;
                let sd = measured_ellipse(cams, EllipseFeature::from_circle(&cd_m_oi, c)?, &mut desired.noise)?;
                task.push(&s, &sd, sel)?
            }
            (Geometry::Sphere(sp), FeatureFamily::Ellipse {}) => {
                let s = measured_ellipse(cams, EllipseFeature::from_sphere(&c_m_o, sp)?, &mut current.noise)?;
                let sd = measured_ellipse(cams, EllipseFeature::from_sphere(&cd_m_oi, sp)?, &mut desired.noise)?;
                task.push(&s, &sd, sel)?
            }
            (Geometry::Sphere(s), FeatureFamily::Sphere {}) => {
                let view = |pose: &Pose, noise: &mut Option<(f64, &mut Lcg)>| -> Result<SphereFeature> {
                    let exact = SphereFeature::from_sphere(pose, s)?;
                    if contour::applies(cams, noise) { contour::measure_sphere(cams, &exact, noise) } else { Ok(exact) }
                };
                let sf = view(&c_m_o, &mut current.noise)?;
                task.push(&sf, &view(&cd_m_oi, &mut desired.noise)?, sel)?
            }
            (Geometry::Cylinder(c), FeatureFamily::Cylinder {}) => {
                let view = |pose: &Pose, noise: &mut Option<(f64, &mut Lcg)>| -> Result<CylinderFeature> {
                    let exact = CylinderFeature::from_cylinder(pose, c)?;
                    if contour::applies(cams, noise) {
                        contour::measure_cylinder(cams, &exact, noise)
                    } else {
                        Ok(exact)
                    }
                };
                let sf = view(&c_m_o, &mut current.noise)?;
                task.push(&sf, &view(&cd_m_oi, &mut desired.noise)?, sel)?
            }
            (Geometry::Polygon(_) | Geometry::Points(_), FeatureFamily::Moments { .. }) => {
                let b = self.moments.as_deref_mut().ok_or_else(|| Error::InvalidParameter {
                    what: "moments feature",
                    reason: "not prepared".into(),
                })?;
                Self::fill_moments(b, cams, &c_m_o, &mut current.noise, current.image.map(|m| (m, t)))?;
                let s = SixMomentFeatures::from_moments(&b.moments, &b.polygon.plane, &b.normalization, b.choice)?;
                Self::fill_moments(b, cams, &cd_m_oi, &mut desired.noise, desired.image.map(|m| (m, t)))?;
                let sd = SixMomentFeatures::from_moments(&b.moments, &b.polygon.plane, &b.normalization, b.choice)?;
                task.push(&s, &sd, sel)?;
            }
            (Geometry::Polygon(_), FeatureFamily::PolarSignature { .. }) => {
                let b = self.signature.as_deref_mut().ok_or_else(|| Error::InvalidParameter {
                    what: "polar signature",
                    reason: "not prepared".into(),
                })?;
                b.push(task, sel, cams, (current, desired), t)?;
            }
            (_, FeatureFamily::Translation { translation }) => {
                let kind = match translation {
                    TranslationSpec::CdTc => TranslationKind::CdTc,
                    TranslationSpec::CTcd => TranslationKind::CTcd,
                    TranslationSpec::CTo => TranslationKind::CTo,
                };
                let s = TranslationFeature::from_poses(kind, &c_m_o3, &cd_m_oi)?;
                let sd = TranslationFeature::from_poses(kind, &cd_m_oi, &cd_m_oi)?;
                task.push(&s, &sd, sel)?;
            }
            (_, FeatureFamily::ThetaU { rotation }) => {
                let kind = match rotation {
                    RotationSpec::CdRc => ThetaUKind::CdRc,
                    RotationSpec::CRcd => ThetaUKind::CRcd,
                };
                let s = ThetaUFeature::from_poses(kind, &c_m_o3, &cd_m_oi)?;
                let sd = ThetaUFeature::from_poses(kind, &cd_m_oi, &cd_m_oi)?;
                task.push(&s, &sd, sel)?;
            }
            _ => {
                return Err(Error::InvalidParameter {
                    what: "feature",
                    reason: "this feature kind cannot be measured on this target kind".into(),
                });
            }
        }
        Ok(())
    }
}
