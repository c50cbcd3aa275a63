//! `vservo run`: one scenario, or several overlaid (`--compare`), to CSV
//! files, plots and `report.html`.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use rayon::prelude::*;
use vservo::sim::runner::{RunOptions, RunResult, Simulation};

use crate::convert;
use crate::edit::plan;
use crate::frames;
use crate::source::Loaded;
use vservo::report::{self, ReportInput, RunData, Staging};

/// A file-name-safe version of `label`.
pub fn slug(label: &str) -> String {
    let s: String = label
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '_' { c } else { '_' })
        .collect();
    let s = s.trim_matches('_').to_string();
    if s.is_empty() { "run".into() } else { s }
}

/// Opens the output folder for writing (all or nothing): fails now, before
/// anything runs, when it cannot be written.
pub fn open_output(out: &Path) -> Result<Staging> {
    Staging::new(out).with_context(|| format!("cannot write the output folder {}", out.display()))
}

/// Runs `loaded` with everything recorded, including the smallest
/// eigenvalue of `L̂⁺L` at every iteration (`RunOptions::analysis`). An
/// iteration whose eigen-decomposition does not converge has no value there
/// (and is not plotted); the run itself is unaffected.
///
/// With the camera in the loop, frames are kept every `every` iterations
/// (`--frames every=N`), or often enough for the report's animation.
fn simulate(loaded: &Loaded, every: Option<usize>) -> Result<(RunResult, RunData, Option<String>)> {
    let s = &loaded.scenario;
    let mut sim = Simulation::new(s).with_context(|| format!("cannot set up the simulation of `{}`", s.name))?;
    let frames_every = frames::period(&sim, every)?;
    let result = sim
        .run(RunOptions { record: true, analysis: true, frames_every })
        .with_context(|| format!("the simulation of `{}` failed", s.name))?;
    let mut data = convert::run_data(&sim, s, &loaded.text, &result);
    data.camera = frames::camera_frames(&sim, &result.frames)
        .with_context(|| format!("cannot draw the frames of `{}`", s.name))?;
    let warnings: Vec<String> =
        s.warnings().iter().map(|w| format!("{}: key `{}`: {}", s.name, w.key, w.message)).collect();
    Ok((result, data, (!warnings.is_empty()).then(|| warnings.join("\nwarning: "))))
}

/// `vservo run`.
///
/// `frames`: `--frames every=N`, also write every N-th frame as a PNG file
/// in `frames/` (`frames-LABEL/` in a comparison).
pub fn run(scenario: Option<&str>, out: Option<&Path>, compare: &[String], frames: Option<usize>) -> Result<()> {
    let plan = plan(scenario, compare)?;
    let out = out.map(Path::to_path_buf).unwrap_or_else(|| plan.default_out.clone());
    let staging = open_output(&out)?;
    let t0 = Instant::now();
    let runs: Vec<(RunResult, RunData, Option<String>)> =
        plan.variants.par_iter().map(|v| simulate(&v.loaded, frames)).collect::<Result<_>>()?;
    let elapsed = t0.elapsed();
    for w in runs.iter().filter_map(|r| r.2.as_ref()) {
        eprintln!("warning: {w}");
    }
    let dir = staging.path().to_path_buf();
    let mut names = Vec::new();
    let mut frame_dirs = Vec::new();
    let mut write = |name: String, bytes: &[u8]| -> Result<()> {
        std::fs::write(dir.join(&name), bytes)
            .with_context(|| format!("cannot write {}", dir.join(&name).display()))?;
        names.push(name);
        Ok(())
    };
    for (v, (result, _, _)) in plan.variants.iter().zip(&runs) {
        let suffix = if plan.comparison { format!("-{}", v.slug) } else { String::new() };
        if let Some(rec) = &result.recording {
            write(format!("trajectory{suffix}.csv"), rec.trajectory_csv().as_bytes())?;
            write(format!("image_points{suffix}.csv"), rec.image_points_csv().as_bytes())?;
        }
        write(format!("scenario{suffix}.toml"), v.loaded.text.as_bytes())?;
        if frames.is_some() {
            frame_dirs.push(format!("frames{suffix}"));
            frames::write_frames(&dir.join(frame_dirs.last().map_or("frames", String::as_str)), &result.frames)?;
        }
    }
    names.extend(frame_dirs);
    let labelled: Vec<(String, RunData)>;
    let input = if plan.comparison {
        labelled = plan.variants.iter().zip(&runs).map(|(v, (_, d, _))| (v.label.clone(), d.clone())).collect();
        ReportInput::Comparison(&labelled)
    } else {
        ReportInput::Single(&runs[0].1)
    };
    names.extend(report::render_report_into(staging.path(), &input)?);
    staging.commit(&names).with_context(|| format!("cannot write the output folder {}", out.display()))?;

    // The summary.
    if plan.comparison {
        let w = plan.variants.iter().map(|v| v.label.chars().count()).max().unwrap_or(0).max(6);
        println!("{:<w$}  {:<18}  {:>10}  {:>10}", "run", "outcome", "iterations", "final ‖e‖");
        for (v, (r, _, _)) in plan.variants.iter().zip(&runs) {
            println!("{:<w$}  {:<18}  {:>10}  {:>10.3e}", v.label, r.outcome.name(), r.iterations, r.final_error);
        }
    } else {
        let (r, _, _) = &runs[0];
        let s = &plan.variants[0].loaded.scenario;
        println!("scenario:   {}", s.name);
        println!("outcome:    {} ({})", r.outcome.name(), r.message);
        println!("iterations: {} ({:.2} s simulated)", r.iterations, r.iterations as f64 * s.dt);
        println!("final ‖e‖:  {:.3e}", r.final_error);
    }
    println!("computed in {:.2} s; files in {}", elapsed.as_secs_f64(), out.display());
    println!("report:     {}", out.join(report::REPORT_HTML).display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slugs() {
        assert_eq!(slug("interaction=mean"), "interaction_mean");
        assert_eq!(slug("a/b c"), "a_b_c");
        assert_eq!(slug("///"), "run");
    }
}
