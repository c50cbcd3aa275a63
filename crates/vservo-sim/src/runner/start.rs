//! Whether a simulation can start: every tracked image point in front of
//! the camera and inside the image at the initial pose (the test the first
//! iteration of [`Simulation::run`] makes). Sweeps use it to tell an
//! invalid start from a failed run.

use super::Simulation;
use crate::SimError;

impl Simulation {
    /// `Ok(None)` when every tracked point projects inside the image at the
    /// initial pose; `Ok(Some(reason))` naming the first point that is
    /// behind the camera or outside the image. Errors are those of the
    /// target poses at `t = 0`.
    pub fn initial_view_problem(&self) -> Result<Option<String>, SimError> {
        let mut poses = self.c_m_o.clone();
        self.target_poses(0.0, &mut poses)?;
        for (j, (i, p)) in self.tracked.iter().enumerate() {
            let c_p = poses[*i].transform_point(p);
            match self.cams.project(&c_p) {
                Ok((u, v)) if self.cams.in_image(u, v) => {}
                Ok((u, v)) => return Ok(Some(format!("point {j} starts outside the image at ({u:.1}, {v:.1}) px"))),
                Err(e) => return Ok(Some(format!("point {j} cannot be seen at the start: {e}"))),
            }
        }
        Ok(None)
    }

    /// True when [`initial_view_problem`](Self::initial_view_problem)
    /// finds no problem.
    pub fn initial_view_is_valid(&self) -> Result<bool, SimError> {
        Ok(self.initial_view_problem()?.is_none())
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::scenario::{Scenario, builtin};
    use vservo_core::Pose;

    fn ibvs() -> Scenario {
        Scenario::from_toml(builtin::get(builtin::DEFAULT).unwrap().text, "builtin").unwrap()
    }

    #[test]
    fn the_default_start_is_valid() {
        let sim = Simulation::new(&ibvs()).unwrap();
        assert!(sim.initial_view_is_valid().unwrap());
    }

    #[test]
    fn a_target_behind_or_beside_the_camera_is_an_invalid_start() {
        let s = ibvs();
        let behind = Pose::from_translation_tu_deg([0.0, 0.0, -0.5], [0.0, 0.0, 0.0]);
        let sim = Simulation::with_initial_pose(&s, &behind).unwrap();
        assert!(sim.initial_view_problem().unwrap().unwrap().contains("point 0"));
        let beside = Pose::from_translation_tu_deg([3.0, 0.0, 0.5], [0.0, 0.0, 0.0]);
        let sim = Simulation::with_initial_pose(&s, &beside).unwrap();
        assert!(sim.initial_view_problem().unwrap().unwrap().contains("outside the image"));
    }
}
