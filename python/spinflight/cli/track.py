"""``spinflight track VIDEO``: ball positions from a side-on video, as the CSV ``compare``/``fit`` read."""

from __future__ import annotations

import argparse
import os
from typing import Any

from . import CommandError
from .options import finite_float, numbers, pair, print_json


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
    g = p.add_argument_group("calibration (one of --scale or --homography)")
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
    add_video_options(p, "background")
    p.add_argument("--reject-sigma", type=finite_float, default=6.0,
                   help="drop centres this many robust sigmas off the local parabola (default 6)")
    p.add_argument("--preview", metavar="FILE.png", help="draw the detections on a frame")
    p.add_argument("--preview-frame", type=int, metavar="FRAME", help="frame for --preview (default: mid-track)")
    p.add_argument("--json", action="store_true", help="print one JSON object (counts, calibration) to stdout")
    p.set_defaults(func=run)


def calibration_from(args: argparse.Namespace) -> Any:
    from ..video.calibration import homography_calibration, scale_calibration

    if args.scale and args.homography:
        raise CommandError("give either --scale or --homography, not both")
    if args.homography:
        if args.origin or args.vertical or args.leftward:
            raise CommandError("--origin, --vertical and --leftward go with --scale; a homography's points carry them")
        return homography_calibration(args.homography)
    if args.scale:
        return scale_calibration(args.scale, args.origin, args.vertical, args.leftward, args.origin_world)
    raise CommandError(
        "no calibration: give --scale U1,V1,U2,V2,METRES (two points a known distance apart) "
        "or --homography U,V,X,Z at least four times"
    )


def run(args: argparse.Namespace) -> int:
    need_opencv()
    from ..video.track import draw_preview, track_video

    calibration = calibration_from(args)
    result = track_video(
        args.video,
        calibration,
        fps=args.fps,
        settings=detector_settings(args),
        start=args.start,
        stop=args.end,
        progress=False if (args.no_progress or args.json) else None,
        reject_sigma=args.reject_sigma,
    )
    out = args.output or os.path.splitext(args.video)[0] + ".csv"
    if os.path.abspath(out) == os.path.abspath(args.video):
        raise CommandError(f"output {out!r} would overwrite the video: give -o FILE.csv")
    result.write_csv(out)
    if args.preview:
        draw_preview(result, args.video, args.preview, args.preview_frame)
    summary = result.summary()
    summary["output"] = out
    if args.preview:
        summary["preview"] = args.preview
    if args.json:
        print_json(summary)
        return 0
    print(f"video       {args.video}: {summary['frames']} frames, {result.width}x{result.height} px, "
          f"{result.fps:g} fps ({result.time_source})")
    print(f"ball        {summary['accepted']} frames tracked, {summary['rejected']} rejected as outliers, "
          f"{summary['missing']} without a ball; radius {summary['ball_radius_px']:.1f} px, "
          f"scatter {summary['track_residual_px']:.3g} px about the local parabola")
    print(f"calibration {calibration.describe()}")
    print(f"flight      t {result.t[0]:.4f}..{result.t[-1]:.4f} s, x {result.x.min():.3f}..{result.x.max():.3f} m, "
          f"z {result.z.min():.3f}..{result.z.max():.3f} m")
    for w in result.warnings:
        print(f"warning     {w}")
    print(f"wrote track to {out}")
    if args.preview:
        print(f"wrote preview to {args.preview}")
    return 0
