"""Reading video frames and finding the ball in one frame, to a fraction of a pixel.

The ball is separated from the scene either by its difference from a static background (the
median of frames spread through the video; the ball moves, so it vanishes from the median) or by
its colour in HSV. The centre is the centroid of a soft matte: 1 inside the ball, the fraction
of the pixel the ball covers on its rim (estimated by projecting the pixel's colour onto the line
from the local background colour to the ball colour). Textures and seams inside the ball do not
move the centre; anti-aliased and motion-blurred rims are weighed by how much ball they hold.
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass
from typing import Any, Iterator

import numpy as np

INSTALL_HINT = 'video analysis needs OpenCV: pip install "spinflight[video]" (or opencv-python-headless)'

#: Hue range of an optic-yellow tennis ball in OpenCV's 0-180 hue scale.
TENNIS_HUE = (20.0, 50.0)


def require_cv2() -> Any:
    """Import OpenCV, or fail with how to install it (``import spinflight`` never needs it)."""
    try:
        import cv2
    except ImportError as exc:  # pragma: no cover - exercised only without OpenCV
        raise ModuleNotFoundError(INSTALL_HINT) from exc
    return cv2


class VideoError(ValueError):
    """A video that cannot be opened or decoded."""


class NoBallError(ValueError):
    """No frame of the video shows a ball that the detector accepts."""


@dataclass(frozen=True)
class VideoInfo:
    """What the container says: size, frame count (0 when unknown), frame rate (NaN when unknown).

    ``rotation``: degrees (0, 90, 180 or 270, clockwise) by which the reader turned the stored
    frames to show them upright, as the file's display-matrix flag asks (a phone filming in
    portrait stores landscape sensor frames and this flag). Width, height and every pixel
    coordinate are those of the turned frames, as a player shows them."""

    path: str
    width: int
    height: int
    frame_count: int
    fps: float
    codec: str
    rotation: int = 0


#: File signatures of still-image formats that OpenCV would open as a one-frame "video".
_IMAGE_MAGIC = ((b"\x89PNG\r\n\x1a\n", "PNG"), (b"\xff\xd8\xff", "JPEG"), (b"BM", "BMP"), (b"GIF8", "GIF"),
                (b"II*\x00", "TIFF"), (b"MM\x00*", "TIFF"))


def still_image_kind(path: str) -> str:
    """The image format ("PNG", ...) when ``path`` holds a still image, else ""."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(12)
    except OSError:
        return ""
    for magic, name in _IMAGE_MAGIC:
        if head.startswith(magic):
            return name
    if head[:4] == b"RIFF" and head[8:12] == b"WEBP":
        return "WebP"
    return ""


def open_video(path: str) -> tuple[Any, VideoInfo]:
    """Open ``path`` with OpenCV; raise VideoError naming the file when it cannot be decoded."""
    cv2 = require_cv2()
    if not os.path.exists(path):
        raise VideoError(f"video {path!r}: no such file")
    if os.path.isdir(path):
        raise VideoError(f"video {path!r} is a directory, not a video file")
    kind = still_image_kind(path)
    if kind:
        raise VideoError(
            f"video {path!r} is a still image ({kind}), not a video: track and spin read the frames "
            "of a video file (AVI, MP4, MOV...); chessboard photos go to 'spinflight calibrate'"
        )
    cap = cv2.VideoCapture(path)
    if not cap.isOpened():
        raise VideoError(f"video {path!r} cannot be opened: not a video format OpenCV can decode")
    ok, frame = cap.read()
    if not ok or frame is None:
        cap.release()
        raise VideoError(f"video {path!r} has no decodable frames")
    fourcc = int(cap.get(cv2.CAP_PROP_FOURCC))
    codec = "".join(chr((fourcc >> (8 * i)) & 0xFF) for i in range(4)).strip("\x00 ") if fourcc > 0 else ""
    fps = float(cap.get(cv2.CAP_PROP_FPS))
    # OpenCV's FFmpeg reader applies the display rotation by default and reports it.
    turned = 0
    if getattr(cv2, "CAP_PROP_ORIENTATION_META", None) is not None and cap.get(cv2.CAP_PROP_ORIENTATION_AUTO) != 0:
        meta = cap.get(cv2.CAP_PROP_ORIENTATION_META)
        turned = int(round(meta)) % 360 if math.isfinite(meta) and int(round(meta)) % 90 == 0 else 0
    info = VideoInfo(
        path=path,
        width=int(frame.shape[1]),
        height=int(frame.shape[0]),
        frame_count=max(int(cap.get(cv2.CAP_PROP_FRAME_COUNT)), 0),
        fps=fps if math.isfinite(fps) and fps > 0 else math.nan,
        codec=codec,
        rotation=turned,
    )
    # Start again from a fresh capture rather than seeking back: seeking trusts the container's
    # index and frame count, which can be wrong (a frame would be skipped).
    cap.release()
    cap = cv2.VideoCapture(path)
    return cap, info


def iter_frames(path: str, start: int = 0, stop: int | None = None) -> Iterator[tuple[int, float, np.ndarray]]:
    """Yield (index, container timestamp in s or NaN, BGR frame) for frames start..stop-1."""
    cv2 = require_cv2()
    cap, _ = open_video(path)
    try:
        index = 0
        while stop is None or index < stop:
            ok, frame = cap.read()
            if not ok:
                break
            if index >= start:
                ms = cap.get(cv2.CAP_PROP_POS_MSEC)
                yield index, (ms / 1000.0 if math.isfinite(ms) else math.nan), frame
            index += 1
    finally:
        cap.release()


def probe_frames(path: str, start: int, stop: int | None) -> tuple[VideoInfo, int]:
    """Check the frame range ``start``..``stop-1`` and open ``path`` for its size and rate.

    Returns the container's information and the number of frames the range should hold (0 or
    less when the container does not know its length)."""
    if start < 0 or (stop is not None and stop <= start):
        raise ValueError(f"frame range start = {start}, stop = {stop} is not allowed: need 0 <= start < stop")
    cap, info = open_video(path)
    cap.release()
    count = info.frame_count if stop is None else min(stop, info.frame_count)
    return info, count - start


def frame_bar(total: int, desc: str, progress: bool | None) -> Any:
    """A tqdm progress bar over ``total`` frames on stderr (``progress=None``: shown only for
    long videos on a terminal)."""
    from tqdm import tqdm

    show = progress if progress is not None else (total > 300 and sys.stderr.isatty())
    return tqdm(total=total if total > 0 else None, unit="frame", desc=desc, disable=not show, leave=False)


def frame_times(
    index: np.ndarray, stamps: np.ndarray, fps: float | None, container_fps: float
) -> tuple[np.ndarray, float, str]:
    """Times (s) of frames ``index``: from a given ``fps``, else the container's timestamps when
    they increase, else its frame rate. Returns (times, frame rate, where the times came from)."""
    if fps is not None:
        if not (math.isfinite(fps) and fps > 0):
            raise ValueError(f"fps = {fps!r} is not allowed: it must be > 0 and finite")
        return index / fps, fps, "frame index / --fps"
    if np.all(np.isfinite(stamps)) and len(stamps) > 2 and np.all(np.diff(stamps) > 0):
        even = even_in_ticks(index, stamps, container_fps)
        if even is not None:
            return even, 1.0 / float(np.median(np.diff(even) / np.diff(index))), "container timestamps (even rate, " \
                "read through their 1 ms rounding)"
        return stamps.copy(), 1.0 / float(np.median(np.diff(stamps))), "container timestamps"
    if math.isfinite(container_fps) and container_fps > 0:
        return index / container_fps, container_fps, "frame index / container frame rate"
    raise ValueError("the video has no usable timestamps or frame rate: give --fps")


#: Containers that store times in whole milliseconds (Matroska/WebM, AVI's index, some muxers).
TICK = 1e-3


def even_in_ticks(index: np.ndarray, stamps: np.ndarray, rate: float = math.nan) -> np.ndarray | None:
    """The times of an even frame rate stored in whole milliseconds (Matroska's default): 30 fps
    becomes 0, 33, 67, 100 ms, up to half a millisecond off, which at 1000 px/s is half a
    pixel of scatter along the flight. When every stamp is a whole millisecond and a line in
    the frame index passes within half a millisecond (and a bit) of all of them, the line's
    times; else None (a variable frame rate, or times stored finer, are kept as stored). The
    line's slope is the container's frame ``rate`` when the stamps allow it (a fitted slope is
    off by the rounding's leverage), its offset the middle of the rounding's range."""
    if len(stamps) < 4:
        return None
    ticks = stamps / TICK
    if float(np.max(np.abs(ticks - np.round(ticks)))) > 1e-6:
        return None
    a = np.column_stack([np.ones(len(index)), index - index[0]])
    coef, *_ = np.linalg.lstsq(a, stamps, rcond=None)
    if coef[1] <= 2 * TICK or float(np.max(np.abs(stamps - a @ coef))) > 0.5 * TICK + 1e-6:
        return None
    if math.isfinite(rate) and rate > 0:
        rest = stamps - (index - index[0]) / rate
        if float(np.ptp(rest)) <= TICK + 1e-6:
            return (index - index[0]) / rate + 0.5 * (float(rest.max()) + float(rest.min()))
    return a @ coef


def median_background(
    path: str, start: int = 0, stop: int | None = None, samples: int = 41, frames: Any = None,
    budget: int | None = None,
) -> np.ndarray:
    """Median of up to ``samples`` frames spread evenly over the range (one sequential pass),
    holding at most ``budget`` bytes of frames (see background.py). ``frames``: an iterable of
    (index, timestamp, frame) to use instead of reading ``path``."""
    from .background import DEFAULT_BUDGET, median_of

    source = iter_frames(path, start, stop) if frames is None else frames
    image, _ = median_of(source, start, samples, DEFAULT_BUDGET if budget is None else budget)
    if image is None:
        raise VideoError(f"video {path!r} has no frames in the range {start}..{'end' if stop is None else stop - 1}")
    return image


@dataclass(frozen=True)
class DetectorSettings:
    """How the ball is told apart from the scene.

    method: "background" (difference from the median frame; the camera must not move) or
    "color" (HSV thresholds). hue: OpenCV hue range 0-180 the ball must have (required for
    "color", an optional gate for "background"; a range with low > high wraps through red).
    threshold: colour difference (0-255) that counts as ball; default from the frame's noise.
    min_radius, max_radius: accepted ball sizes in pixels (of a circle of the same area).
    """

    method: str = "background"
    hue: tuple[float, float] | None = None
    min_saturation: float = 70.0
    min_value: float = 60.0
    threshold: float | None = None
    min_radius: float = 1.5
    max_radius: float = 80.0

    def __post_init__(self) -> None:
        if self.method not in ("background", "color"):
            raise ValueError(f"method = {self.method!r} is not allowed: choose 'background' or 'color'")
        if self.method == "color" and self.hue is None:
            object.__setattr__(self, "hue", TENNIS_HUE)
        if self.hue is not None:
            lo, hi = self.hue
            if not (0 <= lo <= 180 and 0 <= hi <= 180):
                raise ValueError(f"hue = {self.hue!r} is not allowed: both ends must be in 0..180 (OpenCV hue)")
        for name in ("min_saturation", "min_value"):
            v = getattr(self, name)
            if not (0 <= v <= 255):
                raise ValueError(f"{name} = {v!r} is not allowed: it must be in 0..255")
        if self.threshold is not None and not (0 < self.threshold < 255):
            raise ValueError(f"threshold = {self.threshold!r} is not allowed: it must be in (0, 255)")
        if not (0 < self.min_radius < self.max_radius):
            raise ValueError(
                f"min_radius = {self.min_radius!r} px, max_radius = {self.max_radius!r} px: need 0 < min < max"
            )


@dataclass(frozen=True)
class Detection:
    """The ball in one frame: sub-pixel centre (u right, v down, px), equivalent radius (px),
    matte area (px^2) and contrast against the background (0-255)."""

    u: float
    v: float
    radius: float
    area: float
    contrast: float


def _hue_mask(cv2: Any, hsv: np.ndarray, s: DetectorSettings) -> np.ndarray:
    lo, hi = s.hue  # type: ignore[misc]
    smin, vmin = int(s.min_saturation), int(s.min_value)
    if lo <= hi:
        return cv2.inRange(hsv, (int(math.floor(lo)), smin, vmin), (int(math.ceil(hi)), 255, 255))
    a = cv2.inRange(hsv, (int(math.floor(lo)), smin, vmin), (180, 255, 255))
    b = cv2.inRange(hsv, (0, smin, vmin), (int(math.ceil(hi)), 255, 255))
    return cv2.bitwise_or(a, b)


def _hue_inside(h: float, hue: tuple[float, float]) -> bool:
    lo, hi = hue
    return lo <= h <= hi if lo <= hi else (h >= lo or h <= hi)


class BallDetector:
    """Finds the ball in frames of one video; holds the background and the noise level."""

    def __init__(self, settings: DetectorSettings, background: np.ndarray | None = None) -> None:
        self.cv2 = require_cv2()
        self.settings = settings
        if settings.method == "background" and background is None:
            raise ValueError("the background method needs a background frame")
        self.background = None if background is None else background.astype(np.float32)
        self._background_u8 = background
        self._threshold: float | None = settings.threshold

    def _difference(self, frame: np.ndarray) -> np.ndarray:
        cv2 = self.cv2
        b, g, r = cv2.split(cv2.absdiff(frame, self._background_u8))
        d = cv2.max(cv2.max(b, g), r)
        if self._threshold is None:
            # Most of the frame is background: its median difference measures the noise.
            noise = float(np.median(d))
            self._threshold = max(12.0, 5.0 * noise)
        return d

    def candidates(self, frame: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Binary ball mask, connected-component labels and stats for one frame."""
        cv2 = self.cv2
        s = self.settings
        if s.method == "background":
            d = self._difference(frame)
            mask = (d > 2.0 * self._threshold).astype(np.uint8) * 255  # type: ignore[operator]
        else:
            mask = _hue_mask(cv2, cv2.cvtColor(frame, cv2.COLOR_BGR2HSV), s)
        n, labels, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
        return mask, labels, stats

    def detect(self, frame: np.ndarray, predicted: tuple[float, float] | None = None, gate: float | None = None) -> Detection | None:
        """The ball in ``frame``, or None. With ``predicted`` (u, v), the candidate nearest to it
        within ``gate`` px is taken; otherwise the largest acceptable candidate."""
        cv2 = self.cv2
        s = self.settings
        mask, labels, stats = self.candidates(frame)
        h, w = mask.shape
        amin = 0.5 * math.pi * s.min_radius**2
        amax = 3.0 * math.pi * s.max_radius**2
        best: tuple[float, int] | None = None
        hsv = None
        for k in range(1, len(stats)):
            x0, y0, bw, bh, area = (int(v) for v in stats[k])
            if not (amin <= area <= amax):
                continue
            # A ball cut by the image border has a biased centre: skip it.
            if x0 <= 0 or y0 <= 0 or x0 + bw >= w or y0 + bh >= h:
                continue
            if s.hue is not None and s.method == "background":
                if hsv is None:
                    hsv = cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)
                sel = labels[y0 : y0 + bh, x0 : x0 + bw] == k
                px = hsv[y0 : y0 + bh, x0 : x0 + bw][sel]
                if not _hue_inside(float(np.median(px[:, 0])), s.hue) or np.median(px[:, 1]) < s.min_saturation:
                    continue
            if predicted is not None:
                cu, cv_ = x0 + bw / 2, y0 + bh / 2
                dist = math.hypot(cu - predicted[0], cv_ - predicted[1])
                if gate is not None and dist > gate:
                    continue
                score = dist
            else:
                score = -area
            if best is None or score < best[0]:
                best = (score, k)
        if best is None:
            return None
        return self._refine(frame, labels, stats, best[1])

    def _refine(self, frame: np.ndarray, labels: np.ndarray, stats: np.ndarray, k: int) -> Detection | None:
        cv2 = self.cv2
        x0, y0, bw, bh, _ = (int(v) for v in stats[k])
        pad = 3
        h, w = labels.shape
        xa, ya = max(x0 - pad, 0), max(y0 - pad, 0)
        xb, yb = min(x0 + bw + pad, w), min(y0 + bh + pad, h)
        comp = (labels[ya:yb, xa:xb] == k).astype(np.uint8)
        # Fill holes (seams, markers, specular spots) so that texture cannot pull the centre.
        contours, _ = cv2.findContours(comp, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        filled = np.zeros_like(comp)
        cv2.drawContours(filled, contours, -1, 1, thickness=-1)
        core = cv2.erode(filled, np.ones((3, 3), np.uint8))
        band = cv2.dilate(filled, np.ones((5, 5), np.uint8)) & (1 - core)
        roi = frame[ya:yb, xa:xb].astype(np.float32)
        if self.background is not None:
            bg = self.background[ya:yb, xa:xb]
        else:
            # Colour method: the local background is the median of the pixels just outside.
            outer = cv2.dilate(filled, np.ones((9, 9), np.uint8)) & (1 - cv2.dilate(filled, np.ones((5, 5), np.uint8)))
            ring = roi[outer.astype(bool)]
            if len(ring) < 4:
                return None
            bg = np.broadcast_to(np.median(ring, axis=0), roi.shape)
        inner = core.astype(bool) if core.any() else filled.astype(bool)
        ball = np.median(roi[inner], axis=0)
        contrast = float(np.linalg.norm(ball - np.median(bg[inner], axis=0)))
        if contrast < 1.0:
            return None
        # The ball colour next to each rim pixel (shading and texture vary over the ball): the
        # mean of the nearby core pixels, by a normalised box filter.
        weight = cv2.blur(inner.astype(np.float32), (5, 5))
        local = cv2.blur(roi * inner[:, :, None], (5, 5))
        local = np.where(weight[:, :, None] > 1e-3, local / np.maximum(weight, 1e-3)[:, :, None], ball)
        # Fraction of ball in each rim pixel: its colour along the background -> ball line.
        span = local - bg
        span2 = np.maximum(np.einsum("ijc,ijc->ij", span, span), 1.0)
        alpha = np.einsum("ijc,ijc->ij", roi - bg, span) / span2
        alpha = np.clip(alpha, 0.0, 1.0) * band
        alpha = np.where(core.astype(bool), 1.0, alpha)
        total = float(alpha.sum())
        if total <= 0:
            return None
        yy, xx = np.mgrid[ya:yb, xa:xb]
        u = float((alpha * xx).sum() / total)
        v = float((alpha * yy).sum() / total)
        return Detection(u=u, v=v, radius=math.sqrt(total / math.pi), area=total, contrast=contrast)
