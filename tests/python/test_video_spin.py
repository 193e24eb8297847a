"""``spinflight spin`` on synthetic videos of a marked ball turning at a known rate.

The ball recedes from the camera on the line of flight (its image shrinks and drifts), turns at
a known rpm, is motion-blurred over the exposure (rotation included) and carries sensor noise.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

from spinflight.cli import main  # noqa: E402
from spinflight.video import synthetic as syn  # noqa: E402
from spinflight.video.spin import alias_rates, measure_spin, rotation_rate  # noqa: E402


def _video(tmp_path, name, rpm, fps=240.0, axis=(0.0, 0.0, 1.0), marker=(0.75, 0.0, 0.66), **kw):
    path = str(tmp_path / name)
    syn.spin_video(path, rpm, fps=fps, frames=kw.pop("frames", 100), axis=axis, radius=(30.0, 24.0),
                   marker=marker, noise=3.0, **kw)
    return path


def _spin_json(argv, capsys):
    assert main(["spin", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("rpm", [3000.0, -1700.0])
def test_rate_about_the_line_of_sight_within_two_percent(tmp_path, capsys, rpm):
    path = _video(tmp_path, "view.avi", rpm, hidden=(20, 21, 22))
    s = _spin_json([path, "--fps", "240"], capsys)
    rel = (s["rpm"] - rpm) / abs(rpm)
    print(f"view axis {rpm:+.0f} rpm: measured {s['rpm']:+.2f} +- {s['rpm_stderr']:.2f} rpm ({100 * rel:+.4f} %)")
    assert abs(rel) < 0.02
    assert abs(s["rpm"] - rpm) < 5 * s["rpm_stderr"] + 1e-3 * abs(rpm)
    assert s["sense"] == ("counterclockwise as seen in the video" if rpm > 0 else "opposite: counterclockwise as seen in the video")
    assert s["marker_frames"] == 97 and s["ball_frames"] == 97
    assert s["warnings"] == []
    assert s["aliases_rpm"] == pytest.approx([s["rpm"] - 28800, s["rpm"] - 14400, s["rpm"] + 14400, s["rpm"] + 28800])


def test_topspin_seen_from_behind_marker_visible_half_the_time(tmp_path, capsys):
    """Spin axis horizontal in the image: the marker passes the visible face and hides behind."""
    rpm = 2400.0
    path = _video(tmp_path, "top.avi", rpm, axis=(1.0, 0.0, 0.0), marker=(0.0, 0.0, 1.0), frames=120)
    s = _spin_json([path, "--fps", "240", "--axis", "horizontal"], capsys)
    rel = (s["rpm"] - rpm) / rpm
    print(f"horizontal axis {rpm:.0f} rpm: measured {s['rpm']:.2f} +- {s['rpm_stderr']:.2f} rpm ({100 * rel:+.3f} %), "
          f"{s['used_frames']} of {s['frames']} frames")
    assert abs(rel) < 0.02
    assert s["positive"] == "top of the ball moving towards the camera"
    # About half of each turn is hidden, plus the strip near the limb that is not used.
    assert 0.25 * s["frames"] < s["used_frames"] < 0.6 * s["frames"]


def test_aliasing_is_warned_with_the_indistinguishable_rates(tmp_path, capsys):
    # 3000 rpm at 120 fps is 0.417 turns per frame; 3000 - 7200 = -4200 rpm looks the same.
    path = _video(tmp_path, "alias.avi", 3000.0, fps=120.0, frames=60)
    s = _spin_json([path, "--fps", "120"], capsys)
    assert s["rpm"] == pytest.approx(3000.0, rel=0.02)
    assert s["turns_per_frame"] == pytest.approx(3000 / 60 / 120, rel=0.02)
    assert s["nyquist_rpm"] == 3600.0
    text = " ".join(s["warnings"])
    assert "half turn" in text and "-4200" in text and "10200" in text
    assert "k*7200" in text
    # The text output says it too.
    assert main(["spin", path, "--fps", "120"]) == 0
    out = capsys.readouterr().out
    assert out.count("warning") == 2 and "-4200" in out


def test_no_alias_warning_for_a_slow_ball_on_a_fast_camera(tmp_path, capsys):
    path = _video(tmp_path, "slow.avi", 900.0, fps=240.0, frames=60)
    s = _spin_json([path, "--fps", "240", "--max-rpm", "6000"], capsys)
    assert s["warnings"] == []
    # Slowing the camera in the analysis (30 fps claimed) makes rates above 900 rpm alias.
    s = _spin_json([path, "--fps", "30", "--max-rpm", "6000"], capsys)
    assert any("k*1800" in w for w in s["warnings"])


def test_rotation_rate_bridges_gaps_and_rejects_a_wrong_marker():
    fps = 240.0
    omega = 2 * math.pi * 2000 / 60  # 0.139 turns per frame
    frames = np.array([f for f in range(80) if not (30 <= f < 36)])
    t = frames / fps
    rng = np.random.default_rng(2)
    wrapped = np.angle(np.exp(1j * (0.3 + omega * t + rng.normal(0, 0.01, len(t)))))
    wrapped[50] = wrapped[50] + 2.0  # a seam mistaken for the marker
    w, se, unwrapped, keep, rms = rotation_rate(t, wrapped, frames)
    assert not keep[50] and keep.sum() == len(t) - 1
    # Independent: least squares of the true unwrapped angles without the bad point.
    true = 0.3 + omega * t
    good = np.arange(len(t)) != 50
    slope = np.polyfit(t[good], unwrapped[good], 1)[0]
    assert w == pytest.approx(slope, rel=1e-12)
    np.testing.assert_allclose(unwrapped[good] - true[good], np.round((unwrapped[good] - true[good]) / (2 * math.pi)) * 2 * math.pi, atol=0.05)
    assert abs(w - omega) < 4 * se
    assert 0.005 < rms < 0.02


def test_alias_rates_by_hand():
    near, plausible = alias_rates(3000.0, 120.0, 6000.0)
    assert near == [3000 - 14400, 3000 - 7200, 3000 + 7200, 3000 + 14400]
    assert plausible == [-4200.0]
    assert alias_rates(1000.0, 240.0, 6000.0)[1] == []


def test_spin_errors(tmp_path, capsys):
    path = _video(tmp_path, "nomark.avi", 1000.0, frames=20, marker=(0.0, 0.0, -1.0))  # marker always behind
    assert main(["spin", path, "--fps", "240"]) == 2
    err = capsys.readouterr().err
    assert "marker (dark) is seen in only 0 of 20 frames" in err
    assert main(["spin", path, "--marker", "200,10"]) == 2
    assert "0..180" in capsys.readouterr().err


def test_spin_function_and_csv_plot(tmp_path, capsys):
    path = _video(tmp_path, "fn.avi", 1500.0, frames=60)
    r = measure_spin(path, fps=240.0, progress=False)
    assert r.rpm == pytest.approx(1500.0, rel=0.02)
    csv_path, png = str(tmp_path / "a.csv"), str(tmp_path / "a.png")
    assert main(["spin", path, "--fps", "240", "--csv", csv_path, "--plot", png]) == 0
    capsys.readouterr()
    data = np.loadtxt(csv_path, delimiter=",", skiprows=1)
    assert data.shape == (60, 3)
    slope = np.polyfit(data[:, 1], np.radians(data[:, 2]), 1)[0] * 60 / (2 * math.pi)
    assert slope == pytest.approx(r.rpm, rel=1e-6)
    assert cv2.imread(png) is not None
