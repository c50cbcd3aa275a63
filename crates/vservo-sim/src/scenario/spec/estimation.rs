//! `[control] interaction` with the estimated interaction matrices (seed
//! 000, "Other approach: direct numerical estimation", pp. 46-47), the
//! `[control.broyden]` and `[control.learning]` tables, and `[control]
//! projector` (classical or the large projection operator of Marey &
//! Chaumette 2010).

use serde::{Deserialize, Deserializer, Serialize, Serializer, de};
use std::fmt;
use vservo_core::control::InteractionChoice;

/// `[control] interaction`: core's four choices and the two estimated
/// ones, which the runner computes and hands to the law as core's
/// [`InteractionChoice::Supplied`] matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum InteractionSpec {
    /// The current `L_s`.
    #[default]
    Current,
    /// The desired `L_s*`.
    Desired,
    /// `½ (L_s + L_s*)`.
    Mean,
    /// A matrix given in code (refused in a file).
    Supplied,
    /// `L̂` estimated on-line by the Broyden update from the measured `Δs`
    /// and the applied camera screw (`[control.broyden]`).
    Broyden,
    /// `L̂` learned off-line by least squares from exploratory motions
    /// before the loop, then constant (`[control.learning]`).
    Learned,
}

impl InteractionSpec {
    /// The core choice the law is built with: the estimated matrices are
    /// supplied to the task each iteration.
    pub fn choice(self) -> InteractionChoice {
        match self {
            Self::Current => InteractionChoice::Current,
            Self::Desired => InteractionChoice::Desired,
            Self::Mean => InteractionChoice::Mean,
            Self::Supplied | Self::Broyden | Self::Learned => InteractionChoice::Supplied,
        }
    }

    /// True for `broyden` and `learned`.
    pub fn is_estimated(self) -> bool {
        matches!(self, Self::Broyden | Self::Learned)
    }
}

impl From<InteractionChoice> for InteractionSpec {
    fn from(c: InteractionChoice) -> Self {
        match c {
            InteractionChoice::Current => Self::Current,
            InteractionChoice::Desired => Self::Desired,
            InteractionChoice::Mean => Self::Mean,
            InteractionChoice::Supplied => Self::Supplied,
        }
    }
}

impl PartialEq<InteractionChoice> for InteractionSpec {
    fn eq(&self, other: &InteractionChoice) -> bool {
        *self == Self::from(*other)
    }
}

/// Where the Broyden estimate starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum BroydenInitial {
    /// `L̂₀ = L_s*`, the model at the desired pose (default).
    #[default]
    Desired,
    /// `L̂₀ = L_s(t₀)`, the model at the start pose.
    Current,
}

/// `[control.broyden]`: the on-line update
/// `L̂ ← L̂ + α (Δs/dt − L̂ v) vᵀ / (vᵀ v)` (core's
/// [`BroydenEstimator`](vservo_core::feature::BroydenEstimator)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BroydenSpec {
    /// The rate `α ∈ (0, 1]` (default 0.1).
    #[serde(default = "default_alpha")]
    pub alpha: f64,
    /// The initial estimate (default `desired`).
    #[serde(default)]
    pub initial: BroydenInitial,
}

impl Default for BroydenSpec {
    fn default() -> Self {
        Self { alpha: default_alpha(), initial: BroydenInitial::default() }
    }
}

fn default_alpha() -> f64 {
    0.1
}

/// Where the exploratory motions of the off-line learning are made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum LearningPose {
    /// About the desired pose: the classic off-line calibration of `L̂`
    /// (default).
    #[default]
    Desired,
    /// About the start pose.
    Start,
}

/// `[control.learning]`: `samples` exploratory camera displacements
/// `δ = (a_t n_t, a_r n_r)` (`n_t`, `n_r` standard Gaussian 3-vectors),
/// each made both ways (`±δ`) about the sampling pose; with the measured
/// `Δs = (s(+δ) − s(−δ))/2`, `L̂ = B A⁺` (core's
/// [`learn_interaction`](vservo_core::feature::learn_interaction)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearningSpec {
    /// Number `N` of exploratory motions (default 12, at least 6).
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Translation amplitude `a_t` (m, default 0.005).
    #[serde(default = "default_translation")]
    pub translation: f64,
    /// Rotation amplitude `a_r` (°, default 0.5).
    #[serde(default = "default_rotation_deg")]
    pub rotation_deg: f64,
    /// Seed of the displacements (default 0).
    #[serde(default)]
    pub seed: u64,
    /// The sampling pose (default `desired`).
    #[serde(default)]
    pub at: LearningPose,
}

impl Default for LearningSpec {
    fn default() -> Self {
        Self {
            samples: default_samples(),
            translation: default_translation(),
            rotation_deg: default_rotation_deg(),
            seed: 0,
            at: LearningPose::default(),
        }
    }
}

fn default_samples() -> usize {
    12
}

fn default_translation() -> f64 {
    0.005
}

fn default_rotation_deg() -> f64 {
    0.5
}

/// `[control] projector`: how the `[[secondary]]` tasks are projected:
/// `"classical"` (`I − Ĵ⁺Ĵ`, default) or `{ large = [e0, e1] }`, the large
/// projection operator of Marey & Chaumette 2010 with its switch
/// `σ(‖e‖)` between `e0` and `e1` (core's
/// [`Projector`](vservo_core::control::Projector)).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ProjectorSpec {
    /// `I − Ĵ⁺Ĵ`.
    #[default]
    Classical,
    /// The switched large projector, thresholds `0 ≤ e0 < e1` on `‖e‖`.
    Large([f64; 2]),
}

impl ProjectorSpec {
    /// True for the classical projector.
    pub fn is_classical(&self) -> bool {
        *self == Self::Classical
    }
}

impl Serialize for ProjectorSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            Self::Classical => s.serialize_str("classical"),
            Self::Large(e) => {
                let mut m = s.serialize_map(Some(1))?;
                m.serialize_entry("large", e)?;
                m.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for ProjectorSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> de::Visitor<'de> for V {
            type Value = ProjectorSpec;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("\"classical\" or { large = [e0, e1] }")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<ProjectorSpec, E> {
                match v {
                    "classical" => Ok(ProjectorSpec::Classical),
                    other => Err(de::Error::unknown_variant(other, &["classical", "large"])),
                }
            }
            fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<ProjectorSpec, A::Error> {
                let key: String = map.next_key()?.ok_or_else(|| de::Error::missing_field("large"))?;
                if key != "large" {
                    return Err(de::Error::unknown_field(&key, &["large"]));
                }
                let e: [f64; 2] = map.next_value()?;
                if map.next_key::<String>()?.is_some() {
                    return Err(de::Error::custom("projector table takes only `large`"));
                }
                Ok(ProjectorSpec::Large(e))
            }
        }
        d.deserialize_any(V)
    }
}
