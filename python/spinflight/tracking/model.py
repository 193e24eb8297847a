"""The model at given times: positions and velocities of many flights, through the C++ core.

Everything in :mod:`spinflight.tracking` that needs the model at the measured times calls
:func:`model_states`: one ``simulate_batch(..., sample_times=...)`` call for all rows, read from
the integrator's own interpolant.

Times before launch or after ground contact are extrapolated by the cubic Hermite through the
first (last) two states, so residuals stay smooth while a fit explores; ``extrapolated`` marks
them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..simulation import NoLandingError, simulate_batch

#: Time (s) of the second state sampled after launch, for extrapolating to times before it.
LEAD_STEP = 0.005


@dataclass(frozen=True)
class ModelStates:
    """Model states at the requested times, one row per parameter row.

    ``states[r, i] = (x, z, vx, vz)`` at time ``times[i]`` (s after launch) for row ``r``;
    ``landing_t[r]`` is the located ground contact; ``extrapolated[r, i]`` is true before launch
    or after landing.
    """

    times: np.ndarray
    states: np.ndarray  # (rows, len(times), 4)
    landing_t: np.ndarray
    extrapolated: np.ndarray

    @property
    def x(self) -> np.ndarray:
        return self.states[..., 0]

    @property
    def z(self) -> np.ndarray:
        return self.states[..., 1]


def _hermite(
    ta: np.ndarray, tb: np.ndarray, pa: np.ndarray, pb: np.ndarray, va: np.ndarray, vb: np.ndarray, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Cubic Hermite through (ta, pa, va) and (tb, pb, vb), value and slope at t (any t)."""
    h = (tb - ta)[:, None]
    s = (t - ta)[:, None] / h
    s2, s3 = s * s, s * s * s
    p = (2 * s3 - 3 * s2 + 1) * pa + (s3 - 2 * s2 + s) * h * va + (-2 * s3 + 3 * s2) * pb + (s3 - s2) * h * vb
    dp = ((6 * s2 - 6 * s) * pa + (3 * s2 - 4 * s + 1) * h * va + (-6 * s2 + 6 * s) * pb + (3 * s2 - 2 * s) * h * vb) / h
    return p, dp


def _read_grid(t: np.ndarray, pos: np.ndarray, vel: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(x, z, vx, vz) at ``times`` from samples (t, position (n,2), velocity (n,2)) of one flight."""
    idx = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 2)
    p, dp = _hermite(t[idx], t[idx + 1], pos[idx], pos[idx + 1], vel[idx], vel[idx + 1], times)
    return np.concatenate([p, dp], axis=1)


def model_states(times: np.ndarray, preset: str | None = "paper", **params: Any) -> ModelStates:
    """The model's (x, z, vx, vz) at ``times`` (s after launch) for each row of ``params``.

    ``params`` are :func:`spinflight.simulate` keywords; numeric ones may be arrays of one length
    (one flight per row), as in :func:`spinflight.simulate_batch`; vectors (``wind``,
    ``spin_axis``) apply to every row. The flight stays in the
    launch plane (azimuth 0, no lateral wind) for the (x, z) reading to be the whole story.
    Raises ``ValueError`` for bad parameters and :class:`spinflight.NoLandingError` when a
    flight does not come down.
    """
    times = np.asarray(times, dtype=float)
    if times.ndim != 1:
        raise ValueError(f"times must be a 1-D array, got shape {times.shape}")
    lead = np.array([0.0, LEAD_STEP])
    inside = np.unique(np.concatenate([lead, times[times >= 0.0]]))
    batch = simulate_batch(preset, sample_times=inside, progress=False, **params)
    if batch.errors:
        row, msg = next(iter(batch.errors.items()))
        raise ValueError(f"row {row}: {msg}")
    if not np.all(batch.landed):
        row = int(np.flatnonzero(~batch.landed)[0])
        raise NoLandingError(f"row {row}: the flight did not land ({batch.status_name(row)})")
    n = len(batch)
    samples = np.asarray(batch.samples)[..., [0, 2, 3, 5]]  # x, z, vx, vz
    landing_t = np.asarray(batch.landing.t, dtype=float)
    land = np.stack([batch.landing.x, batch.landing.z, batch.landing.vx, batch.landing.vz], axis=1)
    out = np.empty((n, times.size, 4))
    pos_in = np.searchsorted(inside, times)
    for r in range(n):
        valid = np.isfinite(samples[r, :, 0])
        t_r = np.concatenate([inside[valid], [landing_t[r]]])
        s_r = np.concatenate([samples[r, valid], land[r][None, :]])
        if t_r[-1] <= t_r[-2]:  # a sample exactly at the landing time
            t_r, s_r = t_r[:-1], s_r[:-1]
        ok = (times >= 0.0) & (times <= landing_t[r])
        out[r, ok] = samples[r, pos_in[ok]]
        out[r, ~ok] = _read_grid(t_r, s_r[:, :2], s_r[:, 2:], times[~ok])
    extrapolated = (times[None, :] < 0.0) | (times[None, :] > landing_t[:, None])
    return ModelStates(times, out, landing_t, extrapolated)
