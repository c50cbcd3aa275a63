//! `--compare KEY=V1,V2,...`, repeatable: the variants of a comparison
//! (the grid of several keys' values), their labels and short file names,
//! and their scenario text: the user's, with only the compared keys
//! rewritten (`toml_edit`), comments and layout kept.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use vservo::sim::scenario::{Scenario, ScenarioError};

use super::{Segment, join, parse_path, parse_value, plural, split_values};
use crate::source::{self, Loaded};

/// What one `--compare` varies.
#[derive(Debug, Clone, PartialEq)]
pub enum Compare {
    /// One scenario key set to each value in turn.
    Key {
        /// The dotted key as typed.
        key: String,
        /// The parsed key.
        path: Vec<Segment>,
        /// The values as typed.
        values: Vec<String>,
    },
    /// Several scenarios (files or built-in names), `scenario=A,B,...`.
    Scenarios(Vec<String>),
}

const COMPARE_FORM: &str = "expected KEY=V1,V2,... such as `control.interaction=current,desired,mean`, \
     `control.gain=0.2,0.5,1.0`, `noise.pixel_sigma=0,0.5` or `scenario=NAME1,NAME2` (built-in names or files)";

/// Parses the argument of one `--compare`; a value given twice is refused.
pub fn parse_compare(arg: &str) -> Result<Compare> {
    let Some((key, values)) = arg.split_once('=') else { bail!("bad --compare `{arg}`: {COMPARE_FORM}") };
    let key = key.trim();
    let values = split_values(values);
    if key.is_empty() || values.iter().any(String::is_empty) {
        bail!("bad --compare `{arg}`: {COMPARE_FORM}");
    }
    // Duplicates by value: `0.5` and `0.50` are the same gain.
    for (i, v) in values.iter().enumerate() {
        let same = |w: &String| if key == "scenario" { w == v } else { parse_value(w) == parse_value(v) };
        if let Some(w) = values[..i].iter().find(|w| same(w)) {
            bail!("bad --compare `{arg}`: `{v}` is given twice (as `{w}` and `{v}`): compare each value once");
        }
    }
    if key == "scenario" {
        return Ok(Compare::Scenarios(values));
    }
    let path = parse_path(key).map_err(|e| anyhow::anyhow!("bad --compare `{arg}`: {e}"))?;
    Ok(Compare::Key { key: key.to_string(), path, values })
}

/// Parses every `--compare`: at most one `scenario=...`, alone, and each
/// key once.
pub fn parse_compares(args: &[String]) -> Result<Vec<Compare>> {
    let all = args.iter().map(|a| parse_compare(a)).collect::<Result<Vec<_>>>()?;
    if all.len() > 1 && all.iter().any(|c| matches!(c, Compare::Scenarios(_))) {
        bail!(
            "--compare scenario=... cannot be combined with another --compare: compare scenarios, or keys of one \
             scenario (several keys run their grid)"
        );
    }
    for (i, c) in all.iter().enumerate() {
        if let Compare::Key { key, path, .. } = c
            && all[..i].iter().any(|d| matches!(d, Compare::Key { path: p, .. } if p == path))
        {
            bail!("--compare {key}=... is given twice: give every value of a key in one --compare");
        }
    }
    Ok(all)
}

/// The longest file-name suffix of a variant (`trajectory-SUFFIX.csv`).
pub const MAX_SLUG: usize = 60;

/// One scenario of a comparison, with its label.
#[derive(Debug, Clone)]
pub struct Variant {
    /// Label in tables and plot legends (`gain=0.2 interaction=mean`).
    pub label: String,
    /// Short, file-name-safe form of the label (`gain_0.2-interaction_mean`,
    /// at most [`MAX_SLUG`] characters, unique within its comparison).
    pub slug: String,
    /// The scenario.
    pub loaded: Loaded,
}

/// A scenario error without a position (used for a built-in's errors).
fn unlocated(e: &ScenarioError) -> String {
    match &e.key {
        Some(k) => format!("key `{k}`: {}", e.message),
        None => e.message.clone(),
    }
}

/// A file-name-safe form of `text`: ASCII letters, digits, `.`, `-`, and
/// `_` for anything else, runs of `_` collapsed.
fn safe(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        let c = if c.is_ascii_alphanumeric() || c == '.' || c == '-' { c } else { '_' };
        if !(c == '_' && out.ends_with('_')) {
            out.push(c);
        }
    }
    out.trim_matches('_').to_string()
}

/// The value typed on the command line as a `toml_edit` value (TOML syntax
/// when it parses, else a string), like [`parse_value`].
fn edit_value(raw: &str) -> toml_edit::Value {
    let raw = raw.trim();
    format!("v = {raw}\n")
        .parse::<toml_edit::DocumentMut>()
        .ok()
        .and_then(|d| d.get("v").and_then(toml_edit::Item::as_value).cloned())
        .unwrap_or_else(|| toml_edit::Value::from(raw))
}

/// Replaces `old` by `new`, keeping the spaces and comment around `old`.
fn replace_value(old: &mut toml_edit::Value, mut new: toml_edit::Value) {
    *new.decor_mut() = old.decor().clone();
    *old = new;
}

/// Sets `path` in `table` (a table or an inline table), creating missing
/// tables, keeping the text around the value it replaces.
fn set_text(
    table: &mut dyn toml_edit::TableLike,
    path: &[Segment],
    value: toml_edit::Value,
    walked: &str,
) -> Result<()> {
    let Some((s, rest)) = path.split_first() else { bail!("empty key") };
    let here = join(walked, s);
    if rest.is_empty() && s.index.is_none() {
        match table.get_mut(&s.name) {
            Some(toml_edit::Item::Value(old)) => replace_value(old, value),
            Some(_) => bail!("`{here}` is a table: give one of its keys"),
            None => {
                table.insert(&s.name, toml_edit::Item::Value(value));
            }
        }
        return Ok(());
    }
    if table.get(&s.name).is_none() {
        if s.index.is_some() {
            bail!("`{here}`: there is no `{}` array", s.name);
        }
        let mut t = toml_edit::Table::new();
        t.set_implicit(true);
        table.insert(&s.name, toml_edit::Item::Table(t));
    }
    let Some(child) = table.get_mut(&s.name) else { bail!("`{here}` cannot be created") };
    let Some(i) = s.index else {
        let Some(t) = child.as_table_like_mut() else { bail!("`{here}` is not a table") };
        return set_text(t, rest, value, &here);
    };
    let count = |n: usize| format!("`{here}`: the scenario has {n} `{}` entr{} (indices from 0)", s.name, plural(n));
    match child {
        toml_edit::Item::ArrayOfTables(a) => {
            let n = a.len();
            let Some(t) = a.get_mut(i) else { bail!("{}", count(n)) };
            if rest.is_empty() {
                bail!("`{here}` is a table: give one of its keys");
            }
            set_text(t, rest, value, &here)
        }
        toml_edit::Item::Value(toml_edit::Value::Array(a)) => {
            let n = a.len();
            let Some(v) = a.get_mut(i) else { bail!("{}", count(n)) };
            if rest.is_empty() {
                replace_value(v, value);
                return Ok(());
            }
            let Some(t) = v.as_inline_table_mut() else { bail!("`{here}` is not a table") };
            set_text(t, rest, value, &here)
        }
        _ => bail!("`{}` is not an array", s.name),
    }
}

/// `base` with each `(key, path, raw)` set, validated. The text is the
/// user's, with only those values rewritten.
pub fn with_values(base: &Loaded, edits: &[(&str, &[Segment], &str)]) -> Result<Loaded> {
    let mut doc: toml_edit::DocumentMut = match base.text.parse() {
        Ok(d) => d,
        Err(e) => bail!("the scenario does not parse as TOML: {e}"),
    };
    for (key, path, raw) in edits {
        if let Err(e) = set_text(doc.as_table_mut(), path, edit_value(raw), "") {
            bail!("bad --compare key `{key}`: {e}");
        }
    }
    let text = doc.to_string();
    match Scenario::from_toml(&text, "--compare") {
        Ok(scenario) => Ok(Loaded { text, scenario }),
        Err(e) => {
            if let Some((key, _, _)) =
                edits.iter().find(|(key, _, _)| e.message.starts_with("unknown field") && e.key.as_deref() == Some(key))
            {
                bail!("bad --compare key `{key}`: {}", e.message)
            }
            let which = edits
                .iter()
                .find(|(key, _, _)| e.key.as_deref() == Some(key))
                .or_else(|| (edits.len() == 1).then(|| &edits[0]));
            match which {
                Some((key, _, raw)) => bail!("bad --compare value `{raw}` for `{key}`: {}", unlocated(&e)),
                None => bail!("bad --compare values {}: {}", describe(edits), unlocated(&e)),
            }
        }
    }
}

fn describe(edits: &[(&str, &[Segment], &str)]) -> String {
    edits.iter().map(|(k, _, v)| format!("{k} = {v}")).collect::<Vec<_>>().join(", ")
}

/// Short, unique, bounded file-name suffixes for `parts` (one list of
/// `(short key, raw value)` per variant).
fn slugs(parts: &[Vec<(String, String)>]) -> Vec<String> {
    let mut out: Vec<String> = parts
        .iter()
        .enumerate()
        .map(|(n, p)| {
            let s = p
                .iter()
                .map(|(k, v)| safe(&format!("{k}_{}", v.trim().trim_matches('"'))))
                .collect::<Vec<_>>()
                .join("-");
            let s = if s.is_empty() { format!("v{}", n + 1) } else { s };
            if s.len() > MAX_SLUG {
                let tag = format!("-v{}", n + 1);
                format!("{}{tag}", s[..MAX_SLUG - tag.len()].trim_end_matches(['_', '-']))
            } else {
                s
            }
        })
        .collect();
    for n in 0..out.len() {
        if out.iter().filter(|s| **s == out[n]).count() > 1 {
            let tag = format!("-v{}", n + 1);
            let keep = out[n].len().min(MAX_SLUG - tag.len());
            out[n] = format!("{}{tag}", &out[n][..keep]);
        }
    }
    out
}

/// The scenarios of a comparison: `base` with every combination of the
/// keys' values (the first key varies slowest), or each named scenario.
pub fn variants_of(base: Option<&Loaded>, compares: &[Compare]) -> Result<Vec<Variant>> {
    if let [Compare::Scenarios(names)] = compares {
        let mut loaded_all: Vec<(String, Loaded)> = Vec::new();
        for n in names {
            let loaded = source::load(n).map_err(|e| anyhow::anyhow!("--compare scenario={n}: {e:#}"))?;
            let mut label = loaded.scenario.name.clone();
            if loaded_all.iter().any(|(l, _)| *l == label) {
                label = n.clone();
            }
            loaded_all.push((label, loaded));
        }
        let parts: Vec<Vec<(String, String)>> =
            loaded_all.iter().map(|(l, _)| vec![(String::new(), l.clone())]).collect();
        let slugs = slugs(&parts);
        return Ok(loaded_all
            .into_iter()
            .zip(slugs)
            .map(|((label, loaded), slug)| Variant { label, slug: slug.trim_start_matches('_').to_string(), loaded })
            .collect());
    }
    let mut keys: Vec<(&str, &[Segment], &[String])> = Vec::new();
    for c in compares {
        match c {
            Compare::Key { key, path, values } => keys.push((key, path, values)),
            Compare::Scenarios(_) => bail!("--compare scenario=... cannot be combined with another --compare"),
        }
    }
    let Some(base) = base else { bail!("--compare KEY=... needs a scenario to vary") };
    // Every combination, the first key slowest.
    let mut combos: Vec<Vec<usize>> = vec![Vec::new()];
    for (_, _, values) in &keys {
        combos =
            combos.into_iter().flat_map(|c| (0..values.len()).map(move |j| [c.clone(), vec![j]].concat())).collect();
    }
    let short = |key: &str, path: &[Segment]| path.last().map_or(key.to_string(), |s| s.name.clone());
    let parts: Vec<Vec<(String, String)>> = combos
        .iter()
        .map(|c| keys.iter().zip(c).map(|((key, path, values), &j)| (short(key, path), values[j].clone())).collect())
        .collect();
    let slugs = slugs(&parts);
    combos
        .iter()
        .zip(parts)
        .zip(slugs)
        .map(|((c, p), slug)| {
            let edits: Vec<(&str, &[Segment], &str)> =
                keys.iter().zip(c).map(|((key, path, values), &j)| (*key, *path, values[j].as_str())).collect();
            let loaded = with_values(base, &edits)?;
            let label =
                p.iter().map(|(k, v)| format!("{k}={}", v.trim().trim_matches('"'))).collect::<Vec<_>>().join(" ");
            Ok(Variant { label, slug, loaded })
        })
        .collect()
}

/// What the run and sweep commands work on: one scenario or the variants
/// of a comparison, plus the default output folder name.
pub struct Plan {
    /// The scenarios, labelled (one, unlabelled, without `--compare`).
    pub variants: Vec<Variant>,
    /// `true` with `--compare`.
    pub comparison: bool,
    /// Default output folder, relative to the current directory.
    pub default_out: PathBuf,
}

/// Resolves the scenario argument and the `--compare` arguments (none,
/// one, or several keys for their grid) into the scenarios to run.
pub fn plan(scenario: Option<&str>, compare: &[String]) -> Result<Plan> {
    let compares = parse_compares(compare)?;
    let default = vservo::sim::scenario::builtin::DEFAULT;
    match compares.as_slice() {
        [] => {
            let loaded = source::load(scenario.unwrap_or(default))?;
            let default_out = Path::new("out").join(crate::run::slug(&loaded.scenario.name));
            let label = loaded.scenario.name.clone();
            let slug = crate::run::slug(&label);
            Ok(Plan { variants: vec![Variant { label, slug, loaded }], comparison: false, default_out })
        }
        [Compare::Scenarios(_)] => {
            if let Some(s) = scenario {
                bail!(
                    "give the scenarios either as the argument ({s}) or in --compare scenario=..., not both: \
                     with --compare scenario=A,B every scenario compared is listed there"
                );
            }
            let variants = variants_of(None, &compares)?;
            Ok(Plan { variants, comparison: true, default_out: Path::new("out").join("compare-scenarios") })
        }
        _ => {
            let base = source::load(scenario.unwrap_or(default))?;
            let variants = variants_of(Some(&base), &compares)?;
            let keys: Vec<String> = compares
                .iter()
                .filter_map(|c| match c {
                    Compare::Key { key, .. } => Some(crate::run::slug(key)),
                    Compare::Scenarios(_) => None,
                })
                .collect();
            let default_out = Path::new("out")
                .join(crate::run::slug(&base.scenario.name))
                .join(format!("compare-{}", keys.join("-")));
            Ok(Plan { variants, comparison: true, default_out })
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn compare_variants() {
        let base = source::load("ibvs-4-points").unwrap();
        let c = parse_compare("control.interaction=current,desired,mean").unwrap();
        let vs = variants_of(Some(&base), &[c]).unwrap();
        assert_eq!(vs.len(), 3);
        assert_eq!(vs[2].label, "interaction=mean");
        assert_eq!(
            vs[2].loaded.scenario.control.interaction,
            vservo::sim::scenario::InteractionChoice::Mean,
            "{}",
            vs[2].loaded.text
        );
        let c = parse_compare("noise.pixel_sigma=0,0.5").unwrap();
        let vs = variants_of(Some(&base), &[c]).unwrap();
        assert_eq!(vs[1].loaded.scenario.noise.pixel_sigma, 0.5);
        let e = variants_of(Some(&base), &[parse_compare("control.interaction=sideways").unwrap()]).unwrap_err();
        let e = format!("{e:#}");
        assert!(e.contains("sideways") && e.contains("current") && e.contains("mean"), "{e}");
        let e = variants_of(Some(&base), &[parse_compare("control.gian=1").unwrap()]).unwrap_err();
        let e = format!("{e:#}");
        assert!(e.contains("gian") && e.contains("gain"), "{e}");
        assert!(parse_compare("control.gain").is_err());
        assert!(parse_compare("control.gain=").is_err());
    }

    #[test]
    fn several_keys_run_their_grid_with_short_unique_names() {
        let base = source::load("ibvs-4-points").unwrap();
        let cs = parse_compares(&["control.gain=0.2,0.5".into(), "control.interaction=current,mean".into()]).unwrap();
        let vs = variants_of(Some(&base), &cs).unwrap();
        let labels: Vec<&str> = vs.iter().map(|v| v.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "gain=0.2 interaction=current",
                "gain=0.2 interaction=mean",
                "gain=0.5 interaction=current",
                "gain=0.5 interaction=mean"
            ]
        );
        assert_eq!(vs[1].slug, "gain_0.2-interaction_mean");
        assert_eq!(vs[3].loaded.scenario.control.gain, vservo::sim::scenario::GainSpec::Constant(0.5));
        assert_eq!(vs[3].loaded.scenario.control.interaction, vservo::sim::scenario::InteractionChoice::Mean);
        // Long values: bounded and still unique.
        let long = "control.gain={ adaptive = [4.0, 0.4, 30.0] },{ adaptive = [4.0, 0.4, 31.0] }".to_string();
        let cs = parse_compares(&[
            long,
            "noise.pixel_sigma=0.0,0.123456789012345678".into(),
            "control.interaction=current,desired".into(),
        ])
        .unwrap();
        let vs = variants_of(Some(&base), &cs).unwrap();
        assert_eq!(vs.len(), 8);
        for v in &vs {
            assert!(v.slug.len() <= MAX_SLUG, "{}", v.slug);
            assert!(v.slug.chars().all(|c| c.is_ascii_alphanumeric() || "._-".contains(c)), "{}", v.slug);
        }
        let mut slugs: Vec<&str> = vs.iter().map(|v| v.slug.as_str()).collect();
        slugs.sort_unstable();
        slugs.dedup();
        assert_eq!(slugs.len(), 8);
    }

    #[test]
    fn duplicates_are_refused() {
        for bad in ["control.gain=0.5,0.50", "control.interaction=mean,current,mean", "scenario=lines,lines"] {
            let e = parse_compare(bad).unwrap_err().to_string();
            assert!(e.contains("twice"), "{bad}: {e}");
        }
        let e = parse_compares(&["control.gain=0.2".into(), "control.gain=0.5".into()]).unwrap_err().to_string();
        assert!(e.contains("twice"), "{e}");
        let e = parse_compares(&["scenario=lines,sphere".into(), "control.gain=0.5".into()]).unwrap_err().to_string();
        assert!(e.contains("cannot be combined"), "{e}");
    }

    #[test]
    fn a_variant_keeps_the_users_text() {
        let base = source::load("ibvs-4-points").unwrap();
        let text = base.text.as_str();
        assert!(text.contains("gain = 0.5                # or:") && text.contains("interaction = \"current\"   #"));
        let cs = parse_compares(&["control.gain=0.25".into(), "control.interaction=mean".into()]).unwrap();
        let vs = variants_of(Some(&base), &cs).unwrap();
        let expected = text
            .replace("gain = 0.5                #", "gain = 0.25                #")
            .replace("interaction = \"current\"", "interaction = \"mean\"");
        assert_eq!(vs[0].loaded.text, expected);
        // A key the text lacks is added, the rest kept.
        let cs = parse_compares(&["noise.pixel_sigma=0.5".into()]).unwrap();
        let vs = variants_of(Some(&base), &cs).unwrap();
        assert!(vs[0].loaded.text.starts_with(text), "{}", vs[0].loaded.text);
        assert_eq!(vs[0].loaded.scenario.noise.pixel_sigma, 0.5);
        // An entry of an array of tables.
        let cs = parse_compares(&["target[0].kind=segments".into()]).unwrap();
        let e = format!("{:#}", variants_of(Some(&base), &cs).unwrap_err());
        assert!(e.contains("segments"), "{e}");
        let cs = parse_compares(&["feature[3].kind=point".into()]).unwrap();
        let e = format!("{:#}", variants_of(Some(&base), &cs).unwrap_err());
        assert!(e.contains("1 `feature` entry"), "{e}");
    }
}
