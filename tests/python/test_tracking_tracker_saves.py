"""What Tracker 4.x to 6.x put in projects and data exports beyond the plain layout.

Read in Tracker's and OSP's own savers and loaders (``VideoClip``, ``ClipControl``,
``VideoPlayer``, ``PointMass``, ``ExportDataDialog``, ``TrackerIO.getData``):

- ``VideoClip`` saves ``frameshift`` (the video's frame numbers moved against the clip's, to line
  up two videos): marks stay on clip frame numbers and a step's time is the clip's start time
  plus (frame - start frame) times the frame duration, whatever the shift;
- ``ClipControl`` saves ``delta_t``, the frame duration the user set (a slow-motion video played
  at its capture rate): the video's own rate does not enter;
- a step whose position is ``NaN`` (saved by OSP as the text ``NaN``) is a mark without a place;
- the data export writes the track name with ``_`` for spaces, the column names, then each
  number through the locale's ``DecimalFormat``: unformatted as ``0.000000000E0`` (in German
  ``3,333333333E-2``), formatted as the table shows it; the delimiter is the user's (tab by
  default, comma or semicolon on request); an empty cell where the table has none.

The files are written here from flights computed in the test; the reader's output is compared
with them.
"""

from __future__ import annotations

import numpy as np
import pytest
from tracker_files import Key, point_mass, project_xml, world_to_image, write_trk

from spinflight.cli import main
from spinflight.tracking import TrackingFileError, read_flight

KEY = Key(0, 402.0, 611.0, 3.5, 287.25, 287.25)
DT_MS = 1000.0 / 240.0  # the capture rate set in Tracker for a slow-motion video saved at 30 fps
START, STEP, COUNT, SHIFT = 4, 2, 30, 3
T0_MS = 120.0


def _ball(frames):
    t = (T0_MS + (frames - START) * DT_MS) / 1000.0
    return t, -0.3 + 6.0 * t, 0.4 + 3.0 * t - 4.905 * t * t


def _shifted_project(tmp_path, nan_frames=()):
    frames = np.arange(0, 70)  # marked on every frame, the clip's steps are every other from 4
    _, x, y = _ball(frames)
    px, py = world_to_image([KEY], frames, x, y)
    px = np.where(np.isin(frames, nan_frames), np.nan, px)
    xml = project_xml([KEY], [point_mass("bola \u00e0 l'\u00e9paule", frames, px, py)], start_frame=START,
                      step_size=STEP, step_count=COUNT, start_time_ms=T0_MS, delta_t_ms=DT_MS)
    xml = xml.replace('        <property name="readout"',
                      f'        <property name="frameshift" type="int">{SHIFT}</property>\n        <property name="readout"')
    xml = xml.replace(">nan</property>", ">NaN</property>")  # Java's text for a NaN double
    path = tmp_path / "serve.trk"
    write_trk(str(path), xml)
    return path


def test_frame_shift_leaves_the_clip_frames_and_their_times(tmp_path):
    f = read_flight(_shifted_project(tmp_path))
    steps = START + STEP * np.arange(COUNT)
    t, x, y = _ball(steps)
    np.testing.assert_allclose(f.t, t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(f.x, x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(f.z, y, rtol=0, atol=1e-9)
    assert f.track == "bola \u00e0 l'\u00e9paule"
    notes = " | ".join(f.notes)
    # 70 marks, 30 on the clip's steps: the rest are left out as in Tracker's table
    assert "40 marks of" in notes and "outside the clip's steps" in notes
    # the clock is the clip's frame duration (the user's 240 frames/s), and said so
    assert "frame duration 4.16667 ms" in notes and "variable frame rate" in notes


def test_marks_saved_without_a_position_are_left_out_with_a_note(tmp_path):
    f = read_flight(_shifted_project(tmp_path, nan_frames=(10, 12, 13)))
    steps = np.setdiff1d(START + STEP * np.arange(COUNT), [10, 12])
    t, _, y = _ball(steps)
    np.testing.assert_allclose(f.t, t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(f.z, y, rtol=0, atol=1e-9)
    name = repr("bola \u00e0 l'\u00e9paule")  # quoted as Python quotes it: "bola ... l'epaule"
    assert any(f"3 marks of {name} saved without a position (NaN; frames 10, 12, 13) left out" in n for n in f.notes)


def test_several_point_masses_with_non_ascii_names_listed_and_chosen(tmp_path, capsys):
    frames = np.arange(0, 30)
    _, x, y = _ball(frames)
    px, py = world_to_image([KEY], frames, x, y)
    tracks = [point_mass("\u30dc\u30fc\u30eb", frames, px, py), point_mass("Schl\u00e4ger", frames[:8], px[:8] + 40, py[:8])]
    path = tmp_path / "zwei.trk"
    write_trk(str(path), project_xml([KEY], tracks, step_count=30, delta_t_ms=DT_MS))
    with pytest.raises(TrackingFileError, match="2 point tracks have marks: '\u30dc\u30fc\u30eb', 'Schl\u00e4ger'; choose one with --track"):
        read_flight(path)
    assert main(["compare", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Schl\u00e4ger" in err
    f = read_flight(path, track="schl\u00c4ger")  # any case
    assert f.track == "Schl\u00e4ger" and len(f) == 8


# ---------------------------------------------------------------------------------------------
# Data exports

T = np.arange(0.0, 0.45, 1.0 / 120.0)
X = -0.2 + 5.5 * T
Z = 1.1 + 3.5 * T - 4.905 * T * T


def _java_unformatted(v: float, decimal: str = ",") -> str:
    """Java's DecimalFormat("0.000000000E0") in a locale with this decimal mark: 3,333333333E-2."""
    mantissa, exponent = f"{v:.9E}".split("E")
    return mantissa.replace(".", decimal) + "E" + str(int(exponent))


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8"))
    return path


def test_unformatted_german_export_with_the_tab_delimiter(tmp_path):
    rows = []
    for i, (t, x, z) in enumerate(zip(T, X, Z)):
        vx = _java_unformatted(5.5) if 0 < i < T.size - 1 else ""  # no velocity on the first and last rows
        rows.append("\t".join([_java_unformatted(t), _java_unformatted(x), _java_unformatted(z), vx]))
    f = read_flight(_write(tmp_path, "mass_A.txt", "mass_A\r\nt\tx\ty\tv_{x}\r\n" + "\r\n".join(rows) + "\r\n"))
    assert f.format == "tracker"
    # ten significant digits: half a unit of the ninth decimal of the mantissa
    np.testing.assert_allclose(f.t, T, rtol=0, atol=6e-11)
    np.testing.assert_allclose(f.z, Z, rtol=0, atol=6e-10)


def test_unformatted_german_export_with_the_comma_delimiter_is_put_back_together(tmp_path):
    # every number is cut in two by the delimiter: "3,333333333E-2" -> "3" and "333333333E-2"
    rows = []
    for i, (t, x, z) in enumerate(zip(T, X, Z)):
        xz = ["", ""] if i in (6, 7) else [_java_unformatted(x), _java_unformatted(z)]
        rows.append(",".join([_java_unformatted(t)] + xz))
    f = read_flight(_write(tmp_path, "mass_A.csv", "mass_A\nt,x,y\n" + "\n".join(rows) + "\n"))
    keep = np.setdiff1d(np.arange(T.size), [6, 7])
    assert f.skipped == 2
    np.testing.assert_allclose(f.t, T[keep], rtol=0, atol=6e-11)
    np.testing.assert_allclose(f.x, X[keep], rtol=0, atol=6e-10)
    np.testing.assert_allclose(f.z, Z[keep], rtol=0, atol=6e-10)
    assert any("commas both between cells and as decimal marks (from line 3)" in n for n in f.notes)


def test_formatted_german_export_with_the_comma_delimiter_is_refused(tmp_path):
    # formatted as the table shows it ("0,008", "1,129"): which comma separates cannot be told
    rows = [",".join(f"{v:.3f}".replace(".", ",") for v in (t, x, z)) for t, x, z in zip(T, X, Z)]
    path = _write(tmp_path, "mass_A.csv", "mass_A\nt,x,y\n" + "\n".join(rows) + "\n")
    with pytest.raises(TrackingFileError, match=r"mass_A.csv:3: the line has 6 cells with values under a header of 3 "
                                                 r"columns; if its numbers have decimal commas .* export again with the tab or semicolon delimiter"):
        read_flight(path)


def test_formatted_semicolon_export_of_two_tracks_side_by_side(tmp_path):
    # two tables pasted side by side, each under its track name; the second track is shorter
    lines = ["mass_A;;;mass_B;;", "t;x;y;t;x;y"]
    for i, (t, x, z) in enumerate(zip(T, X, Z)):
        a = [f"{v:.4f}".replace(".", ",") for v in (t, x, z)]
        b = [f"{v:.4f}".replace(".", ",") for v in (t, x + 0.5, z - 0.3)] if i < 30 else ["", "", ""]
        lines.append(";".join(a + b))
    path = _write(tmp_path, "beide.txt", "\n".join(lines) + "\n")
    with pytest.raises(TrackingFileError, match=r"2 data sets side by side \('mass_A', 'mass_B'; .*choose one with --data-set NAME"):
        read_flight(path)
    b = read_flight(path, data_set="mass_B")
    assert b.data_set == "mass_B" and len(b) == 30
    np.testing.assert_allclose(b.x, np.round(X[:30] + 0.5, 4), rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.z, np.round(Z[:30] - 0.3, 4), rtol=0, atol=1e-12)
    # --track names a track of a project; for an export the tracks are its data sets
    a = read_flight(path, track="mass_A")
    assert a.data_set == "mass_A" and len(a) == T.size
    assert any("--track 'mass_A' (track=) taken as the data set of that name" in n for n in a.notes)
    with pytest.raises(TrackingFileError, match=r"no data set 'mass_C'; data sets: 'mass_A', 'mass_B'"):
        read_flight(path, track="mass_C")


def test_a_stray_mark_on_a_second_track_does_not_hide_the_flight(tmp_path, capsys):
    # a click that made "mass B" by accident: two marks, no flight; the ball's track is read, and said
    frames = np.arange(0, 30)
    _, x, y = _ball(frames)
    px, py = world_to_image([KEY], frames, x, y)
    tracks = [point_mass("mass A", frames, px, py), point_mass("mass B", [3, 9], [100.0, 120.0], [50.0, 55.0])]
    path = tmp_path / "stray.trk"
    write_trk(str(path), project_xml([KEY], tracks, step_count=30, delta_t_ms=DT_MS))
    f = read_flight(path)
    assert f.track == "mass A" and len(f) == 30
    assert any("track 'mass A' (30 marks on the clip) read: the other tracks with marks, 'mass B' (2 marks), "
               "have fewer than the 5 a flight needs" in n for n in f.notes)
    # two flights: the choice stays the user's
    tracks[1] = point_mass("mass B", frames[:12], px[:12] + 30, py[:12])
    write_trk(str(path), project_xml([KEY], tracks, step_count=30, delta_t_ms=DT_MS))
    with pytest.raises(TrackingFileError, match="2 point tracks have marks: 'mass A', 'mass B'; choose one with --track"):
        read_flight(path)
