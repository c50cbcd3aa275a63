"""Cameras: projection and pixel <-> metre against the K formula."""
import math

import numpy as np
import pytest

import vservo as vs


def test_project_matches_k_matrix():
    cam = vs.Camera(800, 780, 320, 240)
    K = cam.K
    assert K.shape == (3, 3)
    np.testing.assert_allclose(K, [[800, 0, 320], [0, 780, 240], [0, 0, 1]])
    P = np.array([[0.1, -0.05, 1.0], [-0.2, 0.3, 2.5]])
    uv = cam.project(P)
    h = (K @ P.T).T
    np.testing.assert_allclose(uv, h[:, :2] / h[:, 2:], atol=1e-12)
    assert uv.shape == (2, 2) and uv.dtype == np.float64
    np.testing.assert_allclose(vs.project(P), P[:, :2] / P[:, 2:], atol=1e-15)
    np.testing.assert_allclose(cam.pixel_to_meter(uv), P[:, :2] / P[:, 2:], atol=1e-14)
    assert vs.Camera.from_k(K).px == 800


def test_distortion_round_trip():
    cam = vs.Camera(800, 800, 320, 240, kud=-0.1)
    cam = cam.with_distortion(-0.1, cam.fit_kdu(640, 480))
    xy = np.array([[0.3, 0.2], [-0.1, 0.05]])
    uv = cam.meter_to_pixel(xy)
    # kud model: u = u0 + px x (1 + kud r^2)
    r2 = (xy ** 2).sum(1)
    np.testing.assert_allclose(uv[:, 0], 320 + 800 * xy[:, 0] * (1 - 0.1 * r2), atol=1e-12)
    np.testing.assert_allclose(cam.pixel_to_meter(uv, exact=True), xy, atol=1e-13)
    assert np.abs(cam.pixel_to_meter(uv) - xy).max() < 1e-3  # approximate kdu inverse


def test_camera_errors():
    with pytest.raises(vs.InputError):
        vs.Camera(-1, 800, 320, 240)
    with pytest.raises(vs.NonFiniteError):
        vs.Camera(math.nan, 800, 320, 240)
    cam = vs.Camera(800, 800, 320, 240)
    with pytest.raises(vs.GeometryError, match="behind"):
        cam.project([[0, 0, -1.0]])
    with pytest.raises(vs.GeometryError):
        vs.project([[0.1, 0.1, 0.0]])
    with pytest.raises(vs.ShapeError):
        cam.project([[0, 0]])
    with pytest.raises(vs.NonFiniteError):
        cam.pixel_to_meter([[math.nan, 1.0]])
