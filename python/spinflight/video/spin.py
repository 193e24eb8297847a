"""Spin rate from a marked ball: the marker's angle about the ball centre, frame by frame.

The camera looks along the line of flight. In each frame the ball is found (detection.py) and a
marker (a dark dot by default) inside its disc; the marker's angle about the chosen spin axis
follows from its offset from the centre. For ``axis="view"`` (spin axis along the line of
sight) that is simply the marker's angle in the image; for an axis in the image plane the
marker is lifted onto the visible hemisphere first, and it is seen only half of each turn.

Angles are unwrapped with the rate from consecutive frames (each step taken as less than half
a turn), and a straight line through angle against time gives the rate and its standard error.
A video at F frames per second cannot tell n rpm from n + k*60*F rpm (k any integer): a ball
turning by a whole turn per frame looks still. The result lists those aliases and warns when
the measured rate is near half a turn per frame or when rates up to ``max_rpm`` could alias.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .detection import (
    BallDetector,
    DetectorSettings,
    NoBallError,
    VideoError,
    frame_bar,
    frame_times,
    iter_frames,
    median_background,
    probe_frames,
    require_cv2,
)

#: Spin axis in camera coordinates (x right, y up, z towards the camera) for each ``axis`` name,
#: with two unit vectors (b1, b2) so that (b1, b2, axis) is right-handed.
AXES: dict[str, tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]] = {
    "view": ((0, 0, 1), (1, 0, 0), (0, 1, 0)),
    "horizontal": ((1, 0, 0), (0, 1, 0), (0, 0, 1)),
    "vertical": ((0, 1, 0), (0, 0, 1), (1, 0, 0)),
}

#: What positive rates mean, per axis.
POSITIVE = {
    "view": "counterclockwise as seen in the video",
    "horizontal": "top of the ball moving towards the camera",
    "vertical": "front of the ball moving to the right in the video",
}


@dataclass(frozen=True)
class MarkerSettings:
    """The marker: "dark" (darker than ``contrast`` x the ball's median brightness), "bright",
    or an OpenCV hue range (low, high) with at least ``min_saturation``; ``min_area`` in px."""

    kind: str = "dark"
    hue: tuple[float, float] | None = None
    contrast: float = 0.55
    min_saturation: float = 80.0
    min_area: float = 3.0

    def __post_init__(self) -> None:
        if self.kind not in ("dark", "bright", "hue"):
            raise ValueError(f"marker = {self.kind!r} is not allowed: choose dark, bright or a hue range LOW,HIGH")
        if self.kind == "hue" and self.hue is None:
            raise ValueError("a hue marker needs a hue range LOW,HIGH (OpenCV 0..180)")
        if not (0 < self.contrast < 1):
            raise ValueError(f"marker contrast = {self.contrast!r} is not allowed: it must be in (0, 1)")


@dataclass
class SpinResult:
    """Rotation rate of a marked ball. ``rpm`` > 0 means the sense in ``positive``."""

    source: str
    axis: str
    rpm: float
    rpm_stderr: float
    fps: float
    time_source: str
    frame: np.ndarray  # frames used in the fit
    t: np.ndarray  # s
    angle: np.ndarray  # unwrapped marker angle (rad)
    residual_deg: float  # RMS of angles about the fitted line
    frames: int
    ball_frames: int
    marker_frames: int
    rejected: int
    aliases_rpm: list[float]
    warnings: list[str] = field(default_factory=list)

    @property
    def positive(self) -> str:
        return POSITIVE[self.axis]

    @property
    def turns_per_frame(self) -> float:
        return self.rpm / 60.0 / self.fps

    def summary(self) -> dict[str, Any]:
        return {
            "source": self.source,
            "axis": self.axis,
            "rpm": self.rpm,
            "rpm_stderr": self.rpm_stderr,
            "spin_rate": abs(self.rpm),
            "sense": self.positive if self.rpm >= 0 else "opposite: " + self.positive,
            "positive": self.positive,
            "fps": self.fps,
            "time_source": self.time_source,
            "turns_per_frame": self.turns_per_frame,
            "nyquist_rpm": 30.0 * self.fps,
            "aliases_rpm": self.aliases_rpm,
            "frames": self.frames,
            "ball_frames": self.ball_frames,
            "marker_frames": self.marker_frames,
            "used_frames": int(len(self.frame)),
            "rejected": self.rejected,
            "residual_deg": self.residual_deg,
            "duration": float(self.t[-1] - self.t[0]),
            "warnings": list(self.warnings),
        }


def find_marker(frame: np.ndarray, u: float, v: float, radius: float, settings: MarkerSettings) -> tuple[float, float] | None:
    """Centroid (du, dv) in px of the marker relative to the ball centre (u, v), or None."""
    cv2 = require_cv2()
    h, w = frame.shape[:2]
    r = 0.95 * radius
    x0, x1 = max(int(math.floor(u - r)), 0), min(int(math.ceil(u + r)) + 1, w)
    y0, y1 = max(int(math.floor(v - r)), 0), min(int(math.ceil(v + r)) + 1, h)
    if x1 - x0 < 3 or y1 - y0 < 3:
        return None
    roi = frame[y0:y1, x0:x1]
    hsv = cv2.cvtColor(roi, cv2.COLOR_BGR2HSV).astype(np.float32)
    yy, xx = np.mgrid[y0:y1, x0:x1]
    disc = (xx - u) ** 2 + (yy - v) ** 2 < r * r
    if disc.sum() < 10:
        return None
    value = hsv[:, :, 2]
    ref = float(np.median(value[disc]))
    if settings.kind == "dark":
        # Soft weight: 0 at contrast x ref, 1 at (contrast - 0.25) x ref and below.
        weight = np.clip((settings.contrast * ref - value) / (0.25 * max(ref, 1.0)), 0.0, 1.0)
    elif settings.kind == "bright":
        top = 255.0 - ref
        weight = np.clip((value - ref - 0.5 * top) / max(0.25 * top, 1.0), 0.0, 1.0)
    else:
        lo, hi = settings.hue  # type: ignore[misc]
        hue = hsv[:, :, 0]
        inside = (hue >= lo) & (hue <= hi) if lo <= hi else (hue >= lo) | (hue <= hi)
        weight = (inside & (hsv[:, :, 1] >= settings.min_saturation)).astype(np.float32)
    weight = weight * disc
    mask = (weight > 0.5).astype(np.uint8)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if n < 2:
        return None
    k = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    if stats[k, cv2.CC_STAT_AREA] < settings.min_area:
        return None
    sel = cv2.dilate((labels == k).astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    wk = weight * sel
    total = float(wk.sum())
    if total <= 0:
        return None
    return float((wk * xx).sum() / total - u), float((wk * yy).sum() / total - v)


def marker_angle(du: float, dv: float, radius: float, axis: str) -> float | None:
    """Angle (rad) of the marker about the spin axis, or None when too close to the limb to
    place it on the sphere (axes in the image plane)."""
    _, b1, b2 = (np.asarray(x, dtype=float) for x in AXES[axis])
    x, y = du / radius, -dv / radius  # image rows grow downwards
    r2 = x * x + y * y
    if axis != "view" and r2 > 0.9:
        return None
    p = np.array([x, y, math.sqrt(max(1.0 - r2, 0.0))])
    return math.atan2(float(p @ b2), float(p @ b1))


def rotation_rate(
    t: np.ndarray, angle: np.ndarray, frame: np.ndarray, reject_deg: float = 20.0
) -> tuple[float, float, np.ndarray, np.ndarray, float]:
    """Fit angle = omega t + c to wrapped marker angles.

    Returns (omega rad/s, its standard error, unwrapped angles, mask of points used, RMS
    residual rad). The first estimate is the median of steps between consecutive frames, each
    taken within half a turn; angles are then unwrapped against the running prediction (which
    bridges frames without a marker), fitted, and points further than ``reject_deg`` and five
    robust sigma from the line dropped.
    """
    t = np.asarray(t, dtype=float)
    a = np.asarray(angle, dtype=float)
    f = np.asarray(frame)
    consecutive = np.flatnonzero(np.diff(f) == 1)
    if len(consecutive) < 2:
        raise ValueError("the marker is seen in fewer than three consecutive frames: cannot measure a rotation rate")
    steps = np.angle(np.exp(1j * (a[consecutive + 1] - a[consecutive])))
    omega = float(np.median(steps / (t[consecutive + 1] - t[consecutive])))
    keep = np.ones(len(t), dtype=bool)
    unwrapped = a.copy()
    stderr = math.nan
    rms = math.nan
    for _ in range(4):
        unwrapped = a.copy()
        last_t, last_a = None, None
        for i in range(len(t)):
            if last_t is None:
                unwrapped[i] = a[i]
            else:
                predicted = last_a + omega * (t[i] - last_t)
                unwrapped[i] = a[i] + 2 * math.pi * round((predicted - a[i]) / (2 * math.pi))
            if keep[i]:
                last_t, last_a = t[i], unwrapped[i]
        tt, yy = t[keep], unwrapped[keep]
        if len(tt) < 3:
            raise ValueError("too few marker angles agree with a steady rotation")
        tm = tt.mean()
        sxx = float(((tt - tm) ** 2).sum())
        omega = float(((tt - tm) * (yy - yy.mean())).sum() / sxx)
        c = yy.mean() - omega * tm
        res = unwrapped - (omega * t + c)
        dof = max(len(tt) - 2, 1)
        rms = math.sqrt(float((res[keep] ** 2).sum()) / dof)
        stderr = rms / math.sqrt(sxx)
        sigma = 1.4826 * float(np.median(np.abs(res[keep])))
        new_keep = np.abs(res) <= max(5 * sigma, math.radians(reject_deg))
        if np.array_equal(new_keep, keep):
            break
        keep = new_keep
    return omega, stderr, unwrapped, keep, rms


def alias_rates(rpm: float, fps: float, max_rpm: float, count: int = 2) -> tuple[list[float], list[float]]:
    """Rates the video cannot tell from ``rpm``: rpm + k*60*fps. Returns (the nearest ``count``
    on each side, those with |rate| <= max_rpm)."""
    step = 60.0 * fps
    near = [rpm + k * step for k in range(-count, count + 1) if k != 0]
    kmax = int(math.ceil((max_rpm + abs(rpm)) / step)) + 1
    plausible = [rpm + k * step for k in range(-kmax, kmax + 1) if k != 0 and abs(rpm + k * step) <= max_rpm]
    return near, plausible


def measure_spin(
    path: str,
    fps: float | None = None,
    axis: str = "view",
    ball: DetectorSettings | None = None,
    marker: MarkerSettings | None = None,
    max_rpm: float = 6000.0,
    start: int = 0,
    stop: int | None = None,
    progress: bool | None = None,
) -> SpinResult:
    """Rotation rate (rpm) of a marked ball in ``path``; see the module notes for the axes.

    ``max_rpm``: the fastest spin the ball could have; rates that alias within it are warned.
    """
    if axis not in AXES:
        raise ValueError(f"axis = {axis!r} is not allowed: choose one of {', '.join(AXES)}")
    if not (math.isfinite(max_rpm) and max_rpm > 0):
        raise ValueError(f"max_rpm = {max_rpm!r} is not allowed: it must be > 0 and finite")
    ball = ball or DetectorSettings(method="color")
    marker = marker or MarkerSettings()
    info, total = probe_frames(path, start, stop)
    background = median_background(path, start, stop) if ball.method == "background" else None
    detector = BallDetector(ball, background)
    bar = frame_bar(total, "spin", progress)
    index_all: list[int] = []
    stamps: list[float] = []
    found: list[tuple[int, float]] = []
    balls = 0
    markers = 0
    last: tuple[float, float] | None = None
    try:
        for index, stamp, frame in iter_frames(path, start, stop):
            index_all.append(index)
            stamps.append(stamp)
            bar.update(1)
            det = detector.detect(frame, last, None if last is None else 4 * ball.max_radius)
            if det is None:
                continue
            balls += 1
            last = (det.u, det.v)
            m = find_marker(frame, det.u, det.v, det.radius, marker)
            if m is None:
                continue
            markers += 1
            ang = marker_angle(m[0], m[1], det.radius, axis)
            if ang is not None:
                found.append((index, ang))
    finally:
        bar.close()
    if not index_all:
        raise VideoError(f"video {path!r} has no frames in the range {start}..{stop}")
    if balls == 0:
        raise NoBallError(f"no ball found in {len(index_all)} frames of {path!r}: check --method, --hue, --min-radius/--max-radius")
    if len(found) < 3:
        raise NoBallError(f"the marker ({marker.kind}) is seen in only {len(found)} of {balls} frames with the ball in {path!r}")
    times, rate, source = frame_times(np.asarray(index_all, dtype=float), np.asarray(stamps, dtype=float), fps, info.fps)
    time_of = dict(zip(index_all, times))
    fr = np.array([f for f, _ in found])
    t = np.array([time_of[f] for f in fr])
    angles = np.array([a for _, a in found])
    omega, se, unwrapped, keep, rms = rotation_rate(t, angles, fr)
    rpm = omega * 60.0 / (2 * math.pi)
    rpm_se = se * 60.0 / (2 * math.pi)
    near, plausible = alias_rates(rpm, rate, max_rpm)
    warnings: list[str] = []
    tpf = abs(rpm) / 60.0 / rate
    if tpf > 0.35:
        warnings.append(
            f"the ball turns {tpf:.2f} of a turn per frame, close to the half turn at which {rate:g} fps "
            f"cannot tell the sense of rotation: {rpm:.0f} rpm may really be {near[1]:.0f} or {near[2]:.0f} rpm"
        )
    if plausible:
        listed = ", ".join(f"{p:.0f}" for p in plausible)
        warnings.append(
            f"at {rate:g} fps, {rpm:.0f} rpm cannot be told from {rpm:.0f} + k*{60 * rate:.0f} rpm; "
            f"within the expected |rate| <= {max_rpm:g} rpm that leaves {listed} rpm "
            "(film faster, or compare with the flight's curvature)"
        )
    gaps = np.diff(fr[keep])
    if len(gaps) and gaps.max() > 1:
        drift_turns = rpm_se / 60.0 * float(gaps.max()) / rate
        if drift_turns > 0.1:
            warnings.append(f"a gap of {int(gaps.max())} frames without the marker may hide whole turns")
    if keep.sum() < 10:
        warnings.append(f"only {int(keep.sum())} marker angles: the rate is poorly determined")
    return SpinResult(
        source=path,
        axis=axis,
        rpm=rpm,
        rpm_stderr=rpm_se,
        fps=rate,
        time_source=source,
        frame=fr[keep],
        t=t[keep],
        angle=unwrapped[keep],
        residual_deg=math.degrees(rms),
        frames=len(index_all),
        ball_frames=balls,
        marker_frames=markers,
        rejected=int((~keep).sum()),
        aliases_rpm=near,
        warnings=warnings,
    )
