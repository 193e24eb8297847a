"""simulate()'s thin path (scenario built, validated and flown in one core call, values made when
read) against the eager path it replaces (make_scenario, then the core's dict result with every
sample's coefficients and the message made at once; ``planes=[]`` still takes that path).

Every value a user can read must be the same bits: samples, coefficients, events, validity,
counts, parameters, the message of a flight that did not land, the warnings for parameters that
have no effect and the errors. The thin path now also takes the parameters whose effect depends
on the method or model (``step`` with RK4, ``rtol``/``atol`` with the adaptive methods, a model's
coefficients), so these are compared too; each case checks that the thin path was really taken.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import spinflight
from spinflight import IgnoredParameterWarning, NoLandingError, Simulator, _core

from landing_shots import planar


def eager(**params):
    return spinflight.simulate(planes=[], **params)


def values(r: spinflight.FlightResult) -> dict[str, object]:
    """Everything a result shows; floats by repr, so equal means the same bits (and signs of zero)."""
    return {
        "t": r.t.tobytes(), "position": r.position.tobytes(), "velocity": r.velocity.tobytes(),
        "cd": r.drag_coefficient.tobytes(), "cl": r.lift_coefficient.tobytes(),
        "shapes": (r.t.shape, r.position.shape, r.drag_coefficient.shape),
        "steps": r.steps, "rhs": r.rhs_evaluations, "message": r._raw["message"],
        "status": r._raw["status"], "landing": repr(r.landing), "apex": repr(r.apex), "net": repr(r.net),
        "validity": repr(r.validity), "crossings": repr(r.crossings), "method": r.method,
        "step": repr(r.step), "parameters": repr(r.parameters), "dict": repr(r.to_dict()),
        "repr": repr(r), "preset": r.preset,
    }


def launches(n: int) -> list[dict[str, float]]:
    columns = planar(n)
    return [{k: float(v[i]) for k, v in columns.items()} for i in range(n)]


#: Parameter sets whose every value has an effect; the first ones were the Python path before.
CASES = [
    {},
    {"method": "rk4", "step": 1e-3},
    {"method": "rk4", "step": 2.5e-3, "contact": "center"},
    {"rtol": 1e-9, "atol": 1e-10},
    {"method": "dopri5", "rtol": 1e-8, "atol": 1e-8},
    {"stepanek_k": 20.0, "cd_scale": 1.1, "cl_scale": 0.9},
    {"aero": "constant", "cd": 0.55, "cl": 0.12},
    {"aero": "constant", "cd": 0.6, "cl": 0.0, "method": "rk4", "step": 1e-3},
]


@pytest.mark.parametrize("extra", CASES, ids=lambda e: ",".join(e) or "default")
def test_thin_path_gives_the_eager_paths_values(extra) -> None:
    n = 4 if extra.get("method") == "rk4" else 12
    for shot in launches(n):
        thin = spinflight.simulate(**shot, **extra)
        assert type(thin._raw) is _core.Flight, "the thin path was not taken"
        full = eager(**shot, **extra)
        assert type(full._raw) is dict
        a, b = values(thin), values(full)
        for key in a:
            assert a[key] == b[key], (shot, extra, key)


@pytest.mark.parametrize("preset", [None, "paper", "gander-hrebicek"])
def test_thin_path_of_every_preset(preset) -> None:
    for extra in ({}, {"speed": 21.0, "angle": 7.0, "spin": -900.0, "method": "rk4", "step": 2e-3}):
        thin = spinflight.simulate(preset, **extra)
        assert type(thin._raw) is _core.Flight
        a, b = values(thin), values(eager(preset=preset, **extra))
        assert a == b


def test_lazy_coefficients_are_the_model_at_each_sample() -> None:
    # Independent of both paths: the Stepanek C_D, C_L at each sample's air speed and the surface
    # speed of the spin (no wind, constant spin), evaluated here per sample.
    r = spinflight.simulate(speed=24.0, angle=9.0, spin=2400.0, method="rk4", step=1e-3)
    assert type(r._raw) is _core.Flight
    p = r.parameters
    w = p["spin"] * 2.0 * math.pi / 60.0 * 0.5 * p["diameter"]
    for i in range(0, len(r.t), 37):
        u = float(np.sqrt(np.sum(r.velocity[i] ** 2)))
        cd, cl = _core.stepanek(u, w, p["stepanek_k"])
        v = u / w
        cd_closed = 0.508 + 1.0 / (p["stepanek_k"] + 4.196 * v**2.5) ** 0.4
        cl_closed = 1.0 / (2.022 + 0.981 * v)
        assert r.drag_coefficient[i] == pytest.approx(cd_closed, rel=1e-13)
        assert r.lift_coefficient[i] == pytest.approx(cl_closed, rel=1e-13)
        assert (r.drag_coefficient[i], r.lift_coefficient[i]) == (cd, cl)


def test_parameters_without_effect_still_warn_every_time() -> None:
    for _ in range(3):  # the thin path remembers which combinations are quiet: not these
        with pytest.warns(IgnoredParameterWarning, match="step has no effect"):
            spinflight.simulate(speed=22.0, step=1e-3)
        with pytest.warns(IgnoredParameterWarning, match="rtol has no effect"):
            spinflight.simulate(speed=22.0, method="rk4", step=1e-3, rtol=1e-9)
        with pytest.warns(IgnoredParameterWarning, match="cd has no effect"):
            spinflight.simulate(speed=22.0, cd=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        spinflight.simulate(speed=22.0, method="rk4", step=1e-3)
        spinflight.simulate(speed=22.0, rtol=1e-9, atol=1e-9)
        spinflight.simulate(speed=22.0, step=None)  # None means unset: nothing to warn about


def test_warning_then_error_in_the_same_order() -> None:
    # make_scenario warns about every value first, then checks the relations between them.
    with pytest.warns(IgnoredParameterWarning, match="rtol"), pytest.raises(ValueError, match="height"):
        spinflight.simulate(method="rk4", step=1e-3, rtol=1e-9, height=0.01)
    for bad, words in (({"step": -1.0}, "step"), ({"step": 1e-3, "height": 0.01}, "height"),
                       ({"rtol": math.nan}, "rtol")):
        with pytest.raises(ValueError, match=words) as thin:
            spinflight.simulate(method="rk4" if "step" in bad else "adaptive", **bad)
        with pytest.raises(ValueError, match=words) as full:
            eager(method="rk4" if "step" in bad else "adaptive", **bad)
        assert str(thin.value) == str(full.value)


@pytest.mark.parametrize("extra", [{"max_time": 0.4}, {"max_time": 0.3, "method": "rk4", "step": 1e-3}])
def test_no_landing_message_is_the_eager_paths(extra) -> None:
    with pytest.raises(NoLandingError) as thin:
        spinflight.simulate(speed=20.0, angle=60.0, **extra)
    with pytest.raises(NoLandingError) as full:
        eager(speed=20.0, angle=60.0, **extra)
    assert str(thin.value) == str(full.value) and "max_time" in str(thin.value)
    sim = Simulator(**extra)
    with pytest.raises(NoLandingError) as prepared:
        sim(speed=20.0, angle=60.0)
    assert str(prepared.value) == str(thin.value)


def test_simulator_results_are_the_eager_paths() -> None:
    sim = Simulator("paper", method="rk4", step=1e-3, spin=1500.0)
    for shot in launches(3):
        shot.pop("spin")
        a = sim(**shot)
        assert type(a._raw) is _core.Flight
        assert values(a) == values(eager(method="rk4", step=1e-3, spin=1500.0, **shot))


def test_every_way_of_calling_gives_the_same_flight() -> None:
    # simulate() takes *args and **params (cheaper keyword matching) and shows the full signature.
    import inspect

    assert list(inspect.signature(spinflight.simulate).parameters) == ["preset", "output_step", "planes", "params"]
    shot = {"speed": 24.0, "angle": 9.0, "spin": 2100.0}
    reference = values(eager(**shot))
    for r in (spinflight.simulate(**shot), spinflight.simulate("paper", **shot),
              spinflight.simulate(preset="paper", **shot)):
        assert type(r._raw) is _core.Flight
        assert values(r) == reference
    bare = spinflight.simulate(None, **shot)
    assert type(bare._raw) is _core.Flight and bare.preset is None
    assert values(bare) == values(spinflight.simulate(None, planes=[], **shot))
    # The full path's keywords still reach it, with their results and errors.
    assert type(spinflight.simulate(output_step=0.05, **shot)._raw) is dict
    assert len(spinflight.simulate(planes=[10.0], **shot).crossings) == 1
    with pytest.raises(TypeError, match=r"simulate\(\) takes from 0 to 1 positional"):
        spinflight.simulate("paper", "paper")
    with pytest.raises(TypeError, match=r"simulate\(\) got multiple values for argument 'preset'"):
        spinflight.simulate("paper", preset="paper")
    with pytest.raises(ValueError, match="output_step"):
        spinflight.simulate(output_step=-1.0, **shot)


def test_the_core_flight_object() -> None:
    r = spinflight.simulate(speed=24.0, angle=9.0, spin=2100.0)
    flight = r._raw
    assert flight.landed is True
    assert flight.scenario.get("speed") == 24.0
    assert flight["steps"] == r.steps and flight["status"] == "landed"
    with pytest.raises(KeyError):
        flight["no such key"]
    with pytest.raises(KeyError):
        flight[3]
    with pytest.raises(TypeError, match="made by the core"):
        _core.Flight()
    del r, flight  # freed with the GIL held (numpy arrays made on access included)


def test_a_long_flight_lets_other_threads_run() -> None:
    # The thin path keeps the GIL for a flight's first steps only; a long flight gives it up, so
    # a Python thread waiting for it runs meanwhile. The thread gives the GIL up at every turn and
    # the switch interval is longer than the calls, so it runs only where a call lets it: never
    # during a C call that holds the GIL throughout (sum below), nor during short flights.
    import sys
    import threading
    import time

    def runs_during(call) -> int:
        count = [0]
        stop = threading.Event()

        def counter() -> None:
            while not stop.is_set():
                count[0] += 1
                time.sleep(0)

        interval = sys.getswitchinterval()
        sys.setswitchinterval(5.0)
        thread = threading.Thread(target=counter)
        try:
            thread.start()
            while count[0] == 0:
                time.sleep(0.001)
            before = count[0]
            call()
            return count[0] - before
        finally:
            stop.set()
            thread.join()
            sys.setswitchinterval(interval)

    assert runs_during(lambda: sum(range(2_000_000))) == 0  # the measurement can tell
    assert runs_during(lambda: [spinflight.simulate(speed=20.0) for _ in range(20)]) == 0
    long = []
    assert runs_during(lambda: long.append(spinflight.simulate(speed=20.0, angle=20.0, method="rk4",
                                                               step=4e-6))) > 0
    assert type(long[0]._raw) is _core.Flight and long[0].steps > 100_000


def test_events_are_the_dataclasses_they_were() -> None:
    # Events are put together without their frozen __init__ (seven object.__setattr__ calls): the
    # same objects as the dataclass constructor makes, field by field, equal, hashed, pickled and
    # replaced alike; cached values are computed once, as cached_property did.
    import dataclasses
    import pickle

    from spinflight.simulation import Event, NetCrossing, PlaneCrossing

    r = spinflight.simulate(speed=26.0, angle=10.0, spin=2800.0, planes=[5.0, 10.0])
    q = spinflight.simulate(speed=26.0, angle=10.0, spin=2800.0)
    raw = r._raw
    made = {
        "landing": Event(*raw["landing"]),
        "apex": Event(*raw["apex"]),
        "net": NetCrossing(*raw["net"], clearance=float(raw["net_clearance"])),
    }
    for name, want in made.items():
        for result in (r, q):
            got = getattr(result, name)
            assert type(got) is type(want) and got == want and hash(got) == hash(want)
            assert repr(got) == repr(want) and vars(got) == vars(want)
            assert dataclasses.astuple(got) == dataclasses.astuple(want)
            assert pickle.loads(pickle.dumps(got)) == want
            assert dataclasses.replace(got, t=1.0) == dataclasses.replace(want, t=1.0)
            with pytest.raises(dataclasses.FrozenInstanceError):
                got.x = 0.0
            assert getattr(result, name) is got  # cached
    crossings = [PlaneCrossing(*c[1:8], plane=int(c[0]), direction=int(c[8])) for c in raw["crossings"]]
    assert len(crossings) == 2 and r.crossings == crossings
    assert [vars(c) for c in r.crossings] == [vars(c) for c in crossings]
    assert r.landing.speed == math.sqrt(r.landing.vx**2 + r.landing.vy**2 + r.landing.vz**2)
    assert Event.from_core(raw["landing"]) == made["landing"] and Event.from_core(None) is None
    assert r.t is r.t and r.parameters is r.parameters  # computed once
