"""Calibrations (pixels <-> flight-plane metres) and the outlier rejection, against hand calculations.

These need no OpenCV.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from spinflight.video.calibration import (
    CalibrationError,
    HomographyCalibration,
    homography_calibration,
    scale_calibration,
)
from spinflight.video.track import reject_outliers


def test_scale_calibration_by_hand():
    # 200 px = 10 m, origin at (100, 400) px = world (1, 0.5) m, image up is world up.
    cal = scale_calibration([100, 400, 300, 400, 10.0], origin=[100, 400], origin_world=[1.0, 0.5])
    assert cal.metres_per_pixel == pytest.approx(0.05, rel=1e-15)
    w = cal.pixel_to_world([[100, 400], [300, 400], [140, 300]])
    np.testing.assert_allclose(w, [[1.0, 0.5], [11.0, 0.5], [1.0 + 40 * 0.05, 0.5 + 100 * 0.05]], atol=1e-12)
    np.testing.assert_allclose(cal.world_to_pixel(w), [[100, 400], [300, 400], [140, 300]], atol=1e-9)


def test_scale_calibration_tilted_vertical_and_leftward_flight():
    # The camera is rolled by 30 deg: a plumb line runs from (0, 0) to (sin 30, -cos 30) * 100 px.
    a = math.radians(30)
    cal = scale_calibration([0, 0, 100, 0, 1.0], vertical=[0, 0, 100 * math.sin(a), -100 * math.cos(a)])
    up = np.array([math.sin(a), -math.cos(a)])
    right = np.array([math.cos(a), math.sin(a)])
    np.testing.assert_allclose(cal.pixel_to_world([up * 50]), [[0.0, 0.5]], atol=1e-12)
    np.testing.assert_allclose(cal.pixel_to_world([right * 20]), [[0.2, 0.0]], atol=1e-12)
    left = scale_calibration([0, 0, 100, 0, 1.0], leftward=True)
    np.testing.assert_allclose(left.pixel_to_world([[-30, -10]]), [[0.3, 0.1]], atol=1e-12)


@pytest.mark.parametrize(
    "scale, message",
    [
        ([5, 5, 5, 5, 1.0], "0 px apart"),
        ([0, 0, 100, 0, 0.0], "distance = 0.0 m"),
        ([0, 0, 100, 0, -2.0], "must be > 0"),
        ([0, 0, math.nan, 0, 1.0], "not finite"),
        ([0, 0, 100, 0], "five numbers"),
    ],
)
def test_scale_calibration_rejects_degenerate_points(scale, message):
    with pytest.raises(CalibrationError, match=message):
        scale_calibration(scale)


def test_vertical_points_must_differ():
    with pytest.raises(CalibrationError, match="coincide"):
        scale_calibration([0, 0, 100, 0, 1.0], vertical=[3, 3, 3, 3])


def _projective(h, p):
    p = np.atleast_2d(p)
    q = np.column_stack([p, np.ones(len(p))]) @ np.asarray(h).T
    return q[:, :2] / q[:, 2:3]


# A camera looking at the flight plane from the side and below: a genuine perspective map.
H_TRUE = np.array([[0.021, 0.0015, -1.2], [0.0004, -0.024, 5.9], [0.00021, 0.00035, 1.0]])


def test_homography_from_four_points_reproduces_the_map():
    pixels = np.array([[20.0, 30.0], [300.0, 40.0], [290.0, 220.0], [25.0, 210.0]])
    world = _projective(H_TRUE, pixels)
    cal = homography_calibration(np.column_stack([pixels, world]))
    probe = np.array([[160.0, 120.0], [50.0, 200.0], [250.0, 60.0]])
    np.testing.assert_allclose(cal.pixel_to_world(probe), _projective(H_TRUE, probe), atol=1e-9)
    np.testing.assert_allclose(cal.world_to_pixel(_projective(H_TRUE, probe)), probe, atol=1e-7)
    assert cal.residual["rms_m"] == 0.0


def test_homography_local_scale_matches_finite_differences():
    pixels = np.array([[20.0, 30.0], [300.0, 40.0], [290.0, 220.0], [25.0, 210.0]])
    cal = HomographyCalibration(pixels, _projective(H_TRUE, pixels))
    p = np.array([140.0, 90.0])
    e = 1e-4
    jx = (_projective(H_TRUE, p + [e, 0]) - _projective(H_TRUE, p - [e, 0]))[0] / (2 * e)
    jz = (_projective(H_TRUE, p + [0, e]) - _projective(H_TRUE, p - [0, e]))[0] / (2 * e)
    expected = 1 / math.sqrt(abs(jx[0] * jz[1] - jx[1] * jz[0]))
    assert cal.pixels_per_metre(p[None, :])[0] == pytest.approx(expected, rel=1e-6)


def test_homography_least_squares_residual_with_extra_points():
    rng = np.random.default_rng(3)
    pixels = rng.uniform([10, 10], [310, 230], size=(8, 2))
    world = _projective(H_TRUE, pixels) + rng.normal(0, 0.01, size=(8, 2))
    cal = HomographyCalibration(pixels, world)
    d = cal.pixel_to_world(pixels) - world
    assert cal.residual["rms_m"] == pytest.approx(math.sqrt(np.mean(np.sum(d**2, axis=1))), rel=1e-12)
    assert 0.002 < cal.residual["rms_m"] < 0.02


def test_homography_rejects_collinear_and_mismatched_points():
    with pytest.raises(CalibrationError, match="on one line"):
        homography_calibration([[0, 0, 0, 0], [10, 0, 1, 0], [20, 0, 2, 0], [0, 10, 0, 1]])
    with pytest.raises(CalibrationError, match="at least 4"):
        homography_calibration([[0, 0, 0, 0], [10, 0, 1, 0], [0, 10, 0, 1]])
    with pytest.raises(CalibrationError, match="four numbers"):
        homography_calibration([[0, 0, 0], [10, 0, 1, 0], [20, 5, 2, 0], [0, 10, 0, 1]])
    with pytest.raises(CalibrationError, match="collinear"):
        # Pixels fine, world points collinear.
        homography_calibration([[0, 0, 0, 0], [10, 0, 1, 0], [10, 10, 2, 0], [0, 10, 3, 0]])


def test_reject_outliers_drops_exactly_the_wild_points():
    rng = np.random.default_rng(7)
    t = np.arange(120) / 240.0
    u = 20 + 900 * t
    v = 200 - 600 * t + 0.5 * 2000 * t**2
    p = np.column_stack([u, v]) + rng.normal(0, 0.1, size=(120, 2))
    wild = [10, 11, 57, 100]
    p[10] += [6, -4]
    p[11] += [5, 5]
    p[57] += [-3, 0]
    p[100] += [0, 12]
    keep, sigma = reject_outliers(t, p)
    assert sorted(np.flatnonzero(~keep)) == wild
    assert 0.05 < sigma < 0.25
