//! Pose from points, homography, camera and hand-eye calibration
//! (`vservo-vision`), numpy in and out. Image points are normalised
//! coordinates (convert pixels with `Camera.pixel_to_meter`).

use crate::arrays::{mat3, out_matrix, out1, points2, points3, scalar};
use crate::errors::{Kind, err, vision};
use crate::geometry::PyPose;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vservo_core::Pose;
use vservo_vision::RansacOptions;
use vservo_vision::calibration::{CalibrationOptions, DistortionModel, PlanarView, calibrate_camera};
use vservo_vision::hand_eye::{HandEyeOptions, HandEyeSetup, hand_eye};
use vservo_vision::homography::{decompose_homography, homography_dlt, ransac_homography};
use vservo_vision::pose::{self as vp, RefineOptions};

fn ransac_options(threshold: f64, confidence: f64, max_iterations: usize, seed: u64) -> PyResult<RansacOptions> {
    Ok(RansacOptions {
        threshold: scalar(threshold, "threshold")?,
        confidence: scalar(confidence, "confidence")?,
        max_iterations,
        seed,
    })
}

/// estimate_pose(o_points, xy, method="auto", refine=True) -> dict
///
/// The pose `c_m_o` of an object from N object points (N, 3, object frame,
/// m) and their normalised image points (N, 2). `method`: `"dlt"` (N ≥ 6,
/// non-coplanar), `"dementhon"` (POSIT, N ≥ 4 non-coplanar), `"planar"`
/// (IPPE, N ≥ 4 coplanar on `Z = 0`), `"p3p"` (N ≥ 4), or `"auto"`
/// (`"planar"` when every `Z` is 0, else `"dlt"` for N ≥ 6, else `"p3p"`).
/// `refine=True` ends with Gauss-Newton on the reprojection error.
/// Returns `{"c_m_o": Pose, "rms": float}` (normalised units).
#[pyfunction]
#[pyo3(signature = (o_points, xy, method = "auto", refine = true))]
pub fn estimate_pose<'py>(
    py: Python<'py>,
    o_points: &Bound<'py, PyAny>,
    xy: &Bound<'py, PyAny>,
    method: &str,
    refine: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let obj = points3(o_points, "o_points")?;
    let img = points2(xy, "xy")?;
    if obj.len() != img.len() {
        return Err(err(Kind::Shape, format!("o_points has {} rows but xy has {}", obj.len(), img.len())));
    }
    let method = match method {
        "auto" if obj.iter().all(|p| p.z == 0.0) => "planar",
        "auto" if obj.len() >= 6 => "dlt",
        "auto" => "p3p",
        m => m,
    };
    let est = match method {
        "dlt" => vp::dlt_pose(&obj, &img),
        "dementhon" => vp::dementhon(&obj, &img),
        "planar" => vp::planar_pose(&obj, &img).map(|s| s.best),
        "p3p" => vp::p3p_pnp(&obj, &img),
        _ => {
            return Err(err(
                Kind::Input,
                format!("method: expected auto, dlt, dementhon, planar or p3p, got {method:?}"),
            ));
        }
    }
    .map_err(vision)?;
    let (pose, rms) = if refine {
        let r = vp::refine(&obj, &img, &est.c_m_o, &RefineOptions::default()).map_err(vision)?;
        (r.c_m_o, r.rms)
    } else {
        (est.c_m_o, est.rms)
    };
    let d = PyDict::new(py);
    d.set_item("c_m_o", PyPose(pose))?;
    d.set_item("rms", rms)?;
    Ok(d)
}

/// ransac_pose(o_points, xy, threshold=2.5e-3, confidence=0.999,
/// max_iterations=2000, seed=0x5eed) -> dict with `c_m_o`, `inliers` (N,)
/// bool, `inlier_count`, `rms`, `iterations`: the pose robust to outliers
/// (threshold in normalised units).
#[pyfunction]
#[pyo3(signature = (o_points, xy, threshold = 2.5e-3, confidence = 0.999, max_iterations = 2000, seed = 0x5eed))]
pub fn ransac_pose<'py>(
    py: Python<'py>,
    o_points: &Bound<'py, PyAny>,
    xy: &Bound<'py, PyAny>,
    threshold: f64,
    confidence: f64,
    max_iterations: usize,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let obj = points3(o_points, "o_points")?;
    let img = points2(xy, "xy")?;
    let r =
        vp::ransac_pose(&obj, &img, &ransac_options(threshold, confidence, max_iterations, seed)?).map_err(vision)?;
    let d = PyDict::new(py);
    d.set_item("c_m_o", PyPose(r.c_m_o))?;
    d.set_item("inliers", numpy::PyArray1::from_vec(py, r.inliers))?;
    d.set_item("inlier_count", r.inlier_count)?;
    d.set_item("rms", r.rms)?;
    d.set_item("iterations", r.iterations)?;
    Ok(d)
}

/// homography(p1, p2) -> (3, 3): the normalised DLT homography with
/// `p2 ~ H p1` (N ≥ 4 points (N, 2) each), scaled so that `H[2, 2] = 1`
/// when possible.
#[pyfunction]
pub fn homography<'py>(
    py: Python<'py>,
    p1: &Bound<'py, PyAny>,
    p2: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let h = homography_dlt(&points2(p1, "p1")?, &points2(p2, "p2")?).map_err(vision)?;
    out_matrix(py, &h)
}

/// ransac_homography(p1, p2, threshold=2.5e-3, ...) -> dict with `H`,
/// `inliers`, `inlier_count`, `iterations`.
#[pyfunction]
#[pyo3(signature = (p1, p2, threshold = 2.5e-3, confidence = 0.999, max_iterations = 2000, seed = 0x5eed))]
#[pyo3(name = "ransac_homography")]
pub fn ransac_homography_<'py>(
    py: Python<'py>,
    p1: &Bound<'py, PyAny>,
    p2: &Bound<'py, PyAny>,
    threshold: f64,
    confidence: f64,
    max_iterations: usize,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = ransac_options(threshold, confidence, max_iterations, seed)?;
    let r = ransac_homography(&points2(p1, "p1")?, &points2(p2, "p2")?, &opts).map_err(vision)?;
    let d = PyDict::new(py);
    d.set_item("H", out_matrix(py, &r.h)?)?;
    d.set_item("inliers", numpy::PyArray1::from_vec(py, r.inliers))?;
    d.set_item("inlier_count", r.inlier_count)?;
    d.set_item("iterations", r.iterations)?;
    Ok(d)
}

/// decompose_homography(H) -> list of dicts `{"R": (3, 3), "t_over_d":
/// (3,), "normal": (3,)}`: the motions `c2_m_c1` and plane normals (in
/// view 1) compatible with a Euclidean homography (Faugeras–Lustman).
#[pyfunction]
#[pyo3(name = "decompose_homography")]
pub fn decompose_homography_<'py>(py: Python<'py>, h: &Bound<'py, PyAny>) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let sols = decompose_homography(&mat3(h, "H")?).map_err(vision)?;
    sols.iter()
        .map(|s| {
            let d = PyDict::new(py);
            d.set_item("R", out_matrix(py, s.rotation.matrix())?)?;
            d.set_item("t_over_d", out1(py, s.translation_over_d.as_slice()))?;
            d.set_item("normal", out1(py, s.normal.as_slice()))?;
            Ok(d)
        })
        .collect()
}

/// calibrate_camera(views, width, height, distortion=True) -> dict
///
/// Zhang's calibration from ≥ 3 views of a planar grid: `views` is a list
/// of `(grid_points (N, 2) metres on the grid plane, pixels (N, 2))`.
/// `distortion`: `"kud"` (the seed's radial model, default; `True` is the
/// same), `"none"` (`False`), or `"brown"` (`k1, k2, p1, p2`).
/// Returns `camera` (Camera), `poses` (list of `c_m_o` per view), `rms`
/// (px), `view_rms` (px per view), `outliers` (view indices), `iterations`,
/// and `brown` (`[k1, k2, p1, p2]`, or `None`).
#[pyfunction]
#[pyo3(signature = (views, width, height, distortion = None))]
#[pyo3(name = "calibrate_camera")]
pub fn calibrate_camera_<'py>(
    py: Python<'py>,
    views: Vec<(Bound<'py, PyAny>, Bound<'py, PyAny>)>,
    width: u32,
    height: u32,
    distortion: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let distortion = match distortion {
        None => DistortionModel::Kud,
        Some(d) => match d.extract::<bool>() {
            Ok(true) => DistortionModel::Kud,
            Ok(false) => DistortionModel::None,
            Err(_) => match d.extract::<String>().as_deref() {
                Ok("kud") => DistortionModel::Kud,
                Ok("none") => DistortionModel::None,
                Ok("brown") => DistortionModel::Brown,
                _ => {
                    return Err(err(Kind::Input, "distortion must be \"kud\", \"none\", \"brown\", True or False"));
                }
            },
        },
    };
    let views = views
        .iter()
        .map(|(o, p)| Ok(PlanarView { object: points2(o, "grid points")?, pixels: points2(p, "pixels")? }))
        .collect::<PyResult<Vec<_>>>()?;
    let opts = CalibrationOptions { distortion, ..CalibrationOptions::default() };
    let c = calibrate_camera(&views, width, height, &opts).map_err(vision)?;
    let d = PyDict::new(py);
    d.set_item("camera", crate::camera::PyCamera(c.camera))?;
    d.set_item("poses", c.poses.iter().map(|p| PyPose(*p)).collect::<Vec<_>>())?;
    d.set_item("rms", c.rms)?;
    d.set_item("view_rms", out1(py, &c.view_rms))?;
    d.set_item("outliers", c.outliers)?;
    d.set_item("iterations", c.iterations)?;
    d.set_item("brown", c.brown.map(|b| vec![b.k1, b.k2, b.p1, b.p2]))?;
    Ok(d)
}

/// hand_eye(b_m_e, c_m_o, setup="eye_in_hand") -> dict
///
/// Hand-eye calibration `A X = X B` (Park–Martin, then refined) from
/// robot poses `b_m_e` and camera observations `c_m_o` (lists of Poses,
/// one per station). Returns `X` (`e_m_c` eye-in-hand, `e_m_o`
/// eye-to-hand), `Z` (`b_m_o`, resp. `b_m_c`), `rotation_rms` (rad),
/// `translation_rms` (m), `motions`.
#[pyfunction]
#[pyo3(signature = (b_m_e, c_m_o, setup = "eye_in_hand"))]
#[pyo3(name = "hand_eye")]
pub fn hand_eye_<'py>(
    py: Python<'py>,
    b_m_e: Vec<PyRef<'py, PyPose>>,
    c_m_o: Vec<PyRef<'py, PyPose>>,
    setup: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let setup = match setup {
        "eye_in_hand" => HandEyeSetup::EyeInHand,
        "eye_to_hand" => HandEyeSetup::EyeToHand,
        _ => return Err(err(Kind::Input, format!("setup: expected eye_in_hand or eye_to_hand, got {setup:?}"))),
    };
    let a: Vec<Pose> = b_m_e.iter().map(|p| p.0).collect();
    let b: Vec<Pose> = c_m_o.iter().map(|p| p.0).collect();
    let r = hand_eye(&a, &b, setup, &HandEyeOptions::default()).map_err(vision)?;
    let d = PyDict::new(py);
    d.set_item("X", PyPose(r.x))?;
    d.set_item("Z", PyPose(r.z))?;
    d.set_item("rotation_rms", r.rotation_rms)?;
    d.set_item("translation_rms", r.translation_rms)?;
    d.set_item("motions", r.motions)?;
    Ok(d)
}
