"""Spin decay, omega(t) = omega0 exp(-spin_decay t): flights against scipy DOP853 on the same
equations (tests/python/reference_2d.py), and the validity report when the spin decays out of the fitted range."""

from __future__ import annotations

import math

import pytest

import spinflight
from reference_2d import D, solve


def reference_landing(speed: float, angle: float, rpm: float, decay: float) -> tuple[float, float]:
    """(t, x) of ground contact (surface contact) for a flight whose spin decays."""
    t, y = solve(speed, angle, rpm, lambda t, y: y[1] - D / 2, decay=decay, direction=-1)
    return t, float(y[0])


@pytest.mark.parametrize("method", ["rk4", "adaptive", "dopri5"])
@pytest.mark.parametrize("shot", [(26, 10, 3200, 0.5), (22, 15, -2000, 1.5), (25, 8, 2500, 0.0)])
def test_decaying_spin_matches_reference(method: str, shot: tuple[float, ...]) -> None:
    speed, angle, rpm, decay = shot
    t_ref, x_ref = reference_landing(speed, angle, rpm, decay)
    extra = {"rtol": 1e-12, "atol": 1e-12} if method == "dopri5" else {}
    r = spinflight.simulate(speed=speed, angle=angle, spin=rpm, spin_decay=decay, method=method, **extra)
    assert abs(r.landing.t - t_ref) < 1e-9
    assert abs(r.landing.x - x_ref) < 1e-9


def test_decay_changes_the_flight_in_the_expected_direction() -> None:
    # Less topspin later in the flight: less downward Magnus force, a longer shot.
    still = spinflight.simulate(speed=26, angle=10, spin=3200)
    decaying = spinflight.simulate(speed=26, angle=10, spin=3200, spin_decay=1.0)
    assert decaying.landing.x > still.landing.x


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_validity_reports_when_the_spin_decays_below_the_fit(method: str) -> None:
    # 900 rpm decaying at 0.5/s reaches 800 rpm at ln(900/800)/0.5 s; the speed stays inside
    # 13.6..28 m/s throughout, so everything after that instant is outside the fit.
    r = spinflight.simulate(speed=25, angle=8, spin=900, spin_decay=0.5, method=method)
    t_exit = math.log(900 / 800) / 0.5
    assert 13.6 < r.validity.speed_min and r.validity.speed_max <= 28
    assert not r.validity.in_range and not r.validity.spin_in_range
    assert abs(r.validity.first_exit - t_exit) < 1e-12
    assert abs(r.validity.time_outside - (r.landing.t - t_exit)) < 1e-12


def test_negative_decay_is_rejected() -> None:
    with pytest.raises(ValueError, match="spin_decay"):
        spinflight.simulate(spin_decay=-0.1)
