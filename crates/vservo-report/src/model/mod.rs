//! What a report shows, as plain typed data: one run ([`RunData`], one
//! [`IterationRecord`] per control iteration) or a sweep ([`SweepData`]).
//! The plots and pages only draw these; nothing here computes control
//! quantities.

mod run;
mod sweep;

pub use run::{CameraFrames, IterationRecord, JointSeries, PoseRecord, RunData, VELOCITY_NAMES};
pub use sweep::{SampleOutcome, SchemeStats, SweepData, SweepSample, rate_colour, rate_colour_hex};
