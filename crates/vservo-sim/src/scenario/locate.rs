//! Finding lines and key paths in scenario text, for error messages.
//!
//! Scenario files are flat: top-level keys, `[table]`s and
//! `[[array-of-tables]]`, one key per line. That is all this locator needs
//! to understand; inline tables are located at their parent key.

use super::ScenarioError;

/// Converts a TOML parse/deserialise error into a located [`ScenarioError`].
pub(super) fn from_toml_error(e: &toml::de::Error, text: &str, origin: &str) -> ScenarioError {
    let message = e.message().trim().to_string();
    if let Some(field) = message.strip_prefix("missing field `").and_then(|r| r.split('`').next()) {
        // The span is the table that lacks the field: its header, or the
        // whole document for a top-level key.
        let table = e.span().and_then(|s| {
            let line_start = text[..s.start.min(text.len())].rfind('\n').map_or(0, |i| i + 1);
            let line = text[line_start..].lines().next().unwrap_or("");
            header(line).and_then(|_| path_at(text, s.start))
        });
        let key = match &table {
            Some(t) => format!("{t}.{field}"),
            None => field.to_string(),
        };
        // A missing top-level key belongs to the document: line 1.
        let (line, column) = match &table {
            Some(t) => key_position(text, t),
            None => (Some(1), Some(1)),
        };
        let message = match expected_form(&key) {
            Some(form) => format!("{message}: add {form}"),
            None => message,
        };
        return ScenarioError { origin: origin.to_string(), line, column, key: Some(key), message };
    }
    // A tagged table (target, feature, robot...) reports a wrong `kind` or a
    // key of another kind at its header: point at the key itself.
    let table = e.span().and_then(|s| {
        let line_start = text[..s.start.min(text.len())].rfind('\n').map_or(0, |i| i + 1);
        header(text[line_start..].lines().next().unwrap_or("")).and_then(|_| path_at(text, s.start))
    });
    let inner = if message.starts_with("unknown variant `") {
        Some("kind".to_string())
    } else {
        message.strip_prefix("unknown field `").and_then(|r| r.split('`').next()).map(str::to_string)
    };
    if let (Some(t), Some(k)) = (&table, inner) {
        let key = format!("{t}.{k}");
        let (line, column) = key_position(text, &key);
        if line.is_some() {
            let message = match (t.split('[').next().unwrap_or(""), k.as_str()) {
                (_, "kind") => message,
                ("feature", k) => match kinds_taking(FEATURE_KEYS, k) {
                    Some(kinds) => format!("{message}: `{k}` is taken by {kinds} features"),
                    None => format!("{message} (every feature also takes `target` and `select`)"),
                },
                ("target", k) => match kinds_taking(TARGET_KEYS, k) {
                    Some(kinds) => format!("{message}: `{k}` is taken by {kinds} targets"),
                    None => format!("{message} (every target also takes `pose` and `motion`)"),
                },
                _ => message,
            };
            return ScenarioError { origin: origin.to_string(), line, column, key: Some(key), message };
        }
    }
    let (line, column, key) = match e.span() {
        Some(span) => {
            let (l, c) = line_column(text, span.start);
            (Some(l), Some(c), path_at(text, span.start))
        }
        None => (None, None, None),
    };
    ScenarioError { origin: origin.to_string(), line, column, key, message }
}

/// The feature keys that belong to some kinds only, and those kinds.
const FEATURE_KEYS: &[(&str, &str)] = &[
    ("point", "`point`, `pixel-point`, `polar`, `point3d` and `depth`"),
    ("depth", "`point`, `pixel-point`, `polar` and `segment`"),
    ("param", "`segment`"),
    ("invariants", "`moments`"),
    ("translation", "`translation`"),
    ("rotation", "`theta-u`"),
];

/// The target keys of each kind, and those kinds.
const TARGET_KEYS: &[(&str, &str)] = &[
    ("points", "`points` and `polygon`"),
    ("segments", "`segments`"),
    ("lines", "`lines`"),
    ("center", "`circle`, `sphere` and `cylinder`"),
    ("normal", "`circle`"),
    ("direction", "`cylinder`"),
    ("radius", "`circle`, `sphere` and `cylinder`"),
];

fn kinds_taking(table: &[(&str, &'static str)], key: &str) -> Option<&'static str> {
    table.iter().find(|(k, _)| *k == key).map(|(_, kinds)| *kinds)
}

/// What a required key looks like, for "missing field" messages.
fn expected_form(key: &str) -> Option<&'static str> {
    Some(match key {
        "name" => "name = \"my-experiment\"",
        "dt" => "dt = 0.04 (control period, s)",
        "max_iterations" => "max_iterations = 1000",
        "stop_error" => "stop_error = 1e-6 (stop when ‖e‖ falls below)",
        "camera" => "a [camera] table with px, py, u0, v0 (px), width and height (px)",
        "robot" => {
            "a [robot] table with kind = \"free-camera\" | \"pan-tilt\" | \"arm\" | \"eye-to-hand\" | \"unicycle\""
        }
        "initial" => "an [initial] table with the pose c_m_o: t = [x, y, z] (m) and tu_deg = [θux, θuy, θuz] (°)",
        "desired" => "a [desired] table with the pose cd_m_o (t in m, tu_deg in °) or values = [...]",
        "target" => {
            "at least one [[target]] table with kind = \"points\" | \"segments\" | \"lines\" | \"circle\" | \"sphere\" | \"cylinder\" | \"polygon\""
        }
        "feature" => {
            "at least one [[feature]] table with kind = \"point\", \"line\", \"moments\", ... (see docs/scenarios.md)"
        }
        "initial.t" | "desired.t" => "t = [x, y, z] (m)",
        "initial.tu_deg" => "tu_deg = [θux, θuy, θuz] (°)",
        _ => return None,
    })
}

/// 1-based line and column of a byte offset.
pub(super) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rfind('\n').map_or(offset, |i| offset - i - 1) + 1;
    (line, column)
}

/// A table header line: `[name]` or `[[name]]`.
fn header(line: &str) -> Option<(&str, bool)> {
    let t = strip_comment(line).trim();
    if let Some(inner) = t.strip_prefix("[[").and_then(|r| r.strip_suffix("]]")) {
        Some((inner.trim(), true))
    } else {
        t.strip_prefix('[').and_then(|r| r.strip_suffix(']')).map(|inner| (inner.trim(), false))
    }
}

fn strip_comment(line: &str) -> &str {
    // Good enough for scenario files: `#` inside strings is not used there.
    line.split('#').next().unwrap_or("")
}

/// The key defined on a line `key = value`, if any.
fn key_of(line: &str) -> Option<&str> {
    let t = strip_comment(line);
    let (k, _) = t.split_once('=')?;
    let k = k.trim().trim_matches('"');
    (!k.is_empty() && !k.starts_with('[')).then_some(k)
}

/// The dotted key path (`feature[1].kind`) of the key on the line holding
/// `offset`.
pub(super) fn path_at(text: &str, offset: usize) -> Option<String> {
    let mut table: Option<String> = None;
    let mut counts: Vec<(String, usize)> = Vec::new();
    let mut pos = 0;
    for line in text.split_inclusive('\n') {
        let end = pos + line.len();
        if let Some((name, array)) = header(line) {
            table = Some(if array {
                let n = match counts.iter_mut().find(|(k, _)| k == name) {
                    Some((_, c)) => {
                        *c += 1;
                        *c - 1
                    }
                    None => {
                        counts.push((name.to_string(), 1));
                        0
                    }
                };
                format!("{name}[{n}]")
            } else {
                name.to_string()
            });
            if offset < end {
                return table;
            }
        } else if offset < end {
            return match (key_of(line), &table) {
                (Some(k), Some(t)) => Some(format!("{t}.{k}")),
                (Some(k), None) => Some(k.to_string()),
                (None, t) => t.clone(),
            };
        }
        pos = end;
    }
    table
}

/// 1-based line and column of a dotted key path such as `initial.t`,
/// `feature[1].kind` or `dt`; the table header when the key itself is not
/// written (a missing key), `(None, None)` when the table is absent too.
pub(super) fn key_position(text: &str, path: &str) -> (Option<usize>, Option<usize>) {
    if let Some(found) = sub_table_position(text, path) {
        return found;
    }
    // `table.key.sub...`: keys below `key` are in an inline table, located
    // at `key`.
    let mut parts = path.splitn(3, '.');
    let first = parts.next().unwrap_or(path);
    let (table, key) = match parts.next() {
        Some(k) => (Some(first), k),
        None => (None, first),
    };
    // A key path may end with an index (`points[2]`): locate the key.
    let key = key.split('[').next().unwrap_or(key);
    let (table_name, index) = match table {
        Some(t) => match t.split_once('[') {
            Some((name, rest)) => (Some(name), rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (Some(t), None),
        },
        None => (None, None),
    };
    // A whole table named as the key (`initial`) is located at its header.
    let (table_name, key) = match table_name {
        None if text.lines().any(|l| header(l).is_some_and(|(n, _)| n == key)) => (Some(key), ""),
        other => (other, key),
    };
    let mut in_table = table_name.is_none();
    let mut header_line = None;
    let mut seen = 0usize;
    for (i, line) in text.lines().enumerate() {
        if let Some((name, _)) = header(line) {
            if in_table && table_name.is_none() {
                break;
            }
            if Some(name) == table_name {
                let this = seen;
                seen += 1;
                if index.is_none_or(|n| n == this) {
                    in_table = true;
                    header_line = Some(i + 1);
                    if key.is_empty() {
                        return (header_line, Some(1));
                    }
                    continue;
                }
            }
            if in_table && header_line.is_some() {
                break;
            }
            in_table = false;
            continue;
        }
        if in_table && key_of(line) == Some(key) {
            let col = line.find(key).map_or(1, |c| c + 1);
            return (Some(i + 1), Some(col));
        }
    }
    (header_line, header_line.map(|_| 1))
}

/// A key of a sub-table header (`[control.broyden]` for
/// `control.broyden.alpha`, or the header itself for `control.broyden`);
/// `None` when the text has no such header.
fn sub_table_position(text: &str, path: &str) -> Option<(Option<usize>, Option<usize>)> {
    let (table, key) = match text.lines().any(|l| header(l).is_some_and(|(n, _)| n == path)) {
        true => (path, ""),
        false => path.rsplit_once('.').filter(|(t, _)| t.contains('.') && !t.contains('['))?,
    };
    let mut header_line = None;
    for (i, line) in text.lines().enumerate() {
        if let Some((name, _)) = header(line) {
            if header_line.is_some() {
                break;
            }
            if name == table {
                if key.is_empty() {
                    return Some((Some(i + 1), Some(1)));
                }
                header_line = Some(i + 1);
            }
            continue;
        }
        if header_line.is_some() && key_of(line) == Some(key) {
            return Some((Some(i + 1), Some(line.find(key).map_or(1, |c| c + 1))));
        }
    }
    header_line.map(|l| (Some(l), Some(1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "name = \"x\"\ndt = 0.04\n\n[initial]\nt = [0.0, 0.0, 1.0]\n\n[[feature]]\nkind = \"point\"\n\n[[feature]]\n  kind = \"line\"\n";

    #[test]
    fn paths_and_positions() {
        let off = TEXT.find("\"line\"").expect("present");
        assert_eq!(path_at(TEXT, off).as_deref(), Some("feature[1].kind"));
        assert_eq!(key_position(TEXT, "feature[1].kind"), (Some(11), Some(3)));
        assert_eq!(key_position(TEXT, "feature[0].kind"), (Some(8), Some(1)));
        assert_eq!(key_position(TEXT, "initial.t"), (Some(5), Some(1)));
        assert_eq!(key_position(TEXT, "initial.tu_deg"), (Some(4), Some(1)));
        assert_eq!(key_position(TEXT, "initial"), (Some(4), Some(1)));
        assert_eq!(key_position(TEXT, "dt"), (Some(2), Some(1)));
        assert_eq!(key_position(TEXT, "camera.px"), (None, None));
        assert_eq!(key_position(TEXT, "initial.t.x"), (Some(5), Some(1)));
        assert_eq!(key_position(TEXT, "feature[1].kind.sub"), (Some(11), Some(3)));
        assert_eq!(line_column(TEXT, 0), (1, 1));
        let sub = "[control]\ngain = 0.5\n\n[control.broyden]\nalpha = 2.0\n";
        assert_eq!(key_position(sub, "control.broyden.alpha"), (Some(5), Some(1)));
        assert_eq!(key_position(sub, "control.broyden.initial"), (Some(4), Some(1)));
        assert_eq!(key_position(sub, "control.broyden"), (Some(4), Some(1)));
        assert_eq!(key_position(sub, "control.gain"), (Some(2), Some(1)));
    }
}
