"""Launch state from a tracked flight: time, position, speed and angle at the first point.

Two estimates:

- ``paper``: Ignatyev (2026) takes the launch speed and angle from "the arithmetic mean of the
  derivatives over the first four coordinate points": the mean of the three finite-difference
  velocities between points 1-2, 2-3 and 3-4. Height and position are the first point's.
- ``fit`` (default): a cubic in time fitted by least squares to x(t) and z(t) over the first
  0.3 s (at least 8 points); position and velocity are its value and slope at the first time,
  with standard errors from the fit's covariance scaled by the residual variance. With 5 mm
  digitising noise at 240 fps this gives the angle to about 0.15 deg (four points: about 2 deg);
  a cubic keeps the bias from the changing drag below 0.01 deg over that window, where a
  quadratic would be biased by 0.09 deg.

The model launches at x = 0, z = height, moving towards +x. A flight tracked moving towards -x
has ``direction = -1``; :meth:`InitialState.to_model_frame` maps data to the model's frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .readers import TrackedFlight

METHODS = ("fit", "paper")


@dataclass(frozen=True)
class InitialState:
    """Launch state in the model's frame (speed m/s, angle deg above horizontal, height m).

    ``t0`` (s) and ``x0`` (m) are the launch time and horizontal position on the data's clock and
    axis; ``direction`` is +1 when the ball moves towards +x in the data, -1 otherwise.
    ``stderr`` holds standard errors by name (NaN when the method gives none).
    """

    t0: float
    x0: float
    height: float
    vx: float
    vz: float
    direction: int
    method: str
    n_points: int
    stderr: dict[str, float] = field(default_factory=dict)

    @property
    def speed(self) -> float:
        return math.hypot(self.vx, self.vz)

    @property
    def angle(self) -> float:
        return math.degrees(math.atan2(self.vz, self.vx))

    def to_model_frame(self, flight: TrackedFlight) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(time after launch, x from the launch point along the flight, z) of every point."""
        return flight.t - self.t0, self.direction * (flight.x - self.x0), flight.z.copy()

    def to_dict(self) -> dict[str, object]:
        return {
            "t0": self.t0,
            "speed": self.speed,
            "angle": self.angle,
            "height": self.height,
            "x0": self.x0,
            "direction": self.direction,
            "method": self.method,
            "n_points": self.n_points,
            "stderr": dict(self.stderr),
        }


def _speed_angle_errors(vx: float, vz: float, cov: np.ndarray) -> tuple[float, float]:
    """Standard errors of speed and angle (deg) from the covariance of (vx, vz)."""
    speed = math.hypot(vx, vz)
    if speed == 0.0:
        return math.nan, math.nan
    gs = np.array([vx, vz]) / speed
    ga = np.array([-vz, vx]) / speed**2
    return math.sqrt(max(gs @ cov @ gs, 0.0)), math.degrees(math.sqrt(max(ga @ cov @ ga, 0.0)))


def paper_initial_state(flight: TrackedFlight, n_points: int = 4) -> InitialState:
    """The paper's estimate: mean finite-difference velocity over the first ``n_points`` points.

    Standard errors are the scatter of the ``n_points - 1`` differences about their mean
    (sample standard deviation / sqrt(count)); they say how noisy the estimate is, not its bias.
    """
    if n_points < 2:
        raise ValueError(f"n_points = {n_points} is not allowed: the paper's estimate needs at least 2 points")
    if len(flight) < n_points:
        raise ValueError(f"{flight.source}: {len(flight)} points, fewer than the n_points = {n_points} the estimate needs")
    t, x, z = flight.t[:n_points], flight.x[:n_points], flight.z[:n_points]
    dt = np.diff(t)
    vx_k, vz_k = np.diff(x) / dt, np.diff(z) / dt
    vx, vz = float(vx_k.mean()), float(vz_k.mean())
    direction = 1 if vx >= 0 else -1
    vx_k = direction * vx_k
    k = len(dt)
    if k > 1:
        cov = np.cov(np.vstack([vx_k, vz_k])) / k
        s_speed, s_angle = _speed_angle_errors(direction * vx, vz, cov)
        stderr = {"vx": math.sqrt(cov[0, 0]), "vz": math.sqrt(cov[1, 1]), "speed": s_speed, "angle": s_angle}
    else:
        stderr = {"vx": math.nan, "vz": math.nan, "speed": math.nan, "angle": math.nan}
    stderr.update({"height": math.nan, "x0": math.nan})
    return InitialState(
        t0=float(t[0]), x0=float(x[0]), height=float(z[0]), vx=direction * vx, vz=vz,
        direction=direction, method="paper", n_points=n_points, stderr=stderr,
    )


def _polyfit(tau: np.ndarray, y: np.ndarray, degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients c0.. (ascending powers of tau) and their covariance s^2 (A^T A)^-1."""
    a = np.vander(tau, degree + 1, increasing=True)
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    dof = len(tau) - (degree + 1)
    resid = y - a @ coef
    s2 = float(resid @ resid) / dof if dof > 0 else math.nan
    cov = s2 * np.linalg.inv(a.T @ a)
    return coef, cov


def fit_initial_state(
    flight: TrackedFlight, window: float = 0.3, min_points: int = 8, degree: int = 3
) -> InitialState:
    """Polynomial estimate over the first ``window`` seconds (at least ``min_points`` points).

    The default cubic over 0.3 s follows the slowly changing deceleration; the standard errors
    come from the fit's covariance with the residual variance.
    """
    if degree < 1:
        raise ValueError(f"degree = {degree} is not allowed: degree must be >= 1")
    if not (math.isfinite(window) and window > 0):
        raise ValueError(f"window = {window!r} s is not allowed: it must be > 0")
    need = max(min_points, degree + 2)
    n = int(np.count_nonzero(flight.t - flight.t[0] <= window))
    n = min(max(n, need), len(flight))
    if n < degree + 1:
        raise ValueError(f"{flight.source}: {len(flight)} points, too few for a degree-{degree} fit")
    t0 = float(flight.t[0])
    tau = flight.t[:n] - t0
    cx, covx = _polyfit(tau, flight.x[:n], degree)
    cz, covz = _polyfit(tau, flight.z[:n], degree)
    direction = 1 if cx[1] >= 0 else -1
    vx, vz = direction * float(cx[1]), float(cz[1])
    cov_v = np.diag([covx[1, 1], covz[1, 1]])
    s_speed, s_angle = _speed_angle_errors(vx, vz, cov_v)
    stderr = {
        "vx": math.sqrt(covx[1, 1]), "vz": math.sqrt(covz[1, 1]), "speed": s_speed, "angle": s_angle,
        "height": math.sqrt(covz[0, 0]), "x0": math.sqrt(covx[0, 0]),
    }
    return InitialState(
        t0=t0, x0=float(cx[0]), height=float(cz[0]), vx=vx, vz=vz, direction=direction,
        method="fit", n_points=n, stderr=stderr,
    )


def initial_state(flight: TrackedFlight, method: str = "fit", **options: float) -> InitialState:
    """The launch state by ``method``: ``"fit"`` (default, cubic over 0.3 s) or ``"paper"`` (four points)."""
    if method == "fit":
        return fit_initial_state(flight, **options)  # type: ignore[arg-type]
    if method == "paper":
        return paper_initial_state(flight, **options)  # type: ignore[arg-type]
    raise ValueError(f"initial-state method = {method!r} is not allowed: use one of {', '.join(METHODS)}")
