//! Cost of building visual features and writing their `s` and `L_s` into
//! preallocated task buffers: per point feature and per six-moment set.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{DMatrix, Point3, Vector3};
use std::hint::black_box;
use vservo_core::{
    Pose, ThetaU,
    feature::{PointFeature, VisualFeature, rows_mut},
};

mod workloads;

fn square() -> [Point3<f64>; 4] {
    [Point3::new(-0.1, -0.1, 0.0), Point3::new(0.1, -0.1, 0.0), Point3::new(0.1, 0.1, 0.0), Point3::new(-0.1, 0.1, 0.0)]
}

fn bench_points(c: &mut Criterion) {
    let c_m_o = Pose::new(Vector3::new(0.15, -0.1, 1.0), ThetaU::from_degrees(10.0, -10.0, 50.0));
    let points = square();
    let mut s = [0.0; 8];
    let mut l = DMatrix::zeros(8, 6);
    c.bench_function("features/point (project + s + L)", |b| {
        b.iter(|| {
            let f = PointFeature::from_object_point(black_box(&c_m_o), &points[0]).expect("in front");
            f.value(&mut s[0..2]);
            f.interaction(rows_mut(&mut l, 0, 2));
        })
    });
    c.bench_function("features/4 points (project + s + L)", |b| {
        b.iter(|| {
            for (i, p) in points.iter().enumerate() {
                let f = PointFeature::from_object_point(black_box(&c_m_o), p).expect("in front");
                f.value(&mut s[2 * i..2 * i + 2]);
                f.interaction(rows_mut(&mut l, 2 * i, 2));
            }
        })
    });
}

fn bench_moments(c: &mut Criterion) {
    let mut w = workloads::MomentsWorkload::new();
    let mut s = vec![0.0; 6];
    let mut l = DMatrix::zeros(6, 6);
    c.bench_function("features/6 moments (project + Green + s + L)", |b| {
        b.iter(|| {
            let f = w.measure();
            f.value(&mut s);
            f.interaction(rows_mut(&mut l, 0, 6));
        })
    });
}

criterion_group!(benches, bench_points, bench_moments);
criterion_main!(benches);
