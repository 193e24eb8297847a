"""``spinflight track`` on a groundstroke filmed from the stands, with other things that move.

The clip is :func:`spinflight.video.scene.court_video`: a tennis ball (2.7 px in radius, an
8 px streak at 1/250 s, optic yellow on a pale sky: hardly any contrast in brightness, the ball
shows in the colour that 4:2:0 chroma halves) hit at 24 m/s with 2000 rpm topspin, the racket
swinging through, 60 fps, 960 x 540. Behind the flight: a ball bounced on the spot and one
rolling along the court, both 1.6 times as far from the camera as the flight's plane, the
ball's shadow on the court and a person in a yellow shirt walking by. Rendered losslessly and
encoded by x264 (the static ffmpeg of the ``imageio-ffmpeg`` wheel, a test dependency) at
1.5 Mbit/s with a keyframe every 30 frames, as a phone's clip re-encoded for sharing. The
truth is the renderer's: the ball's centre at mid-exposure in every frame, and the flight's
launch.
"""

from __future__ import annotations

import json
import math
import subprocess

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")
imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")

from spinflight import simulate  # noqa: E402
from spinflight.cli import main  # noqa: E402
from spinflight.video import scene  # noqa: E402
from spinflight.video.calibration import scale_calibration  # noqa: E402
from spinflight.video.track import flight_check  # noqa: E402


def _x264(src: str, out: str, bitrate: str = "1500k") -> None:
    done = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y", "-i", src,
                           "-c:v", "libx264", "-b:v", bitrate, "-bf", "3", "-g", "30", "-pix_fmt", "yuv420p", out],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


@pytest.fixture(scope="module")
def crowded(tmp_path_factory):
    d = tmp_path_factory.mktemp("court")
    src = str(d / "court.avi")
    truth = scene.court_video(src, other_ball="both", shadow=True, person=True)
    out = str(d / "court.mp4")
    _x264(src, out)
    return out, truth, d


def _track(path, truth, d, capsys, *extra):
    out, frames = d / "track.csv", d / "frames.csv"
    scale = ",".join(f"{v:g}" for v in truth["scale"])
    assert main(["track", path, "--fps", "60", "--scale", scale, "-o", str(out), "--frames", str(frames), "--json",
                 *extra]) == 0
    summary = json.loads(capsys.readouterr().out)
    rows = np.genfromtxt(frames, delimiter=",", names=True, dtype=None, encoding=None)
    ball = rows["status"] == "ball"
    idx = rows["frame"][ball]
    err = np.hypot(rows["u_px"][ball] - truth["pixel"][idx, 0], rows["v_px"][ball] - truth["pixel"][idx, 1])
    return summary, idx, err, out


def test_balls_behind_the_flight_are_passed_over(crowded, capsys):
    # Before, the ball bounced behind the flight was taken (round and slow, it scores higher
    # than the streaked flight) and fitted as a flight at 89.5 deg; the rolling one too. Now
    # each ball-like track is checked against gravity in the calibrated plane: the rolling ball
    # does not fall, the bounced one falls at 6.1 m/s^2 in the plane's metres at 2 m/s, which
    # no air force on a ball explains.
    path, truth, d = crowded
    summary, idx, err, out = _track(path, truth, d, capsys)
    assert int(truth["visible"].sum()) == 30
    assert len(idx) >= 27 and float(err.max()) < 3.0 and math.sqrt(float(np.mean(err**2))) < 1.2
    passed = [w for w in summary["warnings"] if "passed over" in w]
    where = [tuple(float(c) for c in m.split(")")[0].split(",")) for w in passed for m in w.split("near (")[1:]]
    # The bounced ball stands at u = 640; the rolling one runs along v = 418.
    assert any(abs(u - 640.0) < 3 for u, _ in where) and any(abs(v - 418.0) < 3 for _, v in where)
    assert not any("does not fall" in w and "passed over" not in w for w in summary["warnings"])
    # The launch from the tracked flight: the fit's model is the renderer's own, so what is
    # left is the tracking (through the chroma a 2.7 px yellow ball keeps after x264 at 1.5
    # Mbit/s, whose errors near the hit, where the swinging racket takes the bits, reach 2 px).
    with capsys.disabled():
        print(f"{len(idx)} frames, rms {math.sqrt(float(np.mean(err**2))):.3f} px, max {err.max():.3f} px")
    capsys.readouterr()
    assert main(["fit", str(out), "--free", "speed,angle,spin,height,t0", "--json"]) == 0
    fit = json.loads(capsys.readouterr().out)["parameters"]
    print({k: (round(fit[k]["value"], 4), round(fit[k]["stderr"], 4)) for k in ("speed", "angle", "spin", "height")})
    assert abs(fit["speed"]["value"] - 24.0) < 0.015 * 24.0
    assert abs(fit["angle"]["value"] - 8.0) < 0.8


def _pixels(world, cal):
    return cal.world_to_pixel(np.asarray(world, dtype=float))


def test_flight_check_tells_a_flight_from_other_motion():
    cal = scale_calibration(list(scene.COURT_SCALE))  # 80 px per m
    rng = np.random.default_rng(2)
    t = np.arange(30) / 60.0
    noise = lambda n: rng.normal(0.0, 0.3, (n, 2))  # noqa: E731  (px)
    # A tennis ball hit hard with topspin: drag and lift pull it 1.6 g off gravity at 24 m/s.
    f = simulate("paper", output_step=1e-4, speed=24.0, angle=8.0, spin=2000.0, height=1.0, max_time=2.0)
    world = np.column_stack([np.interp(t, f.t, f.x), np.interp(t, f.t, f.z)])
    check = flight_check(t, _pixels(world, cal) + noise(30), cal)
    assert check.plausible and check.off > 4.0
    # A slow toss, falling at g: within the calibration's slack of it.
    toss = np.column_stack([0.5 * t, 1.0 + 3.0 * t - 0.5 * 9.81 * t * t])
    assert flight_check(t, _pixels(toss, cal) + noise(30), cal).plausible
    # The same toss with the scale taken in a plane 8 % nearer the camera: still a flight.
    assert flight_check(t, _pixels(toss, cal) * 1.08 + noise(30), cal).plausible
    # Rolling along the court at 1.4 m/s: no fall.
    roll = np.column_stack([9.0 - 1.4 * t, np.zeros_like(t)])
    c = flight_check(t, _pixels(roll, cal) + noise(30), cal)
    assert not c.plausible and abs(c.off - 9.81) < 0.5
    # A ball bounced 1.6 times as far away: in the flight plane's metres it rises at 2.6 m/s
    # and falls at 9.81 / 1.6 m/s^2.
    hop = np.column_stack([7.0 + 0.0 * t, 0.5 + (4.2 * t - 0.5 * 9.81 * t * t) / 1.6])
    c = flight_check(t, _pixels(hop, cal) + noise(30), cal)
    assert not c.plausible and abs(c.off - 9.81 * (1 - 1 / 1.6)) < 0.5
    assert flight_check(t[:5], _pixels(toss[:5], cal), cal) is None  # too few to judge
