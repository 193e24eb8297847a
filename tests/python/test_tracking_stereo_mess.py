"""A 3D table as it comes out of real stereo triangulation, all of its faults in one take.

The ball (the `paper` ball's equations with top and side spin, solved by scipy DOP853 in
reference_3d.py) is served, lands on a table at z = 0.78 m (the ball's centre; contact located by
scipy's event, velocity turned by a restitution and friction chosen here) and flies on. Sampled
at 120 frames/s with 2 mm of noise per axis, the table then gets what triangulation writes:
NaN rows (the ball seen by one camera only), frames missing altogether, a second blob
triangulated on one frame (two rows with one time), two rows written out of order, a single
frame where the matcher paired the wrong blobs (a jump of 0.4 m), and three frames where the
tracker followed the other ball lying on the table. The reader, the segmentation and the outlier
step must between them find the free flight before the bounce and say what they left out.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from reference_3d import launch_state, rhs
from spinflight.cli import main
from spinflight.tracking import fit, read_flight
from spinflight.tracking.outliers import drop_outliers
from spinflight.tracking.segments import select

RATE = 120.0
SPIN_RPM = np.array([0.0, 2000.0, 300.0])
SPEED, ANGLE, AZIMUTH, HEIGHT = 9.0, 14.0, 5.0, 0.95
TABLE_Z = 0.78  # the ball's centre at contact
NOISE = 0.002
NAN_ROWS = (9, 10, 31)
MISSING = (14, 15)
JUMP = 20  # wrong pairing: the point lands 0.4 m off
SWAP = (40, 41, 42)  # on the other ball, at rest on the table
OTHER_BALL = np.array([2.5, 1.2, 0.80])
SECOND_BLOB = 25  # a second row at this frame's time
OUT_OF_ORDER = 50  # this row and the next written swapped


def _flight():
    f = rhs(SPIN_RPM * 2 * math.pi / 60)

    def contact(t, y):
        return y[2] - TABLE_Z
    contact.terminal, contact.direction = True, -1
    one = solve_ivp(f, (0.0, 2.0), launch_state(SPEED, ANGLE, AZIMUTH, HEIGHT), method="DOP853",
                    rtol=1e-12, atol=1e-12, events=contact, dense_output=True)
    t_bounce = float(one.t_events[0][0])
    after = one.y_events[0][0].copy()
    after[5] *= -0.9  # restitution
    after[3:5] *= 0.8  # friction on the table
    two = solve_ivp(f, (t_bounce, t_bounce + 0.5), after, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    t = np.arange(0.0, t_bounce + 0.4, 1.0 / RATE)
    p = np.array([one.sol(s)[:3] if s <= t_bounce else two.sol(s)[:3] for s in t])
    return t, p, t_bounce


T, P, T_BOUNCE = _flight()
NOISY = P + np.random.default_rng(20261216).normal(0.0, NOISE, P.shape)


def _table(tmp_path):
    rows = []
    for k, (t, p) in enumerate(zip(T, NOISY)):
        if k in MISSING:
            continue
        if k in NAN_ROWS:
            rows.append(f"{t:.6f},NaN,NaN,NaN")
            continue
        q = p + np.array([0.0, 0.35, -0.2]) if k == JUMP else OTHER_BALL if k in SWAP else p
        rows.append(f"{t:.6f},{q[0]:.5f},{q[1]:.5f},{q[2]:.5f}")
        if k == SECOND_BLOB:
            rows.append(f"{t:.6f},{q[0] + 0.8:.5f},{q[1] - 0.4:.5f},{q[2] + 0.1:.5f}")
    i = next(j for j, r in enumerate(rows) if r.startswith(f"{T[OUT_OF_ORDER]:.6f},"))
    rows[i], rows[i + 1] = rows[i + 1], rows[i]
    path = tmp_path / "serve_cam12.csv"
    path.write_text("time (s),X (m),Y (m),Z (m)\n" + "\n".join(rows) + "\n")
    return path


def test_the_reader_resolves_the_second_blob_and_sorts_the_rows(tmp_path):
    f = read_flight(_table(tmp_path))
    assert f.skipped == len(NAN_ROWS)
    # every frame but the missing and NaN ones, once, in time order
    present = np.setdiff1d(np.arange(T.size), MISSING + NAN_ROWS)
    np.testing.assert_allclose(f.t, np.round(T[present], 6), rtol=0, atol=1e-12)
    k = int(np.flatnonzero(present == SECOND_BLOB)[0])
    np.testing.assert_allclose([f.x[k], f.y[k], f.z[k]], np.round(NOISY[SECOND_BLOB], 5), rtol=0, atol=1e-12)
    notes = " | ".join(f.notes)
    assert "1 time with more than one position" in notes and "kept the one nearest the track" in notes
    assert "2 rows were out of time order" in notes


def test_the_free_flight_before_the_bounce_is_found_and_the_bad_frames_left_out(tmp_path):
    f = read_flight(_table(tmp_path))
    (first,), seg = select(f)
    # one bounce, on the frame nearest the contact (the contact point belongs to neither segment)
    assert len(seg.bounces) == 1
    assert abs(seg.bounces[0][0] - T_BOUNCE) <= 1.0 / RATE
    assert first.t[-1] < T_BOUNCE and first.t[-1] > T_BOUNCE - 2.0 / RATE
    clean, report = drop_outliers(first)
    # exactly the wrong pairing and the frames on the other ball
    np.testing.assert_allclose(sorted(report.times), np.round(T[[JUMP, *SWAP]], 6), rtol=0, atol=1e-12)
    assert not report.cuts
    assert any("4 points off the track left out" in n for n in clean.notes)
    # with the true spin the launch comes back within the noise
    r = fit(clean, ["speed", "angle", "height", "t0", "azimuth"], "paper", spin_vector=list(SPIN_RPM))
    assert r.rms < 2.0 * NOISE * math.sqrt(3.0)
    for name, truth in (("speed", SPEED), ("angle", ANGLE), ("azimuth", AZIMUTH), ("height", HEIGHT)):
        assert abs(r.value(name) - truth) < 4.0 * r.stderr(name), (name, r.value(name), r.stderr(name))


def test_the_cli_reports_what_it_left_out(tmp_path, capsys):
    path = _table(tmp_path)
    spin = ",".join(f"{v:g}" for v in SPIN_RPM)
    assert main(["compare", str(path), f"--spin-vector={spin}"]) == 0
    out = capsys.readouterr().out
    assert "1 bounce at t = " in out and "segment 1 of 2" in out
    assert "4 points off the track left out" in out
    assert "1 time with more than one position" in out
    assert main(["compare", str(path), f"--spin-vector={spin}", "--segment", "2"]) == 0
    out = capsys.readouterr().out
    assert "segment 2 of 2" in out


@pytest.mark.parametrize("share", [0.2])
def test_many_times_with_two_positions_are_two_objects(tmp_path, share):
    # every fifth frame holds a second position: not a stray blob but two objects interleaved
    rows = []
    for k, (t, p) in enumerate(zip(T, NOISY)):
        rows.append(f"{t:.6f},{p[0]:.5f},{p[1]:.5f},{p[2]:.5f}")
        if k % int(1 / share) == 0:
            rows.append(f"{t:.6f},{p[0] + 1:.5f},{p[1]:.5f},{p[2]:.5f}")
    path = tmp_path / "two.csv"
    path.write_text("t,x,y,z\n" + "\n".join(rows) + "\n")
    from spinflight.tracking import TrackingFileError

    with pytest.raises(TrackingFileError, match=r"two different positions at t = 0 s \(lines 2 and 3\): several objects"):
        read_flight(path)


def test_a_wrong_pairing_next_to_a_frame_without_a_point_is_one_point_left_out(tmp_path):
    # the step back from the bad point spans the missing frame: in velocity it is half the step
    # away, in displacement the two cancel, so this is a spike, not two jumps that cut the track
    rows = []
    for k, (t, p) in enumerate(zip(T, NOISY)):
        if k == 19:
            rows.append(f"{t:.6f},NaN,NaN,NaN")
            continue
        q = p + np.array([0.0, 0.35, -0.2]) if k == 18 else p
        rows.append(f"{t:.6f},{q[0]:.5f},{q[1]:.5f},{q[2]:.5f}")
    path = tmp_path / "gap.csv"
    path.write_text("t,x,y,z\n" + "\n".join(rows) + "\n")
    (first,), _ = select(read_flight(path))
    _, report = drop_outliers(first)
    np.testing.assert_allclose(report.times, [round(T[18], 6)], rtol=0, atol=1e-12)
    assert not report.cuts and report.kept == (0, len(first) - 1)
