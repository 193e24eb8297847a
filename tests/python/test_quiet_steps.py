"""The lanes hand a step to its flight's stepper for the event and validity searches only where the
step may hold something: a screen in the stepper's own arithmetic (the Hermite turning points of
ground, apex and net, the sign of u.a, the speed against the fitted range) keeps the quiet steps
out of those searches. The flight must keep the scalar stepper's bits all the same, for every
method, instruction set, thread count and placement of a flight among its neighbours. Checked
on random shots over a wide range (winds, low launches, nets near the launch, steps cut at
max_time, tight tolerances) and in simulate()'s one-wide lane with its counts.
"""

from __future__ import annotations

import numpy as np
import pytest

import spinflight
from spinflight import _core

from test_lane_extension import SETS, every_column


@pytest.fixture
def instruction_set():
    yield _core.set_lanes_instruction_set
    _core.set_lanes_instruction_set("auto")


def wide_shots(n: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)

    def some(p: float, lo: float, hi: float) -> np.ndarray:
        return np.where(rng.random(n) < p, rng.uniform(lo, hi, n), 0.0)

    height = np.where(rng.random(n) < 0.15, rng.uniform(0.0315, 0.0415, n), rng.uniform(0.2, 2.7, n))
    return {"speed": rng.uniform(3.0, 60.0, n), "angle": rng.uniform(-15.0, 70.0, n),
            "spin": rng.uniform(-6000.0, 6000.0, n), "wind_x": some(0.5, -5.0, 5.0),
            "wind_z": some(0.3, -2.0, 2.0), "wind_y": some(0.2, -3.0, 3.0),
            "azimuth": some(0.2, -30.0, 30.0), "height": height,
            "max_time": np.where(rng.random(n) < 0.1, rng.uniform(0.05, 0.6, n), 20.0),
            "net_x": np.where(rng.random(n) < 0.1, rng.uniform(0.3, 5.0, n), 11.885)}


METHODS = {"adaptive": {}, "dopri5": {}, "rk4": {"step": 5e-3}}


@pytest.mark.parametrize("method", list(METHODS))
def test_quiet_steps_keep_the_scalar_steppers_bits_in_every_lane_placement(method, instruction_set) -> None:
    shots = wide_shots(600 if method != "rk4" else 150, {"adaptive": 1, "dopri5": 2, "rk4": 3}[method])
    extra = {"method": method, **METHODS[method]}
    instruction_set("scalar")
    scalar = every_column(spinflight.simulate_batch(progress=False, threads=1, **shots, **extra))
    assert (scalar["status"] == 2).any() and (scalar["status"] == 1).mean() > 0.8  # cut at max_time, landed
    order = np.random.default_rng(9).permutation(len(shots["speed"]))
    undo = np.argsort(order)
    for iset in SETS:
        instruction_set(iset)
        for threads in (1, 2):
            lanes = every_column(spinflight.simulate_batch(progress=False, threads=threads, **shots, **extra))
            moved = every_column(spinflight.simulate_batch(progress=False, threads=threads, **extra,
                                                           **{k: v[order] for k, v in shots.items()}))
            for key, value in scalar.items():
                assert np.array_equal(lanes[key], value, equal_nan=True), (method, iset, threads, key)
                assert np.array_equal(moved[key][undo], value, equal_nan=True), (method, iset, threads, key)


@pytest.mark.parametrize("method", list(METHODS))
def test_one_wide_lane_keeps_the_counts_and_validity_of_the_scalar_stepper(method, instruction_set) -> None:
    shots = wide_shots(40, 11)
    for i in range(40):
        shot = {k: float(v[i]) for k, v in shots.items()}
        results = []
        for iset in ("scalar", "auto"):
            instruction_set(iset)
            try:
                r = spinflight.simulate(**shot, method=method, **METHODS[method])
            except spinflight.simulation.NoLandingError as e:  # cut at max_time: the message says where
                results.append((str(e),))
                continue
            results.append((r.t, r.position, r.velocity, r.steps, r.rhs_evaluations, repr(r.validity),
                            repr(r.landing), repr(r.apex), repr(r.net)))
        for a, b in zip(*results):
            if isinstance(a, np.ndarray):
                assert np.array_equal(a, b, equal_nan=True), (method, shot)
            else:
                assert a == b, (method, shot)
