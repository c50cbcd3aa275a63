"""Task and Servo: the law against numpy's pseudo-inverse, every option,
secondary tasks, the one-call step, a closed loop to convergence, errors."""
import math

import numpy as np
import pytest

import vservo as vs

SQUARE = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]])
START = vs.Pose([0.15, -0.1, 1.0], np.radians([10, -10, 50]))
GOAL = vs.Pose([0, 0, 0.75])


def build_task(c_m_o, cd_m_o=GOAL, desired_values=False):
    task = vs.Task()
    for p in SQUARE:
        s = vs.Feature.point_from_object(c_m_o, p)
        d = vs.Feature.point_from_object(cd_m_o, p)
        task.push(s, d.value() if desired_values else d)
    return task


def test_task_stacks_features():
    task = build_task(START)
    assert task.dim == 8
    assert task.s.shape == (8,) and task.L.shape == (8, 6) and task.L_star.shape == (8, 6)
    np.testing.assert_allclose(task.error, task.s - task.s_star, atol=1e-15)
    assert abs(task.error_norm - np.linalg.norm(task.error)) < 1e-15
    assert task.names[:2] == ["x", "y"]
    task.push(vs.Feature.point(0.1, 0.1, 1), [0, 0], select=[0])
    assert task.dim == 9
    task.clear()
    assert task.dim == 0


@pytest.mark.parametrize("interaction", ["current", "desired", "mean"])
def test_compute_matches_numpy_pseudo_inverse(interaction):
    task = build_task(START)
    servo = vs.Servo(gain=0.5, interaction=interaction)
    v = servo.compute(task)
    assert v.shape == (6,) and v.dtype == np.float64
    L = {"current": task.L, "desired": task.L_star, "mean": (task.L + task.L_star) / 2}[interaction]
    np.testing.assert_allclose(v, -0.5 * np.linalg.pinv(L) @ task.error, atol=1e-12)
    assert servo.rank == 6 and servo.singular_values.shape == (6,)
    sv = np.linalg.svd(L, compute_uv=False)
    np.testing.assert_allclose(servo.singular_values, sv, rtol=1e-9)
    assert abs(servo.condition_number - sv[0] / sv[-1]) < 1e-6 * sv[0] / sv[-1]
    np.testing.assert_allclose(servo.command, v)


def test_inverses_gains_saturation_supplied():
    task = build_task(START)
    e, L = task.error, task.L
    v = vs.Servo(gain=0.5, inverse="dls", damping=0.1).compute(task)
    np.testing.assert_allclose(v, -0.5 * L.T @ np.linalg.solve(L @ L.T + 0.1 ** 2 * np.eye(8), e), atol=1e-10)
    v = vs.Servo(gain=0.5, inverse="transpose").compute(task)
    np.testing.assert_allclose(v, -0.5 * L.T @ e, atol=1e-12)
    servo = vs.Servo(gain=(4.0, 0.4, 30.0))
    servo.compute(task)
    x = np.abs(np.linalg.pinv(L) @ e).max()  # x = ||L^+ e||_inf, as ViSP's adaptive gain
    lam = (4.0 - 0.4) * math.exp(-30.0 * x / (4.0 - 0.4)) + 0.4
    assert abs(servo.gain_value - lam) < 1e-12
    sat = vs.Servo(gain=5.0, saturation=(0.01, 0.02))
    v = sat.compute(task)
    assert np.linalg.norm(v[:3]) <= 0.01 * (1 + 1e-12) and np.linalg.norm(v[3:]) <= 0.02 * (1 + 1e-12)
    assert sat.saturation_scale < 1
    sup = vs.Servo(interaction="supplied")
    task.set_interaction(task.L_star)
    np.testing.assert_allclose(sup.compute(task), vs.Servo(interaction="desired").compute(task), atol=1e-12)


def test_anti_windup_holds_the_integral_while_saturated():
    # Three saturated iterations far from the goal, then one near it (not
    # saturated): a held integral is still zero there, a wound one is not.
    far, near = build_task(START), build_task(vs.Pose([0.0005, 0, 0.75]))
    sat = dict(gain=5.0, integral=0.1, saturation=(0.01, 0.02))

    def after_far(servo, scales=None):
        for k in range(3):
            servo.compute(far)
            if scales is not None:
                servo.report_applied_scale(scales[k])
        return servo.compute(near)

    fresh = vs.Servo(**sat, anti_windup=True).compute(near)
    held = vs.Servo(**sat, anti_windup=True)
    np.testing.assert_array_equal(after_far(held), fresh)
    assert held.saturation_scale == 1.0
    assert np.abs(after_far(vs.Servo(**sat)) - fresh).max() > 1e-3, "the integral wound up"
    # A robot that saturates by itself reports the scale it applied.
    robot = dict(gain=5.0, integral=0.1, anti_windup=True)
    np.testing.assert_array_equal(after_far(vs.Servo(**robot), [0.5, 0.5, 0.5]), fresh)
    assert np.abs(after_far(vs.Servo(**robot), [1.0, 1.0, 1.0]) - fresh).max() > 1e-3
    with pytest.raises(vs.InputError):
        vs.Servo(**robot).report_applied_scale(1.5)
    with pytest.raises(vs.InputError):
        vs.Servo(anti_windup=True)  # no integral term to hold


def test_secondary_task_moves_along_the_axis_in_the_null_space():
    c_m_o = vs.Pose([0, 0, 1.0])
    task = vs.Task()
    # two features only (x, y of the centre): 4 free directions
    task.push(vs.Feature.point_from_object(c_m_o, [0, 0, 0]), [0.0, 0.0])
    servo = vs.Servo(gain=0.5)
    axial = vs.AxialTrajectory(0.05)
    v = servo.compute(task, secondary=axial)
    assert v.shape == (6,)
    assert abs(v[2] - 0.05) < 1e-9  # v_z = the trajectory speed, e = 0 already
    assert axial.cost == 0.0
    jl = vs.JointLimitAvoidance([-1.0] * 6, [1.0] * 6)
    jl.set_joints([0.95, 0, 0, 0, 0, 0])
    assert jl.cost > 0


def test_step_points_equals_compute():
    (xy, z), (xs, zs) = vs.project_points(START, SQUARE), vs.project_points(GOAL, SQUARE)
    assert xy.shape == (4, 2) and z.shape == (4,)
    for interaction in ["current", "mean"]:
        servo = vs.Servo(interaction=interaction)
        v1 = servo.step_points(xy, z, xs, zs)
        v2 = vs.Servo(interaction=interaction).compute(build_task(START))
        np.testing.assert_allclose(v1, v2, atol=1e-14)
    with pytest.raises(vs.ControlError):
        vs.Servo(interaction="desired").step_points(xy, z, xs)  # L* unknown without z_star


def test_closed_loop_converges():
    c_m_o = START
    servo = vs.Servo(gain=0.5)
    xs, _ = vs.project_points(GOAL, SQUARE)
    for _ in range(1000):
        xy, z = vs.project_points(c_m_o, SQUARE)
        v = servo.step_points(xy, z, xs)
        c_m_o = vs.integrate(c_m_o, v, 0.04)
        if servo.error_norm < 1e-6:
            break
    assert servo.error_norm < 1e-6
    np.testing.assert_allclose(c_m_o.matrix(), GOAL.matrix(), atol=1e-5)


def test_robot_mounting():
    task = build_task(START)
    servo = vs.Servo(mounting="eye_in_hand")
    with pytest.raises(vs.ControlError):
        servo.compute(task)  # robot Jacobian not set
    J = np.eye(6)
    servo.set_robot_jacobian(np.eye(6), J)
    np.testing.assert_allclose(servo.compute(task), vs.Servo().compute(task), atol=1e-12)


def test_control_errors():
    with pytest.raises(vs.ControlError):
        vs.Servo().compute(vs.Task())
    with pytest.raises(vs.ControlError):
        vs.Servo(interaction="desired").compute(build_task(START, desired_values=True))
    with pytest.raises(vs.InputError):
        vs.Servo(interaction="bogus")
    with pytest.raises(vs.InputError):
        vs.Servo(inverse="dls")
    with pytest.raises(vs.InputError):
        vs.Servo(gain=-1.0)
    with pytest.raises(vs.NonFiniteError):
        vs.Servo(gain=math.nan)
    with pytest.raises(vs.ShapeError):
        vs.Servo().step_points(np.zeros((4, 2)), np.ones(3), np.zeros((4, 2)))
    with pytest.raises(vs.GeometryError):
        vs.Servo().step_points(np.zeros((4, 2)), -np.ones(4), np.zeros((4, 2)))
    with pytest.raises(vs.NonFiniteError):
        vs.Servo().step_points(np.full((4, 2), math.nan), np.ones(4), np.zeros((4, 2)))
    with pytest.raises(vs.ShapeError):
        vs.Task().set_interaction(np.zeros((2, 6)))
    with pytest.raises(vs.ShapeError):
        vs.Task().push(vs.Feature.point(0, 0, 1), [0, 0], select=[5])
