//! `vservo sweep`: a Monte Carlo study of the convergence domain.
//!
//! Sample `i` displaces the desired pose `cd_m_o` by `D_i`:
//! `c_m_o = cd_m_o · D_i`, i.e. the object frame is moved by a
//! translation uniform in `±translation` per axis (m, object axes) and
//! rotated about its origin by an angle uniform in `[0, rotation_deg]`
//! about a uniformly random axis — the camera is displaced *around the
//! target*, so that the target stays roughly in view. The angle of `D_i` is
//! the angle between the initial and desired camera orientations. `D_i`
//! depends only on the seed and `i` (its own generator, seeded from both),
//! so the samples are the same whatever the thread scheduling and, with
//! `--compare`, the same displacement is applied to every scheme's own
//! desired pose.

use std::io::IsTerminal as _;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use vservo::core::testing::Lcg;
use vservo::sim::runner::{RunOptions, Simulation};
use vservo::sim::scenario::Scenario;
use vservo::{Pose, ThetaU};

use crate::run::{open_output, plan};
use vservo::report::model::{SampleOutcome, SweepData, SweepSample};
use vservo::report::render_sweep_into;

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
    /// `--compare`.
    pub compare: Option<String>,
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

fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// The displacement `D_i` of sample `i` (object frame): translation uniform
/// in `±translation` per axis, rotation by an angle uniform in
/// `[0, rotation_deg]` about a uniform random axis.
pub fn displacement(r: &Ranges, i: usize) -> Pose {
    let mut rng = Lcg::new(splitmix64(r.seed ^ splitmix64(i as u64)));
    let t = rng.vector3(r.translation);
    let [x, y, z] = loop {
        let a = [rng.normal(), rng.normal(), rng.normal()];
        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        if n > 1e-6 {
            break a.map(|c| c / n);
        }
    };
    let angle = rng.range(0.0, r.rotation_deg.to_radians());
    Pose::new(t, ThetaU::new(x * angle, y * angle, z * angle))
}

/// Angle (°) between the initial and desired camera orientations, and
/// distance (m) between their centres.
pub fn offset(c_m_o: &Pose, cd_m_o: &Pose) -> (f64, f64) {
    let cd_m_c = *cd_m_o * c_m_o.inverse();
    (cd_m_c.theta_u().angle().to_degrees(), cd_m_c.translation.norm())
}

/// The largest `--samples`: every sample's row is kept for the report
/// and the CSV file (about 200 bytes each).
pub const MAX_SAMPLES: usize = 1_000_000;

/// The largest `--threads` (each thread has its own stack).
pub const MAX_THREADS: usize = 1024;

/// One finished sample.
#[derive(Debug, Clone)]
struct Row {
    scheme: usize,
    sample: usize,
    c_m_o: Pose,
    rotation_deg: f64,
    distance: f64,
    outcome: SampleOutcome,
    iterations: usize,
    final_error: f64,
    error: Option<String>,
}

pub(crate) fn run_sample(s: &Scenario, c_m_o: &Pose) -> (SampleOutcome, usize, f64, Option<String>) {
    let mut sim = match Simulation::with_initial_pose(s, c_m_o) {
        Ok(sim) => sim,
        Err(e) => return (SampleOutcome::Error, 0, f64::NAN, Some(e.to_string())),
    };
    match sim.run(RunOptions { record: false, analysis: false, frames_every: 0 }) {
        Ok(r) => (SampleOutcome::Run(r.outcome), r.iterations, r.final_error, None),
        Err(e) => (SampleOutcome::Error, 0, f64::NAN, Some(e.to_string())),
    }
}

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

fn csv(rows: &[Row], labels: &[String], comparison: bool) -> String {
    use std::fmt::Write as _;
    let mut out = String::with_capacity(rows.len() * 120 + 128);
    if comparison {
        out.push_str("scheme,");
    }
    out.push_str("sample,tx,ty,tz,tux,tuy,tuz,rotation_deg,distance,outcome,iterations,final_error\n");
    for r in rows {
        if comparison {
            let l = &labels[r.scheme];
            if l.contains(',') || l.contains('"') {
                let _ = write!(out, "\"{}\",", l.replace('"', "\"\""));
            } else {
                let _ = write!(out, "{l},");
            }
        }
        let t = r.c_m_o.translation;
        let tu = r.c_m_o.theta_u().0;
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{:e}",
            r.sample,
            t.x,
            t.y,
            t.z,
            tu.x,
            tu.y,
            tu.z,
            r.rotation_deg,
            r.distance,
            r.outcome,
            r.iterations,
            r.final_error
        );
    }
    out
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
    let plan = plan(args.scenario.as_deref(), args.compare.as_deref())?;
    let scenarios: Vec<&Scenario> = plan.variants.iter().map(|v| &v.loaded.scenario).collect();
    let r = ranges(args, &scenarios)?;
    let out = args.out.clone().unwrap_or_else(|| plan.default_out.join("sweep"));
    let pool = match args.threads {
        Some(0) => bail!("bad --threads 0: at least 1 thread (default: one per core)"),
        Some(n) => rayon::ThreadPoolBuilder::new().num_threads(n).build().context("cannot start the threads")?,
        None => rayon::ThreadPoolBuilder::new().build().context("cannot start the threads")?,
    };
    let staging = open_output(&out)?;

    // The centre of each scheme's samples: its desired pose (or its
    // initial pose when the goal is given as feature values).
    let centres: Vec<(Pose, bool)> = scenarios
        .iter()
        .map(|s| match s.desired_pose() {
            Some(p) => (p, true),
            None => (s.initial_pose(), false),
        })
        .collect();
    let (start, end) = args.shard.map_or((0, args.samples), |s| s.range(args.samples));
    let displacements: Vec<Pose> = (start..end).map(|i| displacement(&r, i)).collect();
    let jobs: Vec<(usize, usize)> = (0..scenarios.len()).flat_map(|k| (start..end).map(move |i| (k, i))).collect();
    let bar = progress(jobs.len() as u64);
    let t0 = Instant::now();
    let rows: Vec<Row> = pool.install(|| {
        jobs.par_iter()
            .map(|&(k, i)| {
                let (cd_m_o, _) = centres[k];
                let c_m_o = cd_m_o * displacements[i - start];
                let (rotation_deg, distance) = offset(&c_m_o, &cd_m_o);
                let (outcome, iterations, final_error, error) = run_sample(scenarios[k], &c_m_o);
                bar.inc(1);
                Row { scheme: k, sample: i, c_m_o, rotation_deg, distance, outcome, iterations, final_error, error }
            })
            .collect()
    });
    let elapsed = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let threads = pool.current_num_threads();

    let labels: Vec<String> = plan.variants.iter().map(|v| v.label.clone()).collect();
    let errors: Vec<&Row> = rows.iter().filter(|r| r.error.is_some()).collect();
    // The error column only when some sample failed.
    let outcomes: Vec<SampleOutcome> =
        SampleOutcome::ALL.into_iter().filter(|o| *o != SampleOutcome::Error || !errors.is_empty()).collect();
    let mut settings = vec![
        ("samples".to_string(), format!("{} per scheme", args.samples)),
        ("translation".to_string(), format!("uniform in ±{} m per axis (object frame)", r.translation)),
        ("rotation".to_string(), format!("uniform in [0, {}]° about a uniform random axis", r.rotation_deg)),
        ("seed".to_string(), r.seed.to_string()),
        ("initial pose".to_string(), "c_m_o = cd_m_o · D (the camera displaced around the target)".to_string()),
        ("wall time".to_string(), format!("{elapsed:.2} s on {threads} threads")),
    ];
    for (v, (_, has_goal)) in plan.variants.iter().zip(&centres) {
        if !has_goal {
            settings.push((
                format!("{}: centre", v.label),
                "no desired pose (desired feature values): samples drawn around the initial pose".into(),
            ));
        }
    }
    let data = SweepData {
        title: if plan.comparison {
            format!("sweep: {}", labels.join(", "))
        } else {
            format!("sweep: {}", plan.variants[0].loaded.scenario.name)
        },
        schemes: labels.clone(),
        outcomes: outcomes.clone(),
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
    std::fs::write(&csv_path, csv(&rows, &labels, plan.comparison))
        .with_context(|| format!("cannot write {}", csv_path.display()))?;
    let mut names = vec!["sweep.csv".to_string()];
    if let Some(shard) = args.shard {
        let path = dir.join(SHARD_FILE);
        std::fs::write(&path, shard_toml(args, &r, shard, start, end)?)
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
    let w = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0).max(6);
    let mut head = format!("{:<w$}  {:>8}", "scheme", "success");
    for o in &outcomes {
        head.push_str(&format!("  {:>w2$}", o.name(), w2 = o.name().len()));
    }
    head.push_str("  (outside the image at start)");
    println!("{head}");
    for (k, l) in labels.iter().enumerate() {
        let st = data.stats(k);
        let mut line = format!("{l:<w$}  {:>6.1} %", 100.0 * st.success_rate(&outcomes));
        for (o, c) in outcomes.iter().zip(&st.counts) {
            line.push_str(&format!("  {c:>w2$}", w2 = o.name().len()));
        }
        line.push_str(&format!("  ({})", st.outside_at_start));
        println!("{line}");
    }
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

/// The `shard.toml` of a shard: its slice and every setting that must be
/// equal across the shards of one sweep.
fn shard_toml(args: &SweepArgs, r: &Ranges, shard: Shard, start: usize, end: usize) -> Result<String> {
    let mut t = toml::Table::new();
    let int = |x: usize| i64::try_from(x).map(toml::Value::Integer);
    t.insert("index".into(), int(shard.index)?);
    t.insert("count".into(), int(shard.count)?);
    t.insert("samples".into(), int(args.samples)?);
    t.insert("start".into(), int(start)?);
    t.insert("end".into(), int(end)?);
    // The seed as text: a u64 does not fit TOML's i64.
    t.insert("seed".into(), toml::Value::String(r.seed.to_string()));
    t.insert("translation".into(), toml::Value::Float(r.translation));
    t.insert("rotation_deg".into(), toml::Value::Float(r.rotation_deg));
    if let Some(sc) = &args.scenario {
        t.insert("scenario".into(), toml::Value::String(sc.clone()));
    }
    if let Some(c) = &args.compare {
        t.insert("compare".into(), toml::Value::String(c.clone()));
    }
    Ok(toml::to_string(&t)?)
}

/// A shard output read back by `vservo sweep merge`.
#[derive(Debug, Clone)]
struct ShardOutput {
    dir: std::path::PathBuf,
    shard: Shard,
    start: usize,
    end: usize,
    /// Everything that must agree across shards.
    key: (usize, String, String, String, Option<String>, Option<String>),
    header: String,
    lines: Vec<String>,
}

fn read_shard(dir: &std::path::Path) -> Result<ShardOutput> {
    let path = dir.join(SHARD_FILE);
    let text = std::fs::read_to_string(&path).with_context(|| {
        format!("cannot read {} (is {} the output of `vservo sweep --shard`?)", path.display(), dir.display())
    })?;
    let t: toml::Table = text.parse().with_context(|| format!("{}: not a shard file", path.display()))?;
    let int = |k: &str| -> Result<usize> {
        t.get(k)
            .and_then(toml::Value::as_integer)
            .and_then(|x| usize::try_from(x).ok())
            .with_context(|| format!("{}: missing or bad `{k}`", path.display()))
    };
    let text_of = |k: &str| t.get(k).map(|v| v.to_string());
    let opt = |k: &str| t.get(k).and_then(toml::Value::as_str).map(str::to_string);
    let (index, count, samples, start, end) =
        (int("index")?, int("count")?, int("samples")?, int("start")?, int("end")?);
    let shard = Shard { index, count };
    if index >= count || shard.range(samples) != (start, end) {
        bail!("{}: inconsistent slice {index}/{count} of {samples} samples ({start}..{end})", path.display());
    }
    let key = (
        samples,
        text_of("seed").unwrap_or_default(),
        text_of("translation").unwrap_or_default(),
        text_of("rotation_deg").unwrap_or_default(),
        opt("scenario"),
        opt("compare"),
    );
    let csv_path = dir.join("sweep.csv");
    let body = std::fs::read_to_string(&csv_path).with_context(|| format!("cannot read {}", csv_path.display()))?;
    let mut it = body.lines();
    let header = it.next().with_context(|| format!("{}: empty", csv_path.display()))?.to_string();
    let lines: Vec<String> = it.map(str::to_string).collect();
    let per_scheme = end - start;
    if per_scheme == 0 && !lines.is_empty() || per_scheme > 0 && !lines.len().is_multiple_of(per_scheme) {
        bail!("{}: {} rows is not a multiple of the shard's {per_scheme} samples", csv_path.display(), lines.len());
    }
    Ok(ShardOutput { dir: dir.to_path_buf(), shard, start, end, key, header, lines })
}

/// Parses the sample rows of a merged `sweep.csv` for the report (the
/// last six columns: rotation_deg, distance, outcome, iterations,
/// final_error; a leading scheme label with `--compare`).
fn parse_sample(line: &str, scheme: usize, sample: usize) -> Result<SweepSample> {
    let cols: Vec<&str> = line.rsplitn(6, ',').collect();
    let bad = || anyhow::anyhow!("bad sweep.csv row: {line}");
    if cols.len() < 6 {
        return Err(bad());
    }
    let outcome = SampleOutcome::ALL.into_iter().find(|o| o.to_string() == cols[2]).ok_or_else(bad)?;
    Ok(SweepSample {
        scheme,
        sample,
        rotation_deg: cols[4].parse().map_err(|_| bad())?,
        distance: cols[3].parse().map_err(|_| bad())?,
        outcome,
        iterations: cols[1].parse().map_err(|_| bad())?,
        final_error: cols[0].parse().map_err(|_| bad())?,
    })
}

/// `vservo sweep merge DIR...`: combines the outputs of the `N` shards of
/// one sweep (`vservo sweep ... --shard I/N`, `I = 0..N`) into one sweep
/// output; its `sweep.csv` has the bytes of the unsharded sweep's.
pub fn merge(dirs: &[std::path::PathBuf], out: Option<&std::path::Path>) -> Result<()> {
    if dirs.is_empty() {
        bail!("nothing to merge: give the output folders of the shards, e.g. `vservo sweep merge out/s0 out/s1`");
    }
    let mut shards = dirs.iter().map(|d| read_shard(d)).collect::<Result<Vec<_>>>()?;
    shards.sort_by_key(|s| s.shard.index);
    let first = shards[0].clone();
    let count = first.shard.count;
    for s in &shards {
        if s.key != first.key || s.shard.count != count || s.header != first.header {
            bail!("{} and {} are shards of different sweeps", first.dir.display(), s.dir.display());
        }
    }
    let have: Vec<usize> = shards.iter().map(|s| s.shard.index).collect();
    if have != (0..count).collect::<Vec<_>>() {
        let missing: Vec<String> = (0..count).filter(|i| !have.contains(i)).map(|i| i.to_string()).collect();
        bail!(
            "need each of the {count} shards exactly once: got {:?}{}",
            have,
            if missing.is_empty() { String::new() } else { format!(", missing {}", missing.join(", ")) }
        );
    }
    let (samples, _, _, _, scenario, compare) = first.key.clone();
    let plan = plan(scenario.as_deref(), compare.as_deref())?;
    let schemes = plan.variants.len();
    let mut text = String::with_capacity(shards.iter().map(|s| s.lines.len() * 120).sum::<usize>() + 128);
    text.push_str(&first.header);
    text.push('\n');
    let mut samples_out = Vec::with_capacity(samples * schemes);
    for k in 0..schemes {
        for s in &shards {
            let m = s.end - s.start;
            if s.lines.len() != m * schemes {
                bail!("{}: {} rows, expected {} ({schemes} schemes)", s.dir.display(), s.lines.len(), m * schemes);
            }
            for (j, line) in s.lines[k * m..(k + 1) * m].iter().enumerate() {
                text.push_str(line);
                text.push('\n');
                samples_out.push(parse_sample(line, k, s.start + j)?);
            }
        }
    }
    let scenarios: Vec<&Scenario> = plan.variants.iter().map(|v| &v.loaded.scenario).collect();
    let seed: u64 = first.key.1.trim_matches('"').parse().context("bad seed in shard.toml")?;
    let args = SweepArgs {
        scenario: scenario.clone(),
        samples,
        seed: Some(seed),
        translation: first.key.2.parse().ok(),
        rotation_deg: first.key.3.parse().ok(),
        compare: compare.clone(),
        ..SweepArgs::default()
    };
    let r = ranges(&args, &scenarios)?;
    let out = out.map(std::path::Path::to_path_buf).unwrap_or_else(|| plan.default_out.join("sweep"));
    let staging = open_output(&out)?;
    let labels: Vec<String> = plan.variants.iter().map(|v| v.label.clone()).collect();
    let any_error = samples_out.iter().any(|s| s.outcome == SampleOutcome::Error);
    let outcomes: Vec<SampleOutcome> =
        SampleOutcome::ALL.into_iter().filter(|o| *o != SampleOutcome::Error || any_error).collect();
    let settings = vec![
        ("samples".to_string(), format!("{samples} per scheme")),
        ("translation".to_string(), format!("uniform in ±{} m per axis (object frame)", r.translation)),
        ("rotation".to_string(), format!("uniform in [0, {}]° about a uniform random axis", r.rotation_deg)),
        ("seed".to_string(), r.seed.to_string()),
        ("initial pose".to_string(), "c_m_o = cd_m_o · D (the camera displaced around the target)".to_string()),
        ("shards".to_string(), format!("{count} merged")),
    ];
    let data = SweepData {
        title: if plan.comparison {
            format!("sweep: {}", labels.join(", "))
        } else {
            format!("sweep: {}", plan.variants[0].loaded.scenario.name)
        },
        schemes: labels,
        outcomes,
        samples: samples_out,
        rotation_max_deg: r.rotation_deg,
        settings,
        scenarios: plan.variants.iter().map(|v| (v.label.clone(), v.loaded.text.clone())).collect(),
    };
    let dir = staging.path().to_path_buf();
    let csv_path = dir.join("sweep.csv");
    std::fs::write(&csv_path, &text).with_context(|| format!("cannot write {}", csv_path.display()))?;
    let mut names = vec!["sweep.csv".to_string()];
    names.extend(render_sweep_into(&dir, &data)?);
    staging.commit(&names).with_context(|| format!("cannot write the output folder {}", out.display()))?;
    println!("merged {count} shards: {samples} samples per scheme, {} schemes; files in {}", schemes, out.display());
    println!("report: {}", out.join(vservo::report::REPORT_HTML).display());
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn displacements_are_reproducible_and_in_range() {
        let r = Ranges { translation: 0.2, rotation_deg: 60.0, seed: 7 };
        let cd_m_o = Pose::from_translation_tu_deg([0.0, 0.0, 0.75], [0.0, 0.0, 0.0]);
        let mut max_angle: f64 = 0.0;
        for i in 0..500 {
            let d = displacement(&r, i);
            assert_eq!(d, displacement(&r, i));
            assert!(d.translation.iter().all(|x| x.abs() <= 0.2));
            let angle = d.theta_u().angle().to_degrees();
            assert!(angle <= 60.0 + 1e-9);
            max_angle = max_angle.max(angle);
            let c_m_o = cd_m_o * d;
            let (rot, dist) = offset(&c_m_o, &cd_m_o);
            assert!((rot - angle).abs() < 1e-6, "{rot} vs {angle}");
            assert!(dist.is_finite());
        }
        assert!(max_angle > 50.0);
        let other = Ranges { seed: 8, ..r };
        assert_ne!(displacement(&r, 0), displacement(&other, 0));
        assert_ne!(displacement(&r, 0), displacement(&r, 1));
    }

    #[test]
    fn shards_partition_the_samples() {
        for samples in [1, 7, 100, 1001] {
            for count in [1, 2, 3, 4, 7, 16] {
                let mut next = 0;
                for index in 0..count {
                    let (a, b) = Shard { index, count }.range(samples);
                    assert_eq!(a, next);
                    assert!(b >= a);
                    next = b;
                }
                assert_eq!(next, samples);
            }
        }
        assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
        for bad in ["4/4", "1", "a/2", "0/0", "-1/3"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
