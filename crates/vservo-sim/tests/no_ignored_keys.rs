//! Issue 10: "`check` never accepts a key that the run ignores". Every
//! built-in scenario is mutated by every setting of a table below; a
//! mutation `check` accepts must change the run (outcome, iteration count,
//! final error or final pose). An accepted setting with no effect is a
//! setting the run silently ignores, the defect this test exists to catch.

use toml::{Table, Value};
use vservo_sim::{
    runner::{RunOptions, RunResult, Simulation},
    scenario::{Scenario, builtin},
};

/// What a run leaves behind, bit for bit.
fn fingerprint(r: &RunResult) -> (String, usize, u64, [u64; 6]) {
    let t = r.final_c_m_o.translation;
    let tu = r.final_c_m_o.theta_u().0;
    let p = [t.x, t.y, t.z, tu.x, tu.y, tu.z].map(f64::to_bits);
    (format!("{:?}", r.outcome), r.iterations, r.final_error.to_bits(), p)
}

fn run(s: &Scenario) -> Option<RunResult> {
    let mut sim = Simulation::new(s).ok()?;
    sim.run(RunOptions { record: false, analysis: false, frames_every: 0 }).ok()
}

fn table<'a>(t: &'a mut Table, key: &str) -> &'a mut Table {
    t.entry(key).or_insert_with(|| Value::Table(Table::new())).as_table_mut().expect("a table")
}

fn set(path: &'static str, value: &'static str) -> Mutation {
    Mutation { name: format!("{path} = {value}"), apply: Box::new(move |t| set_path(t, path, value)) }
}

fn parse_value(v: &str) -> Value {
    toml::from_str::<Table>(&format!("v = {v}")).expect("a TOML value")["v"].clone()
}

fn set_path(t: &mut Table, path: &str, value: &str) {
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts.pop().expect("a key");
    let mut cur = t;
    for p in parts {
        cur = table(cur, p);
    }
    cur.insert(last.to_string(), parse_value(value));
}

/// Sets `key = value` on every `[[feature]]`.
fn on_features(key: &'static str, value: &'static str) -> Mutation {
    Mutation {
        name: format!("feature.{key} = {value}"),
        apply: Box::new(move |t| {
            if let Some(Value::Array(fs)) = t.get_mut("feature") {
                for f in fs.iter_mut().filter_map(Value::as_table_mut) {
                    f.insert(key.to_string(), parse_value(value));
                }
            }
        }),
    }
}

struct Mutation {
    name: String,
    apply: Box<dyn Fn(&mut Table)>,
}

/// The settings tried. Left out: those whose effect depends on what the
/// run meets, not on the scenario's structure (`run_through_local_minimum`
/// acts only at a local minimum, `rank_threshold` only when `L̂` is that
/// ill-conditioned, a speed limit, the saturation rule or `anti_windup`
/// only when a limit is reached) and the `[noise] seed`, which acts when
/// a noise does (a seed with nothing random gets a warning); each has its
/// own test.
fn mutations() -> Vec<Mutation> {
    vec![
        set("control.interaction", "\"desired\""),
        set("control.interaction", "\"mean\""),
        set("control.gain", "0.3"),
        set("control.gain", "{ adaptive = [2.0, 0.4, 30.0] }"),
        set("control.inverse", "\"damped-least-squares\""),
        set("control.inverse", "\"transpose\""),
        set("control.damping", "0.3"),
        set("control.integral", "0.05"),
        set("control.feed_forward", "\"known\""),
        set("control.feed_forward", "\"kalman\""),
        set("control.continuity", "3.0"),
        set("control.broyden", "{ alpha = 0.5 }"),
        set("control.broyden", "{ initial = \"current\" }"),
        set("control.learning", "{ samples = 30 }"),
        set("control.learning", "{ at = \"start\" }"),
        set("control.projector", "{ large = [0.001, 0.01] }"),
        set("noise.pixel_sigma", "0.5"),
        set("noise.estimated_camera", "{ px = 880.0, py = 720.0, u0 = 330.0, v0 = 232.0 }"),
        set("pose.source", "\"estimated\""),
        set("divergence_error", "1e-4"),
        on_features("depth", "\"desired\""),
        on_features("depth", "{ constant = 0.4 }"),
        on_features("param", "\"normalized\""),
        on_features("invariants", "\"non-symmetric\""),
        on_features("form", "\"inverse-rho\""),
        set("image.noise_sigma", "6.0"),
        set("image.blur_sigma", "1.5"),
        set("image.supersampling", "1"),
        set("image.dot_radius", "0.012"),
    ]
}

/// Accepted settings that have no effect on one built-in for a reason of
/// its data, not of its structure: (scenario, setting, why).
const DATA_DEPENDENT: &[(&str, &str, &str)] = &[(
    "stack-tracking-kalman",
    "control.continuity = 3.0",
    "starts at the desired pose: the first command is zero, there is no jump to smooth",
)];

#[test]
fn every_setting_check_accepts_changes_the_run() {
    let mut ignored = Vec::new();
    let mut tried = 0;
    for name in builtin::names() {
        let text = builtin::get(name).expect("built in").text;
        let mut base_table: Table = toml::from_str(text).expect("TOML");
        // 60 iterations show every structural effect and keep the test short.
        let cap = base_table["max_iterations"].as_integer().expect("an integer").min(60);
        base_table.insert("max_iterations".into(), Value::Integer(cap));
        let base_scenario = Scenario::from_toml(&toml::to_string(&base_table).expect("TOML"), name).expect("valid");
        // A run that stops at once (a singular start) cannot show effects.
        let Some(base) = run(&base_scenario).filter(|r| r.iterations > 1) else { continue };
        for m in mutations() {
            let mut t = base_table.clone();
            (m.apply)(&mut t);
            if t == base_table {
                continue;
            }
            let Ok(s) = Scenario::from_toml(&toml::to_string(&t).expect("serialises"), name) else { continue };
            tried += 1;
            // A setting that makes the run fail to start is an effect too.
            let Some(r) = run(&s) else { continue };
            let excused = DATA_DEPENDENT.iter().any(|(n, k, _)| *n == name && *k == m.name);
            if fingerprint(&r) == fingerprint(&base) && !excused {
                ignored.push(format!("{name}: {}", m.name));
            }
        }
    }
    assert!(tried > 200, "only {tried} accepted mutations: the table no longer reaches the built-ins");
    assert!(ignored.is_empty(), "accepted by check but without effect on the run:\n{}", ignored.join("\n"));
}
