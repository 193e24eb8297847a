"""A view that zooms during the clip (an optical zoom, or a phone moved along its axis).

The clip is :func:`spinflight.video.scene.toss_video` (a white ball tossed in front of a metre
stick, 640 x 480, 30 fps) zoomed about the image centre by a ramp from 1 to 1.05 over the clip,
then encoded by x264 (the static ffmpeg of the ``imageio-ffmpeg`` wheel) at 1 Mbit/s, 4:2:0.
The calibration holds for one zoom only, so the tracked flight scales with the view: the scale
is measured from the background's corners and the change reported; a steady clip is not.
"""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")
imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")

from spinflight.cli import main  # noqa: E402
from spinflight.video import scene  # noqa: E402
from spinflight.video.zoom import view_scales  # noqa: E402


def _zoomed(cv2, img, k):
    c = np.array([0.5 * (img.shape[1] - 1), 0.5 * (img.shape[0] - 1)])
    m = np.array([[k, 0.0, c[0] - k * c[0]], [0.0, k, c[1] - k * c[1]]])
    return cv2.warpAffine(img, m, (img.shape[1], img.shape[0]), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)


def test_view_scales_recovers_known_zooms():
    bg = np.clip(scene.textured_background(640, 480, seed=4), 0, 255).astype(np.uint8)
    ks = [1.0, 1.003, 1.01, 0.98, 1.05]
    rng = np.random.default_rng(0)
    frames = [np.clip(_zoomed(cv2, bg, k) + rng.normal(0, 2, bg.shape), 0, 255).astype(np.uint8) for k in ks]
    got = view_scales(cv2, bg, frames)
    assert np.all(np.abs(got - np.array(ks)) < 2e-4), got


@pytest.fixture(scope="module")
def clips(tmp_path_factory):
    d = tmp_path_factory.mktemp("zoom")
    src = str(d / "toss.avi")
    truth = scene.toss_video(src)
    frames = []
    cap = cv2.VideoCapture(src)
    while True:
        ok, f = cap.read()
        if not ok:
            break
        frames.append(f)
    cap.release()
    out = {}
    for name, ramp in (("steady", 0.0), ("zoom", 0.05)):
        raw = str(d / f"{name}.avi")
        w = cv2.VideoWriter(raw, cv2.VideoWriter_fourcc(*"FFV1"), 30.0, (640, 480))
        for i, f in enumerate(frames):
            w.write(_zoomed(cv2, f, 1.0 + ramp * i / (len(frames) - 1)) if ramp else f)
        w.release()
        path = str(d / f"{name}.mp4")
        done = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y", "-i", raw,
                               "-c:v", "libx264", "-b:v", "1000k", "-pix_fmt", "yuv420p", path], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        out[name] = path
    return out, truth, d


def _track(path, truth, d, capsys):
    scale = ",".join(f"{v:g}" for v in truth["scale"])
    out = str(d / "t.csv")
    assert main(["track", path, "--fps", "30", "--scale", scale, "-o", out, "--json"]) == 0
    warnings = json.loads(capsys.readouterr().out)["warnings"]
    assert main(["fit", out, "--free", "speed,angle,height,t0,gravity", "--spin", "0", "--diameter", "0.04",
                 "--mass", "0.04", "--json"]) == 0
    g = json.loads(capsys.readouterr().out)["parameters"]["gravity"]
    return warnings, g["value"], g["stderr"]


def test_a_zooming_view_is_reported(clips, capsys):
    paths, truth, d = clips
    warnings, g, g_err = _track(paths["zoom"], truth, d, capsys)
    said = [w for w in warnings if w.startswith("the view zooms")]
    print(said, f"g {g:.4f} +- {g_err:.4f}")
    assert len(said) == 1
    # The ramp from 1 to 1.05 is measured against the median background (mid-zoom) from 15
    # frames that include the first and the last: their ratio is the ramp's.
    lo, hi = (float(x) for x in said[0].split("over the clip (")[1].split(" of the")[0].split(" to "))
    assert abs(hi / lo - 1.05) < 0.002
    # What the warning is for: the zoom scales the flight (g 2-3 % high), far beyond its stated error.
    assert g - 9.81 > 0.015 * 9.81 and g - 9.81 > 10 * g_err


def test_a_steady_view_is_not_taken_for_a_zoom(clips, capsys):
    paths, truth, d = clips
    warnings, g, g_err = _track(paths["steady"], truth, d, capsys)
    assert not any(w.startswith("the view zooms") for w in warnings)
    assert abs(g - 9.81) < max(3 * g_err, 0.005 * 9.81)


def test_a_wrong_frame_rate_is_named(clips, capsys):
    # The 30 fps clip read as 240 fps (as a slow-motion clip's capture rate given to a normal
    # one, or the other way round): the ball falls at 64 g. Accelerations scale with the
    # square of the rate, so the warning names the rate that makes it fall at g.
    paths, truth, d = clips
    scale = ",".join(f"{v:g}" for v in truth["scale"])
    assert main(["track", paths["steady"], "--fps", "240", "--scale", scale, "-o", str(d / "f.csv"), "--json"]) == 0
    said = [w for w in json.loads(capsys.readouterr().out)["warnings"] if "does not fall as a ball" in w]
    assert len(said) == 1
    rate = float(said[0].split("about ")[1].split(" fps would make it fall at g")[0])
    assert abs(rate - 30.0) < 0.3
