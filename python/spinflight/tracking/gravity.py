"""Which way is down in a tracked flight: the data's own acceleration against the chosen up axis.

A file read with the wrong up axis (a y-up motion-capture take read as z up, a camera frame
whose y points down, a Tracker project whose axes were turned by 90 degrees) gives a flight that
no model can follow, and fits that say nothing about the ball. The check here finds such a
choice from the marks alone and refuses it with the axis that fits.

Short windows of the track (at least 7 points and 0.1 s) each give a velocity v and an
acceleration a from a quadratic fit. In free flight a = g + drag + lift with drag along -v and
lift across v, so the part of a across v, a_perp, is gravity's part across v plus lift. Each
candidate up axis u (plus or minus each axis of the data) predicts gravity's part across v as
that of -g u; the candidate with the smallest difference explains the window best. The chosen
axis is refused only when, in at least two windows and two thirds of those in free flight, it
misses by more than 0.4 g and by more than three times the best candidate, always the same
one. Windows that are not free flight (``|a| < 0.3 g``: a ball rolling or at rest) are left out;
drag is along v and so cannot make a wrong axis look right, and lift (which would need to exceed
gravity for a whole flight) rarely can.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

G = 9.81
#: A window: at least this many points and this long (s).
WINDOW_POINTS = 7
WINDOW_SECONDS = 0.1
#: Windows with less acceleration than this (in g) are not free flight.
FREE_FLIGHT_MIN = 0.3
#: The chosen axis is refused when it misses by more than this (in g) ...
MISS_MIN = 0.4
#: ... and by more than this many times the best candidate ...
MISS_RATIO = 3.0
#: ... in at least this fraction of the free-flight windows.
MISS_FRACTION = 2.0 / 3.0


@dataclass(frozen=True)
class GravityCheck:
    """The outcome: ``best`` is the level-frame index and sign of the up axis the data show
    (None when they show nothing clear), ``acceleration`` the median window acceleration in
    the level frame (m/s^2), ``windows`` how many free-flight windows were used."""

    best: tuple[int, int] | None
    acceleration: np.ndarray
    windows: int
    contradicts: bool
    #: Median size of the acceleration across the path (m/s^2) over the free-flight windows:
    #: gravity's part across v plus lift, a few g at most for a ball in metres; a hundred or a
    #: thousand times that when the lengths are centimetres or millimetres read as metres.
    across: float = math.nan


def _windows(t: np.ndarray, n: int) -> list[slice]:
    if n < 2 * WINDOW_POINTS:
        return []
    dt = float(np.median(np.diff(t)))
    size = max(WINDOW_POINTS, int(math.ceil(WINDOW_SECONDS / dt)) if dt > 0 else WINDOW_POINTS)
    return [slice(k, k + size) for k in range(0, n - size + 1, size)]


def check_gravity(t: np.ndarray, positions: np.ndarray) -> GravityCheck:
    """Check a track (times ``t``, ``positions`` (n, d) in the level frame with the last axis
    up, metres) against gravity along -up."""
    t = np.asarray(t, dtype=float)
    p = np.asarray(positions, dtype=float)
    d = p.shape[1]
    candidates = [(i, s) for i in range(d) for s in (1, -1)]
    chosen = candidates.index((d - 1, 1))
    misses: list[bool] = []
    bests: list[int] = []
    accs: list[np.ndarray] = []
    crosses: list[float] = []
    for w in _windows(t, t.size):
        tw = t[w] - t[w].mean()
        if tw[-1] - tw[0] <= 0:
            continue
        coef = np.polyfit(tw, p[w], 2)  # rows: t^2, t, 1
        a, v = 2.0 * coef[0], coef[1]
        if not (np.all(np.isfinite(a)) and np.linalg.norm(a) >= FREE_FLIGHT_MIN * G):
            continue
        speed = float(np.linalg.norm(v))
        vhat = v / speed if speed > 0.5 else np.zeros(d)

        def across(x: np.ndarray) -> np.ndarray:
            return x - (x @ vhat) * vhat

        a_perp = across(a)
        miss = []
        for i, s in candidates:
            g = np.zeros(d)
            g[i] = -s * G
            miss.append(float(np.linalg.norm(a_perp - across(g))))
        best = int(np.argmin(miss))
        crosses.append(float(np.linalg.norm(a_perp)))
        accs.append(a)
        bests.append(best)
        misses.append(miss[chosen] > MISS_MIN * G and miss[chosen] > MISS_RATIO * miss[best])
    acc = np.median(np.array(accs), axis=0) if accs else np.full(d, np.nan)
    if not accs:
        return GravityCheck(None, acc, 0, False)
    counts = np.bincount(bests, minlength=len(candidates))
    top = int(np.argmax(counts))
    n = len(accs)
    clear = counts[top] >= MISS_FRACTION * n
    contradicts = bool(clear and top != chosen and n >= 2 and sum(misses) >= max(2, MISS_FRACTION * n))
    return GravityCheck(candidates[top] if clear else None, acc, n, contradicts, float(np.median(crosses)))


__all__ = ["GravityCheck", "check_gravity"]
