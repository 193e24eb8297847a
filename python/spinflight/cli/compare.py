"""``spinflight compare``: a tracked flight against the model run from its own initial state."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ..tracking.compare import SPIN_UNITS, Comparison, compare, spin_to_rpm
from ..tracking.initial_state import METHODS
from ..tracking.readers import FORMATS, TrackedFlight, read_flight
from ..tracking.outliers import OutlierReport, drop_outliers, find_outliers
from ..tracking.segments import Segmentation, parse_time_range, select
from .options import add_model_options, add_output_options, finite_float, model_params, report, vector3

DEVIATIONS_HELP = (
    "Deviations: max_dx is the largest horizontal deviation (3D: horizontal distance), max_dz the "
    "largest vertical one; max_dx_pct and max_dz_pct are percentages of the flight's horizontal "
    "extent and of its vertical extent (max z - min z of the data), so they do not depend on where "
    "the data's origin is."
)
SPIN_HELP = (
    "Spin: --spin is the rate about the default axis (+ topspin); --spin-vector gives the angular "
    "velocity in the data's own frame, so side and gyro spin are modelled. With --aero constant only "
    "the spin's direction matters (C_L does not depend on the rate)."
)


def _time_range(text: str) -> tuple[float, float]:
    try:
        return parse_time_range(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _segment(text: str) -> int | str:
    if text.strip().lower() == "all":
        return "all"
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a segment number (1, 2, ...) or 'all'") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"segment {value} does not exist: segments are numbered from 1")
    return value


def add_tracking_options(parser: argparse.ArgumentParser) -> None:
    """How to read the files and estimate the launch (shared with ``spinflight fit``)."""
    g = parser.add_argument_group("tracked data")
    g.add_argument("--format", choices=FORMATS, help="text table format (default: detected; Tracker projects "
                   ".trk/.trz and binary files are recognised by their content)")
    g.add_argument("--track", metavar="NAME", help="point track of a Tracker project (needed when several have marks); for a Tracker "
                        "export with tracks side by side, the track's data set")
    g.add_argument("--columns", metavar="NAMES",
                   help="names of the columns of a file without a header, in order, e.g. t,x,y,z or -,t,x,z "
                        "(- ignores a column; units as in t (ms)); with a header: which of t,x,y,z to use. "
                        "With three coordinates the comparison is 3D")
    g.add_argument("--vertical", metavar="AXIS",
                   help="the up axis or column: z, y, x, an axis pointing down as -y (write --vertical=-y; "
                        "a camera frame with y down), or a header (default: z, else y; y for OptiTrack Motive). "
                        "A choice the data contradict (gravity along another axis) is refused with the axis they show")
    g.add_argument("--object", metavar="ID",
                   help="the object to read from a table holding several: a value of its id column (id, object, "
                        "marker, ...) or a marker / rigid body / point name of a Vicon, Motive, Qualisys or C3D file; needed "
                        "when there are several")
    g.add_argument("--data-set", metavar="NAME", help="Logger Pro data set (default: Latest, else the first)")
    g.add_argument("--reject", action="append", metavar="COLUMN>LIMIT",
                   help="leave out the rows whose value in a quality column is above (>) or below (<) the limit, "
                        "in that column's unit, e.g. --reject 'residual>2' (mm in a C3D file), --reject 'cameras<2', "
                        "--reject 'reprojection_error>1.5'; may be repeated. Quality columns found are described "
                        "in the notes but used only when asked")
    g.add_argument("--frame-rate", type=finite_float, metavar="FPS",
                   help="frames per second of a table timed by a frame-number column (frame) instead of t, or of "
                        "one whose rows are frames (DLTdv and Argus -xyzpts.csv)")
    g.add_argument("--no-gravity-check", dest="gravity_check", action="store_false",
                   help="do not check the up axis and unit-less lengths against the marks' own acceleration (a flight "
                        "that truly moves otherwise: a ball on a tilted table); by default both checks run, and the notes "
                        "say when they were skipped")
    g.add_argument("--initial", choices=METHODS, default="fit",
                   help="launch estimate: fit = cubic over the first 0.3 s (default), "
                        "paper = mean derivative over the first four points")
    g.add_argument("--ground", type=finite_float, metavar="Z",
                   help="height of the ground in the data's frame (m): contact there ends the model's flight "
                        "(default: no ground, the model runs over the data's whole time span)")
    g.add_argument("--segment", type=_segment, metavar="N|all",
                   help="free-flight segment between bounces (numbered from 1; default: the first), or all "
                        "(fit: one fit, aerodynamics shared, launch state per segment)")
    g.add_argument("--time-range", type=_time_range, metavar="T0:T1",
                   help="use only the points with T0 <= t <= T1 (s, the data's clock; either side may be empty)")
    g.add_argument("--outliers", choices=("drop", "keep"), default="drop",
                   help="points a tracker got wrong (a spike, a few frames on another object, a jump to "
                        "something else), found from the frame-to-frame steps: drop (default) leaves them out "
                        "and says which, keep uses every point and only reports them")
    g = parser.add_argument_group("spin and wind (the launch itself comes from the data)")
    g.add_argument("--spin", type=finite_float, help="spin rate about the default axis (+ topspin; in --spin-units; "
                   "default: the preset's)")
    g.add_argument("--spin-vector", type=vector3, metavar="WX,WY,WZ",
                   help="angular velocity in the data's own frame (in --spin-units; write --spin-vector=-100,2000,0 when the first component is negative)")
    g.add_argument("--spin-units", choices=tuple(SPIN_UNITS), default="rpm",
                   help="units of --spin and --spin-vector (default rpm)")
    g.add_argument("--wind", type=vector3, metavar="X,Y,Z", help="wind velocity (m/s, the model's frame)")


def read_flights(
    args: argparse.Namespace, paths: list[str]
) -> tuple[list[TrackedFlight], list[Segmentation], list[tuple[str, OutlierReport]]]:
    """Every flight to use (one per file, or one per segment with --segment all), each file's
    segmentation, and the outliers found in each flight (with --outliers drop they are left
    out; the reports say so)."""
    flights: list[TrackedFlight] = []
    segs: list[Segmentation] = []
    reports: list[tuple[str, OutlierReport]] = []
    for p in paths:
        f = read_flight(p, format=args.format, vertical=args.vertical, data_set=args.data_set,
                        columns=args.columns, track=args.track, object=args.object, frame_rate=args.frame_rate,
                        reject=getattr(args, "reject", None), gravity_check=getattr(args, "gravity_check", True))
        chosen, seg = select(f, args.segment, args.time_range)
        for c in chosen:
            # with --weight the points' stated noise tells a poor point from a mistracked one
            sigma = None
            if getattr(args, "weight", None):
                from ..tracking.fit import point_weights

                sigma = 1.0 / np.sqrt(point_weights(c, args.weight)[0])
            if getattr(args, "outliers", "drop") == "drop":
                c, found = drop_outliers(c, sigma)
            else:
                found = find_outliers(c, sigma)
            flights.append(c)
            reports.append((c.name, found))
        segs.append(seg)
    return flights, segs, reports


def describe_outliers(reports: Sequence[tuple[str, OutlierReport]], keep: bool) -> list[str]:
    """Text lines for the flights where points were found off the track."""
    lines = []
    for name, r in reports:
        if r:
            lines.append(f"outliers {name}: {r.describe(dropped=not keep)}")
    return lines


def model_options(args: argparse.Namespace) -> dict[str, Any]:
    params = model_params(args)
    if getattr(args, "spin", None) is not None:
        if getattr(args, "spin_vector", None) is not None:
            raise ValueError("--spin and --spin-vector both given: use one")
        params["spin"] = spin_to_rpm(args.spin, args.spin_units)
    if getattr(args, "wind", None) is not None:
        params["wind"] = args.wind
    return params


def spin_vector(args: argparse.Namespace) -> list[float] | None:
    if getattr(args, "spin_vector", None) is None:
        return None
    return spin_to_rpm(list(args.spin_vector), args.spin_units)


def draw_comparisons(comparisons: Sequence[Comparison], title: str | None = None) -> Callable[[str], None]:
    """``--plot`` of compare and fit (matplotlib is imported only when a figure is drawn)."""

    def draw(path: str) -> None:
        from ..tracking.plots import plot_comparisons

        plot_comparisons(comparisons, path, title=title)

    return draw


def register(sub: Any) -> None:
    p = sub.add_parser(
        "compare",
        help="compare a tracked flight with the model",
        description="Read a tracked flight (Tracker project .trk/.trz, Logger Pro text export, Tracker "
        "export, Vicon / OptiTrack Motive CSV, Qualisys TSV, C3D, CSV or a headerless table with --columns; "
        "2D t,x,z or 3D t,x,y,z), estimate its launch "
        "speed, angle, height, time (and azimuth in 3D), run the model from there over the data's time "
        "span and report the largest horizontal and vertical deviations at the measured times, the RMS "
        "and the coefficient model's validity. " + DEVIATIONS_HELP + " " + SPIN_HELP,
    )
    p.add_argument("file", metavar="FILE", help="tracked flight")
    add_tracking_options(p)
    add_model_options(p, launch=False)
    add_output_options(p)
    p.set_defaults(func=run)


def describe_flight(flight: TrackedFlight) -> str:
    extra = f", data set {flight.data_set}" if flight.data_set else ""
    extra += f", track {flight.track}" if flight.track else ""
    skipped = f", {flight.skipped} rows with empty or NaN cells skipped" if flight.skipped else ""
    dims = "3D" if flight.is_3d else "2D"
    up = flight.axes[-1]
    return (f"{flight.source} ({flight.format}{extra}): {len(flight)} points, {dims}, "
            f"columns {', '.join(flight.columns)} ({up} up){skipped}")


def describe_segments(seg: Segmentation) -> str | None:
    return None if not seg.bounces else f"bounces  {seg.describe()}"


def summary(c: Comparison) -> str:
    i, d, p = c.initial, c.deviations, c.parameters
    s = i.stderr
    how = "four-point mean derivative (paper)" if i.method == "paper" else f"fit over the first {i.n_points} points"
    az = f", azimuth {i.azimuth:.3f} ± {s.get('azimuth', float('nan')):.3f} deg" if i.is_3d else ""
    spin = c.model_parameters()["spin"]
    axis = p.get("spin_axis")
    lines = [f"flight   {describe_flight(c.flight)}"] + [f"read     {n}" for n in c.flight.notes] + [
        f"initial  t0 = {i.t0:.4f} s, speed {i.speed:.3f} ± {s.get('speed', float('nan')):.3f} m/s, "
        f"angle {i.angle:.3f} ± {s.get('angle', float('nan')):.3f} deg{az}, height {i.height:.3f} m ({how})",
        f"model    spin {spin:.0f} rpm" + (f" about ({axis[0]:+.3f}, {axis[1]:+.3f}, {axis[2]:+.3f})" if axis else "")
        + ("" if "spin" in p else f" (preset {c.preset})")
        + (f", ground at z = {c.ground:g} m" if c.ground is not None else ", no ground"),
        f"max |dx| {d.max_dx:.4f} m = {d.max_dx_pct:.2f} % of the horizontal extent {d.range:.3f} m",
        f"max |dz| {d.max_dz:.4f} m = {d.max_dz_pct:.2f} % of the vertical extent {d.vertical_extent:.3f} m",
        f"rms      {d.rms:.4f} m over {d.n_points} points",
    ]
    if c.validity is not None:
        lines.append(f"validity {c.validity.describe()}")
    if c.n_extrapolated:
        lines.append(f"note     {c.n_extrapolated} measured points lie after the model's ground contact "
                     f"(t = {c.model_landing_t:.3f} s) or before its launch: compared with the model continued "
                     "along a straight line from there")
    w = c.validity_warning()
    if w:
        lines.append(f"warning  {w}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    flights, segs, found = read_flights(args, [args.file])
    results = [compare(f, args.preset, initial_method=args.initial, ground=args.ground,
                       spin_vector=spin_vector(args), **model_options(args)) for f in flights]
    seg = segs[0]

    def data() -> dict[str, Any]:
        out = results[0].to_dict() if len(results) == 1 else {"comparisons": [r.to_dict() for r in results]}
        out["segments"] = seg.to_dict()
        out["outliers"] = [dict(r.to_dict(), flight=name, action=args.outliers) for name, r in found]
        return out

    def text() -> str:
        parts = [describe_segments(seg)] if seg.bounces else []
        parts += describe_outliers(found, args.outliers == "keep")
        parts += [summary(r) for r in results]
        return "\n".join(p for p in parts if p)

    return report(args, data, text, draw_comparisons(results))
