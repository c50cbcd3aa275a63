//! # vservo
//!
//! Visual servoing in Rust: one dependency that re-exports the vservo crates.
//!
//! * [`core`]: geometry, cameras, visual features, interaction matrices and
//!   control laws (no I/O).
//! * [`sim`]: simulated robots (free camera, pan-tilt, serial arms,
//!   eye-to-hand, unicycle with pan camera), target motion, scenario files
//!   and the closed-loop runner.
//! * [`vision`]: pose estimation (P3P, PnP, DLT, POSIT, IPPE, virtual
//!   visual servoing with M-estimators, RANSAC), homography and epipolar
//!   geometry.
//! * [`image`]: grey images and their files, a renderer of planar targets,
//!   dot tracking and region moments.
//! * [`report`]: plots (SVG/PNG) and self-contained HTML reports of runs and
//!   sweeps.
//! * [`study`]: the "calibrate then servo" study (render a chessboard,
//!   calibrate, servo with the calibrated camera and a hand-eye error).
//! * [`nalgebra`]: the exact version of the linear-algebra crate every
//!   vservo type is built on, so users need not pin it themselves.
//!
//! One error type, [`Error`], wraps the errors of every crate, so that a
//! user's function can `?` across them:
//!
//! ```
//! use vservo::sim::runner::{RunOptions, Simulation};
//! use vservo::sim::scenario::{Scenario, builtin};
//!
//! fn run() -> vservo::Result<usize> {
//!     let text = builtin::get("ibvs-4-points").map(|b| b.text).unwrap_or_default();
//!     let scenario = Scenario::from_toml(text, "ibvs-4-points")?;
//!     let result = Simulation::new(&scenario)?.run(RunOptions::default())?;
//!     Ok(result.iterations)
//! }
//! assert!(run()? > 100);
//! # Ok::<(), vservo::Error>(())
//! ```
//!
//! See the repository README for the two commands to start with.

pub use nalgebra;
pub use vservo_core as core;
pub use vservo_core::{Pose, Screw, ThetaU};
pub use vservo_image as image;
pub use vservo_report as report;
pub use vservo_sim as sim;
pub use vservo_vision as vision;

pub mod study;

/// Any error of the vservo crates.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Mathematics: degenerate geometry, bad parameters (`vservo-core`).
    #[error(transparent)]
    Core(#[from] vservo_core::Error),
    /// Simulation: robots, targets, the runner (`vservo-sim`).
    #[error(transparent)]
    Sim(#[from] vservo_sim::SimError),
    /// A scenario file, located at file:line:column.
    #[error(transparent)]
    Scenario(#[from] vservo_sim::scenario::ScenarioError),
    /// Plots and reports (`vservo-report`).
    #[error(transparent)]
    Report(#[from] vservo_report::ReportError),
    /// Pose estimation and multi-view geometry (`vservo-vision`).
    #[error(transparent)]
    Vision(#[from] vservo_vision::Error),
    /// Images, rendering and tracking (`vservo-image`).
    #[error(transparent)]
    Image(#[from] vservo_image::ImageError),
}

/// Result alias with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
