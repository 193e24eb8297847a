"""Tracker reference frames, as Tracker saves them (TrackerPanel's loader: the underlying
coordinate system as ``coords`` and ``<property name="referenceframe" type="string">`` naming
the point mass whose marks carry the origin; ReferenceFrame.setOrigins: on a frame without a
mark the origin stays at the last one, before the first mark it is at the first, angle and scale
are the project's).

The case: a panning camera. Everything in the image shifts by the pan; the user marked a point
at rest in the scene (``Marke``) and made it the reference frame, so Tracker's data are lab
positions (relative to the mark). The ball's image positions here are computed from its lab
positions, the pan and the project's own calibration by the tests' independent image map
(tracker_files.Key)."""

from __future__ import annotations

import numpy as np
import pytest
from tracker_files import Key, point_mass, project_xml, world_to_image, write_trk

from spinflight.tracking import TrackingFileError, read_flight

KEY = Key(0, 320.0, 400.0, 4.0, 150.0, 150.0)  # px, deg, px per m
DT_MS = 1000.0 / 120.0
START, N = 5, 48
FRAMES = np.arange(START, START + N)
T = (FRAMES - START) * DT_MS / 1000.0
BALL = np.c_[0.2 + 6.0 * T, 0.5 + 3.0 * T - 4.905 * T * T]  # m, lab frame, y up
MARK = np.array([1.4, -0.3])  # m: the mark at rest in the lab
PAN = np.c_[-240.0 * T, 35.0 * T * T]  # px: the camera turns, the image slides


def _image(points: np.ndarray, frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    px, py = world_to_image([KEY], frames, points[:, 0], points[:, 1])
    k = frames - START
    return px + PAN[k, 0], py + PAN[k, 1]


def _project(tmp_path, mark_frames=FRAMES, frame_name="Marke", extra=""):
    bx, by = _image(BALL, FRAMES)
    mx, my = _image(np.tile(MARK, (mark_frames.size, 1)), mark_frames)
    tracks = [point_mass("Marke", mark_frames, mx, my), point_mass("ball", FRAMES, bx, by), extra]
    xml = project_xml([KEY], tracks, start_frame=START, step_size=1, step_count=N, delta_t_ms=DT_MS)
    xml = xml.replace('    <property name="tracks"',
                      f'    <property name="referenceframe" type="string">{frame_name}</property>\n    <property name="tracks"', 1)
    path = tmp_path / "pan.trk"
    write_trk(str(path), xml)
    return path


def test_reference_frame_on_a_mark_at_rest_gives_lab_positions(tmp_path):
    f = read_flight(_project(tmp_path), track="ball")
    # relative to the mark, in the project's axes (angle and scale): the lab flight moved by MARK
    np.testing.assert_allclose(f.x, BALL[:, 0] - MARK[0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(f.z, BALL[:, 1] - MARK[1], rtol=0, atol=1e-9)
    assert any("positions in the reference frame of 'Marke'" in n for n in f.notes)


def test_frames_without_a_mark_keep_the_last_origin_as_tracker_does(tmp_path):
    marked = FRAMES[(FRAMES % 4 == 1) | (FRAMES > START + 30)]  # marked now and then, from frame 5 on
    marked = marked[marked > START + 2]  # and not on the first three frames
    f = read_flight(_project(tmp_path, mark_frames=marked), track="ball")
    # Tracker's rule, computed here: origin = the mark on the last marked frame at or before, the
    # first mark before any; world = the project's map of (ball image - origin image) + its origin
    at = np.clip(np.searchsorted(marked, FRAMES, side="right") - 1, 0, None)
    k_origin = marked[at] - START
    bx, by = _image(BALL, FRAMES)
    ox = KEY.to_image_matrix() @ np.r_[MARK, 1.0]
    dx = bx - (ox[0] + PAN[k_origin, 0])
    dy = by - (ox[1] + PAN[k_origin, 1])
    a = np.radians(KEY.angle_deg)
    u, v = dx / KEY.xs, -dy / KEY.ys
    np.testing.assert_allclose(f.x, np.cos(a) * u + np.sin(a) * v, rtol=0, atol=1e-9)
    np.testing.assert_allclose(f.z, -np.sin(a) * u + np.cos(a) * v, rtol=0, atol=1e-9)
    off = np.hypot(f.x - (BALL[:, 0] - MARK[0]), f.z - (BALL[:, 1] - MARK[1]))
    assert np.max(off) > 0.01  # the carried origin is not where the mark would have been


def test_reference_frame_on_a_model_is_refused_and_a_missing_one_noted(tmp_path):
    model = ('        <property name="item" type="object">\n'
             '        <object class="org.opensourcephysics.cabrillo.tracker.DynamicParticle">\n'
             '            <property name="name" type="string">modelo A</property>\n'
             '        </object>\n        </property>\n')
    with pytest.raises(TrackingFileError, match=r"reference frame of 'modelo A', a DynamicParticle whose positions"):
        read_flight(_project(tmp_path, frame_name="modelo A", extra=model), track="ball")
    f = read_flight(_project(tmp_path, frame_name="gone"), track="ball", gravity_check=False)
    assert any("reference frame 'gone' but has no track of that name" in n for n in f.notes)
