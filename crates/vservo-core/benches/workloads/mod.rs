//! Workloads shared by `benches/control.rs`, `benches/features.rs` (timed
//! by criterion) and `examples/ibvs_loop.rs` (repeated for
//! instruction-count profiles), so that all measure the same code.

use nalgebra::{Point3, Vector3};
use std::hint::black_box;
use vservo_core::{
    Pose, Screw, ThetaU,
    control::{Selection, Servo, Task},
    feature::{InvariantChoice, MomentKind, MomentNormalization, Moments, SixMomentFeatures},
    primitive::{ImagePolygon, InverseDepthPlane, PlanarPolygon},
};

/// The `control/6 moments (features + task + law)` workload: a 0.3 x 0.2 m
/// rectangle seen from a general pose, its six region-moment features
/// (symmetric invariants) against the view from 0.5 m, and the law.
pub struct MomentsWorkload {
    c_m_o: Pose,
    rectangle: PlanarPolygon,
    norm: MomentNormalization,
    desired: SixMomentFeatures,
    image: ImagePolygon,
    moments: Moments,
    /// The task after the last [`step`](Self::step).
    pub task: Task,
    /// The law.
    pub servo: Servo,
}

impl MomentsWorkload {
    /// Builds the rectangle, the normalisation and the desired features.
    pub fn new() -> Self {
        let c_m_o = Pose::new(Vector3::new(0.05, -0.03, 0.9), ThetaU::from_degrees(8.0, -6.0, 30.0));
        let cd_m_o = Pose::from_translation(Vector3::new(0.0, 0.0, 0.5));
        let rectangle = PlanarPolygon::new(vec![
            Point3::new(-0.15, -0.1, 0.0),
            Point3::new(0.15, -0.1, 0.0),
            Point3::new(0.15, 0.1, 0.0),
            Point3::new(-0.15, 0.1, 0.0),
        ])
        .expect("valid polygon");
        let kind = MomentKind::Region;
        let norm = MomentNormalization::from_desired_polygon(&cd_m_o, &rectangle, kind).expect("valid");
        let desired = SixMomentFeatures::from_polygon(&cd_m_o, &rectangle, kind, &norm, InvariantChoice::Symmetric)
            .expect("defined");
        Self {
            c_m_o,
            rectangle,
            norm,
            desired,
            image: ImagePolygon { vertices: Vec::with_capacity(8), plane: InverseDepthPlane::default() },
            moments: Moments::new(vservo_core::feature::SIX_FEATURES_ORDER).expect("valid order"),
            task: Task::with_capacity(6),
            servo: Servo::builder().lambda(0.5).build().expect("valid"),
        }
    }

    /// The measurement of one iteration: projection, moments (Green's
    /// theorem), the six features and their `L` (`benches/features.rs`).
    pub fn measure(&mut self) -> SixMomentFeatures {
        self.rectangle.project_into(black_box(&self.c_m_o), &mut self.image).expect("visible");
        self.moments.fill_region(&self.image.vertices).expect("non-degenerate");
        SixMomentFeatures::from_moments(&self.moments, &self.image.plane, &self.norm, InvariantChoice::Symmetric)
            .expect("defined")
    }

    /// One iteration: [`measure`](Self::measure), task, law.
    #[allow(dead_code)] // not used by `benches/features.rs`
    pub fn step(&mut self) -> Screw {
        let s = self.measure();
        self.task.clear();
        self.task.push(&s, &self.desired, Selection::all()).expect("finite");
        *self.servo.compute(&self.task).expect("ok").velocity()
    }
}
