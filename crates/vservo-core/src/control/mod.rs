//! Control laws: task function, interaction-matrix choice, inverses, gains,
//! robot mounting, target tracking, redundancy, task sequencing and
//! analysis (seed 000, pp. 59-94; seed 001, "Control issues",
//! "Classification of the vision-based tasks").
//!
//! One iteration of the loop:
//!
//! 1. [`Task`]: `task.clear()`, then `task.push(&s, &s_star, selection)` for
//!    every feature (any mix of families): it holds `s`, `s*`, `e = s − s*`,
//!    `L_s`, `L_s*` in reusable buffers.
//! 2. [`Servo`] (one task) or [`PriorityStack`] (several, strict priority):
//!    `servo.compute(&task)?` returns a [`ServoOutput`] with the command
//!    (camera screw or `q̇`), the gain used, the rank, singular values and
//!    condition number of `L̂`, and whether a local minimum was reached.
//! 3. Apply the command ([`FreeCamera::apply`] for a free-flying camera).
//!
//! No heap allocation happens in steps 1-2 once the buffers have the
//! task's size (proved by the counting-allocator test
//! `tests/control_alloc.rs`). The pseudo-inverse is computed by an
//! allocation-free one-sided Jacobi SVD ([`JacobiSvd`]) because nalgebra's
//! SVD allocates for dynamic matrices.
//!
//! ```
//! use vservo_core::{Pose, control::{FreeCamera, Selection, Servo, Task}, feature::PointFeature};
//! use nalgebra::Point3;
//! let points = [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]].map(|[x, y]| Point3::new(x, y, 0.0));
//! let cd_m_o = Pose::from_translation_tu_deg([0.0, 0.0, 0.75], [0.0; 3]);
//! let mut camera = FreeCamera::new(Pose::from_translation_tu_deg([0.05, -0.05, 0.9], [5.0, -5.0, 20.0]));
//! let mut task = Task::with_capacity(8);
//! let mut servo = Servo::builder().lambda(0.5).build()?;
//! for _ in 0..600 {
//!     task.clear();
//!     for p in &points {
//!         let s = PointFeature::from_object_point(&camera.c_m_o, p)?;
//!         let s_star = PointFeature::from_object_point(&cd_m_o, p)?;
//!         task.push(&s, &s_star, Selection::all())?;
//!     }
//!     let out = servo.compute(&task)?;
//!     camera.apply(out.velocity(), 0.04)?;
//! }
//! assert!(task.error_norm() < 1e-4);
//! # Ok::<(), vservo_core::Error>(())
//! ```
//!
//! The guide `docs/control.md` maps every slide of the seed to this API.

mod analysis;
mod command;
mod continuity;
mod extra_columns;
mod free_camera;
mod gain;
mod integral;
mod interaction;
mod large_projection;
mod mounting;
mod normal;
mod redundancy;
mod selection;
mod servo;
mod servo_config;
mod stack;
mod stack_rate;
mod svd;
mod task;
mod tracking;

pub use analysis::{
    LinkName, LocalMinimumCheck, Stability, VirtualLink, classify, classify_task, local_minimum, stability,
};
pub use free_camera::{FreeCamera, integrate_camera};
pub use gain::{Gain, Saturation, SaturationRule, saturate};
pub use interaction::InteractionChoice;
pub use large_projection::{ConstantMotion, ProjectedMotion, ProjectedMotionLaw, Projector, large_projection_switch};
pub use mounting::Mounting;
pub use redundancy::{AxialTrajectory, JointLimitAvoidance, SecondaryTask};
pub use selection::Selection;
pub use servo::{Servo, ServoBuilder, ServoConfig, ServoOutput};
pub use stack::{Level, PriorityStack, StackConfig, StackOutput};
pub use svd::{DEFAULT_RANK_THRESHOLD, InverseMethod, JacobiSvd, WARM_RESTART};
pub use task::{Task, TaskEntry};
pub use tracking::{KalmanConfig, TargetMotion, TargetMotionFilter};

#[cfg(doctest)]
#[doc = include_str!("../../../../docs/control.md")]
struct ControlGuide;
