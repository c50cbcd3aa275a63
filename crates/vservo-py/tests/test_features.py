"""Every feature family: shapes, the point L against its closed form, every
family's L against the numerical checker, errors."""
import math

import numpy as np
import pytest

import vservo as vs

C_M_O = vs.Pose([0.05, -0.03, 1.1], [0.15, -0.1, 0.2])
CD_M_O = vs.Pose([0.0, 0.0, 0.8], [0.0, 0.05, 0.0])
SQUARE = np.array([[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.12, 0.1, 0], [-0.1, 0.08, 0]])
CAM = vs.Camera(800, 800, 320, 240)


def point_L(x, y, Z):
    return np.array([
        [-1 / Z, 0, x / Z, x * y, -(1 + x * x), y],
        [0, -1 / Z, y / Z, 1 + y * y, -x * y, -x],
    ])


def test_point_value_and_L_match_the_closed_form():
    f = vs.Feature.point(0.1, -0.2, 1.5)
    assert f.dim == 2 and f.family == "point" and f.names == ["x", "y"]
    s = f.value()
    assert s.shape == (2,) and s.dtype == np.float64
    np.testing.assert_allclose(s, [0.1, -0.2])
    L = f.L()
    assert L.shape == (2, 6) and L.dtype == np.float64
    np.testing.assert_allclose(L, point_L(0.1, -0.2, 1.5), atol=1e-15)
    np.testing.assert_allclose(f.error([0.0, 0.0]), [0.1, -0.2])
    np.testing.assert_allclose(f.error(vs.Feature.point(0.1, 0.1, 1)), [0, -0.3], atol=1e-15)


def test_point_from_object_uses_the_pose():
    o_p = np.array([0.1, 0.05, 0.0])
    c_p = C_M_O.transform(o_p)
    f = vs.Feature.point_from_object(C_M_O, o_p)
    np.testing.assert_allclose(f.value(), c_p[:2] / c_p[2], atol=1e-15)
    np.testing.assert_allclose(f.L(), point_L(*(c_p[:2] / c_p[2]), c_p[2]), atol=1e-14)
    fs = vs.points_from_object(C_M_O, SQUARE)
    assert len(fs) == 4 and all(g.dim == 2 for g in fs)


def P(v):
    return np.asarray(v, float)


# (name, builder at a pose, expected dimension)
FAMILIES = [
    ("point", lambda m: vs.Feature.point_from_object(m, [0.1, 0.05, 0]), 2),
    ("polar_point", lambda m: vs.Feature.polar_point_from_object(m, [0.1, 0.05, 0]), 2),
    ("pixel_point", lambda m: vs.Feature.pixel_point_from_object(m, [0.1, 0.05, 0], CAM), 2),
    ("point3d", lambda m: vs.Feature.point3d(m.transform([0.1, 0.05, 0])), 3),
    ("theta_u", lambda m: vs.Feature.theta_u(m, CD_M_O), 3),
    ("theta_u cRcd", lambda m: vs.Feature.theta_u(m, CD_M_O, "cRcd"), 3),
    ("translation", lambda m: vs.Feature.translation(m, CD_M_O), 3),
    ("translation cto", lambda m: vs.Feature.translation(m, CD_M_O, "cto"), 3),
    ("translation ctcd", lambda m: vs.Feature.translation(m, CD_M_O, "ctcd"), 3),
    ("line", lambda m: vs.Feature.line_from_object(m, [0, 0.05, 0], [1, 0.2, 0]), 2),
    ("segment", lambda m: vs.Feature.segment_from_object(m, [-0.1, 0, 0], [0.1, 0.05, 0]), 4),
    ("segment normalized", lambda m: vs.Feature.segment_from_object(m, [-0.1, 0, 0], [0.1, 0.05, 0], "normalized"), 4),
    ("ellipse", lambda m: vs.Feature.ellipse_from_circle(m, [0, 0, 0], [0, 0, 1], 0.1), 5),
    ("sphere", lambda m: vs.Feature.sphere_from_object(m, [0, 0, 0.1], 0.05), 3),
    ("cylinder", lambda m: vs.Feature.cylinder_from_object(m, [0, 0, 0.2], [0, 1, 0], 0.05), 4),
    ("area", lambda m: vs.Feature.area(m, SQUARE), 1),
    ("gravity_center", lambda m: vs.Feature.gravity_center(m, SQUARE), 2),
    ("orientation", lambda m: vs.Feature.orientation(m, SQUARE), 1),
    ("moments", lambda m: vs.Feature.moments(m, CD_M_O, SQUARE), 6),
    ("raw_moment", lambda m: vs.Feature.raw_moment(m, SQUARE, 1, 1), 1),
    ("centred_moment", lambda m: vs.Feature.centred_moment(m, SQUARE, 2, 0), 1),
    ("normalized_moments", lambda m: vs.Feature.normalized_moments(m, CD_M_O, SQUARE), 3),
    ("moment_invariants", lambda m: vs.Feature.moment_invariants(m, SQUARE), 2),
    ("moment_invariants symmetric", lambda m: vs.Feature.moment_invariants(m, SQUARE, symmetric=True), 2),
    ("gravity_center discrete", lambda m: vs.Feature.gravity_center(m, SQUARE, discrete=True), 2),
    ("multi_camera_point", lambda m: vs.Feature.multi_camera_point_from_object(
        m, [vs.Pose(), vs.Pose([-0.1, 0, 0]), vs.Pose([0, 0.1, 0], [0, 0.1, 0])], [0.1, 0.05, 0]), 6),
    ("polar_signature", lambda m: vs.Feature.polar_signature(m, SQUARE, 3, 64), None),
    ("omni_point", lambda m: vs.Feature.omni_point_from_object(m, [0.1, 0.05, 0], 0.8), 2),
    ("spherical_point", lambda m: vs.Feature.spherical_point_from_object(m, [0.1, 0.05, 0]), 3),
    ("stereo_point", lambda m: vs.Feature.stereo_point_from_object(m, vs.Pose([-0.1, 0, 0]), [0.1, 0.05, 0]), 4),
    ("vanishing_point", lambda m: vs.Feature.vanishing_point(m, [0, 0, 0], [1, 0, 0], [0, 0.1, 0], [1, 0.1, 0.5]), 2),
    ("point_line_distance", lambda m: vs.Feature.point_line_distance(m, [0.05, 0.1, 0], [0, 0, 0], [1, 0.1, 0]), 1),
    ("line_angle", lambda m: vs.Feature.line_angle(m, [0, 0, 0], [1, 0, 0], [0, 0.1, 0], [0.2, 1, 0]), 1),
]


@pytest.mark.parametrize("name,build,dim", FAMILIES, ids=[f[0] for f in FAMILIES])
def test_every_family_agrees_with_the_numerical_checker(name, build, dim):
    f = build(C_M_O)
    k = f.dim
    if dim is not None:
        assert k == dim
    assert f.value().shape == (k,) and f.L().shape == (k, 6)
    assert len(f.names) == k and len(f.angles) == k
    angles = [i for i, a in enumerate(f.angles) if a]
    check = vs.check_interaction(lambda m: build(m).value(), lambda m: build(m).L(), C_M_O, angles=angles)
    assert check.analytic.shape == (k, 6) and check.numeric.shape == (k, 6)
    assert check.agrees(1e-6), f"{name}: {check.max_scaled_error}"


def test_generic_feature_and_checker_detect_a_wrong_L():
    s = [1.0, 2.0]
    L = np.arange(12.0).reshape(2, 6)
    g = vs.Feature.generic(s, L)
    np.testing.assert_allclose(g.L(), L)
    # A user's feature: the point x, y with a wrong sign in L.
    o_p = np.array([0.1, 0.05, 0.0])

    def feature(m):
        c = m.transform(o_p)
        return c[:2] / c[2]

    def good(m):
        c = m.transform(o_p)
        return point_L(c[0] / c[2], c[1] / c[2], c[2])

    assert vs.check_interaction(feature, good, C_M_O).agrees(1e-6)
    wrong = good(C_M_O) * np.array([1, 1, 1, 1, 1, -1])
    bad = vs.check_interaction(feature, wrong, C_M_O)
    assert not bad.agrees(1e-3) and bad.max_scaled_error > 0.01


def test_checker_errors_propagate():
    def boom(m):
        raise RuntimeError("user bug")

    with pytest.raises(RuntimeError, match="user bug"):
        vs.check_interaction(boom, np.zeros((2, 6)), C_M_O)
    with pytest.raises(vs.ShapeError):
        vs.check_interaction(lambda m: [1.0, 2.0], np.zeros((3, 6)), C_M_O)
    with pytest.raises(vs.NonFiniteError):
        vs.check_interaction(lambda m: [1.0], np.full((1, 6), math.nan), C_M_O)
    with pytest.raises(vs.NonFiniteError):
        vs.check_interaction(lambda m: [math.nan], np.zeros((1, 6)), C_M_O)
    with pytest.raises(vs.CheckError):
        vs.check_interaction(lambda m: [], np.zeros((0, 6)), C_M_O)


def test_feature_errors():
    with pytest.raises(vs.GeometryError, match="behind"):
        vs.Feature.point(0.1, 0.1, -1.0)
    with pytest.raises(vs.GeometryError):
        vs.Feature.point_from_object(vs.Pose([0, 0, -1]), [0, 0, 0])
    with pytest.raises(vs.NonFiniteError):
        vs.Feature.point(math.nan, 0.0, 1.0)
    with pytest.raises(vs.ShapeError):
        vs.Feature.generic([1.0, 2.0], np.zeros((3, 6)))
    with pytest.raises(vs.ShapeError):
        vs.Feature.point(0, 0, 1).error([1.0, 2.0, 3.0])
    with pytest.raises(vs.InputError):
        vs.Feature.theta_u(C_M_O, CD_M_O, "nope")
    with pytest.raises(ValueError):
        vs.Feature.area(C_M_O, [[0, 0, 0], [1, 0, 0]])


def test_estimated_interaction_learning_and_broyden():
    f = vs.Feature.point_from_object(C_M_O, [0.1, 0.05, 0])
    L = f.L()
    rng = np.random.default_rng(7)
    screws = rng.normal(size=(12, 6))
    s_dots = screws @ L.T
    np.testing.assert_allclose(vs.learn_interaction(s_dots, screws), L, atol=1e-12)
    with pytest.raises(ValueError):
        vs.learn_interaction(s_dots[:3], screws[:3])  # N < 6
    est = vs.BroydenEstimator(np.zeros((2, 6)), 1.0)
    for v in screws:
        assert est.update(L @ v, v)
    # after exciting motions Broyden approaches the true L
    assert np.abs(est.L - L).max() < np.abs(L).max()
    v = screws[0]
    assert est.update(L @ v, v) and np.allclose(est.L @ v, L @ v, atol=1e-12)  # alpha = 1: newest sample exact
    assert not est.update(L @ v * 0, v * 0)  # a zero screw is skipped
    with pytest.raises(vs.ShapeError):
        est.update([1.0], v)
    with pytest.raises(vs.InputError):
        vs.BroydenEstimator(np.zeros((2, 6)), 2.0)
