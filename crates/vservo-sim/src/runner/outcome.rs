//! How a run ends: the typed [`Outcome`], and the detection of an
//! oscillating error (the discrete-time law overshooting).

use crate::scenario::Scenario;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Outcome {
    /// `‖e‖` fell below `stop_error`.
    Converged,
    /// `e ≠ 0` but the control law cannot act on it (`L̂⁺e ≈ 0`): the camera
    /// stops away from the goal (a local minimum or a singularity).
    LocalMinimum,
    /// A tracked point left the image, went behind the camera, or a feature
    /// could not be measured.
    FeatureLeftImage,
    /// `‖e‖` exceeded `divergence_error`.
    Diverged,
    /// A joint reached a position limit.
    JointLimit,
    /// `max_iterations` iterations without another outcome.
    IterationLimit,
    /// `[pose] source = "estimated"`: the pose of a target could not be
    /// estimated from its image points (degenerate view, no solution).
    PoseLost,
    /// The error flips direction at every iteration without decreasing
    /// (`e_k · e_{k−1} < 0` for [`OSCILLATION_WINDOW`] iterations in a row
    /// while `‖e‖` stays above half its value at the start): the
    /// discrete-time law overshoots, typically `λ·dt ≥ 2`.
    Oscillation,
    /// Camera in the loop: the tracker lost a dot (it left its search
    /// window, touched the image border, merged with another, changed area)
    /// or the tracked region touched the image border.
    TrackLost,
}

impl Outcome {
    /// Every outcome, in a fixed order (for tables).
    pub const ALL: [Outcome; 9] = [
        Outcome::Converged,
        Outcome::LocalMinimum,
        Outcome::FeatureLeftImage,
        Outcome::Diverged,
        Outcome::JointLimit,
        Outcome::IterationLimit,
        Outcome::PoseLost,
        Outcome::TrackLost,
        Outcome::Oscillation,
    ];

    /// Its name in reports and CSV files.
    pub fn name(&self) -> &'static str {
        match self {
            Outcome::Converged => "converged",
            Outcome::LocalMinimum => "local-minimum",
            Outcome::FeatureLeftImage => "feature-left-image",
            Outcome::Diverged => "diverged",
            Outcome::JointLimit => "joint-limit",
            Outcome::IterationLimit => "iteration-limit",
            Outcome::PoseLost => "pose-lost",
            Outcome::TrackLost => "track-lost",
            Outcome::Oscillation => "oscillation",
        }
    }
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Iterations in a row of a sign-flipping, non-decreasing error that end a
/// run with [`Outcome::Oscillation`].
pub const OSCILLATION_WINDOW: usize = 20;

/// Watches `e_k · e_{k−1}` for the oscillation outcome (no allocation
/// after the first iterations).
pub(super) struct OscillationDetector {
    previous: Vec<f64>,
    flips: usize,
    start_norm: f64,
}

impl OscillationDetector {
    pub(super) fn new(capacity: usize) -> Self {
        Self { previous: Vec::with_capacity(capacity), flips: 0, start_norm: 0.0 }
    }

    /// `true` when the error has flipped direction at each of the last
    /// [`OSCILLATION_WINDOW`] iterations while staying above half its norm
    /// at the start of the streak.
    pub(super) fn observe(&mut self, e: &[f64], norm: f64) -> bool {
        let dot: f64 =
            if self.previous.len() == e.len() { self.previous.iter().zip(e).map(|(a, b)| a * b).sum() } else { 0.0 };
        if dot < 0.0 {
            if self.flips == 0 {
                self.start_norm = norm;
            }
            self.flips += 1;
        } else {
            self.flips = 0;
        }
        self.previous.clear();
        self.previous.extend_from_slice(e);
        self.flips >= OSCILLATION_WINDOW && norm > 0.5 * self.start_norm
    }
}

/// `"; λ·dt = X ≥ 2 ..."` when the scenario's gain explains an oscillation.
pub(super) fn gain_note(s: &Scenario) -> String {
    match crate::scenario::largest_gain_step(s) {
        Some(g) if g >= 2.0 => {
            format!(" (λ·dt = {g:.3} ≥ 2: the discrete-time law e_k+1 = (1 − λ·dt) e_k is unstable)")
        }
        _ => String::new(),
    }
}
