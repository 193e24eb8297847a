"""``spinflight track`` on clips made the way phones make them: H.264 at a low bitrate with
B-frames, a variable frame rate, Matroska's whole-millisecond timestamps, a portrait phone's
rotation flag, interlaced frames (two fields), and frames the camera dropped without a copy.

The clips are :func:`spinflight.video.scene.toss_video` (a white 40 mm ball tossed in front of a
metre stick, 640 x 480), rendered at known times and re-encoded by a real encoder: the static
ffmpeg that the ``imageio-ffmpeg`` wheel ships (a test dependency only; the tracker reads
through OpenCV). The truth is the renderer's: each frame's time and the ball's centre.
"""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")
imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")

from spinflight.cli import main  # noqa: E402
from spinflight.video import scene  # noqa: E402
from spinflight.video.detection import open_video  # noqa: E402

FPS = 30.0


def ffmpeg(*args: str) -> None:
    done = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y", *args],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


def h264(src: str, out: str, *extra: str, bitrate: str = "400k") -> None:
    """A phone-like H.264: x264 at ``bitrate`` with up to 3 B-frames, 4:2:0."""
    ffmpeg("-i", src, *extra, "-c:v", "libx264", "-b:v", bitrate, "-bf", "3", "-pix_fmt", "yuv420p", out)


def retimed(src: str, out: str, expr: str) -> None:
    """``src`` with each frame N stamped at ``expr`` seconds (an ffmpeg expression in N), kept
    at 1/90000 s (the encoder would otherwise round the stamps to the input's 1/30 s)."""
    h264(src, out, "-vf", f"settb=1/90000,setpts='({expr})/TB'", "-fps_mode", "passthrough",
         "-enc_time_base", "1/90000", "-video_track_timescale", "90000")


def stamps(path: str) -> np.ndarray:
    cap = cv2.VideoCapture(path)
    out = []
    while cap.read()[0]:
        out.append(cap.get(cv2.CAP_PROP_POS_MSEC) / 1e3)
    cap.release()
    return np.array(out)


def track(path, scale, tmp_path, capsys, *extra, fps: float | None = FPS):
    out, frames = tmp_path / "track.csv", tmp_path / "frames.csv"
    args = ["track", path, "--scale", scale, "-o", str(out), "--frames", str(frames), "--json", *extra]
    if fps is not None:
        args += ["--fps", f"{fps:g}"]
    assert main(args) == 0
    summary = json.loads(capsys.readouterr().out)
    rows = np.genfromtxt(frames, delimiter=",", names=True, dtype=None, encoding=None)
    data = np.genfromtxt(out, delimiter=",", comments="#")
    data = data[np.isfinite(data[:, 0])]
    assert main(["fit", str(out), "--free", "speed,angle,height,t0,gravity", "--spin", "0",
                 "--diameter", "0.04", "--mass", "0.04", "--json"]) == 0
    g = json.loads(capsys.readouterr().out)["parameters"]["gravity"]
    ball = rows["status"] == "ball"
    return {"summary": summary, "rows": rows, "frames": rows["frame"][ball], "t": data[:, 0],
            "uv": np.column_stack([rows["u_px"][ball], rows["v_px"][ball]]), "g": g["value"], "g_err": g["stderr"]}


def scale_of(truth) -> str:
    return ",".join(f"{v:g}" for v in truth["scale"])


def assert_g(s, limit=0.005):
    print(f"g {s['g']:.4f} +- {s['g_err']:.4f}")
    assert abs(s["g"] - 9.81) < max(3.0 * s["g_err"], 0.002 * 9.81) and abs(s["g"] - 9.81) < limit * 9.81


# A variable frame rate as a phone's in dim light: some intervals longer, by 12, 33, 20 and 8 ms.
VFR_STEPS = ((8, 0.012), (15, 1.0 / 30.0), (24, 0.020), (33, 0.008))


@pytest.fixture(scope="module")
def vfr(tmp_path_factory):
    d = tmp_path_factory.mktemp("vfr")
    n = 44
    times = np.arange(n) / FPS + sum(e * (np.arange(n) > k) for k, e in VFR_STEPS)
    src = str(d / "src.avi")
    truth = scene.toss_video(src, frame_times=times)
    out = str(d / "vfr.mp4")
    retimed(src, out, "N/30" + "".join(f"+gt(N,{k})*{e:.12f}" for k, e in VFR_STEPS))
    return out, truth


def test_variable_frame_rate_h264_with_b_frames(vfr, tmp_path, capsys):
    path, truth = vfr
    # The stored stamps are the render's times (B-frames are decoded in display order).
    assert np.max(np.abs(stamps(path) - truth["t"])) < 1e-4
    s = track(path, scale_of(truth), tmp_path, capsys, fps=None)
    assert s["summary"]["time_source"] == "container timestamps"
    assert np.max(np.abs(s["t"] - truth["t_centre"][s["frames"]])) < 1e-4
    err = np.hypot(*(s["uv"] - truth["pixel"][s["frames"]]).T)
    assert int(truth["visible"][s["frames"]].sum()) >= int(truth["visible"].sum()) - 1 and float(np.max(err)) < 2.5
    assert_g(s)


def test_fps_over_a_variable_frame_rate_is_an_error_not_a_crash(vfr, tmp_path, capsys):
    # Even times over this clip put the ball off its flight by up to 73 ms of motion: no
    # consistent track. Before, an empty track crashed the summary (IndexError).
    path, truth = vfr
    code = main(["track", path, "--scale", scale_of(truth), "--fps", "30", "-o", str(tmp_path / "t.csv")])
    err = capsys.readouterr().err
    assert code == 2
    assert "do not follow one free flight" in err and "leave --fps out" in err and "Traceback" not in err


def test_matroska_millisecond_stamps_of_an_even_rate(tmp_path, capsys):
    # Matroska stores whole milliseconds: 30 fps reads as 0, 33, 67, 100 ms (+-1/3 ms, half a
    # pixel at this ball's speed). An even rate is read through the rounding.
    src = str(tmp_path / "src.avi")
    truth = scene.toss_video(src, duration=0.8)
    out = str(tmp_path / "clip.mkv")
    h264(src, out)
    raw = stamps(out)
    assert np.max(np.abs(raw - truth["t"])) > 2e-4  # the rounding is there
    s = track(out, scale_of(truth), tmp_path, capsys, fps=None)
    assert "1 ms rounding" in s["summary"]["time_source"]
    assert np.max(np.abs(s["t"] - truth["t"][s["frames"]])) < 1e-6


@pytest.fixture(scope="module")
def rolling(tmp_path_factory):
    d = tmp_path_factory.mktemp("portrait")
    src = str(d / "src.avi")
    return d, src, scene.toss_video(src, readout=0.030)


@pytest.mark.parametrize("turn", [90, -90])
def test_portrait_phone_rotation_flag(rolling, tmp_path, capsys, turn):
    # The sensor's frames are stored as rendered (landscape, read top row to bottom row in
    # 30 ms); the file asks players to show them turned. OpenCV turns them: the calibration
    # is given on the turned frames, and the readout, a property of the sensor, must follow
    # the turn (it runs along the turned frame's columns).
    d, src, truth = rolling
    plain = str(d / "plain.mp4")
    if not (d / "plain.mp4").exists():
        h264(src, plain)
    path = str(d / f"turn{turn}.mp4")
    ffmpeg("-display_rotation", str(turn), "-i", plain, "-c", "copy", path)
    w, h = 640, 480
    cap, info = open_video(path)
    cap.release()
    assert (info.width, info.height) == (h, w) and info.rotation == (270 if turn == 90 else 90)

    def shown(p):  # a stored (sensor) pixel in the turned frame, from where OpenCV puts corners
        u, v = np.asarray(p, dtype=float).T
        return np.column_stack([v, w - 1 - u] if info.rotation == 270 else [h - 1 - v, u])

    sc = truth["scale"]
    a, b = shown([[sc[0], sc[1]], [sc[2], sc[3]]])
    scale = f"{a[0]:g},{a[1]:g},{b[0]:g},{b[1]:g},1"
    vertical = f"{a[0]:g},{a[1]:g},{b[0]:g},{b[1]:g}"  # the stick stands plumb in the scene
    s = track(path, scale, tmp_path, capsys, "--vertical", vertical, "--rolling-shutter", "0.03")
    assert s["summary"]["rotation_deg"] == info.rotation and s["summary"]["readout_axis"] == "columns"
    err = np.hypot(*(s["uv"] - shown(truth["pixel"][s["frames"]])).T)
    assert float(np.max(err)) < 2.5
    # Each centre's time is that of its sensor row (2 rows' worth of error at most).
    assert np.max(np.abs(s["t"] - truth["t_centre"][s["frames"]])) < 0.030 * 2.5 / 479
    assert_g(s)


def test_h264_at_a_low_bitrate(rolling, tmp_path, capsys):
    # 300 kbit/s at 640 x 480 (0.03 bit per pixel, below a messaging app's re-encode): blocks and
    # ringing round the ball; the centres stay within 2 px and g within 0.5 %.
    d, _, _ = rolling
    src = str(d / "steady.avi")
    truth = scene.toss_video(src)
    out = str(tmp_path / "low.mp4")
    h264(src, out, bitrate="300k")
    s = track(out, scale_of(truth), tmp_path, capsys)
    err = np.hypot(*(s["uv"] - truth["pixel"][s["frames"]]).T)
    assert int(truth["visible"][s["frames"]].sum()) >= int(truth["visible"].sum()) - 1 and float(np.max(err)) < 2.0
    assert_g(s)


def test_interlaced_clip_is_tracked_field_by_field(tmp_path, capsys):
    # Fields rendered at 60 per second and woven by ffmpeg's tinterlace into 30 interlaced
    # frames, bottom field first (as DV), x264 in interlaced mode: the ball is combed; the
    # frames are tracked again as fields, each at its own time (1/60 s apart), in the order
    # that follows the flight. The truth is each field's render.
    src = str(tmp_path / "fields.avi")
    fields = scene.toss_video(src, fps=60.0)
    woven = str(tmp_path / "woven.mp4")
    ffmpeg("-i", src, "-vf", "tinterlace=mode=interleave_bottom,setfield=bff", "-c:v", "libx264", "-flags", "+ilme+ildct",
           "-x264opts", "bff=1", "-b:v", "1500k", "-pix_fmt", "yuv420p", woven)
    s = track(woven, scale_of(fields), tmp_path, capsys)
    summary = s["summary"]
    assert summary["interlaced"] and summary["fields"] == "bottom" and summary["fps"] == 60.0
    assert any("interlaced video" in w and "bottom field first follows the flight" in w for w in summary["warnings"])
    assert np.max(np.abs(s["t"] - fields["t_centre"][s["frames"]])) < 1e-9
    err = np.hypot(*(s["uv"] - fields["pixel"][s["frames"]]).T)
    visible = int(fields["visible"][: 2 * (len(fields["t"]) // 2)].sum())
    print(f"fields: {int(fields['visible'][s['frames']].sum())}/{visible} found, {float(np.sqrt(np.mean(err ** 2))):.2f} px RMS")
    assert int(fields["visible"][s["frames"]].sum()) >= visible - 2
    assert float(np.sqrt(np.mean(err ** 2))) < 1.0 and float(np.max(err)) < 2.5
    # Within 0.5 %, not 3 sigma: this scene at 60 fps sits 0.35 % low when filmed progressive
    # too (9.775 +- 0.005: the centres near the release are pulled by the hand by up to 1 px).
    print(f"g {s['g']:.4f} +- {s['g_err']:.4f}")
    assert abs(s["g"] - 9.81) < 0.005 * 9.81
    # (A progressive clip of the scene is not taken for interlaced: test_video_clock.py.)


def test_inter_coded_frames_are_not_taken_for_copies(tmp_path, capsys):
    # x264 keeps the still background of the frame before in new frames (skipped blocks), so a
    # new frame's mean change can be as small as a copy's: the ball moving in it tells them
    # apart. Before, frame 4 of this clip (the bat just after the hit, 120 fps) was dropped as a
    # copy. Copies made by the renderer and encoded the same way are still found.
    src = str(tmp_path / "bat.avi")
    truth = scene.cluttered_flight_video(src, colour="white", radius=6, exposure=1 / 150, bat=True)
    out = str(tmp_path / "bat.mp4")
    h264(src, out, bitrate="600k")
    s = track(out, scale_of(truth), tmp_path, capsys, fps=120.0)
    assert "repeat" not in set(s["rows"]["status"]) and not any("copies" in w for w in s["summary"]["warnings"])
    err = np.hypot(*(s["uv"] - truth["pixel"][s["frames"]]).T)
    assert int(truth["visible"][s["frames"]].sum()) >= 41 and float(np.max(err)) < 2.0
    capsys.readouterr()
    src = str(tmp_path / "copies.avi")
    truth = scene.toss_video(src, repeat=(20, 27))
    out = str(tmp_path / "copies.mp4")
    h264(src, out)
    s = track(out, scale_of(truth), tmp_path, capsys)
    rows = s["rows"]
    repeats = rows["frame"][rows["status"] == "repeat"].tolist()
    # (Before the hand rises into view nothing moves, and x264 codes such frames as near
    # copies too: they are taken for copies, which costs no flight.)
    assert sorted(f for f in repeats if truth["visible"][f] or truth["repeated"][f]) == [20, 27]
    assert all(f < int(np.flatnonzero(truth["visible"])[0]) for f in repeats if f not in (20, 27))
