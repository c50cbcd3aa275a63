//! Grey images as numpy `uint8` arrays of shape (height, width), the
//! renderer of planar dot targets and the dot tracker (`vservo-image`).

use crate::arrays::{points2, scalar};
use crate::camera::PyCamera;
use crate::errors::{Kind, err, image};
use crate::geometry::PyPose;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vservo_image::GrayImage;
use vservo_image::grid::{ChessboardParams, detect_chessboard as detect};
use vservo_image::render::{RenderSettings, Renderer, Shape};
use vservo_image::tracker::{DotMeasurement, DotParams, DotTracker, Polarity};

/// A numpy `uint8` (H, W) array as a grey image (copied).
fn gray(obj: &Bound<'_, PyAny>) -> PyResult<GrayImage> {
    let a: PyReadonlyArray2<'_, u8> =
        obj.extract().map_err(|_| err(Kind::Shape, "image: expected a 2-D numpy uint8 array (height, width)"))?;
    let [h, w] = [a.shape()[0], a.shape()[1]];
    let data: Vec<u8> = a.as_array().iter().copied().collect();
    let (w, h) = (u32::try_from(w), u32::try_from(h));
    match (w, h) {
        (Ok(w), Ok(h)) => GrayImage::from_vec(w, h, data).map_err(image),
        _ => Err(err(Kind::Shape, "image: too large")),
    }
}

fn to_numpy<'py>(py: Python<'py>, img: &GrayImage) -> PyResult<Bound<'py, PyArray2<u8>>> {
    PyArray1::from_slice(py, img.as_slice()).reshape([img.height() as usize, img.width() as usize])
}

/// render_dots(camera, c_m_o, centers, radius, width, height, grey=20.0,
/// background=230.0, blur_sigma=0.0, noise_sigma=0.0, seed=0) -> uint8 (height, width)
///
/// Renders dark discs of `radius` (m) centred at `centers` (N, 2, metres
/// on the object plane `Z = 0`) seen from `c_m_o` by `camera`
/// (supersampled edges, optional blur and Gaussian noise).
#[pyfunction]
#[pyo3(signature = (camera, c_m_o, centers, radius, width, height, grey = 20.0, background = 230.0, blur_sigma = 0.0, noise_sigma = 0.0, seed = 0))]
#[allow(clippy::too_many_arguments)]
pub fn render_dots<'py>(
    py: Python<'py>,
    camera: PyCamera,
    c_m_o: PyRef<'_, PyPose>,
    centers: &Bound<'py, PyAny>,
    radius: f64,
    width: u32,
    height: u32,
    grey: f64,
    background: f64,
    blur_sigma: f64,
    noise_sigma: f64,
    seed: u64,
) -> PyResult<Bound<'py, PyArray2<u8>>> {
    let shapes: Vec<Shape> = points2(centers, "centers")?
        .into_iter()
        .map(|center| Ok(Shape::Disc { center, radius: scalar(radius, "radius")?, grey: scalar(grey, "grey")? }))
        .collect::<PyResult<_>>()?;
    let settings = RenderSettings { background, blur_sigma, noise_sigma, ..RenderSettings::default() };
    let mut r = Renderer::new(settings, seed).map_err(image)?;
    let mut out = GrayImage::new(width, height).map_err(image)?;
    r.render(&shapes, &camera.0, &c_m_o.0, &mut out).map_err(image)?;
    to_numpy(py, &out)
}

/// render_chessboard(camera, c_m_o, origin, square, cols, rows, width,
/// height, dark=20.0, light=230.0, background=230.0, blur_sigma=0.0,
/// noise_sigma=0.0, seed=0) -> uint8 (height, width)
///
/// Renders a chessboard of `cols x rows` squares of side `square` (m) with
/// its corner at `origin` (2,) on the object plane `Z = 0`, seen from
/// `c_m_o`; square `(0, 0)` is dark.
#[pyfunction]
#[pyo3(signature = (camera, c_m_o, origin, square, cols, rows, width, height, dark = 20.0, light = 230.0, background = 230.0, blur_sigma = 0.0, noise_sigma = 0.0, seed = 0))]
#[allow(clippy::too_many_arguments)]
pub fn render_chessboard<'py>(
    py: Python<'py>,
    camera: PyCamera,
    c_m_o: PyRef<'_, PyPose>,
    origin: (f64, f64),
    square: f64,
    cols: u32,
    rows: u32,
    width: u32,
    height: u32,
    dark: f64,
    light: f64,
    background: f64,
    blur_sigma: f64,
    noise_sigma: f64,
    seed: u64,
) -> PyResult<Bound<'py, PyArray2<u8>>> {
    let origin = nalgebra::Point2::new(scalar(origin.0, "origin")?, scalar(origin.1, "origin")?);
    let shapes = [Shape::Chessboard { origin, square, cols, rows, dark, light }];
    let settings = RenderSettings { background, blur_sigma, noise_sigma, ..RenderSettings::default() };
    let mut r = Renderer::new(settings, seed).map_err(image)?;
    let mut out = GrayImage::new(width, height).map_err(image)?;
    r.render(&shapes, &camera.0, &c_m_o.0, &mut out).map_err(image)?;
    to_numpy(py, &out)
}

/// detect_chessboard(image, cols, rows) -> (rows·cols, 2)
///
/// The sub-pixel inner corners `(u, v)` of a chessboard with `cols x rows`
/// inner corners (a board of `(cols+1) x (rows+1)` squares; `cols + rows`
/// must be odd so that the board's orientation is unambiguous), row-major:
/// corner `(i, j)` is row `i·cols + j`. `ImageError` when the board is not
/// found.
#[pyfunction]
pub fn detect_chessboard<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
    cols: u32,
    rows: u32,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let img = gray(image)?;
    let d = detect(&img, &ChessboardParams::new(cols, rows)).map_err(|e| err(Kind::Image, e.to_string()))?;
    let data: Vec<f64> = d.corners.iter().flat_map(|p| [p.x, p.y]).collect();
    crate::arrays::out2(py, d.corners.len(), 2, data)
}

/// load_image(path) -> uint8 (height, width): a PNG or PNM file as grey.
#[pyfunction]
pub fn load_image<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Bound<'py, PyArray2<u8>>> {
    to_numpy(py, &GrayImage::load(&path).map_err(image)?)
}

fn measurement<'py>(py: Python<'py>, m: &DotMeasurement) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("u", m.u)?;
    d.set_item("v", m.v)?;
    d.set_item("area", m.area)?;
    d.set_item("mu20", m.mu20)?;
    d.set_item("mu11", m.mu11)?;
    d.set_item("mu02", m.mu02)?;
    d.set_item("threshold", m.threshold)?;
    Ok(d)
}

/// A dot (blob) tracker: the centre of gravity `(u, v)` (pixels) and
/// centred moments of a dark or light blob, followed from frame to frame.
#[pyclass(name = "DotTracker", module = "vservo")]
pub struct PyDotTracker(DotTracker);

#[pymethods]
impl PyDotTracker {
    /// DotTracker(image, seed, polarity=None): starts on the blob around
    /// the pixel `seed = (u, v)`; `polarity` `"dark"`, `"light"` or None
    /// (detected). `TrackingError` when no blob is found there.
    #[new]
    #[pyo3(signature = (image, seed, polarity = None))]
    fn new(image: &Bound<'_, PyAny>, seed: (f64, f64), polarity: Option<&str>) -> PyResult<Self> {
        let polarity = match polarity {
            None => None,
            Some("dark") => Some(Polarity::Dark),
            Some("light") => Some(Polarity::Light),
            Some(p) => return Err(err(Kind::Input, format!("polarity: expected 'dark', 'light' or None, got {p:?}"))),
        };
        let img = gray(image)?;
        let params = DotParams { polarity, ..DotParams::default() };
        DotTracker::new(&img, seed, params).map(Self).map_err(|e| err(Kind::Tracking, e.to_string()))
    }

    /// Tracks the dot in a new frame: a dict `u`, `v` (pixels), `area`
    /// (px²), `mu20`, `mu11`, `mu02`, `threshold`. `TrackingError` when lost.
    fn track<'py>(&mut self, py: Python<'py>, image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let img = gray(image)?;
        let m = self.0.track(&img).map_err(|e| err(Kind::Tracking, e.to_string()))?;
        measurement(py, &m)
    }

    /// The last measurement (dict as `track`).
    fn last<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        measurement(py, self.0.last())
    }
}
