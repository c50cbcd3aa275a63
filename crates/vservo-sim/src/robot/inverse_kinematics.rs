//! Inverse kinematics of a [`SerialArm`]: the joint positions that put the
//! end-effector at a given pose, found by Newton steps on the geometric
//! Jacobian from a starting configuration, within the joint limits.
//!
//! Used where a study gives a start as a pose but the robot is placed by
//! its joints (a sweep of an eye-to-hand arm whose camera is fixed by
//! `[robot] f_m_c`).

use super::SerialArm;
use super::common::least_squares;
use crate::error::{Result, SimError};
use vservo_core::{Pose, Screw, ThetaU};

/// Residual below which the pose is reached: position (m) and angle (rad).
const POSITION_TOLERANCE: f64 = 1e-10;
const ANGLE_TOLERANCE: f64 = 1e-10;
/// Newton steps before giving up.
const MAX_STEPS: usize = 200;
/// Largest joint step (rad or m): keeps the linearisation honest far from
/// the goal.
const MAX_STEP: f64 = 0.3;

impl SerialArm {
    /// Joint positions `q` with `f_m_e(q) = f_m_e*` (within 1e-10 m and
    /// 1e-10 rad), searched from `q_start` and kept inside the joint
    /// limits.
    ///
    /// Each step solves `J_g(q) Δq = [p* − p(q); θu(R* R(q)ᵀ)]` in the
    /// least-squares sense (minimum norm, truncated SVD), where `J_g` is
    /// the geometric Jacobian (linear velocity of the origin of `e` and
    /// angular velocity, axes of `f`) and `θu(R* Rᵀ)` the rotation still
    /// to make, in `f` (Siciliano et al., *Robotics: Modelling, Planning
    /// and Control*, §3.7, the Jacobian-inverse algorithm with unit gain).
    /// Steps longer than 0.3 (rad or m) are shortened and every step is
    /// clipped to the limits, so the solution found is the one reached
    /// continuously from `q_start` (a different branch needs another
    /// start).
    ///
    /// Errors: a wrong length or non-finite `q_start` or goal,
    /// [`SimError::Unreachable`] when no configuration is reached within
    /// the limits (out of reach, a pose the arm's joints cannot orient, a
    /// limit in the way, or a singular start from which no step helps).
    pub fn inverse_kinematics(&self, f_m_e_goal: &Pose, q_start: &[f64]) -> Result<Vec<f64>> {
        self.fk(q_start)?;
        if !f_m_e_goal.is_finite() {
            return Err(SimError::NonFinite { what: "inverse kinematics goal f_m_e" });
        }
        let limits: Vec<_> = self.joints().iter().map(|j| j.limit()).collect();
        let mut q: Vec<f64> = q_start.iter().zip(&limits).map(|(q, l)| q.clamp(l.min, l.max)).collect();
        let mut residual = (f64::INFINITY, f64::INFINITY);
        for _ in 0..=MAX_STEPS {
            let (f_m_e, jac) = self.kinematics(&q);
            let dp = f_m_e_goal.translation - f_m_e.translation;
            let dr = ThetaU::from_rotation(&(f_m_e_goal.rotation * f_m_e.rotation.inverse())).0;
            residual = (dp.norm(), dr.norm());
            if residual.0 < POSITION_TOLERANCE && residual.1 < ANGLE_TOLERANCE {
                return Ok(q);
            }
            let error = Screw::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
            let step = least_squares(&jac, &error)?;
            let norm = step.iter().take(q.len()).fold(0.0f64, |m, x| m.max(x.abs()));
            if norm == 0.0 {
                break;
            }
            let scale = (MAX_STEP / norm).min(1.0);
            for ((qi, dqi), l) in q.iter_mut().zip(step.iter()).zip(&limits) {
                *qi = (*qi + scale * dqi).clamp(l.min, l.max);
            }
        }
        Err(SimError::Unreachable { position: residual.0, angle_deg: residual.1.to_degrees() })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::robot::{JointLimit, Robot};
    use nalgebra::Vector3;

    fn close(a: &Pose, b: &Pose) -> (f64, f64) {
        let d = a.inverse() * *b;
        (d.translation.norm(), ThetaU::from_rotation(&d.rotation).angle())
    }

    #[test]
    fn reaches_poses_of_known_configurations_of_both_built_in_arms() {
        // Away from the singular all-zero configurations of both models.
        let starts = [[0.3, -1.2, 1.4, -0.8, 1.2, 0.4], [0.3, 0.8, -0.9, 0.4, 0.7, 0.2]];
        for (arm, q0) in [SerialArm::ur5e(), SerialArm::puma560()].into_iter().zip(starts) {
            for k in 0..20 {
                // A configuration a few tenths of a radian away, then its pose.
                let q_true: Vec<f64> =
                    q0.iter().enumerate().map(|(i, q)| q + 0.35 * ((k * 7 + i * 3) as f64).sin()).collect();
                let goal = arm.fk(&q_true).unwrap();
                let q = arm.inverse_kinematics(&goal, &q0).unwrap();
                let (dt, da) = close(&arm.fk(&q).unwrap(), &goal);
                assert!(dt < 1e-9 && da < 1e-9, "{}: residual {dt:e} m, {da:e} rad", arm.name());
            }
        }
    }

    #[test]
    fn out_of_reach_and_beyond_limits_are_unreachable() {
        let arm = SerialArm::ur5e();
        let q0 = [0.3, -1.2, 1.4, -0.8, 1.2, 0.4];
        let far = Pose::new(Vector3::new(5.0, 0.0, 0.0), ThetaU::new(0.0, 0.0, 0.0));
        assert!(
            matches!(arm.inverse_kinematics(&far, &q0), Err(SimError::Unreachable { position, .. }) if position > 3.0)
        );
        // Joint 0 locked near its start: a goal needing a large base turn.
        let mut table = SerialArm::ur5e_table();
        table[0] = table[0].with_limit(JointLimit::new(-0.01, 0.01).unwrap());
        let locked = SerialArm::new("locked", &table).unwrap();
        let mut q_turned = vec![0.0; 6];
        q_turned[0] = 1.0;
        q_turned[1] = -1.0;
        q_turned[2] = 1.0;
        let goal = SerialArm::ur5e().fk(&q_turned).unwrap();
        assert!(matches!(
            locked.inverse_kinematics(&goal, &[0.0, -1.0, 1.0, 0.0, 0.0, 0.0]),
            Err(SimError::Unreachable { .. })
        ));
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        let arm = SerialArm::puma560();
        let goal = arm.f_m_e();
        assert!(matches!(arm.inverse_kinematics(&goal, &[0.0; 5]), Err(SimError::JointCount { .. })));
        assert!(matches!(arm.inverse_kinematics(&goal, &[f64::NAN; 6]), Err(SimError::NonFinite { .. })));
        let mut nan = goal;
        nan.translation.x = f64::NAN;
        assert!(matches!(arm.inverse_kinematics(&nan, arm.joint_positions()), Err(SimError::NonFinite { .. })));
    }
}
