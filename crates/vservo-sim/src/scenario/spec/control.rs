//! `[control]`: the interaction matrix, gain, inverse and target-motion compensation.

use serde::{Deserialize, Deserializer, Serialize, Serializer, de};
use std::fmt;

/// Core's interaction-matrix choice, which `[control] interaction`
/// ([`InteractionSpec`](super::InteractionSpec)) maps to.
pub use vservo_core::control::InteractionChoice;

/// The gain: `gain = 0.5` (constant λ, 1/s) or
/// `gain = { adaptive = [λ0, λinf, λ'0] }`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GainSpec {
    /// Constant λ.
    Constant(f64),
    /// `λ(x) = (λ0 − λ∞) exp(−λ'0 x / (λ0 − λ∞)) + λ∞`, `x = ‖L̂⁺e‖∞`.
    Adaptive([f64; 3]),
}

impl Default for GainSpec {
    fn default() -> Self {
        Self::Constant(0.5)
    }
}

impl Serialize for GainSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            Self::Constant(l) => s.serialize_f64(*l),
            Self::Adaptive(a) => {
                let mut m = s.serialize_map(Some(1))?;
                m.serialize_entry("adaptive", a)?;
                m.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for GainSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> de::Visitor<'de> for V {
            type Value = GainSpec;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number λ (1/s) or { adaptive = [λ0, λinf, λ'0] }")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<GainSpec, E> {
                Ok(GainSpec::Constant(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<GainSpec, E> {
                Ok(GainSpec::Constant(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<GainSpec, E> {
                Ok(GainSpec::Constant(v as f64))
            }
            fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<GainSpec, A::Error> {
                let key: String = map.next_key()?.ok_or_else(|| de::Error::missing_field("adaptive"))?;
                if key != "adaptive" {
                    return Err(de::Error::unknown_field(&key, &["adaptive"]));
                }
                let a: [f64; 3] = map.next_value()?;
                if map.next_key::<String>()?.is_some() {
                    return Err(de::Error::custom("gain table takes only `adaptive`"));
                }
                Ok(GainSpec::Adaptive(a))
            }
        }
        d.deserialize_any(V)
    }
}

/// How `L̂` (or `Ĵ`) is inverted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum InverseSpec {
    /// Moore-Penrose pseudo-inverse by SVD (relative `rank_threshold`).
    #[default]
    PseudoInverse,
    /// Damped least squares `Ĵᵀ(ĴĴᵀ + μ²I)⁻¹` (`damping = μ`).
    DampedLeastSquares,
    /// The transpose `Ĵᵀ`.
    Transpose,
}

/// How the target motion `∂ê/∂t` is compensated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FeedForwardSpec {
    /// No compensation (static target assumed).
    #[default]
    None,
    /// The true target motion, known to the controller.
    Known,
    /// Estimated from successive measurements, Kalman-filtered.
    Kalman,
}

/// Kalman filter noises for `feed_forward = "kalman"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KalmanSpec {
    /// Process noise (spectral density of the target-motion acceleration).
    pub process_noise: f64,
    /// Measurement noise variance of the raw estimate.
    pub measurement_noise: f64,
}

/// `[control]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    /// `L̂` choice (default `current`): core's choices, or `broyden` /
    /// `learned`.
    #[serde(default)]
    pub interaction: super::InteractionSpec,
    /// The Broyden update (with `interaction = "broyden"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub broyden: Option<super::BroydenSpec>,
    /// The off-line learning (with `interaction = "learned"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learning: Option<super::LearningSpec>,
    /// Projector of the `[[secondary]]` tasks (default `classical`).
    #[serde(default, skip_serializing_if = "super::ProjectorSpec::is_classical")]
    pub projector: super::ProjectorSpec,
    /// Gain (default 0.5).
    #[serde(default)]
    pub gain: GainSpec,
    /// Inverse (default `pseudo-inverse`).
    #[serde(default)]
    pub inverse: InverseSpec,
    /// Relative rank threshold of the pseudo-inverse (default 1e-6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rank_threshold: Option<f64>,
    /// Damping μ of damped least squares (default 0.01).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// Integral (PI) gain μ: `I_{k+1} = I_k + μ e_k`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integral: Option<f64>,
    /// Anti-windup of the integral term (default false): the integral is
    /// held at every iteration whose command the robot's speed limits
    /// scaled down (conditional integration).
    #[serde(default, skip_serializing_if = "super::is_false")]
    pub anti_windup: bool,
    /// Target-motion compensation (default `none`).
    #[serde(default)]
    pub feed_forward: FeedForwardSpec,
    /// Kalman filter noises (for `feed_forward = "kalman"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kalman: Option<KalmanSpec>,
    /// Rate μ (1/s) of the continuity term that removes the velocity jump
    /// at start (Mansard & Chaumette 2007).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continuity: Option<f64>,
    /// How the free camera's speed limits scale the screw: `"scale-norms"`
    /// (default: `‖v‖`, `‖ω‖`) or `"scale-components"` (every `|v_i|`,
    /// `|ω_i|`, the whole screw scaled by its worst component).
    #[serde(default, skip_serializing_if = "is_default_rule")]
    pub saturation: SaturationSpec,
    /// Per-level settings of a priority stack (`[[control.level]]`, entry
    /// `i` for the features of `level = i`); a key left out takes its
    /// `[control]` value.
    #[serde(default, rename = "level", skip_serializing_if = "Vec::is_empty")]
    pub levels: Vec<LevelSpec>,
}

/// `[[control.level]]`: the gain, `L̂` and integral term of one level of a
/// priority stack.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct LevelSpec {
    /// Gain of the level (default `[control] gain`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain: Option<GainSpec>,
    /// `L̂` choice of the level (default `[control] interaction`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interaction: Option<InteractionChoice>,
    /// Integral gain μ of the level, `I_{k+1} = I_k + μ e_k` (default
    /// `[control] integral`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integral: Option<f64>,
}

fn is_default_rule(r: &SaturationSpec) -> bool {
    *r == SaturationSpec::default()
}

/// `[control] saturation`: how speed limits scale the screw (core's
/// [`SaturationRule`](vservo_core::control::SaturationRule)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SaturationSpec {
    /// `‖v‖ ≤ max_linear_speed`, `‖ω‖ ≤ max_angular_speed_deg` (default).
    #[default]
    ScaleNorms,
    /// Every `|v_i|`, `|ω_i|` within its bound.
    ScaleComponents,
}

impl SaturationSpec {
    /// The core rule.
    pub fn rule(self) -> vservo_core::control::SaturationRule {
        match self {
            SaturationSpec::ScaleNorms => vservo_core::control::SaturationRule::ScaleNorms,
            SaturationSpec::ScaleComponents => vservo_core::control::SaturationRule::ScaleComponents,
        }
    }
}
