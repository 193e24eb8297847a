"""``spinflight track`` on synthetic videos whose truth is the core model.

A textured, shaded, spinning ball follows ``spinflight.simulate`` (dense samples), with motion
blur over a 1/500 s exposure and sensor noise, rendered losslessly (FFV1) and read back through
the real CLI. Truth in pixels: the model position at each frame time mapped by the same
calibration the tracker is given.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

import spinflight  # noqa: E402
from spinflight.cli import main  # noqa: E402
from spinflight.video import synthetic as syn  # noqa: E402
from spinflight.video.calibration import HomographyCalibration, ScaleCalibration  # noqa: E402

FPS = 120.0
SPIN = 2500.0
LAUNCH = {"speed": 15.0, "angle": 40.0, "height": 1.0, "spin": SPIN}
SCALE = "10,220,270,220,20"  # 260 px = 20 m
HIDDEN = (30, 31, 120)


def _flight():
    return spinflight.simulate("paper", output_step=1e-4, **LAUNCH)


@pytest.fixture(scope="module")
def side_video(tmp_path_factory):
    """200 frames, 320x240: the whole flight to just before landing, square to the camera."""
    d = tmp_path_factory.mktemp("track")
    path = str(d / "side.avi")
    assert SCALE == ",".join(f"{v:g}" for v in syn.FLIGHT_SCALE)
    truth = syn.flight_video(path, **LAUNCH, fps=FPS, frames=200, hidden=HIDDEN, seed=11)
    r, times = truth["flight"], truth["t"]
    assert times[-1] < r.landing.t
    return {"path": path, "dir": d, "times": times, "truth_px": truth["pixel"], "flight": r, "cal": truth["calibration"]}


def _track(video, *extra, out=None, capsys=None):
    out = out or str(video["dir"] / "side.csv")
    code = main(["track", video["path"], "--scale", SCALE, "--fps", str(FPS), "-o", out, "--json", *extra])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    return out, summary


def test_track_positions_within_half_a_pixel(side_video, capsys):
    out, summary = _track(side_video, capsys=capsys)
    from spinflight import tracking

    flight = tracking.read_flight(out)
    r = side_video["flight"]
    # The truth: the model at the frame times, independent of the tracker's calibration code.
    frames = np.rint(flight.t * FPS).astype(int)
    np.testing.assert_allclose(flight.t, frames / FPS, atol=1e-9)
    x_true = np.interp(flight.t, r.t, r.x)
    z_true = np.interp(flight.t, r.t, r.z)
    px_per_m = 260.0 / 20.0
    err_px = np.hypot(flight.x - x_true, flight.z - z_true) * px_per_m
    rms = math.sqrt(float(np.mean(err_px**2)))
    print(f"side video: position error {rms:.4f} px RMS, {err_px.max():.4f} px max over {len(err_px)} frames")
    assert rms < 0.5
    assert err_px.max() < 1.0
    assert summary["frames"] == 200
    assert summary["missing"] == len(HIDDEN)
    assert summary["accepted"] + summary["rejected"] == 200 - len(HIDDEN)
    assert summary["rejected"] == 0
    assert set(HIDDEN).isdisjoint(frames)
    assert summary["calibration"]["kind"] == "scale"
    assert summary["ball_radius_px"] == pytest.approx(4.0, abs=0.3)


def test_csv_has_comment_lines_then_si_header(side_video, capsys):
    out, _ = _track(side_video, capsys=capsys)
    with open(out) as fh:
        lines = fh.read().splitlines()
    head = [ln for ln in lines if ln.startswith("#")]
    assert lines[: len(head)] == head
    keys = {ln[1:].split(":", 1)[0].strip() for ln in head}
    assert {"source", "calibration", "fps"} <= keys
    assert lines[len(head)] == "t (s),x (m),z (m)"
    first = [float(c) for c in lines[len(head) + 1].split(",")]
    # Frame 0 is the launch: x = 0, z = launch height (1 m).
    assert first[0] == 0.0
    assert first[1] == pytest.approx(0.0, abs=0.02)
    assert first[2] == pytest.approx(1.0, abs=0.02)


def test_container_timestamps_when_no_fps(side_video, tmp_path, capsys):
    out = str(tmp_path / "ts.csv")
    assert main(["track", side_video["path"], "--scale", SCALE, "-o", out, "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["time_source"] == "container timestamps"
    assert summary["fps"] == pytest.approx(FPS, rel=1e-9)
    from spinflight import tracking

    t = tracking.read_flight(out).t
    np.testing.assert_allclose(t, np.rint(t * FPS) / FPS, atol=1e-6)


def test_track_then_fit_recovers_the_generating_spin(side_video, capsys):
    tracking = pytest.importorskip("spinflight.tracking", reason="spinflight.tracking (the fit) is not available")
    if not hasattr(tracking, "fit"):
        pytest.skip("spinflight.tracking has no fit() yet")
    out, _ = _track(side_video, capsys=capsys)
    flight = tracking.read_flight(out)
    result = tracking.fit(flight, free=["spin", "speed", "angle", "height", "t0"])
    assert result.converged and result.identifiable
    spin, err = result.value("spin"), result.stderr("spin")
    print(f"track -> fit: spin {spin:.1f} +- {err:.1f} rpm (true {SPIN:g}), rms {result.rms:.4f} m")
    assert 0 < err < 50
    assert abs(spin - SPIN) < 3 * err
    assert result.value("speed") == pytest.approx(LAUNCH["speed"], abs=4 * result.stderr("speed"))
    assert result.value("angle") == pytest.approx(LAUNCH["angle"], abs=4 * result.stderr("angle"))


def test_preview_png_shows_the_frame(side_video, tmp_path, capsys):
    png = str(tmp_path / "preview.png")
    _track(side_video, "--preview", png, out=str(tmp_path / "p.csv"), capsys=capsys)
    image = cv2.imread(png)
    assert image is not None
    assert image.shape[1] >= 320 and image.shape[1] % 320 == 0
    assert image.shape[0] * 320 == image.shape[1] * 240
    # The track is drawn in green: many pixels are strongly green now.
    g = (image[:, :, 1] > 180) & (image[:, :, 0] < 60) & (image[:, :, 2] < 60)
    assert g.sum() > 200


def test_outlier_frames_are_rejected(tmp_path, capsys):
    """A second, brighter ball flashes up for single frames far from the flight: the detector
    may take it, and the local-parabola test must then drop it."""
    r = _flight()
    cal = ScaleCalibration(p1=(10, 220), p2=(270, 220), distance=20.0)
    times = np.arange(100) / FPS
    centre = syn.trajectory_pixels(r.t, r.x, r.z, cal)
    glitch = {40: (160.0, 60.0), 41: (170.0, 70.0), 75: (60.0, 40.0)}

    def with_glitches(ts):
        p = centre(ts)
        for f, where in glitch.items():
            hit = np.abs(np.atleast_1d(ts) * FPS - f) < 0.5
            p[hit] = where
        return p

    path = str(tmp_path / "glitch.avi")
    syn.render_video(path, times, with_glitches, 4.0, syn.spinning(SPIN), syn.court_background(320, 240), FPS,
                     exposure=1 / 500, noise=3.0, seed=5)
    out = str(tmp_path / "glitch.csv")
    assert main(["track", path, "--scale", SCALE, "--fps", str(FPS), "-o", out, "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["rejected"] == len(glitch)
    from spinflight import tracking

    frames = set(np.rint(tracking.read_flight(out).t * FPS).astype(int))
    assert frames == set(range(100)) - set(glitch)


def test_homography_camera_at_an_angle(tmp_path, capsys):
    """A camera not square to the flight plane: perspective from four court points."""
    r = _flight()
    # World corners of a 20 m x 6 m region of the flight plane and where a tilted camera sees them.
    world = np.array([[0.0, 0.0], [20.0, 0.0], [20.0, 6.0], [0.0, 6.0]])
    pixels = np.array([[12.0, 226.0], [300.0, 205.0], [296.0, 95.0], [18.0, 40.0]])
    cal = HomographyCalibration(pixels, world)
    times = np.arange(150) / FPS
    centre = syn.trajectory_pixels(r.t, r.x, r.z, cal)
    path = str(tmp_path / "tilted.avi")
    radius = lambda ts: 4.0 * cal.pixels_per_metre(centre(ts)) / 13.0  # noqa: E731 (nearer is bigger)
    syn.render_video(path, times, centre, radius, syn.spinning(SPIN), syn.court_background(320, 240), FPS,
                     exposure=1 / 500, noise=3.0, seed=9)
    out = str(tmp_path / "tilted.csv")
    args = ["track", path, "--fps", str(FPS), "-o", out, "--json"]
    for (u, v), (x, z) in zip(pixels, world):
        args += ["--homography", f"{u},{v},{x},{z}"]
    assert main(args) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["calibration"]["kind"] == "homography"
    from spinflight import tracking

    flight = tracking.read_flight(out)
    truth_world = np.column_stack([np.interp(flight.t, r.t, r.x), np.interp(flight.t, r.t, r.z)])
    measured_px = cal.world_to_pixel(np.column_stack([flight.x, flight.z]))
    err_px = np.hypot(*(measured_px - centre(flight.t)).T)
    err_m = np.hypot(flight.x - truth_world[:, 0], flight.z - truth_world[:, 1])
    err_local_px = err_m * cal.pixels_per_metre(centre(flight.t))
    rms = math.sqrt(float(np.mean(err_local_px**2)))
    print(f"tilted camera: {math.sqrt(float(np.mean(err_px**2))):.4f} px RMS in the image, "
          f"{rms:.4f} px RMS (world error x local scale), {1000 * err_m.max():.2f} mm max")
    assert rms < 0.5
    assert len(flight) == 150


def _run_error(argv, capsys):
    code = main(argv)
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert "\n" not in err and "Traceback" not in err
    return err


def test_clear_errors(side_video, tmp_path, capsys):
    missing = str(tmp_path / "nope.avi")
    assert "no such file" in _run_error(["track", missing, "--scale", SCALE], capsys)
    junk = tmp_path / "junk.avi"
    junk.write_text("this is not a video\n")
    assert "cannot be opened" in _run_error(["track", str(junk), "--scale", SCALE], capsys)
    assert "no calibration" in _run_error(["track", side_video["path"]], capsys)
    assert "0 px apart" in _run_error(["track", side_video["path"], "--scale", "5,5,5,5,2"], capsys)
    err = _run_error(["track", side_video["path"], "--homography", "0,0,0,0", "--homography", "10,0,1,0",
                      "--homography", "20,0,2,0", "--homography", "0,10,0,1"], capsys)
    assert "on one line" in err
    assert "fps = -3.0" in _run_error(["track", side_video["path"], "--scale", SCALE, "--fps", "-3",
                                        "-o", str(tmp_path / "x.csv")], capsys)


def test_no_ball_found(tmp_path, capsys):
    path = str(tmp_path / "empty.avi")
    syn.render_video(path, np.arange(20) / FPS, lambda ts: np.zeros((len(np.atleast_1d(ts)), 2)), 4.0,
                     syn.spinning(0), syn.court_background(320, 240), FPS, hidden=range(20))
    err = _run_error(["track", path, "--scale", SCALE, "-o", str(tmp_path / "e.csv")], capsys)
    assert "no ball found in 20 frames" in err


def test_without_opencv_the_cli_says_how_to_install(monkeypatch, capsys, tmp_path):
    import sys

    monkeypatch.setitem(sys.modules, "cv2", None)  # makes "import cv2" raise ImportError
    err = _run_error(["track", str(tmp_path / "a.avi"), "--scale", SCALE], capsys)
    assert 'pip install "spinflight[video]"' in err


def test_import_spinflight_does_not_load_opencv():
    import subprocess
    import sys

    code = "import sys, spinflight, spinflight.video, spinflight.cli; assert 'cv2' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True, env={**os.environ})
