"""spinflight.simulate against an independent DOP853 solution (conftest fixture reference_flight).

Every located event (landing, apex, net crossing) must agree with the reference to 1e-9 m and
1e-9 s, for the paper's RK4 at h = 1 ms and for the default adaptive method at its default
tolerances. Also: the vacuum closed form, the samples, the coefficients along the flight and
the validity report.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from scipy.optimize import brentq

import spinflight

TOL = 1e-9  # m, s and m/s
DEG = math.pi / 180.0


def rpm_for_surface_speed(w: float, d: float) -> float:
    """omega = w / (d/2) rad/s, in rpm."""
    return w / (0.5 * d) * 60.0 / (2.0 * math.pi)


GH_RPM = rpm_for_surface_speed(20.0, 0.063)

# name -> keywords of spinflight.simulate (method and step are added per test).
SHOTS: dict[str, dict[str, Any]] = {
    "gander-hrebicek": dict(preset="gander-hrebicek", speed=25, angle=15, spin=GH_RPM),
    "paper-3200rpm": dict(preset="paper", speed=26, angle=10, spin=3200),
    "backspin": dict(preset="paper", speed=22, angle=12, spin=-2000),
    "no-spin-constant": dict(preset="paper", speed=26, angle=10, aero="constant", cd=0.508, cl=0.0, spin=0),
    "constant-magnus": dict(preset="paper", speed=24, angle=9, aero="constant", cd=0.55, cl=0.2, spin=1800),
    "sidespin": dict(preset="paper", speed=25, angle=9, spin=2500, spin_axis=(0.0, 0.0, 1.0)),
    "tilted-axis": dict(preset="paper", speed=25, angle=9, spin=2500, spin_axis=(0.3, 1.0, 0.5)),
    "wind-azimuth": dict(preset="paper", speed=24, angle=11, spin=1500, azimuth=8, wind=(-3.0, 2.0, 0.5)),
    "scaled-stepanek": dict(preset="paper", speed=27, angle=8, spin=2000, stepanek_k=22.053,
                            cd_scale=1.1, cl_scale=0.9),
    "vacuum": dict(preset="paper", speed=20, angle=30, spin=3200, density=0.0),
    "downward-no-apex": dict(preset="paper", speed=20, angle=-4, height=2.5, spin=1000),
}
METHODS = {"rk4": dict(method="rk4", step=0.001), "adaptive": dict(method="adaptive")}

def close(a: float, b: float, tol: float = TOL) -> bool:
    return abs(a - b) <= tol


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("shot", SHOTS)
def test_events_match_dop853(shot: str, method: str, reference_flight) -> None:
    kw = SHOTS[shot]
    r = spinflight.simulate(**kw, **METHODS[method])
    # The keywords reached the core unchanged.
    for key, value in kw.items():
        if key == "preset":
            continue
        if key in ("wind", "spin_axis"):
            assert [r.parameters[f"{key}_{c}"] for c in "xyz"] == list(value)
        else:
            assert r.parameters[key] == value, key
    assert r.method == method
    ref = reference_flight(r.parameters)

    t_land, y_land = ref.landing
    got = [r.landing.t, r.landing.x, r.landing.y, r.landing.z, r.landing.vx, r.landing.vy, r.landing.vz]
    want = [t_land, *y_land]
    diff = np.abs(np.subtract(got, want))
    assert diff.max() <= TOL, f"landing differs by {diff} (t, x, y, z, vx, vy, vz)"
    assert r.landing.speed == pytest.approx(np.linalg.norm(y_land[3:]), abs=TOL)

    if ref.apex is None:
        assert r.apex is None
    else:
        assert r.apex is not None
        t_apex, y_apex = ref.apex
        for what, a, b in (("t", r.apex.t, t_apex), ("x", r.apex.x, y_apex[0]),
                           ("y", r.apex.y, y_apex[1]), ("z", r.apex.z, y_apex[2])):
            assert close(a, b), f"apex {what}: {a!r} vs {b!r} ({abs(a - b):.2e})"

    if ref.net is None:
        assert r.net is None
    else:
        assert r.net is not None
        t_net, y_net = ref.net
        assert close(r.net.t, t_net), (r.net.t, t_net)
        assert close(r.net.x, y_net[0]) and close(r.net.y, y_net[1]) and close(r.net.z, y_net[2])
        assert close(r.net.clearance, y_net[2] - ref.net_top), (r.net.clearance, y_net[2] - ref.net_top)


def test_every_shot_has_the_events_it_should() -> None:
    """Guard against a vacuous comparison: the shots do reach apex and net where expected."""
    for name, kw in SHOTS.items():
        r = spinflight.simulate(**kw)
        # The downward shot has no apex and lands short of the net; every other one has both.
        assert (r.apex is None) == (name == "downward-no-apex"), name
        assert (r.net is None) == (name == "downward-no-apex"), name
    assert spinflight.simulate(**SHOTS["sidespin"]).landing.y > 0.1  # omega = +z curves to +y
    assert spinflight.simulate(**SHOTS["backspin"]).apex.z > spinflight.simulate(
        **{**SHOTS["backspin"], "spin": 2000}).apex.z


@pytest.mark.parametrize("method", METHODS)
def test_gander_hrebicek_example(method: str, reference_flight) -> None:
    """The textbook example, with its parameters stated here rather than read from the preset."""
    r = spinflight.simulate(preset="gander-hrebicek", speed=25, angle=15, spin=GH_RPM, **METHODS[method])
    p = dict(r.parameters)
    stated = dict(mass=0.05, diameter=0.063, density=1.29, gravity=9.81, stepanek_k=22.503,
                  height=1.0, contact="center", aero="stepanek", cd_scale=1.0, cl_scale=1.0,
                  wind_x=0.0, wind_y=0.0, wind_z=0.0, azimuth=0.0)
    assert {k: p[k] for k in stated} == stated
    ref = reference_flight({**p, **stated})
    assert r.landing.z == 0.0  # centre contact
    assert close(r.landing.x, ref.landing[1][0]) and close(r.landing.t, ref.landing[0])
    # omega = 20 / 0.0315 rad/s, about 6063 rpm
    assert r.validity.spin_rpm == pytest.approx(20 / 0.0315 * 60 / (2 * math.pi), rel=1e-12)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("contact", ["surface", "center"])
def test_vacuum_is_the_closed_form_parabola(method: str, contact: str) -> None:
    v0, angle, h, g, az = 20.0, 30.0, 1.2, 9.81, 20.0
    r = spinflight.simulate(preset="paper", speed=v0, angle=angle, height=h, spin=3200, density=0.0,
                            gravity=g, azimuth=az, contact=contact, **METHODS[method])
    ground = 0.063 / 2 if contact == "surface" else 0.0
    vh, vz = v0 * math.cos(angle * DEG), v0 * math.sin(angle * DEG)
    t_land = (vz + math.sqrt(vz * vz + 2 * g * (h - ground))) / g
    assert close(r.landing.t, t_land)
    assert close(r.landing.x, vh * math.cos(az * DEG) * t_land)
    assert close(r.landing.y, vh * math.sin(az * DEG) * t_land)
    assert close(r.landing.vz, vz - g * t_land)
    assert close(r.apex.t, vz / g) and close(r.apex.z, h + vz * vz / (2 * g))
    # The samples lie on the parabola too.
    t = r.t
    assert np.max(np.abs(r.z - (h + vz * t - 0.5 * g * t * t))) <= TOL
    assert np.max(np.abs(r.x - vh * math.cos(az * DEG) * t)) <= TOL
    # No air, no coefficients acting: still reported, and the ball keeps its horizontal speed.
    assert np.allclose(r.velocity[:, 0], vh * math.cos(az * DEG), atol=1e-12, rtol=0)


def test_no_spin_helper_is_the_papers_reference_ball() -> None:
    a = spinflight.simulate_no_spin(preset="paper", speed=26, angle=10, spin=3200, method="rk4")
    b = spinflight.simulate(**SHOTS["no-spin-constant"], method="rk4")
    assert a.parameters["aero"] == "constant" and a.parameters["cd"] == 0.508
    assert a.parameters["cl"] == 0.0 and a.parameters["spin"] == 0.0
    assert a.landing == b.landing
    assert np.all(a.drag_coefficient == 0.508) and np.all(a.lift_coefficient == 0.0)


# ---------------------------------------------------------------------------------------------
# Samples


@pytest.mark.parametrize("method", METHODS)
def test_samples_shapes_and_end_points(method: str) -> None:
    r = spinflight.simulate(**SHOTS["wind-azimuth"], **METHODS[method])
    n = r.t.shape[0]
    assert n == r.steps + 1  # the launch and one sample per step
    assert r.t.shape == (n,) and r.position.shape == (n, 3) and r.velocity.shape == (n, 3)
    assert r.drag_coefficient.shape == (n,) and r.lift_coefficient.shape == (n,)
    assert r.x.shape == r.y.shape == r.z.shape == (n,)
    assert np.all(np.diff(r.t) > 0)
    # First sample: the launch state.
    p = r.parameters
    el, az = p["angle"] * DEG, p["azimuth"] * DEG
    assert r.t[0] == 0.0
    assert np.array_equal(r.position[0], [0.0, 0.0, p["height"]])
    np.testing.assert_allclose(r.velocity[0], p["speed"] * np.array(
        [math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)]), rtol=0, atol=1e-14)
    # Last sample: exactly the located landing.
    assert r.t[-1] == r.landing.t
    assert np.array_equal(r.position[-1], r.landing.position)
    assert np.array_equal(r.velocity[-1], r.landing.velocity)
    assert np.all(r.z[:-1] > r.landing.z)
    if method == "rk4":
        # The fixed grid t_n = n h, then the located contact inside the last step.
        np.testing.assert_allclose(r.t[:-1], 0.001 * np.arange(n - 1), rtol=0, atol=1e-15)
        assert 0.0 < r.t[-1] - r.t[-2] <= 0.001


@pytest.mark.parametrize("method", METHODS)
def test_samples_follow_the_reference_solution(method: str, reference_flight) -> None:
    shot = "tilted-axis"
    r = spinflight.simulate(**SHOTS[shot], **METHODS[method])
    ref = reference_flight(r.parameters)
    y = ref.solution.sol(r.t[:-1]).T
    assert np.max(np.abs(r.position[:-1] - y[:, :3])) <= TOL
    assert np.max(np.abs(r.velocity[:-1] - y[:, 3:])) <= TOL


@pytest.mark.parametrize("method", METHODS)
def test_output_step_grid_follows_the_reference(method: str, reference_flight) -> None:
    """Uniform output samples come from the method's interpolant; they must stay on the flight."""
    shot = "paper-3200rpm"
    r = spinflight.simulate(**SHOTS[shot], **METHODS[method], output_step=0.01)
    n = r.t.shape[0]
    np.testing.assert_allclose(r.t[:-1], 0.01 * np.arange(n - 1), rtol=0, atol=1e-12)
    assert r.t[-1] == r.landing.t and 0.0 < r.t[-1] - r.t[-2] <= 0.01
    assert np.array_equal(r.position[-1], r.landing.position)
    ref = reference_flight(r.parameters)
    y = ref.solution.sol(r.t[:-1]).T
    err = max(np.max(np.abs(r.position[:-1] - y[:, :3])), np.max(np.abs(r.velocity[:-1] - y[:, 3:])))
    assert err <= TOL, f"dense samples differ from DOP853 by {err:.2e}"


@pytest.mark.parametrize("shot", ["gander-hrebicek", "wind-azimuth", "scaled-stepanek", "tilted-axis"])
def test_coefficients_along_the_flight_are_stepanek(shot: str, stepanek_formula) -> None:
    r = spinflight.simulate(**SHOTS[shot], method="rk4")
    p = r.parameters
    wind = np.array([p["wind_x"], p["wind_y"], p["wind_z"]])
    w = abs(p["spin"]) * 2 * math.pi / 60 * p["diameter"] / 2
    air_speed = np.linalg.norm(r.velocity - wind, axis=1)
    expected = np.array([stepanek_formula(v, w, p["stepanek_k"]) for v in air_speed])
    np.testing.assert_allclose(r.drag_coefficient, p["cd_scale"] * expected[:, 0], rtol=1e-13, atol=0)
    np.testing.assert_allclose(r.lift_coefficient, p["cl_scale"] * expected[:, 1], rtol=1e-13, atol=0)
    # And the exported spot formula is the same function.
    for v in air_speed[:: max(1, len(air_speed) // 7)]:
        cd, cl = spinflight.stepanek(v, w, p["stepanek_k"])
        assert (cd, cl) == pytest.approx(stepanek_formula(v, w, p["stepanek_k"]), rel=1e-14)


def test_stepanek_without_spin_is_the_no_spin_ball() -> None:
    assert spinflight.stepanek(25.0, 0.0) == (0.508, 0.0)
    r = spinflight.simulate(preset="paper", speed=26, angle=10, spin=0.0, method="rk4")
    assert np.all(r.drag_coefficient == 0.508) and np.all(r.lift_coefficient == 0.0)


# ---------------------------------------------------------------------------------------------
# Validity report


def _speed_crossing(ref: Any, wind: np.ndarray, level: float, t_end: float) -> float:
    """Time at which the reference air speed |v - w| crosses ``level`` (one crossing in [0, t_end])."""

    def f(t: float) -> float:
        return float(np.linalg.norm(ref.solution.sol(t)[3:] - wind)) - level

    return brentq(f, 0.0, t_end, xtol=1e-14)


@pytest.mark.parametrize("method", METHODS)
def test_validity_gander_hrebicek_spin_is_out_of_range_throughout(method: str, reference_flight) -> None:
    r = spinflight.simulate(**SHOTS["gander-hrebicek"], **METHODS[method])
    v = r.validity
    assert v.bounded and not v.in_range and not v.spin_in_range
    assert v.spin_rpm == pytest.approx(GH_RPM, rel=1e-12)
    assert v.spin_range == pytest.approx((800.0, 3250.0)) and v.speed_range == pytest.approx((13.6, 28.0))
    assert v.first_exit == 0.0
    assert v.time_outside == pytest.approx(r.landing.t, abs=1e-12)
    ref = reference_flight(r.parameters)
    ts = np.linspace(0.0, ref.landing[0], 4001)
    speeds = np.linalg.norm(ref.solution.sol(ts)[3:], axis=0)
    assert v.speed_max == pytest.approx(speeds.max(), abs=1e-9)
    # The core sees the speed at its step ends only: its minimum is at most a step's change above.
    assert speeds.min() - 1e-6 <= v.speed_min <= speeds.min() + 0.05
    assert "6063 rpm" in v.describe()


@pytest.mark.parametrize("method", METHODS)
def test_validity_fast_shot_leaves_the_speed_range(method: str, reference_flight) -> None:
    """30 m/s at 3200 rpm: above 28 m/s from launch until drag brings it under."""
    kw = dict(preset="paper", speed=30, angle=6, spin=3200)
    r = spinflight.simulate(**kw, **METHODS[method])
    v = r.validity
    assert v.bounded and v.spin_in_range and not v.in_range
    assert v.first_exit == 0.0
    assert v.speed_max == pytest.approx(30.0, abs=1e-12)
    ref = reference_flight(r.parameters)
    t_cross = _speed_crossing(ref, np.zeros(3), 28.0, ref.landing[0])
    assert ref.landing[1][3:].dot(ref.landing[1][3:]) > 13.6**2  # no second exit at the low end
    assert 0.05 < t_cross < r.landing.t
    # The time outside is counted per step, to within the step around the crossing.
    h = np.max(np.diff(r.t))
    assert abs(v.time_outside - t_cross) <= h, (v.time_outside, t_cross, h)
    assert v.time_outside > 0.0
    assert "outside the Stepanek fit range" in v.describe()


def test_validity_in_range_shot() -> None:
    r = spinflight.simulate(preset="paper", speed=26, angle=10, spin=3200, method="rk4")
    v = r.validity
    assert v.bounded and v.in_range and v.spin_in_range
    assert v.time_outside == 0.0 and math.isnan(v.first_exit)
    assert 13.6 <= v.speed_min <= v.speed_max <= 28.0
    assert v.speed_max == pytest.approx(26.0, abs=1e-12)
    assert v.speed_min == pytest.approx(float(np.min(r.speed)), abs=1e-12)


def test_validity_constant_model_has_no_range() -> None:
    r = spinflight.simulate(preset="paper", speed=35, angle=10, aero="constant", cd=0.5, cl=0.1, spin=6000)
    v = r.validity
    assert not v.bounded
    assert v.in_range and v.time_outside == 0.0
    assert v.speed_range is None and v.spin_range is None
    d = v.to_dict()
    assert d["speed_range"] is None and d["spin_range"] is None


@pytest.mark.parametrize("preset", [3, 2.5, ["paper"], b"paper"])
def test_a_preset_that_is_not_a_name_is_refused_in_words(preset) -> None:
    names = ", ".join(spinflight.presets())
    for call in (lambda: spinflight.simulate(preset, speed=20.0), lambda: spinflight.Simulator(preset),
                 lambda: spinflight.simulate_batch(preset, speed=[20.0, 21.0])):
        with pytest.raises(ValueError, match="preset = .* is not allowed") as e:
            call()
        assert names in str(e.value) and "bundle file" in str(e.value)
