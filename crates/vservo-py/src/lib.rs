//! # vservo-py
//!
//! The Python extension module `vservo._vservo` (pyo3, abi3 for CPython ≥
//! 3.9), wrapped by the pure-Python package `vservo` in `python/vservo`.
//! numpy float64 arrays in and out; every Rust error becomes an exception
//! of the `vservo.errors` hierarchy. One file per topic.

mod arrays;
mod camera;
mod checker;
mod control;
mod errors;
mod features;
mod geometry;
mod image;
mod scenario;
mod vision;

use pyo3::prelude::*;

#[pymodule]
fn _vservo(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<geometry::PyPose>()?;
    m.add_function(wrap_pyfunction!(geometry::exp_map, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::log_map, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::integrate, m)?)?;
    m.add_function(wrap_pyfunction!(geometry::rotation_from_tu, m)?)?;
    m.add_class::<camera::PyCamera>()?;
    m.add_function(wrap_pyfunction!(camera::project, m)?)?;
    m.add_class::<features::PyFeature>()?;
    m.add_function(wrap_pyfunction!(features::points_from_object, m)?)?;
    m.add_function(wrap_pyfunction!(checker::check_interaction, m)?)?;
    m.add_class::<checker::PyCheck>()?;
    m.add_class::<checker::PyBroyden>()?;
    m.add_function(wrap_pyfunction!(checker::learn_interaction, m)?)?;
    m.add_class::<control::PyTask>()?;
    m.add_class::<control::PyServo>()?;
    m.add_class::<control::PyAxial>()?;
    m.add_class::<control::PyJointLimits>()?;
    m.add_function(wrap_pyfunction!(control::project_points, m)?)?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<scenario::PyRunResult>()?;
    m.add_function(wrap_pyfunction!(scenario::builtin_names, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(vision::estimate_pose, m)?)?;
    m.add_function(wrap_pyfunction!(vision::ransac_pose, m)?)?;
    m.add_function(wrap_pyfunction!(vision::homography, m)?)?;
    m.add_function(wrap_pyfunction!(vision::ransac_homography_, m)?)?;
    m.add_function(wrap_pyfunction!(vision::decompose_homography_, m)?)?;
    m.add_function(wrap_pyfunction!(vision::calibrate_camera_, m)?)?;
    m.add_function(wrap_pyfunction!(vision::hand_eye_, m)?)?;
    m.add_class::<image::PyDotTracker>()?;
    m.add_class::<image::PyMultiDotTracker>()?;
    m.add_function(wrap_pyfunction!(image::region_moments, m)?)?;
    m.add_function(wrap_pyfunction!(image::render_dots, m)?)?;
    m.add_function(wrap_pyfunction!(image::load_image, m)?)?;
    m.add_function(wrap_pyfunction!(image::render_chessboard, m)?)?;
    m.add_function(wrap_pyfunction!(image::detect_chessboard, m)?)?;
    Ok(())
}
