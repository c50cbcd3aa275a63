"""Poses: conversions against independent numpy formulas, shapes, errors."""
import math

import numpy as np
import pytest

import vservo as vs


def rodrigues(tu):
    tu = np.asarray(tu, float)
    th = np.linalg.norm(tu)
    if th == 0:
        return np.eye(3)
    k = tu / th
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * K + (1 - math.cos(th)) * K @ K


def test_pose_matrix_matches_rodrigues():
    tu = [0.1, -0.2, 0.3]
    p = vs.Pose([0.5, -0.25, 2.0], tu)
    m = p.matrix()
    assert m.shape == (4, 4) and m.dtype == np.float64
    np.testing.assert_allclose(m[:3, :3], rodrigues(tu), atol=1e-14)
    np.testing.assert_allclose(m[:3, 3], [0.5, -0.25, 2.0])
    np.testing.assert_allclose(m[3], [0, 0, 0, 1])
    np.testing.assert_allclose(p.tu, tu, atol=1e-14)
    assert p.t.shape == (3,) and p.rotation.shape == (3, 3)


def test_round_trips_matrix_quaternion_rpy():
    p = vs.Pose([0.1, 0.2, 0.3], [0.4, -0.5, 0.6])
    q = vs.Pose.from_matrix(p.matrix())
    np.testing.assert_allclose(q.matrix(), p.matrix(), atol=1e-14)
    quat = p.quaternion
    assert quat.shape == (4,)
    w, x, y, z = quat
    assert abs(np.linalg.norm(quat) - 1) < 1e-14
    # scalar first: angle = 2 acos(w)
    assert abs(2 * math.acos(abs(w)) - np.linalg.norm([0.4, -0.5, 0.6])) < 1e-12
    np.testing.assert_allclose(vs.Pose.from_quaternion(p.t, quat).matrix(), p.matrix(), atol=1e-14)
    r = vs.Pose.from_rpy(p.t, *p.rpy())
    np.testing.assert_allclose(r.matrix(), p.matrix(), atol=1e-13)
    np.testing.assert_allclose(vs.Pose.from_rotation(p.t, p.rotation).matrix(), p.matrix(), atol=1e-14)


def test_composition_inverse_and_transform():
    a = vs.Pose([0.1, 0, 1], [0, 0.2, 0])
    b = vs.Pose([0, 0.3, 0], [0.1, 0, -0.4])
    np.testing.assert_allclose((a * b).matrix(), a.matrix() @ b.matrix(), atol=1e-14)
    np.testing.assert_allclose((a * a.inverse()).matrix(), np.eye(4), atol=1e-14)
    pts = np.array([[0.1, 0.2, 0.3], [-1, 0, 2]])
    out = a.transform(pts)
    assert out.shape == (2, 3)
    h = np.c_[pts, np.ones(2)] @ a.matrix().T
    np.testing.assert_allclose(out, h[:, :3], atol=1e-14)
    assert a.transform([0.1, 0.2, 0.3]).shape == (3,)


def test_twists_and_exp_log():
    a = vs.Pose([0.1, -0.2, 0.3], [0.2, 0.1, -0.3])
    V = a.velocity_twist()
    R, t = a.rotation, a.t
    tx = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
    np.testing.assert_allclose(V[:3, :3], R)
    np.testing.assert_allclose(V[:3, 3:], tx @ R, atol=1e-15)
    np.testing.assert_allclose(V[3:, :3], 0)
    F = a.force_twist()
    np.testing.assert_allclose(F[3:, :3], tx @ R, atol=1e-15)
    v = np.array([0.1, -0.2, 0.05, 0.3, 0.1, -0.2])
    np.testing.assert_allclose(vs.log_map(vs.exp_map(v, 0.5), 0.5), v, atol=1e-12)
    np.testing.assert_allclose(vs.rotation_from_tu([0, 0, 0.3]), rodrigues([0, 0, 0.3]), atol=1e-15)


def test_integrate_moves_the_object_opposite_to_the_camera():
    c_m_o = vs.Pose([0, 0, 1.0])
    moved = vs.integrate(c_m_o, [0, 0, 0.1, 0, 0, 0], 1.0)  # camera forward 0.1 m
    np.testing.assert_allclose(moved.t, [0, 0, 0.9], atol=1e-14)


def test_bad_input_raises_typed_errors():
    with pytest.raises(vs.ShapeError):
        vs.Pose([1, 2])
    with pytest.raises(ValueError):  # ShapeError is also a ValueError
        vs.Pose.from_matrix(np.eye(3))
    with pytest.raises(vs.NonFiniteError):
        vs.Pose([0, math.nan, 0])
    with pytest.raises(vs.GeometryError):
        vs.Pose.from_matrix(np.diag([2.0, 1, 1, 1]))
    with pytest.raises(vs.InputError):
        vs.Pose.from_quaternion([0, 0, 0], [0, 0, 0, 0])
    with pytest.raises(vs.NonFiniteError):
        vs.integrate(vs.Pose(), [0, 0, math.inf, 0, 0, 0], 0.1)
    with pytest.raises(vs.ShapeError):
        vs.exp_map([1, 2, 3], 0.1)
    assert issubclass(vs.ShapeError, vs.Error) and issubclass(vs.GeometryError, ValueError)
