//! `level` on `[[feature]]` and `[[control.level]]`: what `vservo check`
//! refuses, at the key, and why.

use super::*;

const STACK: &str = include_str!("../../scenarios/stack-tracking-kalman.toml");

fn err(text: &str) -> ScenarioError {
    Scenario::from_toml(text, "bad.toml").expect_err("must be rejected")
}

/// The line of `e` contains `needle`.
fn on_line(text: &str, e: &ScenarioError, key: &str, needle: &str) {
    assert_eq!(e.key.as_deref(), Some(key), "{e}");
    let line = e.line.unwrap_or_else(|| panic!("no line: {e}"));
    let shown = text.lines().nth(line - 1).unwrap_or("");
    assert!(shown.contains(needle), "line {line} `{shown}` should contain `{needle}`: {e}");
}

#[test]
fn levels_parse_with_their_defaults() {
    let s = Scenario::from_toml(STACK, "stack.toml").expect("valid");
    assert_eq!(level_count(&s), 2);
    assert_eq!(s.features.iter().map(|f| f.level).collect::<Vec<_>>(), [0, 1, 1, 1, 1]);
    assert_eq!(s.control.levels.len(), 2);
    assert_eq!(s.control.levels[0].gain, Some(GainSpec::Constant(1.0)));
    assert_eq!(s.control.levels[1].interaction, None);
    let back = Scenario::from_toml(&s.to_toml(), "round-trip.toml").expect("valid");
    assert_eq!(back, s);
    // Without `level` every feature is on level 0.
    let one = Scenario::from_toml(include_str!("../../scenarios/ibvs-4-points.toml"), "x.toml").expect("valid");
    assert_eq!(level_count(&one), 1);
}

#[test]
fn non_contiguous_levels_are_refused_at_the_feature() {
    // Levels 0 and 2: no feature on level 1.
    let text = STACK.replace("point = 3\nlevel = 1", "point = 3\nlevel = 2");
    let text = text.replacen("level = 1\n", "level = 0\n", 3);
    let e = err(&text);
    on_line(&text, &e, "feature[4].level", "level = 2");
    assert!(e.message.contains("no feature has level 1") && e.message.contains("contiguous"), "{e}");
    // No level 0 at all.
    let text = STACK.replace("point = 4\nlevel = 0", "point = 4\nlevel = 1");
    let e = err(&text);
    assert_eq!(e.key.as_deref(), Some("feature[0].level"), "{e}");
    assert!(e.message.contains("no feature has level 0"), "{e}");
    // A level beyond the features, and a huge one (no overflow).
    for big in ["7", "18446744073709551615"] {
        let text = STACK.replace("point = 4\nlevel = 0", &format!("point = 4\nlevel = {big}"));
        let e = err(&text);
        assert_eq!(e.key.as_deref(), Some("feature[0].level"), "{e}");
    }
    let e = err(&STACK.replace("point = 4\nlevel = 0", "point = 4\nlevel = -1"));
    assert!(e.message.contains("level") || e.key.as_deref() == Some("feature[0].level"), "{e}");
}

#[test]
fn control_levels_must_match_the_features() {
    // More entries than levels.
    let text = format!("{STACK}\n[[control.level]]\ngain = 2.0\n");
    let e = err(&text);
    assert_eq!(e.key.as_deref(), Some("control.level[2]"), "{e}");
    assert!(e.message.contains("there is no level 2"), "{e}");
    // Per-level settings with a single level would be ignored.
    let single = include_str!("../../scenarios/ibvs-4-points.toml").to_string() + "\n[[control.level]]\ngain = 1.0\n";
    let e = err(&single);
    assert_eq!(e.key.as_deref(), Some("control.level"), "{e}");
    assert!(e.message.contains("at least two levels"), "{e}");
    // Bad values, at their key.
    let bad_gain =
        STACK.replace("[[control.level]]             # level 1\ngain = 0.5", "[[control.level]]\ngain = -1.0");
    let e = err(&bad_gain);
    assert_eq!(e.key.as_deref(), Some("control.level[1].gain"), "{e}");
    let bad_integral = STACK.replace("# level 0\ngain = 1.0", "# level 0\ngain = 1.0\nintegral = nan");
    let e = err(&bad_integral);
    assert_eq!(e.key.as_deref(), Some("control.level[0].integral"), "{e}");
    let supplied = STACK.replace("# level 0\ngain = 1.0", "# level 0\ninteraction = \"supplied\"");
    let e = err(&supplied);
    assert_eq!(e.key.as_deref(), Some("control.level[0].interaction"), "{e}");
    let unknown = STACK.replace("# level 0\ngain = 1.0", "# level 0\nlambda = 1.0");
    let e = err(&unknown);
    assert!(e.message.contains("lambda") && e.message.contains("integral"), "{e}");
    // `integral = 0` switches a level's integral off; it is accepted.
    let off = STACK.replace("# level 1\ngain = 0.5", "# level 1\ngain = 0.5\nintegral = 0.0");
    Scenario::from_toml(&off, "off.toml").expect("integral = 0 is accepted");
}

#[test]
fn single_task_laws_are_refused_with_levels() {
    let e = err(&STACK.replace("[control]\n", "[control]\ninteraction = \"broyden\"\n"));
    assert_eq!(e.key.as_deref(), Some("control.interaction"), "{e}");
    assert!(e.message.contains("Broyden"), "{e}");
    let large = STACK.replace("[control]\n", "[control]\nprojector = { large = [0.01, 0.1] }\n")
        + "\n[[secondary]]\nkind = \"motion\"\nvelocity = [0.0, 0.0, 0.01, 0.0, 0.0, 0.0]\n";
    let e = err(&large);
    assert!(e.key.as_deref().is_some_and(|k| k.starts_with("control")), "{e}");
}
