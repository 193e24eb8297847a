"""Tracker projects (.trk, .trz) read as Tracker reads them.

The files are written by the test in Tracker's XML layout (tests/python/tracker_files.py) from
world positions chosen here: a rotated, scaled and moved coordinate system that changes at key
frames, a clip starting at frame 7 with a step size of 2, two point tracks (one with marks on
frames outside the clip, which Tracker's data table leaves out) and a calibration stick. The
reader's world coordinates and times are compared with the chosen positions and with the test's
own inverse of the world-to-image matrix.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from tracker_files import Key, image_to_world, point_mass, project_xml, tape_measure, world_to_image, write_trk, write_trz

from spinflight.tracking.tracker_project import TrackerProjectError, parse_tracker_project, read_tracker_project

KEYS = [
    Key(0, 412.5, 603.25, 7.5, 311.0, 309.5),
    Key(15, 420.75, 598.0, 9.25, 305.5, 306.0),
    Key(28, 401.0, 610.5, -4.0, 318.25, 317.0),
]
START, STEP, COUNT = 7, 2, 20
DT_MS = 1000.0 / 120.0
T0_MS = 250.0


def _truth():
    """World positions (project units) of ball A on every frame 0..50 and of ball B on the clip."""
    frames = np.arange(0, 51)
    t = (T0_MS + (frames - START) * DT_MS) / 1000.0
    xa = -0.4 + 3.1 * t
    ya = 0.2 + 4.0 * t - 4.905 * t * t
    clip = START + STEP * np.arange(COUNT)
    tb = (T0_MS + (clip - START) * DT_MS) / 1000.0
    xb = 1.25 - 0.8 * tb
    yb = -0.35 + 0.1 * np.sin(7 * tb)
    return frames, xa, ya, clip, xb, yb


def _project(tmp_path, unit="m", suffix=".trk"):
    frames, xa, ya, clip, xb, yb = _truth()
    pxa, pya = world_to_image(KEYS, frames, xa, ya)
    pxb, pyb = world_to_image(KEYS, clip, xb, yb)
    # ball B has no mark on one clip frame (a gap Tracker leaves empty)
    keep = np.ones(clip.size, bool)
    keep[5] = False
    tracks = [
        point_mass("ball A", frames, pxa, pya),
        point_mass("ball B", clip[keep], pxb[keep], pyb[keep]),
        tape_measure("stick", 0, (100.0, 650.0, 411.0, 648.5), 1.0),
    ]
    xml = project_xml(KEYS, tracks, start_frame=START, step_size=STEP, step_count=COUNT,
                      start_time_ms=T0_MS, delta_t_ms=DT_MS, length_unit=unit)
    path = tmp_path / f"toss{suffix}"
    (write_trk if suffix == ".trk" else write_trz)(str(path), xml)
    return path


SCALE = {"m": 1.0, "cm": 0.01, "mm": 0.001, "ft": 0.3048, "in": 0.0254}


@pytest.mark.parametrize("unit", ["m", "cm", "ft"])
@pytest.mark.parametrize("suffix", [".trk", ".trz"])
def test_world_coordinates_and_times_match_the_chosen_positions(tmp_path, unit, suffix):
    path = _project(tmp_path, unit, suffix)
    project = read_tracker_project(path)
    assert project.length_unit == unit
    assert set(project.track_names) == {"ball A", "ball B"}
    frames, xa, ya, clip, xb, yb = _truth()

    fa, ta, wxa, wya = project.world_positions("ball A")
    np.testing.assert_array_equal(fa, clip)  # marks off the clip's steps are not in the data
    sel = np.searchsorted(frames, clip)
    np.testing.assert_allclose(ta, (T0_MS + (clip - START) * DT_MS) / 1000.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(wxa, xa[sel] * SCALE[unit], rtol=0, atol=1e-9)
    np.testing.assert_allclose(wya, ya[sel] * SCALE[unit], rtol=0, atol=1e-9)

    fb, tb, wxb, wyb = project.world_positions("ball b")  # names match in any case
    keep = np.ones(clip.size, bool)
    keep[5] = False
    np.testing.assert_array_equal(fb, clip[keep])
    np.testing.assert_allclose(wxb, xb[keep] * SCALE[unit], rtol=0, atol=1e-9)
    np.testing.assert_allclose(wyb, yb[keep] * SCALE[unit], rtol=0, atol=1e-9)


def test_transform_agrees_with_an_independent_inverse_on_every_frame(tmp_path):
    project = read_tracker_project(_project(tmp_path))
    rng = np.random.default_rng(3)
    frames = rng.integers(0, 60, 300)
    px, py = rng.uniform(0, 1280, 300), rng.uniform(0, 720, 300)
    x, y = project.coords.image_to_world(frames, px, py)
    ex, ey = image_to_world(KEYS, frames, px, py)
    np.testing.assert_allclose(x, ex, rtol=0, atol=1e-12)
    np.testing.assert_allclose(y, ey, rtol=0, atol=1e-12)
    bx, by = project.coords.world_to_image(frames, x, y)
    np.testing.assert_allclose(bx, px, rtol=0, atol=1e-9)
    np.testing.assert_allclose(by, py, rtol=0, atol=1e-9)
    # the saved angle is in degrees; the transform holds radians
    assert project.coords.at(20).angle == pytest.approx(math.radians(9.25), abs=1e-15)
    assert project.coords.at(14).origin_x == 412.5 and project.coords.at(15).origin_x == 420.75


def test_clip_timing_and_tape_measure(tmp_path):
    project = read_tracker_project(_project(tmp_path))
    clip = project.clip
    assert (clip.start_frame, clip.step_size, clip.step_count) == (START, STEP, COUNT)
    assert clip.frame_duration == pytest.approx(DT_MS / 1000.0, rel=1e-15)
    assert clip.time(START) == pytest.approx(0.25, abs=1e-15)
    assert list(clip.includes([6, 7, 8, 9, 45, 47])) == [False, True, False, True, True, False]
    (tape,) = project.tapes
    assert tape.name == "stick" and tape.stick_mode and tape.world_lengths == {0: 1.0}
    np.testing.assert_array_equal(tape.ends[0], [100.0, 650.0, 411.0, 648.5])
    assert ("axes", "CoordAxes") in project.other_tracks


def test_fixed_coordinate_system_uses_the_saved_values_on_every_frame(tmp_path):
    key = Key(0, 320.0, 400.0, 30.0, 250.0, 250.0)
    frames = np.arange(0, 10)
    x, y = 0.1 * frames, 0.05 * frames
    px, py = world_to_image([key], frames, x, y)
    xml = project_xml([key], [point_mass("mass A", frames, px, py)], step_count=10)
    project = parse_tracker_project(xml.encode(), "fixed.trk")
    _, t, wx, wy = project.world_positions()
    np.testing.assert_allclose(wx, x, atol=1e-12)
    np.testing.assert_allclose(wy, y, atol=1e-12)
    np.testing.assert_allclose(t, frames / 30.0, atol=1e-12)


def test_a_project_without_a_length_unit_is_read_in_metres_with_a_note(tmp_path):
    key = Key(0, 0.0, 500.0, 0.0, 100.0, 100.0)
    frames = np.arange(6)
    px, py = world_to_image([key], frames, frames * 0.1, frames * 0.2)
    xml = project_xml([key], [point_mass("mass A", frames, px, py)], length_unit=None, step_count=6)
    project = parse_tracker_project(xml.encode(), "old.trk")
    assert project.length_unit == "m" and any("no length unit" in n for n in project.notes)


def test_track_choice_errors_list_the_names(tmp_path):
    project = read_tracker_project(_project(tmp_path))
    with pytest.raises(TrackerProjectError, match=r"2 point tracks have marks: 'ball A', 'ball B'; choose one with --track"):
        project.track()
    with pytest.raises(TrackerProjectError, match=r"no point track 'ball C'; point tracks: 'ball A', 'ball B'"):
        project.track("ball C")


def test_hostile_xml_is_refused_with_a_clear_error(tmp_path):
    laughs = (
        '<?xml version="1.0"?>\n<!DOCTYPE lolz [\n <!ENTITY lol "lol">\n'
        ' <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">\n'
        ' <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">\n]>\n'
        f'<object class="{"org.opensourcephysics.cabrillo.tracker.TrackerPanel"}"><property name="description" type="string">&lol3;</property></object>\n'
    )
    with pytest.raises(TrackerProjectError, match=r"entity declaration <!ENTITY lol \.\.\.> at line 3 is refused"):
        parse_tracker_project(laughs.encode(), "laughs.trk")
    local = (
        '<?xml version="1.0"?>\n<!DOCTYPE x [ <!ENTITY secret SYSTEM "file:///etc/passwd"> ]>\n'
        '<object class="org.opensourcephysics.cabrillo.tracker.TrackerPanel">&secret;</object>\n'
    )
    with pytest.raises(TrackerProjectError, match="entity declaration <!ENTITY secret"):
        parse_tracker_project(local.encode(), "xxe.trk")
    with pytest.raises(TrackerProjectError, match=r"malformed XML at line 3, column 0: no element found"):
        parse_tracker_project(b'<?xml version="1.0"?>\n<object class="x"><property>\n', "cut.trk")
    with pytest.raises(TrackerProjectError, match=r"root object is 'org.example.Other', not a Tracker project"):
        parse_tracker_project(b'<object class="org.example.Other"></object>', "other.trk")


def test_zip_without_a_project_and_oversized_member(tmp_path, monkeypatch):
    import zipfile

    from spinflight.tracking import tracker_project

    empty = tmp_path / "video.trz"
    with zipfile.ZipFile(empty, "w") as zf:
        zf.writestr("clip.mp4", b"1234")
    with pytest.raises(TrackerProjectError, match=r"zip archive with no Tracker project \(\.trk\) in it; it holds clip.mp4"):
        read_tracker_project(empty)
    big = _project(tmp_path, suffix=".trz")
    monkeypatch.setattr(tracker_project, "MAX_PROJECT_BYTES", 1000)
    with pytest.raises(TrackerProjectError, match=r"unpacks to \d+ bytes, more than the limit of 1000 bytes"):
        read_tracker_project(big)


def test_bad_values_name_the_property(tmp_path):
    key = Key(0, 0.0, 500.0, 0.0, 0.0, 100.0)
    xml = project_xml([key], [point_mass("mass A", [0, 1, 2, 3, 4], [1, 2, 3, 4, 5], [5, 4, 3, 2, 1])], step_count=5)
    with pytest.raises(TrackerProjectError, match=r"scale 0, 100 px per unit cannot be inverted"):
        parse_tracker_project(xml.encode(), "zero.trk")
    good = project_xml([Key(0, 0.0, 500.0, 0.0, 10.0, 10.0)], [point_mass("m", [0], [1.0], [1.0])], step_count=5)
    mark_x = '<property name="x" type="double">1.0</property>'
    assert mark_x in good
    with pytest.raises(TrackerProjectError, match=r"nan.trk:\d+: property 'x': 'abc' is not a number"):
        parse_tracker_project(good.replace(mark_x, mark_x.replace("1.0", "abc")).encode(), "nan.trk")
    with pytest.raises(TrackerProjectError, match=r"'x' = inf is not a finite number"):
        parse_tracker_project(good.replace(mark_x, mark_x.replace("1.0", "Infinity")).encode(), "inf.trk")
    # NaN is Java's text for a step without a position: left out of the marks, kept as unplaced
    (track,) = parse_tracker_project(good.replace(mark_x, mark_x.replace("1.0", "NaN")).encode(), "nan.trk").tracks
    assert track.frames.size == 0 and track.unplaced == (0,)
    with pytest.raises(TrackerProjectError, match=r"length unit 'furlong' is not known"):
        parse_tracker_project(good.replace(">m</property>", ">furlong</property>").encode(), "unit.trk")
    with pytest.raises(TrackerProjectError, match=r"clipcontrol delta_t = 0 ms"):
        parse_tracker_project(good.replace('"delta_t" type="double">33.333333333333336', '"delta_t" type="double">0.0').encode(), "dt.trk")
