"""``spinflight track`` on what a phone's sensor does to a clip: rolling shutter and mains flicker.

A phone's CMOS sensor reads its rows one after another (a rolling shutter, 10-30 ms from the
top row to the bottom one), so the ball's centre in a frame was exposed at the time of its own
row, not at the frame's time. Lamps on alternating current ripple at twice the mains
frequency; each row sees another phase of the ripple, so bright and dark bands lie across the
frame and roll from frame to frame.

The clips are :func:`spinflight.video.scene.toss_video` (a white 40 mm ball tossed in front of
a flickering metre stick, 30 fps, 640 x 480) rendered row by row at each row's time and lit by
the ripple integrated over each row's exposure. The truth is the model flight at the time of
the row holding the ball's centre (``t_centre``). Scored: the track's times against those
times, the centres against the truth, and g from ``spinflight fit`` with gravity free.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

from spinflight.cli import main  # noqa: E402
from spinflight.video import light, scene  # noqa: E402
from spinflight.video.track import row_time  # noqa: E402

READOUT = 0.030  # s, top row to bottom row: a phone at 30 fps


def _render(tmp_path_factory, name, **conditions):
    path = str(tmp_path_factory.mktemp(name) / f"{name}.{'mp4' if conditions.get('codec') == 'mp4v' else 'avi'}")
    return path, scene.toss_video(path, **conditions)


def _track(path, truth, tmp_path, capsys, *extra):
    out, frames = tmp_path / "track.csv", tmp_path / "frames.csv"
    scale = ",".join(f"{v:g}" for v in truth["scale"])
    assert main(["track", path, "--fps", "30", "--scale", scale, "-o", str(out), "--frames", str(frames), *extra]) == 0
    said = capsys.readouterr().out
    rows = np.genfromtxt(frames, delimiter=",", names=True, dtype=None, encoding=None)
    ball = rows["status"] == "ball"
    idx = rows["frame"][ball]
    err = np.hypot(rows["u_px"][ball] - truth["pixel"][idx, 0], rows["v_px"][ball] - truth["pixel"][idx, 1])
    track = np.genfromtxt(out, delimiter=",", comments="#")
    track = track[np.isfinite(track[:, 0])]  # the column names
    assert main(["fit", str(out), "--free", "speed,angle,height,t0,gravity", "--spin", "0",
                 "--diameter", "0.04", "--mass", "0.04", "--json"]) == 0
    g = json.loads(capsys.readouterr().out)["parameters"]["gravity"]
    free = truth["visible"][idx]
    return {"frames": idx, "err": err, "t": track[:, 0], "found": int(free.sum()), "visible": int(truth["visible"].sum()),
            "g": g["value"], "g_err": g["stderr"], "said": said}


@pytest.fixture(scope="module")
def rolling(tmp_path_factory):
    return _render(tmp_path_factory, "rolling", readout=READOUT)


def test_rolling_shutter_times_are_the_rows_times(rolling, tmp_path, capsys):
    path, truth = rolling
    plain = _track(path, truth, tmp_path, capsys)
    fixed = _track(path, truth, tmp_path, capsys, "--rolling-shutter", f"{READOUT:g}")
    for s in (plain, fixed):
        assert s["found"] == s["visible"] == 20 and float(np.max(s["err"])) < 2.0
    # The track's times against the times the ball's rows were exposed.
    assert len(plain["t"]) == len(plain["frames"]) and len(fixed["t"]) == len(fixed["frames"])
    dt_plain = plain["t"] - truth["t_centre"][plain["frames"]]
    dt_fixed = fixed["t"] - truth["t_centre"][fixed["frames"]]
    # Without the correction the times are off by up to half the readout (the ball crosses
    # most of the frame's height); with it by the time of a centre's error in rows.
    assert float(np.max(np.abs(dt_plain))) > 0.3 * READOUT
    assert float(np.max(np.abs(dt_fixed))) < READOUT * 2.0 / 479
    # g: the uncorrected times bend the parabola; the corrected ones give 9.81 within 0.3 %.
    print(f"g plain {plain['g']:.4f} +- {plain['g_err']:.4f}, fixed {fixed['g']:.4f} +- {fixed['g_err']:.4f}")
    assert abs(plain["g"] - 9.81) > 0.005 * 9.81
    assert abs(fixed["g"] - 9.81) < max(3 * fixed["g_err"], 0.003 * 9.81)
    assert fixed["g_err"] < 0.3 * plain["g_err"]  # the flight fits the corrected times
    assert "rolling, readout 0.03 s along the rows" in fixed["said"]


def test_mains_flicker_bands_under_a_rolling_shutter(tmp_path_factory, tmp_path, capsys):
    # 100 Hz ripple of 50 % at 1/500 s exposure: bands of +-47 % run through every frame.
    path, truth = _render(tmp_path_factory, "bands", readout=READOUT, mains=0.5, exposure=1 / 500)
    s = _track(path, truth, tmp_path, capsys, "--rolling-shutter", f"{READOUT:g}")
    print({k: s[k] for k in ("found", "visible", "g", "g_err")}, float(np.sqrt(np.mean(s["err"] ** 2))))
    assert s["found"] == s["visible"] == 20
    assert float(np.max(s["err"])) < 2.0 and float(np.sqrt(np.mean(s["err"] ** 2))) < 0.6
    assert abs(s["g"] - 9.81) < max(3 * s["g_err"], 0.003 * 9.81)
    assert "banded light" in s["said"]


def test_mains_flicker_bands_through_mpeg4(tmp_path_factory, tmp_path, capsys):
    # The same bands through a real MPEG-4 Part 2 encoder (4:2:0 chroma, blocks, motion search).
    path, truth = _render(tmp_path_factory, "bands_mp4", readout=0.025, mains=0.5, exposure=1 / 500, codec="mp4v")
    s = _track(path, truth, tmp_path, capsys, "--rolling-shutter", "0.025")
    print({k: s[k] for k in ("found", "visible", "g", "g_err")}, float(np.sqrt(np.mean(s["err"] ** 2))))
    assert s["found"] >= 0.9 * s["visible"] and float(np.max(s["err"])) < 3.0
    assert abs(s["g"] - 9.81) < max(3 * s["g_err"], 0.01 * 9.81)


def _banded(shape, gain_rows=None, gain_cols=None, seed=0):
    rng = np.random.default_rng(seed)
    bg = rng.uniform(40, 220, shape).astype(np.uint8)
    f = bg.astype(float)
    if gain_rows is not None:
        f = f * gain_rows[:, None, None]
    if gain_cols is not None:
        f = f * gain_cols[None, :, None]
    return bg, np.clip(np.rint(f + rng.normal(0, 2, shape)), 0, 255).astype(np.uint8)


def test_light_profile_finds_bands_along_rows_or_columns():
    h, w = 240, 320
    rows = 1 + 0.15 * np.sin(2 * np.pi * np.arange(h) / 90 + 0.4)
    bg, f = _banded((h, w, 3), gain_rows=rows)
    got = light.banding(f, bg)
    assert got is not None and got[1] == 0 and float(np.max(np.abs(got[0] - rows))) < 0.01
    cols = np.where((np.arange(w) // 50) % 2 == 0, 0.8, 1.05)  # square bands (an LED's PWM), portrait phone
    bg, f = _banded((h, w, 3), gain_cols=cols)
    got = light.banding(f, bg)
    assert got is not None and got[1] == 1
    inner = np.abs(np.arange(w) % 50 - 25) < 20  # away from the steps
    assert float(np.max(np.abs(got[0] - cols)[inner])) < 0.01
    relit = light.relit(bg, *got).astype(float)
    assert float(np.median(np.abs(relit - f)[:, inner])) < 3.0


def test_uniform_light_a_stick_and_a_passer_by_are_not_bands():
    h, w = 240, 320
    bg, f = _banded((h, w, 3), gain_rows=np.full(h, 1.04))  # a global change: the gain's job
    assert light.banding(f, bg) is None
    f = f.copy()
    f[10:230, 100:108] = 250  # a bright stick standing in the scene
    f[40:240, 200:250] = 30  # a person walking by, a sixth of the width
    assert light.banding(f, bg) is None
    g = f.copy()
    g[60:240, 100:215] = 40  # a thrower close to the camera: three quarters of the height, a third of the width
    assert light.banding(g, bg) is None


def test_row_time():
    px = np.array([[0.0, 0.0], [100.0, 239.0], [50.0, 119.5]])
    assert np.allclose(row_time(px, 0.02, "rows", 320, 240, 30.0), [-0.01, 0.01, 0.0])
    assert np.allclose(row_time(px, -0.02, "columns", 101, 240, 30.0), [0.01, -0.01, 0.0])
    with pytest.raises(ValueError, match=r"rolling shutter = 0.05 s is not allowed: the readout must lie within \+-1/fps"):
        row_time(px, 0.05, "rows", 320, 240, 30.0)


@pytest.mark.parametrize("value, message", [
    ("0.05", "rolling shutter = 0.05 s is not allowed: the readout must lie within +-1/fps = +-0.03333 s"),
    ("0.01,diagonal", "the readout direction after the comma must be sensor, rows or columns"),
    ("nan", "is not a finite number"),
])
def test_rolling_shutter_bad_values(tmp_path_factory, capsys, value, message):
    path = str(tmp_path_factory.mktemp("bad") / "tiny.avi")
    w = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*"MJPG"), 30, (64, 48))
    for _ in range(3):
        w.write(np.zeros((48, 64, 3), np.uint8))
    w.release()
    try:
        rc = main(["track", path, "--fps", "30", "--scale", "0,0,10,0,1", "--rolling-shutter", value])
    except SystemExit as exc:  # argparse refuses what it cannot parse
        rc = exc.code
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


@pytest.mark.parametrize("codec", ["MJPG", "mp4v"])
def test_copied_frames_are_reported_and_left_out(tmp_path_factory, tmp_path, capsys, codec):
    # A phone (or an editor converting to a constant frame rate) fills a frame the camera did
    # not deliver with a copy of the one before: the ball in it is one frame late. MJPEG keeps
    # the copy bit for bit; MPEG-4 re-encodes it (a few levels of change in a few pixels).
    path, truth = _render(tmp_path_factory, f"copies_{codec}", repeat=(20, 27), codec=codec)
    s = _track(path, truth, tmp_path, capsys)
    rows = np.genfromtxt(tmp_path / "frames.csv", delimiter=",", names=True, dtype=None, encoding=None)
    assert rows["frame"][rows["status"] == "repeat"].tolist() == [20, 27]
    assert 20 not in s["frames"] and 27 not in s["frames"]
    assert s["found"] == s["visible"] == 18 and float(np.max(s["err"])) < 2.0
    assert abs(s["g"] - 9.81) < max(3 * s["g_err"], 0.003 * 9.81)
    assert "frames 20, 27 are copies of the frame before" in s["said"]


def test_copies_from_the_change_between_frames():
    from spinflight.video.track import copies

    rng = np.random.default_rng(2)
    change = np.concatenate([[np.nan], rng.uniform(1.0, 1.4, 30)])
    change[[7, 8, 19]] = [0.0, 0.12, 0.2]
    assert copies(change).tolist() == [7, 8, 19]
    # Even half the frames copies (a 30 fps clip doubled to 60): the usual change is a new frame's.
    doubled = np.concatenate([[np.nan], np.tile([1.2, 0.05], 15)])
    assert copies(doubled).tolist() == list(range(2, 31, 2))
    assert copies(np.array([np.nan, 0.0, 0.0, 0.0, 0.0])).size == 0  # a still scene: nothing to tell


def test_uneven_container_timestamps_are_told_apart():
    from spinflight.video.track import uneven_intervals

    even = np.arange(40) / 30.0 + 0.0005 * np.sin(np.arange(40))  # rounding of stored timestamps
    assert uneven_intervals(even) is None
    vfr = np.cumsum(np.r_[0.0, np.full(20, 1 / 30), np.full(19, 1 / 24)])  # a phone slowing in low light
    lo, hi = uneven_intervals(vfr)
    assert lo == pytest.approx(1 / 30) and hi == pytest.approx(1 / 24)
    assert uneven_intervals(np.full(10, np.nan)) is None  # no timestamps
    assert uneven_intervals(np.r_[0.0, 0.1, 0.05, 0.2]) is None  # not increasing: not used anyway


def test_shaken_camera_under_banded_light(tmp_path_factory, tmp_path, capsys):
    # A hand-held phone under mains-lit lamps: the bands roll from frame to frame while the
    # camera shakes. Lining the frames up on their bands instead of the scene left most of them
    # unsteadied (8 of 44) and the centres 3 px off; the motion is now judged on each frame with
    # its bands evened out.
    path, truth = _render(tmp_path_factory, "shaken_bands", shake=2.0, readout=READOUT, mains=0.3, exposure=1 / 500)
    s = _track(path, truth, tmp_path, capsys, "--rolling-shutter", f"{READOUT:g}")
    said = s["said"]
    lined = int(said.split("camera shake: ")[1].split(" of ")[0])
    rms = float(np.sqrt(np.mean(s["err"] ** 2)))
    print(f"shaken + bands: {s['found']}/{s['visible']} found, {rms:.2f} px RMS, lined up {lined}/44, "
          f"g {s['g']:.4f} +- {s['g_err']:.4f}")
    assert lined >= 40 and rms < 1.2 and float(np.max(s["err"])) < 2.5 and s["found"] >= 15
    assert abs(s["g"] - 9.81) < max(3 * s["g_err"], 0.003 * 9.81) and abs(s["g"] - 9.81) < 0.005 * 9.81


def _ripple_profiles(readout, ripple, fps, rows=480, frames=20, seed=0):
    """Each frame's light per row under a lamp rippling at ``ripple`` Hz, the rows read out over
    ``readout`` s: 1 + 0.3 sin(2 pi f (t + R (y / (rows - 1) - 1/2)) + 1), with 1 % noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(frames) / fps
    y = np.arange(rows)
    return [1.0 + 0.3 * np.sin(2 * np.pi * ripple * (tt + readout * (y / (rows - 1) - 0.5)) + 1.0)
            + rng.normal(0.0, 0.01, rows) for tt in t], t


@pytest.mark.parametrize("readout, ripple, fps", [(0.030, 100.0, 30.0), (-0.020, 100.0, 60.0), (0.012, 120.0, 29.97),
                                                  (0.008, 100.0, 240.0)])
def test_readout_from_the_bands(readout, ripple, fps):
    profiles, t = _ripple_profiles(readout, ripple, fps)
    est = light.estimate_readout(profiles, t, 0, fps)
    assert est.ripple_hz == ripple and est.axis == "rows"
    # The stated error is the fit's (over 20 noise draws the errors spread 0.8-1.4 times it).
    assert abs(est.readout - readout) < 4 * est.stderr
    assert est.stderr < 2e-3 * abs(readout)


def test_readout_from_bands_that_do_not_roll_is_refused():
    # 120 Hz at 60 fps: the bands stand still (2 cycles per frame), so neither the ripple nor
    # the direction can be told; too few frames are refused too.
    profiles, t = _ripple_profiles(0.02, 120.0, 60.0)
    with pytest.raises(ValueError, match="no single ripple explains"):
        light.estimate_readout(profiles, t, 0, 60.0)
    with pytest.raises(ValueError, match="only 3 frames show mains-flicker bands"):
        light.estimate_readout(profiles[:3], t[:3], 0, 60.0)


def test_rolling_shutter_auto_through_h264(tmp_path_factory, tmp_path, capsys):
    # The banded clip (30 ms readout, 100 Hz ripple of 50 %) through x264 at 1 Mbit/s, 4:2:0:
    # the readout measured from the bands, then each centre timed at its row as with the
    # readout given.
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    import subprocess

    src, truth = _render(tmp_path_factory, "bands_auto", readout=READOUT, mains=0.5, exposure=1 / 500)
    path = str(tmp_path / "bands.mp4")
    done = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y", "-i", src,
                           "-c:v", "libx264", "-b:v", "1000k", "-pix_fmt", "yuv420p", path], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    s = _track(path, truth, tmp_path, capsys, "--rolling-shutter", "auto")
    said = s["said"]
    line = said.split("warning     rolling shutter: ")[1].split("\n")[0]
    print(line)
    ms = float(line.split("readout ")[1].split(" +-")[0])
    assert abs(ms - 1e3 * READOUT) < 0.01 * 1e3 * READOUT
    assert s["found"] == s["visible"] == 20
    dt = s["t"] - truth["t_centre"][s["frames"]]
    assert float(np.max(np.abs(dt))) < READOUT * 3.0 / 479
    assert abs(s["g"] - 9.81) < max(3 * s["g_err"], 0.005 * 9.81)


def test_rolling_shutter_auto_without_bands_is_a_clear_error(rolling, tmp_path, capsys):
    path, truth = rolling  # steady light: no bands to measure
    scale = ",".join(f"{v:g}" for v in truth["scale"])
    assert main(["track", path, "--fps", "30", "--scale", scale, "-o", str(tmp_path / "t.csv"),
                 "--rolling-shutter", "auto"]) == 2
    err = capsys.readouterr().err
    assert "rolling shutter = auto: only 0 frames show mains-flicker bands" in err and "--rolling-shutter READOUT" in err
