//! `vservo.Pose`: rigid transforms `a_m_b` (rotation matrix + translation),
//! with θu, quaternions, roll-pitch-yaw and 4x4 arrays; the exponential map
//! and twist matrices.

use crate::arrays::{mat4, out_matrix, out1, out2, points3, scalar, vec3, vector_n};
use crate::errors::{Kind, core, err};
use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use vservo_core::{Pose, Screw, ThetaU, geometry};

/// A rigid transform `a_m_b`: maps coordinates of a point in frame `b` to
/// frame `a`, `X_a = R X_b + t` (metres, radians).
#[pyclass(name = "Pose", module = "vservo", frozen)]
#[derive(Clone, Copy)]
pub struct PyPose(pub Pose);

/// A 6-vector screw `(v, ω)` from any array-like of 6 finite numbers.
pub fn screw(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Screw> {
    Ok(Screw::from_column_slice(&vector_n(obj, 6, what)?))
}

#[pymethods]
impl PyPose {
    /// Pose(t=(0, 0, 0), tu=(0, 0, 0)): translation `t` (m) and rotation as
    /// the θu vector `tu` (rad, axis times angle).
    #[new]
    #[pyo3(signature = (t = None, tu = None))]
    fn new(t: Option<&Bound<'_, PyAny>>, tu: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let t = t.map(|t| vec3(t, "t")).transpose()?.unwrap_or_else(Vector3::zeros);
        let tu = tu.map(|r| vec3(r, "tu")).transpose()?.unwrap_or_else(Vector3::zeros);
        Ok(Self(Pose::new(t, ThetaU(tu))))
    }

    /// The identity transform.
    #[staticmethod]
    fn identity() -> Self {
        Self(Pose::identity())
    }

    /// From a 4x4 homogeneous matrix `[[R, t], [0, 0, 0, 1]]`; `R` must be a
    /// rotation (orthonormal, det +1, to 1e-6) — `GeometryError` otherwise.
    #[staticmethod]
    fn from_matrix(m: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::from_matrix_checked(&mat4(m, "matrix")?)
    }

    /// From a translation `t` (m) and a unit quaternion `q = (w, x, y, z)`
    /// (scalar first; normalised here, `InputError` when it is zero).
    #[staticmethod]
    fn from_quaternion(t: &Bound<'_, PyAny>, q: &Bound<'_, PyAny>) -> PyResult<Self> {
        let t = vec3(t, "t")?;
        let q = vector_n(q, 4, "q")?;
        let raw = Quaternion::new(q[0], q[1], q[2], q[3]);
        if raw.norm() < 1e-12 {
            return Err(err(Kind::Input, "q: the zero quaternion is not a rotation"));
        }
        Ok(Self(Pose::from_quaternion(t, &UnitQuaternion::from_quaternion(raw))))
    }

    /// From a translation (m) and roll, pitch, yaw (rad): `R = Rz(yaw) Ry(pitch) Rx(roll)`.
    #[staticmethod]
    fn from_rpy(t: &Bound<'_, PyAny>, roll: f64, pitch: f64, yaw: f64) -> PyResult<Self> {
        let t = vec3(t, "t")?;
        for (x, w) in [(roll, "roll"), (pitch, "pitch"), (yaw, "yaw")] {
            scalar(x, w)?;
        }
        Ok(Self(Pose::from_rpy(t, roll, pitch, yaw)))
    }

    /// From a translation (m) and a 3x3 rotation matrix (orthonormalised is
    /// not attempted: a non-rotation gives `GeometryError`).
    #[staticmethod]
    fn from_rotation(t: &Bound<'_, PyAny>, r: &Bound<'_, PyAny>) -> PyResult<Self> {
        let t = vec3(t, "t")?;
        let r = crate::arrays::mat3(r, "rotation")?;
        let mut m = nalgebra::Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&t);
        Self::from_matrix_checked(&m)
    }

    /// The 4x4 homogeneous matrix (float64, shape (4, 4)).
    fn matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_matrix(py, &self.0.to_homogeneous())
    }

    /// The translation `t` (m), shape (3,).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.0.translation.as_slice())
    }

    /// The rotation matrix `R`, shape (3, 3).
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_matrix(py, self.0.rotation.matrix())
    }

    /// The rotation as θu (rad), shape (3,), angle in `[0, π]`.
    #[getter]
    fn tu<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.0.theta_u().0.as_slice())
    }

    /// The rotation as a unit quaternion `(w, x, y, z)`, shape (4,).
    #[getter]
    fn quaternion<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let q = self.0.quaternion();
        out1(py, &[q.w, q.i, q.j, q.k])
    }

    /// Roll, pitch, yaw (rad) of `R = Rz(yaw) Ry(pitch) Rx(roll)`.
    fn rpy(&self) -> (f64, f64, f64) {
        self.0.rpy()
    }

    /// The inverse transform `b_m_a`.
    fn inverse(&self) -> Self {
        Self(self.0.inverse())
    }

    /// Composition `a_m_b * b_m_c = a_m_c`.
    fn __mul__(&self, other: PyRef<'_, PyPose>) -> Self {
        Self(self.0 * other.0)
    }

    /// Maps points of frame `b` to frame `a`: an (N, 3) array (or one
    /// 3-vector) in, the same shape out.
    fn transform<'py>(&self, py: Python<'py>, points: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        if let Ok(p) = vec3(points, "point") {
            let q = self.0.transform_point(&p.into());
            return Ok(out1(py, q.coords.as_slice()).into_any());
        }
        let pts = points3(points, "points")?;
        let mut out = Vec::with_capacity(pts.len() * 3);
        for p in &pts {
            out.extend_from_slice(self.0.transform_point(p).coords.as_slice());
        }
        Ok(out2(py, pts.len(), 3, out)?.into_any())
    }

    /// The 6x6 velocity twist matrix `a_V_b` mapping a screw in frame `b`
    /// to frame `a`: `[[R, [t]x R], [0, R]]`.
    fn velocity_twist<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_matrix(py, &geometry::velocity_twist(&self.0))
    }

    /// The 6x6 force twist matrix `a_F_b`: `[[R, 0], [[t]x R, R]]`.
    fn force_twist<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_matrix(py, &geometry::force_twist(&self.0))
    }

    fn __repr__(&self) -> String {
        let t = self.0.translation;
        let tu = self.0.theta_u().0;
        format!("Pose(t=[{:.6}, {:.6}, {:.6}], tu=[{:.6}, {:.6}, {:.6}])", t.x, t.y, t.z, tu.x, tu.y, tu.z)
    }
}

impl PyPose {
    /// A rigid transform from a 4x4 matrix whose rotation block is a
    /// rotation to 1e-6 (`‖RᵀR − I‖∞ ≤ 1e-6`, `det R > 0`) and whose last
    /// row is `0 0 0 1`; core then removes the residual drift. A scaled or
    /// sheared block is refused rather than silently replaced.
    fn from_matrix_checked(m: &nalgebra::Matrix4<f64>) -> PyResult<Self> {
        let r = m.fixed_view::<3, 3>(0, 0).into_owned();
        let drift = (r.transpose() * r - nalgebra::Matrix3::identity()).amax();
        if !(drift <= 1e-6 && r.determinant() > 0.0) {
            return Err(err(
                Kind::Geometry,
                format!("not a rotation: |RᵀR − I| = {drift:.2e}, det R = {:.6}", r.determinant()),
            ));
        }
        Pose::from_homogeneous(m)
            .map(Self)
            .ok_or_else(|| err(Kind::Geometry, "not a rigid transform: the last row must be 0 0 0 1"))
    }
}

/// exp_map(v, dt) -> Pose: the displacement `c_m_c'` of a frame moving at
/// constant screw `v = (v, ω)` (m/s, rad/s, its own frame) for `dt` s.
#[pyfunction]
pub fn exp_map(v: &Bound<'_, PyAny>, dt: f64) -> PyResult<PyPose> {
    let v = screw(v, "v")?;
    scalar(dt, "dt")?;
    Ok(PyPose(geometry::exp_map(&v, dt)))
}

/// log_map(c_m_cp, dt) -> array (6,): the constant screw that moves a frame
/// by `c_m_cp` in `dt` s (inverse of `exp_map`).
#[pyfunction]
pub fn log_map<'py>(py: Python<'py>, c_m_cp: PyRef<'_, PyPose>, dt: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(err(Kind::Input, "dt must be finite and > 0"));
    }
    Ok(out1(py, geometry::log_map(&c_m_cp.0, dt).as_slice()))
}

/// integrate(c_m_o, v, dt) -> Pose: the new `c_m_o` of an object seen by a
/// free camera that moves at the camera-frame screw `v` for `dt` s
/// (`c'_m_o = exp(v dt)⁻¹ c_m_o`).
#[pyfunction]
pub fn integrate(c_m_o: PyRef<'_, PyPose>, v: &Bound<'_, PyAny>, dt: f64) -> PyResult<PyPose> {
    let v = screw(v, "v")?;
    let step = vservo_core::control::integrate_camera(&Pose::identity(), &v, dt).map_err(core)?;
    Ok(PyPose(step.inverse() * c_m_o.0))
}

/// The rotation matrix of a θu vector (rad), shape (3, 3).
#[pyfunction]
pub fn rotation_from_tu<'py>(py: Python<'py>, tu: &Bound<'_, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let r: Rotation3<f64> = ThetaU(vec3(tu, "tu")?).to_rotation();
    out_matrix(py, r.matrix())
}
