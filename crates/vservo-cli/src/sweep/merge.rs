//! Sharded sweeps: the `shard.toml` a shard writes next to its
//! `sweep.csv`, and `vservo sweep merge`, which combines the shards of one
//! sweep into the output of the unsharded sweep.

use anyhow::{Context, Result, bail};
use vservo::report::model::{SampleOutcome, SweepData, SweepSample};
use vservo::report::render_sweep_into;
use vservo::sim::scenario::Scenario;

use super::output::{outcome_columns, settings};
use super::{Ranges, SHARD_FILE, Shard, SweepArgs, ranges};
use crate::edit::plan;
use crate::run::open_output;

/// The `shard.toml` of a shard: its slice and every setting that must be
/// equal across the shards of one sweep.
pub(super) fn shard_toml(args: &SweepArgs, r: &Ranges, shard: Shard, start: usize, end: usize) -> Result<String> {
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
    if !args.compare.is_empty() {
        t.insert(
            "compare".into(),
            toml::Value::Array(args.compare.iter().map(|c| toml::Value::String(c.clone())).collect()),
        );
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
    key: (usize, String, String, String, Option<String>, Vec<String>),
    header: String,
    lines: Vec<String>,
}

/// The `compare` entry of a shard file: an array of `--compare` arguments
/// (a single string in shards written before `--compare` was repeatable).
fn compare_of(t: &toml::Table, path: &std::path::Path) -> Result<Vec<String>> {
    match t.get("compare") {
        None => Ok(Vec::new()),
        Some(toml::Value::String(s)) => Ok(vec![s.clone()]),
        Some(toml::Value::Array(a)) => a
            .iter()
            .map(|v| v.as_str().map(str::to_string).with_context(|| format!("{}: bad `compare`", path.display())))
            .collect(),
        Some(_) => bail!("{}: bad `compare`", path.display()),
    }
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
        compare_of(&t, &path)?,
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
    let outcome = SampleOutcome::from_name(cols[2]).ok_or_else(bad)?;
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
    let plan = plan(scenario.as_deref(), &compare)?;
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
    let outcomes = outcome_columns(any_error);
    let mut settings = settings(samples, &r, &plan.variants);
    settings.push(("shards".to_string(), format!("{count} merged")));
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
