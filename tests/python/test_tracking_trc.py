"""OpenSim TRC marker files as their writers save them, each from a flight solved here by scipy.

The layout (OpenSim's TRC, as OpenSim, Pose2Sim, Vicon, Motive and Qualisys write it): a
``PathFileType 4 (X/Y/Z) name.trc`` line, the keys ``DataRate CameraRate NumFrames NumMarkers
Units OrigDataRate OrigDataStartFrame OrigNumFrames`` over their values, ``Frame# Time`` and
the marker names each over its X column with empty cells between, ``X1 Y1 Z1 X2 ...``, a blank
line, the rows; tab separated with trailing tabs, CRLF lines; a marker not seen as empty cells
or NaN; frame numbers that do not start at 1 and times that do not start at 0; a NumFrames
that disagrees with the rows; y up (OpenSim) or z up (a writer that kept its lab's axes).
The ball is the `paper` ball with side spin solved by scipy DOP853 (reference_3d.py) in a lab
frame turned about the vertical and moved; every reader output is compared with that flight.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from reference_3d import launch_state, rhs
from spinflight.cli import main
from spinflight.tracking import TrackingFileError, fit, read_flight

RATE = 200.0
SPIN_RPM = np.array([250.0, 2200.0, -500.0])  # lab frame, z up
LAB_TURN = math.radians(-23.0)
LAB_SHIFT = np.array([-0.74, 2.31, 0.0])
FIRST_FRAME = 37  # the take was cut: frames from 37, times from 36/200 s
GAPS_EMPTY = (11, 12)
GAPS_NAN = (40, 41, 42)


def _flight(n: int = 110) -> tuple[np.ndarray, np.ndarray]:
    omega = SPIN_RPM * 2 * math.pi / 60
    y0 = launch_state(13.0, 9.0, 0.0, 1.05)
    c, s = math.cos(LAB_TURN), math.sin(LAB_TURN)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    t = np.arange(n) / RATE
    sol = solve_ivp(rhs(turn.T @ omega), (0.0, t[-1]), y0, method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t)
    return t, (turn @ sol.y[:3]).T + LAB_SHIFT


T, P = _flight()
T_FILE = (FIRST_FRAME - 1 + np.arange(T.size)) / RATE  # the Time column as the writer has it


def _trc(y_up: bool = True, unit: str = "mm", num_frames: int | None = None, trailing: bool = True,
         markers=("RKnee", "ball", "LKnee"), names_line: str | None = None) -> str:
    scale = {"mm": 1000.0, "m": 1.0, "cm": 100.0}[unit]
    k_ball = markers.index("ball")
    tail = "\t" if trailing else ""
    head = [
        "PathFileType\t4\t(X/Y/Z)\tC:\\Users\\lab\\Documents\\serve_03.trc",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
        f"{RATE:.2f}\t{RATE:.2f}\t{T.size if num_frames is None else num_frames}\t{len(markers)}\t{unit}\t"
        f"{RATE:.2f}\t{FIRST_FRAME}\t{T.size + FIRST_FRAME - 1}",
        names_line if names_line is not None else "Frame#\tTime\t" + "\t\t\t".join(markers) + "\t\t" + tail,
        "\t\t" + "\t".join(f"X{k + 1}\tY{k + 1}\tZ{k + 1}" for k in range(len(markers))) + tail,
        "",
    ]
    rows = []
    for k, (t, p) in enumerate(zip(T_FILE, P)):
        # y up (OpenSim): (X, Y, Z) = (lab y, lab z, lab x), right-handed; z up: the lab's own
        xyz = (p[1], p[2], p[0]) if y_up else tuple(p)
        cells = []
        for m in range(len(markers)):
            if m == k_ball and k in GAPS_EMPTY:
                cells += ["", "", ""]
            elif m == k_ball and k in GAPS_NAN:
                cells += ["NaN", "NaN", "NaN"]
            elif m == k_ball:
                cells += [f"{v * scale:.6f}" for v in xyz]
            else:  # a knee at rest, half a metre up
                cells += [f"{v * scale:.6f}" for v in ((0.3 + m, 0.5, 0.1) if y_up else (0.1, 0.3 + m, 0.5))]
        rows.append(f"{FIRST_FRAME + k}\t{t:.5f}\t" + "\t".join(cells) + tail)
    return "\r\n".join(head + rows) + "\r\n"


def _write(tmp_path, name: str, text: str):
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8"))
    return path


KEEP = np.setdiff1d(np.arange(T.size), GAPS_EMPTY + GAPS_NAN)


def test_trc_y_up_in_mm_with_gaps_frames_from_37_and_a_wrong_numframes(tmp_path):
    path = _write(tmp_path, "serve_03.trc", _trc(num_frames=T.size + 25))
    f = read_flight(path, object="ball")
    assert f.format == "trc" and f.is_3d and f.axes == ("z", "x", "y")
    assert f.skipped == len(GAPS_EMPTY) + len(GAPS_NAN)
    np.testing.assert_allclose(f.t, T_FILE[KEEP], rtol=0, atol=1e-9)  # the Time column as written
    np.testing.assert_allclose(np.c_[f.x, f.y, f.z], P[KEEP], rtol=0, atol=1e-8)
    notes = " | ".join(f.notes)
    assert "marker 'ball' of 3 markers" in notes and "frames 37..146" in notes and "lengths in mm" in notes
    assert f"NumFrames {T.size + 25}, the file holds {T.size} rows" in notes
    assert "taken as y up, as the marks confirm" in notes


def test_trc_fit_with_the_true_spin_recovers_the_scipy_launch(tmp_path):
    f = read_flight(_write(tmp_path, "serve_03.trc", _trc()), object="ball")
    # the spin in the file's own frame (y up): (lab y, lab z, lab x)
    spin = [SPIN_RPM[1], SPIN_RPM[2], SPIN_RPM[0]]
    r = fit(f, ["speed", "angle", "height", "t0", "azimuth"], "paper", spin_vector=spin)
    assert r.rms < 1e-5
    assert abs(r.value("speed") - 13.0) < 1e-4 and abs(r.value("angle") - 9.0) < 1e-3
    assert abs(r.value("azimuth") - math.degrees(LAB_TURN)) < 1e-3 and abs(r.value("height") - 1.05) < 1e-5
    assert abs(r.value("t0") - T_FILE[0]) < 1e-5  # the file's clock kept: launch at 0.18 s


def test_trc_with_z_up_takes_the_axis_the_marks_show(tmp_path):
    # a writer that kept its lab's z up (Qualisys, Vicon): OpenSim's y would put gravity sideways
    path = _write(tmp_path, "lab.trc", _trc(y_up=False, unit="m"))
    f = read_flight(path, object="ball")
    assert f.axes == ("x", "y", "z")
    np.testing.assert_allclose(np.c_[f.x, f.y, f.z], P[KEEP], rtol=0, atol=1e-6)
    assert any("up axis z, not OpenSim's y: the marks fall along -z" in n for n in f.notes)
    # told y up, the gravity check refuses it with the axis the marks show
    with pytest.raises(TrackingFileError, match=r"up axis y \(as given\) contradicts the data: gravity points along -z"):
        read_flight(path, object="ball", vertical="y")


def test_trc_markers_listed_when_none_is_chosen_and_unknown_names_refused(tmp_path, capsys):
    path = _write(tmp_path, "serve_03.trc", _trc())
    with pytest.raises(TrackingFileError, match=r"3 markers: 'RKnee', 'ball', 'LKnee'; choose one with --object"):
        read_flight(path)
    with pytest.raises(TrackingFileError, match=r"object = 'Ball2': no such marker; the export holds 'RKnee', 'ball', 'LKnee'"):
        read_flight(path, object="Ball2")
    assert main(["compare", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and "--object" in err


def test_trc_pose2sim_layout_in_metres_without_trailing_tabs(tmp_path):
    # Pose2Sim writes the names joined by three tabs with three more after the last, Units m
    names = "Frame#\tTime\t" + "\t\t\t".join(("Nose", "ball", "RWrist")) + "\t\t\t"
    text = _trc(unit="m", trailing=False, markers=("Nose", "ball", "RWrist"), names_line=names)
    f = read_flight(_write(tmp_path, "pose2sim.trc", text), object="BALL")  # any case
    np.testing.assert_allclose(np.c_[f.x, f.y, f.z], P[KEEP], rtol=0, atol=1e-6)


def test_trc_names_not_over_their_x_columns_taken_in_order(tmp_path):
    # one tab between the names (a hand-written or script-written header)
    names = "Frame#\tTime\tRKnee\tball\tLKnee"
    f = read_flight(_write(tmp_path, "s.trc", _trc(names_line=names)), object="ball")
    np.testing.assert_allclose(np.c_[f.x, f.y, f.z], P[KEEP], rtol=0, atol=1e-8)
    assert any("names taken in order" in n for n in f.notes)


def test_trc_time_column_that_disagrees_with_the_data_rate_is_said(tmp_path):
    # the header says 100 frames/s but the Time column steps by 1/200 s (a resampled take)
    text = _trc().replace(f"{RATE:.2f}\t{RATE:.2f}\t", "100.00\t100.00\t", 1)
    f = read_flight(_write(tmp_path, "s.trc", text), object="ball")
    np.testing.assert_allclose(f.t, T_FILE[KEEP], rtol=0, atol=1e-9)
    assert any("Time column spans 0.545 s over frames 37..146, while 100 frames/s (DataRate) would make it 1.09 s" in n
               for n in f.notes)


def test_trc_bad_headers_are_clear(tmp_path):
    text = _trc()
    bad_unit = text.replace("\tmm\t", "\tinches\t", 1)
    with pytest.raises(TrackingFileError, match=r"s.trc:3: TRC Units 'inches' is not a length unit known here; known: m, cm, mm"):
        read_flight(_write(tmp_path, "s.trc", bad_unit), object="ball")
    bad_rate = text.replace(f"{RATE:.2f}\t{RATE:.2f}\t", "0\t0\t", 1)
    with pytest.raises(TrackingFileError, match=r"TRC DataRate 0 is not a frame rate \(> 0 and <= 1e7"):
        read_flight(_write(tmp_path, "s.trc", bad_rate), object="ball")
    cut = "\r\n".join(text.split("\r\n")[:2]) + "\r\n"
    with pytest.raises(TrackingFileError, match="TRC file cut short"):
        read_flight(_write(tmp_path, "s.trc", cut), object="ball")
    with pytest.raises(TrackingFileError, match="format = 'trc': the file does not have the layout of an OpenSim TRC export"):
        read_flight(_write(tmp_path, "plain.csv", "t,x,z\n0,0,1\n"), format="trc")


def test_trc_read_by_the_cli(tmp_path, capsys):
    path = _write(tmp_path, "serve_03.trc", _trc())
    # the spin in the file's own frame (y up): (lab y, lab z, lab x)
    spin = ",".join(f"{v:g}" for v in (SPIN_RPM[1], SPIN_RPM[2], SPIN_RPM[0]))
    assert main(["compare", str(path), "--object", "ball", f"--spin-vector={spin}"]) == 0
    out = capsys.readouterr().out
    assert "OpenSim TRC" in out


def test_trc_zero_triplets_are_frames_where_the_marker_was_not_seen(tmp_path):
    # some writers (as Qualisys and Cortex do) mark a marker not seen with 0 0 0
    lines = _trc().split("\r\n")
    zero = {70, 71}
    for k in zero:
        cells = lines[6 + k].split("\t")
        cells[5:8] = ["0.000000"] * 3  # the ball's X2 Y2 Z2
        lines[6 + k] = "\t".join(cells)
    f = read_flight(_write(tmp_path, "s.trc", "\r\n".join(lines)), object="ball")
    keep = np.setdiff1d(KEEP, sorted(zero))
    np.testing.assert_allclose(np.c_[f.x, f.y, f.z], P[keep], rtol=0, atol=1e-8)
    assert any("2 frames where the marker is at 0, 0, 0 (as some writers mark a marker not seen) left out" in n
               for n in f.notes)
