//! The report of a priority stack (`level` on `[[feature]]`): each level's
//! error is plotted beside `‖e‖` and its final value is in the summary.

#![allow(clippy::unwrap_used)] // tests may unwrap

mod common;

use common::{fresh_dir, vservo};

#[test]
fn a_stack_report_shows_each_levels_error() {
    let dir = fresh_dir("stack-report");
    vservo(&dir, &["run", "stack-tracking-kalman", "--out", "s"]).ok();
    let html = std::fs::read_to_string(dir.join("s/report.html")).unwrap();
    let row = html.split("final ‖e‖ per level").nth(1).unwrap_or_else(|| panic!("no per-level row"));
    let cell = &row[..row.find("</tr>").unwrap()];
    assert!(cell.contains("level 0: ") && cell.contains("level 1: "), "{cell}");
    let svg = std::fs::read_to_string(dir.join("s/error_norm.svg")).unwrap();
    assert!(svg.contains("(level 0)") && svg.contains("(level 1)"), "legend of the per-level curves");
    // A single task has neither.
    vservo(&dir, &["run", "ibvs-4-points", "--out", "p"]).ok();
    let html = std::fs::read_to_string(dir.join("p/report.html")).unwrap();
    assert!(!html.contains("per level"));
    let svg = std::fs::read_to_string(dir.join("p/error_norm.svg")).unwrap();
    assert!(!svg.contains("(level 0)"));
    std::fs::remove_dir_all(&dir).unwrap();
}
