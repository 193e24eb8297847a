"""Model against a tracked flight, from the same initial state (the paper's validation step).

The launch (time, height, speed, angle) comes from the data; spin, ball and air from the options
or a preset. The model is read at the measured times and the deviations reported as the paper
does: the largest horizontal and vertical ones, absolute and relative to the measured range and
apex ("under 3 %"), plus the RMS of the distance between model and measured points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..parameters import make_scenario, scenario_parameters
from .initial_state import InitialState, initial_state
from .model import model_states
from .readers import TrackedFlight

#: Parameters the data fix; a comparison does not take them as options.
FROM_DATA = ("speed", "angle", "height")


@dataclass(frozen=True)
class Deviations:
    """Model minus measurement at the measured times (m), with the paper's summary numbers.

    ``range`` is the horizontal distance covered by the measured points and ``apex`` their
    highest z; the percentages are the largest deviations relative to those. ``rms`` is the
    root mean square of the distance between model and measured points.
    """

    dx: np.ndarray
    dz: np.ndarray
    max_dx: float
    max_dz: float
    range: float
    apex: float
    max_dx_pct: float
    max_dz_pct: float
    rms: float
    n_points: int

    @classmethod
    def of(cls, dx: np.ndarray, dz: np.ndarray, x: np.ndarray, z: np.ndarray) -> Deviations:
        rng = float(np.max(x) - np.min(x))
        apex = float(np.max(z))
        mdx, mdz = float(np.max(np.abs(dx))), float(np.max(np.abs(dz)))
        return cls(
            dx=dx, dz=dz, max_dx=mdx, max_dz=mdz, range=rng, apex=apex,
            max_dx_pct=100.0 * mdx / rng if rng > 0 else math.nan,
            max_dz_pct=100.0 * mdz / apex if apex > 0 else math.nan,
            rms=float(np.sqrt(np.mean(dx * dx + dz * dz))),
            n_points=int(dx.size),
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "max_dx": self.max_dx, "max_dz": self.max_dz,
            "max_dx_pct": self.max_dx_pct, "max_dz_pct": self.max_dz_pct,
            "rms": self.rms, "n_points": self.n_points, "range": self.range, "apex": self.apex,
        }


@dataclass(frozen=True)
class Comparison:
    """A tracked flight, the model run from its initial state, and their deviations.

    ``tau`` is time after launch, ``x``/``z`` the measured points in the model's frame (launch
    at x = 0, moving towards +x), ``model_x``/``model_z`` the model at the same times.
    ``n_extrapolated`` counts measured points after the model's ground contact (or before its
    launch), where the model curve is continued past its end.
    """

    flight: TrackedFlight
    initial: InitialState
    tau: np.ndarray
    x: np.ndarray
    z: np.ndarray
    model_x: np.ndarray
    model_z: np.ndarray
    deviations: Deviations
    n_extrapolated: int
    model_landing_t: float
    preset: str | None
    parameters: dict[str, Any] = field(repr=False)

    def __getattr__(self, name: str) -> Any:
        # max_dx, rms, ... read straight from the deviations.
        if name in Deviations.__dataclass_fields__:
            return getattr(self.deviations, name)
        raise AttributeError(name)

    def model_parameters(self) -> dict[str, Any]:
        """Every parameter of the model run: the preset's values under the given ones."""
        return scenario_parameters(make_scenario(self.preset, **self.parameters))

    def to_dict(self) -> dict[str, Any]:
        """The JSON shape of ``spinflight compare --json``."""
        init = self.initial
        return {
            "source": self.flight.source,
            "initial": {
                "t0": init.t0, "speed": init.speed, "angle": init.angle, "height": init.height,
                "method": init.method, "n_points": init.n_points, "stderr": dict(init.stderr),
            },
            **self.deviations.to_dict(),
            "n_extrapolated": self.n_extrapolated,
            "skipped": self.flight.skipped,
            "model": {k: v for k, v in self.parameters.items() if k not in FROM_DATA},
            "preset": self.preset,
        }


def launch_parameters(initial: InitialState) -> dict[str, float]:
    """Model keywords for the launch estimated from the data."""
    return {"speed": initial.speed, "angle": initial.angle, "height": initial.height}


def compare(
    flight: TrackedFlight,
    preset: str | None = "paper",
    *,
    initial: InitialState | None = None,
    initial_method: str = "fit",
    **model: Any,
) -> Comparison:
    """Run the model from the flight's initial state and measure the deviations.

    ``initial`` gives the launch state explicitly; otherwise it is estimated by
    ``initial_method`` (``"fit"`` or ``"paper"``, see :mod:`.initial_state`). ``model`` holds the
    other parameters (``spin=2000``, ``cl_scale=0.9``, ``aero="constant"``...); launch speed,
    angle and height come from the data and may not be given.
    """
    given = [k for k in FROM_DATA if k in model]
    if given:
        raise ValueError(
            f"{', '.join(given)} come from the tracked data; pass initial=InitialState(...) to set the launch"
        )
    if initial is None:
        initial = initial_state(flight, initial_method)
    tau, x, z = initial.to_model_frame(flight)
    params = {**model, **launch_parameters(initial)}
    states = model_states(tau, preset, **params)
    mx, mz = states.x[0], states.z[0]
    dev = Deviations.of(mx - x, mz - z, x, z)
    return Comparison(
        flight=flight, initial=initial, tau=tau, x=x, z=z, model_x=mx, model_z=mz, deviations=dev,
        n_extrapolated=int(np.count_nonzero(states.extrapolated[0])),
        model_landing_t=float(states.landing_t[0]), preset=preset, parameters=params,
    )
