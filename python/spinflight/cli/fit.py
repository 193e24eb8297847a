"""``spinflight fit``: least-squares fit of model parameters to tracked flights."""

from __future__ import annotations

import argparse
import math
from typing import Any

from ..tracking.coefficient_fit import MODEL_PARAMETERS, parameter_name
from ..tracking.fit import AERO, PER_FLIGHT, FitResult, fit
from .compare import (
    DEVIATIONS_HELP,
    SPIN_HELP,
    add_tracking_options,
    describe_flight,
    describe_outliers,
    describe_segments,
    draw_comparisons,
    model_options,
    read_flights,
    spin_vector,
)
from .options import add_model_options, add_output_options, quantity, quantity_list, report


def _names(text: str) -> list[str]:
    names = [parameter_name(t) for t in text.split(",") if t.strip()]
    if not names:
        raise argparse.ArgumentTypeError(f"{text!r} names no parameter")
    return names


def _bound(text: str) -> tuple[str, tuple[float, float]]:
    try:
        name, rng = text.split("=", 1)
        lo, hi = rng.split(":", 1)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not NAME=LOW:HIGH (e.g. spin=0:5000)") from None
    name = name.strip()
    one = quantity(parameter_name(name))  # units of the parameter: spin=0:80rps
    return name, (one(lo) if lo.strip() else -math.inf, one(hi) if hi.strip() else math.inf)


def _start(text: str) -> tuple[str, list[float]]:
    try:
        name, values = text.split("=", 1)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not NAME=VALUE[,VALUE per flight] (e.g. spin=1200,2400)") from None
    name = name.strip()
    return name, quantity_list(parameter_name(name))(values)  # spin=20rps,2400


def register(sub: Any) -> None:
    p = sub.add_parser(
        "fit",
        help="fit model parameters to tracked flights",
        description="Least-squares fit of chosen model parameters to one or more tracked flights. "
        f"Per-flight parameters: {', '.join(PER_FLIGHT)} (t0 = launch time on the video's clock; azimuth "
        "for 3D data; with --spin-vector, spin frees its three components); "
        f"shared: {', '.join(AERO)} or another numeric model parameter. By default the launch state "
        "(speed, angle, height, t0, and azimuth in 3D) and the spin are free. Launch values that are not "
        "free stay at the data's estimate, and that estimate's uncertainty is carried into the standard "
        "errors. " + DEVIATIONS_HELP + " " + SPIN_HELP
        + " With --aero constant, spin cannot be free.",
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="tracked flights (shared aerodynamics)")
    p.add_argument("--free", type=_names, metavar="NAMES",
                   help="comma-separated free parameters, e.g. spin,speed,angle,t0,cl_scale (default: "
                        "speed,angle,height,t0[,azimuth],spin)")
    p.add_argument("--bound", type=_bound, action="append", default=[], metavar="NAME=LOW:HIGH",
                   help="bounds for a free parameter (repeatable; default: the parameter's own bounds)")
    p.add_argument("--start", type=_start, action="append", default=[], metavar="NAME=VALUE[,...]",
                   help="start (or fixed) value, one per flight for per-flight parameters (repeatable); "
                        "x0=X (y0=Y) holds a known launch position on the data's axes; by default the start is "
                        "the data's estimate")
    p.add_argument("--weight", metavar="COLUMN",
                   help="weight each point by a quality column of the files: an error (residual, reprojection_error, "
                        "dltres, sigma...) as 1/error^2, a camera count (ncams, cameras) as the count; the standard "
                        "errors take the noise's size from the weighted residuals (relative weights)")
    add_tracking_options(p)
    add_model_options(p, launch=False)
    add_output_options(p)
    p.set_defaults(func=run)


def _fmt(v: float, e: float) -> str:
    """The value to the last digit of its two-digit standard error: 24.9508 ± 0.0042."""
    if not math.isfinite(e) or e == 0:
        return f"{v:.6g}"
    digits = max(0, 1 - int(math.floor(math.log10(abs(e)))))
    return f"{v:.{digits}f} ± {float(f'{e:.2g}'):.{digits}f}"


def _unit(name: str) -> str:
    """The unit a fitted parameter prints with ('' for a dimensionless one)."""
    from ..parameters import NUMERIC

    base = name.split("[", 1)[0]
    if base == "t0":
        return "s"
    if base in ("spin_x", "spin_y", "spin_z"):
        return "rpm"
    unit = NUMERIC[base]["unit"] if base in NUMERIC else "1"
    return "" if unit == "1" else unit


def summary(result: FitResult) -> str:
    lines = []
    for k, c in enumerate(result.comparisons):
        lines.append(f"flight {k}  {describe_flight(c.flight)}")
        lines += [f"read      {n}" for n in c.flight.notes]
    lines.append(f"fit       {'converged' if result.converged else 'NOT converged'} in "
                 f"{result.n_evaluations} model runs, {result.seconds * 1000:.0f} ms; "
                 f"rms {result.rms:.4f} m over {result.n_points} points; condition {result.condition:.3g}")
    if result.weights is not None:
        lines.append(f"weights   {result.weights}; weighted rms {result.weighted_rms:.4f} m (a point of mean weight)")
    width = max(len(k) for k in result.parameters)
    for name, p in result.parameters.items():
        tag = "" if p.free else "  (held)"
        if p.at_bound:
            tag = "  (on a bound)"
        unit = _unit(p.name)
        value = _fmt(p.value, p.stderr) if p.free else f"{p.value:.6g}"
        lines.append(f"  {name:<{width}}  {value}{' ' + unit if unit else ''}{tag}")
    for k, c in enumerate(result.comparisons):
        d = c.deviations
        lines.append(f"flight {k}  max |dx| {d.max_dx:.4f} m ({d.max_dx_pct:.2f} %), "
                     f"max |dz| {d.max_dz:.4f} m ({d.max_dz_pct:.2f} %), rms {d.rms:.4f} m")
    if result.message != "ok":
        lines.append(f"note      {result.message}")
    for w in result.warnings:
        lines.append(f"warning   {w}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    flights, segs, found = read_flights(args, list(args.files))
    start: dict[str, Any] = {}
    for name, values in args.start:
        start[name] = values[0] if len(values) == 1 else values
    model = model_options(args)
    if "spin" in model and "spin" not in start:
        start["spin"] = model.pop("spin")
    model.pop("spin", None)
    bounds = {parameter_name(k): v for k, v in args.bound}
    start = {parameter_name(k): v for k, v in start.items()}
    result = fit(flights, args.free, args.preset, start=start, bounds=bounds,
                 initial_method=args.initial, ground=args.ground, spin_vector=spin_vector(args),
                 weights=args.weight, **model)
    title = "fitted: " + ", ".join(result.free)

    def extra() -> dict[str, Any]:
        return {"segments": [s.to_dict() for s in segs],
                "outliers": [dict(r.to_dict(), flight=name, action=args.outliers) for name, r in found]}

    def text() -> str:
        head = [d for d in (describe_segments(s) for s in segs) if d]
        head += describe_outliers(found, args.outliers == "keep")
        return "\n".join(head + [summary(result)])

    if any(n in MODEL_PARAMETERS for n in result.free):
        # A coefficient model in S was fitted: report and draw its curve (see coefficient_fit).
        from .fit_curve import curve_report

        return curve_report(args, result, flights, start, model, text(), extra())

    def data() -> dict[str, Any]:
        out = result.to_dict()
        out.update(extra())
        return out

    return report(args, data, text, draw_comparisons(result.comparisons, title))
