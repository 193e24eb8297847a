"""Track the ball through a side-on video and write (t, x, z) in metres for ``compare``/``fit``.

Each frame: find the ball (detection.py), keep its sub-pixel centre. Then reject detections that
do not follow the flight: a quadratic in time through the neighbouring detections predicts each
centre (a ball in flight is locally a parabola), and a centre far from its prediction (more than
``reject_sigma`` robust standard deviations and ``min_reject_px`` pixels) is dropped, worst first.
Pixels become metres with a calibration (calibration.py); time comes from a given frame rate or
the container's timestamps.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .calibration import Calibration
from .detection import (
    BallDetector,
    Detection,
    DetectorSettings,
    NoBallError,
    VideoError,
    frame_bar,
    frame_times,
    iter_frames,
    median_background,
    probe_frames,
)


@dataclass
class TrackResult:
    """A tracked flight. Arrays are per accepted detection unless named otherwise."""

    source: str
    frame: np.ndarray  # frame index
    t: np.ndarray  # s
    pixel: np.ndarray  # (n, 2) u, v in px
    position: np.ndarray  # (n, 2) x, z in m
    radius: np.ndarray  # px
    rejected_frame: np.ndarray  # frames whose detection was dropped as an outlier
    rejected_pixel: np.ndarray  # (m, 2)
    frames: int  # frames read
    missing: int  # frames without a ball
    fps: float
    time_source: str
    calibration: Any
    width: int
    height: int
    residual_px: float  # robust spread of accepted centres about the local quadratic
    warnings: list[str] = field(default_factory=list)

    @property
    def x(self) -> np.ndarray:
        return self.position[:, 0]

    @property
    def z(self) -> np.ndarray:
        return self.position[:, 1]

    def summary(self) -> dict[str, Any]:
        """Counts, timing and calibration as a JSON-ready dict."""
        return {
            "source": self.source,
            "frames": self.frames,
            "detections": int(len(self.frame) + len(self.rejected_frame)),
            "accepted": int(len(self.frame)),
            "rejected": int(len(self.rejected_frame)),
            "missing": self.missing,
            "fps": self.fps,
            "time_source": self.time_source,
            "t_first": float(self.t[0]),
            "t_last": float(self.t[-1]),
            "ball_radius_px": float(np.median(self.radius)),
            "track_residual_px": self.residual_px,
            "calibration": self.calibration.to_dict(),
            "warnings": list(self.warnings),
        }

    def write_csv(self, path: str) -> None:
        """Plain CSV with ``# key: value`` lines, then ``t (s),x (m),z (m)`` in SI units."""
        with open(path, "w", newline="") as fh:
            fh.write(f"# source: {os.path.basename(self.source)} (spinflight track)\n")
            fh.write(f"# calibration: {self.calibration.describe()}\n")
            fh.write(f"# fps: {self.fps:.10g}\n")
            fh.write(f"# time: {self.time_source}\n")
            fh.write(f"# frames: {self.frames} read, {len(self.frame)} tracked, {len(self.rejected_frame)} rejected, {self.missing} without ball\n")
            fh.write("t (s),x (m),z (m)\n")
            for t, (x, z) in zip(self.t, self.position):
                fh.write(f"{t:.9f},{x:.6f},{z:.6f}\n")


def _local_quadratic_residuals(t: np.ndarray, p: np.ndarray, keep: np.ndarray, window: int) -> np.ndarray:
    """Distance of each point from a quadratic fitted to up to ``window`` kept neighbours on each
    side (the point itself left out); NaN where fewer than four neighbours exist."""
    idx = np.flatnonzero(keep)
    res = np.full(len(t), np.nan)
    pos = {int(j): k for k, j in enumerate(idx)}
    for i in range(len(t)):
        # Neighbours among the kept points, excluding i.
        k = np.searchsorted(idx, i)
        left = idx[max(k - window, 0) : k]
        right_start = k + 1 if i in pos else k
        right = idx[right_start : right_start + window]
        nb = np.concatenate([left, right])
        if len(nb) < 4:
            continue
        tt = t[nb] - t[i]
        a = np.column_stack([np.ones_like(tt), tt, tt * tt])
        coef, *_ = np.linalg.lstsq(a, p[nb], rcond=None)
        res[i] = float(np.hypot(*(p[i] - coef[0])))
    return res


def reject_outliers(
    t: np.ndarray, pixel: np.ndarray, window: int = 5, reject_sigma: float = 6.0, min_reject_px: float = 1.5
) -> tuple[np.ndarray, float]:
    """Mask of centres that follow a locally quadratic path, and the robust residual (px).

    The worst point is dropped first and the residuals recomputed, so one wild detection does
    not condemn its neighbours whose fits it spoiled.
    """
    t = np.asarray(t, dtype=float)
    p = np.asarray(pixel, dtype=float)
    keep = np.ones(len(t), dtype=bool)
    if len(t) < 6:
        return keep, math.nan
    sigma = math.nan
    for _ in range(len(t)):
        res = _local_quadratic_residuals(t, p, keep, window)
        ok = keep & np.isfinite(res)
        if ok.sum() < 4:
            break
        # Leave-one-out residuals of a clean parabola are about 1.2 sigma; MAD -> sigma.
        sigma = 1.4826 * float(np.median(res[ok]))
        limit = max(reject_sigma * sigma, min_reject_px)
        bad = ok & (res > limit)
        if not bad.any():
            break
        # Drop all points that are the worst within their own window, then re-fit.
        worst = []
        for i in np.flatnonzero(bad):
            lo, hi = max(i - window, 0), min(i + window + 1, len(t))
            neighbourhood = np.where(keep[lo:hi] & np.isfinite(res[lo:hi]), res[lo:hi], -np.inf)
            if res[i] >= neighbourhood.max():
                worst.append(i)
        keep[worst] = False
    return keep, sigma


def track_video(
    path: str,
    calibration: Calibration,
    fps: float | None = None,
    settings: DetectorSettings | None = None,
    start: int = 0,
    stop: int | None = None,
    progress: bool | None = None,
    reject_sigma: float = 6.0,
    min_reject_px: float = 1.5,
) -> TrackResult:
    """Track the ball in frames ``start``..``stop-1`` of ``path``.

    ``fps`` overrides the container (slow-motion phone videos often store 240 fps footage as
    30 fps). ``progress``: tqdm bar on stderr (None: only for long videos on a terminal).
    Raises VideoError for unreadable videos and NoBallError when no frame shows the ball.
    """
    settings = settings or DetectorSettings()
    info, total = probe_frames(path, start, stop)
    # Short videos are decoded once and kept in memory; long ones are read twice.
    cached: list[tuple[int, float, np.ndarray]] | None = None
    if 0 < total and total * info.width * info.height * 3 < 512 * 2**20:
        cached = list(iter_frames(path, start, stop))
    background = None
    if settings.method == "background":
        background = median_background(path, start, stop, frames=cached)
    detector = BallDetector(settings, background)
    bar = frame_bar(total, "tracking", progress)
    stamps_all: list[float] = []
    index_all: list[int] = []
    found: list[tuple[int, Detection]] = []
    history: list[tuple[int, float, float]] = []
    try:
        for index, stamp, frame in cached if cached is not None else iter_frames(path, start, stop):
            index_all.append(index)
            stamps_all.append(stamp)
            predicted, gate = None, None
            if len(history) >= 2:
                (i1, u1, v1), (i2, u2, v2) = history[-2], history[-1]
                if index - i2 <= 10:
                    k = (index - i2) / max(i2 - i1, 1)
                    predicted = (u2 + k * (u2 - u1), v2 + k * (v2 - v1))
                    gate = 6.0 * (math.hypot(u2 - u1, v2 - v1) * k + found[-1][1].radius) + 10.0
            det = detector.detect(frame, predicted, gate)
            if det is None and predicted is not None:
                det = detector.detect(frame)
            if det is not None:
                found.append((index, det))
                history.append((index, det.u, det.v))
            bar.update(1)
    finally:
        bar.close()
    if not index_all:
        raise VideoError(f"video {path!r} has no frames in the range {start}..{stop}")
    if not found:
        raise NoBallError(
            f"no ball found in {len(index_all)} frames of {path!r} (method {settings.method}"
            + (f", hue {settings.hue[0]:g}-{settings.hue[1]:g}" if settings.hue else "")
            + f", radius {settings.min_radius:g}-{settings.max_radius:g} px): check --method, --hue, --min-radius/--max-radius"
        )
    index_arr = np.asarray(index_all, dtype=float)
    times, rate, source = frame_times(index_arr, np.asarray(stamps_all, dtype=float), fps, info.fps)
    time_of = dict(zip(index_all, times))
    fi = np.array([f for f, _ in found], dtype=int)
    t = np.array([time_of[f] for f in fi])
    px = np.array([[d.u, d.v] for _, d in found])
    rad = np.array([d.radius for _, d in found])
    keep, sigma = reject_outliers(t, px, reject_sigma=reject_sigma, min_reject_px=min_reject_px)
    if keep.sum() < 1:
        raise NoBallError(f"no consistent ball track in {path!r}")
    warnings = []
    if keep.sum() < 5:
        warnings.append(f"only {int(keep.sum())} frames show the ball: too few to fit a flight")
    world = calibration.pixel_to_world(px[keep])
    return TrackResult(
        source=path,
        frame=fi[keep],
        t=t[keep],
        pixel=px[keep],
        position=world,
        radius=rad[keep],
        rejected_frame=fi[~keep],
        rejected_pixel=px[~keep],
        frames=len(index_all),
        missing=len(index_all) - len(found),
        fps=rate,
        time_source=source,
        calibration=calibration,
        width=info.width,
        height=info.height,
        residual_px=sigma,
        warnings=warnings,
    )


def draw_preview(result: TrackResult, path: str, out: str, frame_index: int | None = None) -> None:
    """Draw the accepted centres (green), rejected ones (red) and the calibration axes on one
    frame (default: the frame with the middle detection) and save it as ``out`` (PNG)."""
    from .detection import require_cv2

    cv2 = require_cv2()
    want = int(result.frame[len(result.frame) // 2]) if frame_index is None else int(frame_index)
    image = None
    for _, _, frame in iter_frames(path, want, want + 1):
        image = frame.copy()
    if image is None:
        raise VideoError(f"video {path!r}: frame {want} cannot be read for the preview")
    # Small videos are enlarged so that the marks can be told apart; marks are drawn with 4x
    # sub-pixel precision (cv2 'shift') so that they sit where the centres are.
    zoom = max(1, int(math.ceil(640 / image.shape[1])))
    if zoom > 1:
        image = cv2.resize(image, None, fx=zoom, fy=zoom, interpolation=cv2.INTER_NEAREST)
    s = 4

    def at(p: np.ndarray) -> np.ndarray:
        # Pixel centres sit at integer coordinates; after enlarging, at zoom*(p + 0.5) - 0.5.
        return np.round((zoom * (np.asarray(p, dtype=float) + 0.5) - 0.5) * (1 << s)).astype(np.int32)

    pts = at(result.pixel)
    cv2.polylines(image, [pts.reshape(-1, 1, 2)], False, (0, 160, 0), 1, cv2.LINE_AA, s)
    for (u, v), r, f in zip(pts, result.radius, result.frame):
        if f == want:
            cv2.circle(image, (int(u), int(v)), int(round(zoom * max(r, 2.0) * (1 << s))), (0, 255, 255), 1, cv2.LINE_AA, s)
        cv2.circle(image, (int(u), int(v)), 2 << s, (0, 220, 0), -1, cv2.LINE_AA, s)
    for u, v in at(result.rejected_pixel) >> s:
        cv2.drawMarker(image, (int(u), int(v)), (0, 0, 255), cv2.MARKER_TILTED_CROSS, 10, 2)
    cal = result.calibration
    o = cal.world_to_pixel(np.array([[0.0, 0.0]]))[0]
    ppm = float(np.mean(cal.pixels_per_metre(o[None, :])))
    length = 0.12 * min(result.width, result.height) / ppm  # axis arrows about 12 % of the frame
    for axis, name in (((length, 0.0), "x"), ((0.0, length), "z")):
        tip = cal.world_to_pixel(np.array([axis]))[0]
        if np.all(np.isfinite(tip)) and np.all(np.isfinite(o)):
            a0, a1 = tuple(int(c) for c in at(o) >> s), tuple(int(c) for c in at(tip) >> s)
            cv2.arrowedLine(image, a0, a1, (255, 120, 0), 2, cv2.LINE_AA, tipLength=0.2)
            cv2.putText(image, name, (a1[0] + 4, a1[1] + 4), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (255, 120, 0), 2, cv2.LINE_AA)
    label = f"frame {want}: {len(result.frame)} tracked, {len(result.rejected_frame)} rejected"
    (tw, th), _ = cv2.getTextSize(label, cv2.FONT_HERSHEY_SIMPLEX, 0.55, 1)
    cv2.rectangle(image, (4, 4), (12 + tw, 14 + th), (40, 40, 40), -1)
    cv2.putText(image, label, (8, 9 + th), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (255, 255, 255), 1, cv2.LINE_AA)
    if not cv2.imwrite(out, image):
        raise OSError(f"cannot write preview image {out!r} (use a .png name in a writable folder)")
