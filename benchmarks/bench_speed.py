"""spinflight speed, side by side with what users would otherwise write, from one run.

    python benchmarks/bench_speed.py            # full run, about a minute and a half
    python benchmarks/bench_speed.py --quick    # fewer repeats and smaller batches

Prints a table of time per flight and landing accuracy for spinflight (RK4 h = 1e-3 and the
adaptive method, single ``simulate`` calls and batches), a pure-Python scalar RK4 of the same model
and scipy ``solve_ivp`` DOP853; batch throughput on 1 thread and on all threads; nanoseconds per
right-hand-side evaluation; the memory of a 1 000 000-launch batch; and the ratios the speed issue
sets targets for. Every landing point is compared with a DOP853 reference at rtol = atol = 1e-13,
so that speed is never bought with accuracy. Nothing is asserted: the numbers are for reading.

The pure-Python and scipy baselines below are the same equations as docs/physics.md ('Equations of motion'), written
here from the formulas as a user would; they are baselines, not part of spinflight.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

import spinflight
from spinflight import _core

try:
    import scipy
    from scipy.integrate import solve_ivp
except ImportError:  # pragma: no cover - the benchmark needs scipy for two of its baselines
    sys.exit("bench_speed.py needs scipy: pip install scipy")

RPM = 2.0 * math.pi / 60.0
DEG = math.pi / 180.0
RK4_STEP = 1e-3
SCIPY_TOL = 1e-10
REFERENCE_TOL = 1e-13
BIG_BATCH = 1_000_000

# Shots ------------------------------------------------------------------------------------------


def make_shots(n: int = 20, seed: int = 2026) -> list[dict[str, Any]]:
    """n launches spread over 15-30 m/s, 0-20 deg and -3200..3200 rpm (stratified, shuffled)."""
    rng = np.random.default_rng(seed)
    strata = (np.arange(n) + 0.5) / n
    speed = 15.0 + 15.0 * rng.permutation(strata)
    angle = 20.0 * rng.permutation(strata)
    spin = -3200.0 + 6400.0 * rng.permutation(strata)
    return [
        {"speed": float(v), "angle": float(a), "spin": float(s)} for v, a, s in zip(speed, angle, spin)
    ]


# The same model in plain Python (floats and math only) --------------------------------------------


def python_model(p: dict[str, Any]) -> tuple[Callable[..., tuple[float, ...]], tuple[float, ...], float]:
    """Right-hand side, initial state and ground height for the resolved parameters ``p``."""
    d, m = p["diameter"], p["mass"]
    k = p["density"] * math.pi * d * d / (8.0 * m)
    g = p["gravity"]
    wx, wy, wz = p["wind_x"], p["wind_y"], p["wind_z"]
    el, az = p["angle"] * DEG, p["azimuth"] * DEG
    ax_, ay_, az_ = p["spin_axis_x"], p["spin_axis_y"], p["spin_axis_z"]
    if ax_ == 0.0 and ay_ == 0.0 and az_ == 0.0:
        ax_, ay_, az_ = -math.sin(az), math.cos(az), 0.0  # topspin axis: z_hat x launch direction
    norm = math.sqrt(ax_ * ax_ + ay_ * ay_ + az_ * az_)
    ox, oy, oz = (p["spin"] * RPM * c / norm for c in (ax_, ay_, az_))
    w = math.sqrt(ox * ox + oy * oy + oz * oz) * 0.5 * d
    constant = p["aero"] == "constant"
    big_k, cd_scale, cl_scale = p["stepanek_k"], p["cd_scale"], p["cl_scale"]

    def rhs(x: float, y: float, z: float, vx: float, vy: float, vz: float) -> tuple[float, ...]:
        ux, uy, uz = vx - wx, vy - wy, vz - wz
        v = math.sqrt(ux * ux + uy * uy + uz * uz)
        if constant:
            cd, cl = p["cd"], p["cl"]
        elif w > 0.0:
            r = v / w
            cd = cd_scale * (0.508 + (big_k + 4.196 * r**2.5) ** -0.4)
            cl = cl_scale / (2.022 + 0.981 * r)
        else:
            cd, cl = cd_scale * 0.508, 0.0
        f = k * cd * v
        ax, ay, az = -f * ux, -f * uy, -f * uz
        nx, ny, nz = oy * uz - oz * uy, oz * ux - ox * uz, ox * uy - oy * ux
        nn = math.sqrt(nx * nx + ny * ny + nz * nz)
        if cl != 0.0 and nn > 0.0:
            fl = k * cl * v * v / nn
            ax, ay, az = ax + fl * nx, ay + fl * ny, az + fl * nz
        return vx, vy, vz, ax, ay, az - g

    speed = p["speed"]
    y0 = (0.0, 0.0, p["height"], speed * math.cos(el) * math.cos(az),
          speed * math.cos(el) * math.sin(az), speed * math.sin(el))
    ground = 0.5 * d if p["contact"] == "surface" else 0.0
    return rhs, y0, ground


def rk4_step(rhs: Callable[..., tuple[float, ...]], s: tuple[float, ...], h: float) -> tuple[float, ...]:
    """One classic RK4 step of the six-component state, written out on floats."""
    x, y, z, vx, vy, vz = s
    a = rhs(x, y, z, vx, vy, vz)
    hh = 0.5 * h
    b = rhs(x + hh * a[0], y + hh * a[1], z + hh * a[2], vx + hh * a[3], vy + hh * a[4], vz + hh * a[5])
    c = rhs(x + hh * b[0], y + hh * b[1], z + hh * b[2], vx + hh * b[3], vy + hh * b[4], vz + hh * b[5])
    e = rhs(x + h * c[0], y + h * c[1], z + h * c[2], vx + h * c[3], vy + h * c[4], vz + h * c[5])
    h6 = h / 6.0
    return tuple(s[i] + h6 * (a[i] + 2.0 * (b[i] + c[i]) + e[i]) for i in range(6))


def python_rk4_landing(p: dict[str, Any], h: float = RK4_STEP) -> tuple[float, float]:
    """(t, x) of ground contact: fixed-step RK4, then the root of z inside the last step.

    The root is found on a partial RK4 step from the start of the step (the same interpolant
    spinflight uses for RK4), by the Illinois variant of the secant method.
    """
    rhs, s, ground = python_model(p)
    t_max = p["max_time"]
    n = 0
    while True:
        s1 = rk4_step(rhs, s, h)
        n += 1
        if s1[2] < ground and s1[5] < 0.0:
            break
        s = s1
        if n * h > t_max:
            raise RuntimeError("pure-Python RK4: no landing within max_time")
    t0 = (n - 1) * h
    lo, hi = 0.0, h
    g_lo, g_hi = s[2] - ground, s1[2] - ground
    side = 0
    dt = hi
    for _ in range(100):
        dt = hi - g_hi * (hi - lo) / (g_hi - g_lo)
        g = rk4_step(rhs, s, dt)[2] - ground
        if g == 0.0 or hi - lo < 1e-15:
            break
        if (g > 0.0) == (g_lo > 0.0):
            lo, g_lo = dt, g
            if side == -1:
                g_hi *= 0.5
            side = -1
        else:
            hi, g_hi = dt, g
            if side == 1:
                g_lo *= 0.5
            side = 1
        if abs(g) < 1e-14:
            break
    return t0 + dt, rk4_step(rhs, s, dt)[0]


# scipy solve_ivp DOP853 on the same model ---------------------------------------------------------


def scipy_landing(p: dict[str, Any], tol: float) -> tuple[float, float, int]:
    """(t, x, right-hand-side evaluations) of ground contact from solve_ivp DOP853."""
    rhs, y0, ground = python_model(p)

    def fun(_t: float, y: np.ndarray) -> tuple[float, ...]:
        return rhs(*y.tolist())

    def hit_ground(_t: float, y: np.ndarray) -> float:
        return y[2] - ground

    hit_ground.terminal = True  # type: ignore[attr-defined]
    hit_ground.direction = -1  # type: ignore[attr-defined]
    sol = solve_ivp(fun, (0.0, p["max_time"]), y0, method="DOP853", rtol=tol, atol=tol,
                    events=hit_ground)
    if sol.status != 1:
        raise RuntimeError(f"scipy DOP853: no landing ({sol.message})")
    return float(sol.t_events[0][0]), float(sol.y_events[0][0][0]), int(sol.nfev)


# Timing helpers ---------------------------------------------------------------------------------


def per_call(fn: Callable[[], Any], calls: int, repeats: int) -> tuple[float, float]:
    """Median over ``repeats`` of the mean wall time and of the mean CPU time of ``calls``
    back-to-back calls (s). CPU time is this process's, all threads together."""
    fn()  # warm up: first-call costs are not what a user pays per flight
    walls, cpus = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        for _ in range(calls):
            fn()
        walls.append((time.perf_counter() - t0) / calls)
        cpus.append((time.process_time() - c0) / calls)
    return statistics.median(walls), statistics.median(cpus)


def per_call_paired(fn: Callable[[], Any], calls: int, other: Callable[[], Any], other_calls: int,
                    repeats: int) -> tuple[tuple[float, float], tuple[float, float]]:
    """per_call of ``fn`` and of ``other``, the two taking turns repeat by repeat, so that a load
    change on a shared machine hits both alike (their ratio is the number that matters)."""
    fn()
    other()
    times: list[list[float]] = [[], [], [], []]
    for _ in range(repeats):
        for k, (f, n) in enumerate(((fn, calls), (other, other_calls))):
            c0, t0 = time.process_time(), time.perf_counter()
            for _ in range(n):
                f()
            times[2 * k].append((time.perf_counter() - t0) / n)
            times[2 * k + 1].append((time.process_time() - c0) / n)
    w0, c0_, w1, c1 = (statistics.median(v) for v in times)
    return (w0, c0_), (w1, c1)


def wall(fn: Callable[[], Any], repeats: int) -> tuple[float, float, Any]:
    """Median wall and CPU time (s) of ``repeats`` calls, and the last result."""
    out = None
    walls, cpus = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return statistics.median(walls), statistics.median(cpus), out


@dataclass
class Row:
    """One line of the per-flight table."""

    name: str
    seconds: float  # wall time per flight
    cpu: float  # CPU time per flight, all threads together
    errors: list[float]  # |x - x_ref| per shot (m)
    rhs: float | None = None  # right-hand-side evaluations per flight (median)

    @property
    def max_error(self) -> float:
        return max(self.errors)

    @property
    def median_error(self) -> float:
        return statistics.median(self.errors)


def fmt_time(s: float) -> str:
    if s >= 1.0:
        return f"{s:8.3f} s "
    if s >= 1e-3:
        return f"{s * 1e3:8.3f} ms"
    if s >= 1e-6:
        return f"{s * 1e6:8.2f} us"
    return f"{s * 1e9:8.1f} ns"


# The 1M-launch memory measurement runs in a fresh interpreter -----------------------------------

MEMORY_PROBE = r"""
import resource, sys, time
import numpy as np
import spinflight

def peak_mb():
    # Linux keeps the parent's high-water mark across fork + exec in ru_maxrss, so a child
    # started from a big process reports the parent's size; VmHWM belongs to this process only.
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return float(line.split()[1]) / 1024.0
    except OSError:
        pass
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return rss / 2**20 if sys.platform == "darwin" else rss / 1024.0

spinflight.simulate_batch(speed=[20.0, 25.0], angle=10.0, spin=2000.0)  # load and warm up
n = int(sys.argv[1])
base = peak_mb()
rng = np.random.default_rng(7)
speed = rng.uniform(15.0, 30.0, n)
angle = rng.uniform(0.0, 20.0, n)
spin = rng.uniform(-3200.0, 3200.0, n)
inputs = (speed.nbytes + angle.nbytes + spin.nbytes) / 2**20
t0 = time.perf_counter()
result = spinflight.simulate_batch(speed=speed, angle=angle, spin=spin, threads=None, progress=False)
seconds = time.perf_counter() - t0
landed = int(result.landed.sum())
print(base, peak_mb(), inputs, seconds, landed, result.threads)
"""


def memory_of_big_batch(n: int) -> dict[str, float]:
    """Peak-RSS growth (MB) of a fresh process running one n-launch batch, over its own baseline.

    The baseline is taken after imports and a warm-up, before the inputs are made, so the growth
    counts the input arrays, the result arrays and anything the engine allocates.
    """
    out = subprocess.run([sys.executable, "-c", MEMORY_PROBE, str(n)], check=True,
                         capture_output=True, text=True).stdout.split()
    base, peak, inputs, seconds, landed, threads = (float(v) for v in out)
    return {"base": base, "peak": peak, "growth": peak - base, "inputs": inputs,
            "seconds": seconds, "landed": landed, "threads": threads}


# The run ----------------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and smaller batches")
    parser.add_argument("--peer-only", action="store_true",
                        help="only the table against the numba peer (and the memory probe)")
    args = parser.parse_args(argv)
    if args.peer_only:
        return peer_table(args.quick, memory_of_big_batch(BIG_BATCH))
    quick = args.quick
    repeats = 3 if quick else 5
    batch_n = 20_000 if quick else 100_000
    rk4_batch_n = 1_000 if quick else 5_000

    started = time.perf_counter()
    shots = make_shots()
    params = [spinflight.simulate(**shot).parameters for shot in shots]  # resolved, paper preset
    n_cpu = os.cpu_count() or 1
    cpu_model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu_model = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), cpu_model)
    except OSError:
        pass
    load = os.getloadavg()

    # Reference landing points.
    ref_x = [scipy_landing(p, REFERENCE_TOL)[1] for p in params]

    def errors_of(xs: list[float]) -> list[float]:
        return [abs(x - r) for x, r in zip(xs, ref_x)]

    rows: list[Row] = []

    # spinflight single simulate() calls, call overhead and result arrays included. With a
    # baseline (a call of the same shot's resolved parameters), the two take turns per shot and
    # the baseline's wall and CPU times per shot are returned too.
    def single(name: str, calls: int, baseline: Callable[[dict[str, Any]], Any] | None = None,
               **extra: Any) -> tuple[Row, list[float], list[float]]:
        times, cpus, xs, rhs, base_times, base_cpus = [], [], [], [], [], []
        for shot, p in zip(shots, params):
            ours = lambda: spinflight.simulate(**shot, **extra)  # noqa: E731
            if baseline is None:
                t, c = per_call(ours, calls, repeats)
            else:
                (t, c), (bt, bc) = per_call_paired(ours, calls, lambda: baseline(p), 1, repeats)
                base_times.append(bt)
                base_cpus.append(bc)
            times.append(t)
            cpus.append(c)
            r = spinflight.simulate(**shot, **extra)
            xs.append(r.landing.x)
            rhs.append(r.rhs_evaluations)
        return (Row(name, statistics.median(times), statistics.median(cpus), errors_of(xs),
                    statistics.median(rhs)), base_times, base_cpus)

    rk4_row, py_times, py_cpus = single("spinflight rk4 h=1e-3, simulate()", 5 if quick else 10,
                                        python_rk4_landing, method="rk4", step=RK4_STEP)
    rows.append(rk4_row)
    default_tols = f"rtol={params[0]['rtol']:g}, atol={params[0]['atol']:g}"
    adaptive_row, scipy_times, scipy_cpus = single(
        f"spinflight adaptive default ({default_tols}), simulate()", 20 if quick else 50,
        lambda p: scipy_landing(p, SCIPY_TOL))
    rows.append(adaptive_row)

    # scipy DOP853 at the tolerance (timed above, beside the default simulate()), and
    # pure-Python RK4 (timed beside RK4 simulate()).
    scipy_x, scipy_rhs = [], []
    for p in params:
        _, x, nfev = scipy_landing(p, SCIPY_TOL)
        scipy_x.append(x)
        scipy_rhs.append(nfev)
    scipy_row = Row(f"scipy solve_ivp DOP853 rtol=atol={SCIPY_TOL:g}", statistics.median(scipy_times),
                    statistics.median(scipy_cpus),
                    errors_of(scipy_x), statistics.median(scipy_rhs))

    # The loosest spinflight tolerance at least as accurate as scipy (worst shot against worst).
    matched_row = adaptive_row
    tol_name = f"default ({default_tols})"
    tol_extra: dict[str, Any] = {}
    first = math.floor(math.log10(min(params[0]["rtol"], params[0]["atol"])) + 1e-9) - 1
    for tol in (10.0**e for e in range(first, -14, -1)):
        if matched_row.max_error <= scipy_row.max_error:
            break
        tol_name = f"rtol=atol={tol:g}"
        tol_extra = {"rtol": tol, "atol": tol}
        matched_row = single(f"spinflight adaptive (rtol=atol={tol:g}), simulate()", 20 if quick else 50,
                             rtol=tol, atol=tol)[0]
        rows.append(matched_row)

    py_x = [python_rk4_landing(p)[1] for p in params]
    python_row = Row("pure-Python scalar RK4 h=1e-3", statistics.median(py_times),
                     statistics.median(py_cpus), errors_of(py_x),
                     rk4_row.rhs)

    # Batches: the same shots, tiled.
    def batch(n: int, threads: int | None, **extra: Any) -> tuple[float, float, spinflight.BatchResult]:
        reps = -(-n // len(shots))
        cols: dict[str, Any] = {k: np.tile([s[k] for s in shots], reps)[:n] for k in ("speed", "angle", "spin")}
        return wall(lambda: spinflight.simulate_batch(threads=threads, progress=False, **cols, **extra),
                    max(1, repeats - 2))

    def batch_errors(result: spinflight.BatchResult) -> list[float]:
        return errors_of([float(x) for x in result.landing.x[: len(shots)]])

    batch_rows: dict[tuple[str, int | None], tuple[float, float, spinflight.BatchResult]] = {}
    for threads in (1, 2, None):
        batch_rows[("adaptive", threads)] = batch(batch_n, threads, **tol_extra)
    if tol_extra:  # what users get without asking: the default tolerances
        batch_rows[("default", None)] = batch(batch_n, None)
    for threads in (1, None):
        batch_rows[("rk4", threads)] = batch(rk4_batch_n, threads, method="rk4", step=RK4_STEP)

    what = {"adaptive": f"adaptive {tol_name}", "default": f"adaptive default ({default_tols})",
            "rk4": "rk4 h=1e-3"}
    for (method, threads), (seconds, cpu, result) in batch_rows.items():
        if threads is None:
            label = f"all ({result.threads}) threads"
        else:
            label = f"{threads} thread" + ("s" if threads > 1 else "")
        rhs = {"adaptive": matched_row.rhs, "default": adaptive_row.rhs, "rk4": rk4_row.rhs}[method]
        rows.append(Row(f"spinflight batch {what[method]}, {label}", seconds / len(result),
                        cpu / len(result), batch_errors(result), rhs))
    rows.append(python_row)
    rows.append(scipy_row)

    # Right-hand side cost.
    scenario = spinflight.make_scenario(**shots[0])
    state = _core.initial_state(scenario)
    # CPU time throughout: on an idle machine it equals the wall time of these one-thread loops.
    ns_derivative = per_call(lambda: _core.derivative(scenario, state), 2000, repeats)[1] * 1e9
    ns_core_timer = None
    if hasattr(_core, "time_rhs"):
        ns_core_timer = _core.time_rhs(scenario, 2_000_000 if not quick else 500_000) * 1e9
    rhs0, y0, _ = python_model(params[0])
    ns_python_rhs = per_call(lambda: rhs0(*y0), 5000, repeats)[1] * 1e9

    def mean_rhs(**extra: Any) -> float:
        return statistics.fmean(spinflight.simulate(**s, **extra).rhs_evaluations for s in shots)

    c_rk4_batch1 = batch_rows[("rk4", 1)][1] / len(batch_rows[("rk4", 1)][2])
    ns_rk4_batch = c_rk4_batch1 / mean_rhs(method="rk4", step=RK4_STEP) * 1e9
    c_ad_batch1 = batch_rows[("adaptive", 1)][1] / len(batch_rows[("adaptive", 1)][2])
    ns_ad_batch = c_ad_batch1 / mean_rhs(**tol_extra) * 1e9
    ns_rk4_single = rk4_row.cpu / rk4_row.rhs * 1e9  # type: ignore[operator]

    # Memory of a 1M batch.
    mem = memory_of_big_batch(BIG_BATCH)

    # ---- Print -------------------------------------------------------------------------------
    print("spinflight speed benchmark" + (" (--quick)" if quick else ""))
    print(f"  spinflight {getattr(spinflight, '__version__', '?')}, Python {platform.python_version()}, "
          f"numpy {np.__version__}, scipy {scipy.__version__}")
    print(f"  {cpu_model}, {n_cpu} logical CPUs, load average {load[0]:.2f} at start")
    print(f"  {len(shots)} shots (paper preset, no wind): 15-30 m/s, 0-20 deg, -3200..3200 rpm; "
          f"times are medians over the shots of the median of {repeats} repeats")
    print(f"  landing error = |x_land - x_ref| against scipy DOP853 at rtol=atol={REFERENCE_TOL:g}; "
          "batch rows are the same shots tiled")
    print()
    w = max(len(r.name) for r in rows)
    head = (f"  {'method':<{w}}  {'time/flight':>11}  {'cpu/flight':>11}  {'flights/s':>11}  {'RHS/flight':>10}"
            f"  {'x err max':>9}  {'x err median':>12}")
    print(head)
    print("  " + "-" * (len(head) - 2))
    for r in rows:
        rhs_text = f"{r.rhs:10.0f}" if r.rhs is not None else f"{'':10}"
        print(f"  {r.name:<{w}}  {fmt_time(r.seconds):>11}  {fmt_time(r.cpu):>11}  {1.0 / r.seconds:11,.0f}  {rhs_text}  "
              f"{r.max_error:9.1e}  {r.median_error:12.1e}")
    print()
    print("  right-hand side (one evaluation of dy/dt; CPU time)")
    print(f"    _core.derivative called from a Python loop (upper bound, call overhead) {ns_derivative:9.1f} ns")
    if ns_core_timer is not None:
        print(f"    _core.time_rhs (timed inside C++)                                       {ns_core_timer:9.1f} ns")
    else:
        print("    _core.time_rhs (timed inside C++)                                       not available")
    print(f"    rk4 batch, 1 thread: time per flight / RHS per flight (incl. stepping)  {ns_rk4_batch:9.1f} ns")
    print(f"    adaptive batch, 1 thread: the same (incl. stepping, error control)      {ns_ad_batch:9.1f} ns")
    print(f"    rk4 simulate(): time per flight / RHS per flight (incl. call, arrays)   {ns_rk4_single:9.1f} ns")
    print(f"    pure-Python scalar RHS, per call                                        {ns_python_rhs:9.1f} ns")
    print()
    print(f"  batch of {BIG_BATCH:,} launches in a fresh process (adaptive, all threads)")
    print(f"    peak RSS {mem['peak']:.1f} MB, baseline before the batch {mem['base']:.1f} MB -> "
          f"{mem['growth']:.1f} MB for the batch (of which {mem['inputs']:.1f} MB are the three input arrays)")
    print(f"    {mem['seconds']:.2f} s on {mem['threads']:.0f} threads = {mem['landed'] / mem['seconds']:,.0f} "
          f"landings/s ({mem['landed']:,.0f} of {BIG_BATCH:,} landed)")
    print()

    t_b1 = batch_rows[("adaptive", 1)][0] / len(batch_rows[("adaptive", 1)][2])
    c_b1 = batch_rows[("adaptive", 1)][1] / len(batch_rows[("adaptive", 1)][2])
    t_b2 = batch_rows[("adaptive", 2)][0] / len(batch_rows[("adaptive", 2)][2])
    res_all = batch_rows[("adaptive", None)][2]
    t_ball = batch_rows[("adaptive", None)][0] / len(res_all)
    landings_key = ("default", None) if ("default", None) in batch_rows else ("adaptive", None)
    landings_all = float(batch_rows[landings_key][2].landed.sum()) / batch_rows[landings_key][0]
    # Per-flight accuracy of the flights being compared with scipy.
    acc_note = (f"max x err {matched_row.max_error:.1e} vs scipy {scipy_row.max_error:.1e} m"
                f", {tol_name}")
    as_accurate = matched_row.max_error <= scipy_row.max_error
    # (what, measured from wall time, the same from CPU time or None, target, met?, unit)
    targets: list[tuple[str, float, float | None, str, bool | None, str]] = [
        ("RK4 h=1e-3 simulate() vs pure-Python RK4, per flight", python_row.seconds / rk4_row.seconds,
         python_row.cpu / rk4_row.cpu, ">= 40x", python_row.cpu / rk4_row.cpu >= 40, "x"),
        (f"adaptive batch (all {res_all.threads} threads) vs scipy DOP853, per flight",
         scipy_row.seconds / t_ball, None, ">= 300x", scipy_row.seconds / t_ball >= 300 and as_accurate, "x"),
        ("adaptive batch (1 thread) vs scipy DOP853, per flight", scipy_row.seconds / t_b1,
         scipy_row.cpu / c_b1, "(per core)", None, "x"),
        ("adaptive simulate() vs scipy DOP853, per flight", scipy_row.seconds / matched_row.seconds,
         scipy_row.cpu / matched_row.cpu, ">= 100x",
         scipy_row.cpu / matched_row.cpu >= 100 and as_accurate, "x"),
        (f"batch landings/s, default tolerances, all ({res_all.threads}) threads", landings_all, None,
         ">= 200000", landings_all >= 200_000, ""),
        ("batch speedup 1 -> 2 threads", t_b1 / t_b2, None, ">= 1.7x", t_b1 / t_b2 >= 1.7, "x"),
        (f"memory of a {BIG_BATCH:,}-launch batch (MB)", mem["growth"], None, "< 200 MB",
         mem["growth"] < 200, ""),
    ]

    def shown(value: float, unit: str) -> str:
        return f"{value:,.1f}{unit}" if value < 1e4 else f"{value:,.0f}{unit}"

    tw = max(len(t[0]) for t in targets)
    print(f"  {'target (speed issue)':<{tw}}  {'measured':>12}  {'from CPU':>10}  {'target':>11}  verdict")
    print("  " + "-" * (tw + 48))
    for name, value, cpu_value, target, ok, unit in targets:
        cpu_text = shown(cpu_value, unit) if cpu_value is not None else ""
        verdict = "" if ok is None else ("met" if ok else "NOT MET")
        print(f"  {name:<{tw}}  {shown(value, unit):>12}  {cpu_text:>10}  {target:>11}  {verdict}")
    print("  (one-thread rows are judged from CPU time: the machine may be shared; the other rows from wall time)")
    print(f"  accuracy of the adaptive flights compared with scipy: {acc_note}")
    print(f"\n  total benchmark time {time.perf_counter() - started:.1f} s, "
          f"load average {os.getloadavg()[0]:.2f} at the end")
    print()
    return peer_table(quick, mem)


# Against the numba peer ----------------------------------------------------------------------------


def random_shots(n: int, seed: int) -> dict[str, np.ndarray]:
    """n random launches over the Stepanek range: 15-30 m/s, 0-20 deg, -3200..3200 rpm."""
    rng = np.random.default_rng(seed)
    return {"speed": rng.uniform(15.0, 30.0, n), "angle": rng.uniform(0.0, 20.0, n),
            "spin": rng.uniform(-3200.0, 3200.0, n)}


def cpu_per_call(fn: Callable[[], Any], calls: int) -> float:
    """CPU time (s) per call of ``calls`` back-to-back calls (this process, all threads)."""
    c0 = time.process_time()
    for _ in range(calls):
        fn()
    return (time.process_time() - c0) / calls


def interleaved(fns: dict[str, Callable[[], Any]], repeats: int) -> dict[str, tuple[float, float]]:
    """Median wall and CPU time (s) of each function, the functions taking turns, so that a load
    change on a shared machine hits all of them alike."""
    walls: dict[str, list[float]] = {k: [] for k in fns}
    cpus: dict[str, list[float]] = {k: [] for k in fns}
    for fn in fns.values():
        fn()  # warm up (numba compiles here, threads start)
    for _ in range(repeats):
        for name, fn in fns.items():
            c0, t0 = time.process_time(), time.perf_counter()
            fn()
            walls[name].append(time.perf_counter() - t0)
            cpus[name].append(time.process_time() - c0)
    return {k: (statistics.median(walls[k]), statistics.median(cpus[k])) for k in fns}


def peer_table(quick: bool, mem: dict[str, float]) -> int:
    """The speed issue's table: spinflight against the numba peer, every ratio from this run."""
    try:
        import numba

        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import numba_peer as peer
    except ImportError:
        print("  numba peer skipped: pip install numba")
        return 0
    started = time.perf_counter()
    repeats = 3 if quick else 5
    batch_n = 20_000 if quick else 100_000
    rk4_n = 1_000 if quick else 5_000
    p = spinflight.simulate().parameters
    height, mass, diameter, density, gravity, big_k, net_x = peer.paper_constants(p)
    rtol, atol, max_time = p["rtol"], p["atol"], p["max_time"]
    consts = (height, mass, diameter, density, gravity, big_k, net_x)

    # Single calls, the 20 benchmark shots: median over shots of the CPU time per call.
    shots = make_shots()
    ref_x = [scipy_landing({**p, **s}, REFERENCE_TOL)[1] for s in shots]
    calls = 300 if quick else 1000
    sim = spinflight.Simulator()
    single: dict[str, list[float]] = {"simulate": [], "Simulator": [], "core": [], "numba": [],
                                      "numba_rk4": [], "simulate_rk4": [], "simulate_x": []}
    err: dict[str, list[float]] = {"simulate": [], "numba": []}
    edges: list[float] = []  # simulate() minus the core's simulate, per pair
    for shot, xr in zip(shots, ref_x):
        v, a, w = shot["speed"], shot["angle"], shot["spin"]
        scenario = spinflight.make_scenario(**shot)
        fns = {
            "simulate": lambda: spinflight.simulate(speed=v, angle=a, spin=w),
            "Simulator": lambda: sim(speed=v, angle=a, spin=w),
            "numba": lambda: peer.fly_dop853(v, a, w, *consts, rtol, atol, max_time),
            # What a loop reading the landing point pays (the peer's call returns it).
            "simulate_x": lambda: spinflight.simulate(speed=v, angle=a, spin=w).landing.x,
        }
        for f in fns.values():
            f()
        for _ in range(repeats):
            # The edge from the core's loop and the simulate() calls on either side of it (a load
            # that drifts steadily cancels out; medians of separate rows would count any change).
            before = cpu_per_call(fns["simulate"], calls)
            single["core"].append(_core.time_simulate(scenario, calls))
            after = cpu_per_call(fns["simulate"], calls)
            edges.append(0.5 * (before + after) - single["core"][-1])
            single["simulate"] += [before, after]
            for name in ("Simulator", "numba", "simulate_x"):
                single[name].append(cpu_per_call(fns[name], calls))
        err["simulate"].append(abs(spinflight.simulate(speed=v, angle=a, spin=w).landing.x - xr))
        err["numba"].append(abs(peer.fly_dop853(v, a, w, *consts, rtol, atol, max_time)[1] - xr))
    # RK4 single calls: the same 20 shots, the two taking turns (a call is ~0.2 ms).
    rk4_calls = 3 if quick else 5
    for shot in shots:
        v, a, w = shot["speed"], shot["angle"], shot["spin"]
        rk4_fns = {
            "simulate_rk4": lambda: spinflight.simulate(speed=v, angle=a, spin=w, method="rk4", step=RK4_STEP),
            "numba_rk4": lambda: peer.fly_rk4(v, a, w, *consts, RK4_STEP, max_time),
        }
        for f in rk4_fns.values():
            f()
        for _ in range(repeats):
            for name, f in rk4_fns.items():
                single[name].append(cpu_per_call(f, rk4_calls))
    one = {k: statistics.median(vs) for k, vs in single.items()}

    # Batches on two threads.
    numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
    cols = random_shots(batch_n, 14)
    rk4_cols = random_shots(rk4_n, 15)
    f64 = {k: np.ascontiguousarray(v) for k, v in cols.items()}
    r64 = {k: np.ascontiguousarray(v) for k, v in rk4_cols.items()}
    batches = interleaved({
        "spinflight": lambda: spinflight.simulate_batch(threads=2, progress=False, **cols),
        "numba": lambda: peer.batch_dop853(f64["speed"], f64["angle"], f64["spin"], *consts, rtol, atol,
                                           max_time),
        "spinflight_1": lambda: spinflight.simulate_batch(threads=1, progress=False, **cols),
    }, max(1, repeats - 2))
    rk4 = interleaved({
        "spinflight": lambda: spinflight.simulate_batch(threads=2, progress=False, method="rk4",
                                                        step=RK4_STEP, **rk4_cols),
        "numba": lambda: peer.batch_rk4(r64["speed"], r64["angle"], r64["spin"], *consts, RK4_STEP,
                                        max_time),
    }, max(1, repeats - 2))
    ours = spinflight.simulate_batch(threads=2, progress=False, **cols)
    theirs = peer.batch_dop853(f64["speed"], f64["angle"], f64["spin"], *consts, rtol, atol, max_time)
    landed = float(ours.landed.sum())
    agree = float(np.max(np.abs(ours.landing.x - theirs[1])))

    # Right-hand side.
    planar = spinflight.make_scenario(**shots[0])
    ns_chain = _core.time_rhs(planar, 500_000 if quick else 2_000_000) * 1e9
    ns_lanes = _core.time_rhs_lanes(planar, 500_000 if quick else 2_000_000) * 1e9
    spatial = spinflight.make_scenario(**shots[0], wind_y=1.0)
    ns_chain3 = _core.time_rhs(spatial, 500_000 if quick else 2_000_000) * 1e9
    ns_lanes3 = _core.time_rhs_lanes(spatial, 500_000 if quick else 2_000_000) * 1e9

    print("spinflight against the numba peer (numba " + numba.__version__ + ", "
          f"lanes: {_core.lanes_instruction_set()}, load average {os.getloadavg()[0]:.2f})")
    print("  single calls: CPU time per call, median over 20 shots x repeats; batches: median wall "
          f"time of {max(1, repeats - 2)} interleaved runs on 2 threads ({batch_n:,} random shots, "
          f"RK4 {rk4_n:,})")
    print(f"  landing error vs scipy DOP853 rtol=atol={REFERENCE_TOL:g}: spinflight max "
          f"{max(err['simulate']):.1e} m, numba peer max {max(err['numba']):.1e} m; the two batches "
          f"agree to {agree:.1e} m")
    print()
    nb, sb = batches["numba"], batches["spinflight"]
    nr, sr = rk4["numba"], rk4["spinflight"]
    rows = [
        ("one default simulate()", one["simulate"], one["numba"], 1.0),
        ("one Simulator call (prepared scenario)", one["Simulator"], one["numba"], None),
        ("one simulate(), its landing x read", one["simulate_x"], one["numba"], None),
        ("batch of random shots, 2 threads, per flight", sb[0] / batch_n, nb[0] / batch_n, 3.0),
        ("  the same from CPU time", sb[1] / batch_n, nb[1] / batch_n, None),
        ("RK4 h = 1e-3 batch, 2 threads, per flight", sr[0] / rk4_n, nr[0] / rk4_n, 3.0),
        ("  the same from CPU time", sr[1] / rk4_n, nr[1] / rk4_n, None),
        ("one RK4 h = 1e-3 simulate()", one["simulate_rk4"], one["numba_rk4"], None),
    ]
    w = max(len(r[0]) for r in rows)
    print(f"  {'what':<{w}}  {'spinflight':>11}  {'numba peer':>11}  {'speed ratio':>11}  {'target':>7}  verdict")
    print("  " + "-" * (w + 58))
    for name, ours_t, peer_t, target in rows:
        ratio = peer_t / ours_t
        verdict = "" if target is None else ("met" if ratio >= target else "NOT MET")
        tt = "" if target is None else f">= {target:g}x"
        print(f"  {name:<{w}}  {fmt_time(ours_t):>11}  {fmt_time(peer_t):>11}  {ratio:10.2f}x  {tt:>7}  {verdict}")
    print()
    lps = landed / sb[0]
    overhead = statistics.median(edges)
    print(f"  batch landings/s, 2 threads: {lps:,.0f} (target >= 500,000: {'met' if lps >= 500_000 else 'NOT MET'}); "
          f"1 thread {batch_n / batches['spinflight_1'][0]:,.0f}/s, speedup 1 -> 2 threads "
          f"{batches['spinflight_1'][0] / sb[0]:.2f}x")
    print(f"  simulate() edge overhead (all but the core's simulate, median of {len(edges)} back-to-back pairs): "
          f"{fmt_time(overhead).strip()} (core {fmt_time(one['core']).strip()}; quartiles "
          f"{fmt_time(float(np.percentile(edges, 25))).strip()} .. {fmt_time(float(np.percentile(edges, 75))).strip()}; "
          f"target < 3 us: {'met' if overhead < 3e-6 else 'NOT MET'})")
    print(f"  memory of a {BIG_BATCH:,}-launch batch: {mem['growth']:.1f} MB "
          f"(target <= 200 MB: {'met' if mem['growth'] <= 200 else 'NOT MET'})")
    print(f"  ns per right-hand-side evaluation (CPU time, dependent chain): planar {ns_chain:.1f} scalar, "
          f"{ns_lanes:.1f} per lane in the {_core.lanes_instruction_set()} lanes; "
          f"spatial {ns_chain3:.1f} scalar, {ns_lanes3:.1f} per lane")
    print(f"  peer table time {time.perf_counter() - started:.1f} s, load average {os.getloadavg()[0]:.2f} at the end")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
