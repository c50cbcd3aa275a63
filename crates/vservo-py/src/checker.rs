//! The numerical interaction-matrix checker for a user's Python feature
//! (`vservo_core::testing`'s central difference along the six screw axes,
//! the feature evaluated by a Python callable), and the estimated
//! interaction matrices: off-line least squares and Broyden's update.

use crate::arrays::{matrix, out_matrix, vector};
use crate::errors::{Kind, core, err};
use crate::geometry::PyPose;
use nalgebra::DMatrix;
use numpy::PyArray2;
use pyo3::prelude::*;
use std::cell::RefCell;
use vservo_core::feature::GenericFeature;
use vservo_core::testing::{InteractionCheck, numerical_interaction};

/// The result of `check_interaction`: the analytic `L` and the
/// finite-difference matrix (k, 6 each) and how far apart they are.
#[pyclass(name = "InteractionCheck", module = "vservo", frozen)]
pub struct PyCheck(InteractionCheck);

#[pymethods]
impl PyCheck {
    /// The analytic `L` supplied by the user, (k, 6).
    #[getter]
    fn analytic<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_matrix(py, &self.0.analytic)
    }
    /// The finite-difference matrix, (k, 6).
    #[getter]
    fn numeric<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_matrix(py, &self.0.numeric)
    }
    /// Largest `|L − L_num| / (1 + |L_num|)`; `inf` when an entry is not
    /// finite or the shapes differ.
    #[getter]
    fn max_scaled_error(&self) -> f64 {
        self.0.max_scaled_error()
    }
    /// True when `max_scaled_error ≤ tol` (never with a non-finite entry).
    #[pyo3(signature = (tol = 1e-6))]
    fn agrees(&self, tol: f64) -> bool {
        self.0.agrees(tol)
    }
    fn __repr__(&self) -> String {
        format!("InteractionCheck(max_scaled_error={:.3e})", self.0.max_scaled_error())
    }
}

/// check_interaction(feature, L, c_m_o, step=1e-5, angles=()) -> InteractionCheck
///
/// Compares a user's interaction matrix with the central difference of the
/// user's feature, exactly as vservo checks its own: the camera moves by
/// `c'_m_o = exp(±δ eᵢ)⁻¹ c_m_o` along each screw axis `eᵢ` of `v = (v, ω)`
/// (camera frame), `L_num[:, i] = (s(+δ) − s(−δ)) / 2δ`.
///
/// * `feature(pose) -> s`: a callable returning the k values at `c_m_o = pose`.
/// * `L`: a (k, 6) array, or a callable `L(pose) -> (k, 6)` evaluated at `c_m_o`.
/// * `angles`: indices of angle components (differenced modulo 2π).
///
/// Exceptions raised by the callables propagate unchanged.
#[pyfunction]
#[pyo3(signature = (feature, l, c_m_o, step = 1e-5, angles = Vec::new()))]
pub fn check_interaction(
    feature: &Bound<'_, PyAny>,
    l: &Bound<'_, PyAny>,
    c_m_o: PyRef<'_, PyPose>,
    step: f64,
    angles: Vec<usize>,
) -> PyResult<PyCheck> {
    if !(step.is_finite() && step > 0.0) {
        return Err(err(Kind::Input, "step must be finite and > 0"));
    }
    let pose = c_m_o.0;
    let failure: RefCell<Option<PyErr>> = RefCell::new(None);
    let eval = |p: &vservo_core::Pose| -> PyResult<Vec<f64>> {
        let s = feature.call1((PyPose(*p),))?;
        vector(&s, "feature(pose)")
    };
    let s0 = eval(&pose)?;
    let k = s0.len();
    if k == 0 {
        return Err(err(Kind::Check, "feature(pose) returned no values"));
    }
    if let Some(&bad) = angles.iter().find(|&&i| i >= k) {
        return Err(err(Kind::Shape, format!("angles: index {bad} out of range for {k} components")));
    }
    let build = |p: &vservo_core::Pose| -> vservo_core::Result<GenericFeature> {
        let s = match eval(p) {
            Ok(s) => s,
            Err(e) => {
                failure.borrow_mut().replace(e);
                return Err(vservo_core::Error::Degenerate("the Python feature raised".into()));
            }
        };
        if s.len() != k {
            failure
                .borrow_mut()
                .replace(err(Kind::Check, format!("feature(pose) returned {} values, then {}", k, s.len())));
            return Err(vservo_core::Error::Degenerate("size changed".into()));
        }
        GenericFeature::new(&s, DMatrix::zeros(k, 6))?.with_angles(&angles)
    };
    let numeric = numerical_interaction(&pose, build, step);
    if let Some(e) = failure.borrow_mut().take() {
        return Err(e);
    }
    let numeric = numeric.map_err(core)?;
    let l_value = if l.is_callable() { l.call1((PyPose(pose),))? } else { l.clone() };
    let (_, rows) = matrix(&l_value, Some(k), 6, "L")?;
    let analytic = DMatrix::from_row_slice(k, 6, &rows);
    Ok(PyCheck(InteractionCheck { analytic, numeric }))
}

/// A (N, c) array as the c x N matrix of its rows as columns.
fn columns(obj: &Bound<'_, PyAny>, cols: Option<usize>, what: &str) -> PyResult<DMatrix<f64>> {
    let a: numpy::PyArrayLike2<'_, f64, numpy::AllowTypeChange> =
        obj.extract().map_err(|_| err(Kind::Shape, format!("{what}: expected a 2-D array (N, …)")))?;
    let c = a.as_array().ncols();
    let (_, rows) = matrix(obj, None, cols.unwrap_or(c), what)?;
    let n = rows.len() / c.max(1);
    Ok(DMatrix::from_fn(c, n, |i, j| rows[j * c + i]))
}

/// learn_interaction(s_dots, screws) -> (k, 6)
///
/// Off-line least-squares estimate of an interaction matrix from N ≥ 6
/// measured feature velocities `s_dots` (N, k) under known camera screws
/// `screws` (N, 6) (seed 000, "direct numerical estimation"):
/// `L̂ = B A⁺` with the samples as columns of `A` (screws) and `B` (ṡ).
#[pyfunction]
pub fn learn_interaction<'py>(
    py: Python<'py>,
    s_dots: &Bound<'py, PyAny>,
    screws: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let b = columns(s_dots, None, "s_dots")?;
    let a = columns(screws, Some(6), "screws")?;
    out_matrix(py, &vservo_core::feature::learn_interaction(&a, &b).map_err(core)?)
}

/// Broyden's on-line update of an estimated interaction matrix (seed 000,
/// "Other approach: direct numerical estimation"): after each step with screw `v` and
/// measured `ṡ`, `L̂ ← L̂ + α (ṡ − L̂ v) vᵀ / (vᵀ v)`.
#[pyclass(name = "BroydenEstimator", module = "vservo")]
pub struct PyBroyden(vservo_core::feature::BroydenEstimator);

#[pymethods]
impl PyBroyden {
    /// BroydenEstimator(L0, alpha): the initial estimate (k, 6) and the
    /// rate `0 < α ≤ 1`.
    #[new]
    fn new(l0: &Bound<'_, PyAny>, alpha: f64) -> PyResult<Self> {
        let (k, rows) = matrix(l0, None, 6, "L0")?;
        let m = DMatrix::from_row_slice(k, 6, &rows);
        Ok(Self(vservo_core::feature::BroydenEstimator::new(m, alpha).map_err(core)?))
    }

    /// One update with the measured `s_dot` (k,) and the applied screw `v`
    /// (6,); returns False when the sample is skipped (`‖v‖` too small to
    /// be informative, or an update that would overflow).
    fn update(&mut self, s_dot: &Bound<'_, PyAny>, v: &Bound<'_, PyAny>) -> PyResult<bool> {
        let s = vector(s_dot, "s_dot")?;
        let k = self.0.matrix().nrows();
        if s.len() != k {
            return Err(err(Kind::Shape, format!("s_dot: expected {k} values, got {}", s.len())));
        }
        let v = crate::geometry::screw(v, "v")?;
        Ok(self.0.update(&s, &v))
    }

    /// The current estimate `L̂` (k, 6).
    #[getter(L)]
    fn l<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_matrix(py, self.0.matrix())
    }
}
