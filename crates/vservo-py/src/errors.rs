//! The mapping from the Rust error types to the Python exception classes
//! of `vservo.errors` (defined in Python so that some can also derive from
//! `ValueError`; looked up once and cached).

use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyType;

/// The Python exception classes, by the name they have in `vservo.errors`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Shape,
    NonFinite,
    Input,
    Geometry,
    Control,
    Scenario,
    Simulation,
    Vision,
    Image,
    Tracking,
    Check,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Shape => "ShapeError",
            Kind::NonFinite => "NonFiniteError",
            Kind::Input => "InputError",
            Kind::Geometry => "GeometryError",
            Kind::Control => "ControlError",
            Kind::Scenario => "ScenarioError",
            Kind::Simulation => "SimulationError",
            Kind::Vision => "VisionError",
            Kind::Image => "ImageError",
            Kind::Tracking => "TrackingError",
            Kind::Check => "CheckError",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

const KINDS: usize = 11;

static CLASSES: [PyOnceLock<Py<PyType>>; KINDS] = [const { PyOnceLock::new() }; KINDS];

/// A Python exception of class `kind` with message `msg`.
pub fn err(kind: Kind, msg: impl Into<String>) -> PyErr {
    let msg = msg.into();
    Python::attach(|py| {
        let class = CLASSES[kind.index()].get_or_try_init(py, || -> PyResult<Py<PyType>> {
            let module = py.import("vservo.errors")?;
            Ok(module.getattr(kind.name())?.cast_into::<PyType>()?.unbind())
        });
        match class {
            Ok(class) => PyErr::from_type(class.bind(py).clone(), msg),
            // The package is not importable (the extension loaded alone):
            // still an exception, never a crash.
            Err(_) => pyo3::exceptions::PyValueError::new_err(msg),
        }
    })
}

/// The exception class for an error of `vservo-core`.
pub fn core_kind(e: &vservo_core::Error) -> Kind {
    use vservo_core::Error as E;
    match e {
        E::NonFinite { .. } => Kind::NonFinite,
        E::DimensionMismatch { .. } => Kind::Shape,
        E::InvalidParameter { .. } => Kind::Input,
        E::EmptyTask
        | E::DesiredInteractionUnknown
        | E::SuppliedInteractionMissing
        | E::RobotJacobianNotSet
        | E::RobotJacobianOnFreeCamera
        | E::RankThresholdTooSmall { .. }
        | E::NotConverged { .. } => Kind::Control,
        _ => Kind::Geometry,
    }
}

/// A core error as a Python exception.
pub fn core(e: vservo_core::Error) -> PyErr {
    err(core_kind(&e), e.to_string())
}

/// A vision error as a Python exception (its core errors keep their class).
pub fn vision(e: vservo_vision::Error) -> PyErr {
    match e {
        vservo_vision::Error::NonFinite { .. } => err(Kind::NonFinite, e.to_string()),
        vservo_vision::Error::LengthMismatch { .. } => err(Kind::Shape, e.to_string()),
        _ => err(Kind::Vision, e.to_string()),
    }
}

/// A simulation error as a Python exception.
pub fn sim(e: vservo_sim::SimError) -> PyErr {
    use vservo_sim::SimError as S;
    match e {
        S::Core(c) => core(c),
        S::Scenario(s) => err(Kind::Scenario, s.to_string()),
        S::NonFinite { .. } => err(Kind::NonFinite, e.to_string()),
        other => err(Kind::Simulation, other.to_string()),
    }
}

/// A scenario error as a Python exception.
pub fn scenario(e: vservo_sim::scenario::ScenarioError) -> PyErr {
    err(Kind::Scenario, e.to_string())
}

/// An image error as a Python exception.
pub fn image(e: vservo_image::ImageError) -> PyErr {
    err(Kind::Image, e.to_string())
}
