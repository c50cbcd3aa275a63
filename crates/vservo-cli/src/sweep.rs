//! `vservo sweep`: a Monte Carlo study of the convergence domain.
//!
//! Sample `i` starts from an initial pose drawn around each scheme's
//! desired pose in the robot's own degrees of freedom ([`sample`]); a
//! sample whose tracked points are not all in the image at the start is an
//! invalid start, counted apart and left out of the success rate. The
//! outputs are written by [`output`]; shards are merged by [`merge`].

mod merge;
mod output;
mod sample;

use std::io::IsTerminal as _;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use vservo::Pose;
use vservo::sim::scenario::Scenario;

use crate::edit::plan;
use crate::run::open_output;
use output::{Row, outcome_columns};
use vservo::report::model::{SampleOutcome, SweepData, SweepSample};
use vservo::report::render_sweep_into;

pub use merge::merge;
pub use sample::{Motion, displacement, offset, run_sample};

/// Default translation range (m per axis) without `[sweep]` or flag.
pub const DEFAULT_TRANSLATION: f64 = 0.1;
/// Default largest rotation angle (°) without `[sweep]` or flag.
pub const DEFAULT_ROTATION_DEG: f64 = 45.0;

/// The command-line settings of a sweep.
#[derive(Debug, Clone, Default)]
pub struct SweepArgs {
    /// Scenario file or built-in name.
    pub scenario: Option<String>,
    /// Number of initial poses.
    pub samples: usize,
    /// Random seed (flag).
    pub seed: Option<u64>,
    /// Translation range (flag, m per axis).
    pub translation: Option<f64>,
    /// Rotation range (flag, degrees).
    pub rotation_deg: Option<f64>,
    /// `--compare`, once per key (several keys: their grid).
    pub compare: Vec<String>,
    /// `--out`.
    pub out: Option<std::path::PathBuf>,
    /// `--threads` (default: all cores).
    pub threads: Option<usize>,
    /// `--shard I/N`: run only the `I`-th of `N` slices of the samples.
    pub shard: Option<Shard>,
}

/// One of `count` deterministic slices of the samples: slice `index`
/// (`0 ≤ index < count`) holds the samples `i` with
/// `index·S/count ≤ i < (index+1)·S/count` (`S` = `--samples`). Every sample
/// has its own seed, so the shards together run exactly the samples of the
/// unsharded sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which slice, from 0.
    pub index: usize,
    /// Number of slices.
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` with `0 ≤ I < N`.
    pub fn parse(text: &str) -> Result<Self> {
        let bad =
            || anyhow::anyhow!("bad --shard {text}: I/N with 0 ≤ I < N, for instance 0/4 (the first of 4 slices)");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// The sample range `[start, end)` of this slice of `samples`.
    pub fn range(&self, samples: usize) -> (usize, usize) {
        let cut = |j: usize| ((j as u128 * samples as u128) / self.count as u128) as usize;
        (cut(self.index), cut(self.index + 1))
    }
}

/// File written next to `sweep.csv` by a sharded sweep: the settings
/// `vservo sweep merge` needs.
pub const SHARD_FILE: &str = "shard.toml";

/// The ranges and seed in force, and where they came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ranges {
    /// Translation range (m per axis).
    pub translation: f64,
    /// Largest rotation angle (°).
    pub rotation_deg: f64,
    /// Seed.
    pub seed: u64,
}

/// Flags win over the first scenario's `[sweep]`, then the defaults.
pub fn ranges(args: &SweepArgs, scenarios: &[&Scenario]) -> Result<Ranges> {
    let table = scenarios.iter().find_map(|s| s.sweep);
    let r = Ranges {
        translation: args.translation.or(table.map(|t| t.translation)).unwrap_or(DEFAULT_TRANSLATION),
        rotation_deg: args.rotation_deg.or(table.map(|t| t.rotation_deg)).unwrap_or(DEFAULT_ROTATION_DEG),
        seed: args.seed.or(table.map(|t| t.seed)).unwrap_or(0),
    };
    if !(r.translation.is_finite() && r.translation >= 0.0) {
        bail!("bad --translation {}: a distance in metres, 0 or more (for instance 0.2)", r.translation);
    }
    if !(r.rotation_deg.is_finite() && (0.0..=180.0).contains(&r.rotation_deg)) {
        bail!("bad --rotation-deg {}: an angle in degrees from 0 to 180 (for instance 60)", r.rotation_deg);
    }
    Ok(r)
}

/// The largest `--samples`: every sample's row is kept for the report
/// and the CSV file (about 200 bytes each).
pub const MAX_SAMPLES: usize = 1_000_000;

/// The largest `--threads` (each thread has its own stack).
pub const MAX_THREADS: usize = 1024;

fn progress(total: u64) -> ProgressBar {
    let target =
        if std::io::stderr().is_terminal() { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
    let bar = ProgressBar::with_draw_target(Some(total), target);
    if let Ok(style) =
        ProgressStyle::with_template("{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} runs ({per_sec}, eta {eta})")
    {
        bar.set_style(style);
    }
    bar
}

/// `vservo sweep`.
pub fn sweep(args: &SweepArgs) -> Result<()> {
    if args.samples == 0 {
        bail!("bad --samples 0: the number of initial poses must be at least 1");
    }
    if args.samples > MAX_SAMPLES {
        bail!(
            "bad --samples {}: at most {MAX_SAMPLES} initial poses per scheme (every sample is kept in memory \
             for the report)",
            args.samples
        );
    }
    if let Some(n) = args.threads.filter(|n| *n > MAX_THREADS) {
        bail!("bad --threads {n}: at most {MAX_THREADS} (default: one per core)");
    }
    let plan = plan(args.scenario.as_deref(), &args.compare)?;
    let scenarios: Vec<&Scenario> = plan.variants.iter().map(|v| &v.loaded.scenario).collect();
    let r = ranges(args, &scenarios)?;
    let out = args.out.clone().unwrap_or_else(|| plan.default_out.join("sweep"));
    let pool = match args.threads {
        Some(0) => bail!("bad --threads 0: at least 1 thread (default: one per core)"),
        Some(n) => rayon::ThreadPoolBuilder::new().num_threads(n).build().context("cannot start the threads")?,
        None => rayon::ThreadPoolBuilder::new().build().context("cannot start the threads")?,
    };
    let staging = open_output(&out)?;
    let warnings = output::warnings(&plan.variants);
    for w in &warnings {
        eprintln!("warning: {w}");
    }

    // The centre of each scheme's samples: its desired pose (or its
    // initial pose when the goal is given as feature values), and the
    // degrees of freedom of its robot.
    let centres: Vec<(Pose, Motion)> =
        scenarios.iter().map(|s| (s.desired_pose().unwrap_or_else(|| s.initial_pose()), Motion::of(s))).collect();
    let (start, end) = args.shard.map_or((0, args.samples), |s| s.range(args.samples));
    let jobs: Vec<(usize, usize)> = (0..scenarios.len()).flat_map(|k| (start..end).map(move |i| (k, i))).collect();
    let bar = progress(jobs.len() as u64);
    let t0 = Instant::now();
    let rows: Vec<Row> = pool.install(|| {
        jobs.par_iter()
            .map(|&(k, i)| {
                let (cd_m_o, motion) = centres[k];
                let row = match motion.initial_pose(&r, i, &cd_m_o) {
                    Ok(c_m_o) => {
                        let (rotation_deg, distance) = offset(&c_m_o, &cd_m_o);
                        let run = run_sample(scenarios[k], &c_m_o, i);
                        let error = run.message.filter(|_| run.outcome == SampleOutcome::Error);
                        Row {
                            scheme: k,
                            sample: i,
                            c_m_o,
                            rotation_deg,
                            distance,
                            outcome: run.outcome,
                            iterations: run.iterations,
                            final_error: run.final_error,
                            error,
                        }
                    }
                    Err(e) => Row {
                        scheme: k,
                        sample: i,
                        c_m_o: cd_m_o,
                        rotation_deg: f64::NAN,
                        distance: f64::NAN,
                        outcome: SampleOutcome::Error,
                        iterations: 0,
                        final_error: f64::NAN,
                        error: Some(e),
                    },
                };
                bar.inc(1);
                row
            })
            .collect()
    });
    let elapsed = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let threads = pool.current_num_threads();

    let labels: Vec<String> = plan.variants.iter().map(|v| v.label.clone()).collect();
    let errors: Vec<&Row> = rows.iter().filter(|r| r.error.is_some()).collect();
    let outcomes = outcome_columns(!errors.is_empty());
    let mut settings = output::settings(args.samples, &r, &plan.variants);
    settings.push(("wall time".to_string(), format!("{elapsed:.2} s on {threads} threads")));
    settings.extend(warnings.into_iter().map(|w| ("warning".to_string(), w)));
    let data = SweepData {
        title: if plan.comparison {
            format!("sweep: {}", labels.join(", "))
        } else {
            format!("sweep: {}", plan.variants[0].loaded.scenario.name)
        },
        schemes: labels.clone(),
        outcomes,
        samples: rows
            .iter()
            .map(|r| SweepSample {
                scheme: r.scheme,
                sample: r.sample,
                rotation_deg: r.rotation_deg,
                distance: r.distance,
                outcome: r.outcome,
                iterations: r.iterations,
                final_error: r.final_error,
            })
            .collect(),
        rotation_max_deg: r.rotation_deg,
        settings,
        scenarios: plan.variants.iter().map(|v| (v.label.clone(), v.loaded.text.clone())).collect(),
    };
    let dir = staging.path().to_path_buf();
    let csv_path = dir.join("sweep.csv");
    std::fs::write(&csv_path, output::csv(&rows, &labels, plan.comparison))
        .with_context(|| format!("cannot write {}", csv_path.display()))?;
    let mut names = vec!["sweep.csv".to_string()];
    if let Some(shard) = args.shard {
        let path = dir.join(SHARD_FILE);
        std::fs::write(&path, merge::shard_toml(args, &r, shard, start, end)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
        names.push(SHARD_FILE.to_string());
    }
    names.extend(render_sweep_into(&dir, &data)?);
    staging.commit(&names).with_context(|| format!("cannot write the output folder {}", out.display()))?;

    // The table.
    if let Some(shard) = args.shard {
        println!(
            "shard {}/{}: samples {start}..{end} of {} (merge the shards with `vservo sweep merge DIR...`)",
            shard.index, shard.count, args.samples
        );
    }
    println!(
        "sweep: {} samples per scheme, translation ±{} m per axis, rotation ≤ {}°, seed {}",
        args.samples, r.translation, r.rotation_deg, r.seed
    );
    for (k, v) in &data.settings[1..3] {
        println!("  {k}: {v}");
    }
    print!("{}", output::table(&data));
    if let Some(first) = errors.first() {
        eprintln!(
            "warning: {} run(s) could not be simulated (outcome `error`); the first: {}",
            errors.len(),
            first.error.as_deref().unwrap_or("")
        );
    }
    println!("{} runs in {elapsed:.2} s on {threads} threads; files in {}", rows.len(), out.display());
    println!("report: {}", out.join(vservo::report::REPORT_HTML).display());
    Ok(())
}
