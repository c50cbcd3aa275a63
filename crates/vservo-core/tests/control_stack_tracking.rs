//! Target tracking inside the priority stack (seed 000, "Target tracking",
//! "PI controller", "Target tracking by estimating the target velocity",
//! "Task sequencing"; Mansard & Chaumette 2007): level 0 centres the
//! target's centre point, level 1 is the 4-point task in what is left,
//! while the target translates at constant velocity. Each level gets its
//! own integral term and its own Kalman estimate of `∂e_i/∂t`.

mod control_common;

use control_common::*;
use nalgebra::{Point3, Vector3};
use vservo_core::{
    Error, Pose, Screw,
    control::{FreeCamera, KalmanConfig, Level, PriorityStack, Selection, StackConfig, TargetMotion, Task},
    feature::PointFeature,
};

/// Target velocity in the world frame (m/s).
fn target_velocity() -> Vector3<f64> {
    Vector3::new(0.05, -0.02, 0.01)
}

fn centre_task(task: &mut Task, c_m_o: &Pose) {
    task.clear();
    let s = PointFeature::from_object_point(c_m_o, &Point3::origin()).expect("visible");
    let star = PointFeature::new(0.0, 0.0, 1.0).expect("valid");
    task.push(&s, &star, Selection::all()).expect("ok");
}

/// `∂e/∂t = L_s (−c_R_w v_o, 0)`: the target's motion seen as a camera motion.
fn known_rate(task: &Task, camera: &FreeCamera) -> Vec<f64> {
    let mut v = Screw::zeros();
    v.fixed_rows_mut::<3>(0).copy_from(&-(camera.c_m_o.rotation * target_velocity()));
    let l = task.interaction();
    (0..task.dim()).map(|i| (0..6).map(|c| l[(i, c)] * v[c]).sum()).collect()
}

/// A level of gain λ with the compensation of `mode`.
fn level(task: &Task, mode: Mode) -> Level<'_> {
    let l = Level::new(task).lambda(LAMBDA);
    let kalman = KalmanConfig { process_variance: 1e-8, measurement_variance: 1e-6 };
    match mode {
        Mode::P => l,
        Mode::Pi => l.integral(0.05),
        Mode::Known => l.target_motion(TargetMotion::Known),
        Mode::Kalman => l.target_motion(TargetMotion::Estimated(kalman)),
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Mode {
    P,
    Pi,
    Known,
    Kalman,
}

struct Tracked {
    /// Mean ‖e_0‖ over the last 5 s.
    level0_tail: f64,
    /// Mean ‖e_1‖ over the last 5 s.
    level1_tail: f64,
    /// Largest `|Ĵ_0 u − Ĵ_0 u_0|` (the full stack against level 0 alone).
    worst_disturbance: f64,
}

/// 60 s of tracking from the desired pose (the error comes from the
/// motion only); a stack of level 0 alone runs beside the full stack on
/// the same measurements to check strict priority.
fn track(mode: Mode) -> Tracked {
    let config = StackConfig { period: Some(DT), ..StackConfig::default() };
    let mut stack = PriorityStack::new(config.clone()).expect("valid");
    let mut alone = PriorityStack::new(config).expect("valid");
    let cd_m_o = desired_pose();
    let mut camera = FreeCamera::new(cd_m_o);
    let (mut t0, mut t1) = (Task::new(), Task::new());
    let iters = 1500;
    let (mut e0, mut e1) = (vec![], vec![]);
    let mut worst: f64 = 0.0;
    for k in 0..iters {
        let w_m_o = Pose::from_translation(target_velocity() * (k as f64 * DT));
        let c_m_o = camera.c_m_o * w_m_o;
        centre_task(&mut t0, &c_m_o);
        four_points(&mut t1, &c_m_o, &cd_m_o).expect("visible");
        if mode == Mode::Known {
            for (i, t) in [&t0, &t1].into_iter().enumerate() {
                stack.set_target_motion(i, &known_rate(t, &camera)).expect("finite");
            }
            alone.set_target_motion(0, &known_rate(&t0, &camera)).expect("finite");
        }
        // Level 1 of the PI run gets no integral: its 8 rows cannot all be
        // met (4 dof are left), and an integral of what cannot be met
        // grows without bound.
        let mut l1 = level(&t1, mode);
        l1.integral = None;
        let levels = [level(&t0, mode), l1];
        let u0 = *alone.compute(&levels[..1]).expect("ok").velocity();
        let out = stack.compute(&levels).expect("ok");
        let u = *out.velocity();
        let l = t0.interaction();
        for i in 0..2 {
            let a: f64 = (0..6).map(|c| l[(i, c)] * u[c]).sum();
            let b: f64 = (0..6).map(|c| l[(i, c)] * u0[c]).sum();
            worst = worst.max((a - b).abs());
        }
        e0.push(t0.error_norm());
        e1.push(t1.error_norm());
        camera.apply(&u, DT).expect("finite");
        // Both stacks see the command executed by the camera.
        stack.set_measured_velocity(u.as_slice()).expect("finite");
        alone.set_measured_velocity(u.as_slice()).expect("finite");
    }
    let tail = (5.0 / DT) as usize;
    let mean = |v: &[f64]| v[iters - tail..].iter().sum::<f64>() / tail as f64;
    Tracked { level0_tail: mean(&e0), level1_tail: mean(&e1), worst_disturbance: worst }
}

/// (a) + (b): P leaves a level-0 tracking error of order `‖∂e_0/∂t‖/λ`;
/// the level's integral term, its known motion and its Kalman estimate
/// make it at least 10x smaller (in fact > 1000x), and level 1 never
/// changes level 0's rate, with or without compensation.
#[test]
fn stack_with_pi_known_or_kalman_tracks_level_0() {
    let runs: Vec<(Mode, Tracked)> =
        [Mode::P, Mode::Pi, Mode::Known, Mode::Kalman].into_iter().map(|m| (m, track(m))).collect();
    for (m, r) in &runs {
        eprintln!(
            "stack {m:?}: mean ‖e_0‖ over the last 5 s {:.2e}, mean ‖e_1‖ {:.2e}, max |J_0 u − J_0 u_0| {:.1e}",
            r.level0_tail, r.level1_tail, r.worst_disturbance
        );
        assert!(r.worst_disturbance < 1e-9, "{m:?}: level 1 disturbed level 0 by {:e}", r.worst_disturbance);
    }
    let p = runs[0].1.level0_tail;
    assert!(p > 1e-2, "P leaves a tracking error: {p}");
    for (m, r) in &runs[1..] {
        let ratio = p / r.level0_tail;
        eprintln!("stack {m:?}: level-0 tracking error {ratio:.2e} times smaller than with P");
        assert!(ratio > 10.0, "{m:?}: only {ratio}x");
    }
    assert!(runs[1].1.level0_tail < 1e-3 * p && runs[3].1.level0_tail < 1e-3 * p);
    assert!(runs[2].1.level0_tail < 1e-6 * p);
}

/// (c) Bad input is a typed error, never NaN in a command.
#[test]
fn stack_tracking_bad_input_is_a_typed_error() {
    let cd_m_o = desired_pose();
    let mut t0 = Task::new();
    centre_task(&mut t0, &general_pose());
    let mut t1 = Task::new();
    four_points(&mut t1, &general_pose(), &cd_m_o).expect("visible");
    let with_period = StackConfig { period: Some(DT), ..StackConfig::default() };
    let mut stack = PriorityStack::new(with_period.clone()).expect("valid");
    for mu in [f64::NAN, f64::INFINITY, 0.0, -0.1] {
        let r = stack.compute(&[Level::new(&t0), Level::new(&t1).integral(mu)]);
        assert!(matches!(r, Err(Error::InvalidParameter { what: "integral gain", .. })), "μ = {mu}: {r:?}");
    }
    for (q, r) in [(f64::NAN, 1e-4), (-1.0, 1e-4), (1e-6, 0.0), (1e-6, f64::INFINITY)] {
        let k = KalmanConfig { process_variance: q, measurement_variance: r };
        let out = stack.compute(&[Level::new(&t0).target_motion(TargetMotion::Estimated(k)), Level::new(&t1)]);
        assert!(matches!(out, Err(Error::InvalidParameter { .. })), "q = {q}, r = {r}: {out:?}");
    }
    // The estimate needs the control period.
    let mut no_period = PriorityStack::new(StackConfig::default()).expect("valid");
    let out = no_period.compute(&[Level::new(&t0).target_motion(TargetMotion::Estimated(KalmanConfig::default()))]);
    assert!(matches!(out, Err(Error::InvalidParameter { what: "target motion", .. })), "{out:?}");
    // A known motion must be given, with the level's dimension, finite.
    let known = [Level::new(&t0), Level::new(&t1).target_motion(TargetMotion::Known)];
    assert!(matches!(stack.compute(&known), Err(Error::DimensionMismatch { expected: 8, got: 0, .. })));
    stack.set_target_motion(1, &[0.1; 3]).expect("finite");
    assert!(matches!(stack.compute(&known), Err(Error::DimensionMismatch { expected: 8, got: 3, .. })));
    assert!(matches!(stack.set_target_motion(1, &[f64::NAN; 8]), Err(Error::NonFinite { .. })));
    assert!(matches!(stack.set_measured_velocity(&[f64::INFINITY; 6]), Err(Error::NonFinite { .. })));
    stack.set_target_motion(1, &[0.01; 8]).expect("finite");
    let out = stack.compute(&known).expect("valid");
    assert!(out.command().iter().all(|x| x.is_finite()));
    // A non-finite gain of a level.
    let bad_gain = [Level::new(&t0).lambda(f64::NAN)];
    assert!(matches!(stack.compute(&bad_gain), Err(Error::InvalidParameter { .. })));
    // After reset the integral starts again from 0: the first command of a
    // PI level equals the P command.
    let mut pi = PriorityStack::new(with_period).expect("valid");
    let p_cmd = pi.compute(&[Level::new(&t0)]).expect("ok").command().to_vec();
    let _ = pi.compute(&[Level::new(&t0).integral(0.5)]).expect("ok");
    let accumulated = pi.compute(&[Level::new(&t0).integral(0.5)]).expect("ok").command().to_vec();
    assert!(accumulated.iter().zip(&p_cmd).any(|(a, b)| (a - b).abs() > 1e-6));
    pi.reset();
    let fresh = pi.compute(&[Level::new(&t0).integral(0.5)]).expect("ok").command().to_vec();
    assert_eq!(fresh, p_cmd);
}

/// Anti-windup in the stack (as `anti_windup_holds_the_integral_while_saturated`
/// for the servo): from 0.18 m aside with a 0.2 m/s limit, level 0's
/// integral charges while the command is saturated and drives `‖e_0‖`
/// above its start; held while saturated, `‖e_0‖` never rises above its
/// start and settles sooner. The stack's own saturation and a reported
/// actuator scale give the same run, bit for bit.
#[test]
fn stack_anti_windup_holds_the_level_integrals_while_saturated() {
    const MAX_LINEAR: f64 = 0.2;
    let run = |anti_windup: bool, in_stack: bool| -> Vec<f64> {
        let saturation = in_stack.then(|| vservo_core::control::Saturation::screw(MAX_LINEAR, f64::INFINITY));
        let config = StackConfig { period: Some(DT), saturation, anti_windup, ..StackConfig::default() };
        let mut stack = PriorityStack::new(config).expect("valid");
        let cd_m_o = desired_pose();
        let mut camera = FreeCamera::new(Pose::from_translation(Vector3::new(0.15, -0.1, 0.85)));
        let (mut t0, mut t1) = (Task::new(), Task::new());
        let mut e0 = vec![];
        for k in 0..2000 {
            let w_m_o = Pose::from_translation(target_velocity() * (k as f64 * DT));
            let c_m_o = camera.c_m_o * w_m_o;
            centre_task(&mut t0, &c_m_o);
            four_points(&mut t1, &c_m_o, &cd_m_o).expect("visible");
            let levels = [Level::new(&t0).lambda(LAMBDA).integral(0.01), Level::new(&t1).lambda(LAMBDA)];
            let v = *stack.compute(&levels).expect("ok").velocity();
            e0.push(t0.error_norm());
            let applied = if in_stack {
                v
            } else {
                let (applied, scale) = vservo_core::control::saturate(&v, MAX_LINEAR, f64::INFINITY);
                stack.report_applied_scale(scale).expect("a scale in [0, 1]");
                applied
            };
            camera.apply(&applied, DT).expect("finite");
        }
        e0
    };
    let wound = run(false, true);
    let held = run(true, true);
    assert_eq!(run(true, false), held, "a reported actuator saturation acts as the stack's own");
    assert_eq!(run(false, false), wound);
    let peak = |e: &[f64]| e.iter().fold(0.0f64, |m, x| m.max(*x));
    let settled = |e: &[f64]| e.iter().rposition(|x| *x >= 1e-3).expect("above 1e-3 at the start") + 1;
    let start = wound[0];
    eprintln!(
        "stack level 0: ‖e_0‖ at start {start:.3e}; peak {:.3e} (PI), {:.3e} (anti-windup); \
         below 1e-3 from iteration {} (PI), {} (anti-windup); final {:.1e}, {:.1e}",
        peak(&wound),
        peak(&held),
        settled(&wound),
        settled(&held),
        wound[wound.len() - 1],
        held[held.len() - 1]
    );
    assert!(peak(&wound) > 1.2 * start, "the wound-up integral drives ‖e_0‖ up: {}", peak(&wound));
    assert_eq!(peak(&held), start, "held, ‖e_0‖ never exceeds its start");
    assert!(settled(&held) < settled(&wound), "and settles sooner");
    assert!(held[held.len() - 1] < 1e-6, "level 0 is still tracked: {}", held[held.len() - 1]);
}
