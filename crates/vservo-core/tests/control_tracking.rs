//! Target tracking (seed 000, "Target tracking", "PI controller", "Target
//! tracking by estimating the target velocity"): a free camera keeps the
//! reference 4-point target at its desired image while the target
//! translates at constant velocity.

mod control_common;

use control_common::*;
use nalgebra::Vector3;
use vservo_core::{
    Pose, Screw,
    control::{FreeCamera, KalmanConfig, Saturation, Servo, ServoBuilder, TargetMotion, Task, saturate},
};

/// Target velocity in the world frame (m/s).
fn target_velocity() -> Vector3<f64> {
    Vector3::new(0.05, -0.02, 0.01)
}

struct Outcome {
    /// ‖e‖ averaged over the last 5 s.
    tail_error: f64,
    /// ‖e‖ at 10 s.
    at_10s: f64,
}

/// Runs `iters` iterations; the world frame is the object frame at t = 0.
fn track(builder: ServoBuilder, known: bool, iters: usize) -> Outcome {
    let mut servo = builder.lambda(LAMBDA).period(DT).build().expect("valid");
    let cd_m_o = desired_pose();
    // Start at the desired pose: the error is created by the motion only.
    let mut camera = FreeCamera::new(cd_m_o); // c_m_w
    let mut task = Task::with_capacity(8);
    let mut norms = vec![];
    for k in 0..iters {
        let t = k as f64 * DT;
        let w_m_o = Pose::from_translation(target_velocity() * t);
        let c_m_o = camera.c_m_o * w_m_o;
        four_points(&mut task, &c_m_o, &cd_m_o).expect("visible");
        if known {
            // ∂s/∂t = L_s (−c_R_w v_o, 0): the target's motion seen as a
            // camera motion.
            let mut v = Screw::zeros();
            v.fixed_rows_mut::<3>(0).copy_from(&-(camera.c_m_o.rotation * target_velocity()));
            let l = task.interaction();
            let rate: Vec<f64> = (0..8).map(|i| (0..6).map(|c| l[(i, c)] * v[c]).sum()).collect();
            servo.set_target_motion(&rate).expect("finite");
        }
        let out = servo.compute(&task).expect("ok");
        norms.push(out.error_norm());
        camera.apply(out.velocity(), DT).expect("finite");
    }
    let tail = (5.0 / DT) as usize;
    Outcome { tail_error: norms[iters - tail..].iter().sum::<f64>() / tail as f64, at_10s: norms[(10.0 / DT) as usize] }
}

#[test]
fn p_leaves_a_tracking_error_pi_and_feed_forward_remove_it() {
    let iters = 1500; // 60 s
    let p = track(Servo::builder(), false, iters);
    let pi = track(Servo::builder().integral(0.05), false, iters);
    let known = track(Servo::builder().target_motion(TargetMotion::Known), true, iters);
    let kalman = track(
        Servo::builder().target_motion(TargetMotion::Estimated(KalmanConfig {
            process_variance: 1e-8,
            measurement_variance: 1e-6,
        })),
        false,
        iters,
    );
    for (name, o) in [("P", &p), ("PI μ = 0.05", &pi), ("known ∂e/∂t", &known), ("Kalman ∂ê/∂t", &kalman)] {
        eprintln!("{name}: ‖e‖ at 10 s {:.2e}, mean ‖e‖ over the last 5 s {:.2e}", o.at_10s, o.tail_error);
    }
    // P: a constant error of order ‖∂e/∂t‖/λ remains.
    assert!(p.tail_error > 1e-2, "{}", p.tail_error);
    assert!(pi.tail_error < 1e-3 * p.tail_error);
    assert!(known.tail_error < 1e-6 * p.tail_error);
    assert!(kalman.tail_error < 1e-3 * p.tail_error);
}

/// Noisy image measurements: the Kalman filter smooths the target-motion
/// estimate (its variance is reported) and the tracking error stays at the
/// noise level.
#[test]
fn kalman_estimate_with_noisy_measurements() {
    let mut rng = vservo_core::testing::Lcg::new(21);
    let cd_m_o = desired_pose();
    let mut results = vec![];
    for config in [
        KalmanConfig { process_variance: 1e-8, measurement_variance: 1e-6 },
        KalmanConfig { process_variance: 1e-2, measurement_variance: 1e-6 },
    ] {
        let mut servo = Servo::builder()
            .lambda(LAMBDA)
            .period(DT)
            .target_motion(TargetMotion::Estimated(config))
            .build()
            .expect("valid");
        let mut camera = FreeCamera::new(cd_m_o);
        let mut task = Task::with_capacity(8);
        let mut tail = vec![];
        for k in 0..1500 {
            let w_m_o = Pose::from_translation(target_velocity() * (k as f64 * DT));
            four_points(&mut task, &(camera.c_m_o * w_m_o), &cd_m_o).expect("visible");
            // Add 1e-4 (≈ 0.06 px at f = 600 px) of noise to the measured error.
            let mut noisy = Task::with_capacity(8);
            noisy.clear();
            let values: Vec<f64> = task.values().iter().map(|v| v + 1e-4 * rng.normal()).collect();
            for (i, chunk) in values.chunks(2).enumerate() {
                let p = vservo_core::feature::PointFeature::new(chunk[0], chunk[1], 0.75).expect("valid");
                noisy
                    .push_values(&p, &task.desired_values()[2 * i..2 * i + 2], vservo_core::control::Selection::all())
                    .expect("ok");
            }
            let out = servo.compute(&noisy).expect("ok");
            if k >= 1000 {
                tail.push(task.error_norm());
            }
            camera.apply(out.velocity(), DT).expect("finite");
        }
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        eprintln!(
            "noisy, Kalman q = {:e}, r = {:e}: mean true ‖e‖ over the last 20 s {mean:.2e}",
            config.process_variance, config.measurement_variance
        );
        results.push(mean);
    }
    assert!(results[0] < results[1], "a small process noise filters better");
    assert!(results[0] < 2e-3);
}

/// Integrator windup (Åström & Hägglund 1995): the camera starts 0.29 m
/// from a target that moves at 5.5 cm/s, with a 0.1 m/s speed limit.
/// While the command is saturated a PI law keeps charging its integral
/// with the large error and overshoots once it has caught up; holding the
/// integral while saturated (anti-windup) removes most of the overshoot
/// and settles sooner, and the tracking error still vanishes. The servo's
/// own saturation and an actuator that saturates and reports its scale
/// (`report_applied_scale`) give the same run, bit for bit.
#[test]
fn anti_windup_holds_the_integral_while_saturated() {
    const MAX_LINEAR: f64 = 0.1;
    #[derive(Clone, Copy, PartialEq)]
    enum Limit {
        InServo,
        InActuator,
    }
    let run = |anti_windup: bool, limit: Limit| -> Vec<f64> {
        let mut b = Servo::builder().lambda(LAMBDA).period(DT).integral(0.02).anti_windup(anti_windup);
        if limit == Limit::InServo {
            b = b.saturation(Saturation::screw(MAX_LINEAR, f64::INFINITY));
        }
        let mut servo = b.build().expect("valid");
        let cd_m_o = desired_pose();
        let mut camera = FreeCamera::new(Pose::from_translation(Vector3::new(0.2, -0.15, 0.9)));
        let mut task = Task::with_capacity(8);
        let mut norms = vec![];
        for k in 0..2000 {
            let w_m_o = Pose::from_translation(target_velocity() * (k as f64 * DT));
            four_points(&mut task, &(camera.c_m_o * w_m_o), &cd_m_o).expect("visible");
            let out = servo.compute(&task).expect("ok");
            norms.push(out.error_norm());
            let v = *out.velocity();
            if limit == Limit::InActuator {
                let (applied, scale) = saturate(&v, MAX_LINEAR, f64::INFINITY);
                servo.report_applied_scale(scale).expect("a scale in [0, 1]");
                camera.apply(&applied, DT).expect("finite");
            } else {
                assert!(v.fixed_rows::<3>(0).norm() <= MAX_LINEAR * (1.0 + 1e-12), "saturated by the servo");
                camera.apply(&v, DT).expect("finite");
            }
        }
        norms
    };
    // The overshoot: the largest ‖e‖ after its first local minimum (the
    // end of the catch-up), and the iteration after which ‖e‖ < 1e-3.
    let summary = |e: &[f64]| {
        let first_min = (1..e.len()).find(|&i| e[i] > e[i - 1]).expect("a minimum");
        let overshoot = e[first_min..].iter().fold(0.0f64, |m, x| m.max(*x));
        let settled = e.iter().rposition(|x| *x >= 1e-3).expect("above 1e-3 at the start") + 1;
        (overshoot, settled, e[e.len() - 1])
    };
    let wound = run(false, Limit::InServo);
    let held = run(true, Limit::InServo);
    assert_eq!(run(true, Limit::InActuator), held, "an actuator's saturation, reported, acts as the servo's own");
    assert_eq!(run(false, Limit::InActuator), wound, "without anti-windup the report changes nothing");
    let (e0, (o_wound, t_wound, f_wound), (o_held, t_held, f_held)) = (wound[0], summary(&wound), summary(&held));
    eprintln!(
        "‖e₀‖ {e0:.3e}; PI: overshoot {o_wound:.3e}, settled at {t_wound}, final {f_wound:.1e}; \
         with anti-windup: overshoot {o_held:.3e}, settled at {t_held}, final {f_held:.1e}"
    );
    assert!(o_wound > 0.2 * e0, "the wound-up integral overshoots: {o_wound} of {e0}");
    assert!(o_held < 0.2 * o_wound, "anti-windup removes most of it: {o_held} against {o_wound}");
    assert!(t_held < t_wound, "and settles sooner: {t_held} against {t_wound}");
    assert!(f_held < 1e-6 && f_wound < 1e-6, "both remove the tracking error: {f_held} {f_wound}");
}
