"""OptiTrack Motive's older CSV (format version 1.1: Motive 1.x, Arena), written as it is laid
out (learned from two public readers of it that agree on the layout): typed lines, ``comment``,
``info,version,1.1``, ``info,framecount``, ``info,rigidbodycount`` and the rigid body
definitions, ``righthanded``, then one ``frame`` line per frame holding the rigid bodies seen
(11 fields each) and the markers seen (x, y, z, id, name): a marker occluded is simply absent, a
marker without a label has an empty name and may come back under a new id, ``#`` marks an
invalid field. Metres, y up. From the scipy flight of test_tracking_mocap."""

from __future__ import annotations

import numpy as np
import pytest

from spinflight.tracking import TrackingFileError, read_flight
from test_tracking_mocap import P, RATE, T, _write

OCCLUDED = (40, 41, 42, 43)  # the ball is lost here, and comes back as marker id 9
BAD = 70  # a frame whose ball fields are written as '#'


def _motive11(left: bool = False) -> str:
    m = np.c_[P[:, 0], P[:, 2], -P[:, 1]]  # Motive: y up, right-handed
    if left:
        m[:, 2] = -m[:, 2]
    lines = ['comment,"OptiTrack Export Data"', "info,version,1.1", f"info,framecount,{T.size}",
             "info,rigidbodycount,1", "rigidbody,Bat,1,3,0.01,0.02,0.0,-0.01,0.0,0.02,0.0,0.0,-0.03",
             "lefthanded" if left else "righthanded"]
    for k, (t, q) in enumerate(zip(T, m)):
        rb = "1,0.410000,1.020000,-0.220000,0,0,0,1,0,0,0" if k % 5 else ""
        markers = ["0.400000,1.000000,-0.200000,3,Bat-Marker1"]
        if k not in OCCLUDED:
            ball_id = 7 if k < OCCLUDED[0] else 9
            xyz = "#,#,#" if k == BAD else ",".join(f"{v:.6f}" for v in q)
            markers.append(f"{xyz},{ball_id},")
        head = f"frame,{k},{t:.8f},{1 if rb else 0}" + (f",{rb}" if rb else "")
        lines.append(f"{head},{len(markers)}," + ",".join(markers))
        if k == 3:
            lines.append("rigidbody,3,0.01250000,Bat,1,1,3,0.4,1.0,-0.2,0.41,1.02,-0.21,1,1,1,0.9,0.9,0.9,0.0004")
    return "\n".join(lines) + "\n"


def test_motive_11_reads_the_unnamed_ball_by_its_ids(tmp_path):
    path = _write(tmp_path, "Take 2013-05-02.csv", _motive11(), newline="\r\n")
    with pytest.raises(TrackingFileError, match=r"4 objects: 'Bat-Marker1' \(marker\), 'id 7' \(marker\), 'Bat' \(rigid body\), 'id 9' \(marker\)"):
        read_flight(path)
    with pytest.raises(TrackingFileError, match=r"pieces 'id 7' and 'Bat-Marker1' are both seen"):
        read_flight(path, object="7+Bat-Marker1")
    f = read_flight(path, object="7+9")
    keep = np.setdiff1d(np.arange(T.size), OCCLUDED + (BAD,))
    assert f.format == "motive" and f.is_3d and f.axes == ("z", "x", "y")
    np.testing.assert_allclose(f.t, T[keep], rtol=0, atol=1e-8)
    # the data's own axes: level x = Motive z = -lab y, level y = Motive x, level z = Motive y
    np.testing.assert_allclose(np.c_[f.x, f.y, f.z], np.c_[-P[keep, 1], P[keep, 0], P[keep, 2]], rtol=0, atol=6e-7)
    assert any("format 1.1 (one line per frame)" in n and "metres" in n for n in f.notes)
    assert any("'id 7' (40 frames), 'id 9' (" in n for n in f.notes)
    r = read_flight(path, object="Bat")
    assert len(r) == int(np.count_nonzero(np.arange(T.size) % 5))


def test_motive_11_left_handed_export_is_made_right_handed(tmp_path):
    a = read_flight(_write(tmp_path, "r.csv", _motive11()), object="7+9")
    b = read_flight(_write(tmp_path, "l.csv", _motive11(left=True)), object="7+9")
    np.testing.assert_allclose(np.c_[b.x, b.y, b.z], np.c_[a.x, a.y, a.z], rtol=0, atol=1e-12)
    assert any("left-handed" in n for n in b.notes)


def test_motive_11_damaged_frame_line_is_one_clear_error(tmp_path):
    lines = _motive11().splitlines()
    lines[20] = lines[20].rsplit(",", 7)[0]  # cut inside the markers
    with pytest.raises(TrackingFileError, match=r":21: Motive 1.1 frame line cut short or damaged"):
        read_flight(_write(tmp_path, "cut.csv", "\n".join(lines) + "\n"), object="7+9")
