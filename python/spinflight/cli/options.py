"""Options shared by every subcommand that runs the model (names match the Python keywords)."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from ..parameters import CHOICES, NUMERIC, presets


def finite_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return value


def float_list(text: str) -> list[float]:
    try:
        return [finite_float(t) for t in text.replace(" ", "").split(",") if t]
    except argparse.ArgumentTypeError as exc:
        raise argparse.ArgumentTypeError(f"{text!r}: {exc}") from None


def vector3(text: str) -> tuple[float, float, float]:
    values = float_list(text)
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"{text!r} must be three numbers X,Y,Z")
    return (values[0], values[1], values[2])


def _help(name: str) -> str:
    row = NUMERIC[name]
    return f"{row['description']} ({row['unit']})"


# Options that every model-running subcommand takes, by Python keyword.
_BALL = ("mass", "diameter", "density", "gravity")
_AERO = ("cd", "cl", "stepanek_k", "cd_scale", "cl_scale")
_COURT = ("net_x", "net_height", "baseline_x")
_SOLVER = ("step", "rtol", "atol", "max_time")
_LAUNCH = ("speed", "angle", "height", "spin", "azimuth")


def add_model_options(parser: argparse.ArgumentParser, launch: bool = True) -> None:
    """``--preset`` and every model parameter; explicit options override the preset."""
    names = ", ".join(presets())
    parser.add_argument("--preset", default="paper", help=f"starting parameter set: {names} (default paper)")
    if launch:
        g = parser.add_argument_group("launch")
        for name in _LAUNCH:
            g.add_argument(f"--{name.replace('_', '-')}", type=finite_float, help=_help(name))
        g.add_argument("--spin-axis", type=vector3, metavar="X,Y,Z", help="spin axis (default: topspin axis)")
        g.add_argument("--wind", type=vector3, metavar="X,Y,Z", help="wind velocity (m/s)")
    g = parser.add_argument_group("ball and air")
    for name in _BALL:
        g.add_argument(f"--{name.replace('_', '-')}", type=finite_float, help=_help(name))
    g = parser.add_argument_group("aerodynamics")
    g.add_argument("--aero", choices=CHOICES["aero"], help="coefficient model")
    for name in _AERO:
        g.add_argument(f"--{name.replace('_', '-')}", type=finite_float, help=_help(name))
    g = parser.add_argument_group("court")
    g.add_argument("--contact", choices=CHOICES["contact"], help="ball-surface or point-mass contact")
    for name in _COURT:
        g.add_argument(f"--{name.replace('_', '-')}", type=finite_float, help=_help(name))
    g = parser.add_argument_group("solver")
    g.add_argument("--method", choices=CHOICES["method"], help="integrator (default adaptive)")
    for name in _SOLVER:
        g.add_argument(f"--{name.replace('_', '-')}", type=finite_float, help=_help(name))


def model_params(args: argparse.Namespace) -> dict[str, Any]:
    """Keyword parameters given on the command line (unset options are left out)."""
    keys = _BALL + _AERO + _COURT + _SOLVER + ("aero", "contact", "method")
    if hasattr(args, "speed"):
        keys += _LAUNCH + ("spin_axis", "wind")
    return {k: getattr(args, k) for k in keys if getattr(args, k, None) is not None}


def add_output_options(parser: argparse.ArgumentParser, plot: bool = True) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object to stdout")
    if plot:
        parser.add_argument("--plot", metavar="FILE.png", help="draw a figure to this file")


def _clean(value: Any) -> Any:
    """JSON has no NaN or infinity: write them as null."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if hasattr(value, "tolist"):
        return _clean(value.tolist())
    return value


def print_json(obj: dict[str, Any]) -> None:
    json.dump(_clean(obj), sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")
