//! `vservo bench`: times the standard workloads with `std::time::Instant`
//! and prints median and minimum, so that machines can be compared without
//! a Rust toolchain. The criterion benches (`cargo bench -p vservo-core
//! --bench control`) stay the reference numbers (docs/performance.md).

use std::hint::black_box;
use std::time::Instant;

use anyhow::Result;
use rayon::prelude::*;
use vservo::core::control::{FreeCamera, Level, PriorityStack, Selection, Servo, StackConfig, Task};
use vservo::core::feature::{
    InvariantChoice, MomentKind, MomentNormalization, Moments, PointFeature, SIX_FEATURES_ORDER, SixMomentFeatures,
    ThetaUFeature, ThetaUKind, TranslationFeature,
};
use vservo::core::primitive::{ImagePolygon, InverseDepthPlane, PlanarPolygon};
use vservo::sim::scenario::{Scenario, builtin};
use vservo::{Pose, ThetaU};

use crate::sweep::{Ranges, displacement, run_sample};

/// One timed workload: its name, the unit of one repetition and the
/// measured seconds per repetition.
#[derive(Debug, Clone)]
pub struct Row {
    /// Workload name.
    pub name: &'static str,
    /// Samples taken.
    pub samples: usize,
    /// Median time of one repetition (s).
    pub median: f64,
    /// Minimum time of one repetition (s).
    pub min: f64,
}

/// Times `f` (one repetition) in `samples` batches of `batch` repetitions.
fn time(name: &'static str, samples: usize, batch: usize, mut f: impl FnMut()) -> Row {
    f(); // warm-up: buffers reach their size.
    let mut t: Vec<f64> = (0..samples)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..batch {
                f();
            }
            t0.elapsed().as_secs_f64() / batch as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    Row { name, samples, median: t[t.len() / 2], min: t[0] }
}

fn square() -> [vservo::nalgebra::Point3<f64>; 4] {
    [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]].map(|[x, y]| vservo::nalgebra::Point3::new(x, y, 0.0))
}

fn general_pose() -> Pose {
    Pose::new(vservo::nalgebra::Vector3::new(0.15, -0.1, 1.0), ThetaU::from_degrees(10.0, -10.0, 50.0))
}

fn desired_pose() -> Pose {
    Pose::from_translation(vservo::nalgebra::Vector3::new(0.0, 0.0, 0.75))
}

/// Fills `task` with the 4 points seen from `c_m_o`.
fn four_points(task: &mut Task, c_m_o: &Pose, desired: &[PointFeature]) -> Result<()> {
    task.clear();
    for (p, d) in square().iter().zip(desired) {
        let s = PointFeature::from_object_point(c_m_o, p)?;
        task.push(&s, d, Selection::all())?;
    }
    Ok(())
}

/// A whole 4-point IBVS run (λ = 0.5, dt = 0.04 s) from the general pose
/// to `‖e‖ < 1e-6`; returns the iteration count.
fn whole_run(servo: &mut Servo, task: &mut Task, desired: &[PointFeature]) -> Result<usize> {
    let mut camera = FreeCamera::new(general_pose());
    for k in 0..10_000 {
        four_points(task, &camera.c_m_o, desired)?;
        let out = servo.compute(task)?;
        if out.error_norm() < 1e-6 {
            return Ok(k + 1);
        }
        camera.apply(out.velocity(), 0.04)?;
    }
    anyhow::bail!("the reference run did not converge")
}

/// Runs every workload; `quick` takes few samples (for tests).
pub fn measure(quick: bool) -> Result<(Vec<Row>, usize)> {
    let (samples, batch) = if quick { (3, 5) } else { (31, 2000) };
    let (run_samples, sweep_samples, sweep_size) = if quick { (3, 1, 20) } else { (31, 5, 1000) };
    let mut rows = Vec::new();

    // 4-point IBVS iteration.
    let cd_m_o = desired_pose();
    let c_m_o = general_pose();
    let desired: Vec<PointFeature> =
        square().iter().map(|p| PointFeature::from_object_point(&cd_m_o, p)).collect::<Result<_, _>>()?;
    let mut task = Task::with_capacity(8);
    let mut servo = Servo::builder().lambda(0.5).build()?;
    four_points(&mut task, &c_m_o, &desired)?;
    let mut failed = None;
    rows.push(time("ibvs 4 points, one iteration (features + task + law)", samples, batch, || {
        if let Err(e) = four_points(&mut task, black_box(&c_m_o), &desired).and_then(|()| Ok(servo.compute(&task)?)) {
            failed.get_or_insert(e);
        }
    }));
    let mut iterations = 0;
    rows.push(time("ibvs 4 points, whole run to ‖e‖ < 1e-6", run_samples, 1, || {
        match whole_run(&mut servo, &mut task, &desired) {
            Ok(k) => iterations = k,
            Err(e) => {
                failed.get_or_insert(e);
            }
        }
    }));

    // PBVS (cd_t_c, θu).
    let zero_t = TranslationFeature::cd_t_c(&Pose::identity())?;
    let zero_tu = ThetaUFeature::new(ThetaUKind::CdRc, vservo::nalgebra::Vector3::zeros())?;
    let mut pbvs = Task::with_capacity(6);
    let mut servo_p = Servo::builder().lambda(0.5).build()?;
    rows.push(time("pbvs cd_t_c + θu, one iteration", samples, batch, || {
        let mut step = || -> Result<()> {
            let cd_m_c = cd_m_o * black_box(&c_m_o).inverse();
            pbvs.clear();
            pbvs.push(&TranslationFeature::cd_t_c(&cd_m_c)?, &zero_t, Selection::all())?;
            pbvs.push(&ThetaUFeature::from_cd_m_c(&cd_m_c)?, &zero_tu, Selection::all())?;
            servo_p.compute(&pbvs)?;
            Ok(())
        };
        if let Err(e) = step() {
            failed.get_or_insert(e);
        }
    }));

    // Six moments of a rectangle.
    let m_c_m_o = Pose::new(vservo::nalgebra::Vector3::new(0.05, -0.03, 0.9), ThetaU::from_degrees(8.0, -6.0, 30.0));
    let m_cd_m_o = Pose::from_translation(vservo::nalgebra::Vector3::new(0.0, 0.0, 0.5));
    let rectangle = PlanarPolygon::new(vec![
        vservo::nalgebra::Point3::new(-0.15, -0.1, 0.0),
        vservo::nalgebra::Point3::new(0.15, -0.1, 0.0),
        vservo::nalgebra::Point3::new(0.15, 0.1, 0.0),
        vservo::nalgebra::Point3::new(-0.15, 0.1, 0.0),
    ])?;
    let kind = MomentKind::Region;
    let norm = MomentNormalization::from_desired_polygon(&m_cd_m_o, &rectangle, kind)?;
    let m_desired = SixMomentFeatures::from_polygon(&m_cd_m_o, &rectangle, kind, &norm, InvariantChoice::Symmetric)?;
    let mut image = ImagePolygon { vertices: Vec::with_capacity(8), plane: InverseDepthPlane::default() };
    let mut moments = Moments::new(SIX_FEATURES_ORDER)?;
    let mut m_task = Task::with_capacity(6);
    let mut servo_m = Servo::builder().lambda(0.5).build()?;
    rows.push(time("6 moments, one iteration", samples, batch, || {
        let mut step = || -> Result<()> {
            rectangle.project_into(black_box(&m_c_m_o), &mut image)?;
            moments.fill_region(&image.vertices)?;
            let s = SixMomentFeatures::from_moments(&moments, &image.plane, &norm, InvariantChoice::Symmetric)?;
            m_task.clear();
            m_task.push(&s, &m_desired, Selection::all())?;
            servo_m.compute(&m_task)?;
            Ok(())
        };
        if let Err(e) = step() {
            failed.get_or_insert(e);
        }
    }));

    // Priority stack: centring point over the 4 points, law only.
    let mut t1 = Task::with_capacity(2);
    let centre = PointFeature::from_object_point(&c_m_o, &vservo::nalgebra::Point3::origin())?;
    t1.push(&centre, &PointFeature::new(0.0, 0.0, 1.0)?, Selection::all())?;
    let mut t2 = Task::with_capacity(8);
    four_points(&mut t2, &c_m_o, &desired)?;
    let mut stack = PriorityStack::new(StackConfig::default())?;
    rows.push(time("priority stack, centring point + 4 points, law only", samples, batch, || {
        let levels = [Level::new(black_box(&t1)), Level::new(black_box(&t2))];
        if let Err(e) = stack.compute(&levels) {
            failed.get_or_insert(e.into());
        }
    }));

    // A sweep of the default scenario.
    let scenario: Scenario = crate::source::load(builtin::DEFAULT)?.scenario;
    let centre_pose = scenario.desired_pose().unwrap_or_else(|| scenario.initial_pose());
    let r = Ranges {
        translation: crate::sweep::DEFAULT_TRANSLATION,
        rotation_deg: crate::sweep::DEFAULT_ROTATION_DEG,
        seed: 0,
    };
    let name = if quick {
        "sweep of 20 samples (default scenario, all cores)"
    } else {
        "sweep of 1000 samples (default scenario, all cores)"
    };
    rows.push(time(name, sweep_samples, 1, || {
        let n: usize = (0..sweep_size)
            .into_par_iter()
            .map(|i| run_sample(&scenario, &(centre_pose * displacement(&r, i)), i).iterations)
            .sum();
        black_box(n);
    }));
    if let Some(e) = failed {
        return Err(e.context("a workload failed"));
    }
    Ok((rows, iterations))
}

fn human(s: f64) -> String {
    if s < 1e-6 {
        format!("{:.1} ns", s * 1e9)
    } else if s < 1e-3 {
        format!("{:.3} µs", s * 1e6)
    } else if s < 1.0 {
        format!("{:.3} ms", s * 1e3)
    } else {
        format!("{s:.3} s")
    }
}

/// `vservo bench [--quick]`.
pub fn bench(quick: bool) -> Result<()> {
    let (rows, iterations) = measure(quick)?;
    let w = rows.iter().map(|r| r.name.chars().count()).max().unwrap_or(0);
    println!("{:<w$}  {:>7}  {:>12}  {:>12}", "workload", "samples", "median", "min");
    for r in &rows {
        println!("{:<w$}  {:>7}  {:>12}  {:>12}", r.name, r.samples, human(r.median), human(r.min));
    }
    println!(
        "whole run: {iterations} iterations; {} threads for the sweep; release build: {}",
        rayon::current_num_threads(),
        if cfg!(debug_assertions) { "no (timings are not representative)" } else { "yes" }
    );
    Ok(())
}
