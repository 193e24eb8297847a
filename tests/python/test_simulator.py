"""The thin simulate() path and the Simulator: the same flights, the same errors, as the full
keyword path (output_step forces that path: samples every step only differ in how they are made)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import spinflight
from spinflight import NoLandingError, Simulator


def full_path(**params):
    """simulate() through make_scenario and the dict result (planes=[] takes that path)."""
    return spinflight.simulate(planes=[], **params)


SHOTS = [
    {"speed": 26.0, "angle": 10.0, "spin": 3200.0},
    {"speed": 18, "angle": 25, "spin": -1500},  # ints
    {"speed": np.float64(22.5), "angle": 5.0, "spin": 800.0, "method": "rk4", "step": 1e-3},
    {"speed": 24.0, "angle": 12.0, "spin": 2000.0, "wind": (1.0, -0.5, 0.0), "azimuth": 3.0},
    {"speed": np.int64(20), "angle": 14.0, "spin": 0.0, "aero": "constant", "cd": 0.5, "cl": 0.1},
]


@pytest.mark.parametrize("shot", SHOTS)
def test_thin_path_is_the_full_path(shot) -> None:
    fast, full = spinflight.simulate(**shot), full_path(**shot)
    assert fast.landing == full.landing
    assert fast.apex == full.apex and fast.net == full.net
    assert np.array_equal(fast.t, full.t) and np.array_equal(fast.position, full.position)
    assert np.array_equal(fast.drag_coefficient, full.drag_coefficient)
    assert fast.steps == full.steps and fast.rhs_evaluations == full.rhs_evaluations
    assert fast.parameters == full.parameters
    assert fast.to_dict() == full.to_dict()


@pytest.mark.parametrize(
    "params, words",
    [
        ({"speed": -3.0}, "speed"),
        ({"speed": math.nan}, "speed"),
        ({"speed": True}, "not a number"),
        ({"sped": 20.0}, "did you mean speed"),
        ({"method": "euler"}, "method"),
        ({"height": 0.01}, "height"),
        ({"wind": (1.0, 2.0)}, "three components"),
    ],
)
def test_thin_path_errors_name_the_parameter(params, words) -> None:
    with pytest.raises(ValueError, match=words):
        spinflight.simulate(**params)


def test_no_landing_is_reported() -> None:
    with pytest.raises(NoLandingError, match="max_time"):
        spinflight.simulate(speed=20.0, angle=80.0, max_time=0.5)


def test_simulator_flies_what_simulate_flies() -> None:
    sim = Simulator("paper", spin=2600.0, height=1.2)
    for speed, angle in [(26.0, 10.0), (20, 15), (np.float32(24.0), np.int32(8))]:
        a = sim(speed=speed, angle=angle)
        b = spinflight.simulate("paper", spin=2600.0, height=1.2, speed=float(speed), angle=float(angle))
        assert a.landing == b.landing and a.steps == b.steps
        assert np.array_equal(a.position, b.position)
        assert a.parameters == b.parameters
    # Only the values given change; the prepared scenario itself is untouched.
    c = sim(spin=-800.0)
    assert c.parameters["spin"] == -800.0 and c.parameters["height"] == 1.2
    assert sim.scenario.get("spin") == 2600.0


def test_simulator_checks_launch_values() -> None:
    sim = Simulator()
    with pytest.raises(ValueError, match="speed"):
        sim(speed=-1.0)
    with pytest.raises(ValueError, match="angle"):
        sim(angle=math.inf)
    with pytest.raises(ValueError, match="not a number"):
        sim(speed="fast")
    with pytest.raises(ValueError, match="not a number"):
        sim(spin=True)
    with pytest.raises(ValueError, match="height"):
        sim(height=0.0)


def test_simulator_errors_are_simulates() -> None:
    # The prepared scenario has passed validate(): a call checks each new launch value and the
    # conditions between values, with the words simulate() uses for the same values.
    sim = Simulator(contact="surface")
    for bad in ({"speed": -1.0}, {"angle": 91.0}, {"height": 0.01}, {"spin": math.nan}, {"azimuth": math.inf}):
        with pytest.raises(ValueError) as prepared:
            sim(**bad)
        with pytest.raises(ValueError) as direct:
            spinflight.simulate(contact="surface", **bad)
        assert str(prepared.value) == str(direct.value), bad
    base = spinflight.make_scenario("paper", method="rk4", step=1e-3)
    want = spinflight.simulate(method="rk4", step=1e-3, speed=23.0, angle=8.0, spin=1800.0)
    for checked in (True, False):
        flight = spinflight._core.fly_launch(base, 23.0, 8.0, 1800.0, None, None, checked)
        assert flight["landing"] == want._raw["landing"]
        assert flight["t"].tobytes() == want.t.tobytes()
