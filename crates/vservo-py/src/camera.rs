//! `vservo.Camera`: the pinhole camera with radial distortion (pixels ↔
//! metres, projection), and the perspective projection to normalised
//! coordinates.

use crate::arrays::{mat3, matrix, out_matrix, out2, points3};
use crate::errors::core;
use numpy::PyArray2;
use pyo3::prelude::*;
use vservo_core::camera::{PinholeCamera, project_normalized};

/// A pinhole camera (seed 001): focal lengths `px`, `py` and principal
/// point `(u0, v0)` in pixels; radial distortion `kud` (undistorted →
/// distorted, used by `meter_to_pixel`) and `kdu` (distorted → undistorted,
/// used by `pixel_to_meter`), both 0 for none.
#[pyclass(name = "Camera", module = "vservo", frozen, from_py_object)]
#[derive(Clone, Copy)]
pub struct PyCamera(pub PinholeCamera);

#[pymethods]
impl PyCamera {
    /// Camera(px, py, u0, v0, kud=0.0, kdu=0.0). `InputError` for `px ≤ 0`,
    /// `py ≤ 0`; `NonFiniteError` for NaN.
    #[new]
    #[pyo3(signature = (px, py, u0, v0, kud = 0.0, kdu = 0.0))]
    fn new(px: f64, py: f64, u0: f64, v0: f64, kud: f64, kdu: f64) -> PyResult<Self> {
        let cam = PinholeCamera::new(px, py, u0, v0).map_err(core)?;
        Ok(Self(cam.with_distortion(kud, kdu).map_err(core)?))
    }

    /// From a 3x3 intrinsic matrix `K = [[px, 0, u0], [0, py, v0], [0, 0, 1]]`.
    #[staticmethod]
    fn from_k(k: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self(PinholeCamera::from_k_matrix(&mat3(k, "K")?).map_err(core)?))
    }

    /// The 3x3 intrinsic matrix `K`.
    #[getter(K)]
    fn k<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_matrix(py, &self.0.k_matrix())
    }

    /// Horizontal focal length (pixels).
    #[getter]
    fn px(&self) -> f64 {
        self.0.px
    }
    /// Vertical focal length (pixels).
    #[getter]
    fn py(&self) -> f64 {
        self.0.py
    }
    /// Principal point, horizontal (pixels).
    #[getter]
    fn u0(&self) -> f64 {
        self.0.u0
    }
    /// Principal point, vertical (pixels).
    #[getter]
    fn v0(&self) -> f64 {
        self.0.v0
    }
    /// Distortion coefficient undistorted → distorted.
    #[getter]
    fn kud(&self) -> f64 {
        self.0.kud
    }
    /// Distortion coefficient distorted → undistorted.
    #[getter]
    fn kdu(&self) -> f64 {
        self.0.kdu
    }

    /// A copy with the distortion coefficients replaced.
    fn with_distortion(&self, kud: f64, kdu: f64) -> PyResult<Self> {
        Ok(Self(self.0.with_distortion(kud, kdu).map_err(core)?))
    }

    /// The `kdu` that best inverts `kud` over a `width x height` image.
    fn fit_kdu(&self, width: u32, height: u32) -> f64 {
        self.0.fit_kdu(width, height)
    }

    /// Pixels `(u, v)` of camera-frame points: (N, 3) in metres → (N, 2).
    /// `GeometryError` for a point behind the camera (`Z ≤ 1e-9`).
    fn project<'py>(&self, py: Python<'py>, c_points: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pts = points3(c_points, "c_points")?;
        let mut out = Vec::with_capacity(pts.len() * 2);
        for p in &pts {
            let (u, v) = self.0.project(p).map_err(core)?;
            out.extend([u, v]);
        }
        out2(py, pts.len(), 2, out)
    }

    /// Normalised coordinates (N, 2) → pixels (N, 2), with distortion `kud`.
    fn meter_to_pixel<'py>(&self, py: Python<'py>, xy: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, d) = matrix(xy, None, 2, "xy")?;
        let mut out = Vec::with_capacity(2 * n);
        for p in d.chunks_exact(2) {
            let (u, v) = self.0.try_meter_to_pixel(p[0], p[1]).map_err(core)?;
            out.extend([u, v]);
        }
        out2(py, n, 2, out)
    }

    /// Pixels (N, 2) → normalised coordinates (N, 2). With `exact=False`
    /// (default) the approximate inverse model `kdu`; with `exact=True` the
    /// exact inverse of `kud` (Newton iterations).
    #[pyo3(signature = (uv, exact = false))]
    fn pixel_to_meter<'py>(
        &self,
        py: Python<'py>,
        uv: &Bound<'py, PyAny>,
        exact: bool,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, d) = matrix(uv, None, 2, "uv")?;
        let mut out = Vec::with_capacity(2 * n);
        for p in d.chunks_exact(2) {
            let (x, y) =
                if exact { self.0.pixel_to_meter_exact(p[0], p[1]) } else { self.0.try_pixel_to_meter(p[0], p[1]) }
                    .map_err(core)?;
            out.extend([x, y]);
        }
        out2(py, n, 2, out)
    }

    fn __repr__(&self) -> String {
        let c = &self.0;
        format!("Camera(px={}, py={}, u0={}, v0={}, kud={}, kdu={})", c.px, c.py, c.u0, c.v0, c.kud, c.kdu)
    }
}

/// Perspective projection of camera-frame points (N, 3) to normalised
/// coordinates `(X/Z, Y/Z)` (N, 2). `GeometryError` behind the camera.
#[pyfunction]
pub fn project<'py>(py: Python<'py>, c_points: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let pts = points3(c_points, "c_points")?;
    let mut out = Vec::with_capacity(pts.len() * 2);
    for p in &pts {
        let m = project_normalized(p).map_err(core)?;
        out.extend([m.x, m.y]);
    }
    out2(py, pts.len(), 2, out)
}
