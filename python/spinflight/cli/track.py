"""``spinflight track VIDEO``: ball positions from a side-on video, as the CSV ``compare``/``fit`` read."""

from __future__ import annotations

import argparse
import math
import os
from typing import Any

from . import CommandError
from .options import finite_float, numbers, opencv_image_path, pair, print_json


def add_video_options(p: argparse.ArgumentParser, default_method: str) -> None:
    """Frame-rate, frame-range and ball-detection options shared by ``track`` and ``spin``."""
    g = p.add_argument_group("video")
    g.add_argument("--fps", type=finite_float, help="frame rate (default: the container's timestamps); "
                   "slow-motion phone videos often need the capture rate here, e.g. --fps 240")
    g.add_argument("--start", type=int, default=0, metavar="FRAME", help="first frame to use (default 0)")
    g.add_argument("--end", type=int, metavar="FRAME", help="stop before this frame (default: the last)")
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    g = p.add_argument_group("ball detection")
    g.add_argument("--method", choices=("background", "color"), default=default_method,
                   help=f"difference from the static background, or HSV colour (default {default_method})")
    g.add_argument("--hue", type=pair, metavar="LOW,HIGH",
                   help="ball hue range, OpenCV 0-180 (default for color: 20,50, optic yellow)")
    g.add_argument("--min-saturation", type=finite_float, default=70.0, help="least ball saturation 0-255 (default 70)")
    g.add_argument("--min-value", type=finite_float, default=60.0, help="least ball brightness 0-255 (default 60)")
    g.add_argument("--threshold", type=finite_float, help="background difference 0-255 counted as ball (default: from the noise)")
    g.add_argument("--min-radius", type=finite_float, default=1.5, help="smallest ball radius in px (default 1.5)")
    g.add_argument("--max-radius", type=finite_float, default=80.0, help="largest ball radius in px (default 80)")


def _ints(count: int, what: str) -> Any:
    def parse(text: str) -> list[int]:
        values = numbers(count, what)(text)
        if any(v != int(v) for v in values):
            raise argparse.ArgumentTypeError(f"{text!r} must be whole numbers {what}")
        return [int(v) for v in values]

    return parse


def seed_point(text: str) -> tuple[float, float, int | None]:
    """``U,V`` or ``U,V@FRAME``."""
    body, _, frame = text.partition("@")
    u, v = numbers(2, "U,V[@FRAME]")(body)
    if frame:
        try:
            f = int(frame)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: the frame after @ must be a whole number") from None
        if f < 0:
            raise argparse.ArgumentTypeError(f"{text!r}: the frame after @ must be >= 0")
        return u, v, f
    return u, v, None


def readout_option(text: str) -> tuple[float | str, str]:
    """``READOUT`` or ``READOUT,sensor|rows|columns`` (s), or ``auto``."""
    if text.strip().lower() == "auto":
        return "auto", "sensor"
    body, _, axis = text.partition(",")
    axis = axis.strip().lower() or "sensor"
    if axis not in ("sensor", "rows", "columns"):
        raise argparse.ArgumentTypeError(f"{text!r}: the readout direction after the comma must be sensor, rows or columns")
    value = finite_float(body)
    return value, axis


def add_track_options(p: argparse.ArgumentParser) -> None:
    """Options of ``track`` only: what automation cannot know about the scene."""
    g = p.add_argument_group("scene (where automation cannot know)")
    g.add_argument("--ball-colour", "--ball-color", metavar="COLOUR",
                   help="white, yellow, orange, red, green, blue, pink, an HSV sample H,S,V (OpenCV: H 0-180, "
                   "S and V 0-255), or sample:U,V@FRAME (the colour of the video there); thresholds follow from it")
    g.add_argument("--ball-radius", type=finite_float, metavar="PX", help="expected ball radius in px (default: learnt from the track)")
    g.add_argument("--ball-diameter", type=finite_float, metavar="M",
                   help="ball diameter in m: with the calibration, the expected radius in px")
    g.add_argument("--roi", type=_ints(4, "X0,Y0,X1,Y1"), metavar="X0,Y0,X1,Y1", help="search only this rectangle (px)")
    g.add_argument("--mask", metavar="FILE.png", help="image of the video's size; white (nonzero) regions are ignored")
    g.add_argument("--seed", type=seed_point, metavar="U,V[@FRAME]", help="the ball is here (in frame FRAME)")
    g.add_argument("--background", default="median", metavar="median|running|first:N",
                   help="background: median of frames over the range (default), a running average that follows "
                   "the light, or the median of the first N frames (before the ball and the thrower appear)")
    g.add_argument("--max-gap", type=int, metavar="FRAMES", help="empty frames in a row that end the flight (default 0.04 s of frames, >= 3)")
    g.add_argument("--max-memory", type=finite_float, default=512.0, metavar="MIB",
                   help="decoded frames held in memory (MiB, default 512); longer videos are decoded twice")
    g.add_argument("--progress", action="store_true", help="show the progress bar even when stderr is not a terminal")


def track_settings(args: argparse.Namespace) -> Any:
    from ..video.background import BackgroundSpec
    from ..video.colour import hue_range_colour, parse_colour
    from ..video.track import TrackSettings, read_mask

    colour, sample = (None, None)
    if args.ball_colour:
        if args.hue:
            raise CommandError("give either --ball-colour or --hue, not both")
        colour, sample = parse_colour(args.ball_colour)
    elif args.hue:
        colour = hue_range_colour(tuple(args.hue), args.min_saturation, args.min_value)
    ignore = None
    if args.mask:
        from ..video.detection import open_video

        cap, info = open_video(args.video)
        cap.release()
        ignore = read_mask(args.mask, info.width, info.height)
    if not math.isfinite(args.max_memory) or args.max_memory < 16:
        raise CommandError(f"--max-memory = {args.max_memory:g} MiB is not allowed: give at least 16")
    return TrackSettings(
        method=args.method, colour=colour, colour_sample=sample, threshold=args.threshold,
        min_radius=args.min_radius, max_radius=args.max_radius, ball_radius=args.ball_radius,
        ball_diameter=args.ball_diameter, roi=tuple(args.roi) if args.roi else None, ignore=ignore,
        seed=args.seed, background=BackgroundSpec.parse(args.background), max_gap=args.max_gap,
        memory=int(args.max_memory * 2**20),
    )


def detector_settings(args: argparse.Namespace) -> Any:
    from ..video.detection import DetectorSettings

    return DetectorSettings(
        method=args.method,
        hue=tuple(args.hue) if args.hue else None,
        min_saturation=args.min_saturation,
        min_value=args.min_value,
        threshold=args.threshold,
        min_radius=args.min_radius,
        max_radius=args.max_radius,
    )


def need_opencv() -> None:
    try:
        from ..video.detection import require_cv2

        require_cv2()
    except ImportError as exc:
        raise CommandError(str(exc)) from None


def register(sub: Any) -> None:
    p = sub.add_parser(
        "track",
        help="track the ball in a side-on video and write t, x, z in metres",
        description="Find the ball in every frame of a video filmed square to (or, with --homography, "
        "at an angle to) the flight plane, convert pixels to metres and write the CSV that "
        "'spinflight compare' and 'spinflight fit' read: t (s), x (m) along the flight, z (m) up. "
        "Pixel coordinates: u to the right, v down, as image editors show them. Needs OpenCV: "
        'pip install "spinflight[video]".',
    )
    p.add_argument("video", metavar="VIDEO", help="video file (anything OpenCV/FFmpeg decodes)")
    p.add_argument("-o", "--output", metavar="FILE.csv", help="CSV to write (default: VIDEO with .csv)")
    g = p.add_argument_group("calibration (one of --scale, --homography or --calibration)")
    g.add_argument("--scale", type=numbers(5, "U1,V1,U2,V2,DISTANCE"), metavar="U1,V1,U2,V2,M",
                   help="two pixel points a known distance (m) apart in the flight plane")
    g.add_argument("--origin", type=numbers(2, "U,V"), metavar="U,V", help="pixel of the world origin (default: the first scale point)")
    g.add_argument("--origin-world", type=numbers(2, "X,Z"), metavar="X,Z", default=[0.0, 0.0],
                   help="world position (m) of the origin pixel (default 0,0)")
    g.add_argument("--vertical", type=numbers(4, "U1,V1,U2,V2"), metavar="U1,V1,U2,V2",
                   help="two pixel points on a plumb line, the second higher (default: image up)")
    g.add_argument("--leftward", action="store_true", help="the ball flies to the left in the image")
    g.add_argument("--homography", type=numbers(4, "U,V,X,Z"), action="append", metavar="U,V,X,Z",
                   help="a pixel point and its world position (m) in the flight plane; give it at least 4 times")
    g.add_argument("--calibration", metavar="PROJECT.trk",
                   help="take origin, axes and scale from a Tracker project (.trk/.trz) of the same video "
                   "(and its frame rate when --fps is not given)")
    g.add_argument("--camera", metavar="FILE.json",
                   help="lens model from 'spinflight calibrate': centres and calibration points are undistorted")
    g.add_argument("--plane-offset", type=numbers(2, "OFFSET,DISTANCE"), metavar="OFFSET,DISTANCE",
                   help="the ball flies OFFSET m farther from the camera than the scale's plane (negative: nearer), "
                   "which is DISTANCE m from the camera; corrects the scale for the ball's plane")
    add_video_options(p, "background")
    add_track_options(p)
    p.add_argument("--rolling-shutter", type=readout_option, metavar="READOUT[,rows|columns]|auto",
                   help="the camera's rolling-shutter readout time in s, from the first sensor row to the last "
                   "(negative: the other way); the sensor's rows are the rows stored in the file, turned with "
                   "the frames when the file carries a rotation flag (a phone filming in portrait); ',rows' or "
                   "',columns' name the rows or columns as the frames are shown instead; each centre's time "
                   "becomes its row's (phones: 0.01-0.03 s; default 0, a global shutter); 'auto' measures it "
                   "from the bands that lamps on mains flicker leave under a rolling shutter (their spacing and "
                   "their roll from frame to frame)")
    p.add_argument("--fields", choices=("auto", "off", "top", "bottom"), default="auto",
                   help="interlaced video: auto (default: where the ball is combed, the frames are tracked again as "
                   "their two fields, each at its own time, in the order that follows the flight), off (woven "
                   "frames only), or top/bottom (fields, that one first); frame numbers then count fields")
    p.add_argument("--frames", metavar="FILE.csv", dest="frames_csv",
                   help="write one row per frame: status (ball/empty/outlier/hidden/repeat), candidates, chosen centre, score")
    p.add_argument("--reject-sigma", type=finite_float, default=6.0,
                   help="drop centres this many robust sigmas off the local parabola (default 6)")
    p.add_argument("--preview", type=opencv_image_path, metavar="FILE.png",
                   help="draw the detections on a frame, to exactly this file (PNG, JPEG, BMP, TIFF, WebP, PPM)")
    p.add_argument("--preview-frame", type=int, metavar="FRAME", help="frame for --preview (default: mid-track)")
    p.add_argument("--json", action="store_true", help="print one JSON object (counts, calibration) to stdout")
    p.set_defaults(func=run)


def calibration_from(args: argparse.Namespace) -> Any:
    from ..video.calibration import homography_calibration, scale_calibration

    given = [name for name, v in (("--scale", args.scale), ("--homography", args.homography), ("--calibration", args.calibration)) if v]
    if len(given) > 1:
        raise CommandError(f"give one of --scale, --homography or --calibration, not {' and '.join(given)}")
    if args.calibration:
        if args.origin or args.vertical or args.leftward:
            raise CommandError("--origin, --vertical and --leftward go with --scale; a Tracker project carries its own axes")
        from ..video.tracker_calibration import tracker_calibration

        return tracker_calibration(args.calibration)
    if args.homography:
        if args.origin or args.vertical or args.leftward:
            raise CommandError("--origin, --vertical and --leftward go with --scale; a homography's points carry them")
        return homography_calibration(args.homography)
    if args.scale:
        return scale_calibration(args.scale, args.origin, args.vertical, args.leftward, args.origin_world)
    raise CommandError(
        "no calibration: give --scale U1,V1,U2,V2,METRES (two points a known distance apart) "
        "or --homography U,V,X,Z at least four times, or --calibration PROJECT.trk"
    )


def run(args: argparse.Namespace) -> int:
    need_opencv()
    from ..video.track import draw_preview, track_video

    calibration = calibration_from(args)
    camera = None
    if args.camera:
        from ..video.lens import CameraModel

        camera = CameraModel.read(args.camera)
    out = args.output or os.path.splitext(args.video)[0] + ".csv"
    if os.path.abspath(out) == os.path.abspath(args.video):
        raise CommandError(f"output {out!r} would overwrite the video: give -o FILE.csv")
    fps = args.fps
    if fps is None and getattr(calibration, "frame_duration", None):
        fps = 1.0 / calibration.frame_duration
    result = track_video(
        args.video,
        calibration,
        fps=fps,
        settings=track_settings(args),
        start=args.start,
        stop=args.end,
        progress=False if (args.no_progress or args.json) else (True if args.progress else None),
        reject_sigma=args.reject_sigma,
        camera=camera,
        plane_offset=tuple(args.plane_offset) if args.plane_offset else None,
        rolling_shutter=args.rolling_shutter[0] if args.rolling_shutter else 0.0,
        readout_axis=args.rolling_shutter[1] if args.rolling_shutter else "sensor",
        fields=args.fields,
    )
    result.write_csv(out)
    if args.frames_csv:
        result.write_frames_csv(args.frames_csv)
    if args.preview:
        draw_preview(result, args.video, args.preview, args.preview_frame)
    summary = result.summary()
    summary["output"] = out
    if args.preview:
        summary["preview"] = args.preview
    if args.json:
        print_json(summary)
        return 0
    turned = f", turned {result.rotation} deg clockwise as the file asks" if result.rotation else ""
    print(f"video       {args.video}: {summary['frames']} frames, {result.width}x{result.height} px{turned}, "
          f"{result.fps:g} fps ({result.time_source})")
    print(f"ball        {summary['accepted']} frames tracked (frames {summary['first_tracked_frame']}..{summary['last_tracked_frame']}), "
          f"{summary['rejected']} with clutter only or an outlier, {summary['missing']} without any candidate; "
          f"radius {summary['ball_radius_px']:.1f} px, scatter {summary['track_residual_px']:.3g} px about the local parabola")
    empty = ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in summary["empty_frames"])
    print(f"empty       {empty or 'none'}")
    print(f"calibration {calibration.describe()}")
    if result.rolling_shutter:
        print(f"shutter     rolling, readout {result.rolling_shutter:g} s along the {result.readout_axis}: "
              "each centre's time is its row's")
    print(f"flight      t {result.t[0]:.4f}..{result.t[-1]:.4f} s, x {result.x.min():.3f}..{result.x.max():.3f} m, "
          f"z {result.z.min():.3f}..{result.z.max():.3f} m")
    for w in result.warnings:
        print(f"warning     {w}")
    print(f"wrote track to {out}")
    if args.frames_csv:
        print(f"wrote per-frame report to {args.frames_csv}")
    if args.preview:
        print(f"wrote preview to {args.preview}")
    return 0
