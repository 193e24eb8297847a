"""``spinflight fit`` with free S-model parameters: the fitted C_L(S) or C_D(S) curve."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ..tracking.coefficient_fit import (
    DRAG_PARAMETERS,
    LIFT_PARAMETERS,
    coefficient_curve,
    draw_coefficient_curve,
    per_flight_estimates,
)
from .options import report


def curve_report(args: argparse.Namespace, result: Any, flights: list[Any], start: dict[str, Any],
                 model: dict[str, Any], text: str, extra: dict[str, Any] | None = None) -> int:
    """The fit's text and JSON with the fitted curve; ``extra`` are keys added to the JSON
    (segments, outliers) as for any fit."""
    coefficient = "cl" if any(n in LIFT_PARAMETERS for n in result.free) else "cd"
    label = "C_L" if coefficient == "cl" else "C_D"
    points: list[Any] = []
    if args.plot:
        fitted_start = dict(start)
        for name in ("speed", "angle", "height", "t0"):
            if len(flights) > 1 and f"{name}[0]" in result.parameters:
                fitted_start[name] = [result.parameters[f"{name}[{k}]"].value for k in range(len(flights))]
            elif name in result.parameters:
                fitted_start[name] = result.parameters[name].value
        points = per_flight_estimates(flights, list(result.free), args.preset,
                                      fitted_start, model, coefficient, initial_method=args.initial,
                                      weights=getattr(args, "weight", None))
    top = max([1.0] + [p.s_range[1] * 1.05 for p in points])
    curve = coefficient_curve(result, model, args.preset, coefficient, np.linspace(0.0, top, 101))
    rows = [f"{label}(S) = " + ", ".join(f"{curve.value[i]:.4f} ± {curve.sigma[i]:.4f} at S = {curve.s[i]:.2f}"
                                        for i in range(0, len(curve.s), 25))]
    for p in points:
        rows.append(f"  one flight: S {p.s:.3f} ({p.s_range[0]:.3f}..{p.s_range[1]:.3f})  "
                    f"{label} {p.value:.4f} ± {p.stderr:.4f}")

    def data() -> dict[str, Any]:
        d = result.to_dict()
        d["curve"] = curve.to_dict()
        d["per_flight"] = [{"s": p.s, "s_range": p.s_range, "value": p.value, "stderr": p.stderr} for p in points]
        d.update(extra or {})
        return d

    def draw(path: str) -> None:
        draw_coefficient_curve(path, curve, points, title=f"{label}(S), joint fit over {len(flights)} flights")

    return report(args, data, lambda: text + "\n" + "\n".join(rows), draw)


__all__ = ["curve_report", "DRAG_PARAMETERS"]
