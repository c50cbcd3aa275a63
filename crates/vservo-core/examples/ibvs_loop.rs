//! The 4-point IBVS workloads of `benches/control.rs`, repeated `N` times
//! in a plain binary, for instruction-count profiles (callgrind) that do
//! not depend on the machine's load:
//!
//! ```sh
//! CARGO_PROFILE_RELEASE_DEBUG=true cargo build --release -p vservo-core --example ibvs_loop
//! valgrind --tool=callgrind target/release/examples/ibvs_loop iteration 10000
//! ```
//!
//! Modes: `iteration` (features + task + law from the general pose),
//! `law` (the law alone on a built task), `run` (whole runs to
//! `‖e‖ < 1e-6`, 647 iterations each), `moments` (six moment features of
//! a rectangle: projection + moments + task + law), `stack` (priority
//! stack centring point + 4 points, law only), `none` (set-up only, to
//! subtract).

#[path = "../benches/workloads/mod.rs"]
mod workloads;

use nalgebra::{Point3, Vector3};
use std::hint::black_box;
use vservo_core::{
    Pose, ThetaU,
    control::{FreeCamera, Level, PriorityStack, Selection, Servo, StackConfig, Task},
    feature::PointFeature,
};

fn main() {
    let mut args = std::env::args().skip(1);
    let mode = args.next().unwrap_or_else(|| "iteration".into());
    let count: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let points = [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]].map(|[x, y]| Point3::new(x, y, 0.0));
    let cd_m_o = Pose::from_translation(Vector3::new(0.0, 0.0, 0.75));
    let c_m_o = Pose::new(Vector3::new(0.15, -0.1, 1.0), ThetaU::from_degrees(10.0, -10.0, 50.0));
    let desired: Vec<PointFeature> =
        points.iter().map(|p| PointFeature::from_object_point(&cd_m_o, p).expect("visible")).collect();
    let mut task = Task::with_capacity(8);
    let mut servo = Servo::builder().lambda(0.5).build().expect("valid");
    let fill = |task: &mut Task, c_m_o: &Pose| {
        task.clear();
        for (p, d) in points.iter().zip(&desired) {
            let s = PointFeature::from_object_point(c_m_o, p).expect("visible");
            task.push(&s, d, Selection::all()).expect("finite");
        }
    };
    let mut acc = 0.0;
    match mode.as_str() {
        "iteration" => {
            for _ in 0..count {
                fill(&mut task, black_box(&c_m_o));
                acc += servo.compute(&task).expect("ok").velocity()[0];
            }
        }
        "law" => {
            fill(&mut task, &c_m_o);
            for _ in 0..count {
                acc += servo.compute(black_box(&task)).expect("ok").velocity()[0];
            }
        }
        "run" => {
            for _ in 0..count {
                let mut camera = FreeCamera::new(black_box(c_m_o));
                let mut k = 0usize;
                loop {
                    fill(&mut task, &camera.c_m_o);
                    let out = servo.compute(&task).expect("ok");
                    k += 1;
                    if out.error_norm() < 1e-6 {
                        break;
                    }
                    camera.apply(out.velocity(), 0.04).expect("finite");
                }
                acc += k as f64;
            }
        }
        "moments" => acc = moments(count),
        "stack" => {
            let mut t1 = Task::with_capacity(2);
            let centre = PointFeature::from_object_point(&c_m_o, &Point3::origin()).expect("visible");
            t1.push(&centre, &PointFeature::new(0.0, 0.0, 1.0).expect("valid"), Selection::all()).expect("finite");
            fill(&mut task, &c_m_o);
            let mut stack = PriorityStack::new(StackConfig::default()).expect("valid");
            for _ in 0..count {
                let levels = [Level::new(black_box(&t1)), Level::new(black_box(&task))];
                acc += stack.compute(&levels).expect("ok").velocity()[0];
            }
        }
        "none" => fill(&mut task, &c_m_o),
        other => {
            eprintln!("unknown mode {other}: iteration | law | run | moments | stack | none");
            std::process::exit(2);
        }
    }
    println!("{mode} x {count}: {acc}");
}

/// The `control/6 moments (features + task + law)` bench, `count` times.
fn moments(count: usize) -> f64 {
    let mut w = workloads::MomentsWorkload::new();
    (0..count).map(|_| w.step()[0]).sum()
}
