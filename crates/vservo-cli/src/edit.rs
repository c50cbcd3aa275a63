//! Editing a scenario as a TOML value: dotted key paths (`control.gain`,
//! `feature[0].depth`, `noise.pixel_sigma`), values given on the command
//! line, and `--compare KEY=V1,V2,...` (repeatable: several keys run their
//! grid). A compared variant keeps the user's text, comments and layout
//! included: only the compared keys are rewritten.

mod compare;

use anyhow::{Result, bail};
use toml::Value;

pub use compare::{Variant, plan};

/// One step of a key path: a key, optionally indexing an array
/// (`feature[1]`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Segment {
    /// Key name.
    pub name: String,
    /// Array index, for `name[i]`.
    pub index: Option<usize>,
}

/// Parses `a.b[2].c` into segments.
pub fn parse_path(path: &str) -> Result<Vec<Segment>> {
    let path = path.trim();
    if path.is_empty() {
        bail!("empty key");
    }
    path.split('.')
        .map(|part| {
            let part = part.trim();
            let (name, index) = match part.split_once('[') {
                Some((name, rest)) => {
                    let Some(i) = rest.strip_suffix(']').and_then(|i| i.trim().parse::<usize>().ok()) else {
                        bail!("bad key `{path}`: `{part}` must be `name[index]` with a whole number");
                    };
                    (name, Some(i))
                }
                None => (part, None),
            };
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
                bail!("bad key `{path}`: keys are dotted names such as `control.gain` or `feature[0].depth`");
            }
            Ok(Segment { name: name.to_string(), index })
        })
        .collect()
}

/// The value at `path`, if present.
pub fn get<'a>(root: &'a Value, path: &[Segment]) -> Option<&'a Value> {
    let mut v = root;
    for s in path {
        v = v.as_table()?.get(&s.name)?;
        if let Some(i) = s.index {
            v = v.as_array()?.get(i)?;
        }
    }
    Some(v)
}

/// Sets `path` to `value`, creating missing tables (not missing array
/// entries). Errors name the part of the path that is in the way.
pub fn set(root: &mut Value, path: &[Segment], value: Value) -> Result<()> {
    let Some((last, parents)) = path.split_last() else { bail!("empty key") };
    let mut v = root;
    let mut walked = String::new();
    for s in parents {
        walked = join(&walked, s);
        let Some(table) = v.as_table_mut() else { bail!("`{walked}` is not a table") };
        let entry = table.entry(s.name.clone()).or_insert_with(|| Value::Table(Default::default()));
        v = index_mut(entry, s, &walked)?;
    }
    let Some(table) = v.as_table_mut() else { bail!("`{walked}` is not a table") };
    match last.index {
        None => {
            table.insert(last.name.clone(), value);
        }
        Some(_) => {
            let full = join(&walked, last);
            let Some(entry) = table.get_mut(&last.name) else { bail!("`{full}`: there is no `{}` array", last.name) };
            *index_mut(entry, last, &full)? = value;
        }
    }
    Ok(())
}

/// Removes the value at `path`; `false` when it was not there.
pub fn remove(root: &mut Value, path: &[Segment]) -> bool {
    let Some((last, parents)) = path.split_last() else { return false };
    let mut v = root;
    for s in parents {
        let Some(next) = v.as_table_mut().and_then(|t| t.get_mut(&s.name)) else { return false };
        v = match s.index {
            None => next,
            Some(i) => match next.as_array_mut().and_then(|a| a.get_mut(i)) {
                Some(x) => x,
                None => return false,
            },
        };
    }
    let Some(table) = v.as_table_mut() else { return false };
    match last.index {
        None => table.remove(&last.name).is_some(),
        Some(i) => match table.get_mut(&last.name).and_then(Value::as_array_mut) {
            Some(a) if i < a.len() => {
                a.remove(i);
                true
            }
            _ => false,
        },
    }
}

pub(crate) fn join(walked: &str, s: &Segment) -> String {
    let mut out = if walked.is_empty() { s.name.clone() } else { format!("{walked}.{}", s.name) };
    if let Some(i) = s.index {
        out.push_str(&format!("[{i}]"));
    }
    out
}

fn index_mut<'a>(entry: &'a mut Value, s: &Segment, walked: &str) -> Result<&'a mut Value> {
    match s.index {
        None => Ok(entry),
        Some(i) => {
            let Some(a) = entry.as_array_mut() else { bail!("`{}` is not an array", s.name) };
            let n = a.len();
            match a.get_mut(i) {
                Some(x) => Ok(x),
                None => bail!("`{walked}`: the scenario has {n} `{}` entr{} (indices from 0)", s.name, plural(n)),
            }
        }
    }
}

pub(crate) fn plural(n: usize) -> &'static str {
    if n == 1 { "y" } else { "ies" }
}

/// A value typed on the command line: TOML syntax when it parses
/// (`0.5`, `true`, `[1, 2]`, `{ adaptive = [4, 0.4, 30] }`, `"x"`), else
/// the text as a string (`mean`).
pub fn parse_value(raw: &str) -> Value {
    let raw = raw.trim();
    match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| Value::String(raw.to_string())),
        Err(_) => Value::String(raw.to_string()),
    }
}

/// Splits `V1,V2,...` at the commas outside brackets, braces and quotes.
pub fn split_values(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut depth = 0i32;
    let mut quote: Option<char> = None;
    let mut cur = String::new();
    for c in s.chars() {
        match quote {
            Some(q) => {
                if c == q {
                    quote = None;
                }
                cur.push(c);
            }
            None => match c {
                '"' | '\'' => {
                    quote = Some(c);
                    cur.push(c);
                }
                '[' | '{' => {
                    depth += 1;
                    cur.push(c);
                }
                ']' | '}' => {
                    depth -= 1;
                    cur.push(c);
                }
                ',' if depth == 0 => out.push(std::mem::take(&mut cur).trim().to_string()),
                _ => cur.push(c),
            },
        }
    }
    out.push(cur.trim().to_string());
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn paths() {
        let p = parse_path("feature[1].depth").unwrap();
        assert_eq!(p[0], Segment { name: "feature".into(), index: Some(1) });
        assert_eq!(p[1], Segment { name: "depth".into(), index: None });
        assert!(parse_path("a..b").is_err());
        assert!(parse_path("a[x]").is_err());
    }

    #[test]
    fn values_and_splitting() {
        assert_eq!(split_values("current, desired,mean"), ["current", "desired", "mean"]);
        assert_eq!(split_values("{ adaptive = [4, 0.4, 30] },0.5"), ["{ adaptive = [4, 0.4, 30] }", "0.5"]);
        assert_eq!(split_values("\"a,b\",c"), ["\"a,b\"", "c"]);
        assert_eq!(parse_value("0.5"), Value::Float(0.5));
        assert_eq!(parse_value("mean"), Value::String("mean".into()));
        assert_eq!(parse_value("\"mean\""), Value::String("mean".into()));
        assert!(parse_value("{ adaptive = [4.0, 0.4, 30.0] }").is_table());
    }

    #[test]
    fn set_get_remove() {
        let mut v: Value = toml::from_str("a = 1\n[[f]]\nk = 2\n").unwrap();
        set(&mut v, &parse_path("b.c").unwrap(), Value::Integer(3)).unwrap();
        set(&mut v, &parse_path("f[0].k").unwrap(), Value::Integer(4)).unwrap();
        assert_eq!(get(&v, &parse_path("b.c").unwrap()), Some(&Value::Integer(3)));
        assert_eq!(get(&v, &parse_path("f[0].k").unwrap()), Some(&Value::Integer(4)));
        let e = set(&mut v, &parse_path("f[3].k").unwrap(), Value::Integer(4)).unwrap_err();
        assert!(e.to_string().contains("1 `f` entry"), "{e}");
        assert!(set(&mut v, &parse_path("a.x").unwrap(), Value::Integer(4)).is_err());
        assert!(remove(&mut v, &parse_path("f[0].k").unwrap()));
        assert!(!remove(&mut v, &parse_path("f[0].k").unwrap()));
    }
}
