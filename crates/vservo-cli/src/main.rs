//! The `vservo` command-line tool: runs visual servoing scenarios (built in
//! or from TOML files), compares settings side by side, sweeps initial
//! poses to map the convergence domain, and writes CSV files, plots and a
//! self-contained HTML report. See `docs/cli.md`.

mod bench;
mod calibrate;
mod check;
mod convert;
mod edit;
mod frames;
mod pose_cmd;
mod run;
mod source;
mod sweep;
mod track;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Result, bail};
use clap::{Parser, Subcommand};
use vservo::sim::scenario::builtin;

/// Visual servoing simulations with plots and an HTML report.
///
/// Without a command, runs the default built-in scenario (4-point IBVS)
/// into out/NAME/ (NAME: the scenario name) and prints where the report is.
#[derive(Debug, Parser)]
#[command(name = "vservo", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scenario (file or built-in name) and write its CSV files, plots and report.html.
    Run {
        /// Scenario file (.toml) or built-in scenario name (see `vservo list`); default: the default built-in.
        scenario: Option<String>,
        /// Output folder (default: out/NAME/, where NAME is the scenario name; out/NAME/compare-KEY/ with --compare).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Run once per value of a scenario key and overlay the runs, e.g.
        /// control.interaction=current,desired,mean or scenario=NAME1,NAME2;
        /// repeat for several keys (their grid).
        #[arg(long, value_name = "KEY=V1,V2,...")]
        compare: Vec<String>,
        /// Camera in the loop: also write every N-th rendered frame as frames/frame_IIIIII.png.
        #[arg(long, value_name = "every=N", value_parser = frames::parse_every)]
        frames: Option<usize>,
    },
    /// Camera calibration (grid images or CSV views) or hand-eye calibration (see docs/calibration.md).
    #[command(subcommand)]
    Calibrate(calibrate::CalibrateCommand),
    /// Track dots or region moments through a sequence of image files; CSV out (see docs/images.md).
    #[command(subcommand)]
    Track(track::TrackCommand),
    /// List the built-in scenarios, one line each.
    List,
    /// Print a built-in scenario's TOML (to copy and edit).
    Show {
        /// Built-in scenario name (see `vservo list`).
        name: String,
    },
    /// Validate a scenario file and explain every problem.
    Check {
        /// Scenario file (.toml) or built-in scenario name.
        file: String,
    },
    /// Monte Carlo study of the convergence domain: many initial poses around the desired one, in parallel.
    #[command(args_conflicts_with_subcommands = true)]
    Sweep {
        /// `merge`: combine shard outputs.
        #[command(subcommand)]
        action: Option<SweepAction>,
        /// Scenario file (.toml) or built-in scenario name; default: the default built-in.
        scenario: Option<String>,
        /// Number of initial poses (per scheme).
        #[arg(long, short = 'n', default_value_t = 100, value_name = "N")]
        samples: usize,
        /// Random seed (default: the scenario's [sweep] seed, else 0).
        #[arg(long, value_name = "S")]
        seed: Option<u64>,
        /// Largest translation offset per axis, in metres (default: [sweep] translation, else 0.1).
        #[arg(long, value_name = "M", allow_negative_numbers = true)]
        translation: Option<f64>,
        /// Largest rotation angle, in degrees (default: [sweep] rotation_deg, else 45).
        #[arg(long, value_name = "D", allow_negative_numbers = true)]
        rotation_deg: Option<f64>,
        /// Sweep once per value of a scenario key on the same samples, e.g.
        /// control.interaction=current,desired,mean or scenario=NAME1,NAME2;
        /// repeat for several keys (their grid).
        #[arg(long, value_name = "KEY=V1,V2,...")]
        compare: Vec<String>,
        /// Output folder (default: out/NAME/sweep/).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Worker threads (default: one per core).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Run only slice I of N (0 ≤ I < N) of the samples; merge the outputs with `vservo sweep merge`.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
    },
    /// Time the standard workloads (IBVS iteration and run, PBVS, moments, stack, sweep): median and minimum.
    Bench {
        /// A few samples only (seconds instead of a minute; numbers are rough).
        #[arg(long)]
        quick: bool,
    },
    /// Camera pose from 2D-3D points (CSV header X,Y,Z,u,v: object metres, pixels); JSON on stdout.
    Pose {
        /// The intrinsics: a scenario's [camera] table as a file of its own (px, py, u0, v0, width, height, kud, kdu).
        #[arg(long, value_name = "CAMERA.toml")]
        camera: PathBuf,
        /// The correspondences, header X,Y,Z,u,v.
        #[arg(long, value_name = "POINTS.csv")]
        points: PathBuf,
        /// The estimator.
        #[arg(long, value_enum, default_value_t = pose_cmd::Method::Vvs)]
        method: pose_cmd::Method,
        /// Inlier threshold of p3p-ransac, pixels (default 2).
        #[arg(long, value_name = "PX", allow_negative_numbers = true)]
        ransac_threshold: Option<f64>,
    },
    /// Homography x2 ≃ H x1 from point matches (CSV header u1,v1,u2,v2, pixels); JSON on stdout.
    Homography {
        /// The matches, header u1,v1,u2,v2.
        #[arg(long, value_name = "MATCHES.csv")]
        points: PathBuf,
        /// With the intrinsics, H is computed in normalised coordinates and decomposed (R as θu, t/d, n).
        #[arg(long, value_name = "CAMERA.toml")]
        camera: Option<PathBuf>,
    },
}

#[derive(Debug, Subcommand)]
enum SweepAction {
    /// Combine the outputs of `vservo sweep ... --shard I/N` (every I from 0 to N-1) into one sweep output.
    Merge {
        /// The shards' output folders.
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// Output folder (default: out/NAME/sweep/).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
}

fn list() {
    let w = builtin::names().map(str::len).max().unwrap_or(0);
    for b in builtin::ALL {
        let default = if b.name == builtin::DEFAULT { " (default)" } else { "" };
        println!("{:<w$}  {}{default}", b.name, b.summary);
    }
}

fn show(name: &str) -> Result<()> {
    match builtin::get(name) {
        Some(b) => {
            print!("{}", b.text);
            if !b.text.ends_with('\n') {
                println!();
            }
            Ok(())
        }
        None => bail!("unknown built-in scenario `{name}`. Built-in scenarios: {}", source::builtin_names()),
    }
}

fn check_command(file: &str) -> Result<bool> {
    let (origin, text) = source::read(file)?;
    match check::check(&text, &origin) {
        Ok(s) => {
            println!(
                "{origin}: ok: scenario `{}`, {} target(s), {} feature(s), at most {} iterations of {} s",
                s.name,
                s.targets.len(),
                s.features.len(),
                s.max_iterations,
                s.dt
            );
            for w in s.warnings() {
                eprintln!("warning: {origin}: key `{}`: {}", w.key, w.message);
            }
            Ok(true)
        }
        Err(r) => {
            let n = r.problems.len();
            eprintln!(
                "error: {origin}: {n} problem{}{}:",
                if n == 1 { "" } else { "s" },
                if r.incomplete { " (more may be hidden behind the last one)" } else { "" }
            );
            for p in &r.problems {
                eprintln!("  {p}");
            }
            Ok(false)
        }
    }
}

fn dispatch(cli: Cli) -> Result<bool> {
    match cli.command {
        None => run::run(None, None, &[], None)?,
        Some(Command::Run { scenario, out, compare, frames }) => {
            run::run(scenario.as_deref(), out.as_deref(), &compare, frames)?
        }
        Some(Command::Calibrate(cmd)) => calibrate::calibrate(&cmd)?,
        Some(Command::Track(cmd)) => track::track(&cmd)?,
        Some(Command::List) => list(),
        Some(Command::Bench { quick }) => bench::bench(quick)?,
        Some(Command::Show { name }) => show(&name)?,
        Some(Command::Check { file }) => return check_command(&file),
        Some(Command::Sweep { action: Some(SweepAction::Merge { dirs, out }), .. }) => {
            sweep::merge(&dirs, out.as_deref())?
        }
        Some(Command::Sweep {
            action: None,
            scenario,
            samples,
            seed,
            translation,
            rotation_deg,
            compare,
            out,
            threads,
            shard,
        }) => {
            let shard = shard.as_deref().map(sweep::Shard::parse).transpose()?;
            sweep::sweep(&sweep::SweepArgs {
                scenario,
                samples,
                seed,
                translation,
                rotation_deg,
                compare,
                out,
                threads,
                shard,
            })?
        }
        Some(Command::Pose { camera, points, method, ransac_threshold }) => {
            pose_cmd::pose(&camera, &points, method, ransac_threshold)?
        }
        Some(Command::Homography { points, camera }) => pose_cmd::homography(&points, camera.as_deref())?,
    }
    Ok(true)
}

/// Exit status of a command stopped by SIGINT or SIGTERM (128 + SIGINT).
const INTERRUPTED: i32 = 130;

fn main() -> ExitCode {
    // An interrupted run or sweep leaves no staging folder behind; its
    // output folder keeps its previous content.
    let _ = ctrlc::set_handler(|| {
        vservo::report::output::remove_all_staging();
        eprintln!("interrupted: nothing was written");
        std::process::exit(INTERRUPTED);
    });
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if e.kind() == clap::error::ErrorKind::InvalidSubcommand => {
            let _ = e.print();
            eprintln!(
                "\nCommands: run, list, show, check, sweep, pose, homography, calibrate, track, bench (see `vservo --help`); to run a scenario: `vservo run FILE|NAME`."
            );
            return ExitCode::from(2);
        }
        Err(e) => e.exit(),
    };
    match dispatch(cli) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
