//! Grey images as numpy `uint8` arrays of shape (height, width), the
//! renderer of planar dot targets, the dot trackers and region moments
//! (`vservo-image`).

use crate::arrays::{points2, scalar};
use crate::camera::PyCamera;
use crate::errors::{Kind, err, image};
use crate::geometry::PyPose;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vservo_image::GrayImage;
use vservo_image::grid::{ChessboardParams, detect_chessboard as detect};
use vservo_image::moments::RegionMoments;
use vservo_image::render::{RenderSettings, Renderer, Shape};
use vservo_image::tracker::{DotMeasurement, DotParams, DotTracker, MultiDotTracker, Polarity};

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
        let polarity = parse_polarity(polarity)?;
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

/// Trackers of several dots in one image, which detect merges: one result
/// per dot in the order of the seeds.
#[pyclass(name = "MultiDotTracker", module = "vservo")]
pub struct PyMultiDotTracker(MultiDotTracker);

#[pymethods]
impl PyMultiDotTracker {
    /// MultiDotTracker(image, seeds, polarity=None): one dot per seed
    /// `(u, v)` (pixels). `TrackingError` naming the first seed that fails.
    #[new]
    #[pyo3(signature = (image, seeds, polarity = None))]
    fn new(image: &Bound<'_, PyAny>, seeds: Vec<(f64, f64)>, polarity: Option<&str>) -> PyResult<Self> {
        let polarity = parse_polarity(polarity)?;
        let img = gray(image)?;
        let params = DotParams { polarity, ..DotParams::default() };
        MultiDotTracker::new(&img, &seeds, params)
            .map(Self)
            .map_err(|(k, e)| err(Kind::Tracking, format!("seed {k}: {e}")))
    }

    /// Tracks every dot in a new frame: a list with, per dot, the dict of
    /// `DotTracker.track` plus `status`: `"ok"`, or why it is lost (its
    /// `u`, `v`... are then the last good ones).
    fn track<'py>(&mut self, py: Python<'py>, image: &Bound<'py, PyAny>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let img = gray(image)?;
        let results: Vec<Result<DotMeasurement, String>> =
            self.0.track(&img).iter().map(|r| r.map_err(|e| e.to_string())).collect();
        results
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let (m, status) = match r {
                    Ok(m) => (*m, "ok".to_string()),
                    Err(e) => (self.0.last(k).copied().unwrap_or_default(), e.clone()),
                };
                let d = measurement(py, &m)?;
                d.set_item("status", status)?;
                Ok(d)
            })
            .collect()
    }

    /// Number of dots.
    fn __len__(&self) -> usize {
        self.0.len()
    }
}

/// region_moments(image, order=3, threshold=128, polarity="dark",
/// background=None, foreground=None, camera=None) -> dict
///
/// Moments of the region of an image: binary (pixels on the `polarity`
/// side of `threshold`) or, with `background` and `foreground` grey
/// levels, grey-level weighted (`w = (I − background)/(foreground −
/// background)`). In pixels (pixel centres at integers), or in normalised
/// coordinates of `camera` (distortion-free). Returns `m` ((order+1) x
/// (order+1) array, `m[i, j] = m_ij`, NaN for `i + j > order`), `mu` (the
/// centred moments, same layout) and `center` `(x_g, y_g)`.
#[pyfunction]
#[pyo3(signature = (image, order = 3, threshold = 128, polarity = "dark", background = None, foreground = None, camera = None))]
#[allow(clippy::too_many_arguments)]
pub fn region_moments<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
    order: usize,
    threshold: u8,
    polarity: &str,
    background: Option<f64>,
    foreground: Option<f64>,
    camera: Option<PyCamera>,
) -> PyResult<Bound<'py, PyDict>> {
    let img = gray(image)?;
    let mut px = RegionMoments::new(order).map_err(image_err)?;
    match (background, foreground) {
        (Some(b), Some(f)) => px.compute_grey(&img, None, b, f, (0.0, 0.0)).map_err(image_err)?,
        (None, None) => {
            let p = parse_polarity(Some(polarity))?.unwrap_or(Polarity::Dark);
            px.compute_binary(&img, None, threshold, p, (0.0, 0.0)).map_err(image_err)?
        }
        _ => return Err(err(Kind::Input, "give both background and foreground (grey-level moments) or neither")),
    }
    let m = match camera {
        Some(c) => {
            let mut n = RegionMoments::new(order).map_err(image_err)?;
            px.to_normalized(&c.0, &mut n).map_err(image_err)?;
            n
        }
        None => px,
    };
    let grid = |f: &dyn Fn(usize, usize) -> Option<f64>| {
        let mut out = numpy::ndarray::Array2::<f64>::from_elem((order + 1, order + 1), f64::NAN);
        for i in 0..=order {
            for j in 0..=order - i {
                out[[i, j]] = f(i, j).unwrap_or(f64::NAN);
            }
        }
        out
    };
    let d = PyDict::new(py);
    d.set_item("m", numpy::PyArray2::from_owned_array(py, grid(&|i, j| m.m(i, j))))?;
    d.set_item("mu", numpy::PyArray2::from_owned_array(py, grid(&|i, j| m.mu(i, j))))?;
    d.set_item("center", m.center())?;
    Ok(d)
}

fn image_err(e: vservo_image::ImageError) -> PyErr {
    image(e)
}

fn parse_polarity(polarity: Option<&str>) -> PyResult<Option<Polarity>> {
    match polarity {
        None => Ok(None),
        Some("dark") => Ok(Some(Polarity::Dark)),
        Some("light") => Ok(Some(Polarity::Light)),
        Some(p) => Err(err(Kind::Input, format!("polarity: expected 'dark', 'light' or None, got {p:?}"))),
    }
}
