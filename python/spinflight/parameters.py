"""Turn keyword parameters into a core :class:`Scenario`.

The names are the same everywhere: Python keywords, CLI options (with dashes), batch columns and
the core's parameter table (``spinflight.parameter_table()``), which also holds each parameter's
unit and allowed range. Vectors may be given whole: ``wind=(wx, wy, wz)``,
``spin_axis=(ax, ay, az)``. Numbers may be strings with a unit (``speed="95kmh"``,
``spin="50rps"``; see :mod:`spinflight.units`).

Parts compose: ``ball`` (a built-in name, a TOML file or a :class:`~spinflight.balls.Ball`) sets
mass, diameter and the coefficient model; ``air`` (a name, a TOML file or a mapping) or the
conditions ``temperature`` (°C), ``pressure`` (Pa), ``humidity`` (0..1) and ``altitude`` (m) set
the density (and the viscosity, from the temperature); ``table`` (a CSV file of S, cd, cl) feeds
the table coefficient models, ``re_table`` (a CSV file of Re, cd) the reynolds drag model. The preset
(a name, or a TOML bundle of ball, air, court and solver) is the base they apply to.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from . import _core

#: Parameters that take one of a few words.
CHOICES: dict[str, tuple[str, ...]] = {
    name: tuple(_core.choices(name)) for name in ("aero", "cd_model", "cl_model", "contact", "method")
}
#: Numeric parameters, from the core's table: name -> row (unit, description, range).
NUMERIC: dict[str, dict[str, Any]] = {row["name"]: row for row in _core.parameter_table()}
#: Three-component parameters given as one sequence.
VECTORS: dict[str, tuple[str, str, str]] = {
    "wind": ("wind_x", "wind_y", "wind_z"),
    "spin_axis": ("spin_axis_x", "spin_axis_y", "spin_axis_z"),
}
#: Parts and air conditions, resolved in Python before the core sees numbers.
PARTS: tuple[str, ...] = ("ball", "air", "table", "re_table", "temperature", "pressure", "humidity", "altitude")
#: Every keyword a scenario accepts.
NAMES: tuple[str, ...] = tuple(NUMERIC) + tuple(CHOICES) + tuple(VECTORS) + PARTS


class IgnoredParameterWarning(UserWarning):
    """A parameter was given that the chosen model or solver does not use."""

#: The paper's non-rotating reference ball (C_D = 0.508, C_L = 0).
NO_SPIN: dict[str, Any] = {"aero": "constant", "cd": 0.508, "cl": 0.0, "spin": 0.0}


def presets() -> dict[str, str]:
    """Names of the presets with a one-line description each."""
    return dict(_core.presets())


def _unknown(name: str) -> ValueError:
    import difflib

    close = difflib.get_close_matches(name, NAMES, n=3)
    hint = f" (did you mean {', '.join(close)}?)" if close else ""
    return ValueError(
        f"unknown parameter {name!r}{hint}; known parameters: {', '.join(NAMES)}"
    )


def _number(name: str, value: Any) -> float:
    # True is not 1.0 here: a flag passed for a number is a mistake (numpy's bool_ included).
    if (
        isinstance(value, bool)
        or isinstance(value, np.bool_)
        or not isinstance(value, (int, float)) and not hasattr(value, "__float__")
    ):
        raise ValueError(f"{name} = {value!r} is not a number")
    try:
        return float(value)
    except OverflowError:
        text = repr(value)
        text = text if len(text) <= 40 else f"{text[:12]}...({len(text)} digits)"
        raise ValueError(f"{name} = {text} is not allowed: it is too large for a float") from None
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} = {value!r} is not a number") from exc


def flatten(params: Mapping[str, Any]) -> dict[str, Any]:
    """Split vector parameters into components and check every name; ``None`` means 'unset'."""
    flat: dict[str, Any] = {}
    for name, value in params.items():
        if value is None:
            continue
        if name in VECTORS:
            try:
                components = list(value) if not isinstance(value, str) else []
            except TypeError:  # a single number
                components = []
            if len(components) != 3:
                raise ValueError(f"{name} = {value!r} must have three components (x, y, z)")
            for key, v in zip(VECTORS[name], components):
                flat[key] = v
        elif name in NUMERIC or name in CHOICES or name in PARTS:
            flat[name] = value
        else:
            raise _unknown(name)
    return flat


def make_scenario(preset: str | None = "paper", *, validate: bool = True, **params: Any) -> _core.Scenario:
    """A validated scenario: the preset (default ``paper``), then every given parameter.

    Every value is checked against its range as it is set; ``validate=False`` skips only the
    checks that involve two parameters (e.g. launch height against the contact height), for a
    base that a batch completes row by row.
    """
    from .units import parse

    flat = flatten(params)
    scenario, bundle = _base(preset)
    parts = {k: flat.pop(k) for k in PARTS if k in flat}
    ball = None
    if "ball" in parts or "ball" in bundle:
        from .balls import apply_ball, get_ball

        ball = get_ball(parts.get("ball", bundle.get("ball")))
        apply_ball(scenario, ball)
    conditions = {k: parts[k] for k in ("temperature", "pressure", "humidity", "altitude") if k in parts}
    air = parts.get("air", bundle.get("air"))
    if air is not None or conditions:
        if "density" in flat:
            raise ValueError("give density or the air (air=..., temperature, pressure, humidity, altitude), not both")
        from .atmosphere import resolve_air, resolve_temperature

        scenario.set("density", resolve_air(air, **conditions))
        temperature = resolve_temperature(air, **conditions)
        if temperature is not None and "viscosity" not in flat:
            # The same air's viscosity (it matters only to the reynolds drag model).
            scenario.set("viscosity", _core.air_viscosity(temperature))
    if "table" in parts:
        from .balls import read_table

        _core.set_table(scenario, *read_table(parts["table"]))
    if "re_table" in parts:
        from .balls import read_re_table

        _core.set_re_table(scenario, *read_re_table(parts["re_table"]))
    for name, value in bundle.get("parameters", {}).items():
        flat.setdefault(name, value)
    if "aero" not in flat and ("cd_model" in flat or "cl_model" in flat):
        flat["aero"] = "spin-parameter"  # choosing an S-model chooses the S-models
    for name, value in flat.items():
        if isinstance(value, str) and name in NUMERIC:
            value = parse(name, value)
        if name in CHOICES:
            if not isinstance(value, str):
                raise ValueError(
                    f"{name} = {value!r} is not allowed: {name} must be one of "
                    + ", ".join(CHOICES[name])
                )
            scenario.set_choice(name, value)
        else:
            scenario.set(name, _number(name, value))
    given = set(flat)
    if ball is not None:
        from .balls import missing_coefficients

        why = missing_coefficients(ball, given, scenario)
        if why:
            raise ValueError(why)
    # A complete parameter set (e.g. a result's ``parameters`` fed back) names everything on purpose.
    for message in [] if set(NUMERIC) <= given else ignored_parameters(scenario, given):
        warnings.warn(message, IgnoredParameterWarning, stacklevel=2)
    if validate:
        scenario.validate()
    return scenario


#: Names whose effect depends on the chosen model or method (checked by ignored_parameters).
WATCHED = frozenset(("cd", "cl", "stepanek_k", "cd_scale", "cl_scale", "cd_c0", "cd_c1", "cd_n", "cl_a",
                     "cl_b", "cl_s0", "cd_model", "cl_model", "step", "rtol", "atol", "viscosity"))
_BUILTIN_PRESETS = frozenset(name for name, _ in _core.presets())


def needs_python_path(preset: Any, params: Mapping[str, Any]) -> bool:
    """True when :func:`make_scenario` must build the scenario (a bundle file as the preset, or a
    parameter that may have no effect and so may need a warning); the core's one-call builder
    covers the rest."""
    return (preset is not None and preset not in _BUILTIN_PRESETS) or not WATCHED.isdisjoint(params)


def _base(preset: str | None) -> tuple[_core.Scenario, dict[str, Any]]:
    """The preset's scenario and, for a TOML bundle, its parts (ball, air, parameters)."""
    if preset is None:
        return _core.Scenario(), {}
    if isinstance(preset, (str, Path)) and (str(preset).endswith(".toml") or Path(str(preset)).is_file()):
        from .bundles import load_bundle

        bundle = load_bundle(preset)
        scenario, _ = _base(bundle.get("preset", "paper"))
        return scenario, bundle
    if not isinstance(preset, str):
        names = ", ".join(name for name, _ in _core.presets())
        raise ValueError(f"preset = {preset!r} is not allowed: preset must be one of {names}, a bundle "
                         "file (.toml) or None")
    return _core.Scenario.preset(preset), {}


#: Which coefficient model uses each model parameter.
_USERS: dict[str, str] = {
    "cd": "a constant drag model (aero='constant', or cd_model='constant')",
    "cl": "a constant lift model (aero='constant', or cl_model='constant')",
    "stepanek_k": "the Stepanek model (aero='stepanek')",
    "cd_scale": "the Stepanek model (aero='stepanek')",
    "cl_scale": "the Stepanek model (aero='stepanek')",
    "cd_c0": "the power drag model (cd_model='power')",
    "cd_c1": "the power drag model (cd_model='power')",
    "cd_n": "the power drag model (cd_model='power')",
    "cl_a": "the linear, saturating or Sawicki lift models",
    "cl_b": "the saturating or Sawicki lift models",
    "cl_s0": "the Sawicki lift model (cl_model='sawicki')",
    "viscosity": "the reynolds drag model (cd_model='reynolds')",
    "cd_model": "aero='spin-parameter'",
    "cl_model": "aero='spin-parameter'",
}


def _used(p: dict[str, Any]) -> set[str]:
    aero = p["aero"]
    if aero == "stepanek":
        used = {"stepanek_k", "cd_scale", "cl_scale"}
    elif aero == "constant":
        used = {"cd", "cl"}
    else:
        used = {"cd_model", "cl_model"}
        used |= {"constant": {"cd"}, "power": {"cd_c0", "cd_c1", "cd_n"}, "table": set(),
                 "reynolds": {"viscosity"}}[p["cd_model"]]
        used |= {"constant": {"cl"}, "linear": {"cl_a"}, "saturating": {"cl_a", "cl_b"},
                 "sawicki": {"cl_a", "cl_b", "cl_s0"}, "table": set()}[p["cl_model"]]
    return used


def ignored_parameters(scenario: _core.Scenario, given: set[str] | Any) -> list[str]:
    """One message for each of the ``given`` parameter names that has no effect in this scenario
    (a coefficient of a model not in use, a tolerance of a method not in use)."""
    p = {name: scenario.get_choice(name) for name in CHOICES}
    used = _used(p)
    out = []
    for name in sorted(set(given) & set(_USERS)):
        if name not in used:
            out.append(f"{name} has no effect: it is used by {_USERS[name]}, and this scenario has "
                       f"aero={p['aero']!r}" + (f", cd_model={p['cd_model']!r}, cl_model={p['cl_model']!r}"
                                               if p["aero"] == "spin-parameter" else ""))
    method = p["method"]
    if "step" in given and method != "rk4":
        out.append(f"step has no effect with method={method!r} (it is the fixed step of method='rk4'; "
                   "the adaptive methods use rtol and atol)")
    for name in ("rtol", "atol"):
        if name in given and method == "rk4":
            out.append(f"{name} has no effect with method='rk4' (a fixed-step method; set its step)")
    return out


def scenario_parameters(scenario: _core.Scenario) -> dict[str, Any]:
    """Every parameter of a scenario, by name (numbers and words)."""
    return dict(scenario.to_dict())


def spin_rpm_for_surface_speed(surface_speed: float, diameter: float) -> float:
    """Spin rate (rpm) that gives the ball's surface the speed w = omega d / 2 (m/s)."""
    return surface_speed / (0.5 * diameter) * 60.0 / (2.0 * math.pi)
