"""Simulate one flight or a batch of flights through the C++ core."""

from __future__ import annotations

import functools
import inspect
import math
import numbers
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _core
from .memory import check_memory
from .parameters import (
    NO_SPIN,
    WATCHED,
    flatten,
    ignored_parameters,
    make_scenario,
    scenario_parameters,
)


class NoLandingError(ValueError):
    """The flight did not come down: names the limit that was hit (``max_time``) and why."""


@dataclass(frozen=True)
class Event:
    """A located event: time (s), position (m) and velocity (m/s)."""

    t: float
    x: float
    y: float
    z: float
    vx: float
    vy: float
    vz: float

    @property
    def speed(self) -> float:
        return math.sqrt(self.vx**2 + self.vy**2 + self.vz**2)

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y, self.z])

    @property
    def velocity(self) -> np.ndarray:
        return np.array([self.vx, self.vy, self.vz])

    @classmethod
    def from_core(cls, raw: tuple[float, ...] | None) -> Event | None:
        """From the core's (t, x, y, z, vx, vy, vz) tuple; None stays None."""
        return None if raw is None else _event(cls, raw)

    def to_dict(self) -> dict[str, float]:
        return {
            "t": self.t,
            "x": self.x,
            "y": self.y,
            "z": self.z,
            "vx": self.vx,
            "vy": self.vy,
            "vz": self.vz,
            "speed": self.speed,
        }


@dataclass(frozen=True)
class NetCrossing(Event):
    """Passage of the ball's centre through the net plane; clearance > 0 means over the net."""

    clearance: float = math.nan

    def to_dict(self) -> dict[str, float]:
        return {**super().to_dict(), "clearance": self.clearance}


@dataclass(frozen=True)
class PlaneCrossing(Event):
    """Passage through one of the planes given to :func:`simulate` (``planes=``).

    ``plane`` is its index in that list; ``direction`` is +1 along the plane's normal, -1 against.
    """

    plane: int = 0
    direction: int = 0

    def to_dict(self) -> dict[str, float]:
        return {"plane": self.plane, "direction": self.direction, **super().to_dict()}



def _event(cls: type, raw: tuple[float, ...], **extra: Any) -> Any:
    """``cls(*raw, **extra)`` for Event and its subclasses, with the fields put in place at once:
    a frozen dataclass's __init__ sets each field through object.__setattr__, which made up most
    of the cost of reading a result's landing point. The same object (fields, equality, hash,
    repr, pickling, dataclasses.replace)."""
    event = _new_object(cls)
    fields = event.__dict__
    fields["t"], fields["x"], fields["y"], fields["z"], fields["vx"], fields["vy"], fields["vz"] = raw
    if extra:
        fields.update(extra)
    return event


class _cached(functools.cached_property):  # type: ignore[type-arg]
    """functools.cached_property without the lock Python < 3.12 takes on every first access (a
    good part of reading one value of a result): the value is computed and put in the
    instance's __dict__, where later reads find it first, as cached_property does from 3.12."""

    def __get__(self, instance: Any, owner: Any = None) -> Any:
        if instance is None:
            return self
        value = instance.__dict__[self.attrname] = self.func(instance)
        return value


def _planes(planes: Any) -> list[tuple[tuple[float, ...], tuple[float, ...]]]:
    """Planes as (point, normal): a number X is the vertical plane x = X (normal +x)."""
    if planes is None:
        return []
    if isinstance(planes, (str, bytes, numbers.Number)) or not hasattr(planes, "__iter__"):
        raise ValueError(f"planes = {planes!r} must be a list of planes (numbers X or (point, normal) pairs)")
    out = []
    for i, plane in enumerate(planes):
        if isinstance(plane, numbers.Real) and not isinstance(plane, (bool, np.bool_)):
            try:
                point, normal = (float(plane), 0.0, 0.0), (1.0, 0.0, 0.0)
            except OverflowError:
                raise ValueError(f"planes[{i}] is too large for a float") from None
        else:
            try:
                point, normal = plane
                point = tuple(float(v) for v in point)
                normal = tuple(float(v) for v in normal)
            except (TypeError, ValueError, OverflowError):
                raise ValueError(
                    f"planes[{i}] = {plane!r}: give a number X (the plane x = X) or a pair "
                    "(point, normal) of 3-vectors"
                ) from None
            if len(point) != 3 or len(normal) != 3:
                raise ValueError(f"planes[{i}] = {plane!r}: point and normal need three components")
        out.append((point, normal))
    return out


@dataclass(frozen=True)
class Validity:
    """How the flight stood against the coefficient model's fitted range."""

    bounded: bool
    in_range: bool
    time_outside: float
    first_exit: float
    speed_min: float
    speed_max: float
    spin_rpm: float
    spin_in_range: bool
    #: Air speeds (m/s) the model was fitted at. For the S-models these are the stated speed
    #: bounds alone; their S bounds are ``s_range``, checked with the spin as it decays.
    speed_range: tuple[float, float] | None
    spin_range: tuple[float, float] | None
    #: The spin parameter S = w/``|u|`` seen along the flight (w: surface speed of the spin as it
    #: decays) and the S range the model was fitted in; S-models only (NaN / None otherwise).
    s_min: float = math.nan
    s_max: float = math.nan
    s_range: tuple[float, float] | None = None

    def describe(self) -> str:
        if not self.bounded:
            return "no fitted range stated for this coefficient model (constant coefficients, or an S-model without one)"
        what = "the Stepanek fit range" if self.s_range is None else "the coefficient model's fitted range"
        if self.in_range:
            return f"inside {what} throughout"
        parts = []
        if self.s_range is not None:
            slo, shi = self.s_range
            if self.s_min < slo or self.s_max > shi:
                parts.append(f"spin parameter S {self.s_min:.3g}..{self.s_max:.3g} (fit: {slo:g}..{shi:g})")
        lo, hi = self.speed_range  # type: ignore[misc]
        if self.speed_min < lo or self.speed_max > hi:
            parts.append(
                f"air speed {self.speed_min:.2f}..{self.speed_max:.2f} m/s "
                f"(fit: {lo:.4g}..{hi:.4g} m/s)"
            )
        if not self.spin_in_range:
            slo, shi = self.spin_range  # type: ignore[misc]
            parts.append(f"spin {self.spin_rpm:.0f} rpm (fit: {slo:g}..{shi:g} rpm)")
        return (
            f"outside {what} for {self.time_outside:.3f} s "
            f"from t = {self.first_exit:.3f} s: " + "; ".join(parts)
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "in_range": self.in_range,
            "time_outside": self.time_outside,
            "first_exit": None if math.isnan(self.first_exit) else self.first_exit,
            "speed_min": self.speed_min,
            "speed_max": self.speed_max,
            "spin_rpm": self.spin_rpm,
            "speed_range": list(self.speed_range) if self.speed_range else None,
            "spin_range": list(self.spin_range) if self.spin_range else None,
            "s_min": None if math.isnan(self.s_min) else self.s_min,
            "s_max": None if math.isnan(self.s_max) else self.s_max,
            "s_range": list(self.s_range) if self.s_range else None,
        }


class FlightResult:
    """One flight: samples, located events, coefficients along the way and a validity report.

    The last sample is the located ground contact. Attributes are read-only and built on first
    access from the core's result, so a call costs little more than the integration.
    """

    __slots__ = ("_raw", "_scenario", "preset", "__dict__")

    def __init__(self, raw: Any, scenario: _core.Scenario | None, preset: str | None) -> None:
        # raw: the core's result (a dict, or a _core.Flight of a landed ball that makes each value
        # on access, or the words for how a flight that did not land ended); scenario None: the
        # Flight's own, fetched when asked for.
        if raw.__class__ is str:
            raise NoLandingError(raw)
        if raw.__class__ is dict and raw["status"] != "landed":
            raise NoLandingError(raw["message"])
        self._raw = raw
        self._scenario = scenario
        self.preset = preset

    @property
    def scenario(self) -> _core.Scenario:
        """The validated scenario the flight ran."""
        if self._scenario is None:
            self._scenario = self._raw.scenario
        return self._scenario

    def __repr__(self) -> str:
        return (
            f"FlightResult(landing={self.landing!r}, apex={self.apex!r}, net={self.net!r}, "
            f"steps={self.steps}, method={self.method!r})"
        )

    @_cached
    def t(self) -> np.ndarray:
        """(n,) s"""
        return self._raw["t"]

    @_cached
    def position(self) -> np.ndarray:
        """(n, 3) m"""
        return np.ascontiguousarray(self._raw["y"][:, :3])

    @_cached
    def velocity(self) -> np.ndarray:
        """(n, 3) m/s"""
        return np.ascontiguousarray(self._raw["y"][:, 3:])

    @property
    def drag_coefficient(self) -> np.ndarray:
        """(n,) C_D at each sample."""
        return self._raw["cd"]

    @property
    def lift_coefficient(self) -> np.ndarray:
        """(n,) C_L at each sample."""
        return self._raw["cl"]

    @_cached
    def landing(self) -> Event:
        return _event(Event, self._raw["landing"])

    @_cached
    def apex(self) -> Event | None:
        raw = self._raw["apex"]
        return None if raw is None else _event(Event, raw)

    @_cached
    def net(self) -> NetCrossing | None:
        raw = self._raw["net"]
        return None if raw is None else _event(NetCrossing, raw, clearance=float(self._raw["net_clearance"]))

    @_cached
    def crossings(self) -> list[PlaneCrossing]:
        """Located crossings of the ``planes`` given to :func:`simulate`, in time order."""
        return [
            _event(PlaneCrossing, c[1:8], plane=int(c[0]), direction=int(c[8])) for c in self._raw["crossings"]
        ]

    @_cached
    def validity(self) -> Validity:
        return Validity(**self._raw["validity"])

    @property
    def steps(self) -> int:
        return int(self._raw["steps"])

    @property
    def rhs_evaluations(self) -> int:
        return int(self._raw["rhs_evaluations"])

    @_cached
    def method(self) -> str:
        return self.scenario.get_choice("method")

    @_cached
    def step(self) -> float:
        return self.scenario.get("step")

    @_cached
    def parameters(self) -> dict[str, Any]:
        """Every resolved parameter by name; ``simulate(**result.parameters)`` repeats the run."""
        return scenario_parameters(self.scenario)

    def verdict(self, target: Any = "singles", *, launch_y: float = 0.0, net_shape: str = "straight") -> Any:
        """The verdict (in, net, short, long, wide, fault) against the lines of ``target``; see
        :func:`spinflight.court.judge`."""
        from .court import judge

        return judge(self, target, launch_y=launch_y, net_shape=net_shape)

    @property
    def x(self) -> np.ndarray:
        return self.position[:, 0]

    @property
    def y(self) -> np.ndarray:
        return self.position[:, 1]

    @property
    def z(self) -> np.ndarray:
        return self.position[:, 2]

    @property
    def speed(self) -> np.ndarray:
        return np.linalg.norm(self.velocity, axis=1)

    def to_dict(self) -> dict[str, Any]:
        """The JSON shape of ``spinflight simulate --json``."""
        apex = None
        if self.apex is not None:
            apex = {"t": self.apex.t, "x": self.apex.x, "y": self.apex.y, "z": self.apex.z}
        net = None
        if self.net is not None:
            net = {"t": self.net.t, "y": self.net.y, "z": self.net.z, "clearance": self.net.clearance}
        return {
            "preset": self.preset,
            "landing": self.landing.to_dict(),
            "apex": apex,
            "net": net,
            "steps": self.steps,
            "rhs_evaluations": self.rhs_evaluations,
            "method": self.method,
            "step": self.step,
            "validity": self.validity.to_dict(),
            "crossings": [c.to_dict() for c in self.crossings],
            "parameters": self.parameters,
        }

    #: Columns of :meth:`samples_dict`, :meth:`to_pandas` and ``spinflight simulate --csv``.
    SAMPLE_COLUMNS = ("t", "x", "y", "z", "vx", "vy", "vz", "cd", "cl")

    def samples_dict(self) -> dict[str, np.ndarray]:
        """The samples by column: t (s), x, y, z (m), vx, vy, vz (m/s), cd, cl (C_D, C_L)."""
        return {
            "t": self.t,
            "x": self.position[:, 0],
            "y": self.position[:, 1],
            "z": self.position[:, 2],
            "vx": self.velocity[:, 0],
            "vy": self.velocity[:, 1],
            "vz": self.velocity[:, 2],
            "cd": self.drag_coefficient,
            "cl": self.lift_coefficient,
        }

    def to_pandas(self) -> Any:
        """The samples as a :class:`pandas.DataFrame`, one row per sample (columns as
        :meth:`samples_dict`; units in ``DataFrame.attrs["units"]``). Needs pandas:
        ``pip install "spinflight[pandas]"``."""
        pd = _pandas()
        frame = pd.DataFrame(self.samples_dict())
        frame.attrs["units"] = dict(SAMPLE_UNITS)
        return frame

    def _repr_html_(self) -> str:
        """A summary table for Jupyter: launch, landing, apex, net and the validity report."""
        p = self.parameters
        rows = [
            ("launch", f"{p['speed']:.3f} m/s at {p['angle']:.3f} deg from {p['height']:.3f} m, "
                       f"spin {p['spin']:.0f} rpm ({p['aero']})"),
            ("landing", f"t = {self.landing.t:.6f} s, x = {self.landing.x:.6f} m, "
                        f"y = {self.landing.y:.6f} m, speed {self.landing.speed:.3f} m/s"),
        ]
        if self.apex is not None:
            rows.append(("apex", f"t = {self.apex.t:.6f} s, x = {self.apex.x:.6f} m, z = {self.apex.z:.6f} m"))
        if self.net is not None:
            rows.append(("net", f"t = {self.net.t:.6f} s, z = {self.net.z:.6f} m, "
                                f"clearance {self.net.clearance:+.6f} m"))
        rows.append(("solver", f"{self.method}, {self.steps} steps, {len(self.t)} samples"))
        rows.append(("validity", self.validity.describe()))
        return _html_table("FlightResult" + (f" (preset {self.preset})" if self.preset else ""), rows)


# The thin path's calls, looked up once.
_fly_from = _core.fly_from
_fly_launch = _core.fly_launch
_Flight = _core.Flight
_new_object = object.__new__

#: Units of the sample columns.
SAMPLE_UNITS = {"t": "s", "x": "m", "y": "m", "z": "m", "vx": "m/s", "vy": "m/s", "vz": "m/s", "cd": "1", "cl": "1"}


def _pandas() -> Any:
    try:
        import pandas
    except ImportError:
        raise ImportError('to_pandas() needs pandas: pip install "spinflight[pandas]"') from None
    return pandas


def _html_table(title: str, rows: list[tuple[str, str]]) -> str:
    import html

    body = "".join(
        f"<tr><th style='text-align:left'>{html.escape(k)}</th><td style='text-align:left'>{html.escape(v)}</td></tr>"
        for k, v in rows
    )
    return f"<table><caption style='text-align:left'><b>{html.escape(title)}</b></caption>{body}</table>"


def simulate(
    preset: str | None = "paper",
    *,
    output_step: float | None = None,
    planes: Any = None,
    **params: Any,
) -> FlightResult:
    """Simulate one flight from launch to ground contact.

    Start from ``preset`` (``"paper"`` by default, ``None`` for the bare defaults) and override any
    parameter by keyword, e.g.
    ``simulate(preset="paper", speed=26, angle=10, spin=3200, method="rk4", step=0.001)``.
    Units: speed m/s, angle and azimuth degrees, height m, spin rpm (+ topspin), wind m/s.
    See ``spinflight.parameter_table()`` for every name, unit and range.

    ``output_step`` (s) samples the trajectory on a uniform grid from the method's own
    interpolant; by default every integrator step is a sample. ``planes`` lists extra planes
    whose crossings are located inside the step (``result.crossings``): a number X is the
    vertical plane x = X (e.g. the service line, 18.285 m), or give ``(point, normal)``.
    Raises ``ValueError`` for bad input and :class:`NoLandingError` when the ball does not land
    within ``max_time``.
    """
    every_step = output_step is None and planes is None
    if every_step and (preset is None or preset.__class__ is str):
        result = _thin(preset, params)
        if result is not None:
            return result
    scenario = make_scenario(preset, **params)
    if every_step:
        return FlightResult(_core.fly(scenario), scenario, preset)
    if output_step is not None:
        if isinstance(output_step, (bool, np.bool_)) or not isinstance(output_step, (int, float, np.number)):
            raise ValueError(f"output_step = {output_step!r} is not a number of seconds")
        if not (0 < output_step < math.inf):  # also for ints too large for a float
            raise ValueError(f"output_step = {output_step!r} s is not allowed: it must be > 0 and finite")
        if isinstance(output_step, int) and output_step > 1e308:
            raise ValueError("output_step is not allowed: it is too large for a float")
    raw = _core.simulate(
        scenario, 0.0 if output_step is None else float(output_step), _planes(planes)
    )
    return FlightResult(raw, scenario, preset)



def _thin(preset: str | None, params: dict[str, Any], raw: Any = None) -> FlightResult | None:
    """The common case, kept thin: the scenario built, validated and flown in one core call (None
    where a value needs the full path, which also words the errors), the result's values made
    only when read. Given a parameter whose effect depends on the model or method (WATCHED), the
    core flies nothing until Python has found that it has one (else make_scenario warns); the
    full path's own keywords (_FULL_PATH) send the call there before any value is checked.
    ``raw``: what the core's first call gave, where the caller has made it."""
    if raw is None:
        raw = _fly_from(preset, params, _THIN_WATCHED)
    if raw is NotImplemented:
        if not _FULL_PATH.isdisjoint(params) or not _all_used(preset, params):
            return None
        raw = _fly_from(preset, params)
    if raw is None:
        return None
    if raw.__class__ is str:
        raise NoLandingError(raw)
    # FlightResult(raw, None, preset) without the Python __init__ call: a landed Flight needs
    # none of its checks.
    result = _new_object(FlightResult)
    result._raw, result._scenario, result.preset = raw, None, preset
    return result


#: simulate()'s own keywords: given by name, they take the full path.
_FULL_PATH = frozenset(("preset", "output_step", "planes"))
#: The names the core hands back to Python before checking any value (NotImplemented).
_THIN_WATCHED = WATCHED | _FULL_PATH
_simulate_full = simulate


def simulate(*args: Any, **params: Any) -> FlightResult:  # noqa: F811 - the same function, thinner
    # Launch values by keyword and at most the preset by position go straight to the core. The
    # signature names no parameter because Python compares each keyword's name with every named
    # parameter's (by value, as they are not the same string objects), which costs more than the
    # core's look-ups; inspect, help() and the docs see the full signature (__signature__).
    if not args:
        preset = params.pop("preset") if "preset" in params else "paper"
        if preset is None or preset.__class__ is str:
            # _thin(preset, params) written out: a Python call less on the common path.
            raw = _fly_from(preset, params, _THIN_WATCHED)
            if raw.__class__ is _Flight:
                result = _new_object(FlightResult)
                result._raw, result._scenario, result.preset = raw, None, preset
                return result
            if raw is not None:  # words for a flight that did not land, or NotImplemented
                result = _thin(preset, params, raw)
                if result is not None:
                    return result
        return _simulate_full(preset, **params)
    if len(args) == 1 and (args[0] is None or args[0].__class__ is str):
        result = _thin(args[0], params)
        if result is not None:
            return result
    return _simulate_full(*args, **params)


simulate.__doc__ = _simulate_full.__doc__
simulate.__signature__ = inspect.signature(_simulate_full)  # type: ignore[attr-defined]
simulate.__annotations__ = dict(_simulate_full.__annotations__)


#: (preset, aero, method, names) -> whether every one of those model or method parameters has an
#: effect with that preset, aero and method (so make_scenario would not warn about them).
_USED_CACHE: dict[tuple[Any, ...], bool] = {}


def _all_used(preset: str | None, params: dict[str, Any]) -> bool:
    """True when each of the WATCHED parameters given (e.g. ``step`` with method rk4) has an
    effect, so that the thin path, which gives no IgnoredParameterWarning, may take the call."""
    names = frozenset(name for name in WATCHED.intersection(params) if params[name] is not None)
    aero, method = params.get("aero"), params.get("method")
    if aero.__class__ is not str and aero is not None or method.__class__ is not str and method is not None:
        return False
    key = (preset, aero, method, names)
    used = _USED_CACHE.get(key)
    if used is None:
        # The choices (and so the answer) depend only on the preset, aero and method: the thin
        # path leaves cd_model and cl_model to the Python path.
        try:
            scenario = _core.scenario_from(preset, params)
        except ValueError:
            return False  # the Python path raises it, after any warning
        if scenario is None:
            return False
        used = _USED_CACHE[key] = not ignored_parameters(scenario, names)
    return used


class Simulator:
    """A prepared scenario for loops in Python: validated once, then flown with new launch values.

    ``Simulator(preset, **params)`` takes what :func:`simulate` takes (except ``output_step``
    and ``planes``); each call ``sim(speed=..., angle=..., spin=..., azimuth=..., height=...)``
    changes only the launch values it is given (range-checked) and returns the
    :class:`FlightResult` that ``simulate(preset, **params, speed=..., ...)`` would return, e.g.

        sim = spinflight.Simulator("paper", spin=2600)
        xs = [sim(speed=v, angle=12).landing.x for v in speeds]
    """

    __slots__ = ("_scenario", "preset")

    def __init__(self, preset: str | None = "paper", **params: Any) -> None:
        self._scenario = make_scenario(preset, **params)
        self.preset = preset

    @property
    def scenario(self) -> _core.Scenario:
        """A copy of the prepared scenario."""
        return self._scenario.copy()

    def __call__(
        self,
        speed: float | None = None,
        angle: float | None = None,
        spin: float | None = None,
        azimuth: float | None = None,
        height: float | None = None,
    ) -> FlightResult:
        raw = _fly_launch(self._scenario, speed, angle, spin, azimuth, height, True)  # validated
        if raw.__class__ is str:
            raise NoLandingError(raw)
        result = _new_object(FlightResult)  # as in simulate()
        result._raw, result._scenario, result.preset = raw, None, self.preset
        return result

    def __repr__(self) -> str:
        return f"Simulator(preset={self.preset!r})"


def no_spin_parameters(**params: Any) -> dict[str, Any]:
    """The same parameters with the paper's non-rotating ball: C_D = 0.508, C_L = 0, no spin."""
    return {**params, **NO_SPIN}


def simulate_no_spin(preset: str | None = "paper", **params: Any) -> FlightResult:
    """The paper's A/B reference: the same launch with a non-rotating ball (C_D 0.508, C_L 0)."""
    return simulate(preset, **no_spin_parameters(**params))


# ---------------------------------------------------------------------------------------------
# Batches

STATUS_NAMES = (
    "in_flight",
    "landed",
    "max_time_reached",
    "step_size_too_small",
    "invalid_input",
    "non_finite",
    "step_limit",
    "unstable",
)


@dataclass(frozen=True)
class BatchEvents:
    """Columns of one kind of event across a batch (NaN where it did not happen)."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray | None = None
    vx: np.ndarray | None = None
    vy: np.ndarray | None = None
    vz: np.ndarray | None = None
    clearance: np.ndarray | None = None


@dataclass(frozen=True)
class BatchResult:
    """Summaries of many flights, one entry per row of the inputs."""

    landing: BatchEvents
    apex: BatchEvents
    net: BatchEvents
    status: np.ndarray  # int8 codes, see STATUS_NAMES
    steps: np.ndarray
    time_outside: np.ndarray
    in_range: np.ndarray
    errors: dict[int, str]  # row -> reason for rows whose parameters were rejected
    threads: int
    parameters: dict[str, Any] = field(repr=False)
    #: (rows, len(sample_times), 6) states (x, y, z, vx, vy, vz) at the requested times, NaN
    #: before launch and after ground contact; None when no sample_times were given.
    samples: np.ndarray | None = field(default=None, repr=False)
    sample_times: np.ndarray | None = field(default=None, repr=False)

    def __len__(self) -> int:
        return int(self.status.shape[0])

    @property
    def landed(self) -> np.ndarray:
        return self.status == 1

    def status_name(self, row: int) -> str:
        return STATUS_NAMES[int(self.status[row])]

    def columns(self) -> dict[str, np.ndarray]:
        """One array per column, one entry per launch: the parameters given as arrays, then
        ``landing_t, landing_x, ..., landing_speed``, ``apex_t, apex_x, apex_y, apex_z``,
        ``net_t, net_y, net_z, net_clearance``, ``status`` (names of :data:`STATUS_NAMES`),
        ``steps``, ``time_outside``, ``in_range`` and ``error`` (why a row was rejected, else "").
        The names are those of the FMU's outputs and the JSON keys."""
        n = len(self)
        out: dict[str, np.ndarray] = {
            name: np.broadcast_to(np.asarray(value), (n,)) for name, value in self.parameters.items()
            if not isinstance(value, str) and np.ndim(value) == 1
        }
        land = self.landing
        for name in ("t", "x", "y", "z", "vx", "vy", "vz"):
            out[f"landing_{name}"] = getattr(land, name)
        out["landing_speed"] = np.sqrt(land.vx**2 + land.vy**2 + land.vz**2)  # type: ignore[operator]
        for name in ("t", "x", "y", "z"):
            out[f"apex_{name}"] = getattr(self.apex, name)
        for name in ("t", "y", "z", "clearance"):
            out[f"net_{name}"] = getattr(self.net, name)
        out["status"] = np.asarray(STATUS_NAMES, dtype=object)[self.status.astype(np.intp)]
        out["steps"] = self.steps
        out["time_outside"] = self.time_outside
        out["in_range"] = self.in_range
        error = np.full(n, "", dtype=object)
        for row, reason in self.errors.items():
            error[row] = reason
        out["error"] = error
        return out

    def to_pandas(self) -> Any:
        """The batch as a :class:`pandas.DataFrame`, one row per launch (columns as
        :meth:`columns`; ``status`` is categorical). Needs pandas: ``pip install "spinflight[pandas]"``."""
        pd = _pandas()
        frame = pd.DataFrame(self.columns())
        frame["status"] = pd.Categorical(frame["status"], categories=STATUS_NAMES)
        return frame

    def _repr_html_(self) -> str:
        """A summary for Jupyter: rows, outcomes and the landing range."""
        landed = self.landed
        rows = [
            ("launches", f"{len(self)} on {self.threads} threads"),
            ("status", ", ".join(f"{name} {int(np.sum(self.status == i))}"
                                 for i, name in enumerate(STATUS_NAMES) if np.any(self.status == i))),
        ]
        if np.any(landed):
            x = self.landing.x[landed]
            rows.append(("landing x", f"{np.min(x):.3f} .. {np.max(x):.3f} m (mean {np.mean(x):.3f} m)"))
            rows.append(("in fit range", f"{np.mean(self.in_range[landed]) * 100:.1f} % of the landed flights"))
        if self.errors:
            row = min(self.errors)
            rows.append(("rejected", f"{len(self.errors)} rows, e.g. row {row}: {self.errors[row]}"))
        return _html_table("BatchResult", rows)


#: Most threads a batch may ask for.
MAX_THREADS = 1024
#: Batches at least this long show a progress bar by default (on a terminal).
PROGRESS_ROWS = 200_000
#: Bytes the core's results take per row of a batch (16 float64 columns, status, steps, in_range)
#: and the copies made here.
BATCH_ROW_BYTES = 150


def _progress_callback(progress: bool | None, rows: int, desc: str) -> Any:
    import sys

    show = progress if progress is not None else (rows >= PROGRESS_ROWS and sys.stderr.isatty())
    if not show:
        return None, None
    from tqdm import tqdm

    bar = tqdm(total=rows, desc=desc, unit="flight", unit_scale=True, leave=False)

    def update(done: int, total: int) -> None:
        bar.update(done - bar.n)

    return update, bar


def simulate_batch(
    preset: str | None = "paper",
    *,
    threads: int | None = None,
    sample_times: Any = None,
    progress: bool | None = None,
    max_memory: Any = None,
    **params: Any,
) -> BatchResult:
    """Run many flights in the core, on all cores with the GIL released.

    Takes the same keywords as :func:`simulate`; any numeric parameter may be an array (all arrays
    of one length n, scalars apply to every row). Returns summaries only, e.g.
    ``simulate_batch(preset="paper", speed=v, angle=a, spin=s).landing.x``. Rows with rejected
    parameters get status ``invalid_input`` and a reason in ``errors``; the others still run.
    ``threads=None`` uses every core; results do not depend on the thread count.

    ``sample_times`` (s, non-decreasing) also returns each flight's state at those times in
    ``samples``, taken from the integrator's own interpolant. ``progress`` shows a progress bar
    (default: for batches of ``PROGRESS_ROWS`` rows or more, on a terminal). A batch whose
    results would need more than ``max_memory`` bytes (default 2 GiB, see
    :mod:`spinflight.memory`) is refused before it starts. Ctrl-C stops it within a step of
    the core and raises ``KeyboardInterrupt``.
    """
    flat = flatten(params)
    scalars: dict[str, Any] = {}
    columns: dict[str, np.ndarray] = {}
    for name, value in flat.items():
        if isinstance(value, str) or np.ndim(value) == 0:
            scalars[name] = value
        else:
            raw_array = np.asarray(value)
            if raw_array.dtype.kind not in "iuf":
                raise ValueError(
                    f"{name} must be numbers (one per launch), got an array of {raw_array.dtype}"
                )
            arr = raw_array.astype(float, copy=False)
            if arr.ndim != 1:
                raise ValueError(f"{name} must be a scalar or a 1-D array, got shape {arr.shape}")
            columns[name] = arr
    # Scalars are range-checked once, up front (a bad scalar would fail every row); the checks
    # that involve two parameters run per row in the core, where the columns are known.
    base = make_scenario(preset, validate=False, **scalars)
    if threads is not None and not (
        isinstance(threads, (numbers.Integral, float, np.floating))
        and not isinstance(threads, (bool, np.bool_))
        and 1 <= threads <= MAX_THREADS
        and int(threads) == threads
    ):
        raise ValueError(
            f"threads = {threads!r} is not allowed: threads must be an integer in [1, {MAX_THREADS}]"
        )
    times = None
    if sample_times is not None:
        try:
            times = np.ascontiguousarray(sample_times, dtype=float)
        except (TypeError, ValueError, OverflowError):
            raise ValueError("sample_times must be an array of times (s)") from None
        if times.ndim != 1:
            raise ValueError(f"sample_times must be a 1-D array, got shape {times.shape}")
        if not np.all(np.isfinite(times)) or np.any(np.diff(times) < 0):
            raise ValueError("sample_times must be finite and non-decreasing")
    rows = max([len(c) for c in columns.values()] + [1])
    samples = 0 if times is None else times.size
    check_memory(
        f"a batch of {rows} flights" + (f" with {samples} sample times each" if samples else ""),
        rows * (BATCH_ROW_BYTES + 48.0 * samples), max_memory,
    )
    callback, bar = _progress_callback(progress, rows, "flights")
    try:
        raw = _core.simulate_batch(
            base, columns, 0 if threads is None else int(threads), times, callback
        )
    finally:
        if bar is not None:
            bar.close()
    return BatchResult(
        landing=BatchEvents(
            t=raw["landing_t"],
            x=raw["landing_x"],
            y=raw["landing_y"],
            z=raw["landing_z"],
            vx=raw["landing_vx"],
            vy=raw["landing_vy"],
            vz=raw["landing_vz"],
        ),
        apex=BatchEvents(t=raw["apex_t"], x=raw["apex_x"], y=raw["apex_y"], z=raw["apex_z"]),
        net=BatchEvents(
            t=raw["net_t"],
            x=np.full_like(raw["net_t"], base.get("net_x")),
            y=raw["net_y"],
            z=raw["net_z"],
            vx=raw["net_vx"],
            vy=raw["net_vy"],
            vz=raw["net_vz"],
            clearance=raw["net_clearance"],
        ),
        status=raw["status"],
        steps=raw["steps"],
        time_outside=raw["time_outside"],
        in_range=raw["in_range"].astype(bool),
        errors=dict(raw["errors"]),
        threads=int(raw["threads"]),
        parameters={**scenario_parameters(base), **columns},
        samples=raw.get("samples"),
        sample_times=times,
    )
