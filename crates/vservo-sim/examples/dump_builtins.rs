//! Runs every built-in scenario with recording and prints every recorded
//! number (round-trip precision), one line per row, to compare two builds
//! of the workspace:
//!
//! ```sh
//! cargo run -p vservo-sim --example dump_builtins > after.txt
//! ```
//!
//! Each row prints `‖e‖`, the commanded and applied screws, `c_m_o` (t,
//! θu), the condition number and rank of `Ĵ`, `s` and `e`.

use vservo_sim::{
    runner::{RunOptions, Simulation},
    scenario::{Scenario, builtin},
};

fn main() {
    for b in builtin::ALL {
        let s = Scenario::from_toml(b.text, b.name).expect("a built-in parses");
        let mut sim = Simulation::new(&s).expect("a built-in builds");
        let r = sim.run(RunOptions { record: true, analysis: false, frames_every: 0 }).expect("a built-in runs");
        println!("# {} {} {}", b.name, r.outcome, r.iterations);
        let Some(rec) = r.recording else { continue };
        for row in rec.iter() {
            let t = row.c_m_o.translation;
            let tu = row.c_m_o.theta_u().0;
            let mut line = format!("{} {:?} {:?} {}", row.iter, row.e_norm, row.condition, row.rank);
            let values = row.commanded.iter().chain(row.applied.iter()).chain(t.iter()).chain(tu.iter());
            for x in values.chain(row.s).chain(row.e) {
                line.push_str(&format!(" {x:?}"));
            }
            println!("{line}");
        }
    }
}
