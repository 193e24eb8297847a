"""Tracked flights against the model (docs/physics.md, 'Experimental validation': the paper's optical-tracking loop).

Read a video-analysis export, estimate the launch from it, run the model from that launch and
measure the deviations, and fit uncertain parameters with standard errors::

    from spinflight import tracking
    flight = tracking.read_flight("throw.txt")          # Logger Pro, Tracker or plain CSV
    cmp = tracking.compare(flight, spin=2000)             # max_dx, max_dz, their %, rms
    result = tracking.fit(flight, free=["spin", "speed", "angle", "t0"])
    result.value("spin"), result.stderr("spin")
"""

from __future__ import annotations

from .compare import Comparison, Deviations, compare
from .fit import AERO, PER_FLIGHT, FitParameter, FitResult, fit, point_weights
from .initial_state import InitialState, fit_initial_state, initial_state, paper_initial_state
from .model import ModelStates, model_states
from .outliers import OutlierReport, drop_outliers, find_outliers
from .readers import (
    QualityColumn,
    TrackedFlight,
    TrackingFileError,
    parse_flight,
    read_flight,
    write_csv,
    write_logger_pro,
    write_tracker,
)
from .synthetic import SyntheticFlight, synthetic_flight

__all__ = [
    "AERO",
    "PER_FLIGHT",
    "Comparison",
    "Deviations",
    "FitParameter",
    "FitResult",
    "InitialState",
    "ModelStates",
    "OutlierReport",
    "QualityColumn",
    "SyntheticFlight",
    "TrackedFlight",
    "TrackingFileError",
    "compare",
    "drop_outliers",
    "find_outliers",
    "fit",
    "fit_initial_state",
    "initial_state",
    "model_states",
    "paper_initial_state",
    "point_weights",
    "parse_flight",
    "read_flight",
    "synthetic_flight",
    "write_csv",
    "write_logger_pro",
    "write_tracker",
]
