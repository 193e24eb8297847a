"""Least-squares fit of model parameters to one or several tracked flights.

Residuals are model minus measurement in x and z at every measured time (metres, equal
weights). Free parameters are chosen by name:

- per flight (one value for each flight): ``speed``, ``angle``, ``height``, ``spin`` and ``t0``
  (the launch time on the data's clock: a time offset between model and video);
- shared by all flights: ``cd``, ``cl`` (constant model), ``cd_scale``, ``cl_scale`` (factors on
  the Stepanek fits), or any other numeric model parameter (``stepanek_k``, ``density``...).

Parameters that are not free stay fixed: launch ones at the values estimated from the data,
the others at the given or preset values. Each evaluation runs the C++ core: the parameter
vector and its finite-difference neighbours go to the core as one batch for the Jacobian, and
the ``t0`` column is exact (minus the model velocity). Standard errors and the covariance come
from that Jacobian with the residual variance, s^2 (J^T J)^-1.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..parameters import NUMERIC, make_scenario, scenario_parameters
from .compare import Comparison, compare
from .initial_state import InitialState, initial_state
from .model import model_states
from .readers import TrackedFlight

#: Parameters with one value per flight.
PER_FLIGHT = ("speed", "angle", "height", "spin", "t0")
#: Shared aerodynamic parameters people usually fit.
AERO = ("cd", "cl", "cd_scale", "cl_scale")
#: Default bounds; t0 is bounded to +-0.05 s around the first point.
DEFAULT_BOUNDS: dict[str, tuple[float, float]] = {
    "speed": (0.5, 80.0), "angle": (-80.0, 80.0), "height": (0.0, 20.0), "spin": (-20000.0, 20000.0),
    "cd": (0.0, 3.0), "cl": (-3.0, 3.0), "cd_scale": (0.0, 5.0), "cl_scale": (-5.0, 5.0),
}
T0_WINDOW = 0.05
#: Finite-difference steps: absolute for the launch, relative (x max(|p|, 1)) for the rest.
FD_STEP = {"speed": 1e-4, "angle": 1e-4, "height": 1e-5, "spin": 0.05}
FD_RELATIVE = 1e-5
#: Above this condition number of the column-scaled Jacobian some combination of parameters is
#: determined a million times worse than the best one: reported as not identifiable.
CONDITION_LIMIT = 1e6
#: Trust-region subproblem solver: "lsmr" needs only products with J, no LAPACK factorisation
#: of the tall Jacobian (which threaded BLAS makes slow on a busy machine).
TR_SOLVER = "lsmr"
#: Launch-plane parameters a fit may not use (the reading is two-dimensional).
_NOT_FITTABLE = ("azimuth", "wind_y", "spin_axis_x", "spin_axis_y", "spin_axis_z", "step", "rtol", "atol", "max_time")


@dataclass(frozen=True)
class FitParameter:
    """One fitted or fixed parameter: value, standard error (NaN when fixed), the flight it
    belongs to (None when shared) and whether it ended on a bound."""

    name: str
    value: float
    stderr: float
    free: bool
    flight: int | None = None
    at_bound: bool = False


@dataclass(frozen=True)
class FitResult:
    """The outcome of :func:`fit`.

    ``parameters`` maps display names (``spin``, or ``spin[1]`` for flight 1 of several) to
    :class:`FitParameter`; ``free`` lists the free ones in the order of ``covariance``.
    ``converged`` is the optimizer's verdict, ``identifiable`` whether the data pin down every
    free parameter (column-scaled Jacobian condition number below 1e6); ``message`` says why
    not. ``comparisons`` are the flights against the fitted model.
    """

    parameters: dict[str, FitParameter]
    free: tuple[str, ...]
    covariance: np.ndarray
    rms: float
    converged: bool
    identifiable: bool
    message: str
    warnings: tuple[str, ...]
    n_points: int
    n_evaluations: int
    condition: float
    seconds: float
    comparisons: list[Comparison] = field(repr=False)
    preset: str | None = None

    def value(self, name: str) -> float:
        return self.parameters[name].value

    def stderr(self, name: str) -> float:
        return self.parameters[name].stderr

    @property
    def correlation(self) -> np.ndarray:
        sd = np.sqrt(np.diag(self.covariance))
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.covariance / np.outer(sd, sd)

    def to_dict(self) -> dict[str, Any]:
        """The JSON shape of ``spinflight fit --json``."""
        return {
            "parameters": {
                k: {"value": p.value, "stderr": p.stderr if p.free else None, "free": p.free,
                    "flight": p.flight, "at_bound": p.at_bound}
                for k, p in self.parameters.items()
            },
            "free": list(self.free),
            "covariance": self.covariance.tolist(),
            "rms": self.rms,
            "converged": self.converged,
            "identifiable": self.identifiable,
            "message": self.message,
            "warnings": list(self.warnings),
            "n_points": self.n_points,
            "n_evaluations": self.n_evaluations,
            "condition": self.condition,
            "seconds": self.seconds,
            "flights": [
                {"source": c.flight.source, "data_set": c.flight.data_set, **c.deviations.to_dict()}
                for c in self.comparisons
            ],
            "preset": self.preset,
        }


def _require_scipy() -> Any:
    try:
        from scipy import optimize
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ValueError(
            "fitting needs scipy: pip install 'spinflight[fit]' (or pip install scipy)"
        ) from exc
    return optimize


@dataclass
class _Slot:
    name: str
    flight: int | None  # None: shared


class _Problem:
    """The residual function and its Jacobian over a layout of free parameters."""

    def __init__(
        self,
        flights: Sequence[TrackedFlight],
        inits: Sequence[InitialState],
        slots: list[_Slot],
        launch: list[dict[str, float]],
        shared: dict[str, Any],
        preset: str | None,
    ) -> None:
        self.flights, self.inits, self.slots = flights, inits, slots
        self.launch, self.shared, self.preset = launch, shared, preset
        self.x = [i.direction * (f.x - i.x0) for f, i in zip(flights, inits)]
        self.z = [f.z for f in flights]
        self.n_residuals = 2 * sum(len(f) for f in flights)
        self.evaluations = 0
        self._cache: tuple[np.ndarray, list[np.ndarray]] | None = None

    def unpack(self, p: np.ndarray) -> tuple[list[dict[str, float]], dict[str, Any]]:
        launch = [dict(d) for d in self.launch]
        shared = dict(self.shared)
        for value, slot in zip(p, self.slots):
            if slot.flight is None:
                shared[slot.name] = float(value)
            else:
                launch[slot.flight][slot.name] = float(value)
        return launch, shared

    def _run(self, rows: list[tuple[int, dict[str, float], dict[str, Any]]]) -> list[np.ndarray]:
        """States (x, z, vx, vz) at each row's flight times: rows are (flight, launch, shared)."""
        taus = [self.flights[f].t - launch["t0"] for f, launch, _ in rows]
        union = np.unique(np.concatenate(taus))
        keys = set()
        for _, launch, shared in rows:
            keys.update(k for k in launch if k != "t0")
            keys.update(shared)
        params: dict[str, Any] = {}
        for k in keys:
            values = [launch[k] if k in launch else shared[k] for _, launch, shared in rows]
            if all(np.array_equal(v, values[0]) for v in values[1:]) or isinstance(values[0], str):
                params[k] = values[0]  # one value for every row (words, vectors such as wind)
            else:
                params[k] = np.asarray(values, dtype=float)
        states = model_states(union, self.preset, **params)
        self.evaluations += len(rows)
        return [states.states[r, np.searchsorted(union, tau)] for r, tau in enumerate(taus)]

    def _residuals(self, states: list[np.ndarray]) -> np.ndarray:
        parts = []
        for f, s in enumerate(states):
            parts += [s[:, 0] - self.x[f], s[:, 1] - self.z[f]]
        return np.concatenate(parts)

    def centre(self, p: np.ndarray) -> list[np.ndarray]:
        if self._cache is not None and np.array_equal(self._cache[0], p):
            return self._cache[1]
        launch, shared = self.unpack(p)
        states = self._run([(f, launch[f], shared) for f in range(len(self.flights))])
        self._cache = (p.copy(), states)
        return states

    def residuals(self, p: np.ndarray) -> np.ndarray:
        return self._residuals(self.centre(p))

    def jacobian(self, p: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        centre = self.centre(p)
        launch, shared = self.unpack(p)
        offsets = np.cumsum([0] + [2 * len(f) for f in self.flights])
        jac = np.zeros((self.n_residuals, len(p)))
        rows: list[tuple[int, dict[str, float], dict[str, Any]]] = []
        owners: list[tuple[int, int, int, list[float]]] = []  # (column, flight, first row, steps)
        for j, slot in enumerate(self.slots):
            if slot.name == "t0":
                f = slot.flight
                assert f is not None
                s = centre[f]
                n = len(s)
                # r = model(t - t0) - measured, so dr/dt0 = -velocity.
                jac[offsets[f]: offsets[f] + n, j] = -s[:, 2]
                jac[offsets[f] + n: offsets[f + 1], j] = -s[:, 3]
                continue
            h = FD_STEP.get(slot.name, FD_RELATIVE * max(abs(p[j]), 1.0))
            # Central differences where the bounds allow, one-sided against the centre otherwise.
            steps = [s for s in (h, -h) if lower[j] <= p[j] + s <= upper[j]]
            for f in range(len(self.flights)) if slot.flight is None else [slot.flight]:
                first = len(rows)
                for step in steps:
                    q = p.copy()
                    q[j] += step
                    ql, qs = self.unpack(q)
                    rows.append((f, ql[f], qs))
                owners.append((j, f, first, steps))
        if rows:
            states = self._run(rows)
            for j, f, first, steps in owners:
                n = len(centre[f])
                lo = offsets[f]
                if len(steps) == 2:
                    a, b = states[first], states[first + 1]
                    span = steps[0] - steps[1]
                else:
                    a, b, span = states[first], centre[f], steps[0]
                jac[lo: lo + n, j] = (a[:, 0] - b[:, 0]) / span
                jac[lo + n: lo + 2 * n, j] = (a[:, 1] - b[:, 1]) / span
        return jac


def _display(name: str, flight: int | None, n_flights: int) -> str:
    return name if flight is None or n_flights == 1 else f"{name}[{flight}]"


def _per_flight_values(name: str, value: Any, n: int) -> list[float]:
    if isinstance(value, (list, tuple, np.ndarray)):
        if len(value) != n:
            raise ValueError(f"{name} has {len(value)} values for {n} flights")
        return [float(v) for v in value]
    return [float(value)] * n


def fit(
    flights: TrackedFlight | Sequence[TrackedFlight],
    free: Sequence[str] = ("spin",),
    preset: str | None = "paper",
    *,
    start: Mapping[str, Any] | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    initial_method: str = "fit",
    max_evaluations: int = 200,
    **model: Any,
) -> FitResult:
    """Fit the ``free`` parameters to one or several tracked flights.

    ``start`` gives start (or, for parameters that are not free, fixed) values by name; per-flight
    names take a scalar or one value per flight. ``bounds`` maps names to (low, high) and
    replaces the defaults in :data:`DEFAULT_BOUNDS`. ``model`` holds other model keywords (the
    coefficient model ``aero``, the ball, ``spin`` for every flight...). Launch speed, angle,
    height and time start from each flight's estimated initial state (``initial_method``).
    Fitting ``cd``/``cl`` needs ``aero="constant"``; ``cd_scale``/``cl_scale`` the Stepanek model.
    """
    optimize = _require_scipy()
    t_begin = time.perf_counter()  # after the (one-off) scipy import
    flight_list = [flights] if isinstance(flights, TrackedFlight) else list(flights)
    if not flight_list:
        raise ValueError("no flights to fit")
    n_f = len(flight_list)
    free = [f.strip() for f in free if f.strip()]
    if not free:
        raise ValueError("no free parameters: name at least one (e.g. spin, cl_scale)")
    if len(set(free)) != len(free):
        raise ValueError(f"free parameters repeat a name: {', '.join(free)}")
    fittable = set(PER_FLIGHT) | (set(NUMERIC) - set(_NOT_FITTABLE))
    for name in free:
        if name not in fittable:
            raise ValueError(
                f"cannot fit {name!r}: free parameters are {', '.join(PER_FLIGHT)} (per flight) "
                f"and {', '.join(AERO)} or another numeric model parameter (shared)"
            )
    start = dict(start or {})
    for name in ("speed", "angle", "height"):
        if name in model:
            raise ValueError(f"{name} comes from the tracked data; give a start value with start={{{name!r}: ...}}")
    base = scenario_parameters(make_scenario(preset, **{k: v for k, v in model.items() if k != "spin"}))
    aero = base["aero"]
    if aero != "constant" and ({"cd", "cl"} & set(free)):
        raise ValueError("free cd/cl need the constant coefficient model (aero='constant'); "
                         "with the Stepanek model fit cd_scale/cl_scale")
    if aero == "constant" and ({"cd_scale", "cl_scale"} & set(free)):
        raise ValueError("free cd_scale/cl_scale scale the Stepanek fits (aero='stepanek'); "
                         "with constant coefficients fit cd/cl")

    inits = [initial_state(f, initial_method) for f in flight_list]
    spins = _per_flight_values("spin", start.pop("spin", model.pop("spin", base["spin"])), n_f)
    launch: list[dict[str, float]] = [
        {"speed": i.speed, "angle": i.angle, "height": i.height, "spin": s, "t0": i.t0}
        for i, s in zip(inits, spins)
    ]
    for name in ("speed", "angle", "height", "t0"):
        if name in start:
            for f, v in enumerate(_per_flight_values(name, start.pop(name), n_f)):
                launch[f][name] = v
    shared: dict[str, Any] = {k: v for k, v in model.items()}
    for name in list(start):
        if name not in NUMERIC:
            raise ValueError(f"start value for unknown parameter {name!r}")
        shared[name] = float(start.pop(name))
    for name in free:
        if name not in PER_FLIGHT and name not in shared:
            shared[name] = float(base[name])
    # The fit works in the launch plane.
    shared.setdefault("azimuth", 0.0)

    slots: list[_Slot] = []
    x0, lower, upper = [], [], []
    user_bounds = dict(bounds or {})
    for name in user_bounds:
        if name not in free:
            raise ValueError(f"bounds given for {name!r}, which is not free (free: {', '.join(free)})")
    for name in free:
        owners: list[int | None] = list(range(n_f)) if name in PER_FLIGHT else [None]
        for f in owners:
            value = launch[f][name] if f is not None else shared[name]
            if name == "t0":
                assert f is not None
                lo, hi = flight_list[f].t[0] - T0_WINDOW, flight_list[f].t[0] + T0_WINDOW
            else:
                lo, hi = DEFAULT_BOUNDS.get(name, (-math.inf, math.inf))
            if name in user_bounds:
                lo, hi = (float(b) for b in user_bounds[name])
                if not lo < hi:
                    raise ValueError(f"bounds for {name}: low {lo} must be below high {hi}")
            label = _display(name, f, n_f)
            if not lo <= value <= hi:
                raise ValueError(f"start value {label} = {value:.6g} is outside its bounds [{lo:g}, {hi:g}]")
            slots.append(_Slot(name, f))
            x0.append(value)
            lower.append(lo)
            upper.append(hi)
    p0, lo_a, hi_a = np.array(x0), np.array(lower), np.array(upper)
    # Keep the start strictly inside the bounds (the trust-region method requires it).
    span = np.where(np.isfinite(hi_a - lo_a), hi_a - lo_a, 1.0)
    p0 = np.clip(p0, lo_a + 1e-10 * span, hi_a - 1e-10 * span)

    problem = _Problem(flight_list, inits, slots, launch, shared, preset)
    res = optimize.least_squares(
        problem.residuals, p0, jac=lambda p: problem.jacobian(p, lo_a, hi_a), bounds=(lo_a, hi_a),
        method="trf", x_scale="jac", max_nfev=max_evaluations,
        tr_solver=TR_SOLVER if len(p0) > 2 else "exact",
    )
    p = res.x
    # least_squares keeps the residuals and the Jacobian of the accepted point: no re-run.
    r = np.asarray(res.fun)
    jac = np.asarray(res.jac)
    m, n = jac.shape
    dof = m - n
    s2 = float(r @ r) / dof if dof > 0 else math.nan
    norms = np.linalg.norm(jac, axis=0)
    warnings: list[str] = []
    labels = [_display(s.name, s.flight, n_f) for s in slots]
    # A parameter whose finite-difference step moves no residual by more than 1e-8 m (far
    # below the ~1e-5 m a step of any parameter the model uses makes) does not enter the model,
    # e.g. spin with constant coefficients.
    steps = np.array([1e-6 if sl.name == "t0" else FD_STEP.get(sl.name, FD_RELATIVE * max(abs(v), 1.0))
                      for sl, v in zip(slots, p)])
    zero = np.max(np.abs(jac), axis=0) * steps < 1e-8
    if np.any(zero):
        names = ", ".join(lab for lab, z in zip(labels, zero) if z)
        identifiable, cond = False, math.inf
        message = f"not identifiable: the model does not depend on {names} here; fix it"
        cov = np.full((n, n), math.nan)
    else:
        # Singular values and vectors of the column-scaled Jacobian from its small normal
        # matrix (an n x n eigenproblem instead of a LAPACK factorisation of the tall J).
        scaled = jac / norms
        lam, vec = np.linalg.eigh(scaled.T @ scaled)
        order = np.argsort(lam)[::-1]
        sv = np.sqrt(np.clip(lam[order], 0.0, None))
        vt = vec[:, order].T
        cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
        identifiable = cond < CONDITION_LIMIT
        kept = sv > sv[0] / 1e12
        inv = np.where(kept, 1.0 / np.where(kept, sv, 1.0) ** 2, 0.0)
        cov = s2 * (vt.T * inv) @ vt / np.outer(norms, norms)
        if identifiable:
            message = "ok"
        else:
            weak = vt[-1]
            involved = [lab for lab, w in zip(labels, weak) if abs(w) > 0.3]
            message = (
                f"not identifiable: {', '.join(involved)} cannot be told apart from these data "
                f"(condition number {cond:.2g}); fix one of them or add flights"
            )
        corr = cov / np.outer(np.sqrt(np.diag(cov)), np.sqrt(np.diag(cov)))
        for a in range(n):
            for b in range(a + 1, n):
                if abs(corr[a, b]) > 0.99 and identifiable:
                    warnings.append(f"{labels[a]} and {labels[b]} are strongly correlated (r = {corr[a, b]:+.3f})")
    converged = bool(res.success) and res.status > 0
    if not converged:
        message = (
            f"did not converge after {res.nfev} evaluations ({res.message}); try other start values "
            "or fewer free parameters" + ("" if identifiable else "; " + message)
        )
    at_bound = (np.abs(p - lo_a) <= 1e-8 * span) | (np.abs(p - hi_a) <= 1e-8 * span)
    for lab, hit, v in zip(labels, at_bound, p):
        if hit:
            warnings.append(f"{lab} = {v:.6g} ended on a bound: its standard error means little")

    fitted_launch, fitted_shared = problem.unpack(p)
    stderr = np.sqrt(np.clip(np.diag(cov), 0.0, None)) if n else np.array([])
    parameters: dict[str, FitParameter] = {}
    index = {(s.name, s.flight): j for j, s in enumerate(slots)}
    for f in range(n_f):
        for name in PER_FLIGHT:
            j = index.get((name, f))
            parameters[_display(name, f, n_f)] = FitParameter(
                name, float(fitted_launch[f][name]), float(stderr[j]) if j is not None else math.nan,
                j is not None, f, bool(at_bound[j]) if j is not None else False,
            )
    for name in free:
        if name in PER_FLIGHT:
            continue
        j = index[(name, None)]
        parameters[name] = FitParameter(name, float(fitted_shared[name]), float(stderr[j]), True, None, bool(at_bound[j]))

    comparisons = []
    for f, (flight, init) in enumerate(zip(flight_list, inits)):
        lf = fitted_launch[f]
        rad = math.radians(lf["angle"])
        fitted_init = InitialState(
            t0=lf["t0"], x0=init.x0, height=lf["height"], vx=lf["speed"] * math.cos(rad),
            vz=lf["speed"] * math.sin(rad), direction=init.direction, method="fitted",
            n_points=len(flight), stderr={k: parameters[_display(k, f, n_f)].stderr for k in ("speed", "angle", "height", "t0")},
        )
        comparisons.append(compare(flight, preset, initial=fitted_init, spin=lf["spin"], **fitted_shared))
    return FitResult(
        parameters=parameters,
        free=tuple(labels),
        covariance=cov,
        rms=float(np.sqrt(np.mean(r * r))) * math.sqrt(2.0),
        converged=converged,
        identifiable=identifiable,
        message=message,
        warnings=tuple(warnings),
        n_points=sum(len(f) for f in flight_list),
        n_evaluations=problem.evaluations,
        condition=cond,
        seconds=time.perf_counter() - t_begin,
        comparisons=comparisons,
        preset=preset,
    )
