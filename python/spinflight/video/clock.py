"""Frames the camera dropped without leaving a copy: found from the flight itself.

A phone that cannot keep up (low light, a full buffer, a slow card) skips a frame; when the
times are then counted as frame index / frame rate (``--fps``, or a container that stores an
even rate), every frame after the gap is dated one interval too early. A thrown ball is
smooth: over a flight its pixel path is a low polynomial in time (a parabola bent a little by
drag), so a dropped frame shows as a step of one frame interval of motion in a fit of it. The
steps are searched as a shift of the times of all frames from one chained centre on: each
candidate break and whole number of frames is fitted, the best kept when it explains far more
than the noise; its shift is then refined freely, so that a jump that is not a whole number of
frames (an uneven clock read as an even one) is told apart and reported instead of corrected.

The fit is robust (a truncated square loss, refitted on the points it keeps), because the
chained centres still hold the ball in the hand and a few wrong ones at this point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Degree of the polynomial in time a flight follows within the noise (a parabola and drag).
DEGREE = 3
#: Whole frames a single gap may hide.
MAX_DROP = 4
#: An explained square residual this many noise variances above the best no-jump fit is a jump.
JUMP_SIGNIFICANCE = 60.0
#: A refined shift this close (in frames) to a whole number is that many dropped frames.
WHOLE = 0.2
#: Points needed on each side of a break.
SIDE = 4


@dataclass(frozen=True)
class ClockJump:
    """A jump of the clock before chained centre ``at`` (all later times shift by ``shift`` s):
    ``frames`` the whole frames dropped (0 when the shift is not near a whole number of
    frames), ``explained`` the square residual it removes in noise variances, ``rms_before``
    and ``rms_after`` the robust fit's rms (px) without and with it."""

    at: int
    shift: float
    frames: int
    explained: float
    rms_before: float
    rms_after: float


def _fit(t: np.ndarray, p: np.ndarray, cap: float) -> tuple[float, np.ndarray]:
    """Truncated square loss of a polynomial in t through p (n, 2), refitted twice on the points
    within ``cap`` px; returns (loss, inlier mask)."""
    tt = (t - t.mean()) / max(float(np.ptp(t)), 1e-9)
    a = np.vander(tt, DEGREE + 1)
    use = np.ones(len(t), dtype=bool)
    loss, inside = math.inf, use
    for _ in range(3):
        if use.sum() < DEGREE + 3:
            break
        coef, *_ = np.linalg.lstsq(a[use], p[use], rcond=None)
        r2 = np.sum((p - a @ coef) ** 2, axis=1)
        loss = float(np.sum(np.minimum(r2, cap * cap)))
        inside = r2 < cap * cap
        if np.array_equal(inside, use):
            break
        use = inside
    return loss, inside


def find_jumps(t: np.ndarray, pixel: np.ndarray, interval: float, noise: float,
               max_jumps: int = 3) -> list[ClockJump]:
    """Clock jumps in a track: times ``t`` (s), centres ``pixel`` (n, 2) px, frame ``interval``
    (s), the centres' ``noise`` (px, one coordinate's robust scatter). Greedy: the most
    significant jump is taken, the times shifted, and the rest searched again."""
    t = np.asarray(t, dtype=float).copy()
    p = np.asarray(pixel, dtype=float)
    n = len(t)
    out: list[ClockJump] = []
    if n < 2 * SIDE + DEGREE or not (interval > 0 and math.isfinite(noise)):
        return out
    sigma = max(noise, 0.05)
    cap = max(6.0 * sigma, 1.5)
    for _ in range(max_jumps):
        base, inside = _fit(t, p, cap)
        best = (base, -1, 0.0)
        for _, j, k in _screen(t, p, np.ones(n, dtype=bool), interval)[:8]:
            loss, _ = _fit(t + k * interval * (np.arange(n) >= j), p, cap)
            if loss < best[0]:
                best = (loss, j, float(k))
        loss, j, k = best
        explained = (base - loss) / (sigma * sigma)
        if j < 0 or explained < JUMP_SIGNIFICANCE:
            break
        step = np.zeros(n)
        step[j:] = 1.0
        # The shift refined freely (golden section on [k - 1, k + 1] frames, not below 0).
        lo, hi = max(k - 1.0, 0.02), k + 1.0
        ratio = 0.5 * (math.sqrt(5.0) - 1.0)
        a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
        fa, fb = _fit(t + a * interval * step, p, cap)[0], _fit(t + b * interval * step, p, cap)[0]
        for _ in range(30):
            if fa < fb:
                hi, b, fb = b, a, fa
                a = hi - ratio * (hi - lo)
                fa = _fit(t + a * interval * step, p, cap)[0]
            else:
                lo, a, fa = a, b, fb
                b = lo + ratio * (hi - lo)
                fb = _fit(t + b * interval * step, p, cap)[0]
        shift = 0.5 * (lo + hi)
        whole = int(round(shift)) if abs(shift - round(shift)) <= WHOLE and round(shift) >= 1 else 0
        used = shift if whole == 0 else float(whole)
        after, inside_after = _fit(t + used * interval * step, p, cap)
        n_in, n_after = max(int(inside.sum()), 1), max(int(inside_after.sum()), 1)
        out.append(ClockJump(at=j, shift=used * interval, frames=whole, explained=float(explained),
                             rms_before=math.sqrt(base / n_in), rms_after=math.sqrt(after / n_after)))
        if whole == 0:
            break  # not a dropped frame: the clock itself is uneven, which shifting cannot mend
        t = t + used * interval * step
    # A flight the polynomial follows only roughly (strong drag, a bounce in the track) leaves
    # residuals that a step reduces without explaining them: then no jump is claimed.
    if out and out[-1].rms_after > 3.0 * sigma * math.sqrt(2.0):
        return []
    return out


def _screen(t: np.ndarray, p: np.ndarray, inside: np.ndarray, interval: float) -> list[tuple[float, int, float]]:
    """Every break j and shift k (frames), fitted at once by plain least squares on the points
    ``inside`` (normal equations, batched); the best first."""
    n = len(t)
    js = np.arange(SIDE, n - SIDE + 1)
    ks = np.arange(1, 2 * MAX_DROP + 1) / 2.0  # halves too: a jump of a fraction of a frame is found, then refined
    shift = (np.arange(n)[None, None, :] >= js[:, None, None]) * ks[None, :, None] * interval
    tt = t[None, None, :] + shift
    tt = (tt - t.mean()) / max(float(np.ptp(t)), 1e-9)
    a = tt[..., None] ** np.arange(DEGREE, -1, -1)  # (J, K, n, DEGREE + 1)
    w = inside.astype(float)[None, None, :, None]
    ata = np.einsum("jkni,jknl->jkil", a * w, a)
    atp = np.einsum("jkni,nc->jkic", a * w, p)
    try:
        coef = np.linalg.solve(ata, atp)
    except np.linalg.LinAlgError:
        return []
    r = p[None, None] - np.einsum("jkni,jkic->jknc", a, coef)
    loss = np.sum(w[..., 0] * np.sum(r * r, axis=-1), axis=-1)
    order = np.argsort(loss, axis=None)
    return [(float(loss.flat[o]), int(js[o // len(ks)]), float(ks[o % len(ks)])) for o in order]
