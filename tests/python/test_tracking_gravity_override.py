"""The gravity checks (the up axis, and unit-less lengths whose acceleration shows cm or mm) have
an explicit way round them for a flight that truly moves otherwise: ``gravity_check=False`` /
``--no-gravity-check``, named in every refusal, and never silent (the notes say it was skipped).
The case here: a flight filmed by a camera whose y points down (test_tracking_mocap's stereo
camera frame) read as it is, as someone studying the camera frame itself would."""

from __future__ import annotations

import numpy as np
import pytest

from spinflight.cli import main
from spinflight.tracking import TrackingFileError, read_flight
from spinflight.tracking.readers import GRAVITY_CHECK_SKIPPED
from test_tracking_mocap import P, T, _camera_csv
from test_tracking_stereo import GAPS, _dltdv


def test_refusal_names_the_override_and_the_override_is_said(tmp_path):
    path = _camera_csv(tmp_path)
    with pytest.raises(TrackingFileError, match=r"--no-gravity-check \(gravity_check=False\)"):
        read_flight(path, vertical="z")
    f = read_flight(path, vertical="z", gravity_check=False)
    np.testing.assert_allclose(f.z, P[:, 1], rtol=0, atol=1e-7)  # the camera's depth axis as up, as asked
    assert f.notes[-1] == GRAVITY_CHECK_SKIPPED


def test_unit_check_is_skipped_too_and_said(tmp_path):
    path = _dltdv(tmp_path, scale=100.0)  # centimetres without a unit
    with pytest.raises(TrackingFileError, match=r"likely centimetres.*--no-gravity-check"):
        read_flight(path, object="pt1", frame_rate=240)
    f = read_flight(path, object="pt1", frame_rate=240, gravity_check=False)
    np.testing.assert_allclose(f.x, 100.0 * P[np.setdiff1d(np.arange(T.size), GAPS), 0], rtol=0, atol=1e-5)
    assert GRAVITY_CHECK_SKIPPED in f.notes


def test_override_in_the_cli(tmp_path, capsys):
    # the camera frame (x right, y down, z depth 3 m ahead), mm, read with its depth as up
    cam = np.c_[P[:, 0], -P[:, 2], P[:, 1] + 3.0]
    rows = "".join(f"{t:.6f},{x * 1000:.4f},{y * 1000:.4f},{z * 1000:.4f}\n" for t, (x, y, z) in zip(T, cam))
    path = tmp_path / "camera.csv"
    path.write_text("time (s),x (mm),y (mm),z (mm)\n" + rows)
    assert main(["compare", str(path), "--vertical", "z", "--spin", "0"]) == 2
    assert "--no-gravity-check" in capsys.readouterr().err
    assert main(["compare", str(path), "--vertical", "z", "--spin", "0", "--no-gravity-check"]) == 0
    assert "read     up axis and units not checked against gravity" in capsys.readouterr().out
