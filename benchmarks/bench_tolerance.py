"""How long the tolerance analyses take, next to simpler ways of getting the same numbers.

    python benchmarks/bench_tolerance.py            # full run, about half a minute
    python benchmarks/bench_tolerance.py --quick    # fewer repeats

Prints the wall time of the paper's six-row Table 2 (adaptive default and RK4 h = 1e-3), of a
200 x 200 admissible-region map and of 100 000 Monte Carlo samples, each with a baseline measured
in the same run and their ratio:
- the table against a plain sweep (one batch per row and variable at 0.01 m/s / 0.01 deg, the
  resolution a hand-made sweep would use; the bracket + Brent search gets 1e-9);
- the map and the Monte Carlo run against single ``simulate()`` calls from a Python loop
  (timed on a subset and scaled to the same number of flights), and on one thread.
Nothing is asserted: the numbers are for reading. Run on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from typing import Any, Callable

import numpy as np

import spinflight
from spinflight import admissible, dispersion, tolerance


def best_time(fn: Callable[[], Any], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times) if repeats < 3 else statistics.median(times)


def sweep_table(spins: list[float], **model: Any) -> list[tuple[float, float, float, float]]:
    """The baseline: Table 2 boundaries read off a 0.01 m/s and 0.01 deg sweep."""
    out = []
    speeds = np.arange(5.0, 60.0, 0.01)
    angles = np.arange(-30.0, 60.0, 0.01)
    for spin in spins:
        b = spinflight.simulate_batch("paper", speed=speeds, angle=17.0, spin=spin, **model)
        over = ~np.isnan(b.net.clearance) & (b.net.clearance >= 0)
        v_net = speeds[np.argmax(over)]
        v_base = speeds[np.argmax(b.landing.x >= 23.77)]
        b = spinflight.simulate_batch("paper", angle=angles, speed=26.0, spin=spin, **model)
        over = ~np.isnan(b.net.clearance) & (b.net.clearance >= 0)
        out.append((v_net, v_base, angles[np.argmax(over)], angles[np.argmax(b.landing.x >= 23.77)]))
    return out


def loop_time_per_flight(launches: dict[str, np.ndarray], n: int) -> float:
    t0 = time.perf_counter()
    for i in range(n):
        spinflight.simulate("paper", **{k: float(v[i]) for k, v in launches.items()})
    return (time.perf_counter() - t0) / n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="one repeat of everything")
    args = parser.parse_args()
    repeats = 1 if args.quick else 3
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"spinflight {spinflight.__version__}, {os.cpu_count()} cores, load average {load:.2f} at the start")
    spins = list(tolerance.DEFAULT_SPINS)
    # Warm up imports (scipy.optimize) and the core once.
    tolerance.window_table("paper", spins=[0.0])

    rows = []
    t_table = best_time(lambda: tolerance.window_table("paper", spins=spins), repeats)
    t_table_rk4 = best_time(lambda: tolerance.window_table("paper", spins=spins, method="rk4", step=0.001), repeats)
    t_sweep = best_time(lambda: sweep_table(spins), 1)
    rows.append(("Table 2, 6 rows + reference, adaptive (bracket + Brent, 1e-9)", t_table, "", ""))
    rows.append(("Table 2, same, RK4 h = 1e-3 (the paper's method)", t_table_rk4, "", ""))
    rows.append(("  baseline: 0.01 m/s / 0.01 deg sweep, adaptive, batches", t_sweep,
                 f"{t_sweep / t_table:.1f}x", "sweep / Brent (adaptive)"))

    grid = (200, 200)
    t_map = best_time(lambda: admissible.admissible_map("paper", spins=[3200.0], grid=grid), repeats)
    t_map_1 = best_time(lambda: admissible.admissible_map("paper", spins=[3200.0], grid=grid, threads=1), 1)
    m = admissible.admissible_map("paper", spins=[3200.0], grid=(20, 20))
    vv, aa = np.meshgrid(m.speeds, m.angles)
    subset = {"speed": vv.ravel(), "angle": aa.ravel(), "spin": np.full(vv.size, 3200.0)}
    t_loop = loop_time_per_flight(subset, vv.size) * grid[0] * grid[1]
    rows.append(("map 200 x 200, one spin, all threads", t_map, "", ""))
    rows.append(("  same on 1 thread", t_map_1, f"{t_map_1 / t_map:.2f}x", "1 thread / all"))
    rows.append(("  baseline: 40 000 simulate() calls from Python (scaled)", t_loop,
                 f"{t_loop / t_map:.1f}x", "loop / map"))

    n_mc = 100_000
    t_mc = best_time(lambda: dispersion.dispersion("paper", samples=n_mc, speed=26, angle=17, spin=3200), repeats)
    d = dispersion.dispersion("paper", samples=500, speed=26, angle=17, spin=3200)
    t_mc_loop = loop_time_per_flight(d.samples, 500) * n_mc
    rows.append(("Monte Carlo 100 000 samples, all threads", t_mc, "", ""))
    rows.append(("  baseline: 100 000 simulate() calls from Python (scaled)", t_mc_loop,
                 f"{t_mc_loop / t_mc:.1f}x", "loop / batch"))

    width = max(len(r[0]) for r in rows)
    print(f"{'what':<{width}}  {'time, s':>9}  {'ratio':>7}  of")
    for what, t, ratio, of in rows:
        print(f"{what:<{width}}  {t:9.4f}  {ratio:>7}  {of}")
    print(f"map: {grid[0] * grid[1] / t_map:,.0f} flights/s; Monte Carlo: {n_mc / t_mc:,.0f} flights/s")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"load average {load:.2f} at the end")


if __name__ == "__main__":
    main()
