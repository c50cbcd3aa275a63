//! Scenario files: a whole experiment in one TOML file (schema in
//! [`spec`], documented key by key in `docs/scenarios.md`), parsed with
//! errors that name the file, the line and the key, and list the accepted
//! values.
//!
//! ```
//! use vservo_sim::scenario::{Scenario, builtin};
//! let text = builtin::get("ibvs-4-points").expect("built in").text;
//! let scenario = Scenario::from_toml(text, "ibvs-4-points.toml")?;
//! assert_eq!(scenario.features.len(), 1);
//! # Ok::<(), vservo_sim::scenario::ScenarioError>(())
//! ```

pub mod builtin;
pub(crate) mod error;
mod locate;
pub mod spec;
mod validate;
mod warnings;

pub use validate::{MAX_LEVELS, accepted_targets, component_names, level_count};
pub(crate) use validate::{plane_normal, pose as validate_pose, task_rows, uses_pose};

pub use error::ScenarioError;
pub use spec::*;
pub use warnings::{Warning, largest_gain_step};

/// The largest `max_iterations` a scenario may ask for: a recorded run
/// keeps every row in memory (a few hundred bytes each).
pub const MAX_ITERATIONS: usize = 1_000_000;

impl Scenario {
    /// Parses and validates a scenario. `origin` names the file in errors.
    ///
    /// Files the scenario names (a URDF arm, `[robot] model = { urdf }`) are
    /// read relative to the folder of `origin` when `origin` is the path of
    /// an existing file, else relative to the current folder.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ScenarioError> {
        let mut scenario: Scenario = toml::from_str(text).map_err(|e| locate::from_toml_error(&e, text, origin))?;
        let path = std::path::Path::new(origin);
        let dir = if path.is_file() { path.parent() } else { None };
        if let RobotSpec::Arm { model, .. } | RobotSpec::EyeToHand { model, .. } = &mut scenario.robot
            && let Err(message) = model.load_files(dir)
        {
            let (line, column) = locate::key_position(text, "robot.model");
            return Err(ScenarioError {
                origin: origin.to_string(),
                line,
                column,
                key: Some("robot.model.urdf".into()),
                message,
            });
        }
        validate::validate(&scenario, true).map_err(|issue| {
            let (line, column) = match locate::key_position(text, &issue.key) {
                // A missing top-level table belongs to the document: line 1.
                (None, _) if issue.message.starts_with("missing field") => (Some(1), Some(1)),
                at => at,
            };
            ScenarioError { origin: origin.to_string(), line, column, key: Some(issue.key), message: issue.message }
        })?;
        Ok(scenario)
    }

    /// Checks a scenario built or edited in code with the same rules as
    /// [`Scenario::from_toml`] (every key's range, the target indices, the
    /// component names of `select`, the geometry in front of the camera).
    /// The error names the key; its line and column are unknown.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        validate_for_simulation(self, true)
    }

    /// Reads, parses and validates a scenario file.
    pub fn from_file(path: &std::path::Path) -> Result<Self, ScenarioError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
            origin: origin.clone(),
            line: None,
            column: None,
            key: None,
            message: format!("cannot read the file: {e}"),
        })?;
        Self::from_toml(&text, &origin)
    }

    /// The initial object pose in the camera frame `c_m_o`: `[initial]`,
    /// or [`fixed_camera_start`](Self::fixed_camera_start) when the camera
    /// is placed by `[robot] f_m_c`.
    pub fn initial_pose(&self) -> vservo_core::Pose {
        self.fixed_camera_start().unwrap_or_else(|| validate::pose(&self.initial))
    }

    /// With an eye-to-hand robot placed by `[robot] f_m_c`, the start
    /// `c_m_o = f_m_c⁻¹ · f_m_e(q0) · e_m_o` (seed 000, "Eye-to-Hand
    /// system"); `None` for every other robot, or when the arm cannot be
    /// built (the checks report why).
    pub fn fixed_camera_start(&self) -> Option<vservo_core::Pose> {
        let RobotSpec::EyeToHand { model, q0_deg, e_m_o, f_m_c: Some(f_m_c), .. } = &self.robot else {
            return None;
        };
        let arm = model.build_at(q0_deg, None).ok()?;
        let e_m_o = e_m_o.as_ref().map(validate::pose).unwrap_or_default();
        Some(validate::pose(f_m_c).inverse() * arm.f_m_e() * e_m_o)
    }

    /// For an eye-to-hand arm placed by `[robot] f_m_c`, the same scenario
    /// started at `c_m_o` instead: `q0_deg` becomes the joint configuration
    /// that holds the object there, `f_m_e(q) = f_m_c · c_m_o · e_m_o⁻¹`,
    /// solved by [`crate::SerialArm::inverse_kinematics`] from the
    /// scenario's own `q0_deg`. `Ok(None)` for every other robot (their
    /// start is a pose already).
    ///
    /// Errors: the arm cannot be built, or [`crate::SimError::Unreachable`].
    pub fn reaching(&self, c_m_o: &vservo_core::Pose) -> Result<Option<Scenario>, crate::SimError> {
        let RobotSpec::EyeToHand { model, q0_deg, e_m_o, f_m_c: Some(f_m_c), .. } = &self.robot else {
            return Ok(None);
        };
        let arm = model.build_at(q0_deg, None)?;
        let e_m_o = e_m_o.as_ref().map(validate::pose).unwrap_or_default();
        let goal = validate::pose(f_m_c) * *c_m_o * e_m_o.inverse();
        let q = arm.inverse_kinematics(&goal, crate::Robot::joint_positions(&arm))?;
        let mut moved = self.clone();
        if let RobotSpec::EyeToHand { q0_deg, .. } = &mut moved.robot {
            *q0_deg = q
                .iter()
                .zip(arm.joints())
                .map(|(q, j)| if j.kind() == crate::robot::JointKind::Prismatic { *q } else { q.to_degrees() })
                .collect();
        }
        Ok(Some(moved))
    }

    /// The desired object pose `cd_m_o`, when the goal is given as a pose.
    pub fn desired_pose(&self) -> Option<vservo_core::Pose> {
        validate::desired_pose(&self.desired)
    }

    /// The scenario as TOML text (parses back to the same scenario).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise this scenario: {e}\n"))
    }
}

/// [`Scenario::validate`], with `[[feature]]` optional when
/// `needs_features` is false (the user supplies features of their own).
pub(crate) fn validate_for_simulation(s: &Scenario, needs_features: bool) -> Result<(), ScenarioError> {
    validate::validate(s, needs_features).map_err(|issue| ScenarioError {
        origin: s.name.clone(),
        line: None,
        column: None,
        key: Some(issue.key),
        message: issue.message,
    })
}

/// A validation problem before it is located in the text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Issue {
    pub key: String,
    pub message: String,
}

#[cfg(test)]
mod stack_tests;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod zoom_tests;
