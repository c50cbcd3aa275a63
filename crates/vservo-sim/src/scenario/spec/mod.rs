//! The scenario file schema (TOML, serde). Every key, its unit and its
//! default are listed in `docs/scenarios.md`; this file is the source of
//! that page.

use serde::{Deserialize, Serialize};

mod arm;
mod control;
mod estimation;
mod extent;
mod feature;
mod image;
mod pose;
mod target;
mod transform;

pub use arm::*;
pub use control::*;
pub use estimation::*;
pub use extent::*;
pub use feature::*;
pub use image::*;
pub use pose::*;
pub use target::*;
pub use transform::*;

/// A whole experiment: camera, robot, targets, features, initial and
/// desired configuration, control options, noise and stop criteria.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name used in reports and output folders.
    pub name: String,
    /// One-line description (optional).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Control period (s).
    pub dt: f64,
    /// Iteration cap.
    pub max_iterations: usize,
    /// Convergence: stop when `‖e‖` falls below this value.
    pub stop_error: f64,
    /// Keep iterating through a local minimum (`L̂⁺e ≈ 0` with `e ≠ 0`)
    /// instead of stopping there; the run records the first iteration and
    /// the number of iterations in one (default false).
    #[serde(default, skip_serializing_if = "is_false")]
    pub run_through_local_minimum: bool,
    /// Divergence: stop when `‖e‖` exceeds this value (default 1e3).
    #[serde(default = "default_divergence", skip_serializing_if = "is_default_divergence")]
    pub divergence_error: f64,
    /// The camera.
    pub camera: CameraSpec,
    /// The robot carrying (or watching) the camera.
    pub robot: RobotSpec,
    /// Initial object pose in the camera frame `c_m_o` (required, except
    /// for an eye-to-hand robot placed by `f_m_c`, where it follows from
    /// the joints; an absent table is the empty pose).
    #[serde(default)]
    pub initial: PoseSpec,
    /// Desired configuration: `cd_m_o`, or feature values.
    pub desired: DesiredSpec,
    /// Observed objects (`[[target]]`).
    #[serde(rename = "target")]
    pub targets: Vec<TargetSpec>,
    /// Visual features (`[[feature]]`), stacked in order.
    #[serde(rename = "feature")]
    pub features: Vec<FeatureSpec>,
    /// Control law options.
    #[serde(default)]
    pub control: ControlSpec,
    /// Measurement noise and calibration errors.
    #[serde(default, skip_serializing_if = "NoiseSpec::is_default")]
    pub noise: NoiseSpec,
    /// Where the 3D features' current pose comes from (`[pose]`, default
    /// the true pose).
    #[serde(default, skip_serializing_if = "PoseSourceSpec::is_true")]
    pub pose: PoseSourceSpec,
    /// Camera in the loop: render every frame (`[image]`, default: exact
    /// projection, no image).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image: Option<ImageSpec>,
    /// The tracker that measures the features on the rendered frames
    /// (`[tracker]`, with `[image]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracker: Option<TrackerSpec>,
    /// Secondary tasks projected in the null space of the visual task
    /// (`[[secondary]]`).
    #[serde(default, rename = "secondary", skip_serializing_if = "Vec::is_empty")]
    pub secondary: Vec<SecondarySpec>,
    /// Monte Carlo sampling of initial poses for `vservo sweep`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<SweepSpec>,
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn default_divergence() -> f64 {
    1e3
}

fn is_default_divergence(x: &f64) -> bool {
    *x == default_divergence()
}

/// Camera projection model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum CameraModelKind {
    /// Perspective pinhole (with optional radial distortion).
    #[default]
    Pinhole,
    /// Unified central omnidirectional model with mirror parameter `xi`.
    Unified,
}

/// `[camera]`: intrinsics and image size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Projection model.
    #[serde(default)]
    pub model: CameraModelKind,
    /// Focal length over pixel width (px).
    pub px: f64,
    /// Focal length over pixel height (px).
    pub py: f64,
    /// Principal point abscissa (px).
    pub u0: f64,
    /// Principal point ordinate (px).
    pub v0: f64,
    /// Image width (px), or `"unbounded"` (no border).
    pub width: ImageExtent,
    /// Image height (px), or `"unbounded"`; may be left out when the width
    /// is unbounded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<ImageExtent>,
    /// Radial distortion, undistorted → distorted (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub kud: f64,
    /// Radial distortion, distorted → undistorted (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub kdu: f64,
    /// Mirror parameter ξ of the unified model (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub xi: f64,
}

impl CameraSpec {
    /// The image size, `None` for an unbounded image (or a bounded width
    /// without a height, which `check` refuses).
    pub fn image_size(&self) -> Option<vservo_core::camera::ImageSize> {
        match (self.width, self.height) {
            (ImageExtent::Pixels(w), Some(ImageExtent::Pixels(h))) => Some(vservo_core::camera::ImageSize::new(w, h)),
            _ => None,
        }
    }
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

fn is_default_integration(i: &BaseIntegrationSpec) -> bool {
    *i == BaseIntegrationSpec::Exact
}

/// How a unicycle's base motion is integrated over `dt`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum BaseIntegrationSpec {
    /// The exact arc of a circle (exponential map).
    #[default]
    Exact,
    /// One explicit Euler step on `(x, y, θ)`.
    Euler,
}

/// `[robot] zoom = { min, max, max_rate, initial }` of a free camera: the
/// focal factor `ρ = f/f0` (dimensionless; the intrinsics `px`, `py` are
/// the `[camera]` ones times `ρ`, the principal point is unchanged) is a
/// control variable, with the column `∂(u, v)/∂ρ = ((u − u0)/ρ, (v − v0)/ρ)`
/// of seed 000 ("Image point expressed in pixels — when focal length is an
/// available supplementary dof").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZoomSpec {
    /// Smallest focal factor (`> 0`, `< initial`).
    pub min: f64,
    /// Largest focal factor (`> initial`).
    pub max: f64,
    /// Largest `|ρ̇|` (1/s, `> 0`); default no limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_rate: Option<f64>,
    /// Focal factor at the start (default 1: the `[camera]` intrinsics).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub initial: f64,
}

fn is_one(x: &f64) -> bool {
    *x == 1.0
}

/// `[robot]`: which robot and its limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RobotSpec {
    /// A free-flying camera (the classic simulator).
    FreeCamera {
        /// Linear speed limit (m/s); the whole screw is scaled.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_linear_speed: Option<f64>,
        /// Angular speed limit (°/s); the whole screw is scaled.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_angular_speed_deg: Option<f64>,
        /// A zoom: the focal length as a seventh control variable (with
        /// `pixel-point` features only).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        zoom: Option<ZoomSpec>,
    },
    /// A pan-tilt head with the camera at the centre of rotation
    /// (2 joints: pan about the camera's y axis, tilt about x).
    PanTilt {
        /// Initial pan and tilt (°, default 0).
        #[serde(default)]
        q0_deg: [f64; 2],
        /// Joint speed limits (°/s), one per joint.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_joint_speed_deg: Option<[f64; 2]>,
    },
    /// A 6-joint arm with the camera on its flange (eye-in-hand).
    Arm {
        /// Arm model: a built-in name or a DH table.
        model: ArmSpec,
        /// Initial joint positions (°).
        q0_deg: Vec<f64>,
        /// Camera pose on the flange `e_m_c` (default identity).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        e_m_c: Option<PoseSpec>,
        /// The hand-eye transform the controller believes (a calibration
        /// error): its camera Jacobian `c_J` is computed with it; default
        /// the true `e_m_c`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        estimated_e_m_c: Option<Box<PoseSpec>>,
        /// Joint speed limits (°/s), one per joint (default: the model's).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_joint_speed_deg: Option<Vec<f64>>,
    },
    /// A fixed camera watching the target carried by an arm (eye-to-hand).
    EyeToHand {
        /// Arm model: a built-in name or a DH table.
        model: ArmSpec,
        /// Initial joint positions (°).
        q0_deg: Vec<f64>,
        /// Pose of the carried object on the flange `e_m_o`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        e_m_o: Option<PoseSpec>,
        /// Joint speed limits (°/s), one per joint (default: the model's).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_joint_speed_deg: Option<Vec<f64>>,
        /// Pose of the fixed camera in the arm's base frame `f_m_c`; the
        /// start `c_m_o = f_m_c⁻¹ f_m_e(q0) e_m_o` then follows and
        /// `[initial]` is left out. Default: the camera placed where it
        /// sees target 0 at `[initial]`, `f_m_c = f_m_e(q0) e_m_o c_m_o⁻¹`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        f_m_c: Option<Box<PoseSpec>>,
        /// The camera placement the controller believes (an extrinsic
        /// calibration error): its camera Jacobian `c_J = −c_V_f f_J_e`
        /// uses it; default the true `f_m_c`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        estimated_f_m_c: Option<Box<PoseSpec>>,
    },
    /// A unicycle mobile base with a pan camera (3 inputs: forward speed,
    /// yaw rate, pan rate), or without the pan joint (2 inputs).
    Unicycle {
        /// The camera is on a pan joint (default true); `false`: fixed on
        /// the base, two inputs `(v, ω)`.
        #[serde(default = "yes", skip_serializing_if = "is_true")]
        pan: bool,
        /// Initial pan angle (°, default 0; 0 without the pan joint).
        #[serde(default, skip_serializing_if = "is_zero")]
        pan0_deg: f64,
        /// Camera pose on the pan platform `e_m_c` (default: 5 cm ahead of
        /// the pan axis, looking forward).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        e_m_c: Option<PoseSpec>,
        /// Integration of the base motion (default exact).
        #[serde(default, skip_serializing_if = "is_default_integration")]
        integration: BaseIntegrationSpec,
        /// Speed limits: forward (m/s), yaw (°/s) and, with the pan joint,
        /// pan (°/s).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_speed: Option<Vec<f64>>,
    },
}

/// `[desired]`: the goal, as a desired pose `cd_m_o` (features are then
/// computed there, with their interaction matrix `L*`) or as raw desired
/// feature values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct DesiredSpec {
    /// Desired translation (m) of `cd_m_o`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t: Option<[f64; 3]>,
    /// Desired θu (°) of `cd_m_o`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tu_deg: Option<[f64; 3]>,
    /// Desired rotation as roll, pitch, yaw (°), instead of `tu_deg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy_deg: Option<[f64; 3]>,
    /// Desired rotation as a unit quaternion `[w, x, y, z]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quaternion: Option<[f64; 4]>,
    /// The whole desired pose as a 4x4 homogeneous matrix (row by row).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix: Option<[[f64; 4]; 4]>,
    /// Desired feature values `s*`, one per (selected) component, in task
    /// order; `L*` is then unavailable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<f64>>,
}

/// `[noise]`: measurement models, seeded and reproducible.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Random seed (default 0).
    #[serde(default)]
    pub seed: u64,
    /// Standard deviation of the Gaussian pixel noise on image points (px).
    #[serde(default)]
    pub pixel_sigma: f64,
    /// The intrinsics the controller believes (coarse calibration); the
    /// true ones are `[camera]`. Keys `px`, `py`, `u0`, `v0`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimated_camera: Option<EstimatedCameraSpec>,
}

impl NoiseSpec {
    fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// The controller's (wrong) intrinsics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatedCameraSpec {
    /// px (px).
    pub px: f64,
    /// py (px).
    pub py: f64,
    /// u0 (px).
    pub u0: f64,
    /// v0 (px).
    pub v0: f64,
}

/// `[[secondary]]`: a secondary task in the null space of the visual task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SecondarySpec {
    /// Motion at constant velocity along the optical axis (m/s), seed 000
    /// "Example of secondary tasks".
    OpticalAxis {
        /// Speed (m/s).
        speed: f64,
        /// Weight of the secondary task (default 1).
        #[serde(default = "one")]
        weight: f64,
    },
    /// Joint-limit avoidance (Marchand et al. 1996) on the robot's
    /// configuration `q`: arm joints, pan-tilt joints, the unicycle's pan,
    /// or the free camera's pose in the world (`min`, `max`).
    JointLimits {
        /// Activation threshold as a fraction of each joint range (default 0.1).
        #[serde(default = "tenth")]
        activation: f64,
        /// Weight (default 1).
        #[serde(default = "one")]
        weight: f64,
        /// Free camera only (required there): lower bounds of
        /// `q = (x, y, z, a, b, c)`, the camera position in the world (m)
        /// and its Rxyz angles (°, `f_R_c = Rx(a) Ry(b) Rz(c)`); `-inf`
        /// leaves a coordinate free.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        min: Option<[f64; 6]>,
        /// Free camera only: upper bounds of `q` (m, °); `inf` leaves a
        /// coordinate free.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max: Option<[f64; 6]>,
    },
    /// A constant desired motion `u₂` projected by `[control] projector`
    /// (core's `ConstantMotion`): the camera screw `velocity` for the free
    /// camera, or the robot's input velocities `joint_velocity`.
    Motion {
        /// Free camera: `[vx, vy, vz, wx, wy, wz]` in the camera frame (m/s
        /// and °/s).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        velocity: Option<[f64; 6]>,
        /// Robots: one value per input (°/s for revolute joints and angular
        /// rates, m/s for prismatic joints and the unicycle's forward speed).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        joint_velocity: Option<Vec<f64>>,
        /// Weight (default 1).
        #[serde(default = "one")]
        weight: f64,
    },
}

fn one() -> f64 {
    1.0
}

fn tenth() -> f64 {
    0.1
}

/// `[sweep]`: how `vservo sweep` draws initial poses around the desired one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Largest translation offset per axis (m).
    pub translation: f64,
    /// Largest rotation angle (°), about a uniformly random axis.
    pub rotation_deg: f64,
    /// Random seed (default 0).
    #[serde(default)]
    pub seed: u64,
}
