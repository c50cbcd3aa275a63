//! The Broyden estimate under pixel noise (issue 10, honest experiments):
//! the update divides the measured `Δs` by the step's motion, so near the
//! goal, where the camera slows down, pixel noise reaches `L̂` amplified;
//! the rate `α` sets how much of it stays. A study comparing Broyden with
//! the analytic `L` under noise must choose `α` knowingly.

use vservo_sim::{
    runner::{RunOptions, Simulation},
    scenario::{Scenario, builtin},
};

/// Mean `‖e‖` over the last 200 iterations of the built-in `ibvs-broyden`
/// edited by `edit`, with 0.5 px of noise (seed 11).
fn noisy_band(edit: impl Fn(&str) -> String) -> f64 {
    let text = edit(builtin::get("ibvs-broyden").expect("built in").text);
    let text = format!("{text}\n[noise]\nseed = 11\npixel_sigma = 0.5\n");
    let s = Scenario::from_toml(&text, "t.toml").unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(&s).expect("builds");
    let r = sim.run(RunOptions { record: true, analysis: false, frames_every: 0 }).expect("runs");
    let rows = r.recording.expect("recorded");
    let rows = rows.rows();
    assert_eq!(rows.len(), 1000, "noise keeps ‖e‖ above stop_error: every iteration runs");
    rows[rows.len() - 200..].iter().map(|row| row.e_norm).sum::<f64>() / 200.0
}

#[test]
fn the_error_band_under_noise_grows_with_the_broyden_rate() {
    let analytic = noisy_band(|t| {
        t.replace("interaction = \"broyden\"", "interaction = \"current\"").replace(
        "[control.broyden]\nalpha = 0.5          # rate of the update, in (0, 1]\ninitial = \"current\"  # L̂ starts from L at the start pose\n",
        "",
    )
    });
    let band = |alpha: f64| noisy_band(|t| t.replace("alpha = 0.5 ", &format!("alpha = {alpha} ")));
    let (slow, built_in, fast) = (band(0.01), band(0.5), band(1.0));
    println!(
        "0.5 px: mean ‖e‖ of the last 200 iterations: L {analytic:.3e}; Broyden α = 0.01 {slow:.3e}, α = 0.5 {built_in:.3e}, α = 1 {fast:.3e}"
    );
    // The analytic law's band is the noise floor. Measured: L 1.7e-3;
    // Broyden α = 0.01 7.5e-3 (4.3x), the built-in's α = 0.5 5.3e-2 (31x),
    // α = 1 1.1e-1 (66x) (docs/scenarios.md, ibvs-broyden).
    assert!(slow < 5.0 * analytic, "{slow} vs {analytic}");
    assert!(built_in > 20.0 * analytic, "{built_in} vs {analytic}");
    assert!(slow < built_in && built_in < fast, "{slow} {built_in} {fast}");
}
