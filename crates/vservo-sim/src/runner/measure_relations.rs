//! Measurement of the features relating several primitives or cameras:
//! the distance of a point to a line, the angle between two lines, and a
//! point seen by a rig of cameras.
//!
//! Each is measured like its parts elsewhere (`measure`): image points
//! through the true camera, pixel noise and the estimated intrinsics
//! ([`image_point`]); lines exactly, or sampled and fitted back
//! (`contour`) under noise or a coarse calibration ([`measured_line`]).
//! Every rig camera has the intrinsics of `[camera]` (true and estimated,
//! with the same noise), and sees the world at `ci_m_c · c_m_o`.

use super::{
    measure::{View, depth_for, image_point, measured_line},
    world::{Cameras, Geometry},
};
use crate::scenario::{DepthSpec, PoseSpec};
use nalgebra::Point3;
use vservo_core::{
    Error, Pose, Result,
    control::{Selection, Task},
    feature::{
        LineAngleFeature, LineFeature, MAX_CAMERAS, MultiCameraPointFeature, PointFeature, PointLineDistanceFeature,
    },
    primitive::Line3,
};

fn out_of_range(what: &'static str) -> Error {
    Error::InvalidParameter { what, reason: "index out of range".into() }
}

/// Pushes `d = x cos θ + y sin θ − ρ` of point `point` of the points
/// target `t` to line `line` of the lines target `line_target`, current
/// and desired; the point's depth in `L` follows `depth`.
#[allow(clippy::too_many_arguments)]
pub(super) fn push_point_line_distance(
    task: &mut Task,
    sel: Selection,
    geometry: &[Geometry],
    cams: &Cameras,
    (current, desired): (&mut View<'_>, &mut View<'_>),
    (t, point, depth): (usize, usize, DepthSpec),
    (line_target, line): (usize, usize),
) -> Result<()> {
    let (Some(Geometry::Points(points)), Some(Geometry::Lines(lines))) = (geometry.get(t), geometry.get(line_target))
    else {
        return Err(out_of_range("point-line distance targets"));
    };
    let (p, l) =
        (points.get(point).ok_or_else(|| out_of_range("point"))?, lines.get(line).ok_or_else(|| out_of_range("line"))?);
    let (c_p, cd_p) = (current.c_m_o[t].transform_point(p), desired.c_m_o[t].transform_point(p));
    let (x, y, _, _) = current.point(cams, t, point, &c_p)?;
    let (xd, yd, _, _) = desired.point(cams, t, point, &cd_p)?;
    let s_line = measured_line(cams, LineFeature::from_line3(&current.c_m_o[line_target], l)?, &mut current.noise)?;
    let sd_line = measured_line(cams, LineFeature::from_line3(&desired.c_m_o[line_target], l)?, &mut desired.noise)?;
    let s = PointLineDistanceFeature::new(PointFeature::new(x, y, depth_for(depth, c_p.z, cd_p.z))?, s_line);
    let sd = PointLineDistanceFeature::new(PointFeature::new(xd, yd, cd_p.z)?, sd_line);
    task.push(&s, &sd, sel)
}

/// Pushes the angle `θa − θb` between lines `a` and `b` of the lines
/// target `t`, current and desired.
pub(super) fn push_line_angle(
    task: &mut Task,
    sel: Selection,
    cams: &Cameras,
    (current, desired): (&mut View<'_>, &mut View<'_>),
    (t, lines): (usize, &[Line3]),
    [a, b]: [usize; 2],
) -> Result<()> {
    let (l1, l2) =
        (lines.get(a).ok_or_else(|| out_of_range("line"))?, lines.get(b).ok_or_else(|| out_of_range("line"))?);
    let view = |pose: &Pose, noise: &mut Option<(f64, &mut vservo_core::testing::Lcg)>| -> Result<LineAngleFeature> {
        let m1 = measured_line(cams, LineFeature::from_line3(pose, l1)?, noise)?;
        let m2 = measured_line(cams, LineFeature::from_line3(pose, l2)?, noise)?;
        Ok(LineAngleFeature::new(m1, m2))
    };
    let s = view(&current.c_m_o[t], &mut current.noise)?;
    let sd = view(&desired.c_m_o[t], &mut desired.noise)?;
    task.push(&s, &sd, sel)
}

/// The reused state of a `multi-camera-point` feature: the rig (camera 0
/// the robot's, then the `rig` cameras) and one current and one desired
/// feature per point, re-measured in place.
#[derive(Debug, Clone)]
pub(super) struct Rig {
    ci_m_c: Vec<Pose>,
    current: Vec<MultiCameraPointFeature>,
    desired: Vec<MultiCameraPointFeature>,
}

impl Rig {
    /// The rig of `rig` (validated) for `points` points.
    pub(super) fn new(rig: &[PoseSpec], points: usize) -> Result<Self> {
        let mut ci_m_c = vec![Pose::identity()];
        for p in rig {
            ci_m_c.push(p.to_pose().map_err(|(_, reason)| Error::InvalidParameter { what: "rig pose", reason })?);
        }
        let placeholder = vec![PointFeature { x: 0.0, y: 0.0, z: 1.0 }; ci_m_c.len()];
        let f = MultiCameraPointFeature::new(&placeholder, &ci_m_c)?;
        Ok(Self { ci_m_c, current: vec![f.clone(); points], desired: vec![f; points] })
    }

    /// Measures the points `first..first + n` of target `t` in every
    /// camera and pushes one feature per point, current and desired.
    pub(super) fn push(
        &mut self,
        task: &mut Task,
        sel: Selection,
        cams: &Cameras,
        (current, desired): (&mut View<'_>, &mut View<'_>),
        (t, points, first): (usize, &[Point3<f64>], usize),
        depth: DepthSpec,
    ) -> Result<()> {
        for (k, ((p, s), sd)) in points.iter().zip(&mut self.current).zip(&mut self.desired).enumerate() {
            let (c_p, cd_p) = (current.c_m_o[t].transform_point(p), desired.c_m_o[t].transform_point(p));
            measure_views(cams, &self.ci_m_c, current, (t, first + k), (&c_p, &cd_p), depth, s)?;
            measure_views(cams, &self.ci_m_c, desired, (t, first + k), (&cd_p, &cd_p), DepthSpec::Current, sd)?;
            task.push(&*s, &*sd, sel)?;
        }
        Ok(())
    }
}

/// Measures the point `c_p` (reference camera frame; `cd_p` at the desired
/// pose, for `depth = "desired"`) in every camera of the rig `ci_m_c` and
/// writes the views into `out`: camera 0 through `view` (tracked or
/// projected), the others projected; each through pixel noise and the
/// estimated intrinsics.
///
/// Errors: [`Error::BehindCamera`] when the point is behind a camera,
/// [`Error::Degenerate`] when it is outside a rig camera's image.
pub(super) fn measure_views(
    cams: &Cameras,
    ci_m_c: &[Pose],
    view: &mut View<'_>,
    (t, index): (usize, usize),
    (c_p, cd_p): (&Point3<f64>, &Point3<f64>),
    depth: DepthSpec,
    out: &mut MultiCameraPointFeature,
) -> Result<()> {
    let mut views = [PointFeature { x: 0.0, y: 0.0, z: 1.0 }; MAX_CAMERAS];
    for (i, (m, slot)) in ci_m_c.iter().zip(&mut views).enumerate() {
        let (ci_p, cdi_p) = (m.transform_point(c_p), m.transform_point(cd_p));
        let (x, y, u, v) =
            if i == 0 { view.point(cams, t, index, &ci_p)? } else { image_point(cams, &ci_p, &mut view.noise)? };
        if i > 0 && !cams.in_image(u, v) {
            return Err(Error::Degenerate(format!("point {index} of target {t} left the image of rig camera {i}")));
        }
        *slot = PointFeature::new(x, y, depth_for(depth, ci_p.z, cdi_p.z))?;
    }
    out.set_views(&views[..ci_m_c.len()])
}

#[cfg(test)]
mod tests {
    //! The interaction matrices as the runner assembles them (pixels
    //! through the camera and back, lines through `measured_line`, the rig
    //! stacked from `ci_m_c`) against the numerical derivative of the same
    //! measurement under camera motion, at 100 configurations each.

    use super::*;
    use nalgebra::DMatrix;
    use vservo_core::{
        ThetaU,
        camera::{ImageSize, PinholeCamera},
        feature::GenericFeature,
        testing::{Lcg, check_interaction, random_points_in_front, random_pose_facing},
    };

    /// An exact camera with a wide image, so sampled points stay inside.
    fn cams() -> Cameras {
        let c = PinholeCamera::new(800.0, 780.0, 2000.0, 2000.0).expect("valid");
        Cameras { truth: c, estimated: c, xi: 0.0, image: Some(ImageSize::new(4000, 4000)) }
    }

    /// What the runner pushes into the task at `c_m_o` (targets in the
    /// frame of target 0), as a generic feature `(s, L)`.
    fn task_feature(
        c_m_o: &Pose,
        o0_m_oi: &[Pose],
        push: &dyn Fn(&mut Task, &mut View<'_>, &mut View<'_>) -> Result<()>,
    ) -> Result<GenericFeature> {
        let poses: Vec<Pose> = o0_m_oi.iter().map(|p| *c_m_o * *p).collect();
        let mut current = View { c_m_o: &poses, pose: &poses, noise: None, image: None };
        let mut desired = View { c_m_o: &poses, pose: &poses, noise: None, image: None };
        let mut task = Task::new();
        push(&mut task, &mut current, &mut desired)?;
        GenericFeature::new(task.values(), DMatrix::from(task.interaction()))
    }

    /// A line of the object frame in front of the camera and away from its
    /// centre at `c_m_o` (distance and depth of its closest point ≥ 0.2 m,
    /// `|ρ| ≤ 1`).
    fn line_in_front(rng: &mut Lcg, c_m_o: &Pose) -> Option<Line3> {
        let line = Line3::from_point_direction(&Point3::from(rng.vector3(0.2)), &rng.vector3(1.0)).ok()?;
        let p0 = line.to_camera(c_m_o).closest_point();
        (p0.coords.norm() >= 0.2 && p0.z >= 0.2 && line.project(c_m_o).ok()?.rho.abs() <= 1.0).then_some(line)
    }

    #[test]
    fn point_line_distance_as_assembled_matches_numerical_derivative_at_100_configurations() {
        let (mut rng, cams, mut done) = (Lcg::new(101), cams(), 0);
        while done < 100 {
            let c_m_o = random_pose_facing(&mut rng, 0.5, 2.0);
            // The line target placed anywhere relative to the point target.
            let o0_m_o1 = Pose::new(rng.vector3(0.1), ThetaU(rng.vector3(0.3)));
            let Some(line) = line_in_front(&mut rng, &(c_m_o * o0_m_o1)) else { continue };
            let p = random_points_in_front(&mut rng, &c_m_o, 1, 0.3)[0];
            let geometry = [Geometry::Points(vec![p]), Geometry::Lines(vec![line])];
            let push = |task: &mut Task, c: &mut View<'_>, d: &mut View<'_>| {
                push_point_line_distance(
                    task,
                    Selection::all(),
                    &geometry,
                    &cams,
                    (c, d),
                    (0, 0, DepthSpec::Current),
                    (1, 0),
                )
            };
            let check = check_interaction(&c_m_o, |m| task_feature(m, &[Pose::identity(), o0_m_o1], &push))
                .expect("measurable");
            assert!(check.agrees(1e-6), "{check}");
            done += 1;
        }
    }

    #[test]
    fn line_angle_as_assembled_matches_numerical_derivative_at_100_configurations() {
        let (mut rng, cams, mut done) = (Lcg::new(102), cams(), 0);
        while done < 100 {
            let c_m_o = random_pose_facing(&mut rng, 0.5, 2.0);
            let (Some(a), Some(b)) = (line_in_front(&mut rng, &c_m_o), line_in_front(&mut rng, &c_m_o)) else {
                continue;
            };
            let lines = [a, b];
            let push = |task: &mut Task, c: &mut View<'_>, d: &mut View<'_>| {
                push_line_angle(task, Selection::all(), &cams, (c, d), (0, &lines), [0, 1])
            };
            let check = check_interaction(&c_m_o, |m| task_feature(m, &[Pose::identity()], &push)).expect("measurable");
            assert!(check.agrees(1e-6), "{check}");
            done += 1;
        }
    }

    /// Rigs of 1 to 3 extra cameras (baseline 0.05–0.3 m, up to 20°): the
    /// stacked `L` of the runner's multi-camera point.
    #[test]
    fn rig_point_as_assembled_matches_numerical_derivative_at_100_configurations() {
        let (mut rng, cams, mut done) = (Lcg::new(103), cams(), 0);
        while done < 100 {
            let specs: Vec<PoseSpec> = (0..1 + done % 3)
                .map(|_| {
                    let t = rng.vector3(1.0).normalize() * rng.range(0.05, 0.3);
                    let tu = rng.vector3(1.0).normalize() * rng.range(0.0, 20.0);
                    PoseSpec::from_translation_tu_deg(t.into(), tu.into())
                })
                .collect();
            let c_m_o = random_pose_facing(&mut rng, 0.8, 2.0);
            let p = random_points_in_front(&mut rng, &c_m_o, 1, 0.3)[0];
            let rig = Rig::new(&specs, 1).expect("valid rig");
            let measure = |m: &Pose| -> Result<MultiCameraPointFeature> {
                let mut f = rig.current[0].clone();
                let mut view = View { c_m_o: &[*m], pose: &[*m], noise: None, image: None };
                let c_p = m.transform_point(&p);
                measure_views(&cams, &rig.ci_m_c, &mut view, (0, 0), (&c_p, &c_p), DepthSpec::Current, &mut f)?;
                Ok(f)
            };
            if measure(&c_m_o).is_err() {
                continue; // behind or outside a rig camera
            }
            let check = check_interaction(&c_m_o, measure).expect("measurable");
            assert!(check.agrees(1e-6), "{} cameras: {check}", specs.len() + 1);
            done += 1;
        }
    }

    #[test]
    fn a_point_outside_a_rig_camera_is_a_typed_error() {
        let cams = Cameras { image: Some(ImageSize::new(640, 480)), ..cams() };
        let rig = Rig::new(&[PoseSpec { t: Some([-0.1, 0.0, 0.0]), ..PoseSpec::default() }], 1).expect("valid");
        let mut f = rig.current[0].clone();
        let id = [Pose::identity()];
        let mut view = View { c_m_o: &id, pose: &id, noise: None, image: None };
        // In front of both cameras, outside camera 1's 640 x 480 image
        // (centred at u0 = 2000).
        let c_p = Point3::new(0.0, 0.0, 1.0);
        let r = measure_views(&cams, &rig.ci_m_c, &mut view, (0, 0), (&c_p, &c_p), DepthSpec::Current, &mut f);
        assert!(matches!(r, Err(Error::Degenerate(_))), "{r:?}");
        let behind = Point3::new(0.0, 0.0, -1.0);
        let r = measure_views(&cams, &rig.ci_m_c, &mut view, (0, 0), (&behind, &behind), DepthSpec::Current, &mut f);
        assert!(matches!(r, Err(Error::BehindCamera { .. })), "{r:?}");
    }
}
