//! The fast path of the control law (normal equations by Cholesky on a
//! well-conditioned `Ĵ`) gives the SVD path's command, rank, singular values
//! and condition number to 1e-12 relative; the warm-started SVD gives the
//! cold one's.

mod control_common;

use control_common::*;
use nalgebra::{DMatrix, Matrix6};
use vservo_core::{
    Error,
    control::{InteractionChoice, JacobiSvd, Mounting, Selection, Servo, TargetMotion, Task},
    feature::PointFeature,
    testing::{Lcg, random_points_in_front, random_pose_facing},
};

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    let n: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    d / n.max(f64::MIN_POSITIVE)
}

/// Random point tasks (3 to 6 points, random poses, both `L̂` choices): on
/// every task the fast path accepts, the velocity equals the SVD path's to
/// 1e-12 relative, and so do the diagnostics; a good share of the tasks
/// takes the fast path.
#[test]
fn fast_path_equals_svd_path_on_random_well_conditioned_tasks() {
    let mut rng = Lcg::new(2024);
    let mut fast_taken = 0;
    let trials = 400;
    let mut worst: f64 = 0.0;
    for trial in 0..trials {
        let c_m_o = random_pose_facing(&mut rng, 0.5, 1.5);
        let cd_m_o = random_pose_facing(&mut rng, 0.5, 1.5);
        let n_points = 3 + trial % 4;
        let points = random_points_in_front(&mut rng, &c_m_o, n_points, 0.3);
        let mut task = Task::with_capacity(2 * n_points);
        let mut ok = true;
        for p in &points {
            match (PointFeature::from_object_point(&c_m_o, p), PointFeature::from_object_point(&cd_m_o, p)) {
                (Ok(s), Ok(d)) => task.push(&s, &d, Selection::all()).expect("finite"),
                _ => ok = false,
            }
        }
        if !ok {
            continue;
        }
        let choice = if trial % 2 == 0 { InteractionChoice::Current } else { InteractionChoice::Mean };
        let mut fast = Servo::builder().interaction(choice).lambda(0.7).build().expect("valid");
        let mut slow = Servo::builder().interaction(choice).lambda(0.7).build().expect("valid");
        slow.set_fast_path(false);
        let a = fast.compute(&task).expect("ok").clone();
        let b = slow.compute(&task).expect("ok").clone();
        assert!(!b.fast_path());
        if !a.fast_path() {
            continue;
        }
        fast_taken += 1;
        let err = rel(a.velocity().as_slice(), b.velocity().as_slice());
        worst = worst.max(err);
        assert!(err < 1e-12, "trial {trial}: velocity differs by {err:e}");
        assert_eq!(a.rank(), b.rank());
        assert!(rel(a.singular_values(), b.singular_values()) < 1e-12, "trial {trial}");
        assert!((a.condition_number() / b.condition_number() - 1.0).abs() < 1e-12, "trial {trial}");
        assert!((a.range_fraction() - b.range_fraction()).abs() < 1e-12);
        assert_eq!(a.local_minimum(), b.local_minimum());
    }
    assert!(fast_taken > trials / 4, "fast path taken {fast_taken} times of {trials}");
    println!("fast path on {fast_taken}/{trials} tasks, worst relative difference {worst:e}");
}

/// The reference 4-point run takes the fast path on every iteration and
/// follows the SVD path's trajectory to 1e-12.
#[test]
fn reference_run_fast_path_equals_svd_path() {
    let mut fast = Servo::builder().lambda(LAMBDA).build().expect("valid");
    let mut slow = Servo::builder().lambda(LAMBDA).build().expect("valid");
    slow.set_fast_path(false);
    let a = run_four_points(&mut fast, general_pose(), 300).expect("runs");
    let b = run_four_points(&mut slow, general_pose(), 300).expect("runs");
    for (i, (va, vb)) in a.velocities.iter().zip(&b.velocities).enumerate() {
        let scale = vb.norm().max(1e-300);
        assert!((va - vb).norm() <= 1e-12 * scale, "iteration {i}: {:e}", (va - vb).norm() / scale);
    }
    assert_eq!(a.ranks, b.ranks);
    assert!(fast.output().fast_path());
}

/// A singular `Ĵ` (`½(L + L*)` at 180° about the optical axis, rank 4) is
/// refused by the fast path and handled by the rank-thresholded SVD.
#[test]
fn singular_task_takes_the_svd_path() {
    let mut task = Task::with_capacity(8);
    four_points(&mut task, &rotated_about_axis(180.0), &desired_pose()).expect("visible");
    let mut servo = Servo::builder().interaction(InteractionChoice::Mean).build().expect("valid");
    let out = servo.compute(&task).expect("ok");
    assert!(!out.fast_path());
    assert_eq!(out.rank(), 4);
}

/// `compute_warm` over a sequence of slowly changing matrices gives the
/// singular values and pseudo-inverse solutions of `compute` to 1e-12.
#[test]
fn warm_start_matches_cold_start() {
    let mut rng = Lcg::new(8);
    let base = DMatrix::from_fn(8, 6, |_, _| rng.range(-1.0, 1.0));
    let drift = DMatrix::from_fn(8, 6, |_, _| rng.range(-1.0, 1.0));
    let (mut warm, mut cold) = (JacobiSvd::new(), JacobiSvd::new());
    let mut warm_sweeps = 0;
    let mut cold_sweeps = 0;
    for step in 0..100 {
        let a = &base + &drift * (0.01 * step as f64);
        warm.compute_warm(&a).expect("finite");
        cold.compute(&a).expect("finite");
        warm_sweeps += warm.sweeps();
        cold_sweeps += cold.sweeps();
        assert!(rel(warm.singular_values(), cold.singular_values()) < 1e-13, "step {step}");
        let y: Vec<f64> = (0..8).map(|_| rng.range(-1.0, 1.0)).collect();
        let (mut xw, mut xc) = ([0.0; 6], [0.0; 6]);
        let m = vservo_core::control::InverseMethod::default();
        warm.solve(m, &y, &mut xw);
        cold.solve(m, &y, &mut xc);
        assert!(rel(&xw, &xc) < 1e-12, "step {step}");
    }
    assert!(warm_sweeps < cold_sweeps, "warm {warm_sweeps} sweeps, cold {cold_sweeps}");
    println!("sweeps over 100 matrices: warm {warm_sweeps}, cold {cold_sweeps}");
}

/// The fast path reads `Ĵ = L̂` straight from the task for a free camera
/// (`Current`, `Desired`, `Mean`) and through the dense `Ĵ = L̂ M` for a
/// robot (6 and 5 joints): every case takes it and equals the SVD path to
/// 1e-12; a task without `L*` gives the SVD path's error.
#[test]
fn every_loading_of_the_fast_path_equals_the_svd_path() {
    let mut task = Task::with_capacity(8);
    four_points(&mut task, &general_pose(), &desired_pose()).expect("visible");
    let check = |fast: &mut Servo, slow: &mut Servo, what: &str| {
        slow.set_fast_path(false);
        let a = fast.compute(&task).expect("ok").clone();
        let b = slow.compute(&task).expect("ok").clone();
        assert!(a.fast_path() && !b.fast_path(), "{what}");
        let err = rel(a.command(), b.command());
        assert!(err < 1e-12, "{what}: command differs by {err:e}");
        assert!((a.condition_number() / b.condition_number() - 1.0).abs() < 1e-12, "{what}");
        assert!((a.range_fraction() - b.range_fraction()).abs() < 1e-12, "{what}");
    };
    for choice in [InteractionChoice::Current, InteractionChoice::Desired, InteractionChoice::Mean] {
        let build = || Servo::builder().interaction(choice).lambda(0.5).build().expect("valid");
        check(&mut build(), &mut build(), &format!("{choice:?}"));
    }
    for joints in [6, 5] {
        let jacobian = DMatrix::from_fn(6, joints, |r, c| if r == c { 1.0 } else { 0.1 * (r as f64 - c as f64) });
        let build = || {
            let mut s = Servo::builder().mounting(Mounting::EyeInHand).lambda(0.5).build().expect("valid");
            s.set_robot_jacobian(&Matrix6::identity(), &jacobian).expect("valid");
            s
        };
        check(&mut build(), &mut build(), &format!("eye-in-hand, {joints} joints"));
    }
    let mut values_only = Task::with_capacity(8);
    for i in 0..4 {
        let s = PointFeature::new(0.1 * i as f64, -0.05 * i as f64 + 0.02, 1.0).expect("valid");
        values_only.push_values(&s, &[0.0, 0.0], Selection::all()).expect("finite");
    }
    for choice in [InteractionChoice::Desired, InteractionChoice::Mean] {
        let mut servo = Servo::builder().interaction(choice).build().expect("valid");
        assert_eq!(servo.compute(&values_only).err(), Some(Error::DesiredInteractionUnknown));
    }
}

/// An iteration that fails after loading the fast path's buffer (a known
/// target motion of the wrong size) leaves the last successful output
/// intact, including its not yet computed diagnostics.
#[test]
fn a_failed_iteration_keeps_the_last_output() {
    let mut task = Task::with_capacity(8);
    four_points(&mut task, &general_pose(), &desired_pose()).expect("visible");
    let mut other = Task::with_capacity(8);
    four_points(&mut other, &rotated_about_axis(30.0), &desired_pose()).expect("visible");
    let build = || {
        let mut s = Servo::builder().target_motion(TargetMotion::Known).lambda(0.5).build().expect("valid");
        s.set_target_motion(&[0.0; 8]).expect("finite");
        s
    };
    let mut reference = build();
    let expected = reference.compute(&task).expect("ok").clone();
    let mut servo = build();
    servo.compute(&task).expect("ok");
    servo.set_target_motion(&[0.0; 6]).expect("finite");
    assert!(servo.compute(&other).is_err(), "known motion of 6 values for 8 rows");
    let out = servo.output();
    assert!(out.fast_path());
    assert_eq!(out.command(), expected.command());
    assert_eq!(out.condition_number(), expected.condition_number());
    assert_eq!(out.singular_values(), expected.singular_values());
    assert_eq!(out.range_fraction(), expected.range_fraction());
}
