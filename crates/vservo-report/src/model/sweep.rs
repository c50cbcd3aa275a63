//! The report of a Monte Carlo sweep (`vservo sweep`): the success rate of
//! each scheme, the share of every outcome, and plots of the outcome against
//! the initial rotation angle and distance to the desired pose, in one
//! self-contained `report.html` (plots embedded as PNG, also written as SVG
//! and PNG files).

use vservo_sim::runner::Outcome;

/// How one sample of a sweep ended: a run's [`Outcome`], an invalid start
/// (a tracked point outside the image or behind the camera at the sampled
/// pose: no experiment took place), or an error that kept the simulation
/// from running at all.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SampleOutcome {
    /// The run ended with this outcome.
    Run(Outcome),
    /// A tracked point was outside the image or behind the camera at the
    /// initial pose: not counted in the success rate.
    InvalidStart,
    /// The simulation could not be set up or stopped on an error.
    Error,
}

impl SampleOutcome {
    /// Every sample outcome, in table order.
    pub const ALL: [SampleOutcome; 11] = [
        SampleOutcome::Run(Outcome::Converged),
        SampleOutcome::Run(Outcome::LocalMinimum),
        SampleOutcome::Run(Outcome::FeatureLeftImage),
        SampleOutcome::Run(Outcome::Diverged),
        SampleOutcome::Run(Outcome::JointLimit),
        SampleOutcome::Run(Outcome::IterationLimit),
        SampleOutcome::Run(Outcome::PoseLost),
        SampleOutcome::Run(Outcome::TrackLost),
        SampleOutcome::Run(Outcome::Oscillation),
        SampleOutcome::InvalidStart,
        SampleOutcome::Error,
    ];

    /// Its name in tables and CSV files (the outcome's name,
    /// `invalid-start` or `error`).
    pub fn name(&self) -> &'static str {
        match self {
            SampleOutcome::Run(o) => o.name(),
            SampleOutcome::InvalidStart => "invalid-start",
            SampleOutcome::Error => "error",
        }
    }

    /// True for a converged run.
    pub fn is_success(&self) -> bool {
        *self == SampleOutcome::Run(Outcome::Converged)
    }

    /// The outcome named `name` ([`name`](Self::name)), if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|o| o.name() == name)
    }
}

impl std::fmt::Display for SampleOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One run of a sweep: which scheme, which sample, how far its initial pose
/// was from the desired one and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSample {
    /// Index of the scheme in [`SweepData::schemes`].
    pub scheme: usize,
    /// Sample index (the same index means the same displacement from the
    /// desired pose in every scheme).
    pub sample: usize,
    /// Angle of the rotation between the initial and the desired camera
    /// orientations (degrees).
    pub rotation_deg: f64,
    /// Distance between the initial and the desired camera centres (m).
    pub distance: f64,
    /// How it ended.
    pub outcome: SampleOutcome,
    /// Iterations run.
    pub iterations: usize,
    /// `‖e‖` at the last iteration.
    pub final_error: f64,
}

/// Everything a sweep report shows.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SweepData {
    /// Page title.
    pub title: String,
    /// Scheme labels, in table order.
    pub schemes: Vec<String>,
    /// Outcomes in table order (every outcome that can occur).
    pub outcomes: Vec<SampleOutcome>,
    /// Every run.
    pub samples: Vec<SweepSample>,
    /// Largest rotation angle drawn (degrees), the x range of the rotation
    /// plot.
    pub rotation_max_deg: f64,
    /// Settings shown above the table (name, value).
    pub settings: Vec<(String, String)>,
    /// The scenario text of each scheme (label, TOML).
    pub scenarios: Vec<(String, String)>,
}

/// The colour of a success rate `rate` in `[0, 1]` on a red → amber →
/// green scale (`#d62728` at 0, `#f0b400` at 0.5, `#2ca02c` at 1, linear in
/// between); grey `#999999` for a rate that is not a number (no valid
/// start). The report colours the success-rate cells and plot titles with it.
pub fn rate_colour(rate: f64) -> (u8, u8, u8) {
    const RED: [f64; 3] = [214.0, 39.0, 40.0];
    const AMBER: [f64; 3] = [240.0, 180.0, 0.0];
    const GREEN: [f64; 3] = [44.0, 160.0, 44.0];
    if !rate.is_finite() {
        return (153, 153, 153);
    }
    let r = rate.clamp(0.0, 1.0);
    let (a, b, t) = if r < 0.5 { (RED, AMBER, r / 0.5) } else { (AMBER, GREEN, (r - 0.5) / 0.5) };
    let mix = |i: usize| (a[i] + (b[i] - a[i]) * t).round() as u8;
    (mix(0), mix(1), mix(2))
}

/// [`rate_colour`] as `#rrggbb`.
pub fn rate_colour_hex(rate: f64) -> String {
    let (r, g, b) = rate_colour(rate);
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// Counts of one scheme.
#[derive(Debug, Clone, PartialEq)]
pub struct SchemeStats {
    /// Number of samples, invalid starts included.
    pub total: usize,
    /// Count per outcome, in the order of [`SweepData::outcomes`].
    pub counts: Vec<usize>,
    /// Median number of iterations of the converged runs.
    pub median_iterations: Option<usize>,
    /// Samples whose start was invalid ([`SampleOutcome::InvalidStart`]):
    /// counted apart, not in the success rate.
    pub invalid_starts: usize,
    /// Converged runs.
    pub converged: usize,
}

impl SchemeStats {
    /// Samples with a valid start: the denominator of the success rate.
    pub fn valid(&self) -> usize {
        self.total - self.invalid_starts
    }

    /// Success rate in `[0, 1]` over the valid starts (`NaN` without any).
    pub fn success_rate(&self) -> f64 {
        if self.valid() == 0 { f64::NAN } else { self.converged as f64 / self.valid() as f64 }
    }
}

impl SweepData {
    /// Counts per outcome of scheme `k`.
    pub fn stats(&self, k: usize) -> SchemeStats {
        let mut counts = vec![0; self.outcomes.len()];
        let mut total = 0;
        let mut iters = Vec::new();
        let mut invalid_starts = 0;
        for s in self.samples.iter().filter(|s| s.scheme == k) {
            total += 1;
            if s.outcome == SampleOutcome::InvalidStart {
                invalid_starts += 1;
            }
            if let Some(i) = self.outcomes.iter().position(|o| *o == s.outcome) {
                counts[i] += 1;
            }
            if s.outcome.is_success() {
                iters.push(s.iterations);
            }
        }
        iters.sort_unstable();
        let median_iterations = (!iters.is_empty()).then(|| iters[iters.len() / 2]);
        let converged = iters.len();
        SchemeStats { total, counts, median_iterations, invalid_starts, converged }
    }

    /// The outcomes that occur at least once, in table order.
    pub fn occurring_outcomes(&self) -> Vec<usize> {
        (0..self.outcomes.len()).filter(|&i| self.samples.iter().any(|s| s.outcome == self.outcomes[i])).collect()
    }
}
