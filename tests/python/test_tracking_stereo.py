"""3D points from stereo digitizing tools, written as the tools write them, from the scipy flight
of test_tracking_mocap (the `paper` ball with side spin, a lab frame turned and moved).

DLTdv (versions 5 to 8, MATLAB) saves PREFIXxyzpts.csv with one triple per point
(``pt1_X,pt1_Y,pt1_Z,pt2_X,...``), one row per video frame from frame 1, no time column, ``NaN``
where a point was not digitized, numbers as ``%.6f``, and -- in the older versions -- a comma
after the last header name; beside it PREFIXxyzres.csv (``pt1_dltres,...``: the DLT residual of
each point on each frame) and PREFIXxypts.csv (``pt1_cam1_X,pt1_cam1_Y,...``: pixels). Argus
writes the same family with the point's own name (``ball_x,ball_y,ball_z``) and names the
residual column by the point alone (``ball``). The lengths are in the calibration's unit (here
mm, or cm) and the files say nothing about it.
"""

from __future__ import annotations

import numpy as np
import pytest

from spinflight.cli import main
from spinflight.tracking import TrackingFileError, fit, read_flight
from test_tracking_mocap import P, RATE, SPIN_RPM, T, _write

GAPS = (17, 18, 19, 90, 131)  # frames not digitized (NaN), by row index (the last one too)
RNG = np.random.default_rng(20261216)
#: Noise of each digitized point (m) and its residual (px): the residual grows with the noise.
SIGMA = np.where(np.arange(T.size) % 7 == 3, 4e-3, 0.5e-3)
NOISY = P + RNG.normal(size=P.shape) * SIGMA[:, None]


def _dltdv_rows(points: np.ndarray, scale: float, gaps=GAPS) -> list[str]:
    rows = []
    for k, q in enumerate(points * scale):
        ball = ["NaN"] * 3 if k in gaps else [f"{v:.6f}" for v in q]
        other = ["NaN"] * 3 if k % 3 else ["412.000000", "-80.500000", "1020.250000"]  # a second point, now and then
        rows.append(",".join(ball + other))
    return rows


def _dltdv(tmp_path, points=P, scale=1000.0, prefix="trial01", trailing_comma=True, residuals=True):
    head = "pt1_X,pt1_Y,pt1_Z,pt2_X,pt2_Y,pt2_Z" + ("," if trailing_comma else "")
    path = _write(tmp_path, f"{prefix}xyzpts.csv", "\n".join([head] + _dltdv_rows(points, scale)) + "\n")
    if residuals:
        res = ["pt1_dltres,pt2_dltres,"]
        for k in range(T.size):
            r1 = "NaN" if k in GAPS else f"{SIGMA[k] / 0.5e-3 * 0.8:.6f}"  # px, proportional to the noise
            res.append(f"{r1},{'NaN' if k % 3 else '1.200000'}")
        _write(tmp_path, f"{prefix}xyzres.csv", "\n".join(res) + "\n")
    return path


def test_dltdv_rows_are_frames_timed_by_the_frame_rate(tmp_path):
    path = _dltdv(tmp_path)
    with pytest.raises(TrackingFileError, match=r"the rows are video frames .* --frame-rate FPS"):
        read_flight(path, object="pt1")
    with pytest.raises(TrackingFileError, match=r"2 objects: 'pt1', 'pt2'; choose one with --object"):
        read_flight(path, frame_rate=RATE)
    f = read_flight(path, object="pt1", frame_rate=RATE, columns="t,x (mm),y (mm),z (mm)")
    keep = np.setdiff1d(np.arange(T.size), GAPS)
    assert f.is_3d and f.skipped == len(GAPS) and len(f) == keep.size
    # row k (from 0) is frame k + 1
    np.testing.assert_allclose(f.t, (keep + 1) / RATE, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.c_[f.x, f.y, f.z], P[keep], rtol=0, atol=6e-10)
    assert any("row k is video frame k (from 1), at 240 frames/s" in n for n in f.notes)


def test_dltdv_residual_file_beside_it_is_the_quality_column(tmp_path):
    path = _dltdv(tmp_path)
    f = read_flight(path, object="pt1", frame_rate=RATE, columns="t,x (mm),y (mm),z (mm)")
    keep = np.setdiff1d(np.arange(T.size), GAPS)
    q = f.quality_column("dltres")
    assert q.text == "pt1_dltres" and q.kind == "error"
    np.testing.assert_allclose(q.values, SIGMA[keep] / 0.5e-3 * 0.8, rtol=0, atol=1e-6)
    assert any("residuals of each point from trial01xyzres.csv" in n for n in f.notes)
    g = read_flight(path, object="pt1", frame_rate=RATE, columns="t,x (mm),y (mm),z (mm)", reject="dltres>2")
    assert len(g) == int(np.count_nonzero(SIGMA[keep] < 1e-3))


def test_dltdv_without_a_trailing_comma_and_without_residuals(tmp_path):
    path = _dltdv(tmp_path, prefix="Ball_", trailing_comma=False, residuals=False)
    f = read_flight(path, object="pt1", frame_rate=RATE, columns="t,x (mm),y (mm),z (mm)")
    assert f.quality == () and len(f) == T.size - len(GAPS)


def test_dltdv_residual_file_of_another_length_is_left_out_with_a_note(tmp_path):
    path = _dltdv(tmp_path)
    res = (tmp_path / "trial01xyzres.csv").read_text().splitlines()
    (tmp_path / "trial01xyzres.csv").write_text("\n".join(res[:-5]) + "\n")
    f = read_flight(path, object="pt1", frame_rate=RATE, columns="t,x (mm),y (mm),z (mm)")
    assert f.quality == ()
    assert any(f"not used: {T.size - 5} rows for {T.size} frames" in n for n in f.notes)


def test_dltdv_in_centimetres_is_refused_by_the_size_of_gravity(tmp_path):
    # 5 m of flight in cm spans 500: below the 1000 that gives millimetres away; gravity shows it
    path = _dltdv(tmp_path, scale=100.0)
    with pytest.raises(TrackingFileError, match=r"names no units.* likely centimetres .*--columns 't,x \(cm\),y \(cm\),z \(cm\)'"):
        read_flight(path, object="pt1", frame_rate=RATE)
    f = read_flight(path, object="pt1", frame_rate=RATE, columns="t,x (cm),y (cm),z (cm)")
    np.testing.assert_allclose(f.x, P[np.setdiff1d(np.arange(T.size), GAPS), 0], rtol=0, atol=6e-8)


def test_dltdv_camera_points_in_pixels_are_refused(tmp_path):
    head = "pt1_cam1_X,pt1_cam1_Y,pt1_cam2_X,pt1_cam2_Y"
    rows = [f"{300 + k:.6f},{200 - k:.6f},NaN,NaN" for k in range(40)]
    path = _write(tmp_path, "trial01xypts.csv", "\n".join([head] + rows) + "\n")
    with pytest.raises(TrackingFileError, match=r"2D points of each camera in pixels .*-xyzpts.csv"):
        read_flight(path, frame_rate=RATE)


def test_argus_names_points_and_their_residual_column(tmp_path):
    head = "ball_x,ball_y,ball_z,glove_x,glove_y,glove_z"
    rows = []
    for k, q in enumerate(P):
        ball = ["NaN"] * 3 if k in GAPS else [f"{v:.6f}" for v in q]  # calibrated in metres
        rows.append(",".join(ball + ["NaN"] * 3))
    path = _write(tmp_path, "throw3-xyzpts.csv", "\n".join([head] + rows) + "\n")
    res = ["ball,glove"] + [("NaN" if k in GAPS else f"{0.3 + 0.01 * (k % 4):.6f}") + ",NaN" for k in range(T.size)]
    _write(tmp_path, "throw3-xyzres.csv", "\n".join(res) + "\n")
    f = read_flight(path, object="ball", frame_rate=RATE)
    keep = np.setdiff1d(np.arange(T.size), GAPS)
    np.testing.assert_allclose(np.c_[f.x, f.y, f.z], P[keep], rtol=0, atol=6e-7)
    q = f.quality_column("residual")
    assert q.text == "ball_residual"
    np.testing.assert_allclose(q.values, 0.3 + 0.01 * (keep % 4), atol=1e-9)


def test_dltdv_flight_recovers_the_launch(tmp_path):
    path = _dltdv(tmp_path)
    f = read_flight(path, object="pt1", frame_rate=RATE, columns="t,x (mm),y (mm),z (mm)")
    r = fit(f, ["speed", "angle", "height", "t0", "azimuth"], "paper", spin_vector=list(SPIN_RPM))
    assert abs(r.value("speed") - 14.0) < 2e-4 and abs(r.value("angle") - 12.0) < 2e-3
    assert abs(r.value("azimuth") - 37.0) < 2e-3
    # t0 on the file's clock: frame 1 is t = 1/240 s, the scipy launch is at row 0
    assert abs(r.value("t0") - 1 / RATE) < 1e-5


def test_dltdv_in_the_cli(tmp_path, capsys):
    path = _dltdv(tmp_path)
    assert main(["compare", str(path), "--object", "pt1", "--columns", "t,x (mm),y (mm),z (mm)", "--spin", "0"]) == 2
    assert "the rows are video frames" in capsys.readouterr().err
    argv = ["compare", str(path), "--object", "pt1", "--frame-rate", "240", "--columns", "t,x (mm),y (mm),z (mm)", "--spin", "0"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "read     no time column: row k is video frame k" in out and "read     residuals of each point" in out


def test_stated_noise_keeps_poor_points_from_being_taken_for_mistracked_ones(tmp_path):
    from spinflight.tracking import find_outliers
    from spinflight.tracking.fit import point_weights

    f = read_flight(_dltdv(tmp_path, points=NOISY), object="pt1", frame_rate=RATE, columns="t,x (mm),y (mm),z (mm)")
    sigma = 1.0 / np.sqrt(point_weights(f, "dltres")[0])
    assert find_outliers(f)  # every 7th point 8 times noisier: flagged without the residuals
    assert not find_outliers(f, sigma)
    # a real mistracked frame (4 cm off, its residual as good as its neighbours') is still found
    spiked = f.select(np.ones(len(f), bool))
    z = spiked.z.copy()
    z[50] += 0.04
    object.__setattr__(spiked, "z", z)
    report = find_outliers(spiked, sigma)
    assert report.dropped == (50,) and not report.cuts


def test_weight_in_the_cli_uses_the_stated_noise_for_outliers(tmp_path, capsys):
    path = _dltdv(tmp_path, points=NOISY)
    argv = ["fit", str(path), "--object", "pt1", "--frame-rate", "240", "--columns", "t,x (mm),y (mm),z (mm)",
            "--spin-vector=300,2400,-600", "--free", "speed,angle,height,t0,azimuth"]
    assert main(argv) == 0
    assert "outliers trial01xyzpts.csv" in capsys.readouterr().out
    assert main(argv + ["--weight", "dltres"]) == 0
    out = capsys.readouterr().out
    assert "outliers" not in out and "weights   1/dltres^2 (column 'pt1_dltres')" in out


def test_dltdv_confidence_intervals_give_each_point_its_sigma(tmp_path):
    path = _dltdv(tmp_path, points=NOISY)
    # DLTdv5's saver: pt1_X+-CI,... per frame (95 % half-widths, the calibration's mm), NaN where
    # not digitized; its last value repeats the one before (it writes CI(i,j), not CI(i,j+1))
    axis_share = np.array([0.8, 1.0, 1.2])
    head = ",".join(f"pt{p}_{a}+-CI" for p in (1, 2) for a in "XYZ") + ","
    lines = [head]
    for k in range(T.size):
        pt1 = ["NaN"] * 3 if k in GAPS else [f"{1.959964 * SIGMA[k] * 1000 * s:.6f}" for s in axis_share]
        pt2 = ["NaN", "NaN", "NaN"]
        lines.append(",".join(pt1 + pt2[:2] + [pt2[1]]))
    _write(tmp_path, "trial01xyzCI.csv", "\n".join(lines) + "\n")
    f = read_flight(path, object="pt1", frame_rate=RATE, columns="t,x (mm),y (mm),z (mm)")
    keep = np.setdiff1d(np.arange(T.size), GAPS)
    q = f.quality_column("sigma")
    assert q.text == "pt1_sigma" and q.kind == "error"
    # rms of the three half-widths / 1.96: SIGMA (mm) x sqrt(mean(share^2))
    np.testing.assert_allclose(q.values, SIGMA[keep] * 1000 * np.sqrt(np.mean(axis_share**2)), rtol=1e-6)
    assert f.quality_column("dltres").text == "pt1_dltres"  # the residual file is joined too
    assert any("95 % confidence intervals of trial01xyzCI.csv" in n for n in f.notes)
    r = fit(f, ["speed", "angle", "height", "t0", "azimuth"], "paper", spin_vector=list(SPIN_RPM), weights="sigma")
    u = fit(f, ["speed", "angle", "height", "t0", "azimuth"], "paper", spin_vector=list(SPIN_RPM))
    assert r.stderr("speed") < 0.6 * u.stderr("speed") and abs(r.value("speed") - 14.0) < 3 * r.stderr("speed")
