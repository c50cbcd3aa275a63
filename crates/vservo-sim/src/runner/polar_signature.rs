//! Measuring the polar signature of a polygon target (`kind =
//! "polar-signature"`): the vertices' image points go through the same
//! camera path as every point (true projection, pixel noise, the estimated
//! intrinsics), the signature is computed on the measured contour, and its
//! interaction matrix uses the plane of the true pose.

use super::measure::{View, image_point};
use super::world::Cameras;
use nalgebra::Point2;
use vservo_core::{
    Pose, Result,
    control::{Selection, Task},
    feature::PolarSignatureFeature,
    primitive::{ImagePolygon, InverseDepthPlane, PlanarPolygon},
    testing::Lcg,
};

/// Reused buffers of one polar-signature feature.
#[derive(Debug, Clone)]
pub(super) struct SignatureBuffers {
    shape: PlanarPolygon,
    polygon: ImagePolygon,
    vertices: Vec<Point2<f64>>,
    current: PolarSignatureFeature,
    desired: PolarSignatureFeature,
}

impl SignatureBuffers {
    /// Buffers for `shape` with `K` harmonics and `N` directions.
    pub(super) fn new(shape: &PlanarPolygon, harmonics: usize, samples: usize) -> Result<Self> {
        Ok(Self {
            shape: shape.clone(),
            polygon: ImagePolygon {
                vertices: Vec::with_capacity(shape.vertices().len()),
                plane: InverseDepthPlane::default(),
            },
            vertices: Vec::with_capacity(shape.vertices().len()),
            current: PolarSignatureFeature::new(harmonics, samples)?,
            desired: PolarSignatureFeature::new(harmonics, samples)?,
        })
    }

    /// Measures the signature seen from `c_m_o` into `current` (or
    /// `desired`): the measured vertices, the plane of the true pose.
    fn fill(&mut self, cams: &Cameras, c_m_o: &Pose, noise: &mut Option<(f64, &mut Lcg)>, desired: bool) -> Result<()> {
        self.shape.project_into(c_m_o, &mut self.polygon)?;
        self.vertices.clear();
        for o_p in self.shape.vertices() {
            let (x, y, _, _) = image_point(cams, &c_m_o.transform_point(o_p), noise)?;
            self.vertices.push(Point2::new(x, y));
        }
        let feature = if desired { &mut self.desired } else { &mut self.current };
        feature.fill(&self.vertices, &self.polygon.plane)
    }

    /// Measures the current and desired signatures of target `t` and
    /// pushes them into `task`.
    pub(super) fn push(
        &mut self,
        task: &mut Task,
        sel: Selection,
        cams: &Cameras,
        (current, desired): (&mut View<'_>, &mut View<'_>),
        t: usize,
    ) -> Result<()> {
        self.fill(cams, &current.c_m_o[t], &mut current.noise, false)?;
        self.fill(cams, &desired.c_m_o[t], &mut desired.noise, true)?;
        task.push(&self.current, &self.desired, sel)
    }
}
