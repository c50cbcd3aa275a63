//! The `vservo` binary end to end: the default run, `list`, `show` →
//! `check`, `run --compare`, small sweeps (alone, compared, reproducible).

#![allow(clippy::unwrap_used)] // tests may unwrap

mod common;

use common::{fresh_dir, tree, vservo};
use vservo::sim::scenario::builtin;

const PBVS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pbvs.toml");

/// No staging folder (`.NAME.tmp-...`) anywhere under `dir`.
fn no_leftovers(dir: &std::path::Path) {
    let t = tree(dir);
    assert!(t.iter().all(|p| !p.contains(".tmp-")), "leftover staging folder: {t:#?}");
}

#[test]
fn default_run_writes_the_report_and_a_summary() {
    let dir = fresh_dir("default");
    let r = vservo(&dir, &[]).ok();
    assert!(r.stdout.contains(&format!("scenario:   {}", builtin::DEFAULT)), "{}", r.stdout);
    assert!(r.stdout.contains("outcome:    converged"), "{}", r.stdout);
    assert!(r.stdout.contains("iterations:") && r.stdout.contains("final ‖e‖:"), "{}", r.stdout);
    let out = dir.join("out").join(builtin::DEFAULT);
    assert!(r.stdout.contains(&format!("report:     out/{}/report.html", builtin::DEFAULT)), "{}", r.stdout);
    for f in [
        "report.html",
        "trajectory.csv",
        "image_points.csv",
        "scenario.toml",
        "error.svg",
        "error.png",
        "error_norm.svg",
        "velocity.png",
        "image_trajectories.svg",
        "camera_trajectory.png",
        "conditioning.svg",
    ] {
        let p = out.join(f);
        assert!(p.is_file() && std::fs::metadata(&p).unwrap().len() > 100, "{} missing", p.display());
    }
    let traj = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert!(traj.starts_with("iter,time,e_norm,v0,"), "{}", &traj[..100]);
    let iterations: usize =
        r.stdout.lines().find_map(|l| l.strip_prefix("iterations: ")?.split(' ').next()?.parse().ok()).unwrap();
    assert_eq!(traj.lines().count(), iterations + 1);
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("converged") && html.contains("[[feature]]"), "summary and scenario text");
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"), "self-contained");
    no_leftovers(&dir);
    // Running again replaces the files in place.
    vservo(&dir, &["run", builtin::DEFAULT]).ok();
    no_leftovers(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn list_prints_every_builtin_once() {
    let dir = fresh_dir("list");
    let r = vservo(&dir, &["list"]).ok();
    let lines: Vec<&str> = r.stdout.lines().collect();
    assert_eq!(lines.len(), builtin::ALL.len(), "{}", r.stdout);
    for (b, line) in builtin::ALL.iter().zip(&lines) {
        assert!(line.starts_with(b.name) && line.contains(b.summary), "{line}");
    }
    assert!(lines[0].contains("(default)"));
    assert!(tree(&dir).is_empty(), "list writes nothing");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn show_then_check_round_trips_every_builtin() {
    let dir = fresh_dir("show-check");
    for b in builtin::ALL {
        let r = vservo(&dir, &["show", b.name]).ok();
        assert_eq!(r.stdout.trim_end(), b.text.trim_end());
        let file = dir.join(format!("{}.toml", b.name));
        std::fs::write(&file, &r.stdout).unwrap();
        let c = vservo(&dir, &["check", file.to_str().unwrap()]).ok();
        assert!(c.stdout.contains(": ok: scenario"), "{}", c.stdout);
        // The copy runs like the built-in.
        if b.name == builtin::DEFAULT {
            let out = dir.join("copy");
            vservo(&dir, &["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]).ok();
            assert!(out.join("report.html").is_file());
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn run_compare_overlays_the_runs() {
    let dir = fresh_dir("compare");
    let r = vservo(
        &dir,
        &["run", "ibvs-4-points", "--compare", "control.interaction=current,desired,mean", "--out", "cmp"],
    )
    .ok();
    for label in ["interaction=current", "interaction=desired", "interaction=mean"] {
        assert!(r.stdout.lines().any(|l| l.starts_with(label) && l.contains("converged")), "{}", r.stdout);
    }
    let out = dir.join("cmp");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<th>interaction=current</th><th>interaction=desired</th><th>interaction=mean</th>"));
    assert!(html.contains("interaction = &quot;mean&quot;"), "the varied scenario text is shown");
    for slug in ["interaction_current", "interaction_desired", "interaction_mean"] {
        for f in [format!("trajectory-{slug}.csv"), format!("image_points-{slug}.csv"), format!("scenario-{slug}.toml")]
        {
            assert!(out.join(&f).is_file(), "{f} missing: {:?}", tree(&out));
        }
    }
    // The mean and desired runs differ from the current one.
    let a = std::fs::read_to_string(out.join("trajectory-interaction_current.csv")).unwrap();
    let b = std::fs::read_to_string(out.join("trajectory-interaction_mean.csv")).unwrap();
    assert_ne!(a, b);
    // A numeric key and a key of a table the scenario does not have.
    let r = vservo(&dir, &["run", "--compare", "control.gain=0.3,1.0", "--out", "gain"]).ok();
    assert!(r.stdout.contains("gain=0.3") && r.stdout.contains("gain=1.0"), "{}", r.stdout);
    let r = vservo(&dir, &["run", "--compare", "noise.pixel_sigma=0,0.5", "--out", "noise"]).ok();
    assert!(r.stdout.contains("pixel_sigma=0.5"), "{}", r.stdout);
    no_leftovers(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
}

fn csv_rows(path: &std::path::Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path).unwrap().lines().map(|l| l.split(',').map(String::from).collect()).collect()
}

#[test]
fn small_sweep_writes_csv_and_report() {
    let dir = fresh_dir("sweep");
    let r = vservo(&dir, &["sweep", "ibvs-4-points", "--samples", "24", "--seed", "5"]).ok();
    assert!(r.stdout.contains("sweep: 24 samples per scheme"), "{}", r.stdout);
    assert!(r.stdout.lines().any(|l| l.starts_with("ibvs-4-points") && l.contains('%')), "{}", r.stdout);
    let out = dir.join("out/ibvs-4-points/sweep");
    let rows = csv_rows(&out.join("sweep.csv"));
    assert_eq!(rows[0].join(","), "sample,tx,ty,tz,tux,tuy,tuz,rotation_deg,distance,outcome,iterations,final_error");
    assert_eq!(rows.len(), 25);
    let outcomes = [
        "converged",
        "local-minimum",
        "feature-left-image",
        "diverged",
        "joint-limit",
        "iteration-limit",
        "invalid-start",
    ];
    for (i, row) in rows[1..].iter().enumerate() {
        assert_eq!(row[0], i.to_string());
        assert!(outcomes.contains(&row[9].as_str()), "{row:?}");
        let rot: f64 = row[7].parse().unwrap();
        assert!((0.0..=60.0 + 1e-9).contains(&rot), "{row:?}");
    }
    assert!(rows[1..].iter().any(|r| r[9] == "converged"), "some samples converge");
    for f in ["report.html", "sweep_rotation.svg", "sweep_rotation.png", "sweep_distance.png", "sweep_scatter.svg"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("id=\"success-rates\""));
    no_leftovers(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sweep_is_reproducible_whatever_the_threads() {
    let dir = fresh_dir("sweep-threads");
    let args = |t: &'static str, out: &'static str| {
        ["sweep", "--samples", "16", "--seed", "9", "--rotation-deg", "40", "--threads", t, "--out", out]
    };
    vservo(&dir, &args("1", "one")).ok();
    vservo(&dir, &args("2", "two")).ok();
    let a = std::fs::read_to_string(dir.join("one/sweep.csv")).unwrap();
    let b = std::fs::read_to_string(dir.join("two/sweep.csv")).unwrap();
    assert_eq!(a, b);
    vservo(&dir, &["sweep", "--samples", "16", "--seed", "10", "--out", "other"]).ok();
    assert_ne!(a, std::fs::read_to_string(dir.join("other/sweep.csv")).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sweep_compare_uses_the_same_samples_for_every_scheme() {
    let dir = fresh_dir("sweep-compare");
    let r = vservo(
        &dir,
        &["sweep", "--samples", "12", "--compare", "control.interaction=current,desired,mean", "--out", "k"],
    )
    .ok();
    for label in ["interaction=current", "interaction=desired", "interaction=mean"] {
        assert!(r.stdout.lines().any(|l| l.starts_with(label) && l.contains('%')), "{}", r.stdout);
    }
    let rows = csv_rows(&dir.join("k/sweep.csv"));
    assert!(rows[0][0] == "scheme" && rows[0][1] == "sample");
    assert_eq!(rows.len(), 1 + 3 * 12);
    // Same desired pose in the three schemes: same initial poses.
    for i in 0..12 {
        let poses: Vec<&[String]> = (0..3).map(|k| &rows[1 + k * 12 + i][1..9]).collect();
        assert!(poses[0] == poses[1] && poses[1] == poses[2], "sample {i}: {poses:?}");
    }
    // Schemes of different feature sets: IBVS and PBVS on the same samples.
    let r = vservo(
        &dir,
        &["sweep", "--samples", "12", "--compare", &format!("scenario=ibvs-4-points,{PBVS}"), "--out", "s"],
    )
    .ok();
    assert!(r.stdout.lines().any(|l| l.starts_with("pbvs-test")), "{}", r.stdout);
    // The PBVS file's [sweep] table sets the ranges and seed.
    assert!(r.stdout.contains("translation ±0.1 m per axis, rotation ≤ 30°, seed 3"), "{}", r.stdout);
    let rows = csv_rows(&dir.join("s/sweep.csv"));
    assert_eq!(rows.len(), 1 + 2 * 12);
    assert!(rows[1][0] == "ibvs-4-points" && rows[13][0] == "pbvs-test");
    assert_eq!(rows[1][2..9], rows[13][2..9], "same initial pose for both schemes");
    let html = std::fs::read_to_string(dir.join("s/report.html")).unwrap();
    assert!(html.contains("<th>pbvs-test</th>") && html.contains("<th>ibvs-4-points</th>"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Four shards (`--shard I/4`) merged by `vservo sweep merge` give the
/// unsharded sweep's `sweep.csv` byte for byte, and a report.
#[test]
fn four_shards_merged_equal_one_sweep_byte_for_byte() {
    let dir = fresh_dir("sweep-shards");
    let common = ["sweep", "--samples", "10", "--seed", "3", "--compare", "control.interaction=current,mean"];
    let mut whole: Vec<&str> = common.to_vec();
    whole.extend(["--out", "whole"]);
    vservo(&dir, &whole).ok();
    let names = ["s0", "s1", "s2", "s3"];
    let shards = ["0/4", "1/4", "2/4", "3/4"];
    for (name, shard) in names.iter().zip(shards) {
        let mut a: Vec<&str> = common.to_vec();
        a.extend(["--shard", shard, "--out", name]);
        let r = vservo(&dir, &a).ok();
        assert!(r.stdout.contains(&format!("shard {shard}")), "{}", r.stdout);
        assert!(dir.join(name).join("shard.toml").exists());
    }
    // Shards in any order.
    let r = vservo(&dir, &["sweep", "merge", "s2", "s0", "s3", "s1", "--out", "merged"]).ok();
    assert!(r.stdout.contains("merged 4 shards"), "{}", r.stdout);
    let a = std::fs::read(dir.join("whole/sweep.csv")).unwrap();
    let b = std::fs::read(dir.join("merged/sweep.csv")).unwrap();
    assert_eq!(String::from_utf8_lossy(&a), String::from_utf8_lossy(&b));
    assert!(dir.join("merged/report.html").exists());
    // A missing shard and mixed sweeps are refused.
    let e = vservo(&dir, &["sweep", "merge", "s0", "s1", "s3", "--out", "bad"]).failed();
    assert!(e.contains("missing 2"), "{e}");
    vservo(&dir, &["sweep", "--samples", "10", "--seed", "4", "--shard", "2/4", "--out", "other"]).ok();
    let e = vservo(&dir, &["sweep", "merge", "s0", "s1", "other", "s3", "--out", "bad"]).failed();
    assert!(e.contains("different sweeps"), "{e}");
    assert!(vservo(&dir, &["sweep", "--samples", "10", "--shard", "4/4"]).failed().contains("bad --shard"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `vservo bench --quick` runs every standard workload and prints its row
/// with a median and a minimum.
#[test]
fn bench_quick_prints_every_workload() {
    let dir = fresh_dir("bench");
    let r = vservo(&dir, &["bench", "--quick"]).ok();
    for name in [
        "ibvs 4 points, one iteration",
        "ibvs 4 points, whole run",
        "pbvs cd_t_c + θu, one iteration",
        "6 moments, one iteration",
        "priority stack",
        "sweep of 20 samples",
    ] {
        let line = r.stdout.lines().find(|l| l.starts_with(name)).unwrap_or_else(|| panic!("{name}: {}", r.stdout));
        let cols: Vec<&str> = line.split("  ").map(str::trim).filter(|c| !c.is_empty()).collect();
        let is_time = |c: &str| {
            c.split_once(' ')
                .is_some_and(|(x, u)| x.parse::<f64>().is_ok_and(|v| v > 0.0) && ["ns", "µs", "ms", "s"].contains(&u))
        };
        assert!(cols.len() >= 4 && cols[cols.len() - 2..].iter().all(|c| is_time(c)), "{line}");
    }
    assert!(r.stdout.contains("whole run: "), "{}", r.stdout);
    assert!(!r.stdout.contains("whole run: 0 iterations"), "{}", r.stdout);
    std::fs::remove_dir_all(&dir).unwrap();
}
