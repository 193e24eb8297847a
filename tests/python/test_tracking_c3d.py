"""C3D files written by an independent implementation (the `c3d` package's Writer) from the
scipy flight of test_tracking_mocap, read by spinflight's own C3D reader.

Float and integer point data (the integer kind quantised to the scale), a start frame > 1,
points not seen on some frames (residual -1), camera masks, Y_SCREEN giving the up axis
(``+Z`` as Vicon and QTM write, ``+Y`` as Motive writes), several points to choose from, and
damaged files: a processor type C3D does not know, a file cut short.
"""

from __future__ import annotations

import io
import warnings

import c3d
import numpy as np
import pytest

from spinflight.cli import main
from spinflight.tracking import TrackingFileError, fit, read_flight
from test_tracking_mocap import LAB_TURN, P, RATE, SPIN_RPM, T  # noqa: F401

GAPS = (9, 10, 11, 50)


def _c3d_bytes(positions_mm: np.ndarray, scale: float = -1.0, y_screen: str = "+Z", first: int = 11) -> bytes:
    w = c3d.Writer(point_rate=RATE, point_scale=scale)
    w.set_point_labels(["Wand:Tip", "Ball:Ball"])
    frames = []
    for k, p in enumerate(positions_mm):
        pts = np.zeros((2, 5))
        pts[0, :3] = [120.0, -340.0, 15.0]
        pts[0, 3], pts[0, 4] = 0.6, 0b0110
        if k in GAPS:
            pts[1, 3] = -1.0
        else:
            pts[1, :3] = p
            pts[1, 3], pts[1, 4] = 1.0 + (k % 3), 0b1011  # residual in units of the scale, 3 cameras
        frames.append((pts, np.zeros((0, 0))))
    w.add_frames(frames)
    w.set_start_frame(first)
    w.set_screen_axis("+X", y_screen)
    out = io.BytesIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the writer's own note that there are no analog data
        w.write(out)
    return out.getvalue()


KEEP = np.setdiff1d(np.arange(T.size), GAPS)


def test_float_c3d_z_up(tmp_path):
    path = tmp_path / "trial.c3d"
    path.write_bytes(_c3d_bytes(P * 1000.0))
    f = read_flight(path, object="Ball")
    assert f.format == "c3d" and f.axes == ("x", "y", "z") and f.is_3d
    np.testing.assert_allclose(f.t, (11 + KEEP) / RATE, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.c_[f.x, f.y, f.z], P[KEEP], rtol=0, atol=3e-7)  # float32 of mm
    assert any("4 frames where 'Ball:Ball' was not seen" in n for n in f.notes)
    assert any("up axis z from the file's POINT:Y_SCREEN +Z" in n for n in f.notes)


def test_integer_c3d_quantised_to_its_scale(tmp_path):
    path = tmp_path / "int.c3d"
    # 16-bit integers times 0.25 mm reach +-8.19 m (the flight spans 7.3 m)
    path.write_bytes(_c3d_bytes(P * 1000.0, scale=0.25))
    f = read_flight(path, object="ball")
    # the writer truncates to whole steps of 0.25 mm
    np.testing.assert_allclose(np.c_[f.x, f.y, f.z], P[KEEP], rtol=0, atol=2.5e-4 + 1e-9)
    assert np.max(np.abs(np.c_[f.x, f.y, f.z] - P[KEEP])) > 1e-5  # really quantised: not the float path
    assert any("integer data in mm" in n for n in f.notes)


def test_y_up_c3d_from_its_screen_axes(tmp_path):
    # Motive's frame: (X, Y, Z) = (lab y, lab z, lab x)
    path = tmp_path / "motive.c3d"
    path.write_bytes(_c3d_bytes(np.c_[P[:, 1], P[:, 2], P[:, 0]] * 1000.0, y_screen="+Y"))
    f = read_flight(path, object="Ball")
    assert f.axes == ("z", "x", "y")
    np.testing.assert_allclose(np.c_[f.x, f.y, f.z], P[KEEP], rtol=0, atol=3e-7)
    # told z up against the data: refused with the axis the marks show
    with pytest.raises(TrackingFileError, match=r"up axis z \(as given\) contradicts the data: gravity points along -y"):
        read_flight(path, object="Ball", vertical="z")


def test_fit_on_the_c3d_recovers_the_scipy_launch(tmp_path):
    path = tmp_path / "trial.c3d"
    path.write_bytes(_c3d_bytes(P * 1000.0))
    r = fit(read_flight(path, object="Ball"), ["speed", "angle", "height", "t0", "azimuth"], "paper",
            spin_vector=list(SPIN_RPM))
    assert r.rms < 2e-5
    assert abs(r.value("speed") - 14.0) < 2e-4 and abs(r.value("azimuth") - 37.0) < 2e-3
    assert abs(r.value("t0") - 11 / RATE) < 2e-5


def test_c3d_choice_and_damage_one_line(tmp_path, capsys):
    data = _c3d_bytes(P * 1000.0)
    path = tmp_path / "trial.c3d"
    path.write_bytes(data)
    with pytest.raises(TrackingFileError, match=r"2 points: 'Wand:Tip', 'Ball:Ball'; choose one with --object"):
        read_flight(path)
    assert main(["compare", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    with pytest.raises(TrackingFileError, match="frame_rate = 100.0: a C3D file gives its own rate"):
        read_flight(path, object="Ball", frame_rate=100.0)
    # the processor byte of the parameter section (block 2 here) set to no processor C3D knows
    # (DEC and MIPS files are read: test_tracking_c3d_processors.py)
    start = (data[0] - 1) * 512
    odd = bytearray(data)
    odd[start + 3] = 99
    (tmp_path / "odd.c3d").write_bytes(bytes(odd))
    with pytest.raises(TrackingFileError, match=r"processor type 99: not one of 84 \(Intel\), 85 \(DEC\), 86 \(MIPS\)"):
        read_flight(tmp_path / "odd.c3d", object="Ball")
    (tmp_path / "cut.c3d").write_bytes(data[: len(data) // 2])
    with pytest.raises(TrackingFileError, match=r"the file ends after \d+ of its 132 frames"):
        read_flight(tmp_path / "cut.c3d", object="Ball")


def test_damaged_c3d_bytes_give_one_clear_error(tmp_path):
    # bytes changed in the header, the parameters and the data, and random files with the key:
    # the reader says what is wrong (TrackingFileError) and never raises anything else
    good = _c3d_bytes(P * 1000.0)
    rng = np.random.default_rng(4)
    path = tmp_path / "damaged.c3d"
    for i in range(300):
        if i % 3 == 0:
            b = bytearray([2, 0x50]) + bytearray(rng.integers(0, 256, int(rng.integers(510, 5000)), dtype=np.uint8).tobytes())
        else:
            b = bytearray(good)
            for _ in range(int(rng.integers(1, 20))):
                k = int(rng.integers(0, 1600 if i % 3 == 1 else len(b)))
                b[k] = int(rng.integers(0, 256))
        path.write_bytes(bytes(b))
        try:
            read_flight(path, object="Ball")
        except TrackingFileError:
            pass


def test_c3d_pieces_of_one_track_joined(tmp_path):
    # Ball:Ball seen up to frame index 59, the same ball as Wand:Tip from 60 on (a relabelled piece)
    w = c3d.Writer(point_rate=RATE, point_scale=-1.0)
    w.set_point_labels(["Ball", "Ball2"])
    frames = []
    for k, p in enumerate(P * 1000.0):
        pts = np.zeros((2, 5))
        pts[:, 3] = -1.0
        j = 0 if k < 60 else 1
        pts[j, :3], pts[j, 3], pts[j, 4] = p, 1.0, 0b11
        frames.append((pts, np.zeros((0, 0))))
    w.add_frames(frames)
    w.set_screen_axis("+X", "+Z")
    out = io.BytesIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        w.write(out)
    path = tmp_path / "pieces.c3d"
    path.write_bytes(out.getvalue())
    f = read_flight(path, object="Ball+Ball2")
    np.testing.assert_allclose(np.c_[f.x, f.y, f.z], P, rtol=0, atol=3e-7)
    np.testing.assert_allclose(f.t, np.arange(1, T.size + 1) / RATE, atol=1e-12)
    with pytest.raises(TrackingFileError, match="a piece is named twice"):
        read_flight(path, object="Ball+ball")
