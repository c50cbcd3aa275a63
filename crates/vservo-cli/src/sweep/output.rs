//! What a sweep writes: `sweep.csv`, the settings shown in the report and
//! the summary table on stdout.

use std::fmt::Write as _;

use vservo::Pose;
use vservo::report::model::{SampleOutcome, SweepData};

use super::Ranges;
use super::sample::Motion;
use crate::edit::Variant;

/// One finished sample.
#[derive(Debug, Clone)]
pub(super) struct Row {
    /// Index of its scheme.
    pub scheme: usize,
    /// Sample index.
    pub sample: usize,
    /// Its initial pose.
    pub c_m_o: Pose,
    /// Angle between the initial and desired orientations (°).
    pub rotation_deg: f64,
    /// Distance between the initial and desired camera centres (m).
    pub distance: f64,
    /// How it ended.
    pub outcome: SampleOutcome,
    /// Iterations run.
    pub iterations: usize,
    /// `‖e‖` at the end.
    pub final_error: f64,
    /// Why an error (invalid starts keep their reason out of the warnings).
    pub error: Option<String>,
}

/// The outcome columns of the table, CSV and report: every outcome, the
/// `error` column only when some sample failed.
pub(super) fn outcome_columns(any_error: bool) -> Vec<SampleOutcome> {
    SampleOutcome::ALL.into_iter().filter(|o| *o != SampleOutcome::Error || any_error).collect()
}

/// The settings shown above the report's table.
pub(super) fn settings(samples: usize, r: &Ranges, variants: &[Variant]) -> Vec<(String, String)> {
    let motions: Vec<Motion> = variants.iter().map(|v| Motion::of(&v.loaded.scenario)).collect();
    let mut out = vec![("samples".to_string(), format!("{samples} per scheme"))];
    out.extend(motions[0].describe(r));
    for (v, m) in variants.iter().zip(&motions).skip(1) {
        if *m != motions[0] {
            for (k, text) in m.describe(r) {
                out.push((format!("{}: {k}", v.label), text));
            }
        }
    }
    out.push(("seed".to_string(), r.seed.to_string()));
    out.push((
        "invalid starts".to_string(),
        "a tracked point outside the image or behind the camera at the initial pose, or a start the robot \
         cannot reach: counted apart, not in the success rate"
            .to_string(),
    ));
    for v in variants {
        if v.loaded.scenario.desired_pose().is_none() {
            out.push((
                format!("{}: centre", v.label),
                "no desired pose (desired feature values): samples drawn around the initial pose".into(),
            ));
        }
    }
    out
}

/// What a reader of the sweep must know about each scheme: the
/// scenario's own warnings (`Scenario::warnings`) and, for a tracking
/// scenario (`stop_error = 0`), that its success rate is 0 by
/// construction.
pub(super) fn warnings(variants: &[Variant]) -> Vec<String> {
    let mut out = Vec::new();
    for v in variants {
        let s = &v.loaded.scenario;
        for w in s.warnings() {
            out.push(format!("{}: key `{}`: {}", v.label, w.key, w.message));
        }
        if s.stop_error == 0.0 {
            out.push(format!(
                "{}: key `stop_error`: 0 runs every iteration (tracking): no sample can converge, so the success \
                 rate is 0 by construction; read the final errors in sweep.csv, or set \
                 stop_error > 0",
                v.label
            ));
        }
    }
    out
}

/// `sweep.csv`: one row per sample (a leading `scheme` column in a
/// comparison).
pub(super) fn csv(rows: &[Row], labels: &[String], comparison: bool) -> String {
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

/// The summary table: per scheme, the success rate over the valid starts,
/// the count per outcome and the valid starts.
pub(super) fn table(data: &SweepData) -> String {
    let w = data.schemes.iter().map(|l| l.chars().count()).max().unwrap_or(0).max(6);
    let mut out = format!("{:<w$}  {:>8}  {:>5}", "scheme", "success", "valid");
    for o in &data.outcomes {
        let _ = write!(out, "  {:>w2$}", o.name(), w2 = o.name().len());
    }
    out.push('\n');
    for (k, l) in data.schemes.iter().enumerate() {
        let st = data.stats(k);
        let rate = st.success_rate();
        if rate.is_finite() {
            let _ = write!(out, "{l:<w$}  {:>6.1} %  {:>5}", 100.0 * rate, st.valid());
        } else {
            let _ = write!(out, "{l:<w$}  {:>8}  {:>5}", "—", st.valid());
        }
        for (o, c) in data.outcomes.iter().zip(&st.counts) {
            let _ = write!(out, "  {c:>w2$}", w2 = o.name().len());
        }
        out.push('\n');
    }
    out.push_str("(success: share of the valid starts that converged; invalid-start: a point outside the image or behind the camera at the start, or a start the robot cannot reach)\n");
    out
}
