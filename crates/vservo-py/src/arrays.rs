//! numpy in and out: float64 arrays (or anything numpy converts, such as
//! lists) are checked for shape and finiteness; results are new float64
//! arrays of the documented shape.

use crate::errors::{Kind, err};
use nalgebra::{Matrix3, Matrix4, Point2, Point3, Vector3};
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayMethods};
use pyo3::prelude::*;

/// A 1-D float array of any length, copied; `what` names it in errors.
pub fn vector(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let a: PyArrayLike1<'_, f64, AllowTypeChange> =
        obj.extract().map_err(|_| err(Kind::Shape, format!("{what}: expected a 1-D array of numbers")))?;
    let v: Vec<f64> = a.as_array().iter().copied().collect();
    finite(&v, what)?;
    Ok(v)
}

/// A 1-D float array of exactly `n` entries.
pub fn vector_n(obj: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<Vec<f64>> {
    let v = vector(obj, what)?;
    if v.len() != n {
        return Err(err(Kind::Shape, format!("{what}: expected {n} values, got {}", v.len())));
    }
    Ok(v)
}

/// A 3-vector.
pub fn vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector3<f64>> {
    let v = vector_n(obj, 3, what)?;
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// A 2-D float array with `cols` columns (any number of rows when `rows`
/// is `None`), returned row-major with its row count.
pub fn matrix(obj: &Bound<'_, PyAny>, rows: Option<usize>, cols: usize, what: &str) -> PyResult<(usize, Vec<f64>)> {
    let shape_msg = || match rows {
        Some(r) => format!("{what}: expected an array of shape ({r}, {cols})"),
        None => format!("{what}: expected an array of shape (N, {cols})"),
    };
    let a: PyArrayLike2<'_, f64, AllowTypeChange> = obj.extract().map_err(|_| err(Kind::Shape, shape_msg()))?;
    let view = a.as_array();
    let (r, c) = view.dim();
    if c != cols || rows.is_some_and(|n| n != r) {
        return Err(err(Kind::Shape, format!("{}, got ({r}, {c})", shape_msg())));
    }
    let data: Vec<f64> = view.iter().copied().collect();
    finite(&data, what)?;
    Ok((r, data))
}

/// An `N x 3` array as points.
pub fn points3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Point3<f64>>> {
    let (_, d) = matrix(obj, None, 3, what)?;
    Ok(d.chunks_exact(3).map(|p| Point3::new(p[0], p[1], p[2])).collect())
}

/// An `N x 2` array as points.
pub fn points2(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Point2<f64>>> {
    let (_, d) = matrix(obj, None, 2, what)?;
    Ok(d.chunks_exact(2).map(|p| Point2::new(p[0], p[1])).collect())
}

/// A 3x3 array.
pub fn mat3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Matrix3<f64>> {
    let (_, d) = matrix(obj, Some(3), 3, what)?;
    Ok(Matrix3::from_row_slice(&d))
}

/// A 4x4 array.
pub fn mat4(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Matrix4<f64>> {
    let (_, d) = matrix(obj, Some(4), 4, what)?;
    Ok(Matrix4::from_row_slice(&d))
}

/// `Err(NonFiniteError)` when a value is NaN or infinite.
pub fn finite(v: &[f64], what: &str) -> PyResult<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(err(Kind::NonFinite, format!("{what}: entry {i} is {} (finite values required)", v[i]))),
        None => Ok(()),
    }
}

/// `Err(NonFiniteError)` when `x` is NaN or infinite.
pub fn scalar(x: f64, what: &str) -> PyResult<f64> {
    finite(&[x], what)?;
    Ok(x)
}

/// A new 1-D float64 array.
pub fn out1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A new `rows x cols` float64 array from row-major data.
pub fn out2<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    row_major: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_vec(py, row_major).reshape([rows, cols])
}

/// A nalgebra matrix (any storage) as a new float64 array of its shape.
pub fn out_matrix<'py, R, C, S>(
    py: Python<'py>,
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> PyResult<Bound<'py, PyArray2<f64>>>
where
    R: nalgebra::Dim,
    C: nalgebra::Dim,
    S: nalgebra::RawStorage<f64, R, C>,
{
    let (r, c) = m.shape();
    let mut data = Vec::with_capacity(r * c);
    for i in 0..r {
        for j in 0..c {
            data.push(m[(i, j)]);
        }
    }
    out2(py, r, c, data)
}
