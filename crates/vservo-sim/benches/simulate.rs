//! Criterion bench `simulate`: 1000 iterations of the README's 4-point
//! example (measure 4 points, 8x6 pseudo-inverse, free-camera step), with
//! and without recording; and 100 iterations of the camera in the loop
//! (`ibvs-4-points-images`: render 640x480, track 4 dots, features, law,
//! step).

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use vservo_sim::{
    runner::{Outcome, RunOptions, Simulation},
    scenario::{Scenario, builtin},
};

/// The example with `stop_error = 0`, so that it runs exactly 1000
/// iterations.
fn thousand_iterations() -> Scenario {
    let b = builtin::get(builtin::DEFAULT).expect("the default scenario is built in");
    let mut s = Scenario::from_toml(b.text, b.name).expect("valid");
    s.stop_error = 0.0;
    s.max_iterations = 1000;
    s
}

fn simulate(c: &mut Criterion) {
    let s = thousand_iterations();
    let check = Simulation::new(&s).expect("builds").run(RunOptions::default()).expect("runs");
    assert_eq!((check.outcome, check.iterations), (Outcome::IterationLimit, 1000));
    let mut group = c.benchmark_group("simulate");
    group.bench_function("ibvs-4-points 1000 iterations", |b| {
        b.iter(|| {
            let mut sim = Simulation::new(black_box(&s)).expect("builds");
            black_box(sim.run(RunOptions::default()).expect("runs"))
        })
    });
    group.bench_function("ibvs-4-points 1000 iterations, recorded", |b| {
        b.iter(|| {
            let mut sim = Simulation::new(black_box(&s)).expect("builds");
            black_box(sim.run(RunOptions { record: true, analysis: false, frames_every: 0 }).expect("runs"))
        })
    });
    // Camera in the loop: the simulation is built (desired frame rendered,
    // trackers set up) outside the timing; 100 iterations timed.
    let b = builtin::get("ibvs-4-points-images").expect("built in");
    let mut images = Scenario::from_toml(b.text, b.name).expect("valid");
    images.stop_error = 0.0;
    images.max_iterations = 100;
    let check = Simulation::new(&images).expect("builds").run(RunOptions::default()).expect("runs");
    assert_eq!((check.outcome, check.iterations), (Outcome::IterationLimit, 100));
    group.bench_function("camera in the loop, 100 iterations (640x480, 4 dots)", |b| {
        b.iter_batched(
            || Simulation::new(&images).expect("builds"),
            |mut sim| black_box(sim.run(RunOptions::default()).expect("runs")),
            BatchSize::PerIteration,
        )
    });
    group.finish();
}

criterion_group!(benches, simulate);
criterion_main!(benches);
