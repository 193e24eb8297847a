"""Least-squares fit of model parameters to one or several tracked flights.

Residuals are model minus measurement in x and z at every measured time (metres; equal
weights, or per-point weights from a quality column with ``weights=``). Free parameters are chosen by name:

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
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..parameters import NUMERIC, make_scenario, scenario_parameters
from .compare import Comparison, compare
from .initial_state import InitialState, initial_state
from .model import model_states
from .readers import TrackedFlight

#: Parameters with one value per flight (azimuth for 3D flights only; with a spin vector,
#: "spin" stands for its three components spin_x, spin_y, spin_z in the data's frame).
PER_FLIGHT = ("speed", "angle", "height", "spin", "t0", "azimuth")
SPIN_COMPONENTS = ("spin_x", "spin_y", "spin_z")
#: The launch state, free by default together with the spin (azimuth only in 3D).
LAUNCH = ("speed", "angle", "height", "t0", "azimuth")
#: Shared aerodynamic parameters people usually fit.
AERO = ("cd", "cl", "cd_scale", "cl_scale")
#: Default bounds; t0 is bounded to +-0.05 s around the first point.
DEFAULT_BOUNDS: dict[str, tuple[float, float]] = {
    "speed": (0.5, 80.0), "angle": (-89.0, 89.0), "height": (-1000.0, 1000.0), "spin": (-20000.0, 20000.0),
    "azimuth": (-180.0, 180.0), "spin_x": (-20000.0, 20000.0), "spin_y": (-20000.0, 20000.0),
    "spin_z": (-20000.0, 20000.0),
    "cd": (0.0, 3.0), "cl": (-3.0, 3.0), "cd_scale": (0.0, 5.0), "cl_scale": (-5.0, 5.0),
}
T0_WINDOW = 0.05
#: Finite-difference steps: absolute for the launch, relative (x max(|p|, 1)) for the rest.
FD_STEP = {"speed": 1e-4, "angle": 1e-4, "height": 1e-5, "spin": 0.05, "azimuth": 1e-4,
           "spin_x": 0.05, "spin_y": 0.05, "spin_z": 0.05}
FD_RELATIVE = 1e-5
#: Above this condition number of the column-scaled Jacobian some combination of parameters is
#: determined a million times worse than the best one: reported as not identifiable.
CONDITION_LIMIT = 1e6
#: Trust-region subproblem solver: "lsmr" needs only products with J, no LAPACK factorisation
#: of the tall Jacobian (which threaded BLAS makes slow on a busy machine).
TR_SOLVER = "lsmr"
#: Model parameters a fit may not use as shared ones (the launch and the solver).
_NOT_FITTABLE = ("azimuth", "spin_axis_x", "spin_axis_y", "spin_axis_z", "step", "rtol", "atol", "max_time", "speed", "angle", "height", "spin")
#: Most model states (rows x sample times) one batch run may hold (48 bytes each).
MAX_BATCH_SAMPLES = 2_000_000
#: "A few points dominate the residuals": the largest 1 % of the points (at least 1, at most 5)
#: carry more than this share of the sum of squared residuals.
DOMINANT_SHARE = 0.5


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
    #: How the points were weighted (None: equally), e.g. "1/residual^2 (column 'pt1_dltres')".
    weights: str | None = None
    #: With weights: the weighted residuals' rms (m), the noise of a point of mean weight.
    weighted_rms: float | None = None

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
                {"source": c.flight.source, "notes": list(c.flight.notes), "data_set": c.flight.data_set, "track": c.flight.track,
                 "dimensions": 3 if c.flight.is_3d else 2, **c.deviations.to_dict(),
                 "validity": None if c.validity is None else {"bounded": c.validity.bounded, **c.validity.to_dict()}}
                for c in self.comparisons
            ],
            "preset": self.preset,
            "weights": self.weights,
            "weighted_rms": self.weighted_rms,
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


def _model_keywords(flight: TrackedFlight, init: InitialState, launch: Mapping[str, float]) -> dict[str, float]:
    """Model keywords of one flight's launch values (t0 aside)."""
    out = {"speed": launch["speed"], "angle": launch["angle"], "height": launch["height"],
           "azimuth": launch.get("azimuth", 0.0)}
    if "spin_x" in launch:
        out.update(_spin_axis_keywords(flight, init, [launch[k] for k in SPIN_COMPONENTS]))
    else:
        out["spin"] = launch["spin"]
    return out


def _spin_axis_keywords(flight: TrackedFlight, init: InitialState, vector: Sequence[float]) -> dict[str, float]:
    w = flight.to_level(vector)
    if not init.is_3d and init.direction < 0:
        w = np.array([-w[0], -w[1], w[2]])
    mag = float(np.linalg.norm(w))
    if mag == 0.0:  # no spin: any axis will do
        return {"spin": 0.0, "spin_axis_x": 0.0, "spin_axis_y": 1.0, "spin_axis_z": 0.0}
    return {"spin": mag, "spin_axis_x": float(w[0] / mag), "spin_axis_y": float(w[1] / mag), "spin_axis_z": float(w[2] / mag)}


class _Problem:
    """The residual function and its Jacobian over a layout of parameters (``slots``)."""

    def __init__(
        self,
        flights: Sequence[TrackedFlight],
        inits: Sequence[InitialState],
        slots: list[_Slot],
        launch: list[dict[str, float]],
        shared: dict[str, Any],
        preset: str | None,
        ground: float | None,
        sqrt_weights: np.ndarray | None = None,
    ) -> None:
        self.flights, self.inits, self.slots = flights, inits, slots
        self.launch, self.shared, self.preset, self.ground = launch, shared, preset, ground
        self.points = [i.model_points(f)[1] for f, i in zip(flights, inits)]
        # Residual components per flight: (x, z) in 2D, (x, y, z) in 3D.
        self.axes = [(0, 1, 2) if f.is_3d else (0, 2) for f in flights]
        sizes = [len(f) * len(a) for f, a in zip(flights, self.axes)]
        self.offsets = np.cumsum([0] + sizes)
        self.n_residuals = int(self.offsets[-1])
        # per residual: the square root of its point's weight (None: equal weights)
        self.sqrt_w = sqrt_weights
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
        """Full states (x, y, z, vx, vy, vz) at each row's flight times: rows are (flight, launch,
        shared). Long records run in groups of rows so that one batch holds at most
        :data:`MAX_BATCH_SAMPLES` states."""
        per_row = max(len(self.flights[f]) for f, _, _ in rows) * len({f for f, _, _ in rows})
        group = max(1, MAX_BATCH_SAMPLES // max(per_row, 1))
        if len(rows) > group:
            out: list[np.ndarray] = []
            for k in range(0, len(rows), group):
                out += self._run_batch(rows[k:k + group])
            return out
        return self._run_batch(rows)

    def _run_batch(self, rows: list[tuple[int, dict[str, float], dict[str, Any]]]) -> list[np.ndarray]:
        taus = [self.flights[f].t - launch["t0"] for f, launch, _ in rows]
        union = np.unique(np.concatenate(taus))
        per_row = [{**shared, **_model_keywords(self.flights[f], self.inits[f], launch)} for f, launch, shared in rows]
        keys: set[str] = set()
        for d in per_row:
            keys.update(d)
        params: dict[str, Any] = {}
        for k in keys:
            values = [d.get(k) for d in per_row]
            if any(v is None for v in values):
                raise ValueError(f"parameter {k} is given for some flights only")
            if isinstance(values[0], str) or all(np.array_equal(v, values[0]) for v in values[1:]):
                params[k] = values[0]  # one value for every row (words, vectors such as wind)
            else:
                params[k] = np.asarray(values, dtype=float)
        states = model_states(union, self.preset, ground=self.ground, **params)
        self.evaluations += len(rows)
        return [states.full[r, np.searchsorted(union, tau)] for r, tau in enumerate(taus)]

    def _residuals(self, states: list[np.ndarray]) -> np.ndarray:
        parts = []
        for f, s in enumerate(states):
            for a in self.axes[f]:
                parts.append(s[:, a] - self.points[f][:, a])
        return np.concatenate(parts)

    def centre(self, p: np.ndarray) -> list[np.ndarray]:
        if self._cache is not None and np.array_equal(self._cache[0], p):
            return self._cache[1]
        launch, shared = self.unpack(p)
        states = self._run([(f, launch[f], shared) for f in range(len(self.flights))])
        self._cache = (p.copy(), states)
        return states

    def residuals(self, p: np.ndarray) -> np.ndarray:
        r = self._residuals(self.centre(p))
        return r if self.sqrt_w is None else r * self.sqrt_w

    def _block(self, f: int, s: np.ndarray) -> np.ndarray:
        return np.concatenate([s[:, a] for a in self.axes[f]])

    def jacobian(self, p: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        centre = self.centre(p)
        jac = np.zeros((self.n_residuals, len(p)))
        rows: list[tuple[int, dict[str, float], dict[str, Any]]] = []
        owners: list[tuple[int, int, int, list[float]]] = []  # (column, flight, first row, steps)
        off = self.offsets
        for j, slot in enumerate(self.slots):
            if slot.name == "t0":
                f = slot.flight
                assert f is not None
                # r = model(t - t0) - measured, so dr/dt0 = -velocity.
                jac[off[f]: off[f + 1], j] = -self._block(f, centre[f][:, 3:])
                continue
            h = FD_STEP.get(slot.name, FD_RELATIVE * max(abs(p[j]), 1.0))
            # Central differences where the bounds allow, one-sided against the centre otherwise.
            steps = [st for st in (h, -h) if lower[j] <= p[j] + st <= upper[j]]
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
                if len(steps) == 2:
                    a, b = states[first], states[first + 1]
                    span = steps[0] - steps[1]
                else:
                    a, b, span = states[first], centre[f], steps[0]
                jac[off[f]: off[f + 1], j] = (self._block(f, a[:, :3]) - self._block(f, b[:, :3])) / span
        return jac if self.sqrt_w is None else jac * self.sqrt_w[:, None]

    def noise_signs(self) -> np.ndarray:
        """d(residual)/d(measured coordinate in the data's level frame), one per residual: the
        model frame's x is mirrored for 2D flights moving towards -x."""
        out = []
        for f, init in enumerate(self.inits):
            n = len(self.flights[f])
            for a in self.axes[f]:
                sign = -float(init.direction) if (a == 0 and not init.is_3d) else -1.0
                out.append(np.full(n, sign))
        return np.concatenate(out)

    def estimate_map(self, f: int, window_points: int, degree: int = 3) -> np.ndarray:
        """(6, residuals) linear map from measurement noise to the initial estimate of flight
        ``f``'s (speed, angle, height, azimuth, x0, y0), the fit_initial_state estimate."""
        init, flight = self.inits[f], self.flights[f]
        n = window_points
        tau = flight.t[:n] - flight.t[0]
        a = np.vander(tau, degree + 1, increasing=True)
        proj = np.linalg.solve(a.T @ a, a.T)[:2]  # rows: value, slope at the first point
        vx, vy, vz = init.vx, init.vy, init.vz
        from .initial_state import _launch_jacobian

        jv = _launch_jacobian(vx, vy, vz)  # d(speed, angle, azimuth)/d(vx, vy, vz)
        m = np.zeros((6, self.n_residuals))
        base = self.offsets[f]
        nf = len(flight)
        for k, a_ax in enumerate(self.axes[f]):
            cols = slice(base + k * nf, base + k * nf + n)
            # data value and slope of this axis as a function of the measured values
            value, slope = proj[0], proj[1]
            if a_ax == 0:
                dvel = init.direction * slope if not init.is_3d else slope
                m[4, cols] += value  # x0
                m[0, cols] += jv[0, 0] * dvel
                m[1, cols] += jv[1, 0] * dvel
                m[3, cols] += jv[2, 0] * dvel if init.is_3d else 0.0
            elif a_ax == 1:
                m[5, cols] += value  # y0
                m[0, cols] += jv[0, 1] * slope
                m[1, cols] += jv[1, 1] * slope
                m[3, cols] += jv[2, 1] * slope
            else:
                m[2, cols] += value  # height
                m[0, cols] += jv[0, 2] * slope
                m[1, cols] += jv[1, 2] * slope
        return m


def _display(name: str, flight: int | None, n_flights: int) -> str:
    return name if flight is None or n_flights == 1 else f"{name}[{flight}]"


def _per_flight_values(name: str, value: Any, n: int) -> list[float]:
    if isinstance(value, (list, tuple, np.ndarray)):
        if len(value) != n:
            raise ValueError(f"{name} has {len(value)} values for {n} flights")
        return [float(v) for v in value]
    return [float(value)] * n


def default_free(flights: Sequence[TrackedFlight], aero: str) -> list[str]:
    """The default free set: the launch state (speed, angle, height, t0, and azimuth when a
    flight is 3D) plus the spin (not with constant coefficients, where it does not enter)."""
    names = ["speed", "angle", "height", "t0"] + (["azimuth"] if any(f.is_3d for f in flights) else [])
    return names + ([] if aero == "constant" else ["spin"])


def _dominance(r: np.ndarray, problem: _Problem) -> tuple[float, int, list[tuple[int, float]]]:
    """Share of the squared residual carried by the largest 1 % of points (1..5 points), their
    count and (flight, time) of each."""
    per_point: list[np.ndarray] = []
    where: list[tuple[int, float]] = []
    for f, flight in enumerate(problem.flights):
        n = len(flight)
        block = r[problem.offsets[f]: problem.offsets[f + 1]].reshape(len(problem.axes[f]), n)
        per_point.append(np.sum(block * block, axis=0))
        where += [(f, float(t)) for t in flight.t]
    sq = np.concatenate(per_point)
    total = float(np.sum(sq))
    k = int(min(5, max(1, round(0.01 * sq.size))))
    if total <= 0.0 or sq.size < 20:
        return 0.0, k, []
    top = np.argsort(sq)[::-1][:k]
    return float(np.sum(sq[top]) / total), k, [where[i] for i in top]


def fit(
    flights: TrackedFlight | Sequence[TrackedFlight],
    free: Sequence[str] | None = None,
    preset: str | None = "paper",
    *,
    start: Mapping[str, Any] | None = None,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    initial_method: str = "fit",
    max_evaluations: int = 200,
    ground: float | None = None,
    spin_vector: Sequence[float] | Sequence[Sequence[float]] | None = None,
    propagate: bool = True,
    weights: str | Sequence[float] | Sequence[Sequence[float]] | None = None,
    **model: Any,
) -> FitResult:
    """Fit the ``free`` parameters to one or several tracked flights.

    ``free`` defaults to the launch state (speed, angle, height, t0, and azimuth for 3D flights)
    plus the spin. Launch values that are not free are held at the data's estimate, and with
    ``propagate`` (default) the estimate's own uncertainty, and its correlation with the
    residuals, is carried into the reported standard errors (a linear propagation through the
    estimate's polynomial fits). ``start`` gives start (or, for parameters that are not free,
    fixed) values by name; per-flight names take a scalar or one value per flight; a launch
    value given in ``start`` is exact and carries no uncertainty. ``bounds`` maps names to
    (low, high) and replaces the defaults in :data:`DEFAULT_BOUNDS`. ``spin_vector`` (rpm, the
    data's frame; one vector or one per flight) makes the spin a vector: "spin" then frees its
    three components. ``ground`` is the ground's height in the data's frame (None: no ground).
    ``model`` holds other model keywords (``aero``, the ball, ``spin`` for every flight...).
    Fitting ``cd``/``cl`` needs ``aero="constant"``; ``cd_scale``/``cl_scale`` the Stepanek model.
    With ``aero="constant"`` the spin's size does not enter the model: ``spin`` cannot be free.

    ``weights`` weights each point's residuals (all its coordinates) in the least squares: the
    name of a quality column of the flights (see :func:`point_weights`: ``"residual"``,
    ``"reprojection_error"``, ``"ncams"``...), or the weights themselves (1/sigma^2 of each point,
    one array per flight). They are relative: the standard errors take the noise's size from the
    weighted residuals, s^2 = sum(w r^2) / (residuals - free parameters), with the weights
    scaled to a mean of one (as ``scipy.optimize.curve_fit`` with ``absolute_sigma=False``).
    """
    optimize = _require_scipy()
    t_begin = time.perf_counter()  # after the (one-off) scipy import
    flight_list = [flights] if isinstance(flights, TrackedFlight) else list(flights)
    if not flight_list:
        raise ValueError("no flights to fit")
    n_f = len(flight_list)
    start = dict(start or {})
    for name in ("speed", "angle", "height", "azimuth"):
        if name in model:
            raise ValueError(f"{name} comes from the tracked data; give a start value with start={{{name!r}: ...}}")
    if spin_vector is not None and ("spin" in model or "spin" in start or "spin_axis" in model):
        raise ValueError("give either spin_vector or spin (and spin_axis), not both")
    base = scenario_parameters(make_scenario(preset, **{k: v for k, v in model.items() if k != "spin"}))
    aero = base["aero"]
    explicit = free is not None
    free = default_free(flight_list, aero) if free is None else [f.strip() for f in free if f.strip()]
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
    if "azimuth" in free and not all(f.is_3d for f in flight_list):
        if explicit:
            raise ValueError("azimuth can be free only for 3D flights (t, x, y, z); a 2D flight stays in its launch plane")
    if aero == "constant" and "spin" in free:
        raise ValueError(
            "spin cannot be free with the constant coefficient model (aero = constant): C_L does not "
            "depend on the spin rate, so only the spin's direction matters and its Jacobian column is zero"
        )
    if aero == "stepanek" and ({"cd", "cl"} & set(free)):
        raise ValueError("free cd/cl need the constant coefficient model (aero='constant'); "
                         "with the Stepanek model fit cd_scale/cl_scale")
    if aero == "constant" and ({"cd_scale", "cl_scale"} & set(free)):
        raise ValueError("free cd_scale/cl_scale scale the Stepanek fits (aero='stepanek'); "
                         "with constant coefficients fit cd/cl")

    inits = [initial_state(f, initial_method) for f in flight_list]
    # A known launch position (a launcher's) on the data's axes, x0 and y0: held exactly, without
    # the estimate's uncertainty. The estimate from the first points has a truncation error of
    # its own (0.5 mm RMS for 240 fps table-tennis flights without noise) that biases what is
    # fitted; the propagated uncertainty covers only the noise.
    given_position: set[str] = set()
    for name in ("x0", "y0"):
        if name in start:
            given_position.add(name)
            for f, v in enumerate(_per_flight_values(name, start.pop(name), n_f)):
                inits[f] = replace(inits[f], **{name: v})
    vectors: list[list[float]] | None = None
    if spin_vector is not None:
        sv = np.asarray(spin_vector, dtype=float)
        if sv.shape == (3,):
            vectors = [list(sv)] * n_f
        elif sv.shape == (n_f, 3):
            vectors = [list(v) for v in sv]
        else:
            raise ValueError(f"spin_vector must be one 3-vector or one per flight ({n_f}), got shape {sv.shape}")
    spins = _per_flight_values("spin", start.pop("spin", model.pop("spin", base["spin"])), n_f) if vectors is None else [0.0] * n_f
    launch: list[dict[str, float]] = []
    for f, (i, s) in enumerate(zip(inits, spins)):
        d = {"speed": i.speed, "angle": i.angle, "height": i.height, "t0": i.t0, "azimuth": i.azimuth}
        if vectors is None:
            d["spin"] = s
        else:
            d.update(dict(zip(SPIN_COMPONENTS, vectors[f])))
        launch.append(d)
    given_launch: set[str] = set()
    for name in ("speed", "angle", "height", "t0", "azimuth"):
        if name in start:
            given_launch.add(name)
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

    slot_names = []
    for name in free:
        if name == "spin" and vectors is not None:
            slot_names += list(SPIN_COMPONENTS)
        else:
            slot_names.append(name)
    per_flight_names = set(PER_FLIGHT) | set(SPIN_COMPONENTS)
    slots: list[_Slot] = []
    x0, lower, upper = [], [], []
    user_bounds = dict(bounds or {})
    for name in user_bounds:
        if name not in slot_names:
            raise ValueError(f"bounds given for {name!r}, which is not free (free: {', '.join(slot_names)})")
    for name in slot_names:
        owners: list[int | None] = list(range(n_f)) if name in per_flight_names else [None]
        for f in owners:
            if name == "azimuth" and f is not None and not flight_list[f].is_3d:
                continue  # a 2D flight among 3D ones keeps its launch plane
            value = launch[f][name] if f is not None else shared[name]
            if name == "t0":
                assert f is not None
                lo, hi = flight_list[f].t[0] - T0_WINDOW, flight_list[f].t[0] + T0_WINDOW
            elif name == "azimuth":
                lo, hi = value - 90.0, value + 90.0
                lo, hi = max(lo, -180.0), min(hi, 180.0)
            elif name in DEFAULT_BOUNDS:
                lo, hi = DEFAULT_BOUNDS[name]
            else:  # the parameter's own allowed range; an open end is kept a step away
                row = NUMERIC.get(name, {})
                lo, hi = float(row.get("min", -math.inf)), float(row.get("max", math.inf))
                if not row.get("min_inclusive", True) and math.isfinite(lo):
                    lo = lo + 1e-9 * max(abs(lo), 1.0)
                if not row.get("max_inclusive", True) and math.isfinite(hi):
                    hi = hi - 1e-9 * max(abs(hi), 1.0)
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

    weight_arrays, weight_text = _weights(flight_list, weights)
    sqrt_w = None
    if weight_arrays is not None:
        mean = float(np.mean(np.concatenate(weight_arrays)))
        sqrt_w = np.concatenate([np.tile(np.sqrt(w / mean), 3 if f.is_3d else 2)
                                 for f, w in zip(flight_list, weight_arrays)])
    problem = _Problem(flight_list, inits, slots, launch, shared, preset, ground, sqrt_w)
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
    # below the ~1e-5 m a step of any parameter the model uses makes) does not enter the model.
    steps = np.array([1e-6 if sl.name == "t0" else FD_STEP.get(sl.name, FD_RELATIVE * max(abs(v), 1.0))
                      for sl, v in zip(slots, p)])
    zero = np.max(np.abs(jac), axis=0) * steps < 1e-8
    propagated: list[str] = []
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
        jtj_inv = (vt.T * inv) @ vt / np.outer(norms, norms)
        cov = s2 * jtj_inv
        if propagate and initial_method == "fit":
            extra, propagated, s2_held = _held_covariance(problem, p, r, jac, jtj_inv, free,
                                                          given_launch | given_position)
            if extra is not None:
                cov = s2_held * extra
        if identifiable:
            message = "ok"
        else:
            weak = vt[-1]
            involved = [lab for lab, w in zip(labels, weak) if abs(w) > 0.3]
            message = (
                f"not identifiable: {', '.join(involved)} cannot be told apart from these data "
                f"(condition number {cond:.2g}); fix one of them or add flights"
            )
        sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = cov / np.outer(sd, sd)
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
    share, k, where = _dominance(r, problem)
    if share > DOMINANT_SHARE:
        at = ", ".join(f"t = {t:.4f} s" + (f" (flight {f})" if n_f > 1 else "") for f, t in where)
        warnings.append(
            f"the residuals are dominated by {k} point{'s' if k > 1 else ''} ({100 * share:.0f} % of the "
            f"squared residual, at {at}): outliers, a bounce or a mistracked frame; the fit and its "
            "standard errors are not to be trusted until they are removed (--time-range, --segment)"
        )
    if propagated:
        warnings.append(
            "held at the data's estimate, with their uncertainty propagated into the standard errors: "
            + ", ".join(propagated)
        )

    fitted_launch, fitted_shared = problem.unpack(p)
    stderr = np.sqrt(np.clip(np.diag(cov), 0.0, None)) if n else np.array([])
    parameters: dict[str, FitParameter] = {}
    index = {(s.name, s.flight): j for j, s in enumerate(slots)}
    shown = ["speed", "angle", "height"] + (list(SPIN_COMPONENTS) if vectors is not None else ["spin"]) + ["t0"]
    for f in range(n_f):
        names = shown + (["azimuth"] if flight_list[f].is_3d else [])
        for name in names:
            j = index.get((name, f))
            parameters[_display(name, f, n_f)] = FitParameter(
                name, float(fitted_launch[f][name]), float(stderr[j]) if j is not None else math.nan,
                j is not None, f, bool(at_bound[j]) if j is not None else False,
            )
    for name in slot_names:
        if name in per_flight_names:
            continue
        j = index[(name, None)]
        parameters[name] = FitParameter(name, float(fitted_shared[name]), float(stderr[j]), True, None, bool(at_bound[j]))

    comparisons = []
    for f, (flight, init) in enumerate(zip(flight_list, inits)):
        lf = fitted_launch[f]
        rad, az = math.radians(lf["angle"]), math.radians(lf.get("azimuth", 0.0))
        horiz = lf["speed"] * math.cos(rad)
        fitted_init = InitialState(
            t0=lf["t0"], x0=init.x0, height=lf["height"],
            vx=horiz * math.cos(az) if init.is_3d else horiz,
            vz=lf["speed"] * math.sin(rad), direction=init.direction, method="fitted",
            n_points=len(flight), vy=horiz * math.sin(az) if init.is_3d else 0.0, y0=init.y0, is_3d=init.is_3d,
            stderr={k: parameters[_display(k, f, n_f)].stderr for k in ("speed", "angle", "height", "t0")},
        )
        keywords = {k: v for k, v in fitted_shared.items()}
        if vectors is not None:
            comparisons.append(compare(flight, preset, initial=fitted_init, ground=ground,
                                       spin_vector=[lf[k] for k in SPIN_COMPONENTS], **keywords))
        else:
            comparisons.append(compare(flight, preset, initial=fitted_init, ground=ground, spin=lf["spin"], **keywords))
    for c in comparisons:
        w = c.validity_warning()
        if w:
            warnings.append(f"{c.flight.name}: {w}")
    r_m = r if sqrt_w is None else r / sqrt_w  # metres
    n_all = max(sum(len(f) for f in flight_list), 1)
    return FitResult(
        weights=weight_text,
        weighted_rms=None if sqrt_w is None else float(np.sqrt(np.sum(r * r) / n_all)),
        parameters=parameters,
        free=tuple(labels),
        covariance=cov,
        rms=float(np.sqrt(np.sum(r_m * r_m) / n_all)),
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


def point_weights(flight: TrackedFlight, weights: str | Sequence[float]) -> tuple[np.ndarray, str]:
    """Per-point weights (1/sigma^2, relative) of one flight and how they were made.

    A quality column by name: an error (residual, reprojection error, rmse, sigma...) is taken
    as proportional to the point's sigma, weight 1/value^2; a count of cameras (ncams,
    cameras, views) as sigma proportional to 1/sqrt(count) (independent views averaged), weight
    = count. A confidence or score (0..1) says nothing about the size of a point's error and is
    refused as a weight (leave low ones out with ``reject=``). An array gives the weights
    themselves. Every weight must be finite and > 0: a point without a quality value (an empty
    cell), an error of 0 or a count of 0 is refused with its time. Raises ``ValueError``.
    """
    n = len(flight)
    if isinstance(weights, str):
        q = flight.quality_column(weights)
        v = np.asarray(q.values, dtype=float)
        where = f"{flight.name}: weights from column {q.text!r}"
        if q.kind == "score":
            raise ValueError(f"{where}: a confidence or score says nothing about the size of a point's error; "
                             f"leave out the poor points instead (--reject '{weights}<LIMIT', reject=) or give weights yourself")
        bad = np.flatnonzero(~np.isfinite(v) | (v <= 0) if q.kind == "error" else ~np.isfinite(v) | (v < 1))
        if bad.size:
            i = int(bad[0])
            line = f", line {int(flight.lines[i])}" if flight.lines is not None else ""
            allowed = "> 0" if q.kind == "error" else ">= 1 (cameras)"
            raise ValueError(f"{where}: the point at t = {flight.t[i]:.6g} s{line} has {q.text} = {v[i]:g} "
                             f"({bad.size} such points); a weight needs a value {allowed}: leave them out with "
                             f"--reject (reject=) or give weights yourself")
        if q.kind == "error":
            return 1.0 / (v * v), f"1/{q.name}^2 (column {q.text!r})"
        return v.copy(), f"{q.name} (column {q.text!r}: sigma ~ 1/sqrt(count))"
    w = np.asarray(weights, dtype=float)
    if w.shape != (n,):
        raise ValueError(f"{flight.name}: weights must be one number per point ({n}), got shape {w.shape}")
    bad = np.flatnonzero(~np.isfinite(w) | (w <= 0))
    if bad.size:
        raise ValueError(f"weights[{int(bad[0])}] = {w[bad[0]]:g} for {flight.name}: weights must be finite and > 0")
    return w.copy(), "given per point"


def _weights(
    flights: Sequence[TrackedFlight], weights: str | Sequence[float] | Sequence[Sequence[float]] | None
) -> tuple[list[np.ndarray] | None, str | None]:
    if weights is None:
        return None, None
    if isinstance(weights, str):
        made = [point_weights(f, weights) for f in flights]
        return [w for w, _ in made], made[0][1]
    items = list(weights)  # type: ignore[arg-type]
    if len(flights) == 1 and items and np.ndim(items[0]) == 0:
        items = [items]
    if len(items) != len(flights):
        raise ValueError(f"weights: give one array per flight ({len(flights)}), got {len(items)}")
    made = [point_weights(f, w) for f, w in zip(flights, items)]  # type: ignore[arg-type]
    return [w for w, _ in made], made[0][1]


def _held_covariance(
    problem: _Problem, p: np.ndarray, r: np.ndarray, jac: np.ndarray, jtj_inv: np.ndarray,
    free: Sequence[str], given: set[str],
) -> tuple[np.ndarray | None, list[str], float]:
    """(J^T J)^-1-like matrix K K^T / s^2 of the free parameters when the launch values held at
    the data's estimate (and the always-held launch position x0, y0) carry their uncertainty.

    With weights, J, J_h and the residuals are the weighted ones and M acts on the weighted noise
    (M W^(-1/2)), whose variance is one s^2 for every point.

    The estimate is linear in the measurements of the first points, h = M e; the fit solves
    J dp = -(J_h dh + r_e) with r_e = S e, so dp = -(J^T J)^-1 J^T (J_h M + S) e and, for
    independent noise of variance s^2, cov(p) = s^2 K K^T with K = (J^T J)^-1 J^T (J_h M + S).
    The residuals carry the held values' errors too (J_h dh), so s^2 is taken from the part of
    the residuals outside the span of [J, J_h].
    """
    names = ("speed", "angle", "height", "azimuth", "x0", "y0")
    held_cols: list[np.ndarray] = []
    held_rows: list[np.ndarray] = []
    labels: list[str] = []
    fd_slots: list[_Slot] = []
    fd_owner: list[tuple[int, int]] = []  # (flight, index in names)
    maps = []
    for f, (flight, init) in enumerate(zip(problem.flights, problem.inits)):
        n_init = init.n_points
        m_f = problem.estimate_map(f, n_init)
        maps.append(m_f)
        for k, name in enumerate(names):
            if name in ("azimuth", "y0") and not init.is_3d:
                continue
            if name in ("x0", "y0"):
                if name in given:  # a known launch position carries no estimate's error
                    continue
                col = np.zeros(problem.n_residuals)
                a_index = 0 if name == "x0" else 1
                pos = problem.axes[f].index(a_index)
                nf = len(flight)
                start = problem.offsets[f] + pos * nf
                # measured point in the model frame = sign * (data - x0): dr/dx0 = -d(measured)/dx0
                col[start: start + nf] = float(init.direction) if (name == "x0" and not init.is_3d) else 1.0
                held_cols.append(col if problem.sqrt_w is None else col * problem.sqrt_w)
                held_rows.append(m_f[k])
                labels.append(f"{name}" + (f"[{f}]" if len(problem.flights) > 1 else ""))
                continue
            if name in free or name in given:
                continue
            fd_slots.append(_Slot(name, f))
            fd_owner.append((f, k))
    if fd_slots:
        ext = _Problem(problem.flights, problem.inits, fd_slots, *problem.unpack(p), problem.preset, problem.ground,
                       problem.sqrt_w)
        values = np.array([ext.launch[s.flight][s.name] for s in fd_slots])  # type: ignore[index]
        lo_h = np.full(len(values), -np.inf)
        hi_h = np.full(len(values), np.inf)
        jh = ext.jacobian(values, lo_h, hi_h)
        problem.evaluations += ext.evaluations
        for j, (f, k) in enumerate(fd_owner):
            held_cols.append(jh[:, j])
            held_rows.append(maps[f][k])
            labels.append(_display(names[k], f, len(problem.flights)))
    if not held_cols:
        return None, [], math.nan
    jh_all = np.stack(held_cols, axis=1)  # (m, h)
    both = np.concatenate([jac, jh_all], axis=1)
    scale = np.linalg.norm(both, axis=0)
    scale[scale == 0] = 1.0
    coef, *_ = np.linalg.lstsq(both / scale, r, rcond=None)
    r_perp = r - (both / scale) @ coef
    dof = r.size - both.shape[1]
    s2 = float(r_perp @ r_perp) / dof if dof > 0 else math.nan
    mh = np.stack(held_rows, axis=0)  # (h, m)
    if problem.sqrt_w is not None:
        # in the weighted problem the noise e' = W^(1/2) e has one variance: h = M e = M W^(-1/2) e'
        mh = mh / problem.sqrt_w[None, :]
    signs = problem.noise_signs()  # dr/de
    # K = -(J^T J)^-1 J^T (J_h M + diag(signs)) (the sign does not matter for K K^T)
    a = jac.T @ jh_all  # (n, h)
    b = jac.T * signs  # (n, m)
    k_mat = jtj_inv @ (a @ mh + b)
    shown = [lab for lab in labels if not lab.startswith(("x0", "y0"))]
    return k_mat @ k_mat.T, shown, s2
