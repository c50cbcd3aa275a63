//! The estimated interaction matrices and the secondary tasks of scenario
//! files on robots with joints (the built-ins exercise the free camera):
//! `interaction = "broyden" | "learned"` on the UR5e eye-in-hand arm, and
//! a joint `motion` projected by `I − Ĵ⁺Ĵ` on a one-point task.

use vservo_sim::{
    runner::{Outcome, RunOptions, Simulation},
    scenario::{Scenario, builtin},
};

fn arm() -> String {
    builtin::get("arm-eye-in-hand").expect("built in").text.to_string()
}

fn run(text: &str) -> (vservo_sim::runner::RunResult, Simulation) {
    let s = Scenario::from_toml(text, "t.toml").unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(&s).expect("builds");
    let r = sim.run(RunOptions { record: true, ..RunOptions::default() }).expect("runs");
    println!("{}: {} after {} iterations, ‖e‖ = {:.2e}", s.name, r.outcome, r.iterations, r.final_error);
    (r, sim)
}

/// On the arm, Broyden (from `L*`) and `L̂` learned at the goal both
/// converge, like the modelled `L`: `L̂` is `L` of the camera screw and the
/// law inverts `L̂ c_J`. Measured: 637 iterations with `L`, 637 with
/// Broyden, 661 learned; asserted: fewer than twice `L`'s.
#[test]
fn broyden_and_learned_converge_on_the_arm() {
    let (base, _) = run(&arm());
    assert_eq!(base.outcome, Outcome::Converged);
    for table in ["interaction = \"broyden\"\n", "interaction = \"learned\"\n"] {
        let text = arm().replace("[control]\n", &format!("[control]\n{table}"));
        let (r, sim) = run(&text);
        assert_eq!(r.outcome, Outcome::Converged, "{table}: {}", r.message);
        assert!(r.iterations < 2 * base.iterations, "{} vs {}", r.iterations, base.iterations);
        assert_eq!(sim.estimated_interaction().expect("estimate").shape(), (8, 6));
    }
}

/// A joint motion (5°/s on joint 0) in the null space of a one-point task
/// (rank 2 of 6 joints): the joints move differently from the run without
/// it (‖Δq̇‖ = 0.078 rad/s of the asked 0.087 at the first iteration;
/// asserted > half), while the point's first decrease `‖e₀‖ − ‖e₁‖` is
/// the same to 0.1% (measured 0.04%: `Ĵ P u₂ = 0`, the difference is of
/// second order in `dt`).
#[test]
fn joint_motion_acts_in_the_null_space_on_the_arm() {
    let one = arm()
        .replace(
            "points = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]]",
            "points = [[0.0, 0.0, 0.0]]",
        )
        .replace("max_iterations = 1500", "max_iterations = 2");
    let with = format!("{one}\n[[secondary]]\nkind = \"motion\"\njoint_velocity = [5.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n");
    let (a, _) = run(&one);
    let (b, _) = run(&with);
    let (ra, rb) = (a.recording.expect("rec"), b.recording.expect("rec"));
    let (qa, qb) = (ra.get(0).expect("row").q_dot, rb.get(0).expect("row").q_dot);
    let dq = qa.iter().zip(qb).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    let e = (ra.rows()[1].e_norm, rb.rows()[1].e_norm);
    println!("joint motion: ‖Δq̇‖ = {dq:.3e} rad/s, ‖e₁‖ {:.9e} vs {:.9e}", e.0, e.1);
    assert!(dq > 0.5 * 5f64.to_radians(), "{dq}");
    let e0 = ra.rows()[0].e_norm;
    assert_eq!(e0, rb.rows()[0].e_norm);
    assert!((e.0 - e.1).abs() < 1e-3 * (e0 - e.0), "{e:?} from {e0}");
}

/// The large projector on the arm (4 points, rank 6 with 6 joints): at the
/// first iteration (σ = 1, ‖e₀‖ = 0.375) it lets 89% of a joint motion
/// through (asserted > 50%), and the run converges (638 iterations).
#[test]
fn large_projector_on_the_arm() {
    let text = arm().replace("gain = 0.5", "gain = 0.5\nprojector = { large = [0.02, 0.2] }")
        + "\n[[secondary]]\nkind = \"motion\"\njoint_velocity = [5.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n";
    let s = Scenario::from_toml(&text, "t.toml").unwrap_or_else(|e| panic!("{e}"));
    let mut first = s.clone();
    first.max_iterations = 1;
    let mut sim = Simulation::new(&first).expect("builds");
    sim.run(RunOptions::default()).expect("runs");
    let p = sim.last_projection().expect("large projector");
    println!(
        "arm, large projector: σ = {}, fraction {:.3}, ‖e₀‖ = {:.3}",
        p.switch, p.secondary_fraction, p.error_norm
    );
    assert!(p.secondary_fraction > 0.5, "{p:?}");
    let (r, _) = run(&text);
    assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
}
