//! Building the simulated world of a scenario: cameras, robot, targets.

use crate::{
    EyeToHand, FreeCamera, Motion, PanTilt, Robot, SerialArm, SimError, Target, Unicycle, VelocityFrame,
    scenario::{self, ArmSpec, CameraModelKind, MotionSpec, RobotSpec, Scenario, TargetShape, TargetSpec},
};
use nalgebra::{Point3, Vector3};
use vservo_core::{
    Pose, Screw,
    camera::{ImageSize, PinholeCamera, UnifiedCamera},
    primitive::{Circle3, Cylinder, Line3, PlanarPolygon, Segment3, Sphere},
};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// The geometry of one target, in its own frame.
#[derive(Debug, Clone)]
pub enum Geometry {
    /// 3D points.
    Points(Vec<Point3<f64>>),
    /// Segments.
    Segments(Vec<Segment3>),
    /// Straight lines.
    Lines(Vec<Line3>),
    /// A circle.
    Circle(Circle3),
    /// A sphere.
    Sphere(Sphere),
    /// A cylinder.
    Cylinder(Cylinder),
    /// A planar polygon (its vertices are also image points).
    Polygon(PlanarPolygon),
}

impl Geometry {
    /// The points of the target that are tracked in the image (points,
    /// segment endpoints, polygon vertices, circle and sphere centres).
    pub fn image_points(&self) -> Vec<Point3<f64>> {
        match self {
            Geometry::Points(p) => p.clone(),
            Geometry::Segments(s) => s.iter().flat_map(|s| [s.p1, s.p2]).collect(),
            Geometry::Polygon(p) => p.vertices().to_vec(),
            Geometry::Circle(c) => vec![c.center],
            Geometry::Sphere(s) => vec![s.center],
            Geometry::Lines(_) | Geometry::Cylinder(_) => Vec::new(),
        }
    }
}

fn point(p: [f64; 3]) -> Point3<f64> {
    Point3::from(p)
}

fn vector(p: [f64; 3]) -> Vector3<f64> {
    Vector3::from(p)
}

/// Builds a target's geometry (the scenario has been validated).
pub fn geometry(t: &TargetSpec) -> Result<Geometry, SimError> {
    Ok(match &t.shape {
        TargetShape::Points { points } => Geometry::Points(points.iter().copied().map(point).collect()),
        TargetShape::Polygon { points } => {
            Geometry::Polygon(PlanarPolygon::new(points.iter().copied().map(point).collect())?)
        }
        TargetShape::Segments { segments } => Geometry::Segments(
            segments.iter().map(|[a, b]| Segment3::new(point(*a), point(*b))).collect::<Result<Vec<_>, _>>()?,
        ),
        TargetShape::Lines { lines } => Geometry::Lines(
            lines
                .iter()
                .map(|l| Line3::from_point_direction(&point(l.point), &vector(l.direction)))
                .collect::<Result<Vec<_>, _>>()?,
        ),
        TargetShape::Circle { center, normal, radius } => {
            Geometry::Circle(Circle3::new(point(*center), vector(*normal), *radius)?)
        }
        TargetShape::Sphere { center, radius } => Geometry::Sphere(Sphere::new(point(*center), *radius)?),
        TargetShape::Cylinder { center, direction, radius } => {
            Geometry::Cylinder(Cylinder::new(point(*center), vector(*direction), *radius)?)
        }
    })
}

/// The true camera and the one the controller believes (they differ under
/// coarse calibration), plus the image size.
#[derive(Debug, Clone, Copy)]
pub struct Cameras {
    /// True intrinsics (projection of the simulated world).
    pub truth: PinholeCamera,
    /// Intrinsics the controller uses to turn pixels into metres.
    pub estimated: PinholeCamera,
    /// Mirror parameter ξ of the unified model (0 for a pinhole).
    pub xi: f64,
    /// Image size; `None` for an unbounded image (`width = "unbounded"`).
    pub image: Option<ImageSize>,
}

impl Cameras {
    /// From the scenario's `[camera]` and `[noise] estimated_camera`.
    pub fn new(s: &Scenario) -> Result<Self, SimError> {
        let c = &s.camera;
        let truth = PinholeCamera::new(c.px, c.py, c.u0, c.v0)?.with_distortion(c.kud, c.kdu)?;
        let estimated = match &s.noise.estimated_camera {
            Some(e) => PinholeCamera::new(e.px, e.py, e.u0, e.v0)?.with_distortion(c.kud, c.kdu)?,
            None => truth,
        };
        let xi = if c.model == CameraModelKind::Unified { c.xi } else { 0.0 };
        if xi != 0.0 {
            UnifiedCamera::new(xi, truth)?;
        }
        Ok(Self { truth, estimated, xi, image: c.image_size() })
    }

    /// `true` when the pixel `(u, v)` is on the sensor (always, for an
    /// unbounded image, unless `u` or `v` is not finite).
    pub fn in_image(&self, u: f64, v: f64) -> bool {
        match &self.image {
            Some(size) => size.contains(u, v),
            None => u.is_finite() && v.is_finite(),
        }
    }

    /// True pixel coordinates of a camera-frame point (unified model when
    /// `xi > 0`).
    pub fn project(&self, c_p: &Point3<f64>) -> vservo_core::Result<(f64, f64)> {
        if self.xi == 0.0 {
            self.truth.project(c_p)
        } else {
            UnifiedCamera { xi: self.xi, intrinsics: self.truth }.project(c_p)
        }
    }
}

/// The robot of the scenario, placed so that the camera sees target 0 at
/// the initial pose `c_m_o`; returns it with the initial `f_m_o` of
/// target 0 (for eye-to-hand, the object is carried and the camera is
/// placed instead).
pub fn robot(s: &Scenario, c_m_o: &Pose) -> Result<(Box<dyn Robot + Send>, Pose), SimError> {
    let arm = |model: &ArmSpec, q0: &[f64], speeds: &Option<Vec<f64>>| -> Result<SerialArm, SimError> {
        model.build_at(q0, speeds.as_deref())
    };
    Ok(match &s.robot {
        RobotSpec::FreeCamera { max_linear_speed, max_angular_speed_deg, .. } => {
            let cam = FreeCamera::new(Pose::identity())?
                .with_velocity_limits(
                    max_linear_speed.unwrap_or(f64::INFINITY),
                    max_angular_speed_deg.map_or(f64::INFINITY, |w| w * DEG),
                )?
                .with_saturation_rule(s.control.saturation.rule());
            (Box::new(cam), *c_m_o)
        }
        RobotSpec::PanTilt { q0_deg, max_joint_speed_deg } => {
            let mut head = PanTilt::new();
            if let Some(m) = max_joint_speed_deg {
                head = head.with_max_velocities([m[0] * DEG, m[1] * DEG])?;
            }
            head.set_joint_positions(&[q0_deg[0] * DEG, q0_deg[1] * DEG])?;
            let f_m_o = head.f_m_c() * *c_m_o;
            (Box::new(head), f_m_o)
        }
        RobotSpec::Arm { model, q0_deg, e_m_c, max_joint_speed_deg, .. } => {
            let mut a = arm(model, q0_deg, max_joint_speed_deg)?;
            if let Some(p) = e_m_c {
                a = a.with_camera(scenario_pose(p))?;
            }
            let f_m_o = a.f_m_c() * *c_m_o;
            (Box::new(a), f_m_o)
        }
        RobotSpec::EyeToHand { model, q0_deg, e_m_o, max_joint_speed_deg, f_m_c, .. } => {
            let a = arm(model, q0_deg, max_joint_speed_deg)?;
            let e_m_o = e_m_o.as_ref().map(scenario_pose).unwrap_or_default();
            let f_m_o = a.f_m_e() * e_m_o;
            // The camera where the key puts it, else where it sees target
            // 0 at the initial pose.
            let f_m_c = match f_m_c {
                Some(p) => scenario_pose(p),
                None => f_m_o * c_m_o.inverse(),
            };
            (Box::new(EyeToHand::new(a, f_m_c, e_m_o)?), f_m_o)
        }
        RobotSpec::Unicycle { pan, pan0_deg, e_m_c, integration, max_speed } => {
            let mut u = Unicycle::new().with_integration(match integration {
                scenario::BaseIntegrationSpec::Exact => crate::robot::BaseIntegration::Exact,
                scenario::BaseIntegrationSpec::Euler => crate::robot::BaseIntegration::Euler,
            });
            if let Some(p) = e_m_c {
                u = u.with_camera(scenario_pose(p))?;
            }
            if let Some(m) = max_speed {
                let third = m.get(2).map_or(f64::INFINITY, |w| w * DEG);
                u = u.with_max_velocities([m[0], m[1] * DEG, third])?;
            }
            if *pan {
                u.set_joint_positions(&[0.0, 0.0, 0.0, pan0_deg * DEG])?;
            } else {
                u = u.without_pan();
            }
            let f_m_o = u.f_m_c() * *c_m_o;
            (Box::new(u), f_m_o)
        }
    })
}

/// The arm the controller believes when `[robot] estimated_e_m_c` differs
/// from the true hand-eye transform: the same arm with the estimated
/// camera, whose camera Jacobian the law uses (`None` otherwise).
///
/// With `[robot] kind = "eye-to-hand"` and `estimated_f_m_c`, the same arm
/// watched by a camera believed at `estimated_f_m_c` (the carried object's
/// `e_m_o` does not enter `c_J`).
pub fn controller_arm(s: &Scenario) -> Result<Option<Box<dyn Robot + Send>>, SimError> {
    match &s.robot {
        RobotSpec::Arm { model, estimated_e_m_c: Some(p), .. } => {
            Ok(Some(Box::new(model.build()?.with_camera(scenario_pose(p))?)))
        }
        RobotSpec::EyeToHand { model, e_m_o, estimated_f_m_c: Some(p), .. } => {
            let e_m_o = e_m_o.as_ref().map(scenario_pose).unwrap_or_default();
            Ok(Some(Box::new(EyeToHand::new(model.build()?, scenario_pose(p), e_m_o)?)))
        }
        _ => Ok(None),
    }
}

/// A pose from its scenario form.
pub fn scenario_pose(p: &scenario::PoseSpec) -> Pose {
    crate::scenario::validate_pose(p)
}

/// The motion of target `t` whose initial pose is `f_m_o`.
pub fn target(t: &TargetSpec, f_m_o: Pose) -> Result<Target, SimError> {
    let motion = match &t.motion {
        None => Motion::Static,
        Some(MotionSpec::ConstantVelocity { linear, angular_deg }) => Motion::ConstantVelocity {
            velocity: Screw::new(
                linear[0],
                linear[1],
                linear[2],
                angular_deg[0] * DEG,
                angular_deg[1] * DEG,
                angular_deg[2] * DEG,
            ),
            frame: VelocityFrame::World,
        },
        Some(MotionSpec::Orbit { center, axis, rate_deg }) => {
            // A rotation about a fixed axis is a constant screw: in the world
            // frame at its origin it is (c × ω, ω); the target's body screw
            // o_V_f · (c × ω, ω) is then constant too, and
            // f_m_o(0) exp(body t) = exp(world t) f_m_o(0).
            let w = vector(*axis).normalize() * (rate_deg * DEG);
            let v = vector(*center).cross(&w);
            let world = Screw::new(v.x, v.y, v.z, w.x, w.y, w.z);
            Motion::ConstantVelocity {
                velocity: vservo_core::geometry::velocity_twist(&f_m_o.inverse()) * world,
                frame: VelocityFrame::Object,
            }
        }
        Some(MotionSpec::Sinusoidal { axis, amplitude, frequency }) => Motion::Sinusoidal {
            kind: crate::SinusoidKind::Translation,
            axis: vector(*axis),
            amplitude: *amplitude,
            frequency: *frequency,
            phase: 0.0,
        },
    };
    Target::new(f_m_o, motion)
}
