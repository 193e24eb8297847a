"""spinflight: the flight of spinning balls under gravity, drag and the Magnus force.

A C++17 core (RK4 as in Ignatyev 2026, and an adaptive Dormand–Prince method, both with events
located inside the step) with a Python API, a command line tool and an FMI 2.0 FMU.
"""

from __future__ import annotations

from ._core import __version__, stepanek
from .parameters import NO_SPIN, make_scenario, presets, spin_rpm_for_surface_speed
from .simulation import (
    BatchResult,
    Event,
    FlightResult,
    NetCrossing,
    NoLandingError,
    Validity,
    no_spin_parameters,
    simulate,
    simulate_batch,
    simulate_no_spin,
)


def parameter_table() -> list[dict]:
    """Every numeric parameter: name, unit, description and allowed range."""
    from . import _core

    return list(_core.parameter_table())


__all__ = [
    "NO_SPIN",
    "BatchResult",
    "Event",
    "FlightResult",
    "NetCrossing",
    "NoLandingError",
    "Validity",
    "__version__",
    "make_scenario",
    "no_spin_parameters",
    "parameter_table",
    "presets",
    "simulate",
    "simulate_batch",
    "simulate_no_spin",
    "spin_rpm_for_surface_speed",
    "stepanek",
]
