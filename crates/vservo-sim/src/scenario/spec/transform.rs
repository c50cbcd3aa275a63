//! A pose in a scenario file, in the form the user has it: a translation
//! `t` (m) with one rotation among θu (`tu_deg`), roll–pitch–yaw
//! (`rpy_deg`) and a unit quaternion (`quaternion`), or a whole 4x4
//! homogeneous `matrix`.

use nalgebra::{Matrix3, Matrix4, Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use vservo_core::{Pose, ThetaU};

/// A pose `a_m_b`: translation `t` (m, default 0) and at most one rotation
/// (`tu_deg`, `rpy_deg` or `quaternion`; default identity), or `matrix`
/// alone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Translation (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t: Option<[f64; 3]>,
    /// θu rotation vector (degrees).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tu_deg: Option<[f64; 3]>,
    /// Roll, pitch, yaw (degrees): `R = Rz(yaw) Ry(pitch) Rx(roll)`
    /// (rotations about the fixed x, y, z axes in that order).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy_deg: Option<[f64; 3]>,
    /// Unit quaternion `[w, x, y, z]` (scalar first), norm 1 within 1e-6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quaternion: Option<[f64; 4]>,
    /// The 4x4 homogeneous matrix `[[R, t], [0, 0, 0, 1]]`, row by row (m);
    /// `R` orthonormal within 1e-6 with determinant +1. Excludes the other
    /// keys.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix: Option<[[f64; 4]; 4]>,
}

/// What is wrong with a pose: the offending key (relative to the pose
/// table) and the reason.
pub type PoseFormError = (&'static str, String);

impl PoseSpec {
    /// A pose as `t` and `tu_deg`.
    pub fn from_translation_tu_deg(t: [f64; 3], tu_deg: [f64; 3]) -> Self {
        Self { t: Some(t), tu_deg: Some(tu_deg), ..Self::default() }
    }

    /// The pose, or the first problem (non-finite value, two rotations,
    /// `matrix` with other keys, a quaternion not of unit norm, a matrix
    /// that is not a rigid transform).
    pub fn to_pose(&self) -> Result<Pose, PoseFormError> {
        pose_from(self.t, self.tu_deg, self.rpy_deg, self.quaternion, self.matrix)
            .map(|p| p.unwrap_or_else(Pose::identity))
    }
}

/// The pose of these keys (`None` when none is given).
pub fn pose_from(
    t: Option<[f64; 3]>,
    tu_deg: Option<[f64; 3]>,
    rpy_deg: Option<[f64; 3]>,
    quaternion: Option<[f64; 4]>,
    matrix: Option<[[f64; 4]; 4]>,
) -> Result<Option<Pose>, PoseFormError> {
    let finite = |key: &'static str, v: &[f64]| {
        if v.iter().all(|x| x.is_finite()) { Ok(()) } else { Err((key, "must hold finite numbers".to_string())) }
    };
    if let Some(m) = matrix {
        if t.is_some() || tu_deg.is_some() || rpy_deg.is_some() || quaternion.is_some() {
            return Err(("matrix", "gives the whole pose: remove t, tu_deg, rpy_deg and quaternion".into()));
        }
        finite("matrix", m.as_flattened())?;
        let m = Matrix4::from_fn(|i, j| m[i][j]);
        let last = m.row(3);
        if (last[0].abs() + last[1].abs() + last[2].abs() + (last[3] - 1.0).abs()) > 1e-9 {
            return Err(("matrix", "the last row must be [0, 0, 0, 1]".into()));
        }
        let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
        let off = (r.transpose() * r - Matrix3::identity()).amax();
        if off > 1e-6 || r.determinant() <= 0.0 {
            return Err((
                "matrix",
                format!(
                    "the rotation block must be orthonormal with determinant +1 (‖RᵀR − I‖max = {off:.1e}, det = {:.3})",
                    r.determinant()
                ),
            ));
        }
        return Ok(Pose::from_homogeneous(&m));
    }
    let given = [tu_deg.is_some(), rpy_deg.is_some(), quaternion.is_some()].iter().filter(|g| **g).count();
    if given > 1 {
        return Err(("tu_deg", "give one rotation: tu_deg, rpy_deg or quaternion".into()));
    }
    let given_t = t.is_some();
    let t = t.unwrap_or([0.0; 3]);
    finite("t", &t)?;
    let tv = Vector3::from(t);
    let deg = std::f64::consts::PI / 180.0;
    if let Some(r) = rpy_deg {
        finite("rpy_deg", &r)?;
        return Ok(Some(Pose::from_rpy(tv, r[0] * deg, r[1] * deg, r[2] * deg)));
    }
    if let Some(q) = quaternion {
        finite("quaternion", &q)?;
        let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        if (n - 1.0).abs() > 1e-6 {
            return Err(("quaternion", format!("must have unit norm within 1e-6 (norm {n})")));
        }
        let uq = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
        return Ok(Some(Pose::from_quaternion(tv, &uq)));
    }
    if tu_deg.is_none() && !given_t {
        return Ok(None);
    }
    let tu = tu_deg.unwrap_or([0.0; 3]);
    finite("tu_deg", &tu)?;
    Ok(Some(Pose::new(tv, ThetaU::from_degrees(tu[0], tu[1], tu[2]))))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Pose, b: &Pose) -> bool {
        (a.to_homogeneous() - b.to_homogeneous()).amax() < 1e-12
    }

    #[test]
    fn every_form_gives_the_same_pose() {
        let p = Pose::from_translation_tu_deg([0.1, -0.2, 0.8], [10.0, -20.0, 30.0]);
        let tu = PoseSpec::from_translation_tu_deg([0.1, -0.2, 0.8], [10.0, -20.0, 30.0]).to_pose().expect("valid");
        assert!(close(&tu, &p));
        let (r, pi, y) = p.rpy();
        let deg = 180.0 / std::f64::consts::PI;
        let rpy =
            PoseSpec { t: Some([0.1, -0.2, 0.8]), rpy_deg: Some([r * deg, pi * deg, y * deg]), ..PoseSpec::default() };
        assert!(close(&rpy.to_pose().expect("valid"), &p));
        let q = p.quaternion();
        let quat =
            PoseSpec { t: Some([0.1, -0.2, 0.8]), quaternion: Some([q.w, q.i, q.j, q.k]), ..PoseSpec::default() };
        assert!(close(&quat.to_pose().expect("valid"), &p));
        let m = p.to_homogeneous();
        let rows: [[f64; 4]; 4] = std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]));
        let mat = PoseSpec { matrix: Some(rows), ..PoseSpec::default() };
        assert!(close(&mat.to_pose().expect("valid"), &p));
        assert!(close(&PoseSpec::default().to_pose().expect("valid"), &Pose::identity()));
    }

    #[test]
    fn bad_forms_are_refused_at_their_key() {
        let two = PoseSpec { tu_deg: Some([0.0; 3]), rpy_deg: Some([0.0; 3]), ..PoseSpec::default() };
        assert_eq!(two.to_pose().unwrap_err().0, "tu_deg");
        let q = PoseSpec { quaternion: Some([1.0, 0.1, 0.0, 0.0]), ..PoseSpec::default() };
        assert_eq!(q.to_pose().unwrap_err().0, "quaternion");
        let mut rows = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.5], [0.0, 0.0, 0.0, 1.0]];
        rows[0][1] = 0.1; // not orthonormal
        let m = PoseSpec { matrix: Some(rows), ..PoseSpec::default() };
        assert_eq!(m.to_pose().unwrap_err().0, "matrix");
        let with_t = PoseSpec { t: Some([0.0; 3]), matrix: Some([[0.0; 4]; 4]), ..PoseSpec::default() };
        assert!(with_t.to_pose().unwrap_err().1.contains("whole pose"));
        let nan = PoseSpec { t: Some([f64::NAN, 0.0, 0.0]), ..PoseSpec::default() };
        assert_eq!(nan.to_pose().unwrap_err().0, "t");
    }
}
