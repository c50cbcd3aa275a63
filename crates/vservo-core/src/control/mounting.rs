//! How the camera is carried, and so what the control law outputs (seed
//! 000, "Robot Jacobian" and "Eye-in-Hand / Eye-to-Hand").

use crate::{Error, Result, Screw};
use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut, Dim, Matrix, Matrix6, RawStorage};

/// The mounting of the camera, which fixes the control variables `u`.
///
/// With `ṡ = L_s v_c + ∂s/∂t` (camera screw `v_c` relative to the scene,
/// camera frame), the seed gives
///
/// * eye-in-hand: `ṡ = L_s c_V_e e_J_e q̇ + ∂s/∂t`,
/// * eye-to-hand: `ṡ = −L_s c_V_f f_J_e q̇ + ∂s/∂t` (a fixed camera sees the
///   end-effector move, so the relative camera screw is minus the
///   end-effector's),
///
/// so the control laws invert the task Jacobian `Ĵ = L̂ M` with `M = I₆`,
/// `M = c_V_e e_J_e` or `M = −c_V_f f_J_e` (6 x n).
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mounting {
    /// A free-flying camera: `u` is the camera screw `v_c` (6).
    #[default]
    FreeCamera,
    /// Camera on the end-effector: `u = q̇` through `M = c_V_e e_J_e`, with
    /// `c_V_e` the velocity twist of `c_m_e` and `e_J_e` the robot Jacobian
    /// in the end-effector frame (6 x n).
    EyeInHand,
    /// Fixed camera watching the end-effector: `u = q̇` through
    /// `M = −c_V_f f_J_e`, with `c_V_f` the velocity twist of `c_m_f` and
    /// `f_J_e` the Jacobian giving the end-effector screw expressed in the
    /// fixed frame `f` at its origin (`f_J_e = f_V_e e_J_e`).
    EyeToHand,
}

/// The map `M` (6 x n) from the control variables to the camera screw,
/// kept in a reusable buffer.
#[derive(Debug, Clone)]
pub(crate) struct ControlMap {
    pub(crate) mounting: Mounting,
    m: DMatrix<f64>,
    set: bool,
}

impl ControlMap {
    pub(crate) fn new(mounting: Mounting) -> Self {
        Self { mounting, m: DMatrix::zeros(6, 0), set: false }
    }

    /// Stores `M = ± twist · jacobian` for the robot mountings.
    pub(crate) fn set<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
        &mut self,
        twist: &Matrix6<f64>,
        jacobian: &Matrix<f64, R, C, S>,
    ) -> Result<()> {
        let sign = match self.mounting {
            Mounting::FreeCamera => {
                return Err(Error::RobotJacobianOnFreeCamera);
            }
            Mounting::EyeInHand => 1.0,
            Mounting::EyeToHand => -1.0,
        };
        if jacobian.nrows() != 6 {
            return Err(Error::DimensionMismatch { what: "robot Jacobian rows", expected: 6, got: jacobian.nrows() });
        }
        let n = jacobian.ncols();
        if n == 0 {
            return Err(Error::DimensionMismatch { what: "robot Jacobian columns (joints)", expected: 1, got: 0 });
        }
        if twist.iter().chain(jacobian.iter()).any(|x| !x.is_finite()) {
            return Err(Error::NonFinite { what: "twist matrix or robot Jacobian" });
        }
        if self.m.ncols() != n {
            self.m = DMatrix::zeros(6, n);
        }
        for c in 0..n {
            for r in 0..6 {
                let mut acc = 0.0;
                for i in 0..6 {
                    acc += twist[(r, i)] * jacobian[(i, c)];
                }
                self.m[(r, c)] = sign * acc;
            }
        }
        self.set = true;
        Ok(())
    }

    /// Number of control variables `n`.
    pub(crate) fn dim(&self) -> Result<usize> {
        match self.mounting {
            Mounting::FreeCamera => Ok(6),
            _ if self.set => Ok(self.m.ncols()),
            _ => Err(Error::RobotJacobianNotSet),
        }
    }

    /// `out = L̂ M` (`k x n`, the shape of `out`).
    pub(crate) fn jacobian(&self, l_hat: DMatrixView<'_, f64>, mut out: DMatrixViewMut<'_, f64>) {
        match self.mounting {
            Mounting::FreeCamera => out.copy_from(&l_hat),
            _ => super::interaction::mul_into(l_hat, self.m.view((0, 0), (6, self.m.ncols())), out),
        }
    }

    /// The camera screw `M u[..n]` of the control `u` (entries past the
    /// first `n`, the extra control columns of the task, do not move the
    /// camera).
    pub(crate) fn screw(&self, u: &[f64]) -> Screw {
        match self.mounting {
            Mounting::FreeCamera => Screw::from_column_slice(&u[..6]),
            _ => {
                let mut v = Screw::zeros();
                for (c, uc) in u.iter().take(self.m.ncols()).enumerate() {
                    for r in 0..6 {
                        v[r] += self.m[(r, c)] * uc;
                    }
                }
                v
            }
        }
    }
}
