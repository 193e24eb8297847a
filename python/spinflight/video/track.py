"""Track the ball through a side-on video and write (t, x, z) in metres for ``compare``/``fit``.

1. The background (background.py) is estimated within a memory budget; frames are decoded once
   and kept for the second pass only while they fit in that budget (never trusting the
   container's frame count).
2. In every frame each blob that differs from the background is a candidate, measured on a soft
   matte and scored by ball-likeness (candidates.py); a motion-blurred ball is a capsule whose
   centroid is the centre at mid-exposure.
3. The flight is the chain of candidates most consistent with ballistic motion
   (association.py): RANSAC over quadratics in time, then gated growth. Frames without a
   credible ball stay empty and are reported; each frame's candidates and the chosen one's
   score are kept in ``TrackResult.frame_table``.
4. Centres are undistorted (``camera``, lens.py), moved to the scale's plane (``plane_offset``)
   and mapped to metres with the calibration (calibration.py); time comes from a given frame
   rate or the container's timestamps. A last local-parabola test drops centres that do not
   follow the flight (``reject_outliers``).

Without an expected ball size (``ball_radius`` px or ``ball_diameter`` m with the calibration),
the size term is learnt: a first chain is chosen without it, and its median radius is the
expectation for a second choice.
"""

from __future__ import annotations

import math
import os
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Iterator

import numpy as np

from .association import Candidates, TrackChooser
from .background import DEFAULT_BUDGET, BackgroundSpec, RunningBackground, median_of
from .calibration import Calibration
from .candidates import Candidate, CandidateFinder
from .colour import BallColour, sample_colour
from .detection import NoBallError, VideoError, frame_bar, frame_times, iter_frames, probe_frames, require_cv2
from .interlace import COMBED, combing, fields_of
from .light import unband

#: Memory (bytes) a track may use for decoded frames: half for the background's samples, half
#: to keep the frames for the detection pass (beyond it they are decoded again).
DEFAULT_MEMORY = 2 * DEFAULT_BUDGET


#: Longest time (s) a flight is followed out of view (above the frame) and picked up again.
MAX_AWAY_S = 1.5


@dataclass(frozen=True)
class TrackSettings:
    """How the ball is found and followed (all optional).

    method: "background" (difference from the background) or "color" (the ball's colour only).
    colour: the ball's colour (a score factor with "background", the mask with "color");
    colour_sample: (u, v, frame) to take it from the video instead. threshold: colour difference
    0-255 counted as foreground (default from the noise). min_radius/max_radius: px.
    ball_radius: expected radius in px, or ball_diameter in m (converted with the calibration).
    roi: (x0, y0, x1, y1) px, the only region searched; ignore: uint8 image, nonzero where
    nothing may be found (``--mask``). seed: (u, v, frame or None), the ball in one frame.
    background: median, running or first:N. max_gap: empty frames that end a flight (default
    0.04 s of frames, at least 3). memory: bytes of frames held. stabilise: undo a hand-held
    camera's shake, each frame lined up with the background (when frames spread over the clip
    show that the camera moves).
    """

    method: str = "background"
    colour: BallColour | None = None
    colour_sample: tuple[float, float, int] | None = None
    threshold: float | None = None
    min_radius: float = 1.5
    max_radius: float = 80.0
    ball_radius: float | None = None
    ball_diameter: float | None = None
    roi: tuple[int, int, int, int] | None = None
    ignore: np.ndarray | None = None
    seed: tuple[float, float, int | None] | None = None
    background: BackgroundSpec = field(default_factory=BackgroundSpec)
    max_gap: int | None = None
    memory: int = DEFAULT_MEMORY
    stabilise: bool = True

    def __post_init__(self) -> None:
        if self.method not in ("background", "color"):
            raise ValueError(f"method = {self.method!r} is not allowed: choose 'background' or 'color'")
        if self.method == "color" and self.colour is None and self.colour_sample is None:
            object.__setattr__(self, "colour", BallColour(32.0, 170.0, 220.0, name="yellow"))
        if self.threshold is not None and not (0 < self.threshold < 255):
            raise ValueError(f"threshold = {self.threshold!r} is not allowed: it must be in (0, 255)")
        if not (0 < self.min_radius < self.max_radius):
            raise ValueError(f"min_radius = {self.min_radius!r} px, max_radius = {self.max_radius!r} px: need 0 < min < max")
        for name in ("ball_radius", "ball_diameter"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v!r} is not allowed: it must be > 0")
        if self.roi is not None:
            x0, y0, x1, y1 = self.roi
            if not (0 <= x0 < x1 and 0 <= y0 < y1):
                raise ValueError(f"roi = {','.join(str(c) for c in self.roi)} is not allowed: need 0 <= X0 < X1 and 0 <= Y0 < Y1")
        if self.max_gap is not None and self.max_gap < 1:
            raise ValueError(f"max_gap = {self.max_gap!r} is not allowed: it must be >= 1 frame")
        if self.memory < 16 * 2**20:
            raise ValueError(f"memory = {self.memory / 2**20:.3g} MiB is not allowed: give at least 16 MiB")


def read_mask(path: str, width: int, height: int) -> np.ndarray:
    """A mask image (nonzero = ignore) of the video's size as uint8."""
    cv2 = require_cv2()
    if not os.path.exists(path):
        raise ValueError(f"--mask {path!r}: no such file")
    img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
    if img is None:
        raise ValueError(f"--mask {path!r} cannot be read as an image (use a PNG)")
    if img.shape != (height, width):
        raise ValueError(f"--mask {path!r} is {img.shape[1]}x{img.shape[0]} px but the video is {width}x{height}: draw it on a frame of the video")
    return (img > 127).astype(np.uint8)


def _ignore_image(settings: TrackSettings, width: int, height: int) -> np.ndarray | None:
    ignore = None
    if settings.ignore is not None:
        ignore = np.asarray(settings.ignore)
        if ignore.shape != (height, width):
            raise ValueError(f"mask is {ignore.shape[1]}x{ignore.shape[0]} px but the video is {width}x{height}")
        ignore = (ignore != 0).astype(np.uint8)
    if settings.roi is not None:
        x0, y0, x1, y1 = settings.roi
        if x0 >= width or y0 >= height:
            raise ValueError(f"roi = {x0},{y0},{x1},{y1} lies outside the {width}x{height} video")
        outside = np.ones((height, width), np.uint8)
        outside[y0 : min(y1, height), x0 : min(x1, width)] = 0
        ignore = outside if ignore is None else np.maximum(ignore, outside)
    return ignore


#: Smallest camera shift (px) worth undoing.
MIN_SHIFT = 0.25


class Steadier:
    """Undoes a hand-held camera's shake: the motion of a frame against the background, lined
    up backwards before the frame is compared with it. The shift comes from phase correlation
    of the grey images (on at most 640 px of width); a hand also turns the camera about its
    axis, so the shift is refined to a rotation and shift by ECC alignment (OpenCV's
    findTransformECC, Euclidean motion, on at most 320 px of width, over the pixels that agree
    with the background once shifted) where that moves some corner of the frame by MIN_SHIFT
    more than the shift alone. (A zoom, the camera moving along its axis, is not undone: an
    affine ECC fit was pulled by the scene and biased the scale.) Frames spread over the
    clip are checked first (:meth:`refine`); a steady camera is left alone and costs nothing
    more."""

    def __init__(self, cv2: Any, background: np.ndarray) -> None:
        self.cv2 = cv2
        h, w = background.shape[:2]
        self.shape = (h, w)
        self.factor = max(1.0, w / 640.0)
        self.size = (int(round(w / self.factor)), int(round(h / self.factor)))
        self.reference = self._grey(background)
        self.background = background
        self.window = cv2.createHanningWindow(self.size, cv2.CV_32F)
        self.ecc_factor = max(1.0, w / 320.0)
        self.ecc_size = (int(round(w / self.ecc_factor)), int(round(h / self.ecc_factor)))
        self.ecc_reference = self._small(background)
        self.shifts: dict[int, tuple[float, float]] = {}

    def _grey(self, img: np.ndarray) -> np.ndarray:
        g = self.cv2.cvtColor(img, self.cv2.COLOR_BGR2GRAY) if img.ndim == 3 else img
        if self.factor > 1.0:
            g = self.cv2.resize(g, self.size, interpolation=self.cv2.INTER_AREA)
        return g.astype(np.float32)

    def _small(self, img: np.ndarray) -> np.ndarray:
        g = self.cv2.cvtColor(img, self.cv2.COLOR_BGR2GRAY) if img.ndim == 3 else img
        if self.ecc_factor > 1.0:
            g = self.cv2.resize(g, self.ecc_size, interpolation=self.cv2.INTER_AREA)
        return g.astype(np.float32)

    def shift(self, frame: np.ndarray) -> tuple[float, float]:
        (dx, dy), _ = self.cv2.phaseCorrelate(self.reference, self._grey(frame), self.window)
        return dx * self.factor, dy * self.factor

    def motion(self, frame: np.ndarray) -> np.ndarray:
        """The 2 x 3 map (a rotation and a shift) from background pixels to the frame's."""
        cv2 = self.cv2
        dx, dy = self.shift(frame)
        warp = np.array([[1.0, 0.0, dx], [0.0, 1.0, dy]])
        small = warp.astype(np.float32).copy()
        small[:, 2] /= self.ecc_factor
        grey = self._small(frame)
        # What moves by itself (an arm, a person, the ball) would pull the alignment: only
        # pixels that agree with the background once shifted are used.
        ref_here = cv2.warpAffine(self.ecc_reference, small, self.ecc_size, borderMode=cv2.BORDER_REPLICATE)
        diff = cv2.absdiff(grey, ref_here)
        still = (diff < max(8.0, 4.0 * float(np.median(diff)))).astype(np.uint8)
        still = cv2.erode(still, np.ones((7, 7), np.uint8))
        try:
            criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 40, 1e-5)
            _, small = cv2.findTransformECC(self.ecc_reference, grey, small, cv2.MOTION_EUCLIDEAN, criteria, still, 1)
        except cv2.error:
            return warp  # ECC did not converge (a frame mostly covered): the shift alone
        # Back to full size: pixel centres sit at integer coordinates at both sizes, so
        # p = f (q + 1/2) - 1/2, and q' = A q + t becomes p' = A p + f t + (f - 1)/2 (1 - A 1).
        affine = small.astype(np.float64)
        f = self.ecc_factor
        affine[:, 2] = f * affine[:, 2] + 0.5 * (f - 1.0) * (1.0 - affine[:, :2].sum(axis=1))
        if self.displacement(affine, warp) < MIN_SHIFT:
            return warp
        return affine

    def displacement(self, a: np.ndarray, b: np.ndarray | None = None) -> float:
        """Largest movement (px) of a frame corner between two motions (or against none)."""
        h, w = self.shape
        corners = np.array([[0.0, 0.0, 1.0], [w - 1.0, 0.0, 1.0], [0.0, h - 1.0, 1.0], [w - 1.0, h - 1.0, 1.0]])
        other = corners[:, :2] if b is None else corners @ b.T
        return float(np.max(np.hypot(*(corners @ a.T - other).T)))

    def refine(self, frames: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray] | None:
        """A sharper background from ``frames`` lined up with this one: the median of a shaken
        camera's frames is blurred by the shake, which spoils both the motions and the
        comparison. None when the frames do not move (a steady camera)."""
        from .background import banded_median
        from .light import banding

        # Bands of light (mains flicker under a rolling shutter) roll between frames: each
        # frame's motion is judged with its bands evened out, or they would be lined up.
        even = []
        for f in frames:
            band = banding(f, self.background) if f.shape == self.background.shape else None
            even.append(f if band is None else unband(f, *band))
        shifts = [self.shift(f) for f in even]
        if not shifts or max(math.hypot(*d) for d in shifts) < 2 * MIN_SHIFT:
            return None
        aligned = [self.steady(f, self.motion(g)) for f, g in zip(frames, even)]
        med, mad = banded_median(aligned, spread=True)
        return med, mad

    def steady(self, frame: np.ndarray, motion: np.ndarray) -> np.ndarray:
        """The frame lined up with the background, given its motion (:meth:`motion`)."""
        h, w = frame.shape[:2]
        return self.cv2.warpAffine(frame, np.asarray(motion, dtype=np.float64), (w, h),
                                   flags=self.cv2.INTER_LINEAR | self.cv2.WARP_INVERSE_MAP,
                                   borderMode=self.cv2.BORDER_REPLICATE)


#: Frames spread over the clip that tell whether the camera shakes (and, if so, make its
#: lined-up background).
SHAKE_SAMPLES = 15


def _spread_frames(cache: "FrameCache", path: str, start: int, stop: int | None, total: int, count: int) -> list[np.ndarray]:
    """Up to ``count`` frames spread over the range (from memory when the cache holds them)."""
    if cache.complete and cache.kept:
        kept = cache.kept
        pick = np.unique(np.linspace(0, len(kept) - 1, min(count, len(kept))).round().astype(int))
        return [kept[i][2] for i in pick]
    stride = max(1, total // count) if total > 0 else 1
    out = []
    for index, _, frame in cache.read():
        if (index - start) % stride == 0:
            out.append(frame)
            if len(out) >= count:
                break
    return out


class FrameCache:
    """Frames of one range, decoded once and kept while they fit in ``budget`` bytes."""

    def __init__(self, path: str, start: int, stop: int | None, budget: int, first_field: int | None = None) -> None:
        self.path, self.start, self.stop, self.budget = path, start, stop, budget
        self.first_field = first_field  # None: frames; 0 or 1: two field images per frame, that parity first
        self.kept: list[tuple[int, float, np.ndarray]] | None = []
        self.complete = False
        self._bytes = 0

    def read(self) -> Iterator[tuple[int, float, np.ndarray]]:
        """Decode the range: frames, or their fields (indices 2 frame + 0/1 in time order)."""
        items = iter_frames(self.path, self.start, self.stop)
        return items if self.first_field is None else fields_of(require_cv2(), items, self.first_field)

    def first_pass(self, limit: int | None = None) -> Iterator[tuple[int, float, np.ndarray]]:
        read = 0
        for item in self.read():
            if self.kept is not None:
                self._bytes += item[2].nbytes
                if self._bytes <= self.budget:
                    self.kept.append(item)
                else:
                    self.kept = None  # over budget: the detection pass decodes again
            yield item
            read += 1
            if limit is not None and read >= limit:
                return
        self.complete = self.kept is not None

    def frames(self) -> Iterator[tuple[int, float, np.ndarray]]:
        if self.complete and self.kept is not None:
            # Hand the frames over and release each one once used.
            kept, self.kept = deque(self.kept), None
            while kept:
                yield kept.popleft()
        else:
            self.kept = None
            yield from self.read()


@dataclass
class TrackResult:
    """A tracked flight. Arrays are per tracked frame unless named otherwise.

    ``pixel`` holds the measured centres in the video's pixels; ``ideal_pixel`` the same after
    undistortion and the plane-offset correction (what the calibration maps to metres).
    ``frame_table``: one record per frame read (status "ball", "empty", "outlier", "hidden":
    the ball partly hidden, its centre biased, see :func:`partly_hidden`, or "repeat": the
    frame copies the one before, see :func:`copies`; the number
    of candidates, the chosen one's measures and score, the best score of the others)."""

    source: str
    frame: np.ndarray
    t: np.ndarray
    pixel: np.ndarray
    position: np.ndarray
    radius: np.ndarray
    rejected_frame: np.ndarray  # frames whose candidates were all refused (clutter only) or an outlier
    rejected_pixel: np.ndarray
    frames: int
    missing: int  # frames without any candidate
    fps: float
    time_source: str
    calibration: Any
    width: int
    height: int
    residual_px: float
    warnings: list[str] = field(default_factory=list)
    ideal_pixel: np.ndarray | None = None
    score: np.ndarray | None = None
    streak: np.ndarray | None = None  # (n, 2) length px, direction deg
    frame_table: list[dict[str, Any]] = field(default_factory=list)
    expected_radius: float | None = None
    expected_radius_source: str = ""
    threshold: float = math.nan
    background: str = ""
    camera: Any = None
    plane_scale: float = 1.0
    marks: np.ndarray | None = None  # calibration points in the video's pixels
    rolling_shutter: float = 0.0  # readout time (s) the centres' times were corrected for
    readout_axis: str = "rows"
    rotation: int = 0  # degrees clockwise the reader turned the stored frames (the file's display flag)
    clock_jumps: list[dict[str, Any]] = field(default_factory=list)  # see _mend_clock
    interlaced: bool = False  # the ball is combed: the frames weave two fields (interlace.py)
    fields: str = ""  # "top"/"bottom": tracked as fields, that one first ("frame" then counts fields)

    @property
    def x(self) -> np.ndarray:
        return self.position[:, 0]

    @property
    def z(self) -> np.ndarray:
        return self.position[:, 1]

    @property
    def empty_frames(self) -> list[int]:
        return [int(r["frame"]) for r in self.frame_table if r["status"] != "ball"]

    def summary(self) -> dict[str, Any]:
        """Counts, timing and calibration as a JSON-ready dict."""
        return {
            "source": self.source,
            "frames": self.frames,
            "accepted": int(len(self.frame)),
            "rejected": int(len(self.rejected_frame)),
            "missing": self.missing,
            "empty_frames": _ranges(self.empty_frames),
            "first_tracked_frame": int(self.frame[0]),
            "last_tracked_frame": int(self.frame[-1]),
            "fps": self.fps,
            "time_source": self.time_source,
            "t_first": float(self.t[0]),
            "t_last": float(self.t[-1]),
            "ball_radius_px": float(np.median(self.radius)),
            "expected_radius_px": self.expected_radius,
            "expected_radius_from": self.expected_radius_source,
            "median_score": float(np.median(self.score)) if self.score is not None else None,
            "max_streak_px": float(self.streak[:, 0].max()) if self.streak is not None else None,
            "threshold": self.threshold,
            "background": self.background,
            "track_residual_px": self.residual_px,
            "calibration": self.calibration.to_dict(),
            "camera": None if self.camera is None else self.camera.to_dict(),
            "plane_scale": self.plane_scale,
            "rolling_shutter_s": self.rolling_shutter,
            "readout_axis": self.readout_axis,
            "rotation_deg": self.rotation,
            "clock_jumps": [dict(j) for j in self.clock_jumps],
            "interlaced": self.interlaced,
            "fields": self.fields or None,
            "warnings": list(self.warnings),
        }

    def write_csv(self, path: str) -> None:
        """Plain CSV with ``# key: value`` lines, then ``t (s),x (m),z (m)`` in SI units."""
        with open(path, "w", newline="") as fh:
            fh.write(f"# source: {os.path.basename(self.source)} (spinflight track)\n")
            fh.write(f"# calibration: {self.calibration.describe()}\n")
            if self.camera is not None:
                fh.write(f"# lens: undistorted with k1 {self.camera.distortion[0]:.6g}, k2 {self.camera.distortion[1]:.6g}\n")
            if self.plane_scale != 1.0:
                fh.write(f"# plane offset: scale x {self.plane_scale:.6g}\n")
            fh.write(f"# fps: {self.fps:.10g}\n")
            fh.write(f"# time: {self.time_source}\n")
            if self.fields:
                fh.write(f"# fields: interlaced, tracked field by field ({self.fields} field first); frame numbers count fields\n")
            if self.rolling_shutter != 0.0:
                fh.write(f"# rolling shutter: readout {self.rolling_shutter:.6g} s along the {self.readout_axis}, "
                         "each time that of the ball's row\n")
            fh.write(f"# frames: {self.frames} read, {len(self.frame)} tracked, {len(self.rejected_frame)} rejected, {self.missing} without ball\n")
            fh.write("t (s),x (m),z (m)\n")
            for t, (x, z) in zip(self.t, self.position):
                fh.write(f"{t:.9f},{x:.6f},{z:.6f}\n")

    def write_frames_csv(self, path: str) -> None:
        """One row per frame read: status, candidates and the chosen candidate's measures."""
        cols = ["frame", "t (s)", "status", "candidates", "u (px)", "v (px)", "radius (px)", "streak (px)",
                "streak (deg)", "score", "best other score"]
        with open(path, "w", newline="") as fh:
            fh.write(",".join(cols) + "\n")
            for r in self.frame_table:
                c = r.get("chosen") or {}
                vals = [str(r["frame"]), f"{r['t']:.9f}", r["status"], str(r["candidates"])]
                vals += [f"{c[k]:.4f}" if k in c else "" for k in ("u", "v", "radius", "streak_px", "streak_deg", "score")]
                vals.append(f"{r['best_other']:.4f}" if r["best_other"] is not None else "")
                fh.write(",".join(vals) + "\n")


def _ranges(frames: list[int]) -> list[list[int]]:
    """[1, 2, 3, 7] -> [[1, 3], [7, 7]]."""
    out: list[list[int]] = []
    for f in frames:
        if out and f == out[-1][1] + 1:
            out[-1][1] = f
        else:
            out.append([f, f])
    return out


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


#: Frames on each side whose median radius and streak a centre's are compared with.
SHAPE_NEIGHBOURS = 4
#: A radius this far (as a fraction) from both sides' medians is a ball partly hidden.
RADIUS_CHANGE = 0.15
#: A streak differing from both sides' by more than this fraction of theirs (and more than
#: SHAPE_NOISE widths of the track's own scatter of streak lengths, and more than half a
#: radius: short streaks are measured coarsely) is a streak partly hidden.
STREAK_CHANGE = 0.25
SHAPE_NOISE = 4.0


def partly_hidden(radius: np.ndarray, length: np.ndarray) -> np.ndarray:
    """Mask of the track's centres whose ball looks partly hidden: a radius or a streak
    length unlike those of the frames on BOTH sides (their medians over SHAPE_NEIGHBOURS
    frames each, at least two). Size and blur change slowly along a flight; where they change
    at once (a bounce, a hit) the frames after agree with each other, so one side matches.
    The ends of the track, with one side too short, are not judged. The measurements' own
    scatter (from frame-to-frame differences, robustly) sets how far is unlike."""
    n = len(radius)
    out = np.zeros(n, dtype=bool)
    if n < 5:
        return out

    def scatter(x: np.ndarray) -> float:
        return 1.4826 * float(np.median(np.abs(np.diff(x)))) / math.sqrt(2.0)

    r_noise, l_noise = SHAPE_NOISE * scatter(radius), SHAPE_NOISE * scatter(length)
    for i in range(n):
        left = slice(max(i - SHAPE_NEIGHBOURS, 0), i)
        right = slice(i + 1, min(i + 1 + SHAPE_NEIGHBOURS, n))
        if i - left.start < 2 or right.stop - right.start < 2:
            continue
        unlike = True
        for side in (left, right):
            r0, l0 = float(np.median(radius[side])), float(np.median(length[side]))
            size_off = abs(radius[i] - r0) > max(RADIUS_CHANGE * r0, r_noise)
            streak_off = abs(length[i] - l0) > max(STREAK_CHANGE * l0, l_noise, 0.5 * r0)
            unlike = unlike and (size_off or streak_off)
        out[i] = unlike
    return out


#: Points that decide whether the next point outwards belongs to the free flight (fewer when
#: the track is short, at least ``MIN_FREE_POINTS``).
FREE_POINTS = 12
MIN_FREE_POINTS = 6
#: A point this many standard deviations of its prediction off the flight is not in it.
FREE_SIGMA = 6.0


def _deviation(t: np.ndarray, pixel: np.ndarray, inner: np.ndarray, at: int) -> float:
    """How many standard deviations point ``at`` lies off the quadratic in time through the
    points ``inner`` (the larger of u and v; 0 within 1 px)."""
    tt = t[inner] - t[at]
    a = np.column_stack([np.ones_like(tt), tt, tt * tt])
    coef, *_ = np.linalg.lstsq(a, pixel[inner], rcond=None)
    res = pixel[inner] - a @ coef
    noise = np.sqrt(np.sum(res * res, axis=0) / max(len(inner) - 3, 1))  # per coordinate
    spread = noise * math.sqrt(1.0 + float(np.linalg.inv(a.T @ a)[0, 0]))  # with the leverage at tau = 0
    dev = np.abs(pixel[at] - coef[0])
    if float(np.hypot(*dev)) <= 1.0:
        return 0.0
    return float(np.max(dev / np.maximum(spread, 0.05)))


def _joint_residuals(t: np.ndarray, pixel: np.ndarray, near: np.ndarray, beyond: np.ndarray) -> tuple[bool, bool] | None:
    """Do the points ``beyond`` continue the flight of the points ``near`` (one quadratic in
    time through all of them leaves the typical point beyond within twice the noise of
    ``near``, at least 0.5 px)? If so, whether the last point of ``near`` and the first of
    ``beyond`` are off that quadratic (FREE_SIGMA noise widths and over 1 px); else None."""
    both = np.concatenate([near, beyond])
    tt = t[both] - t[both].mean()
    a = np.column_stack([np.ones_like(tt), tt, tt * tt])
    coef, *_ = np.linalg.lstsq(a, pixel[both], rcond=None)
    res = np.hypot(*(pixel[both] - a @ coef).T)
    ta = t[near] - t[near].mean()
    an = np.column_stack([np.ones_like(ta), ta, ta * ta])
    cn, *_ = np.linalg.lstsq(an, pixel[near], rcond=None)
    rn = pixel[near] - an @ cn
    noise = float(np.sqrt(np.sum(rn * rn) / max(len(near) - 3, 1)))
    if float(np.median(res[len(near):])) > max(2.0 * noise, 0.5):
        return None
    limit = max(FREE_SIGMA * noise, 1.0)
    return bool(res[len(near) - 1] > limit), bool(res[len(near)] > limit)


def free_flight(t: np.ndarray, pixel: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """``keep`` without the points at either end of the track that do not follow the flight:
    the ball still in the thrower's hand before the release (the hand moves it on another
    curve than the free flight's), or caught at the end. From the middle of the track outwards,
    each point is compared with the quadratic in time through the ``FREE_POINTS`` kept points
    inside it (a point after a gap of the track is taken as it is): two points in a row off by more than ``FREE_SIGMA`` standard deviations of that
    prediction (its residual noise and leverage) and by more than 1 px end the flight there,
    and everything beyond is left out (a single point off it is passed over: one wild
    detection is the outlier test's to judge). Where the points beyond the pair continue the
    same flight (one quadratic through them and the inner points), it is a disturbance, not an
    end: only the points off that quadratic are left out."""
    keep = keep.copy()
    idx = np.flatnonzero(keep)
    n = len(idx)
    if n < MIN_FREE_POINTS + 3:
        return keep
    for direction in (-1, 1):
        order = idx if direction > 0 else idx[::-1]
        # walk outwards from the middle: positions n//2 .. end of ``order``
        inner = [int(k) for k in order[max(0, n // 2 - FREE_POINTS): n // 2]]
        k = n // 2
        step = float(np.median(np.abs(np.diff(t[idx]))))
        while k < n:
            here = int(order[k])
            # Across a gap (the ball out of view) the quadratic cannot judge a point.
            if len(inner) < MIN_FREE_POINTS or abs(t[here] - t[inner[-1]]) > 2.5 * step:
                inner.append(here)
                k += 1
                continue
            near = np.array(inner[-FREE_POINTS:])
            if _deviation(t, pixel, near, here) > FREE_SIGMA:
                nxt = int(order[k + 1]) if k + 1 < n else None
                if nxt is None or _deviation(t, pixel, near, nxt) > FREE_SIGMA:
                    # Two off in a row: the end of the flight, unless the flight goes on
                    # beyond them (a ball passing in front of a stick of its own colour has a
                    # few centres shifted, and one taken in can bend the prediction).
                    beyond = order[k : k + FREE_POINTS]
                    if len(beyond) >= 4:
                        off = _joint_residuals(t, pixel, near, beyond)
                        if off is not None:
                            last_off, here_off = off
                            if last_off:
                                keep[inner.pop()] = False
                            if here_off:
                                keep[here] = False
                            else:
                                inner.append(here)
                            k += 1
                            continue
                    keep[order[k:]] = False  # the flight ends here: all beyond is not in it
                    break
                k += 1  # one point off (judged by reject_outliers): not an end of the flight
                continue
            inner.append(here)
            k += 1
    return keep


#: A frame that changed from the one before by less than this fraction of the clip's usual
#: change (its 75th percentile, so that even many copies cannot hide it) is a copy.
COPY_CHANGE = 0.25


#: ... and whose largest change is below this fraction of the clip's usual largest change (its
#: median): a new frame in which the ball moved differs by the ball's contrast somewhere.
COPY_PEAK = 0.35


def copies(change: np.ndarray, peak: np.ndarray | None = None) -> np.ndarray:
    """Positions of frames that copy the frame before: their mean absolute change from it
    (``change``, NaN for the first) is below COPY_CHANGE of the clip's usual change, and their
    largest change (``peak``, when given) below COPY_PEAK of the usual largest one. A new frame
    of an uncompressed or intra-coded clip differs everywhere by the sensor's noise; a copy
    re-encoded by a lossy codec by a fraction of a level. An inter-coded clip (H.264 at a low
    bitrate) keeps the still background from the frame before in new frames too, so their mean
    change can be as small as a copy's: there the ball (or anything moving) still changes
    somewhere by its contrast, which a copy does not. (A static scene with nothing moving can
    look copied too; such frames hold no flight.)"""
    ok = np.isfinite(change)
    if ok.sum() < 4:
        return np.zeros(0, dtype=int)
    usual = float(np.percentile(change[ok], 75))
    if not usual > 0:
        return np.zeros(0, dtype=int)
    low = ok & (change < COPY_CHANGE * usual)
    if peak is not None:
        peak = np.asarray(peak, dtype=float)
        top = float(np.median(peak[np.isfinite(peak)])) if np.isfinite(peak).any() else math.nan
        if math.isfinite(top) and top > 0:
            low &= np.isfinite(peak) & (peak < COPY_PEAK * top)
    return np.flatnonzero(low)


#: Frame intervals spreading by more than this fraction of their median are a variable rate.
UNEVEN = 0.1


def uneven_intervals(stamps: np.ndarray) -> tuple[float, float] | None:
    """(shortest, longest) frame interval (s) when the container's timestamps are usable
    (finite, increasing) and uneven beyond UNEVEN of their median (a variable frame rate);
    else None."""
    if len(stamps) < 3 or not np.all(np.isfinite(stamps)):
        return None
    d = np.diff(stamps)
    if not np.all(d > 0):
        return None
    med = float(np.median(d))
    return (float(d.min()), float(d.max())) if float(d.max() - d.min()) > UNEVEN * med else None


#: How the stored frames' rows (a sensor's readout lines) lie in frames the reader turned by
#: 0/90/180/270 degrees clockwise: the axis of the turned frame and the readout's sign there.
SENSOR_ROWS = {0: ("rows", 1.0), 90: ("columns", -1.0), 180: ("rows", -1.0), 270: ("columns", 1.0)}


def sensor_readout(readout: float, axis: str, rotation: int) -> tuple[float, str]:
    """(readout, axis) in the frames as read, for a readout given along ``axis``: "sensor" is
    the rows as stored in the file (the camera's sensor rows, what a phone's readout time
    refers to), which the reader turned by ``rotation`` degrees with the frame; "rows" and
    "columns" are the turned frame's own."""
    if axis != "sensor":
        return readout, axis
    along, sign = SENSOR_ROWS.get(int(rotation) % 360, ("rows", 1.0))
    return sign * readout, along


def row_time(pixel: np.ndarray, readout: float, axis: str, width: int, height: int, fps: float) -> np.ndarray:
    """Time (s) from a frame's time (its middle row's) to when a rolling shutter exposed the row
    of each centre: readout x (row / (height - 1) - 1/2), with columns for ``axis="columns"``.
    A readout longer than a frame is impossible (the next frame's rows would be read first)."""
    if axis not in ("rows", "columns"):
        raise ValueError(f"readout axis = {axis!r} is not allowed: choose sensor, rows or columns")
    if not math.isfinite(readout) or abs(readout) > 1.0 / fps:
        raise ValueError(f"rolling shutter = {readout!r} s is not allowed: the readout must lie within "
                         f"+-1/fps = +-{1.0 / fps:.4g} s (a frame is read out before the next one starts)")
    if readout == 0.0:
        return np.zeros(len(pixel))
    coord, n = (pixel[:, 1], height) if axis == "rows" else (pixel[:, 0], width)
    return readout * (np.asarray(coord, dtype=float) / max(n - 1, 1) - 0.5)


def _across_drops(chain: dict[int, int], choose: Any, times: np.ndarray, rate: float, counts: list[int]) -> dict[int, int]:
    """The chain continued across frames the camera dropped at either of its ends: a dropped
    frame makes the ball jump a frame's motion, which the chooser's gates refuse, so the flight
    breaks there. Where frames with candidates lie beyond an end, the chooser runs again with
    the times beyond shifted by 1..MAX_DROP frames; a chain that then reaches at least SIDE
    frames further is taken (its times are judged afterwards from the chain, see _mend_clock)."""
    from .clock import MAX_DROP, SIDE

    n = len(times)
    for _ in range(3):
        lo, hi = min(chain), max(chain)
        best = chain
        for edge, beyond in ((lo, range(max(lo - 2 * SIDE, 0), lo)), (hi + 1, range(hi + 1, min(hi + 1 + 2 * SIDE, n)))):
            if sum(1 for p in beyond if counts[p] > 0) < SIDE:
                continue
            for k in range(1, MAX_DROP + 1):
                at = times.copy()
                at[edge:] += k / rate
                grown = choose(at)
                reach = sum(1 for p in grown if (p < lo if edge == lo else p > hi))
                if reach >= SIDE and len(grown) >= len(best) + SIDE and set(chain) <= set(grown) | set(range(lo, hi + 1)):
                    best = grown
        if best is chain:
            break
        chain = best
    return chain


def _mend_clock(times: np.ndarray, t: np.ndarray, px: np.ndarray, seen: np.ndarray, chain_pos: np.ndarray,
                index: np.ndarray, rate: float, source: str) -> tuple[np.ndarray, np.ndarray, list[str], list[dict[str, Any]]]:
    """Frames dropped without a copy (clock.py): the times of every frame from a whole-frame
    jump of the flight on are moved that many frame intervals later, with a warning; a jump
    that is not a whole number of frames is only reported. Returns the frames' times, the
    chained centres' times, warnings and the jumps (JSON-ready)."""
    from .clock import find_jumps

    if len(seen) < 12:
        return times, t, [], []
    _, sigma = reject_outliers(t[seen], px[seen])
    noise = sigma / 1.2 if math.isfinite(sigma) else math.nan  # leave-one-out residuals are ~1.2 sigma
    found = find_jumps(t[seen], px[seen], 1.0 / rate, noise)
    if not found:
        return times, t, [], []
    times, t = times.copy(), t.copy()
    warnings, out = [], []
    for jump in found:
        k = int(seen[jump.at])
        first = int(chain_pos[k])
        before = int(index[chain_pos[int(seen[jump.at - 1])]])
        after = int(index[first])
        where = f"frame {after}" if after == before + 1 else f"frames {before} and {after}"
        detail = (f"rms about a smooth flight {jump.rms_before:.2g} px with the times as read, {jump.rms_after:.2g} px "
                  f"with the jump")
        if jump.frames:
            times[first:] += jump.shift
            t[chain_pos >= first] += jump.shift
            s = "s" if jump.frames > 1 else ""
            warnings.append(
                f"{jump.frames} frame{s} dropped before {where}: the ball jumps {jump.frames} frame interval{s} of motion "
                f"there with no copy left in the clip, so the clock ({source}) ran {jump.frames} frame{s} behind from "
                f"frame {after} on; those times were moved {1e3 * jump.shift:.4g} ms later ({detail})")
        else:
            warnings.append(
                f"the flight's clock jumps by {1e3 * jump.shift:.3g} ms ({rate * jump.shift:.2f} frame intervals) before "
                f"{where}: not a whole number of frames, so not a dropped frame but uneven times read as even "
                f"ones ({source}); the times were left as they are and the fit will be off ({detail}): use the "
                "container's timestamps (leave --fps out) or check the frame rate")
        out.append({"frame": after, "previous_frame": before, "shift_s": jump.shift, "dropped_frames": jump.frames,
                    "rms_before_px": jump.rms_before, "rms_after_px": jump.rms_after, "corrected": bool(jump.frames)})
    return times, t, warnings, out


#: Gravity (m/s^2) a flight in the calibrated plane falls with.
G = 9.81
#: Air forces on a ball stay below K_AIR |v|^2 (m/s^2, v in m/s): drag and lift per unit mass are
#: rho A (C_D + C_L) / (2 m) |v|^2; a shuttlecock's (terminal speed 6.8 m/s) reach g / 6.8^2 =
#: 0.21 per m, a table-tennis ball's with heavy spin about 0.25, a tennis ball's 0.03.
K_AIR = 0.3
#: The calibration may be off by this fraction of g (a scale taken in a plane near the flight's).
SCALE_SLACK = 0.1
#: Most tracks looked for (each with the ones before taken out), and the fewest frames a track
#: needs to be judged as a flight.
MAX_TRACKS = 8
RIVAL_FRAMES = 8


@dataclass(frozen=True)
class FlightCheck:
    """Whether a chain of centres falls as a ball in flight in the calibrated plane: its mean
    acceleration ``accel`` (m/s^2, x along the flight, z up) differs from gravity by ``off``,
    which air forces at its largest speed ``speed`` (m/s) can explain up to ``allowed`` (with the
    calibration's slack); ``sigma`` is the uncertainty of ``off`` from the centres' scatter."""

    accel: tuple[float, float]
    speed: float
    off: float
    allowed: float
    sigma: float

    @property
    def plausible(self) -> bool:
        return self.off <= self.allowed + 3.0 * self.sigma

    def describe(self) -> str:
        return (f"acceleration ({self.accel[0]:.3g}, {self.accel[1]:.3g}) m/s^2, {self.off:.2g} +- {self.sigma:.2g} m/s^2 from "
                f"gravity where air forces on a ball at up to {self.speed:.2g} m/s and the calibration's slack allow "
                f"{self.allowed:.2g}")


def flight_check(t: np.ndarray, pixel: np.ndarray, calibration: Calibration) -> FlightCheck | None:
    """A quadratic in time through the centres mapped to metres (None for fewer than 6): a ball
    flying in the calibrated plane accelerates by gravity plus air forces, at most K_AIR |v|^2.
    A ball rolling on the ground (no fall), one bounced twice as far from the camera (it falls
    at half of g in the plane's metres, slowly), a shadow on the court or a swinging arm do not."""
    if len(t) < 6:
        return None
    w = calibration.pixel_to_world(np.asarray(pixel, dtype=float))
    if not np.all(np.isfinite(w)):
        return None
    tt = np.asarray(t, dtype=float) - float(np.mean(t))
    a = np.column_stack([np.ones_like(tt), tt, tt * tt])
    coef, *_ = np.linalg.lstsq(a, w, rcond=None)
    res = w - a @ coef
    noise = math.sqrt(float(np.sum(res * res)) / max(2 * (len(tt) - 3), 1))
    sigma = 2.0 * noise * math.sqrt(float(np.linalg.inv(a.T @ a)[2, 2]))
    acc = 2.0 * coef[2]
    speed = float(np.max(np.hypot(*(coef[1][None, :] + acc[None, :] * tt[:, None]).T)))
    return FlightCheck(accel=(float(acc[0]), float(acc[1])), speed=speed, off=float(math.hypot(acc[0], acc[1] + G)),
                       allowed=K_AIR * speed * speed + SCALE_SLACK * G, sigma=sigma)


def expected_radius(settings: TrackSettings, calibration: Calibration, width: int, height: int) -> tuple[float | None, str]:
    """The ball radius in px that the size score expects, and where it came from."""
    if settings.ball_radius is not None:
        return settings.ball_radius, "--ball-radius"
    if settings.ball_diameter is not None:
        centre = np.array([[0.5 * (width - 1), 0.5 * (height - 1)]])
        ppm = float(np.mean(calibration.pixels_per_metre(centre)))
        return 0.5 * settings.ball_diameter * ppm, "--ball-diameter and the calibration"
    return None, ""


def _overlap(a: dict[int, int], b: dict[int, int]) -> bool:
    """Do two tracks (frame position -> candidate) share at least 3 frames?"""
    return len(set(a) & set(b)) >= 3


def _near_tracks(tracks: list[dict[int, int]], pos: np.ndarray, found: list[Candidate]) -> np.ndarray:
    """Mask of the candidates that belong to the ``tracks`` (frame position -> candidate): the
    chosen ones and, in the same frames, those within two radii and 2 px of them (pieces of the
    same ball)."""
    out = np.zeros(len(found), dtype=bool)
    starts = np.searchsorted(pos, np.arange(int(pos.max()) + 2)) if len(pos) else np.zeros(1, int)
    for track in tracks:
        for p, k in track.items():
            out[k] = True
            c = found[k]
            for j in range(starts[p], starts[p + 1]):
                if math.hypot(found[j].u - c.u, found[j].v - c.v) <= 2.0 * c.radius + 2.0:
                    out[j] = True
    return out


def _seed_candidate(cands: list[Candidate], index: np.ndarray, seed: tuple[float, float, int | None]) -> tuple[int, int]:
    u, v, f = seed
    best, best_d = None, math.inf
    for k, c in enumerate(cands):
        if f is not None and c.frame != f:
            continue
        d = math.hypot(c.u - u, c.v - v)
        if d <= max(3.0 * c.radius, 10.0) and d < best_d:
            best, best_d = k, d
    if best is None:
        where = f"frame {f}" if f is not None else "any frame"
        raise NoBallError(f"--seed {u:g},{v:g}" + (f"@{f}" if f is not None else "") +
                          f": no candidate within 10 px (or 3 radii) of that point in {where}")
    pos = int(np.searchsorted(index, cands[best].frame))
    return best, pos


def track_video(
    path: str,
    calibration: Calibration,
    fps: float | None = None,
    settings: TrackSettings | None = None,
    start: int = 0,
    stop: int | None = None,
    progress: bool | None = None,
    reject_sigma: float = 6.0,
    min_reject_px: float = 1.5,
    camera: Any = None,
    plane_offset: tuple[float, float] | None = None,
    rolling_shutter: float | str = 0.0,
    readout_axis: str = "sensor",
    fields: str = "auto",
) -> TrackResult:
    """Track the ball in frames ``start``..``stop-1`` of ``path``.

    ``calibration`` is in the video's pixels; with ``camera`` (lens.CameraModel) its points and
    the centres are undistorted first. ``plane_offset`` = (offset, camera distance) in m: the
    ball flies ``offset`` farther from the camera than the scale's plane (negative: nearer),
    which is ``camera distance`` away. ``rolling_shutter``: the readout time (s) of a rolling
    shutter from the first image row to the last (negative: read from the bottom up), or along
    the columns from left to right with ``readout_axis="columns"``; the default "sensor" is the
    rows as stored in the file, turned with the frames when the file asks for a rotation (a
    phone filming in portrait: its readout then runs along the columns seen); each centre's time becomes the time its row was exposed, the frame's time being
    the middle row's; ``"auto"`` measures the readout from mains-flicker bands (light.py,
    :func:`~spinflight.video.light.estimate_readout`: along the rows or columns the bands lie
    across, an error when the clip shows too few banded frames). ``fields``: interlaced video, "auto" (the frames are tracked woven; where
    the ball is combed they are tracked again as fields, each field image at its own time,
    1/(2 fps) apart, in whichever order follows the flight better), "top" or "bottom" (fields,
    that one first) or "off" (woven frames only). ``fps`` overrides the container. ``progress``: tqdm bar on
    stderr (None: only for long videos on a terminal). Raises VideoError for unreadable videos
    and NoBallError when no frame shows a ball that follows a flight.
    """
    cv2 = require_cv2()
    if fields not in ("auto", "off", "top", "bottom"):
        raise ValueError(f"fields = {fields!r} is not allowed: choose auto, off, top or bottom")
    settings = settings or TrackSettings()
    info, total = probe_frames(path, start, stop)
    if readout_axis not in ("sensor", "rows", "columns"):
        raise ValueError(f"readout axis = {readout_axis!r} is not allowed: choose sensor, rows or columns")
    auto_readout = isinstance(rolling_shutter, str)
    if auto_readout and rolling_shutter != "auto":
        raise ValueError(f"rolling shutter = {rolling_shutter!r} is not allowed: give the readout in s or 'auto'")
    if auto_readout and readout_axis != "sensor":
        raise ValueError(f"rolling shutter = auto with readout axis {readout_axis!r}: the bands tell the axis; give auto alone")
    if auto_readout:
        rolling_shutter = 0.0
    else:
        rolling_shutter, readout_axis = sensor_readout(float(rolling_shutter), readout_axis, info.rotation)
    early_rate = fps if fps is not None else info.fps
    if not auto_readout and early_rate is not None and math.isfinite(early_rate) and early_rate > 0:
        row_time(np.zeros((0, 2)), rolling_shutter, readout_axis, info.width, info.height, early_rate)  # fail before the work
    ignore = _ignore_image(settings, info.width, info.height)
    colour = settings.colour
    if settings.colour_sample is not None:
        su, sv, sf = settings.colour_sample
        frame = next((f for _, _, f in iter_frames(path, sf, sf + 1)), None)
        if frame is None:
            raise VideoError(f"--ball-colour sample frame {sf} is past the end of {path!r}")
        colour = sample_colour(cv2, frame, su, sv)
    if camera is not None and tuple(camera.size) not in ((0, 0), (info.width, info.height)):
        raise ValueError(f"--camera was calibrated for {camera.size[0]}x{camera.size[1]} px but the video is {info.width}x{info.height}")
    first_field = {"top": 0, "bottom": 1}.get(fields)
    cache = FrameCache(path, start, stop, settings.memory // 2, first_field)
    spec = settings.background
    background = None
    if settings.method == "background" and spec.kind != "running":
        limit = spec.count if spec.kind == "first" else None
        samples = min(spec.count, spec.samples) if spec.kind == "first" else spec.samples
        background, spread, _ = median_of(cache.first_pass(limit), start, samples, settings.memory // 2, limit, spread=True)
        if background is None:
            raise VideoError(f"video {path!r} has no frames from frame {start} on")
    else:
        spread = None
    steadier = None
    warnings_zoom: list[str] = []
    samples = _spread_frames(cache, path, start, stop, total, SHAKE_SAMPLES) if background is not None else []
    if samples:
        from .zoom import view_scales, zoom_warning

        zoomed = zoom_warning(view_scales(cv2, background, samples), info.width, info.height)
        warnings_zoom = [] if zoomed is None else [zoomed]
    if background is not None and settings.stabilise:
        steadier = Steadier(cv2, background)
        sharper = steadier.refine(samples)
        if sharper is None:
            steadier = None  # a steady camera: nothing to undo
        else:
            background, spread = sharper
            steadier = Steadier(cv2, background)
    finder = CandidateFinder(background, colour, ignore, settings.threshold, settings.min_radius,
                             settings.max_radius, settings.method, spread=spread)
    running: RunningBackground | None = None
    bar = frame_bar(total, "tracking", progress)
    stamps_all: list[float] = []
    index_all: list[int] = []
    found: list[Candidate] = []
    counts: list[int] = []
    change: list[float] = []  # mean change from the frame before, per frame read
    peak: list[float] = []  # largest change from the frame before, per frame read
    banded_frames = 0
    band_profiles: list[tuple[int, np.ndarray, int]] = []  # (position, light profile, axis) of banded frames
    previous_fine = None
    comb: list[float] = []  # per candidate: row-to-row over column-to-column alternation (interlace.py)
    try:
        previous = None
        for index, stamp, frame in cache.frames():
            # How much the frame changed since the one before (a sparse sample): a copy of it
            # (a phone or an editor filling a frame the camera did not deliver) hardly does.
            sample = frame[::4, ::4]
            fine = frame[::2, ::2]  # every other pixel: even a ball 3 px across moves some of them
            same = previous is not None and previous.shape == sample.shape
            change.append(float(cv2.absdiff(sample, previous).mean()) if same else math.nan)
            peak.append(float(cv2.absdiff(fine, previous_fine).max()) if same else math.nan)
            previous, previous_fine = sample, fine
            if settings.method == "background" and spec.kind == "running":
                if running is None:
                    running = RunningBackground(frame, spec.rate)
                finder.set_background(running.image)
            banded_before = finder.banded
            cands, mask = finder.find(frame, index)
            looked = frame
            if steadier is not None:
                # Bands of light roll from frame to frame: the motion is judged on the frame
                # evened out by its own light profile, or the bands would be lined up instead.
                band = getattr(finder, "band", None)
                move = steadier.motion(frame if band is None else unband(frame, *band))
                moved = steadier.displacement(move)
                if moved >= MIN_SHIFT:
                    looked = steadier.steady(frame, move)
                    cands2, mask2 = finder.find(looked, index)
                    if cv2.countNonZero(mask2) < cv2.countNonZero(mask):
                        cands, mask = cands2, mask2
                        steadier.shifts[index] = (moved, 0.0)
            banded_frames += finder.banded > banded_before  # (found twice when the frame is also steadied)
            if finder.banded > banded_before and finder.band is not None:
                band_profiles.append((len(index_all), finder.band[0], finder.band[1]))
            reference = getattr(finder, "background", None)
            if reference is not None and reference.shape == looked.shape:
                comb.extend(combing(looked, reference, c.u, c.v, 2.0 * c.radius + 0.5 * c.length) for c in cands)
            else:
                comb.extend(math.nan for _ in cands)
            if running is not None:
                if mask.shape != frame.shape[:2]:
                    mask = cv2.resize(mask, (frame.shape[1], frame.shape[0]), interpolation=cv2.INTER_NEAREST)
                running.update(frame, cv2.dilate(mask, np.ones((7, 7), np.uint8)))
            index_all.append(index)
            stamps_all.append(stamp)
            found.extend(cands)
            counts.append(len(cands))
            bar.update(1)
    finally:
        bar.close()
    if not index_all:
        raise VideoError(f"video {path!r} has no frames from frame {start} on")
    repeats = set(int(p) for p in copies(np.asarray(change), np.asarray(peak)))
    if repeats:
        # A copy's ball is not where the ball was at the copy's time: none of its candidates.
        first_pos = np.cumsum([0] + counts)
        drop = {k for p in repeats for k in range(first_pos[p], first_pos[p + 1])}
        found = [c for k, c in enumerate(found) if k not in drop]
        comb = [c for k, c in enumerate(comb) if k not in drop]
        counts = [0 if p in repeats else n for p, n in enumerate(counts)]
    index_arr = np.asarray(index_all)
    stamps_arr = np.asarray(stamps_all, dtype=float)
    if first_field is None:
        times, rate, source = frame_times(index_arr.astype(float), stamps_arr, fps, info.fps)
    else:
        # Two fields per frame, the second half a frame after the first.
        frame_t, frame_rate, source = frame_times((index_arr[0::2] // 2).astype(float), stamps_arr[0::2], fps, info.fps)
        times = np.repeat(frame_t, 2)[: len(index_arr)] + np.tile([0.0, 0.5 / frame_rate], len(frame_t))[: len(index_arr)]
        rate = 2.0 * frame_rate
        source += f", two fields per frame ({fields} field first)"
        stamps_arr = stamps_arr[0::2]
    spread = uneven_intervals(stamps_arr) if fps is not None else None
    warnings_time = [] if spread is None else [
        f"the container's timestamps are uneven (frame intervals {1e3 * spread[0]:.1f} to {1e3 * spread[1]:.1f} ms: a variable "
        f"frame rate, as phones record in low light); --fps {fps:g} replaces them with even times: leave --fps out to use them"]
    threshold = float(finder.threshold) if finder.threshold is not None else math.nan
    warnings_readout = []
    if auto_readout:
        from .light import estimate_readout

        axes = [a for _, _, a in band_profiles]
        axis = max(set(axes), key=axes.count) if axes else 0
        use = [(p_, prof) for p_, prof, a in band_profiles if a == axis]
        try:
            est = estimate_readout([prof for _, prof in use], times[[p_ for p_, _ in use]], axis, rate)
        except ValueError as exc:
            raise ValueError(f"{exc} (--rolling-shutter READOUT)") from None
        rolling_shutter, readout_axis = est.readout, est.axis
        row_time(np.zeros((0, 2)), rolling_shutter, readout_axis, info.width, info.height, rate)
        warnings_readout.append(f"rolling shutter: {est.describe()}; this assumes the bands are the lamps' ripple at twice "
                                "the mains frequency (a screen or an LED driven at another frequency in view gives a wrong "
                                "readout: then give it in s)")
    if finder.banded:
        how = {frozenset({0}): "row by row", frozenset({1}): "column by column"}.get(frozenset(finder.band_axes),
                                                                                 "row by row or column by column")
        warnings_light = [f"banded light (mains flicker under a rolling shutter) in {banded_frames} of {len(index_all)} frames: "
                          f"the background was relit {how} to match each"]
    else:
        warnings_light = []
    score_threshold = threshold if math.isfinite(threshold) else 12.0
    r_exp, r_src = expected_radius(settings, calibration, info.width, info.height)
    seed = None if settings.seed is None else _seed_candidate(found, index_arr, settings.seed)
    pos = np.searchsorted(index_arr, np.array([c.frame for c in found], dtype=int)) if found else np.zeros(0, int)
    order = np.argsort(pos, kind="stable")
    if seed is not None:
        seed = (int(np.flatnonzero(order == seed[0])[0]), seed[1])
    found = [found[k] for k in order]
    comb = [comb[k] for k in order]
    pos = pos[order]
    radius = np.array([c.radius for c in found])
    max_gap = settings.max_gap or max(3, int(round(0.04 * rate)))

    blocked = np.zeros(len(found), dtype=bool)  # candidates of other tracks passed over (never chosen)

    def choose(r_expected: float | None, at: np.ndarray | None = None) -> tuple[dict[int, int], np.ndarray]:
        scores = np.array([c.score(r_expected, score_threshold) for c in found])
        arrays = Candidates(pos=pos, u=np.array([c.u for c in found]), v=np.array([c.v for c in found]),
                            radius=radius, score=np.where(blocked, 0.0, scores))
        return TrackChooser(arrays, times if at is None else at, max_gap=max_gap, seed=seed, view=(info.width, info.height),
                            max_away=max(max_gap, int(round(MAX_AWAY_S * rate)))).choose(), scores

    chain, scores = choose(r_exp) if found else ({}, np.zeros(0))
    warnings_rivals: list[str] = []
    if chain:
        # Other ball-like tracks (a ball rolled or bounced behind the flight, a shadow): each
        # found with the tracks before it taken out. Of those that fall as a flight in the
        # calibrated plane the one with the most ball-like frames (its summed score) is the
        # flight: the chooser's first pick favours what moves on a line (its seeds reach far),
        # a rolling ball over a fast streak. The others are passed over from here on.
        def check(c: dict[int, int]) -> FlightCheck | None:
            return flight_check(times[list(c)], np.array([[found[k].u, found[k].v] for k in c.values()]), calibration)

        tracks, checks, tried = [chain], [check(chain)], [chain]
        while len(tried) < MAX_TRACKS:
            blocked[:] = _near_tracks(tried, pos, found)
            more = choose(r_exp)[0]
            if not more:
                break
            tried.append(more)  # (a short one, a head or a glint moving a little, is only set aside)
            if len(more) >= RIVAL_FRAMES:
                tracks.append(more)
                checks.append(check(more))
        mass = [float(sum(scores[k] for k in c.values())) for c in tracks]
        good = [i for i, c in enumerate(checks) if c is None or c.plausible]
        pick = good[0] if good else 0
        # Tracks at other times may be the same ball (beyond frames the camera dropped, after
        # a bounce): left alone. Those at the same time are other things.
        rivals = [i for i in range(len(tracks)) if i == pick or _overlap(tracks[i], tracks[pick])]
        pick = max((i for i in good if i in rivals), key=lambda i: mass[i], default=pick)
        rivals = [i for i in range(len(tracks)) if i != pick and (_overlap(tracks[i], tracks[pick]) or i not in good)]
        chain = tracks[pick]
        blocked[:] = _near_tracks([c for c in tried if c is not chain and _overlap(c, chain)]
                                  + [tracks[i] for i in rivals], pos, found)
        blocked &= ~_near_tracks([chain], pos, found)
        for i, (c, check) in enumerate(zip(tracks, checks)):
            if i != pick and i not in rivals:
                continue
            where = (f"frames {int(index_arr[min(c)])}-{int(index_arr[max(c)])}, near "
                     f"({float(np.median([found[k].u for k in c.values()])):.0f}, "
                     f"{float(np.median([found[k].v for k in c.values()])):.0f}) px")
            if i == pick:
                if check is not None and not check.plausible:
                    # Accelerations scale with the square of the frame rate: a slow-motion clip
                    # stored at its playback rate falls slowly, a wrong --fps too fast or slowly.
                    down = -check.accel[1]
                    rate_hint = (f"; if the frame rate is wrong (a slow-motion clip stored at its playback rate, or a "
                                 f"wrong --fps), about {rate / (1 if first_field is None else 2) * math.sqrt(G / down):.3g} "
                                 "fps would make it fall at g"
                                 if down > 0.0 and not (0.5 * G < down < 2.0 * G) and abs(check.accel[0]) < down else "")
                    warnings_rivals.append(
                        f"the track does not fall as a ball in flight in the calibrated plane ({check.describe()}): check "
                        "the calibration (scale, --vertical), the frame rate, and that this is the ball (--seed U,V@FRAME "
                        f"picks another){rate_hint}")
            elif check is not None and not check.plausible:
                warnings_rivals.append(
                    f"{where}: a ball-like track was passed over, it does not fall as a ball in flight in the calibrated "
                    f"plane ({check.describe()}: a ball rolling, one bounced farther from the camera, a shadow); if it is "
                    "the ball, pick it with --seed U,V@FRAME")
            else:
                warnings_rivals.append(
                    f"{where}: another ball-like track that could be a flight was not chosen"
                    + ("" if check is None else f" ({check.describe()})") + "; if it is the ball, pick it with --seed U,V@FRAME")
    if chain and r_exp is None:
        # Learn the ball's size from the first chain, then choose again with it.
        r_exp, r_src = float(np.median(radius[list(chain.values())])), "median of a first track"
        chain2, scores2 = choose(r_exp)
        if len(chain2) >= len(chain):
            chain, scores = chain2, scores2
    if len(chain) >= 3:
        chain = _across_drops(chain, lambda at: choose(r_exp, at)[0], times, rate, counts)
    if len(chain) < 3:
        raise NoBallError(
            f"no ball found in {len(index_all)} frames of {path!r} (no flight among {len(found)} candidates; method "
            f"{settings.method}, threshold {threshold:.3g}): try --seed U,V@FRAME on the ball, --roi or --mask "
            "around the clutter, --ball-colour, or --threshold"
        )
    ks = np.array(list(chain.values()))
    px = np.array([[found[k].u, found[k].v] for k in ks])
    t = times[pos[ks]] + row_time(px, rolling_shutter, readout_axis, info.width, info.height, rate)
    # A ball partly hidden (by a stick in front, or over a part of the scene of its own colour
    # or one that flickers) has a biased centre: its size or streak gives it away.
    hidden = partly_hidden(radius[ks], np.array([found[k].length for k in ks]))
    seen = np.flatnonzero(~hidden)
    times, t, warnings_clock, jumps = _mend_clock(times, t, px, seen, pos[ks], index_arr, rate, source)
    keep = np.zeros(len(ks), dtype=bool)
    keep_seen, sigma = reject_outliers(t[seen], px[seen], reject_sigma=reject_sigma, min_reject_px=min_reject_px)
    keep[seen] = keep_seen
    if keep.sum() < 1:
        raise NoBallError(f"no consistent ball track in {path!r}")
    flying = free_flight(t, px, keep)
    warnings = []
    if hidden.any():
        warnings.append(f"frames {', '.join(str(int(index_arr[pos[ks[i]]])) for i in np.flatnonzero(hidden))}: the ball "
                        "looks partly hidden (its radius or streak differs from the frames on both sides): left out")
    not_free = np.flatnonzero(keep & ~flying)
    if not_free.size:
        frames_out = ", ".join(str(int(index_arr[pos[ks[i]]])) for i in not_free)
        warnings.append(
            f"frames {frames_out} at the ends of the track do not follow the free flight (the ball in a hand before "
            "the release, or caught): left out"
        )
    keep = flying
    if sum("was passed over" in w for w in warnings_rivals) > 3:
        # Many tracks (a moving scene's edges): the first two named, the rest counted.
        over = [w for w in warnings_rivals if "was passed over" in w]
        warnings_rivals = [w for w in warnings_rivals if w not in over[2:]]
        warnings_rivals.append(f"{len(over) - 2} more ball-like tracks ({'; '.join(w.split(': a ball-like')[0] for w in over[2:])}) "
                               "were passed over: they do not fall as a ball in flight in the calibrated plane")
    warnings.extend(warnings_zoom + warnings_rivals + warnings_clock + warnings_time + warnings_light + warnings_readout)
    if not keep.any():
        raise NoBallError(
            f"no consistent ball track in {path!r}: the {len(ks)} chained centres do not follow one free flight"
            + ("".join(f"; {w}" for w in warnings_time + warnings_clock) or
               " (the times may be wrong: frames dropped or a variable frame rate; check --fps)"))
    span = (int(pos[ks[keep]].min()), int(pos[ks[keep]].max()))
    inside = sorted(p for p in repeats if span[0] <= p <= span[1])
    if inside:
        warnings.append(f"frames {', '.join(str(int(index_arr[p])) for p in inside)} are copies of the frame before "
                        "(within compression noise: a phone or an editor filling frames the camera did not deliver): left "
                        "out, the ball in them is not where it was at their times")
    torn = np.array([comb[k] for k, h in zip(ks, hidden) if not h])
    torn = torn[np.isfinite(torn)]
    interlaced = first_field is not None or (len(torn) >= 5 and float(np.median(torn)) > COMBED)
    if interlaced and first_field is None:
        warnings.append(
            f"interlaced video: the ball is combed (its difference from the background alternates {float(np.median(torn)):.1f}x "
            "more from row to row than from column to column): each frame weaves two fields exposed half a frame apart, so "
            "a centre is the mean of two positions and the shape is torn; tracked as woven frames (a centre then belongs "
            "to a quarter frame after the frame's time, which shifts all times alike, and the centres scatter more)"
            + ("" if fields == "off" else "; tracked again as fields"))
    if steadier is not None and steadier.shifts:
        moved = np.array(list(steadier.shifts.values()))
        warnings.append(
            f"camera shake: {len(moved)} of {len(index_all)} frames moved against the background (up to "
            f"{float(np.max(np.hypot(moved[:, 0], moved[:, 1]))):.1f} px) were lined up with it before the ball was looked for; "
            "the lining up leaves sub-pixel errors that change smoothly along the flight, which a fit's stated "
            "uncertainties do not include (on rendered clips shaken by 3 px, g scattered 2-3 times its stated error)"
        )
    if keep.sum() < 5:
        warnings.append(f"only {int(keep.sum())} frames show the ball: too few to fit a flight")
    cal = calibration
    ideal = px.copy()
    if camera is not None:
        ideal = camera.undistort(ideal)
        cal = calibration.mapped(camera.undistort)
    plane_scale = 1.0
    if plane_offset is not None:
        offset, distance = plane_offset
        if not (math.isfinite(distance) and distance > 0 and math.isfinite(offset) and distance + offset > 0):
            raise ValueError(f"plane offset = {offset:g} m at camera distance {distance:g} m is not allowed: need distance > 0 and distance + offset > 0")
        plane_scale = (distance + offset) / distance
        c = np.array(camera.principal_point if camera is not None else (0.5 * (info.width - 1), 0.5 * (info.height - 1)))
        # The ball's plane is magnified by D / (D + d) against the scale's: move each centre
        # to where a point of the scale's plane at the same lateral position would be seen.
        ideal = c + (ideal - c) * plane_scale
    world = cal.pixel_to_world(ideal[keep])
    # The per-frame report.
    chosen_at = {int(p): int(k) for p, k in chain.items()}
    outlier_pos = {int(pos[k]) for k, ok in zip(ks, keep) if not ok}
    hidden_pos = {int(pos[k]) for k, h in zip(ks, hidden) if h}
    starts = np.searchsorted(pos, np.arange(len(index_all) + 1))
    table = []
    for p, (index, n) in enumerate(zip(index_all, counts)):
        k = chosen_at.get(p)
        others = [scores[j] for j in range(starts[p], starts[p + 1]) if j != k]
        status = "repeat" if p in repeats else "empty" if k is None else (
            "hidden" if p in hidden_pos else "outlier" if p in outlier_pos else "ball")
        table.append({"frame": int(index), "t": float(times[p]), "status": status, "candidates": int(n),
                      "chosen": None if k is None else found[k].as_dict(r_exp, score_threshold),
                      "best_other": float(max(others)) if others else None})
    clutter = [r["frame"] for r in table if r["status"] in ("outlier", "hidden") or (r["status"] == "empty" and r["candidates"] > 0)]
    rej_px = np.array([[r["chosen"]["u"], r["chosen"]["v"]] for r in table if r["status"] in ("outlier", "hidden")]).reshape(-1, 2)
    missing = sum(1 for r in table if r["status"] == "empty" and r["candidates"] == 0)
    result = TrackResult(
        source=path,
        frame=index_arr[pos[ks]][keep],
        t=t[keep],
        pixel=px[keep],
        position=world,
        radius=radius[ks][keep],
        rejected_frame=np.array(clutter, dtype=int),
        rejected_pixel=rej_px,
        frames=len(index_all),
        missing=missing,
        fps=rate,
        time_source=source,
        calibration=cal,
        width=info.width,
        height=info.height,
        residual_px=sigma,
        warnings=warnings,
        ideal_pixel=ideal[keep],
        score=scores[ks][keep],
        streak=np.array([[found[k].length, found[k].angle] for k in ks])[keep],
        frame_table=table,
        expected_radius=r_exp,
        expected_radius_source=r_src,
        threshold=threshold,
        background=spec.describe() if settings.method == "background" else "none (colour method)",
        camera=camera,
        plane_scale=plane_scale,
        marks=calibration.marks(),
        rolling_shutter=rolling_shutter,
        readout_axis=readout_axis,
        rotation=info.rotation,
        clock_jumps=jumps,
        interlaced=interlaced,
        fields="" if first_field is None else fields,
    )
    if fields == "auto" and interlaced:
        again = dict(path=path, calibration=calibration, fps=fps, settings=settings, start=start, stop=stop,
                     progress=progress, reject_sigma=reject_sigma, min_reject_px=min_reject_px, camera=camera,
                     plane_offset=plane_offset, rolling_shutter=rolling_shutter, readout_axis=readout_axis)
        tried = []
        for order in ("top", "bottom"):
            try:
                tried.append(track_video(**again, fields=order))
            except NoBallError:
                continue
        # The wrong order puts every other field's ball a field's motion off the flight.
        tried = [r for r in tried if len(r.frame) >= 1.2 * len(result.frame) and math.isfinite(r.residual_px)]
        if tried:
            best = min(tried, key=lambda r: r.residual_px)
            best.warnings.insert(0, result.warnings[result.warnings.index(next(w for w in result.warnings if w.startswith("interlaced")))]
                                 + f": {best.fields} field first follows the flight ({best.residual_px:.2g} px about the local "
                                 f"parabola, {min(r.residual_px for r in tried if r is not best) if len(tried) > 1 else math.nan:.2g} px "
                                 "the other way); frame numbers now count fields (frame = field // 2)")
            best.warnings.extend(warnings_readout)
            return best
    return result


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
    for u, v in at(result.rejected_pixel).reshape(-1, 2) >> s:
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
    if result.marks is not None:
        # The calibration's own points (scale ends, homography points), where the user gave them.
        for u, v in at(result.marks) >> s:
            cv2.drawMarker(image, (int(u), int(v)), (255, 0, 255), cv2.MARKER_CROSS, 14, 2)
        if len(result.marks) == 2:
            a0, a1 = (tuple(int(c) for c in q) for q in at(result.marks) >> s)
            cv2.line(image, a0, a1, (255, 0, 255), 1, cv2.LINE_AA)
    label = f"frame {want}: {len(result.frame)} tracked, {len(result.rejected_frame)} with clutter only or an outlier"
    (tw, th), _ = cv2.getTextSize(label, cv2.FONT_HERSHEY_SIMPLEX, 0.55, 1)
    cv2.rectangle(image, (4, 4), (12 + tw, 14 + th), (40, 40, 40), -1)
    cv2.putText(image, label, (8, 9 + th), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (255, 255, 255), 1, cv2.LINE_AA)
    if not cv2.imwrite(out, image):
        raise OSError(f"cannot write preview image {out!r} (use a .png name in a writable folder)")
