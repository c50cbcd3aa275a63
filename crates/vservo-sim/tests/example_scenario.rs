//! The README's example scenario runs through the library API, writes its
//! CSV files and converges as the ideal case predicts.

use vservo_sim::{
    runner::{Outcome, RunOptions, Simulation},
    scenario::{Scenario, builtin},
};

fn example() -> Scenario {
    let b = builtin::get("ibvs-4-points").expect("built in");
    Scenario::from_toml(b.text, b.name).expect("valid")
}

#[test]
fn example_converges_and_writes_csv() {
    let s = example();
    let mut sim = Simulation::new(&s).expect("builds");
    let r = sim.run(RunOptions { record: true, analysis: false, frames_every: 0 }).expect("runs");
    println!("{:?} after {} iterations: {}", r.outcome, r.iterations, r.message);
    assert_eq!(r.outcome, Outcome::Converged);
    assert!(r.final_error < 1e-6);
    let rec = r.recording.expect("recorded");
    let dir = std::env::temp_dir().join(format!("vservo-example-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    rec.write_csv(&dir).expect("written");
    let traj = std::fs::read_to_string(dir.join("trajectory.csv")).expect("read");
    let header = traj.lines().next().expect("header");
    assert!(header.starts_with("iter,time,e_norm,v0,v1,v2,v3,v4,v5,a0,a1,a2,a3,a4,a5,tx,ty,tz,tux,tuy,tuz,s0,"));
    assert!(header.ends_with(",e6,e7"));
    assert_eq!(traj.lines().count(), r.iterations + 1);
    let pts = std::fs::read_to_string(dir.join("image_points.csv")).expect("read");
    assert_eq!(pts.lines().count(), 4 * r.iterations + 1);
    std::fs::remove_dir_all(&dir).ok();

    // The ideal case: e_k ≈ e_0 (1 − λ dt)^k.
    let (lambda, dt) = (0.5, 0.04);
    let e0 = rec.rows()[0].e_norm;
    let mut worst: f64 = 0.0;
    for i in 0..rec.len() {
        let predicted = e0 * (1.0f64 - lambda * dt).powi(i as i32);
        let rel = (rec.rows()[i].e_norm - predicted).abs() / predicted;
        worst = worst.max(rel);
    }
    println!("worst relative deviation of ‖e_k‖ from ‖e_0‖ (1 - λ dt)^k: {worst:.3e}");
    assert!(worst < 0.02, "{worst}");

    // Component by component: e_k ≈ e_0 (1 − λ dt)^k, each component within
    // 3 % of the predicted vector's norm (measured: 2.1 %; the norm alone: 0.6 %).
    let e_first: Vec<f64> = rec.get(0).expect("a first row").e.to_vec();
    let mut worst_vec: f64 = 0.0;
    for i in 0..rec.len() {
        let f = (1.0f64 - lambda * dt).powi(i as i32);
        let row = rec.get(i).expect("row i").e;
        let dev = row.iter().zip(&e_first).map(|(e, e0)| (e - e0 * f).powi(2)).sum::<f64>().sqrt();
        worst_vec = worst_vec.max(dev / (e0 * f));
    }
    println!("worst ‖e_k − e_0 (1 − λ dt)^k‖ / ‖e_0 (1 − λ dt)^k‖: {worst_vec:.3e}");
    assert!(worst_vec < 0.03, "{worst_vec}");
}
