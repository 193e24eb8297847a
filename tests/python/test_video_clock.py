"""Frames the camera dropped without leaving a copy, under an even clock (``--fps``).

Unit level: :func:`spinflight.video.clock.find_jumps` on a closed-form flight (a parabola with a
linear-drag term, sampled at 240 fps with Gaussian noise) with whole and fractional clock jumps.
Clip level: :func:`spinflight.video.scene.toss_video` rendered at the times of 30 fps frames
with some left out and written as an even 30 fps clip; the truth is each written frame's time.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from spinflight.video.clock import find_jumps

FPS = 240.0


def flight(t: np.ndarray) -> np.ndarray:
    """Pixels of a ball launched at (9, -6) m/s in a 300 px/m view, with drag k = 0.3 /s:
    x = x0 + v/k (1 - e^-kt), z the same with gravity's terminal drift."""
    k, g = 0.3, 9.81
    x = 40 + 300 * 9.0 / k * (1 - np.exp(-k * t))
    vz, vt = 6.0, g / k
    z = 300 * ((vz + vt) / k * (1 - np.exp(-k * t)) - vt * t)
    return np.column_stack([x, 400 - z])


@pytest.mark.parametrize("seed", range(6))
def test_whole_frame_drops_are_found_where_they_are(seed):
    rng = np.random.default_rng(seed)
    n, noise = 90, 0.3
    drops = int(rng.integers(1, 4))
    at = int(rng.integers(8, n - 8))
    true_t = np.arange(n) / FPS
    true_t[at:] += drops / FPS  # the camera skipped ``drops`` frames before sample ``at``
    p = flight(true_t) + rng.normal(0.0, noise, (n, 2))
    found = find_jumps(np.arange(n) / FPS, p, 1.0 / FPS, noise)
    assert len(found) == 1
    assert found[0].at == at and found[0].frames == drops and math.isclose(found[0].shift, drops / FPS)
    assert found[0].rms_after < 1.5 * noise * math.sqrt(2) < found[0].rms_before


def test_two_separate_drops():
    rng = np.random.default_rng(11)
    n, noise = 120, 0.3
    true_t = np.arange(n) / FPS
    true_t[30:] += 1 / FPS
    true_t[75:] += 2 / FPS
    p = flight(true_t) + rng.normal(0.0, noise, (n, 2))
    found = find_jumps(np.arange(n) / FPS, p, 1.0 / FPS, noise)
    assert sorted((j.at, j.frames) for j in found) == [(30, 1), (75, 2)]


def test_a_fraction_of_a_frame_is_reported_not_corrected():
    # An uneven clock read as even (a variable frame rate under --fps): a jump of 0.5 frame.
    rng = np.random.default_rng(5)
    n, noise = 90, 0.3
    true_t = np.arange(n) / FPS
    true_t[40:] += 0.5 / FPS
    p = flight(true_t) + rng.normal(0.0, noise, (n, 2))
    found = find_jumps(np.arange(n) / FPS, p, 1.0 / FPS, noise)
    assert len(found) == 1 and found[0].frames == 0 and found[0].at == 40
    assert abs(found[0].shift * FPS - 0.5) < 0.05


def test_no_jump_in_a_smooth_flight():
    # 40 noise draws, some with outliers and a hand phase: never a jump.
    for seed in range(40):
        rng = np.random.default_rng(100 + seed)
        n = int(rng.integers(14, 150))
        t = np.arange(n) / FPS
        p = flight(t) + rng.normal(0.0, 0.4, (n, 2))
        if seed % 2:
            p[rng.integers(0, n, 2)] += rng.normal(0.0, 15.0, (2, 2))  # two wild centres
        if seed % 3 == 0:
            p[:4] = p[4] + np.outer(np.arange(-4, 0), [2.0, 1.0])  # the ball still in the hand
        assert find_jumps(t, p, 1.0 / FPS, 0.4) == [], seed


cv2 = pytest.importorskip("cv2")

from spinflight.cli import main  # noqa: E402
from spinflight.video import scene  # noqa: E402


@pytest.mark.parametrize("drops", [(22,), (25, 26)])
def test_dropped_frames_in_a_clip(tmp_path, capsys, drops):
    path = str(tmp_path / "drop.avi")
    n = 44
    kept = np.array([i for i in range(n + len(drops)) if i not in drops])
    truth = scene.toss_video(path, frame_times=kept / 30.0)  # written as an even 30 fps clip
    out = tmp_path / "t.csv"
    scale = ",".join(f"{v:g}" for v in truth["scale"])
    assert main(["track", path, "--fps", "30", "--scale", scale, "-o", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    data = np.genfromtxt(out, delimiter=",", comments="#")
    data = data[np.isfinite(data[:, 0])]
    # Every tracked time is the frame's true time (the clock moved on from the gap).
    frames = np.arange(summary["first_tracked_frame"], summary["last_tracked_frame"] + 1)
    tracked = [f for f in frames if f not in {e for r in summary["empty_frames"] for e in range(r[0], r[1] + 1)}]
    assert len(tracked) == len(data) >= 18
    assert np.max(np.abs(data[:, 0] - truth["t_centre"][tracked])) < 1e-9
    gap = drops[0]  # the first frame after the gap, in the written clip
    assert [(j["frame"], j["dropped_frames"], j["corrected"]) for j in summary["clock_jumps"]] == [(gap, len(drops), True)]
    assert any(f"{len(drops)} frame{'s' if len(drops) > 1 else ''} dropped before frame {gap}" in w for w in summary["warnings"])
    assert main(["fit", str(out), "--free", "speed,angle,height,t0,gravity", "--spin", "0",
                 "--diameter", "0.04", "--mass", "0.04", "--json"]) == 0
    g = json.loads(capsys.readouterr().out)["parameters"]["gravity"]
    assert abs(g["value"] - 9.81) < max(3 * g["stderr"], 0.002 * 9.81)


def test_no_drop_in_an_even_clip(tmp_path, capsys):
    path = str(tmp_path / "even.avi")
    truth = scene.toss_video(path)
    scale = ",".join(f"{v:g}" for v in truth["scale"])
    assert main(["track", path, "--fps", "30", "--scale", scale, "-o", str(tmp_path / "t.csv"), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["clock_jumps"] == [] and not any("dropped" in w for w in summary["warnings"])
    # Nor is this progressive clip taken for interlaced (its ball is not combed).
    assert not summary["interlaced"] and summary["fields"] is None and not any("interlaced" in w for w in summary["warnings"])
