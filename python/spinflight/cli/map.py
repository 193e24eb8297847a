"""``spinflight map``: the admissible (speed, angle) region for one or more spin rates."""

from __future__ import annotations

import argparse
from typing import Any

from ..admissible import (
    DEFAULT_ANGLE_RANGE,
    DEFAULT_GRID,
    DEFAULT_MAP_SPINS,
    DEFAULT_SPEED_RANGE,
    AdmissibleMap,
    admissible_map,
    parse_grid,
    plot_map,
)
from .options import (
    add_batch_options,
    add_height_option,
    add_model_options,
    add_output_options,
    batch_options,
    float_list,
    pair,
    report,
    searched_model_params,
)


def register(sub: Any) -> None:
    p = sub.add_parser(
        "map",
        help="admissible launch speeds and angles for each spin rate",
        description="Classify a grid of launch speeds and angles as into the net, long or in, for "
        "each spin rate, and report the admissible area (m/s x deg). The grid runs in one batch "
        "call into the core on all processor cores.",
    )
    add_model_options(p, launch=False)
    g = p.add_argument_group("map")
    g.add_argument("--spins", type=float_list, metavar="RPM,...", default=list(DEFAULT_MAP_SPINS),
                   help="spin rates, one panel each (default %s)" % ",".join(f"{s:g}" for s in DEFAULT_MAP_SPINS))
    g.add_argument("--speed-range", type=pair, metavar="LOW,HIGH", default=DEFAULT_SPEED_RANGE,
                   help="launch speeds (m/s, default %g,%g)" % DEFAULT_SPEED_RANGE)
    g.add_argument("--angle-range", type=pair, metavar="LOW,HIGH", default=DEFAULT_ANGLE_RANGE,
                   help="launch angles (deg, default %g,%g)" % DEFAULT_ANGLE_RANGE)
    g.add_argument("--grid", metavar="N|NxM", default="%dx%d" % DEFAULT_GRID,
                   help="N x N launches, or N speeds x M angles (default %dx%d)" % DEFAULT_GRID)
    add_height_option(g)
    add_batch_options(g)
    g.add_argument("--full", action="store_true", help="with --json: include the outcome of every launch")
    add_output_options(p)
    p.set_defaults(func=run)


def format_map(result: AdmissibleMap) -> str:
    fr = result.fractions()
    n, m = result.speeds.size, result.angles.size
    lines = [
        f"Admissible launches, preset {result.preset or '(none)'}: speeds {result.speed_range[0]:g}.."
        f"{result.speed_range[1]:g} m/s x angles {result.angle_range[0]:g}..{result.angle_range[1]:g} deg, "
        f"{n} x {m} grid (cell {result.cell_area:.4g} m/s*deg), {result.threads} threads",
        "",
        f"{'spin, rpm':>10}  {'area, m/s*deg':>14}  {'in, %':>7}  {'net, %':>7}  {'long, %':>7}  "
        f"{'failed, %':>9}  {'in fit range, %':>15}",
    ]
    for i, spin in enumerate(result.spins):
        lines.append(
            f"{spin:>10g}  {result.area[i]:14.2f}  {fr['in'][i] * 100:7.2f}  {fr['net'][i] * 100:7.2f}  "
            f"{fr['long'][i] * 100:7.2f}  {fr['failed'][i] * 100:9.2f}  {result.in_range[i].mean() * 100:15.1f}"
        )
    lines.append("")
    lines.append("area: 'in' cells x cell area inside the mapped range (the region may extend beyond it).")
    if result.errors:
        row = min(result.errors)
        lines.append(f"{len(result.errors)} launches were rejected, e.g.: {result.errors[row]}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    result = admissible_map(
        args.preset,
        spins=args.spins,
        speed_range=args.speed_range,
        angle_range=args.angle_range,
        grid=parse_grid(args.grid),
        **batch_options(args),
        **searched_model_params(args),
    )
    return report(args, lambda: result.to_dict(include_grid=args.full), lambda: format_map(result),
                  lambda path: plot_map(result, path))
