//! `[image]` and `[tracker]`: the camera in the loop. Each frame is
//! rendered from the simulated world and the features are measured on it
//! by a tracker, instead of being projected exactly.

use serde::{Deserialize, Serialize};

/// `[image]`: how each frame is rendered (`vservo_image::render`).
///
/// Targets are drawn dark (`foreground`) on a light `background`: a
/// `points` target as one disc of radius `dot_radius` per point, in the
/// plane through the point parallel to the target's `(X, Y)` plane; a
/// `polygon` target as the filled polygon.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageSpec {
    /// Render every frame and measure the features on it (must be `true`:
    /// an `[image]` table that is not rendered would be ignored).
    pub render: bool,
    /// Radius of the dot drawn at each point of a `points` target (m,
    /// default 0.01).
    #[serde(default = "default_dot_radius")]
    pub dot_radius: f64,
    /// Grey level where no target is seen (0..=255, default 230).
    #[serde(default = "default_background")]
    pub background: f64,
    /// Grey level of the dots and polygons (0..=255, default 30).
    #[serde(default = "default_foreground")]
    pub foreground: f64,
    /// Gaussian noise added to every pixel (grey levels, default 0),
    /// seeded by `[noise] seed`.
    #[serde(default)]
    pub noise_sigma: f64,
    /// Gaussian blur (pixels, default 0).
    #[serde(default)]
    pub blur_sigma: f64,
    /// Illumination change `I ← gain · I + offset` (default 1).
    #[serde(default = "one")]
    pub gain: f64,
    /// See `gain` (grey levels, default 0).
    #[serde(default)]
    pub offset: f64,
    /// Anti-aliasing: `N x N` samples per edge pixel (1..=16, default 4).
    #[serde(default = "default_supersampling")]
    pub supersampling: u32,
}

fn default_dot_radius() -> f64 {
    0.01
}
fn default_background() -> f64 {
    230.0
}
fn default_foreground() -> f64 {
    30.0
}
fn one() -> f64 {
    1.0
}
fn default_supersampling() -> u32 {
    4
}

/// Which tracker measures the features on the rendered frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrackerKind {
    /// One dot tracker per point of the `points` targets
    /// (`vservo_image::tracker::MultiDotTracker`): the measured centres of
    /// gravity replace the projected points in point, pixel-point, polar,
    /// depth and discrete-moment features.
    Dots,
    /// Grey-level weighted region moments of the image
    /// (`vservo_image::moments`) feed the moment features of a `polygon`
    /// target.
    Moments,
}

/// `[tracker]`: the measurement on the rendered frames.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackerSpec {
    /// `dots` or `moments`.
    pub kind: TrackerKind,
    /// `dots`: a dot is lost when its area changes by more than this factor
    /// between two frames (> 1, default 1.5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_area_ratio: Option<f64>,
}
