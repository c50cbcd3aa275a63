//! Issue 10, catalogue item 4: joint-limit avoidance on every robot with
//! joint coordinates. The free camera and the arms have their built-ins;
//! here the pan-tilt head, whose tilt is redundant for a task that only
//! centres the target's `x`.

use vservo_sim::{
    runner::{Outcome, RunOptions, RunResult, Simulation},
    scenario::Scenario,
};

const HEAD: &str = r#"
name = "pan-tilt-tilt-limit"
dt = 0.04
max_iterations = 600
stop_error = 1e-6

[camera]
px = 800.0
py = 800.0
u0 = 320.0
v0 = 240.0
width = 640
height = 480

[robot]
kind = "pan-tilt"
q0_deg = [0.0, 85.0]          # tilt 85°: inside the last 10 % of [-90, 90]°

[initial]
t = [0.3, 0.0, 2.0]
tu_deg = [0.0, 0.0, 0.0]

[desired]
values = [0.0]

[[target]]
kind = "points"
points = [[0.0, 0.0, 0.0]]

[[feature]]
kind = "point"
select = ["x"]                # one row: the tilt is left free
"#;

fn run(text: &str) -> (RunResult, Vec<f64>) {
    let s = Scenario::from_toml(text, "test").unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(&s).unwrap_or_else(|e| panic!("{e}"));
    let r = sim.run(RunOptions { record: true, analysis: false, frames_every: 0 }).unwrap_or_else(|e| panic!("{e}"));
    let tilt = r.recording.as_ref().expect("recorded").iter().map(|row| row.q[1].to_degrees()).collect();
    (r, tilt)
}

#[test]
fn pan_tilt_joint_limits_pull_the_redundant_tilt_out_of_its_limit_zone() {
    let (free, tilt_free) = run(HEAD);
    let (avoid, tilt_avoid) = run(&format!("{HEAD}\n[[secondary]]\nkind = \"joint-limits\"\n"));
    for r in [&free, &avoid] {
        assert_eq!(r.outcome, Outcome::Converged, "{}", r.message);
    }
    let (end_free, end_avoid) = (*tilt_free.last().expect("rows"), *tilt_avoid.last().expect("rows"));
    println!("tilt: 85° -> {end_free:.2}° without avoidance, {end_avoid:.2}° with");
    // Activation at 90 − 0.1 · 180 = 72°.
    assert!(end_free > 80.0, "the task alone leaves the tilt near its limit: {end_free}");
    // Measured 83.80° and 72.29°: avoidance brings the tilt to the edge of
    // its activation zone.
    assert!((72.0..73.0).contains(&end_avoid), "avoidance moves it out: {end_avoid}");
}
