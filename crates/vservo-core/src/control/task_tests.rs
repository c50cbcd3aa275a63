//! Tests of [`Task`](super::Task): stacking, selection, errors and interaction matrices.

use super::*;
use crate::feature::{PointFeature, ThetaUFeature, ThetaUKind};
use nalgebra::Vector3;

#[test]
fn push_select_and_desired_interaction() {
    let p = PointFeature::new(0.1, -0.2, 1.0).expect("valid");
    let q = PointFeature::new(0.0, 0.1, 0.5).expect("valid");
    let mut task = Task::new();
    task.push(&p, &q, Selection::all()).expect("ok");
    task.push(&p, &q, Selection::only(&[1])).expect("ok");
    assert_eq!(task.dim(), 3);
    for (a, b) in task.error().iter().zip([0.1, -0.3, -0.3]) {
        assert!((a - b).abs() < 1e-15);
    }
    assert_eq!(task.component_name(2), "y");
    let l = p.interaction_matrix();
    let ls = q.interaction_matrix();
    for c in 0..6 {
        assert_eq!(task.interaction()[(2, c)], l[(1, c)]);
        assert_eq!(task.desired_interaction().expect("known")[(2, c)], ls[(1, c)]);
    }
    task.push_values(&p, &[0.0, 0.0], Selection::all()).expect("ok");
    assert!(matches!(task.desired_interaction(), Err(Error::DesiredInteractionUnknown)));
    assert!(matches!(task.supplied_interaction(), Err(Error::SuppliedInteractionMissing)));
    assert_eq!(task.entries().len(), 3);
    task.clear();
    assert!(task.is_empty());
    assert!(task.desired_interaction().is_ok());
}

#[test]
fn extend_from_copies_whole_features_only() {
    let p = PointFeature::new(0.1, -0.2, 1.0).expect("valid");
    let q = PointFeature::new(0.0, 0.1, 0.5).expect("valid");
    let tu = ThetaUFeature::new(ThetaUKind::CdRc, Vector3::new(0.0, 0.0, 3.0)).expect("ok");
    let mut all = Task::new();
    all.push(&p, &q, Selection::all()).expect("ok");
    all.push_values(&tu, &[0.0, 0.0, -3.0], Selection::all()).expect("ok");
    all.push(&q, &p, Selection::only(&[1])).expect("ok");
    let mut part = Task::new();
    part.extend_from(&all, 2..6).expect("whole features");
    assert_eq!(part.dim(), 4);
    assert_eq!(part.error(), &all.error()[2..6]);
    assert_eq!(part.values(), &all.values()[2..6]);
    assert!(part.is_angle(0) == all.is_angle(2) && part.component_name(3) == "y");
    assert_eq!(
        part.entries(),
        &[
            TaskEntry { start: 0, len: 3, has_desired_interaction: false },
            TaskEntry { start: 3, len: 1, has_desired_interaction: true }
        ]
    );
    for c in 0..6 {
        assert_eq!(part.interaction()[(3, c)], all.interaction()[(5, c)]);
    }
    part.extend_from(&all, 0..2).expect("whole feature");
    assert_eq!(part.dim(), 6);
    assert_eq!(part.entries()[2], TaskEntry { start: 4, len: 2, has_desired_interaction: true });
    assert_eq!(part.desired_values()[4..], all.desired_values()[..2]);
    for bad in [1..3, 0..7, core::ops::Range { start: 3, end: 2 }] {
        assert!(matches!(part.extend_from(&all, bad), Err(Error::DimensionMismatch { .. })));
    }
    assert_eq!(part.dim(), 6);
}

#[test]
fn angles_wrap_and_bad_input_is_rejected() {
    let tu = ThetaUFeature::new(ThetaUKind::CdRc, Vector3::new(0.0, 0.0, 3.0)).expect("ok");
    let mut task = Task::new();
    task.push_values(&tu, &[0.0, 0.0, 0.0], Selection::all()).expect("ok");
    assert!(!task.is_angle(2));
    assert!(matches!(task.push_values(&tu, &[0.0, 0.0], Selection::all()), Err(Error::DimensionMismatch { .. })));
    let nan = ThetaUFeature { kind: ThetaUKind::CdRc, tu: Vector3::new(f64::NAN, 0.0, 0.0) };
    assert!(matches!(task.push_values(&nan, &[0.0; 3], Selection::all()), Err(Error::NonFinite { .. })));
    assert_eq!(task.dim(), 3);
    let p = PointFeature::new(0.1, -0.2, 1.0).expect("valid");
    assert!(task.push(&p, &tu, Selection::all()).is_err());
    let bad = DMatrix::<f64>::zeros(2, 6);
    assert!(task.set_supplied_interaction(&bad).is_err());
    let good = DMatrix::<f64>::identity(3, 6);
    task.set_supplied_interaction(&good).expect("ok");
    assert_eq!(task.supplied_interaction().expect("set")[(1, 1)], 1.0);
    assert_eq!(task.wrapped_difference(0, 1.0, 0.5), 0.5);
}
