//! The zoom of a free camera (`[robot] zoom`): the focal factor
//! `ρ = f/f0` as a seventh control variable (seed 000, "Image point
//! expressed in pixels — when focal length is an available supplementary
//! dof").
//!
//! Every iteration the true and estimated intrinsics are the `[camera]`
//! (and `[noise] estimated_camera`) ones with `px`, `py` times `ρ` (the
//! principal point is unchanged), the pixel points are measured with them,
//! and each row of the task gets the column `∂u/∂ρ = (u − u0)/ρ` (or
//! `(v − v0)/ρ`), `u0`, `v0` of the estimated camera, `u`, `v` measured.
//! The desired image is taught once, at the nominal focal length (`ρ = 1`).
//! After the law, `ρ̇ = u[6]` is limited to `max_rate`, integrated
//! (`ρ ← ρ + ρ̇ dt`) and clamped to `[min, max]`; reaching a bound stops the
//! run like a joint limit. `ρ` and `ρ̇` are recorded as the joint columns
//! `q`, `q̇`.

use super::{Cameras, MeasureInto, Simulation};
use crate::{SimError, StepReport, scenario::RobotSpec};
use vservo_core::{camera::PinholeCamera, control::Task};

/// The state of the zoom.
#[derive(Debug, Clone)]
pub(super) struct Zoom {
    min: f64,
    max: f64,
    max_rate: f64,
    /// The focal factor `ρ` (dimensionless).
    rho: f64,
    /// The nominal intrinsics (`ρ = 1`), true and estimated.
    truth: PinholeCamera,
    estimated: PinholeCamera,
    /// The desired feature values taught at `ρ = 1`.
    desired: Vec<f64>,
    taught: bool,
    /// The zoom column `∂s/∂ρ` of the task (reused buffer).
    column: Vec<f64>,
}

fn scaled(c: &PinholeCamera, rho: f64) -> PinholeCamera {
    PinholeCamera { px: c.px * rho, py: c.py * rho, ..*c }
}

impl Zoom {
    /// The zoom of a validated scenario's robot, if it has one.
    pub(super) fn new(robot: &RobotSpec, cams: &Cameras) -> Option<Self> {
        let RobotSpec::FreeCamera { zoom: Some(z), .. } = robot else { return None };
        Some(Self {
            min: z.min,
            max: z.max,
            max_rate: z.max_rate.unwrap_or(f64::INFINITY),
            rho: z.initial,
            truth: cams.truth,
            estimated: cams.estimated,
            desired: Vec::with_capacity(64),
            taught: false,
            column: Vec::with_capacity(64),
        })
    }

    /// The focal factor `ρ`.
    pub(super) fn rho(&self) -> f64 {
        self.rho
    }

    /// Sets the cameras' intrinsics for the focal factor `rho`.
    fn focus_at(&self, cams: &mut Cameras, rho: f64) {
        cams.truth = scaled(&self.truth, rho);
        cams.estimated = scaled(&self.estimated, rho);
    }

    /// Sets the cameras' intrinsics for the current `ρ`.
    pub(super) fn focus(&self, cams: &mut Cameras) {
        self.focus_at(cams, self.rho);
    }

    /// After the task is measured: the taught desired values (unless the
    /// file gives its own) and the zoom column of every row.
    pub(super) fn finish_task(&mut self, task: &mut Task, replace_desired: bool) -> vservo_core::Result<()> {
        if !self.taught {
            return Ok(());
        }
        if replace_desired {
            task.replace_desired_values(&self.desired)?;
        }
        let (u0, v0, rho) = (self.estimated.u0, self.estimated.v0, self.rho);
        self.column.clear();
        for (r, s) in task.values().iter().enumerate() {
            let centre = if task.component_name(r) == "v" { v0 } else { u0 };
            self.column.push((s - centre) / rho);
        }
        let column = &self.column;
        task.set_extra_columns(1, |r, _| column[r])
    }

    /// Integrates the commanded `ρ̇` (limited to `max_rate`) over `dt`,
    /// clamped to `[min, max]`; returns the applied rate and whether a
    /// bound was reached.
    fn step(&mut self, rate: f64, dt: f64) -> Result<(f64, bool), SimError> {
        if !rate.is_finite() {
            return Err(SimError::Core(vservo_core::Error::NonFinite { what: "zoom rate" }));
        }
        let rate = rate.clamp(-self.max_rate, self.max_rate);
        let next = self.rho + rate * dt;
        let clamped = next.clamp(self.min, self.max);
        let applied = (clamped - self.rho) / dt;
        self.rho = clamped;
        Ok((applied, clamped != next))
    }
}

impl Simulation {
    /// Teaches the desired image at the nominal focal length (once).
    pub(super) fn teach_zoom(&mut self) -> Result<(), SimError> {
        let Some(z) = &self.zoom else { return Ok(()) };
        if z.taught {
            return Ok(());
        }
        z.focus_at(&mut self.cams, 1.0);
        let mut poses = std::mem::take(&mut self.c_m_o);
        self.target_poses(0.0, &mut poses)?;
        self.c_m_o = poses;
        self.measure(MeasureInto::Task)?;
        let desired = self.task.desired_values();
        if let Some(z) = &mut self.zoom {
            z.desired.clear();
            z.desired.extend_from_slice(desired);
            z.taught = true;
            z.focus(&mut self.cams);
        }
        Ok(())
    }

    /// For a free camera, after the robot's step: the zoom's step (its
    /// applied `ρ̇` into `q_dot[0]`), and the executed command for the
    /// target-motion estimate (the applied screw, then `ρ̇`). Returns true
    /// when the zoom reached a bound.
    pub(super) fn free_camera_step(
        &mut self,
        report: &StepReport,
        q_dot: &mut [f64],
        dt: f64,
    ) -> Result<bool, SimError> {
        let Some(z) = &mut self.zoom else {
            self.set_measured_velocity(report.applied_camera_screw.as_slice())?;
            return Ok(false);
        };
        let rate = self.servo.output().command().get(6).copied().unwrap_or(0.0);
        let (applied, bound) = z.step(rate, dt)?;
        q_dot[0] = applied;
        let mut u = [0.0; 7];
        u[..6].copy_from_slice(report.applied_camera_screw.as_slice());
        u[6] = applied;
        self.set_measured_velocity(&u)?;
        Ok(bound)
    }
}
