"""Kinovea trajectory exports, written as Kinovea writes them (its Exporters/Spreadsheet classes),
from a planar flight solved here by scipy: the `paper` ball with topspin, 240 frames/s.

CSV: one table indexed by time, header ``"Time","ball/0/X","ball/0/Y"`` (object / point key /
axis), every cell quoted, empty cells where an object has no point, ``;`` between cells and a
decimal comma in a German locale; the time in seconds rounded to the millisecond (Kinovea's
default time code), counted from the user's time origin (negative before it); lengths in the
calibration's unit (here cm), y up; no unit anywhere. Gnuplot text: ``#Kinovea Trajectory data
export``, ``#T X Y``, a ``# name`` line and ``t x y`` rows per trajectory.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from reference_3d import launch_state, rhs, topspin_vector
from spinflight.cli import main
from spinflight.tracking import TrackedFlight, TrackingFileError, fit, read_flight
from test_tracking_mocap import _write

RATE = 240.0
ORIGIN = -0.05  # s: Kinovea's time origin set 12 frames after the first tracked frame
SPEED, ANGLE, HEIGHT, SPIN = 16.0, 14.0, 1.2, 1800.0


def _planar(n: int = 150) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(n) / RATE
    sol = solve_ivp(rhs(topspin_vector(SPIN, 0.0)), (0.0, t[-1]), launch_state(SPEED, ANGLE, 0.0, HEIGHT),
                    method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t)
    return ORIGIN + t, sol.y[[0, 2]].T  # x forward, y up (m)


T, XY = _planar()
SHOWN = np.round(T * 1000.0) / 1000.0  # Kinovea: Math.Round(milliseconds) / 1000
GAPS = (30, 31, 77)  # tracking lost for a moment: Kinovea has no point there


def _de(v: float) -> str:
    return f"{v:.6g}".replace(".", ",")


def _csv(tmp_path, scale=100.0, german=True):
    sep, num = (";", _de) if german else (",", lambda v: f"{v:.6g}")
    lines = [sep.join(['"Time"', '"ball/0/X"', '"ball/0/Y"', '"Genou/0/X"', '"Genou/0/Y"'])]
    for k, (t, (x, y)) in enumerate(zip(SHOWN, XY * scale)):
        ball = ["", ""] if k in GAPS else [f'"{num(x)}"', f'"{num(y)}"']
        knee = [f'"{num(12.5 + 0.1 * k)}"', f'"{num(40.0)}"'] if k < 40 else ["", ""]
        lines.append(sep.join([f'"{num(t)}"'] + ball + knee))
    return _write(tmp_path, "Kinovea - lancer.csv", "\n".join(lines) + "\n", newline="\r\n")


def test_kinovea_csv_units_are_said_and_centimetres_refused(tmp_path):
    path = _csv(tmp_path)
    with pytest.raises(TrackingFileError, match=r"2 objects: 'ball', 'Genou'"):
        read_flight(path)
    with pytest.raises(TrackingFileError, match=r"names no units.*likely centimetres.*--columns 't,x \(cm\),y \(cm\)'"):
        read_flight(path, object="ball")
    f = read_flight(path, object="ball", columns="t,x (cm),y (cm)")
    keep = np.setdiff1d(np.arange(T.size), GAPS)
    assert f.format == "kinovea" and not f.is_3d and f.axes == ("x", "y") and len(f) == keep.size
    np.testing.assert_allclose(np.c_[f.x, f.z], XY[keep], rtol=0, atol=5e-6)  # 6 digits of cm


def test_kinovea_times_rounded_to_the_millisecond_are_put_back_on_the_frame_clock(tmp_path):
    f = read_flight(_csv(tmp_path), object="ball", columns="t,x (cm),y (cm)")
    keep = np.setdiff1d(np.arange(T.size), GAPS)
    rounded = SHOWN[keep]
    assert np.max(np.abs(rounded - T[keep])) > 4e-4  # what the file holds: up to 0.5 ms off
    # the frame clock's own rate; the clock's start is the mean of the roundings (~25 us off)
    assert np.ptp(f.t - T[keep]) < 1e-9 and np.max(np.abs(f.t - T[keep])) < 1e-4
    steps = np.diff(f.t)
    np.testing.assert_allclose(steps[steps < 1.5 / RATE], 1 / RATE, rtol=1e-4)
    assert any("put back on the video's frame clock: 240" in n for n in f.notes)


def test_kinovea_restored_clock_gives_the_launch_the_rounded_one_does_not(tmp_path):
    f = read_flight(_csv(tmp_path), object="ball", columns="t,x (cm),y (cm)")
    keep = np.setdiff1d(np.arange(T.size), GAPS)
    raw = TrackedFlight.from_arrays(SHOWN[keep], f.x, f.z, source="rounded clock")
    free = ["speed", "angle", "height", "t0", "spin"]
    good, bad = (fit(g, free, "paper") for g in (f, raw))
    assert abs(good.value("speed") - SPEED) < 5e-3 and abs(good.value("spin") - SPIN) < 20.0
    assert abs(bad.value("spin") - SPIN) > 3 * abs(good.value("spin") - SPIN)
    assert good.rms < 0.2 * bad.rms


def test_kinovea_csv_in_metres_with_a_point(tmp_path):
    f = read_flight(_csv(tmp_path, scale=1.0, german=False), object="BALL")
    assert any("Kinovea writes no units" in n for n in f.notes)
    np.testing.assert_allclose(f.z, XY[np.setdiff1d(np.arange(T.size), GAPS), 1], rtol=0, atol=5e-6)


def test_kinovea_gnuplot_text(tmp_path):
    lines = ["#Kinovea Trajectory data export", "#T X Y", "", "# Genou"]
    lines += [f"{_de(t)} {_de(12.5)} {_de(40.0)}" for t in SHOWN[:20]] + ["", "# balle"]
    lines += [f"{_de(t)} {_de(x)} {_de(y)}" for k, (t, (x, y)) in enumerate(zip(SHOWN, XY * 100.0)) if k not in GAPS]
    path = _write(tmp_path, "traj.txt", "\n".join(lines) + "\n\n")
    with pytest.raises(TrackingFileError, match=r"2 trajectories: 'Genou', 'balle'; choose one with --object"):
        read_flight(path)
    f = read_flight(path, object="balle", columns="t,x (cm),y (cm)")
    keep = np.setdiff1d(np.arange(T.size), GAPS)
    assert f.format == "kinovea"
    np.testing.assert_allclose(np.c_[f.x, f.z], XY[keep], rtol=0, atol=5e-6)
    assert np.ptp(f.t - T[keep]) < 1e-9


def test_kinovea_in_the_cli(tmp_path, capsys):
    path = _csv(tmp_path)
    assert main(["compare", str(path), "--object", "ball", "--spin", "1800"]) == 2
    err = capsys.readouterr().err
    assert "likely centimetres" in err and "Traceback" not in err
    assert main(["compare", str(path), "--object", "ball", "--columns", "t,x (cm),y (cm)", "--spin", "1800"]) == 0
    out = capsys.readouterr().out
    assert "read     times rounded to the millisecond" in out and math.isfinite(float(out.count("flight")))


@pytest.mark.parametrize("name, data, message", [
    ("a.kva", b'<?xml version="1.0" encoding="utf-8"?>\n<KinoveaVideoAnalysis><FormatVersion>2.0</FormatVersion>'
              b"<Tracks><Track><TrackPointList Count=\"0\"/></Track></Tracks></KinoveaVideoAnalysis>",
     r"a Kinovea annotation file \(\.kva\): export the trajectory from Kinovea as CSV"),
    ("a.xml", b'<?xml version="1.0"?>\n<?mso-application progid="Excel.Sheet"?>\n'
              b'<Workbook xmlns="urn:schemas-microsoft-com:office:spreadsheet"><Worksheet/></Workbook>',
     r"an Excel 2003 XML workbook \(SpreadsheetML"),
])
def test_kinovea_files_that_are_not_tables_say_what_to_export(tmp_path, name, data, message):
    path = tmp_path / name
    path.write_bytes(data)
    with pytest.raises(TrackingFileError, match=message):
        read_flight(path)


def test_spreadsheet_workbooks_say_to_save_as_csv(tmp_path):
    import zipfile

    for name, members in (("t.xlsx", {"[Content_Types].xml": "x", "xl/workbook.xml": "x"}),
                          ("t.ods", {"mimetype": "application/vnd.oasis.opendocument.spreadsheet", "content.xml": "x"})):
        path = tmp_path / name
        with zipfile.ZipFile(path, "w") as zf:
            for k, v in members.items():
                zf.writestr(k, v)
        with pytest.raises(TrackingFileError, match=r"(Excel workbook|OpenDocument spreadsheet).*save the sheet .* as CSV"):
            read_flight(path)
