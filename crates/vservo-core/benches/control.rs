//! Cost of one control iteration (features → task → control law → screw)
//! for the reference tasks: 4-point IBVS, PBVS (cd_t_c, θu) and the six
//! moment features; and of the control law alone on a built task.

mod workloads;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Point3, Vector3};
use std::hint::black_box;
use vservo_core::{
    Pose, ThetaU,
    control::{FreeCamera, InteractionChoice, Level, PriorityStack, Selection, Servo, StackConfig, Task},
    feature::{PointFeature, ThetaUFeature, ThetaUKind, TranslationFeature},
};

fn square() -> [Point3<f64>; 4] {
    [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]].map(|[x, y]| Point3::new(x, y, 0.0))
}

fn general_pose() -> Pose {
    Pose::new(Vector3::new(0.15, -0.1, 1.0), ThetaU::from_degrees(10.0, -10.0, 50.0))
}

fn bench_ibvs(c: &mut Criterion) {
    let cd_m_o = Pose::from_translation(Vector3::new(0.0, 0.0, 0.75));
    let c_m_o = general_pose();
    let points = square();
    let desired: Vec<PointFeature> =
        points.iter().map(|p| PointFeature::from_object_point(&cd_m_o, p).expect("visible")).collect();
    let mut task = Task::with_capacity(8);
    for choice in [InteractionChoice::Current, InteractionChoice::Mean] {
        let mut servo = Servo::builder().interaction(choice).lambda(0.5).build().expect("valid");
        c.bench_function(&format!("control/ibvs 4 points, L = {choice:?} (features + task + law)"), |b| {
            b.iter(|| {
                task.clear();
                for (p, d) in points.iter().zip(&desired) {
                    let s = PointFeature::from_object_point(black_box(&c_m_o), p).expect("visible");
                    task.push(&s, d, Selection::all()).expect("finite");
                }
                *servo.compute(&task).expect("ok").velocity()
            })
        });
    }
    let mut servo = Servo::builder().lambda(0.5).build().expect("valid");
    c.bench_function("control/ibvs 4 points, law only", |b| {
        b.iter(|| *servo.compute(black_box(&task)).expect("ok").velocity())
    });
    // The whole run from the general pose to ‖e‖ < 1e-6 (λ = 0.5,
    // dt = 0.04 s: 647 iterations), on the fast path and on the SVD path.
    for fast in [true, false] {
        let mut servo = Servo::builder().lambda(0.5).build().expect("valid");
        servo.set_fast_path(fast);
        let path = if fast { "fast path" } else { "SVD path" };
        c.bench_function(&format!("control/ibvs 4 points, whole run to 1e-6 ({path})"), |b| {
            b.iter(|| {
                let mut camera = FreeCamera::new(black_box(c_m_o));
                let mut k = 0;
                loop {
                    task.clear();
                    for (p, d) in points.iter().zip(&desired) {
                        let s = PointFeature::from_object_point(&camera.c_m_o, p).expect("visible");
                        task.push(&s, d, Selection::all()).expect("finite");
                    }
                    let out = servo.compute(&task).expect("ok");
                    k += 1;
                    if out.error_norm() < 1e-6 {
                        break k;
                    }
                    camera.apply(out.velocity(), 0.04).expect("finite");
                }
            })
        });
    }
    let mut svd_only = Servo::builder().lambda(0.5).build().expect("valid");
    svd_only.set_fast_path(false);
    c.bench_function("control/ibvs 4 points, law only (SVD path)", |b| {
        b.iter(|| *svd_only.compute(black_box(&task)).expect("ok").velocity())
    });
}

fn bench_pbvs(c: &mut Criterion) {
    let cd_m_o = Pose::from_translation(Vector3::new(0.0, 0.0, 0.75));
    let c_m_o = general_pose();
    let zero_t = TranslationFeature::cd_t_c(&Pose::identity()).expect("finite");
    let zero_tu = ThetaUFeature::new(ThetaUKind::CdRc, Vector3::zeros()).expect("finite");
    let mut task = Task::with_capacity(6);
    let mut servo = Servo::builder().lambda(0.5).build().expect("valid");
    c.bench_function("control/pbvs cd_t_c + θu (features + task + law)", |b| {
        b.iter(|| {
            let cd_m_c = cd_m_o * black_box(&c_m_o).inverse();
            task.clear();
            task.push(&TranslationFeature::cd_t_c(&cd_m_c).expect("finite"), &zero_t, Selection::all())
                .expect("finite");
            task.push(&ThetaUFeature::from_cd_m_c(&cd_m_c).expect("finite"), &zero_tu, Selection::all())
                .expect("finite");
            *servo.compute(&task).expect("ok").velocity()
        })
    });
}

fn bench_moments(c: &mut Criterion) {
    let mut w = workloads::MomentsWorkload::new();
    c.bench_function("control/6 moments (features + task + law)", |b| b.iter(|| w.step()));
    let (task, servo) = (&w.task, &mut w.servo);
    c.bench_function("control/6 moments, law only", |b| {
        b.iter(|| *servo.compute(black_box(task)).expect("ok").velocity())
    });
}

fn bench_stack(c: &mut Criterion) {
    let cd_m_o = Pose::from_translation(Vector3::new(0.0, 0.0, 0.75));
    let c_m_o = general_pose();
    let mut t1 = Task::with_capacity(2);
    let mut t2 = Task::with_capacity(8);
    let centre = PointFeature::from_object_point(&c_m_o, &Point3::origin()).expect("visible");
    t1.push(&centre, &PointFeature::new(0.0, 0.0, 1.0).expect("valid"), Selection::all()).expect("finite");
    for p in &square() {
        let s = PointFeature::from_object_point(&c_m_o, p).expect("visible");
        let d = PointFeature::from_object_point(&cd_m_o, p).expect("visible");
        t2.push(&s, &d, Selection::all()).expect("finite");
    }
    let mut stack = PriorityStack::new(StackConfig::default()).expect("valid");
    c.bench_function("control/stack centring point + 4 points, law only", |b| {
        b.iter(|| {
            let levels = [Level::new(black_box(&t1)), Level::new(black_box(&t2))];
            *stack.compute(&levels).expect("ok").velocity()
        })
    });
}

criterion_group!(benches, bench_ibvs, bench_pbvs, bench_moments, bench_stack);
criterion_main!(benches);
