"""Crossings of user planes (DESIGN.md section 3: 'crossing of a vertical plane: the net, any user
plane'), against scipy DOP853 events on the same equations written out here."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import spinflight

M, D, RHO, G, K = 0.0567, 0.063, 1.225, 9.81, 22.503


def reference_crossing(speed: float, angle: float, rpm: float, plane_x: float) -> tuple[float, float]:
    """(t, z) where a 2D topspin/backspin flight crosses x = plane_x (Gander & Hrebicek system)."""
    k = RHO * math.pi * D * D / (8 * M)
    w = abs(rpm) * 2 * math.pi / 60 * D / 2
    eta = math.copysign(1.0, rpm)

    def f(t: float, y: np.ndarray) -> list[float]:
        vx, vz = y[2], y[3]
        v = math.hypot(vx, vz)
        r = v / w
        cd = 0.508 + (K + 4.196 * r**2.5) ** -0.4
        cl = 1 / (2.022 + 0.981 * r)
        return [vx, vz, -cd * k * v * vx + eta * cl * k * v * vz, -G - cd * k * v * vz - eta * cl * k * v * vx]

    def crossing(t: float, y: np.ndarray) -> float:
        return y[0] - plane_x

    crossing.terminal = True  # type: ignore[attr-defined]
    a = math.radians(angle)
    sol = solve_ivp(f, (0, 5), [0, 1.0, speed * math.cos(a), speed * math.sin(a)], method="DOP853",
                    rtol=1e-12, atol=1e-12, events=crossing)
    return float(sol.t_events[0][0]), float(sol.y_events[0][0][1])


@pytest.mark.parametrize("method", ["rk4", "adaptive", "dopri5"])
@pytest.mark.parametrize("shot", [(26, 10, 3200, 6.4), (22, 14, -1500, 18.285)])
def test_vertical_plane_crossing_matches_reference(method: str, shot: tuple[float, ...]) -> None:
    speed, angle, rpm, x = shot
    t_ref, z_ref = reference_crossing(speed, angle, rpm, x)
    extra = {"rtol": 1e-12, "atol": 1e-12} if method == "dopri5" else {}
    r = spinflight.simulate(speed=speed, angle=angle, spin=rpm, method=method, planes=[x], **extra)
    (c,) = r.crossings
    assert c.plane == 0 and c.direction == 1
    assert abs(c.x - x) < 1e-12
    assert abs(c.t - t_ref) < 1e-9
    assert abs(c.z - z_ref) < 1e-9


def test_planes_given_as_point_and_normal_and_every_crossing_kept() -> None:
    # A horizontal plane at 1.5 m: crossed on the way up and on the way down, in time order.
    r = spinflight.simulate(speed=26, angle=10, spin=3200, planes=[((0, 0, 1.5), (0, 0, 1))])
    assert [c.direction for c in r.crossings] == [1, -1]
    assert r.crossings[0].t < r.apex.t < r.crossings[1].t
    assert all(abs(c.z - 1.5) < 1e-12 for c in r.crossings)
    assert "crossings" in r.to_dict()


@pytest.mark.parametrize(
    "planes", [["x"], [((0, 0, 0), (0, 0, 0))], [((0, 0), (1, 0, 0))], [((0, 0, math.nan), (1, 0, 0))]]
)
def test_bad_planes_are_rejected(planes: list) -> None:
    with pytest.raises(ValueError, match="plane"):
        spinflight.simulate(planes=planes)


def test_cli_plane_option(capsys: pytest.CaptureFixture[str]) -> None:
    import json

    from spinflight.cli import main

    assert main(["simulate", "--plane-x", "6.4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["crossings"]) == 1 and abs(out["crossings"][0]["x"] - 6.4) < 1e-12
