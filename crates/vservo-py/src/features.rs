//! `vservo.Feature`: every visual-feature family of `vservo-core` behind
//! one class (value `s`, interaction matrix `L` (k x 6), error), built by
//! one static constructor per family.

use crate::arrays::{matrix, out1, out2, points3, scalar, vec3, vector};
use crate::camera::PyCamera;
use crate::errors::{Kind, core, err};
use crate::geometry::PyPose;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use vservo_core::Pose;
use vservo_core::camera::project_normalized;
use vservo_core::feature::{self as f, VisualFeature};
use vservo_core::primitive::{Circle3, Cylinder, Line3, PlanarPolygon, Sphere};

/// Any feature of the library, as a trait object.
pub type Dyn = Box<dyn VisualFeature + Send + Sync>;

/// A visual feature `s` of one family (seed 000): its value (k,), its
/// interaction matrix `L_s` (k, 6) with `ṡ = L_s v` for the camera screw
/// `v = (v, ω)` in the camera frame, and its error to a desired value.
/// Build one with the static constructors (`Feature.point(...)`, ...).
#[pyclass(name = "Feature", module = "vservo", frozen)]
pub struct PyFeature {
    pub inner: Dyn,
    family: &'static str,
}

impl PyFeature {
    fn wrap<F: VisualFeature + Send + Sync + 'static>(
        family: &'static str,
        r: vservo_core::Result<F>,
    ) -> PyResult<Self> {
        Ok(Self { inner: Box::new(r.map_err(core)?), family })
    }

    /// The value as a vector.
    pub fn values(&self) -> Vec<f64> {
        let mut s = vec![0.0; self.inner.dim()];
        self.inner.value(&mut s);
        s
    }

    /// `L` row-major.
    pub fn interaction_rows(&self) -> Vec<f64> {
        let k = self.inner.dim();
        let mut l = nalgebra::DMatrix::zeros(k, 6);
        self.inner.interaction(f::rows_mut(&mut l, 0, k));
        let mut out = Vec::with_capacity(6 * k);
        for i in 0..k {
            out.extend(l.row(i).iter());
        }
        out
    }
}

fn point3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<nalgebra::Point3<f64>> {
    Ok(vec3(obj, what)?.into())
}

fn polygon(obj: &Bound<'_, PyAny>) -> PyResult<PlanarPolygon> {
    PlanarPolygon::new(points3(obj, "vertices")?).map_err(core)
}

fn line3(point: &Bound<'_, PyAny>, direction: &Bound<'_, PyAny>) -> PyResult<Line3> {
    Line3::from_point_direction(&point3(point, "point")?, &vec3(direction, "direction")?).map_err(core)
}

fn moment_kind(discrete: bool) -> f::MomentKind {
    if discrete { f::MomentKind::Discrete } else { f::MomentKind::Region }
}

fn image_point(c_m_o: &Pose, o_p: &nalgebra::Point3<f64>) -> PyResult<([f64; 2], f64)> {
    let c_p = c_m_o.transform_point(o_p);
    let m = project_normalized(&c_p).map_err(core)?;
    Ok(([m.x, m.y], c_p.z))
}

#[pymethods]
impl PyFeature {
    /// Number of components `k`.
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    /// The family name (`"point"`, `"line"`, ...).
    #[getter]
    fn family(&self) -> &'static str {
        self.family
    }

    /// Component names, e.g. `["x", "y"]`.
    #[getter]
    fn names(&self) -> Vec<String> {
        (0..self.inner.dim()).map(|i| self.inner.component_name(i).to_string()).collect()
    }

    /// Which components are angles (their error is wrapped to (−π, π]).
    #[getter]
    fn angles(&self) -> Vec<bool> {
        (0..self.inner.dim()).map(|i| self.inner.is_angle(i)).collect()
    }

    /// The value `s`, shape (k,).
    fn value<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, &self.values())
    }

    /// The interaction matrix `L_s`, shape (k, 6), camera frame.
    #[pyo3(name = "L")]
    fn interaction<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out2(py, self.inner.dim(), 6, self.interaction_rows())
    }

    /// The error `s − s*`, shape (k,), angles wrapped; `desired` is a
    /// Feature of the same size or an array of k values.
    fn error<'py>(&self, py: Python<'py>, desired: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let k = self.inner.dim();
        let d = match desired.cast::<PyFeature>() {
            Ok(fd) => fd.get().values(),
            Err(_) => vector(desired, "desired")?,
        };
        if d.len() != k {
            return Err(err(Kind::Shape, format!("desired: expected {k} values, got {}", d.len())));
        }
        let mut e = vec![0.0; k];
        self.inner.error(&d, &mut e);
        Ok(out1(py, &e))
    }

    fn __repr__(&self) -> String {
        format!("Feature.{}(s={:?})", self.family, self.values())
    }

    /// Image point `(x, y)` (normalised) at depth `Z` (m): `L` of seed 000.
    #[staticmethod]
    #[pyo3(name = "point")]
    fn point_(x: f64, y: f64, z: f64) -> PyResult<Self> {
        Self::wrap("point", f::PointFeature::new(x, y, z))
    }

    /// The image point of `o_p` (object frame, m) seen from `c_m_o`, with
    /// its true depth. `GeometryError` behind the camera.
    #[staticmethod]
    fn point_from_object(c_m_o: PyRef<'_, PyPose>, o_p: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::wrap("point", f::PointFeature::from_object_point(&c_m_o.0, &point3(o_p, "o_p")?))
    }

    /// Polar image point `(ρ, θ)` at depth `Z` (seed 003).
    #[staticmethod]
    fn polar_point(rho: f64, theta: f64, z: f64) -> PyResult<Self> {
        Self::wrap("polar_point", f::PolarPointFeature::new(rho, theta, z))
    }

    /// The polar image point of `o_p` seen from `c_m_o`.
    #[staticmethod]
    fn polar_point_from_object(c_m_o: PyRef<'_, PyPose>, o_p: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::wrap("polar_point", f::PolarPointFeature::from_object_point(&c_m_o.0, &point3(o_p, "o_p")?))
    }

    /// A point in pixels `(u, v)` at depth `Z`: `L_p = diag(px, py) L_x`.
    #[staticmethod]
    fn pixel_point(u: f64, v: f64, camera: PyCamera, z: f64) -> PyResult<Self> {
        Self::wrap("pixel_point", f::PixelPointFeature::from_pixel(u, v, &camera.0, z))
    }

    /// The pixel point of `o_p` seen from `c_m_o` by `camera`.
    #[staticmethod]
    fn pixel_point_from_object(c_m_o: PyRef<'_, PyPose>, o_p: &Bound<'_, PyAny>, camera: PyCamera) -> PyResult<Self> {
        Self::wrap("pixel_point", f::PixelPointFeature::from_object_point(&c_m_o.0, &point3(o_p, "o_p")?, &camera.0))
    }

    /// The 3D point `c_p = (X, Y, Z)` in the camera frame (m).
    #[staticmethod]
    fn point3d(c_p: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::wrap("point3d", f::Point3dFeature::new(point3(c_p, "c_p")?))
    }

    /// The depth feature `log(Z / Z*)` of the point `(x, y)` at depth `Z`.
    #[staticmethod]
    fn depth(x: f64, y: f64, z: f64, z_star: f64) -> PyResult<Self> {
        Self::wrap("depth", f::DepthFeature::new(x, y, z, z_star))
    }

    /// θu of the rotation between current and desired camera poses (seed
    /// 004): `kind="cdRc"` (of `cd_R_c`, desired 0) or `"cRcd"`.
    #[staticmethod]
    #[pyo3(signature = (c_m_o, cd_m_o, kind = "cdRc"))]
    fn theta_u(c_m_o: PyRef<'_, PyPose>, cd_m_o: PyRef<'_, PyPose>, kind: &str) -> PyResult<Self> {
        let kind = match kind {
            "cdRc" => f::ThetaUKind::CdRc,
            "cRcd" => f::ThetaUKind::CRcd,
            _ => return Err(err(Kind::Input, format!("kind: expected 'cdRc' or 'cRcd', got {kind:?}"))),
        };
        Self::wrap("theta_u", f::ThetaUFeature::from_poses(kind, &c_m_o.0, &cd_m_o.0))
    }

    /// A translation feature (seed 004): `kind="cdtc"` (`cd_t_c`), `"ctcd"`
    /// (`c_t_cd`) or `"cto"` (`c_t_o`, desired `cd_t_o`).
    #[staticmethod]
    #[pyo3(signature = (c_m_o, cd_m_o, kind = "cdtc"))]
    fn translation(c_m_o: PyRef<'_, PyPose>, cd_m_o: PyRef<'_, PyPose>, kind: &str) -> PyResult<Self> {
        let kind = match kind {
            "cdtc" => f::TranslationKind::CdTc,
            "ctcd" => f::TranslationKind::CTcd,
            "cto" => f::TranslationKind::CTo,
            _ => return Err(err(Kind::Input, format!("kind: expected 'cdtc', 'ctcd' or 'cto', got {kind:?}"))),
        };
        Self::wrap("translation", f::TranslationFeature::from_poses(kind, &c_m_o.0, &cd_m_o.0))
    }

    /// The image line `(ρ, θ)` of the 3D line through `point` along
    /// `direction` (object frame) seen from `c_m_o` (seed 002).
    #[staticmethod]
    fn line_from_object(
        c_m_o: PyRef<'_, PyPose>,
        point: &Bound<'_, PyAny>,
        direction: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let l = line3(point, direction)?;
        let image = l.project(&c_m_o.0).map_err(core)?;
        let plane = l.inverse_depth_plane(&c_m_o.0).map_err(core)?;
        Self::wrap("line", f::LineFeature::from_image_line(image, plane))
    }

    /// The image segment between two object points seen from `c_m_o`:
    /// `kind="centre_length_angle"` (`xc, yc, l, α`) or `"normalized"`.
    #[staticmethod]
    #[pyo3(signature = (c_m_o, p1, p2, kind = "centre_length_angle"))]
    fn segment_from_object(
        c_m_o: PyRef<'_, PyPose>,
        p1: &Bound<'_, PyAny>,
        p2: &Bound<'_, PyAny>,
        kind: &str,
    ) -> PyResult<Self> {
        let kind = match kind {
            "centre_length_angle" => f::SegmentParametrization::CentreLengthAngle,
            "normalized" => f::SegmentParametrization::Normalized,
            _ => {
                return Err(err(
                    Kind::Input,
                    format!("kind: expected 'centre_length_angle' or 'normalized', got {kind:?}"),
                ));
            }
        };
        let (a, z1) = image_point(&c_m_o.0, &point3(p1, "p1")?)?;
        let (b, z2) = image_point(&c_m_o.0, &point3(p2, "p2")?)?;
        Self::wrap("segment", f::SegmentFeature::from_endpoints(kind, a, b, z1, z2))
    }

    /// The image ellipse (centre and normalised centred moments
    /// `xg, yg, n20, n11, n02`) of a 3D circle seen from `c_m_o`.
    #[staticmethod]
    fn ellipse_from_circle(
        c_m_o: PyRef<'_, PyPose>,
        center: &Bound<'_, PyAny>,
        normal: &Bound<'_, PyAny>,
        radius: f64,
    ) -> PyResult<Self> {
        let c = Circle3::new(point3(center, "center")?, vec3(normal, "normal")?, scalar(radius, "radius")?)
            .map_err(core)?;
        Self::wrap("ellipse", f::EllipseFeature::from_circle(&c_m_o.0, &c))
    }

    /// The sphere feature of a sphere (object frame centre, radius m) seen
    /// from `c_m_o`.
    #[staticmethod]
    fn sphere_from_object(c_m_o: PyRef<'_, PyPose>, center: &Bound<'_, PyAny>, radius: f64) -> PyResult<Self> {
        let s = Sphere::new(point3(center, "center")?, scalar(radius, "radius")?).map_err(core)?;
        Self::wrap("sphere", f::SphereFeature::from_sphere(&c_m_o.0, &s))
    }

    /// The two limb lines `(ρ1, θ1, ρ2, θ2)` of a cylinder (axis point and
    /// direction in the object frame, radius) seen from `c_m_o`.
    #[staticmethod]
    fn cylinder_from_object(
        c_m_o: PyRef<'_, PyPose>,
        axis_point: &Bound<'_, PyAny>,
        axis_direction: &Bound<'_, PyAny>,
        radius: f64,
    ) -> PyResult<Self> {
        let c = Cylinder::new(
            point3(axis_point, "axis_point")?,
            vec3(axis_direction, "axis_direction")?,
            scalar(radius, "radius")?,
        )
        .map_err(core)?;
        Self::wrap("cylinder", f::CylinderFeature::from_cylinder(&c_m_o.0, &c))
    }

    /// The area moment `a = m00` of a planar polygon (vertices (N, 3),
    /// object frame) seen from `c_m_o`; `discrete=True` treats the vertices
    /// as a point set.
    #[staticmethod]
    #[pyo3(signature = (c_m_o, vertices, discrete = false))]
    fn area(c_m_o: PyRef<'_, PyPose>, vertices: &Bound<'_, PyAny>, discrete: bool) -> PyResult<Self> {
        Self::wrap("area", f::AreaFeature::from_polygon(&c_m_o.0, &polygon(vertices)?, moment_kind(discrete)))
    }

    /// The centre of gravity `(xg, yg)` of a planar polygon seen from `c_m_o`.
    #[staticmethod]
    #[pyo3(signature = (c_m_o, vertices, discrete = false))]
    fn gravity_center(c_m_o: PyRef<'_, PyPose>, vertices: &Bound<'_, PyAny>, discrete: bool) -> PyResult<Self> {
        Self::wrap(
            "gravity_center",
            f::GravityCenterFeature::from_polygon(&c_m_o.0, &polygon(vertices)?, moment_kind(discrete)),
        )
    }

    /// The orientation `α = ½ atan2(2μ11, μ20 − μ02)` of a planar polygon.
    #[staticmethod]
    #[pyo3(signature = (c_m_o, vertices, discrete = false))]
    fn orientation(c_m_o: PyRef<'_, PyPose>, vertices: &Bound<'_, PyAny>, discrete: bool) -> PyResult<Self> {
        Self::wrap(
            "orientation",
            f::OrientationFeature::from_polygon(&c_m_o.0, &polygon(vertices)?, moment_kind(discrete)),
        )
    }

    /// The six moment features `(xn, yn, an, r1, r2, α)` of Tahri &
    /// Chaumette 2005, normalised by the desired view `cd_m_o`.
    #[staticmethod]
    #[pyo3(signature = (c_m_o, cd_m_o, vertices, discrete = false))]
    fn moments(
        c_m_o: PyRef<'_, PyPose>,
        cd_m_o: PyRef<'_, PyPose>,
        vertices: &Bound<'_, PyAny>,
        discrete: bool,
    ) -> PyResult<Self> {
        let poly = polygon(vertices)?;
        let kind = moment_kind(discrete);
        let norm = f::MomentNormalization::from_desired_polygon(&cd_m_o.0, &poly, kind).map_err(core)?;
        Self::wrap(
            "moments",
            f::SixMomentFeatures::from_polygon(&c_m_o.0, &poly, kind, &norm, f::InvariantChoice::default()),
        )
    }

    /// The raw moment `m_ij` of a planar polygon seen from `c_m_o`
    /// (Chaumette 2004, "Image moments: a general and useful set of
    /// features for visual servoing").
    #[staticmethod]
    #[pyo3(signature = (c_m_o, vertices, i, j, discrete = false))]
    fn raw_moment(
        c_m_o: PyRef<'_, PyPose>,
        vertices: &Bound<'_, PyAny>,
        i: usize,
        j: usize,
        discrete: bool,
    ) -> PyResult<Self> {
        Self::wrap(
            "raw_moment",
            f::RawMomentFeature::from_polygon(&c_m_o.0, &polygon(vertices)?, moment_kind(discrete), i, j),
        )
    }

    /// The centred moment `μ_ij` of a planar polygon seen from `c_m_o`.
    #[staticmethod]
    #[pyo3(signature = (c_m_o, vertices, i, j, discrete = false))]
    fn centred_moment(
        c_m_o: PyRef<'_, PyPose>,
        vertices: &Bound<'_, PyAny>,
        i: usize,
        j: usize,
        discrete: bool,
    ) -> PyResult<Self> {
        Self::wrap(
            "centred_moment",
            f::CentredMomentFeature::from_polygon(&c_m_o.0, &polygon(vertices)?, moment_kind(discrete), i, j),
        )
    }

    /// The normalised moments `(xn, yn, an)` of Tahri & Chaumette 2005,
    /// normalised by the desired view `cd_m_o`.
    #[staticmethod]
    #[pyo3(signature = (c_m_o, cd_m_o, vertices, discrete = false))]
    fn normalized_moments(
        c_m_o: PyRef<'_, PyPose>,
        cd_m_o: PyRef<'_, PyPose>,
        vertices: &Bound<'_, PyAny>,
        discrete: bool,
    ) -> PyResult<Self> {
        let poly = polygon(vertices)?;
        let kind = moment_kind(discrete);
        let norm = f::MomentNormalization::from_desired_polygon(&cd_m_o.0, &poly, kind).map_err(core)?;
        Self::wrap("normalized_moments", f::NormalizedMomentFeatures::from_polygon(&c_m_o.0, &poly, kind, &norm))
    }

    /// The moment invariants `(r1, r2)` (Tahri & Chaumette 2005):
    /// `symmetric=False` for `(P_x, P_y)`, `True` for `(S_x, S_y)`.
    #[staticmethod]
    #[pyo3(signature = (c_m_o, vertices, symmetric = false, discrete = false))]
    fn moment_invariants(
        c_m_o: PyRef<'_, PyPose>,
        vertices: &Bound<'_, PyAny>,
        symmetric: bool,
        discrete: bool,
    ) -> PyResult<Self> {
        let choice = if symmetric { f::InvariantChoice::Symmetric } else { f::InvariantChoice::NonSymmetric };
        Self::wrap(
            "moment_invariants",
            f::MomentInvariantFeatures::from_polygon(&c_m_o.0, &polygon(vertices)?, moment_kind(discrete), choice),
        )
    }

    /// A point seen by N rigidly mounted cameras (2N components):
    /// camera `i` sees the object at `ci_m_c[i] · c_m_o`.
    #[staticmethod]
    fn multi_camera_point_from_object(
        c_m_o: PyRef<'_, PyPose>,
        ci_m_c: Vec<PyRef<'_, PyPose>>,
        o_p: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let rig: Vec<Pose> = ci_m_c.iter().map(|p| p.0).collect();
        Self::wrap(
            "multi_camera_point",
            f::MultiCameraPointFeature::from_object_point(&c_m_o.0, &rig, &point3(o_p, "o_p")?),
        )
    }

    /// The polar signature (Fourier coefficients of the contour radius,
    /// `harmonics` of them, `samples` rays) of a planar polygon.
    #[staticmethod]
    #[pyo3(signature = (c_m_o, vertices, harmonics = 4, samples = 64))]
    fn polar_signature(
        c_m_o: PyRef<'_, PyPose>,
        vertices: &Bound<'_, PyAny>,
        harmonics: usize,
        samples: usize,
    ) -> PyResult<Self> {
        Self::wrap(
            "polar_signature",
            f::PolarSignatureFeature::from_polygon(&c_m_o.0, &polygon(vertices)?, harmonics, samples),
        )
    }

    /// A point of a unified (omnidirectional) camera with mirror
    /// parameter `xi` (Barreto; Geyer & Daniilidis).
    #[staticmethod]
    fn omni_point_from_object(c_m_o: PyRef<'_, PyPose>, o_p: &Bound<'_, PyAny>, xi: f64) -> PyResult<Self> {
        Self::wrap("omni_point", f::OmniPointFeature::from_object_point(&c_m_o.0, &point3(o_p, "o_p")?, xi))
    }

    /// A point on the unit sphere (spherical projection).
    #[staticmethod]
    fn spherical_point_from_object(c_m_o: PyRef<'_, PyPose>, o_p: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::wrap("spherical_point", f::SphericalPointFeature::from_object_point(&c_m_o.0, &point3(o_p, "o_p")?))
    }

    /// A point seen by a stereo pair (4 components: both images),
    /// `c1_m_c` the second camera relative to the first.
    #[staticmethod]
    fn stereo_point_from_object(
        c_m_o: PyRef<'_, PyPose>,
        c1_m_c: PyRef<'_, PyPose>,
        o_p: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        Self::wrap("stereo_point", f::StereoPointFeature::from_object_point(&c_m_o.0, &c1_m_c.0, &point3(o_p, "o_p")?))
    }

    /// The vanishing point of two 3D lines (point, direction each) seen
    /// from `c_m_o`: `form="cartesian"`, `"inverse_polar"` or `"atan_polar"`.
    #[staticmethod]
    #[pyo3(signature = (c_m_o, point1, direction1, point2, direction2, form = "cartesian"))]
    fn vanishing_point(
        c_m_o: PyRef<'_, PyPose>,
        point1: &Bound<'_, PyAny>,
        direction1: &Bound<'_, PyAny>,
        point2: &Bound<'_, PyAny>,
        direction2: &Bound<'_, PyAny>,
        form: &str,
    ) -> PyResult<Self> {
        let form = match form {
            "cartesian" => f::VanishingPointForm::Cartesian,
            "inverse_polar" => f::VanishingPointForm::InversePolar,
            "atan_polar" => f::VanishingPointForm::AtanPolar,
            _ => {
                return Err(err(
                    Kind::Input,
                    format!("form: expected 'cartesian', 'inverse_polar' or 'atan_polar', got {form:?}"),
                ));
            }
        };
        let (l1, l2) = (line3(point1, direction1)?, line3(point2, direction2)?);
        Self::wrap("vanishing_point", f::VanishingPointFeature::from_lines3(&c_m_o.0, &l1, &l2, form))
    }

    /// The signed distance between the image of `o_p` and the image of a
    /// 3D line (point, direction), seen from `c_m_o`.
    #[staticmethod]
    fn point_line_distance(
        c_m_o: PyRef<'_, PyPose>,
        o_p: &Bound<'_, PyAny>,
        point: &Bound<'_, PyAny>,
        direction: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let l = line3(point, direction)?;
        Self::wrap("point_line_distance", f::PointLineDistanceFeature::from_object(&c_m_o.0, &point3(o_p, "o_p")?, &l))
    }

    /// The angle between the images of two 3D lines seen from `c_m_o`.
    #[staticmethod]
    fn line_angle(
        c_m_o: PyRef<'_, PyPose>,
        point1: &Bound<'_, PyAny>,
        direction1: &Bound<'_, PyAny>,
        point2: &Bound<'_, PyAny>,
        direction2: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let (l1, l2) = (line3(point1, direction1)?, line3(point2, direction2)?);
        Self::wrap("line_angle", f::LineAngleFeature::from_lines3(&c_m_o.0, &l1, &l2))
    }

    /// A user feature: value `s` (k,) and its interaction matrix `L` (k, 6).
    #[staticmethod]
    fn generic(s: &Bound<'_, PyAny>, l: &Bound<'_, PyAny>) -> PyResult<Self> {
        let s = vector(s, "s")?;
        let (_, rows) = matrix(l, Some(s.len()), 6, "L")?;
        Self::wrap("generic", f::GenericFeature::from_row_major(&s, &rows))
    }
}

/// The point features of several object points (N, 3) seen from `c_m_o`,
/// one `Feature.point` each.
#[pyfunction]
pub fn points_from_object(c_m_o: PyRef<'_, PyPose>, o_points: &Bound<'_, PyAny>) -> PyResult<Vec<PyFeature>> {
    points3(o_points, "o_points")?
        .iter()
        .map(|p| PyFeature::wrap("point", f::PointFeature::from_object_point(&c_m_o.0, p)))
        .collect()
}
