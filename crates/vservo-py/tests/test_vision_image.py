"""Pose, homography, calibration, hand-eye, rendering and dot tracking."""
import math

import numpy as np
import pytest

import vservo as vs

TRUTH = vs.Pose([0.02, -0.01, 0.6], np.radians([25, -10, 5]))
TAG = np.array([[-0.05, -0.05, 0], [0.05, -0.05, 0], [0.05, 0.05, 0], [-0.05, 0.05, 0]])
CUBE = np.array([[x, y, z] for x in (-0.1, 0.1) for y in (-0.1, 0.1) for z in (0.0, 0.15)])


def image(c_m_o, pts):
    return vs.project(c_m_o.transform(pts))


@pytest.mark.parametrize("method", ["auto", "planar", "p3p"])
def test_planar_pose(method):
    r = vs.estimate_pose(TAG, image(TRUTH, TAG), method=method)
    np.testing.assert_allclose(r["c_m_o"].matrix(), TRUTH.matrix(), atol=1e-8)
    assert r["rms"] < 1e-9


@pytest.mark.parametrize("method", ["dlt", "dementhon", "auto"])
def test_3d_pose(method):
    r = vs.estimate_pose(CUBE, image(TRUTH, CUBE), method=method)
    np.testing.assert_allclose(r["c_m_o"].matrix(), TRUTH.matrix(), atol=1e-8)


def test_ransac_pose_rejects_an_outlier():
    xy = image(TRUTH, CUBE)
    xy[3] += [0.05, -0.04]
    r = vs.ransac_pose(CUBE, xy)
    assert r["inliers"].dtype == bool and r["inliers"].shape == (8,)
    assert not r["inliers"][3] and r["inlier_count"] == 7
    np.testing.assert_allclose(r["c_m_o"].t, TRUTH.t, atol=1e-6)


def test_homography_and_decomposition():
    c2_m_c1 = vs.Pose([0.1, 0.0, 0.05], [0.0, 0.1, 0.05])
    plane = np.array([[x, y, 1.0] for x in (-0.3, 0.0, 0.3) for y in (-0.2, 0.2)])  # Z = 1 in view 1
    p1, p2 = vs.project(plane), vs.project(c2_m_c1.transform(plane))
    H = vs.homography(p1, p2)
    assert H.shape == (3, 3)
    h = np.c_[p1, np.ones(len(p1))] @ H.T
    np.testing.assert_allclose(h[:, :2] / h[:, 2:], p2, atol=1e-10)
    r = vs.ransac_homography(p1, p2)
    assert r["inlier_count"] == 6 and r["H"].shape == (3, 3)
    sols = vs.decompose_homography(H)
    best = min(sols, key=lambda s: np.linalg.norm(s["R"] - c2_m_c1.rotation))
    np.testing.assert_allclose(best["R"], c2_m_c1.rotation, atol=1e-8)
    np.testing.assert_allclose(best["t_over_d"], c2_m_c1.t / 1.0, atol=1e-8)
    np.testing.assert_allclose(best["normal"], [0, 0, 1], atol=1e-8)


def test_calibration_recovers_the_camera():
    cam = vs.Camera(810, 790, 322, 236)
    grid2 = np.array([[0.03 * i, 0.03 * j] for i in range(6) for j in range(5)])
    grid3 = np.c_[grid2, np.zeros(len(grid2))]
    views = []
    for tu in ([0.3, 0.0, 0.1], [0.0, 0.35, -0.1], [-0.25, -0.2, 0.2], [0.2, -0.3, 0.0]):
        m = vs.Pose([-0.07, -0.06, 0.5], tu)
        views.append((grid2, cam.project(m.transform(grid3))))
    r = vs.calibrate_camera(views, 640, 480, distortion=False)
    est = r["camera"]
    assert abs(est.px - 810) < 1e-6 and abs(est.v0 - 236) < 1e-6
    assert len(r["poses"]) == 4 and r["rms"] < 1e-6
    assert r["brown"] is None
    # the Brown model on distortion-free views: coefficients ≈ 0
    r = vs.calibrate_camera(views, 640, 480, distortion="brown")
    assert len(r["brown"]) == 4 and max(abs(k) for k in r["brown"]) < 1e-6
    with pytest.raises(vs.Error):
        vs.calibrate_camera(views, 640, 480, distortion="fisheye")


def test_hand_eye():
    e_m_c = vs.Pose([0.05, 0.0, 0.1], [0.0, 0.0, 0.3])
    b_m_o = vs.Pose([0.5, 0.2, 0.0], [0.0, 0.0, 0.0])
    b_m_e = [vs.Pose([0.3 + 0.02 * i, 0.1, 0.6], [0.3 * math.sin(i), 0.2 * math.cos(i), 0.1 * i]) for i in range(6)]
    c_m_o = [(b * e_m_c).inverse() * b_m_o for b in b_m_e]
    r = vs.hand_eye(b_m_e, c_m_o)
    np.testing.assert_allclose(r["X"].matrix(), e_m_c.matrix(), atol=1e-8)
    np.testing.assert_allclose(r["Z"].matrix(), b_m_o.matrix(), atol=1e-8)


def test_render_and_track_dots():
    cam = vs.Camera(800, 800, 320, 240)
    centers = np.array([[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]])
    c_m_o = vs.Pose([0, 0, 0.6])
    img = vs.render_dots(cam, c_m_o, centers, 0.01, 640, 480)
    assert img.shape == (480, 640) and img.dtype == np.uint8
    expected = cam.project(c_m_o.transform(np.c_[centers, np.zeros(4)]))
    trackers = [vs.DotTracker(img, tuple(uv)) for uv in expected]
    moved = vs.Pose([0.002, 0, 0.6])
    img2 = vs.render_dots(cam, moved, centers, 0.01, 640, 480)
    exp2 = cam.project(moved.transform(np.c_[centers, np.zeros(4)]))
    for t, uv in zip(trackers, exp2):
        m = t.track(img2)
        assert abs(m["u"] - uv[0]) < 0.05 and abs(m["v"] - uv[1]) < 0.05
        assert m["area"] > 0
    blank = np.full((480, 640), 230, dtype=np.uint8)
    with pytest.raises(vs.TrackingError):
        trackers[0].track(blank)
    with pytest.raises(vs.ShapeError):
        vs.DotTracker(np.zeros((4, 4), dtype=np.float64), (1.0, 1.0))
    with pytest.raises(vs.ImageError):
        vs.load_image("/nonexistent.png")


def test_multi_dot_tracker_reports_each_dot():
    cam = vs.Camera(800, 800, 320, 240)
    centers = np.array([[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]])
    c_m_o = vs.Pose([0, 0, 0.6])
    img = vs.render_dots(cam, c_m_o, centers, 0.01, 640, 480)
    seeds = [tuple(uv) for uv in cam.project(c_m_o.transform(np.c_[centers, np.zeros(4)]))]
    tracker = vs.MultiDotTracker(img, seeds)
    assert len(tracker) == 4
    moved = vs.Pose([0.002, 0, 0.6])
    exp2 = cam.project(moved.transform(np.c_[centers, np.zeros(4)]))
    results = tracker.track(vs.render_dots(cam, moved, centers, 0.01, 640, 480))
    for r, uv in zip(results, exp2):
        assert r["status"] == "ok"
        assert abs(r["u"] - uv[0]) < 0.05 and abs(r["v"] - uv[1]) < 0.05
    # a frame without the dots: each one is lost, with the reason
    lost = tracker.track(np.full((480, 640), 230, dtype=np.uint8))
    assert all(r["status"] != "ok" for r in lost)
    with pytest.raises(vs.TrackingError):
        vs.MultiDotTracker(np.full((480, 640), 230, dtype=np.uint8), seeds)


def test_region_moments_of_a_rendered_disc():
    cam = vs.Camera(800, 800, 320, 240)
    c_m_o = vs.Pose([0, 0, 1.0])
    img = vs.render_dots(cam, c_m_o, np.array([[0.0, 0.0]]), 0.05, 640, 480, grey=30.0, background=230.0)
    # a fronto-parallel disc of 0.05 m at 1 m: radius 40 px, centre (320, 240)
    r = vs.region_moments(img, order=2, background=230.0, foreground=30.0)
    assert r["m"].shape == (3, 3) and r["m"].dtype == np.float64
    assert abs(r["m"][0, 0] - np.pi * 40.0**2) / (np.pi * 40.0**2) < 1e-3
    assert abs(r["center"][0] - 320.0) < 1e-3 and abs(r["center"][1] - 240.0) < 1e-3
    assert abs(r["mu"][2, 0] - np.pi * 40.0**4 / 4) / (np.pi * 40.0**4 / 4) < 2e-3
    assert np.isnan(r["m"][2, 1])
    # binary moments, and normalised coordinates through the camera
    b = vs.region_moments(img, order=2, threshold=130)
    assert abs(b["m"][0, 0] - np.pi * 40.0**2) / (np.pi * 40.0**2) < 2e-2
    n = vs.region_moments(img, order=2, background=230.0, foreground=30.0, camera=cam)
    assert abs(n["m"][0, 0] - np.pi * 0.05**2) / (np.pi * 0.05**2) < 1e-3
    assert abs(n["center"][0]) < 1e-5
    with pytest.raises(vs.InputError):
        vs.region_moments(img, background=230.0)


def test_vision_errors():
    with pytest.raises(vs.VisionError):
        vs.estimate_pose(TAG[:2], image(TRUTH, TAG[:2]), method="planar")
    with pytest.raises(vs.ShapeError):
        vs.estimate_pose(TAG, image(TRUTH, TAG)[:3])
    with pytest.raises(vs.NonFiniteError):
        vs.homography(np.full((4, 2), math.nan), np.zeros((4, 2)))
    with pytest.raises(vs.InputError):
        vs.estimate_pose(TAG, image(TRUTH, TAG), method="magic")


def test_render_and_detect_chessboard_then_calibrate():
    cam = vs.Camera(800, 800, 320, 240)
    square = 0.03
    views = []
    for tu in ([0.3, 0.0, 0.05], [0.0, 0.35, -0.05], [-0.25, -0.2, 0.1], [0.2, -0.3, 0.0]):
        c_m_o = vs.Pose([-0.12, -0.09, 0.7], tu)
        img = vs.render_chessboard(cam, c_m_o, (0.0, 0.0), square, 10, 7, 640, 480)
        assert img.shape == (480, 640) and img.dtype == np.uint8
        corners = vs.detect_chessboard(img, 9, 6)  # cols + rows odd: no 180° ambiguity
        assert corners.shape == (54, 2)
        inner = np.array([[(j + 1) * square, (i + 1) * square, 0] for i in range(6) for j in range(9)])
        truth = cam.project(c_m_o.transform(inner))
        # same set of corners to a tenth of a pixel (the detector picks the board's orientation)
        d = np.linalg.norm(corners[:, None, :] - truth[None, :, :], axis=2).min(axis=1)
        assert d.max() < 0.1, d.max()
        nearest = np.linalg.norm(corners[:, None, :] - truth[None, :, :], axis=2).argmin(axis=1)
        views.append((inner[nearest, :2], corners))
    r = vs.calibrate_camera(views, 640, 480, distortion=False)
    assert abs(r["camera"].px - 800) < 2 and abs(r["camera"].u0 - 320) < 2 and r["rms"] < 0.1
    with pytest.raises(vs.ImageError):
        vs.detect_chessboard(np.full((480, 640), 128, dtype=np.uint8), 9, 6)
