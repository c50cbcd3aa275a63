//! Checks of the priority stack: `level` on `[[feature]]` and
//! `[[control.level]]`.

use super::{Check, issue, non_negative, robot::check_gain};
use crate::scenario::spec::*;

/// The most priority levels a scenario may have.
pub const MAX_LEVELS: usize = 64;

/// The number of priority levels of a scenario (1 + the largest `level`
/// of its features; 1 without features).
pub fn level_count(s: &Scenario) -> usize {
    s.features.iter().map(|f| f.level).max().map_or(1, |l| l.saturating_add(1))
}

/// Levels contiguous from 0, and `[[control.level]]` entries that each
/// set a level that exists, with valid values.
pub(super) fn check_levels(s: &Scenario) -> Check {
    if let Some((i, f)) = s.features.iter().enumerate().find(|(_, f)| f.level > s.features.len()) {
        return Err(issue(
            format!("feature[{i}].level"),
            format!("level {} is beyond the {} feature(s): levels are contiguous from 0", f.level, s.features.len()),
        ));
    }
    if let Some((i, f)) = s.features.iter().enumerate().find(|(_, f)| f.level >= MAX_LEVELS) {
        return Err(issue(
            format!("feature[{i}].level"),
            format!("level {} is beyond the {MAX_LEVELS} levels a stack may have", f.level),
        ));
    }
    let count = level_count(s);
    for missing in 0..count {
        if s.features.iter().any(|f| f.level == missing) {
            continue;
        }
        // A level above the missing one exists (none without features).
        if let Some((i, f)) = s.features.iter().enumerate().find(|(_, f)| f.level > missing) {
            return Err(issue(
                format!("feature[{i}].level"),
                format!(
                    "level {} is used but no feature has level {missing}: levels must be contiguous from 0 (0 = highest priority)",
                    f.level
                ),
            ));
        }
    }
    if count == 1 && !s.control.levels.is_empty() {
        return Err(issue(
            "control.level",
            "per-level settings need features on at least two levels (`level` on [[feature]]); with one level put them in [control]",
        ));
    }
    if s.control.levels.len() > count {
        return Err(issue(
            format!("control.level[{count}]"),
            format!(
                "there is no level {count}: the features use levels 0 … {} ({} [[control.level]] entries given)",
                count - 1,
                s.control.levels.len()
            ),
        ));
    }
    if count > 1 {
        if s.control.interaction.is_estimated() {
            return Err(issue(
                "control.interaction",
                "a priority stack takes \"current\", \"desired\" or \"mean\" per level: the Broyden and learned estimates are of the single task's L",
            ));
        }
        if !s.control.projector.is_classical() {
            return Err(issue(
                "control.projector",
                "the large projector is a single-task law: with priority levels the [[secondary]] tasks go below the last level through the stack's projector",
            ));
        }
    }
    for (i, l) in s.control.levels.iter().enumerate() {
        let key = |k: &str| format!("control.level[{i}].{k}");
        if let Some(g) = l.gain {
            check_gain(&key("gain"), g)?;
        }
        if let Some(mu) = l.integral {
            non_negative(&key("integral"), mu)?;
        }
        match l.interaction {
            Some(InteractionChoice::Supplied) => {
                return Err(issue(
                    key("interaction"),
                    "\"supplied\" needs a matrix given in code; a file takes \"current\", \"desired\" or \"mean\"",
                ));
            }
            Some(c) if c != InteractionChoice::Current && s.desired.values.is_some() => {
                return Err(issue(
                    key("interaction"),
                    "with [desired] values the desired interaction matrix L* is unknown: only \"current\" is accepted",
                ));
            }
            _ => {}
        }
    }
    Ok(())
}
