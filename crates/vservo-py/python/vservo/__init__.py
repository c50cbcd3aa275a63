"""vservo: visual servoing in Rust, from Python.

Poses, cameras, every visual-feature family with its interaction matrix,
the control laws, scenarios with their closed-loop runner, pose estimation,
homographies, calibration and dot tracking, with numpy arrays in and out.
Frames follow ``a_m_b`` (maps coordinates in frame b to frame a); screws
are ``(v, ω)`` in the camera frame (m/s, rad/s). See ``docs/python.md``.
"""

from . import errors
from ._vservo import (
    AxialTrajectory,
    BroydenEstimator,
    Camera,
    DotTracker,
    Feature,
    InteractionCheck,
    JointLimitAvoidance,
    MultiDotTracker,
    Pose,
    RunResult,
    Scenario,
    Servo,
    Task,
    __version__,
    builtin_names,
    calibrate_camera,
    check_interaction,
    decompose_homography,
    detect_chessboard,
    estimate_pose,
    exp_map,
    hand_eye,
    homography,
    integrate,
    learn_interaction,
    load_image,
    log_map,
    points_from_object,
    project,
    project_points,
    region_moments,
    ransac_homography,
    ransac_pose,
    render_chessboard,
    render_dots,
    rotation_from_tu,
    sweep,
)
from .errors import (
    CheckError,
    ControlError,
    Error,
    GeometryError,
    ImageError,
    InputError,
    NonFiniteError,
    ScenarioError,
    ShapeError,
    SimulationError,
    TrackingError,
    VisionError,
)


def trajectory_frame(result):
    """The trajectory of a recorded :class:`RunResult` as a pandas
    DataFrame, one row per iteration: ``iter``, ``time``, ``e_norm``,
    ``v0..v5`` (commanded screw), ``a0..a5`` (applied), ``tx, ty, tz``
    (translation of ``c_m_o``), ``condition``, ``rank``, ``s0..``, ``e0..``,
    ``q0..``, ``qd0..``.

    Raises ImportError when pandas is not installed and ValueError when the
    run was not recorded.
    """
    import pandas as pd  # optional dependency

    traj = result.trajectory()
    if traj is None:
        raise InputError("the run was not recorded (run(record=True))")
    cols = {"iter": traj["iter"], "time": traj["time"], "e_norm": traj["e_norm"]}
    for name, key in (("v", "commanded"), ("a", "applied")):
        for i in range(6):
            cols[f"{name}{i}"] = traj[key][:, i]
    for i, axis in enumerate("xyz"):
        cols[f"t{axis}"] = traj["c_m_o"][:, i, 3]
    cols["condition"] = traj["condition"]
    cols["rank"] = traj["rank"]
    for prefix, key in (("s", "s"), ("e", "e"), ("q", "q"), ("qd", "q_dot")):
        for i in range(traj[key].shape[1]):
            cols[f"{prefix}{i}"] = traj[key][:, i]
    return pd.DataFrame(cols)


def sweep_arrays(results):
    """Summarises the list returned by :func:`sweep` as a dict of arrays:
    ``outcome`` (list of str), ``converged`` (bool), ``iterations`` (int64),
    ``final_error`` (float64)."""
    import numpy as np

    return {
        "outcome": [r.outcome for r in results],
        "converged": np.array([r.converged for r in results], dtype=bool),
        "iterations": np.array([r.iterations for r in results], dtype=np.int64),
        "final_error": np.array([r.final_error for r in results], dtype=np.float64),
    }


__all__ = [
    "AxialTrajectory", "BroydenEstimator", "Camera", "DotTracker", "Feature", "InteractionCheck", "JointLimitAvoidance", "MultiDotTracker", "Pose",
    "RunResult", "Scenario", "Servo", "Task", "__version__", "builtin_names", "calibrate_camera",
    "check_interaction", "decompose_homography", "detect_chessboard", "estimate_pose", "exp_map", "hand_eye", "homography",
    "integrate", "learn_interaction", "load_image", "log_map", "points_from_object", "project", "project_points",
    "ransac_homography", "region_moments", "ransac_pose", "render_chessboard", "render_dots", "rotation_from_tu", "sweep", "sweep_arrays",
    "trajectory_frame", "errors", "Error", "InputError", "ShapeError", "NonFiniteError", "GeometryError",
    "ControlError", "ScenarioError", "SimulationError", "VisionError", "ImageError", "TrackingError", "CheckError",
]
