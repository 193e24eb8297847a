"""Light that changes across a frame: the bands of mains flicker under a rolling shutter.

Lamps on alternating current ripple at twice the mains frequency (100 or 120 Hz). A global
shutter sees the ripple as a frame-to-frame brightness change, which one gain per frame
follows. A rolling shutter (every phone) exposes the rows one after another, so each row sees
another phase of the ripple: bright and dark bands lie across the frame and roll from frame to
frame. Against a background taken from other frames every band is a "difference", the noise
level read from such a frame is many times the sensor's, and the ball is lost in it.

The bands are a brightness that depends on the row (or the column, for a phone filming in
portrait: its sensor reads along the image's columns). So each frame's light is measured as a
profile along that axis, the median over the other axis of frame / background (the ball, a
hand or a stick hold a few pixels of a row; the median ignores them). Where the profile is flat (within :data:`BAND_TOLERANCE`) the frame is left to the
single gain; otherwise the background is relit with the profile before it is compared.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: A profile whose largest deviation from its median exceeds this fraction is banded.
BAND_TOLERANCE = 0.02
#: Share of the profile that must be off by half the tolerance for the light to be banded.
BAND_SHARE = 0.3
#: A sampled pixel whose light is off its model (one level, or the bands) by more than this
#: fraction is not explained by it.
BAND_EXPLAIN = 0.03
#: Rows (columns) of the profile are sampled every this many pixels (at least; about 120
#: samples over the shorter side), and the other axis too.
STEP = 4
#: Background levels below this are too dark to measure a ratio on (noise dominates).
DARK = 12.0


def _ratio(frame: np.ndarray, background: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """frame / background in the green channel on a sparse grid (NaN where the background is
    too dark), with the grid's rows and columns: every ``step`` pixels and the last one (so the
    profile needs no extrapolation)."""
    step = max(STEP, min(frame.shape[:2]) // 120)
    rows = np.unique(np.r_[np.arange(0, frame.shape[0], step), frame.shape[0] - 1])
    cols = np.unique(np.r_[np.arange(0, frame.shape[1], step), frame.shape[1] - 1])
    f = (frame[:, :, 1] if frame.ndim == 3 else frame)[np.ix_(rows, cols)].astype(np.float32)
    b = (background[:, :, 1] if background.ndim == 3 else background)[np.ix_(rows, cols)].astype(np.float32)
    return np.where(b >= DARK, f / np.maximum(b, DARK), np.nan), rows, cols


def _profile(ratio: np.ndarray, at: np.ndarray, n: int) -> np.ndarray:
    """Median of each line of ``ratio`` (lines at pixels ``at``), at every one of ``n`` pixels."""
    bright = np.isfinite(ratio)
    # Lines with too few bright samples take their neighbours' value.
    enough = bright.sum(axis=1) >= max(3, ratio.shape[1] // 4)
    if not enough.any():
        return np.ones(n)
    lines = np.flatnonzero(enough)
    return np.interp(np.arange(n), at[lines], _row_medians(ratio[lines]))


def light_profile(frame: np.ndarray, background: np.ndarray, axis: int = 0) -> np.ndarray:
    """The frame's light against the background along ``axis`` (0: per row, 1: per column), at
    every pixel of that axis (float64), from the green channel of both on a sparse grid."""
    ratio, rows, cols = _ratio(frame, background)
    return _profile(ratio, rows, frame.shape[0]) if axis == 0 else _profile(ratio.T, cols, frame.shape[1])


def _row_medians(ratio: np.ndarray) -> np.ndarray:
    """Median of each row ignoring NaN (dark pixels), without the cost of nanmedian: NaN sort
    last, so the median of row i is at (count_i - 1) / 2 of the sorted row."""
    s = np.sort(ratio, axis=1)
    count = np.isfinite(s).sum(axis=1)
    lo = (count - 1) // 2
    hi = count // 2
    r = np.arange(len(s))
    return 0.5 * (s[r, lo] + s[r, hi]).astype(np.float64)


def banding(frame: np.ndarray, background: np.ndarray) -> tuple[np.ndarray, int] | None:
    """(profile, axis) of the frame's light when it is banded along the rows (axis 0) or the
    columns (axis 1), the axis with the stronger bands; None when the light is uniform within
    BAND_TOLERANCE (a single gain, or none, describes it). Bands run through the whole frame:
    at least BAND_SHARE of the profile must be off by half the tolerance (a sinusoid whose
    peaks reach the tolerance is off so over two thirds of its length; one person walking by
    covers a small part). And the bands must explain the frame: relit with them, the
    background must leave at most half as many sampled pixels off by BAND_EXPLAIN as one level
    does (a person filling most of the height of a third of the frame shifts the column
    profile too, but relighting whole columns by the person's brightness explains less)."""
    best = None
    ratio, rows, cols = _ratio(frame, background)
    lit = np.isfinite(ratio)
    for axis in (0, 1):
        p = _profile(ratio, rows, frame.shape[0]) if axis == 0 else _profile(ratio.T, cols, frame.shape[1])
        level = max(float(np.median(p)), 1e-6)
        dev = np.abs(p - level) / level
        peak = float(np.max(dev))
        if peak > BAND_TOLERANCE and float(np.mean(dev > 0.5 * BAND_TOLERANCE)) >= BAND_SHARE and (best is None or peak > best[0]):
            line = p[rows][:, None] if axis == 0 else p[cols][None, :]
            flat_off = np.count_nonzero(lit & (np.abs(ratio / level - 1.0) > BAND_EXPLAIN))
            band_off = np.count_nonzero(lit & (np.abs(ratio / np.maximum(line, 1e-6) - 1.0) > BAND_EXPLAIN))
            if band_off <= 0.5 * flat_off:
                best = (peak, p, axis)
    return None if best is None else (best[1], best[2])


def relit(background: np.ndarray, profile: np.ndarray, axis: int) -> np.ndarray:
    """The background (uint8) under the frame's light: each row (or column) times its gain."""
    g = profile.astype(np.float32)
    shape = (-1, 1, 1) if axis == 0 else (1, -1, 1)
    if background.ndim == 2:
        shape = shape[:2]
    out = background.astype(np.float32) * g.reshape(shape)
    return np.clip(out + 0.5, 0, 255).astype(np.uint8)


def unband(frame: np.ndarray, profile: np.ndarray, axis: int) -> np.ndarray:
    """The frame under the background's light (uint8): each row (or column) divided by its gain."""
    return relit(frame, 1.0 / np.maximum(profile, 1e-3), axis)


# --- The readout time from the bands ------------------------------------------------------
#
# Row y of a rolling shutter is exposed at t + R (y / (N - 1) - 1/2), N rows, R the readout
# time. Under a lamp rippling at f Hz (twice the mains frequency) its light is
# 1 + m sin(2 pi f (t + R y / (N - 1)) + phi): bands of K = f R / (N - 1) cycles per row, whose
# phase at a fixed row advances by 2 pi f per second. So the bands' spacing gives |R| f, and
# their roll from frame to frame (2 pi f dt, which the frame rate aliases) tells which ripple
# it is (100 Hz under 50 Hz mains, 120 Hz under 60 Hz) and which way the rows were read.

#: Ripple frequencies (Hz) of lamps on 50 Hz and 60 Hz mains.
RIPPLE_HZ = (100.0, 120.0)
#: Fewest banded frames an estimate is made from.
MIN_BAND_FRAMES = 6
#: The chosen ripple and direction must explain the bands' roll this much better (in circular
#: variance of the phase residuals) than the next best, and within this absolute variance.
RIPPLE_MARGIN = 3.0
RIPPLE_VARIANCE = 0.15


@dataclass(frozen=True)
class ReadoutEstimate:
    """A rolling shutter's readout time found from mains-flicker bands (see :func:`estimate_readout`)."""

    readout: float  # s, first row (column) to the last; negative: read the other way
    stderr: float  # s, from the bands' fit (their residual about one shared sinusoid)
    axis: str  # "rows" or "columns" of the frames as read
    ripple_hz: float  # the lamps' ripple that explains the bands' roll
    cycles: float  # bands per frame (over the readout axis)
    frames: int  # banded frames used
    variance: float  # circular variance of the bands' phase about the chosen roll (0: exact)
    next_variance: float  # the same for the best other ripple or direction

    def describe(self) -> str:
        return (f"readout {1e3 * self.readout:.2f} +- {1e3 * self.stderr:.2f} ms along the {self.axis}, estimated from the "
                f"mains-flicker bands ({self.cycles:.2f} bands per frame over {self.frames} frames, rolling as under a "
                f"{self.ripple_hz:g} Hz ripple: lamps on {self.ripple_hz / 2:g} Hz mains; circular variance of their roll "
                f"{self.variance:.2g}, {self.next_variance:.2g} for the next best ripple or direction)")


def _wave_fit(y: np.ndarray, profiles: np.ndarray, k: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Least squares of each profile (rows of ``profiles`` over positions ``y``) by
    c + a sin(2 pi k y) + b cos(2 pi k y): the total residual and each profile's (a, b)."""
    a = np.column_stack([np.ones_like(y), np.sin(2 * np.pi * k * y), np.cos(2 * np.pi * k * y)])
    coef, *_ = np.linalg.lstsq(a, profiles.T, rcond=None)
    res = profiles.T - a @ coef
    return float(np.sum(res * res)), coef[1], coef[2]


def _best_frequency(y: np.ndarray, profiles: np.ndarray, n: int) -> float:
    """Cycles per pixel of the sinusoid that all ``profiles`` share best: a grid of 1/8 cycle
    per frame from 0.5 to n/8 cycles per frame, then golden-section refinement."""
    grid = np.arange(0.5, max(n / 8.0, 1.0), 0.125) / n
    rss = np.array([_wave_fit(y, profiles, k)[0] for k in grid])
    i = int(np.argmin(rss))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    fa, fb = _wave_fit(y, profiles, a)[0], _wave_fit(y, profiles, b)[0]
    for _ in range(40):
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - g * (hi - lo)
            fa = _wave_fit(y, profiles, a)[0]
        else:
            lo, a, fa = a, b, fb
            b = lo + g * (hi - lo)
            fb = _wave_fit(y, profiles, b)[0]
    return 0.5 * (lo + hi)


def estimate_readout(profiles: list[np.ndarray], times: np.ndarray, axis: int, fps: float) -> ReadoutEstimate:
    """The readout time of a rolling shutter from the light profiles of banded frames
    (:func:`banding`'s, all along ``axis``: 0 rows, 1 columns) at their times (s).

    The bands' spacing is fitted as one sinusoid shared by all frames (its frequency by least
    squares), each frame's phase with it; then each ripple of :data:`RIPPLE_HZ`, read either
    way, predicts how the phase rolls between the frames' times, and the one whose prediction
    the phases follow gives the readout: R = K (N - 1) / f. Raises ValueError when the bands
    cannot decide (too few frames, or two ripples or directions roll alike at this frame rate)."""
    if len(profiles) < MIN_BAND_FRAMES:
        raise ValueError(f"rolling shutter = auto: only {len(profiles)} frames show mains-flicker bands, at least "
                         f"{MIN_BAND_FRAMES} are needed to measure the readout from them: give the readout in s")
    n = len(profiles[0])
    p = np.array([q / max(float(np.median(q)), 1e-6) - 1.0 for q in profiles])
    y = np.arange(n, dtype=float)
    k = _best_frequency(y, p, n)
    _, a, b = _wave_fit(y, p, k)
    phase = np.arctan2(b, a)  # each profile is ~ sin(2 pi k y + phase)
    # The frequency's uncertainty from the curvature of the residual (profiled over each
    # frame's own level and phase): var(k) = 2 s^2 / RSS''(k), s^2 the residual variance.
    rss0 = _wave_fit(y, p, k)[0]
    h = 1e-3 * k
    curve = (_wave_fit(y, p, k + h)[0] - 2.0 * rss0 + _wave_fit(y, p, k - h)[0]) / (h * h)
    dof = max(p.size - 3 * len(p) - 1, 1)
    k_err = math.sqrt(2.0 * (rss0 / dof) / curve) if curve > 0 else math.inf
    t = np.asarray(times, dtype=float)
    fits = []
    for f in RIPPLE_HZ:
        for sign in (1.0, -1.0):
            r = phase - sign * 2.0 * math.pi * f * t
            z = np.exp(1j * r)
            fits.append((1.0 - float(np.abs(z.mean())), f, sign))
    fits.sort()
    var, f, sign = fits[0]
    axis_name = "rows" if axis == 0 else "columns"
    if not (var <= RIPPLE_VARIANCE and fits[1][0] >= RIPPLE_MARGIN * max(var, 1e-3)):
        raise ValueError(
            f"rolling shutter = auto: the bands ({k * n:.2f} per frame along the {axis_name}) roll from frame to frame in a "
            f"way no single ripple explains clearly at {fps:g} fps (circular variance {var:.2g} for {f:g} Hz, {fits[1][0]:.2g} "
            f"for {fits[1][1]:g} Hz {'the other way' if fits[1][2] != sign else 'read the same way'}): give the readout in s")
    readout = sign * k * (n - 1) / f
    return ReadoutEstimate(readout=readout, stderr=k_err * (n - 1) / f, axis=axis_name, ripple_hz=f, cycles=k * n,
                           frames=len(p), variance=var, next_variance=fits[1][0])
