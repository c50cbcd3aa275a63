//! Tests of [`Servo`](super::Servo): the law, its choices and its errors.

use super::*;
use crate::control::{InteractionChoice, Mounting, Saturation};
use crate::{Pose, feature::PointFeature};
use nalgebra::Point3;

/// Regression: a huge gain with speed limits overflowed the norm of the
/// command and the applied velocity became 0 (the camera froze). The
/// saturated screw must be at the limit, in the direction of `−L⁺e`.
#[test]
fn huge_gain_with_speed_limits_moves_at_the_limit() {
    let points = [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]].map(|[x, y]| Point3::new(x, y, 0.0));
    let c_m_o = Pose::from_translation_tu_deg([0.05, -0.05, 0.9], [5.0, -5.0, 20.0]);
    let cd_m_o = Pose::from_translation_tu_deg([0.0, 0.0, 0.75], [0.0; 3]);
    let mut task = Task::with_capacity(8);
    for p in &points {
        let s = PointFeature::from_object_point(&c_m_o, p).expect("visible");
        let s_star = PointFeature::from_object_point(&cd_m_o, p).expect("visible");
        task.push(&s, &s_star, crate::control::Selection::all()).expect("ok");
    }
    let mut unit = Servo::builder().lambda(1.0).build().expect("valid");
    let direction = *unit.compute(&task).expect("ok").velocity();
    for lambda in [1e10, 1e200] {
        let mut servo = Servo::builder().lambda(lambda).saturation(Saturation::screw(0.1, 0.2)).build().expect("ok");
        let out = servo.compute(&task).expect("finite command");
        let v = out.velocity();
        let (lin, ang) = (v.fixed_rows::<3>(0).norm(), v.fixed_rows::<3>(3).norm());
        assert!(out.saturation_scale() > 0.0, "λ = {lambda:e}: frozen");
        assert!((lin - 0.1).abs() < 1e-12 || (ang - 0.2).abs() < 1e-12, "λ = {lambda:e}: {lin} {ang}");
        let cos = v.dot(&direction) / (v.norm() * direction.norm());
        assert!((cos - 1.0).abs() < 1e-12, "λ = {lambda:e}: direction lost ({cos})");
        assert_eq!(out.command(), v.as_slice());
    }
    // The priority stack goes through the same saturation.
    let mut stack = crate::control::PriorityStack::new(crate::control::StackConfig {
        saturation: Some(Saturation::screw(0.1, 0.2)),
        ..Default::default()
    })
    .expect("valid");
    let out = stack.compute(&[crate::control::Level::new(&task).lambda(1e200)]).expect("finite command");
    let v = out.velocity();
    let (lin, ang) = (v.fixed_rows::<3>(0).norm(), v.fixed_rows::<3>(3).norm());
    assert!((lin - 0.1).abs() < 1e-12 || (ang - 0.2).abs() < 1e-12, "stack: {lin} {ang}");
    assert!((v.dot(&direction) / (v.norm() * direction.norm()) - 1.0).abs() < 1e-12, "stack: direction lost");
    // A command that overflows to ∞ is still an error, saturation or not
    // (λ = f64::MAX times a unit command of max-abs entry > 1).
    let mut far = Task::new();
    let p = PointFeature::new(0.1, -0.2, 1.0).expect("valid");
    far.push_values(&p, &[1e3, 1e3], crate::control::Selection::all()).expect("finite");
    let mut servo = Servo::builder().lambda(f64::MAX).saturation(Saturation::screw(0.1, 0.2)).build().expect("ok");
    assert!(matches!(servo.compute(&far), Err(Error::NonFinite { .. })));
}

/// The distinct states that used to be `InvalidParameter { reason }`
/// strings are variants a caller can match.
#[test]
fn control_errors_are_matchable_variants() {
    let p = PointFeature::new(0.1, -0.2, 1.0).expect("valid");
    let mut servo = Servo::builder().interaction(InteractionChoice::Desired).build().expect("valid");
    let mut task = Task::new();
    assert_eq!(servo.compute(&task).err(), Some(Error::EmptyTask));
    task.push_values(&p, &[0.0, 0.0], crate::control::Selection::all()).expect("ok");
    assert_eq!(servo.compute(&task).err(), Some(Error::DesiredInteractionUnknown));
    let mut mean = Servo::builder().interaction(InteractionChoice::Mean).build().expect("valid");
    assert_eq!(mean.compute(&task).err(), Some(Error::DesiredInteractionUnknown));
    let mut supplied = Servo::builder().interaction(InteractionChoice::Supplied).build().expect("valid");
    assert_eq!(supplied.compute(&task).err(), Some(Error::SuppliedInteractionMissing));
    let mut robot = Servo::builder().mounting(Mounting::EyeToHand).build().expect("valid");
    assert_eq!(robot.compute(&task).err(), Some(Error::RobotJacobianNotSet));
    let mut free = Servo::builder().build().expect("valid");
    assert_eq!(
        free.set_robot_jacobian(&Matrix6::identity(), &DMatrix::<f64>::zeros(6, 2)).err(),
        Some(Error::RobotJacobianOnFreeCamera)
    );
    let mut stack = crate::control::PriorityStack::new(crate::control::StackConfig::default()).expect("valid");
    let empty = Task::new();
    assert_eq!(stack.compute(&[crate::control::Level::new(&empty)]).err(), Some(Error::EmptyTask));
    assert_eq!(
        Servo::builder().inverse(InverseMethod::PseudoInverse { threshold: 0.0 }).build().err(),
        Some(Error::RankThresholdTooSmall { threshold: 0.0 })
    );
}
