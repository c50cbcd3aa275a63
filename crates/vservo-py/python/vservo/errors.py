"""The exceptions raised by vservo.

Every error of the Rust library reaches Python as one of these classes, with
the Rust message. They all derive from :class:`Error`; those caused by bad
input (wrong shape, NaN, a point behind the camera, a bad scenario key) are
also :class:`ValueError`, so ``except ValueError`` catches them too.
"""


class Error(Exception):
    """Base class of every vservo exception."""


class InputError(Error, ValueError):
    """A bad argument: wrong array shape, NaN or infinite value, bad option."""


class ShapeError(InputError):
    """An array of the wrong shape or length."""


class NonFiniteError(InputError):
    """A NaN or infinite value where a finite number is required."""


class GeometryError(Error, ValueError):
    """Degenerate geometry: a point behind the camera, a singular pose, ...
    (an error of ``vservo-core``)."""


class ControlError(Error):
    """A control-law error: empty task, unknown desired interaction matrix,
    inconsistent dimensions, bad gain or inverse parameters."""


class ScenarioError(Error, ValueError):
    """A scenario that does not parse or validate (located by file, line and
    key)."""


class SimulationError(Error):
    """A run that cannot proceed (robot, targets, runner)."""


class VisionError(Error):
    """Pose, homography, essential matrix or calibration failure
    (``vservo-vision``)."""


class ImageError(Error):
    """Image and tracking failure (``vservo-image``)."""


class TrackingError(ImageError):
    """A tracked dot was lost (left the image, no contrast, ...)."""


class CheckError(Error):
    """The numerical interaction-matrix checker could not evaluate the user's
    feature."""


__all__ = [
    "Error",
    "InputError",
    "ShapeError",
    "NonFiniteError",
    "GeometryError",
    "ControlError",
    "ScenarioError",
    "SimulationError",
    "VisionError",
    "ImageError",
    "TrackingError",
    "CheckError",
]
