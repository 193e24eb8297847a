"""Free-flight segments of a tracked flight that bounces (a table, a court, the floor).

A bounce shows in the data as a kink at a local minimum of the height: the vertical velocity
jumps from downwards to upwards. Each local minimum of z (over a window of about 40 ms) is
tested by fitting a quadratic in time to the points just before it and to those just after it
and comparing their vertical velocities there: a bounce when the velocity before is downward,
the one after upward, and the jump exceeds both 1 m/s and four times the velocity's noise
(estimated from the data's second differences). The point at the minimum itself (the frame of
contact, where the ball is squashed or hidden) belongs to neither segment.

Segments are numbered from 1 in time order, as the reports show them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .readers import MIN_POINTS, TrackedFlight

#: Window (s) either side of a candidate minimum; at least 4 and at most 12 points are used.
WINDOW = 0.04
#: Smallest vertical-velocity jump (m/s) taken as a bounce, and the multiple of its noise.
MIN_JUMP = 1.0
NOISE_FACTOR = 4.0


@dataclass(frozen=True)
class Segment:
    """Points ``start`` to ``stop - 1`` of the flight (``number`` from 1), times in s."""

    number: int
    start: int
    stop: int
    t_start: float
    t_end: float

    @property
    def n_points(self) -> int:
        return self.stop - self.start


@dataclass(frozen=True)
class Segmentation:
    """The free-flight segments of a flight and the bounces between them (time, index of the
    contact point, vertical velocity before and after in m/s)."""

    segments: tuple[Segment, ...]
    bounces: tuple[tuple[float, int, float, float], ...]
    threshold: float  # m/s, the jump a bounce needed

    def describe(self) -> str:
        if not self.bounces:
            return "no bounce found: one free-flight segment"
        parts = [f"{len(self.bounces)} bounce{'s' if len(self.bounces) > 1 else ''} at "
                 + ", ".join(f"t = {t:.4f} s (vz {a:+.2f} -> {b:+.2f} m/s)" for t, _, a, b in self.bounces)]
        parts += [f"segment {s.number}: t = {s.t_start:.4f}..{s.t_end:.4f} s, {s.n_points} points" for s in self.segments]
        return "; ".join(parts)

    def to_dict(self) -> dict[str, object]:
        return {
            "bounces": [{"t": t, "index": i, "vz_before": a, "vz_after": b} for t, i, a, b in self.bounces],
            "segments": [{"number": s.number, "t_start": s.t_start, "t_end": s.t_end, "n_points": s.n_points}
                         for s in self.segments],
            "threshold": self.threshold,
        }


def _slope_at(t: np.ndarray, z: np.ndarray, at: float) -> float:
    tau = t - at
    degree = 2 if t.size >= 4 else 1
    c = np.polyfit(tau, z, degree)
    return float(c[-2])


def find_segments(flight: TrackedFlight) -> Segmentation:
    """Split ``flight`` at its bounces (see the module docstring). Points off the track (a
    spike, a few frames on another object: :func:`~.outliers.find_outliers`) take no part in the
    search, so a mistracked run low in the picture is not taken for a bounce; they stay in their
    segments (the outlier step later leaves them out)."""
    from .outliers import find_outliers

    n_all = len(flight)
    if n_all < 9:
        return Segmentation((Segment(1, 0, n_all, float(flight.t[0]), float(flight.t[-1])),), (), math.inf)
    bad = np.zeros(n_all, dtype=bool)
    bad[list(find_outliers(flight).dropped)] = True
    index = np.flatnonzero(~bad)  # the points the search uses, as indices of the flight
    seg = _find_segments(flight.t[index], flight.z[index])
    if not bad.any():
        return seg
    # back to the flight's own indices: a segment ends where the next one's contact point is
    bounces = tuple((b_t, int(index[k]), a, b) for b_t, k, a, b in seg.bounces)
    return _segmentation(flight.t, bounces, seg.threshold)


def _segmentation(t: np.ndarray, bounces: tuple[tuple[float, int, float, float], ...],
                  threshold: float) -> Segmentation:
    """The segments of the points at times ``t`` between the contacts of ``bounces`` (each
    contact point is left out: it ends one segment and the next begins after it)."""
    n = t.size
    segments = []
    start = 0
    for number, (_, idx, _, _) in enumerate(bounces, start=1):
        segments.append(Segment(number, start, idx, float(t[start]), float(t[max(idx - 1, start)])))
        start = idx + 1
    segments.append(Segment(len(segments) + 1, start, n, float(t[min(start, n - 1)]), float(t[-1])))
    return Segmentation(tuple(segments), tuple(bounces), threshold)


def _find_segments(t: np.ndarray, z: np.ndarray) -> Segmentation:
    n = t.size
    if n < 9:
        return Segmentation((Segment(1, 0, n, float(t[0]), float(t[-1])),), (), math.inf)
    dt = float(np.median(np.diff(t)))
    m = int(min(12, max(4, round(WINDOW / dt))))
    d2 = np.diff(z, 2)
    # noise of z from second differences (robust scale; a bounce spoils only a few of them)
    sigma = 1.4826 * float(np.median(np.abs(d2 - np.median(d2)))) / math.sqrt(6.0)
    slope_noise = 4.0 * sigma * math.sqrt(12.0 / m**3) / dt  # a quadratic's end slope is ~4x a line's
    threshold = max(MIN_JUMP, NOISE_FACTOR * slope_noise)
    bounces: list[tuple[float, int, float, float]] = []
    k = 2
    while k < n - 2:
        lo, hi = max(0, k - m), min(n, k + m + 1)
        if z[k] > np.min(z[lo:hi]) or k - lo < 2 or hi - k - 1 < 2:
            k += 1
            continue
        before = _slope_at(t[lo:k], z[lo:k], float(t[k]))
        after = _slope_at(t[k + 1:hi], z[k + 1:hi], float(t[k]))
        if before < 0.0 < after and after - before > threshold:
            bounces.append((float(t[k]), k, before, after))
            k += m
        else:
            k += 1
    return _segmentation(t, tuple(bounces), threshold)


def parse_time_range(text: str) -> tuple[float, float]:
    """``"T0:T1"`` (either side may be empty) -> (t0, t1) in s."""
    try:
        lo, hi = text.split(":", 1)
        t0 = float(lo) if lo.strip() else -math.inf
        t1 = float(hi) if hi.strip() else math.inf
    except ValueError:
        raise ValueError(f"time range {text!r} is not T0:T1 (seconds on the data's clock, e.g. 0.1:0.85)") from None
    if math.isnan(t0) or math.isnan(t1) or not t0 < t1:
        raise ValueError(f"time range {text!r}: T0 must be below T1")
    return t0, t1


def select(
    flight: TrackedFlight,
    segment: int | str | None = None,
    time_range: tuple[float, float] | None = None,
) -> tuple[list[TrackedFlight], Segmentation]:
    """The flights to compare or fit: ``time_range`` (t0, t1) cut first, then the bounce
    segments; ``segment`` is a number from 1, ``"all"`` (every segment with enough points), or
    None for the first. Raises ``ValueError`` naming what exists when the choice does not."""
    if time_range is not None:
        t0, t1 = time_range
        keep = (flight.t >= t0) & (flight.t <= t1)
        count = int(np.count_nonzero(keep))
        if count < MIN_POINTS:
            raise ValueError(
                f"{flight.source}: time range {t0:g}:{t1:g} s holds {count} points (at least {MIN_POINTS} "
                f"are needed); the data span t = {flight.t[0]:.4f}..{flight.t[-1]:.4f} s"
            )
        flight = flight.select(keep, f"time range {t0:g}:{t1:g} s: {count} of {len(flight)} points")
    seg = find_segments(flight)
    usable = [s for s in seg.segments if s.n_points >= MIN_POINTS]

    def piece(s: Segment) -> TrackedFlight:
        keep = np.zeros(len(flight), dtype=bool)
        keep[s.start:s.stop] = True
        if len(seg.segments) == 1:
            return flight
        return flight.select(keep, f"segment {s.number} of {len(seg.segments)}: t = {s.t_start:.4f}..{s.t_end:.4f} s, {s.n_points} points")

    if segment is None:
        if not usable:
            raise ValueError(f"{flight.source}: no free-flight segment has {MIN_POINTS} points ({seg.describe()})")
        return [piece(usable[0])], seg
    if isinstance(segment, str):
        if segment.strip().lower() != "all":
            try:
                segment = int(segment)
            except ValueError:
                raise ValueError(f"segment = {segment!r} is not allowed: give a number from 1 or 'all'") from None
        else:
            if not usable:
                raise ValueError(f"{flight.source}: no free-flight segment has {MIN_POINTS} points ({seg.describe()})")
            return [piece(s) for s in usable], seg
    numbers = [s.number for s in seg.segments]
    if segment not in numbers:
        raise ValueError(
            f"segment {segment} does not exist: {flight.source} has {len(numbers)} segment"
            f"{'s' if len(numbers) > 1 else ''} ({seg.describe()})"
        )
    chosen = seg.segments[int(segment) - 1]
    if chosen.n_points < MIN_POINTS:
        raise ValueError(f"segment {segment} has {chosen.n_points} points, fewer than the {MIN_POINTS} a flight needs")
    return [piece(chosen)], seg


__all__ = ["Segment", "Segmentation", "find_segments", "parse_time_range", "select"]
