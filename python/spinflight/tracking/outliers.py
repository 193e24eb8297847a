"""Points a tracker got wrong: spikes, short runs on another object, a jump to something else.

Real tracks hold marks that are not the ball: one frame where the tracker locked onto a glint
(a spike), a few frames on the other ball or on a hand (a run that jumps away and back), or a
marker that jumps to another object for good. All of them show in the frame-to-frame steps: a
step that the neighbouring steps do not predict. Each step, taken as a velocity (so a frame
without a mark does not double it), is compared with a straight line (velocity against time)
fitted to the steps around it (``HALF_WINDOW`` either side, itself left out, so the ball's
acceleration is followed). A step off that line by more than ``THRESHOLD`` times the steps'
robust noise (1.4826 x the median absolute deviation, per coordinate, at least ``MIN_NOISE`` per
frame) and the worst of its neighbourhood is flagged, and the test is repeated with flagged
steps left out of their neighbours' lines. Flagged steps close together whose offsets cancel
enclose the bad points (a spike is a run of one); a flagged step without a partner is a jump
after which the track follows something else (or a bounce the segmentation did not split):
the track is cut there and its longest piece kept. Nothing is dropped silently: the report
names the points and the cuts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .readers import MIN_POINTS as READER_MIN_POINTS
from .readers import TrackedFlight

#: Steps either side of a step that predict it.
HALF_WINDOW = 4
#: A step this many robust noise widths off its neighbours' line is flagged.
THRESHOLD = 8.0
#: Floor of the steps' noise (m): data with no noise at all (a model run, rounded exports) must
#: not flag the ball's own smooth change of velocity.
MIN_NOISE = 2e-4
#: Longest run of bad points (as a share of the track) enclosed by two flagged steps.
MAX_RUN_SHARE = 0.25
#: Fewest points a track needs for the test (fewer: nothing is flagged).
MIN_POINTS = 12
#: Rounds of "flag the worst step of each neighbourhood, look again".
MAX_PASSES = 30


@dataclass(frozen=True)
class OutlierReport:
    """What :func:`find_outliers` found: ``dropped`` point indices with their times and their
    offsets in noise widths, ``cuts`` (times of jumps the track was cut at), ``kept`` the
    (first, last) index of the piece kept, ``noise`` the steps' noise (m) per coordinate."""

    dropped: tuple[int, ...]
    times: tuple[float, ...]
    sizes: tuple[float, ...]
    cuts: tuple[float, ...]
    kept: tuple[int, int]
    n_points: int
    noise: tuple[float, ...]

    @property
    def n_removed(self) -> int:
        inside = sum(1 for i in self.dropped if self.kept[0] <= i <= self.kept[1])
        return inside + (self.n_points - (self.kept[1] - self.kept[0] + 1))

    def __bool__(self) -> bool:
        return bool(self.dropped or self.cuts)

    def describe(self, dropped: bool = True) -> str:
        """One line; ``dropped`` says whether the points were left out or only found."""
        if not self:
            return "none found"
        parts = []
        inside = [(t, s) for i, t, s in zip(self.dropped, self.times, self.sizes) if self.kept[0] <= i <= self.kept[1]]
        if inside:
            shown = ", ".join(f"t = {t:.4f} s" for t, _ in inside[:8]) + (f" and {len(inside) - 8} more" if len(inside) > 8 else "")
            worst = max(s for _, s in inside)
            parts.append(f"{len(inside)} point{'s' if len(inside) > 1 else ''} off the track "
                         f"{'left out' if dropped else 'found'} ({shown}; up to {worst:.0f}x the noise)")
        if self.cuts:
            left = self.n_points - (self.kept[1] - self.kept[0] + 1)
            parts.append(
                "the track jumps at " + ", ".join(f"t = {t:.4f} s" for t in self.cuts)
                + (f": kept its longest piece (points {self.kept[0] + 1}..{self.kept[1] + 1}), {left} points left out"
                   if dropped else f": its longest piece is points {self.kept[0] + 1}..{self.kept[1] + 1}")
            )
        return "; ".join(parts) + (" (--outliers keep uses every point)" if dropped else " (kept: --outliers keep)")

    def to_dict(self) -> dict[str, object]:
        return {
            "dropped": [{"index": i, "t": t, "size": s} for i, t, s in zip(self.dropped, self.times, self.sizes)],
            "cuts": list(self.cuts), "kept": list(self.kept), "noise": list(self.noise),
        }


def _step_residuals(t: np.ndarray, steps: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Each step minus the line through its neighbours' steps (weights 0 leave a step out)."""
    n = steps.shape[0]
    tm = 0.5 * (t[1:] + t[:-1])
    count = np.zeros(n)
    s0 = np.zeros(n)
    s1 = np.zeros(n)
    s2 = np.zeros(n)
    sy = np.zeros_like(steps)
    sty = np.zeros_like(steps)
    for k in range(-HALF_WINDOW, HALF_WINDOW + 1):
        if k == 0:
            continue
        lo, hi = max(0, -k), min(n, n - k)
        i = np.arange(lo, hi)
        j = i + k
        tau = tm[j] - tm[i]
        w = weight[j]
        count[i] += w > 0
        s0[i] += w
        s1[i] += w * tau
        s2[i] += w * tau * tau
        sy[i] += w[:, None] * steps[j]
        sty[i] += (w * tau)[:, None] * steps[j]
    det = s0 * s2 - s1 * s1
    ok = (count >= 3) & (det > 1e-30 * np.maximum(s2, 1e-300) * np.maximum(s0, 1.0))
    det = np.where(ok, det, 1.0)
    # value of the weighted least-squares line at tau = 0
    pred = (s2[:, None] * sy - s1[:, None] * sty) / det[:, None]
    res = steps - pred
    res[~ok] = 0.0
    return res


def find_outliers(flight: TrackedFlight, sigma: np.ndarray | None = None) -> OutlierReport:
    """Spikes, runs and jumps in ``flight`` (see the module docstring); nothing is changed.

    ``sigma`` (one per point, any scale: a stereo tool's residual, 1/sqrt(cameras)) says that
    the points' noise differs: each step is then measured against the noise its two points
    state, sqrt(sigma_i^2 + sigma_(i+1)^2) relative to the median step's, so a point the file
    marks as poor is not taken for a mistracked one."""
    n = len(flight)
    coords = [flight.x] + ([flight.y] if flight.y is not None else []) + [flight.z]
    if n < MIN_POINTS:
        return OutlierReport((), (), (), (), (0, n - 1), n, ())
    pos = np.column_stack(coords)
    t = np.asarray(flight.t, dtype=float)
    dt = np.diff(t)
    # steps as velocities, so a step over a frame without a mark is not twice a normal one
    steps = np.diff(pos, axis=0) / dt[:, None]
    floor = MIN_NOISE / float(np.median(dt))
    scale = np.ones(n - 1)
    if sigma is not None:
        sg = np.asarray(sigma, dtype=float)
        if sg.shape != (n,) or not np.all(np.isfinite(sg) & (sg > 0)):
            raise ValueError(f"sigma must be one finite number > 0 per point ({n}) of {flight.name}")
        pair = np.hypot(sg[1:], sg[:-1])
        scale = pair / float(np.median(pair))
    flagged = np.zeros(n - 1, dtype=bool)
    for _ in range(MAX_PASSES):
        # noisier steps (by the stated noise) count less in their neighbours' lines
        res = _step_residuals(t, steps, (~flagged) / scale**2) / scale[:, None]
        use = res[~flagged]
        mad = np.median(np.abs(use - np.median(use, axis=0)), axis=0)
        noise = np.maximum(1.4826 * mad, floor)
        size = np.max(np.abs(res) / noise, axis=1)
        # A bad step also bends its neighbours' lines: flag only the worst step of each
        # neighbourhood, then look again with it left out.
        z = np.where(flagged, 0.0, size)
        padded = np.pad(z, HALF_WINDOW)
        local_max = np.max(np.lib.stride_tricks.sliding_window_view(padded, 2 * HALF_WINDOW + 1), axis=1)
        new = (z > THRESHOLD) & (z >= local_max)
        if not new.any():
            break
        flagged |= new
    # offsets as displacements (velocity x the step's time): those of a run away and back cancel,
    # also when one of its steps spans a frame without a mark
    res = res * scale[:, None] * dt[:, None]
    marks = [int(i) for i in np.flatnonzero(flagged)]
    dropped: list[int] = []
    cuts: list[int] = []
    max_run = max(1, int(MAX_RUN_SHARE * n))
    k = 0
    while k < len(marks):
        a = marks[k]
        # away and back: the offsets of the flagged steps from this one to a later one cancel
        # (a spike in one coordinate next to one in another gives three such steps)
        total = res[a].copy()
        largest = float(np.linalg.norm(res[a]))
        back = None
        for m in range(k + 1, len(marks)):
            if marks[m] - a > max_run:
                break
            total += res[marks[m]]
            largest = max(largest, float(np.linalg.norm(res[marks[m]])))
            if np.linalg.norm(total) < 0.5 * largest:
                back = m
                break
        if back is not None:
            dropped += list(range(a + 1, marks[back] + 1))
            k = back + 1
            continue
        cuts.append(a)
        k += 1
    # pieces between the cuts (a cut after step a starts a new piece at point a + 1)
    bounds = [0] + [c + 1 for c in cuts] + [n]
    pieces = [(bounds[i], bounds[i + 1] - 1) for i in range(len(bounds) - 1)]
    kept = max(pieces, key=lambda p: (p[1] - p[0] - sum(1 for d in dropped if p[0] <= d <= p[1]), -p[0]))
    dropped = sorted(set(dropped))
    sizes = []
    for i in dropped:
        around = [s for s in (i - 1, i) if 0 <= s < n - 1]
        sizes.append(float(max(size[s] for s in around)) if around else math.nan)
    return OutlierReport(
        tuple(dropped), tuple(float(t[i]) for i in dropped), tuple(sizes),
        tuple(float(t[c + 1]) for c in cuts), (int(kept[0]), int(kept[1])), n,
        tuple(float(v) * float(np.median(dt)) for v in noise),
    )


def drop_outliers(flight: TrackedFlight, sigma: np.ndarray | None = None) -> tuple[TrackedFlight, OutlierReport]:
    """``flight`` without the points :func:`find_outliers` names (its longest piece between
    jumps, without spikes and short runs), and the report; the flight itself when none."""
    report = find_outliers(flight, sigma)
    if not report:
        return flight, report
    keep = np.zeros(len(flight), dtype=bool)
    keep[report.kept[0]: report.kept[1] + 1] = True
    keep[list(report.dropped)] = False
    if int(keep.sum()) < READER_MIN_POINTS:
        raise ValueError(
            f"{flight.source}: {int(keep.sum())} points are left once the outliers are left out ({report.describe()}); "
            "look at the track, or use --outliers keep"
        )
    return flight.select(keep, f"outliers: {report.describe()}"), report


__all__ = ["OutlierReport", "drop_outliers", "find_outliers"]
