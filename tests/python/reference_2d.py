"""An independent reference for tests: the paper's 2D system (Gander & Hrebicek) for the `paper`
ball, written out from the formulas and solved by scipy DOP853 at rtol = atol = 1e-12.

    vx' = -C_D k v vx + eta C_L k v vz,   vz' = -g - C_D k v vz - eta C_L k v vx
with Stepanek C_D, C_L at w = |omega| d / 2, which decays as exp(-decay t) when decay > 0.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy.integrate import solve_ivp

M, D, RHO, G, K = 0.0567, 0.063, 1.225, 9.81, 22.503


def solve(speed: float, angle: float, rpm: float, event: Callable[[float, np.ndarray], float],
          decay: float = 0.0, direction: float = 0.0) -> tuple[float, np.ndarray]:
    """(t, state (x, z, vx, vz)) at the first zero of the terminal ``event`` (launch at 1 m)."""
    k = RHO * math.pi * D * D / (8 * M)
    w0 = abs(rpm) * 2 * math.pi / 60 * D / 2
    eta = math.copysign(1.0, rpm)

    def f(t: float, y: np.ndarray) -> list[float]:
        vx, vz = y[2], y[3]
        v = math.hypot(vx, vz)
        r = v / (w0 * math.exp(-decay * t))
        cd = 0.508 + (K + 4.196 * r**2.5) ** -0.4
        cl = 1 / (2.022 + 0.981 * r)
        return [vx, vz, -cd * k * v * vx + eta * cl * k * v * vz, -G - cd * k * v * vz - eta * cl * k * v * vx]

    def g(t: float, y: np.ndarray) -> float:
        return event(t, y)

    g.terminal = True  # type: ignore[attr-defined]
    g.direction = direction  # type: ignore[attr-defined]
    a = math.radians(angle)
    sol = solve_ivp(f, (0, 10), [0, 1.0, speed * math.cos(a), speed * math.sin(a)], method="DOP853",
                    rtol=1e-12, atol=1e-12, events=g)
    return float(sol.t_events[0][0]), sol.y_events[0][0]
