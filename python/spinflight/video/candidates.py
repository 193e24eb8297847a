"""Ball candidates in one frame, each measured and scored by how much it looks like a ball.

Every blob that differs from the background (or has the ball's colour) is a candidate. Each is
measured on a soft matte (1 inside, the covered fraction on the rim; see :func:`measure`) and
fitted as a *capsule*: the region a disc of radius r sweeps while it moves a length L during the
exposure. For a matte of uniform coverage the capsule's area A and second moment across the
streak fix r and L (:func:`capsule_from_moments`); the centroid of the matte is the centre at
mid-exposure (for motion that is uniform over the exposure), the major axis the streak
direction. A sharp ball is a capsule with L = 0.

The score in 0..1 is the product of
- ``roundness`` (2r / (2r + L))^0.5: a streak is allowed, a bar is not favoured;
- ``fill``: how well the blob fills its fitted capsule (intersection over union), low for hands,
  arms and other irregular shapes;
- ``size``: a log-normal weight of r against the expected ball radius (when it is known);
- ``contrast``: the ball's colour difference from the background against the threshold;
- ``colour``: 1 when the blob has the ball's colour (when one is given), else small.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .colour import BallColour

#: Fewest pixels a candidate may have (a disc of radius 1.2 px).
MIN_AREA = 4
#: At most this many candidates per frame are measured (the largest blobs first).
MAX_PER_FRAME = 40
#: Blobs of at least this many pixels are searched for a ball inside them (a ball in front of a
#: person or an arm merges with it).
SPLIT_AREA = 1200
#: Most candidates taken from inside one large blob.
MAX_INNER = 4
#: In pixels where the scene flickers, a difference counts only above this many times the
#: pixel's median absolute deviation over the background samples.
UNSTEADY_FACTOR = 3.0
#: Frames at least this wide are searched on every second pixel first (a ball of radius >= 1.5
#: px always covers one of them); each blob found is then measured at full resolution.
COARSE_WIDTH = 1280
#: A frame brighter or darker than the background by more than this fraction has the
#: background scaled to it before the difference.
GAIN_TOLERANCE = 0.01
#: Unsteady regions smaller than this (px, after opening and dilation) are ignored.
UNSTEADY_MIN_AREA = 60
#: Width (in ln r) of the size weight: r within 25 % of the expectation keeps >= 0.6.
SIZE_SIGMA = 0.25


@dataclass(frozen=True)
class Candidate:
    """One blob in one frame: centre at mid-exposure (u right, v down, px), ball radius r (px),
    streak length (px, 0 when sharp) and direction (deg, image axes), its pixel count, contrast
    (0-255) and the shape and colour factors of its score."""

    frame: int
    u: float
    v: float
    radius: float
    length: float
    angle: float
    area: int
    contrast: float
    roundness: float
    fill: float
    colour: float
    bbox: tuple[int, int, int, int] = field(default=(0, 0, 0, 0))

    def score(self, expected_radius: float | None, threshold: float) -> float:
        """Ball-likeness in 0..1 (see the module notes)."""
        return float(self.roundness * self.fill * self.colour * contrast_weight(self.contrast, threshold)
                     * size_weight(self.radius, expected_radius))

    def as_dict(self, expected_radius: float | None, threshold: float) -> dict[str, Any]:
        return {"u": self.u, "v": self.v, "radius": self.radius, "streak_px": self.length, "streak_deg": self.angle,
                "area_px": self.area, "contrast": self.contrast, "roundness": self.roundness, "fill": self.fill,
                "colour": self.colour, "size": size_weight(self.radius, expected_radius),
                "score": self.score(expected_radius, threshold)}


def size_weight(radius: float | np.ndarray, expected: float | None) -> Any:
    """exp(-ln(r/r0)^2 / (2 SIZE_SIGMA^2)); 1 when no size is expected."""
    if expected is None:
        return np.ones_like(radius) if isinstance(radius, np.ndarray) else 1.0
    x = np.log(np.maximum(radius, 1e-3) / expected) / SIZE_SIGMA
    return np.exp(-0.5 * x * x)


def contrast_weight(contrast: float | np.ndarray, threshold: float) -> Any:
    """Rises from 1/3 at the detection threshold to 1 at three times it."""
    return np.minimum(1.0, np.asarray(contrast) / (3.0 * threshold)) if isinstance(contrast, np.ndarray) else min(1.0, contrast / (3.0 * threshold))


def capsule_from_moments(area: float, lam_minor: float) -> tuple[float, float]:
    """Radius r and length L of the uniform capsule (a disc of radius r swept over L) with the
    given area A and second central moment across its axis, lam = I/A.

    A = pi r^2 + 2 r L and I_minor = 2 L r^3 / 3 + pi r^4 / 4 give lam = r^2/3 - pi r^4/(12 A),
    a quadratic in r^2 whose smaller root is the capsule (a disc: lam = r^2/4, L = 0)."""
    if area <= 0:
        return 0.0, 0.0
    disc = max(1.0 / 9.0 - math.pi * lam_minor / (3.0 * area), 0.0)
    r2 = (1.0 / 3.0 - math.sqrt(disc)) * 6.0 * area / math.pi
    r = math.sqrt(max(r2, 1e-12))
    length = max((area - math.pi * r2) / (2.0 * r), 0.0)
    return r, length


def _moments(weight: np.ndarray, xx: np.ndarray, yy: np.ndarray) -> tuple[float, float, float, float, float, float]:
    """Total, centroid, minor and major second central moments and the major axis angle (rad)."""
    total = float(weight.sum())
    cu = float((weight * xx).sum() / total)
    cv = float((weight * yy).sum() / total)
    dx, dy = xx - cu, yy - cv
    # Pixels are unit squares, not points: each adds 1/12 to the variance along each axis.
    sxx = float((weight * dx * dx).sum() / total) + 1.0 / 12.0
    syy = float((weight * dy * dy).sum() / total) + 1.0 / 12.0
    sxy = float((weight * dx * dy).sum() / total)
    mean, half = 0.5 * (sxx + syy), math.sqrt(0.25 * (sxx - syy) ** 2 + sxy * sxy)
    return total, cu, cv, mean - half, mean + half, 0.5 * math.atan2(2.0 * sxy, sxx - syy)


def _capsule_iou(region: np.ndarray, xx: np.ndarray, yy: np.ndarray, cu: float, cv: float,
                 r: float, length: float, theta: float) -> float:
    """Intersection over union of a binary region and a capsule (pixel centres inside)."""
    ex, ey = math.cos(theta), math.sin(theta)
    s = np.clip((xx - cu) * ex + (yy - cv) * ey, -0.5 * length, 0.5 * length)
    dx, dy = xx - (cu + s * ex), yy - (cv + s * ey)
    cap = dx * dx + dy * dy <= r * r
    inter = np.count_nonzero(cap & region)
    union = np.count_nonzero(cap | region)
    return inter / union if union else 0.0


def measure(cv2: Any, frame: np.ndarray, background: np.ndarray | None, contour: np.ndarray,
            bbox: tuple[int, int, int, int], index: int, colour: BallColour | None, gain: float = 1.0) -> Candidate | None:
    """Measure one blob (``contour`` in frame coordinates, bounding box x, y, w, h)."""
    h, w = frame.shape[:2]
    x0, y0, bw, bh = bbox
    pad = 3
    xa, ya = max(x0 - pad, 0), max(y0 - pad, 0)
    xb, yb = min(x0 + bw + pad, w), min(y0 + bh + pad, h)
    region = np.zeros((yb - ya, xb - xa), np.uint8)
    # Filled outline: holes (seams, logos, highlights) cannot pull the centre.
    cv2.drawContours(region, [contour], -1, 1, thickness=-1, offset=(-xa, -ya))
    core = cv2.erode(region, np.ones((3, 3), np.uint8))
    band = cv2.dilate(region, np.ones((5, 5), np.uint8)) & (1 - core)
    roi = frame[ya:yb, xa:xb].astype(np.float32)
    if background is not None:
        bg = background[ya:yb, xa:xb].astype(np.float32) * np.float32(gain)
    else:
        outer = cv2.dilate(region, np.ones((9, 9), np.uint8)) & (1 - cv2.dilate(region, np.ones((5, 5), np.uint8)))
        ring = roi[outer.astype(bool)]
        if len(ring) < 4:
            return None
        bg = np.broadcast_to(np.median(ring, axis=0), roi.shape)
    inner = core.astype(bool) if core.any() else region.astype(bool)
    ball = np.median(roi[inner], axis=0)
    contrast = float(np.linalg.norm(ball - np.median(bg[inner], axis=0)))
    if contrast < 1.0:
        return None
    # The ball's colour next to each rim pixel (shading varies over the ball): the mean of the
    # nearby core pixels; the rim pixel's covered fraction is its position on the line from the
    # local background colour to that colour.
    wgt = cv2.blur(inner.astype(np.float32), (5, 5))
    local = cv2.blur(roi * inner[:, :, None], (5, 5))
    local = np.where(wgt[:, :, None] > 1e-3, local / np.maximum(wgt, 1e-3)[:, :, None], ball)
    span = local - bg
    span2 = np.maximum(np.einsum("ijc,ijc->ij", span, span), 1.0)
    raw = np.einsum("ijc,ijc->ij", roi - bg, span) / span2
    alpha = np.clip(raw, 0.0, 1.0) * band
    alpha = np.where(inner, 1.0, alpha)
    if alpha.sum() <= 0:
        return None
    yy, xx = np.mgrid[ya:yb, xa:xb].astype(np.float64)
    # The centre: the centroid of the matte whose core is taken as all ball (so seams and
    # highlights inside cannot move it).
    total, cu, cv, lam_minor, _lam_major, theta = _moments(alpha, xx, yy)
    r, _ = capsule_from_moments(total, lam_minor)
    # The streak: the coverage of a disc moving over L during the exposure is the disc blurred
    # by a segment, whose variances are r^2/4 across and r^2/4 + L^2/12 along. The coverage is
    # the raw projection (not clipped: a long streak has no pixel that is all ball).
    cover = np.clip(raw, 0.0, None) * cv2.dilate(region, np.ones((5, 5), np.uint8))
    length = 0.0
    if cover.sum() > 0:
        _, _, _, c_minor, c_major, c_theta = _moments(cover, xx, yy)
        length = math.sqrt(max(12.0 * (c_major - c_minor), 0.0))
        theta = c_theta if length > 1.0 else theta
    # Shape of the thresholded blob against its own capsule (the matte is wider than the blob).
    reg = region.astype(bool)
    area = int(np.count_nonzero(reg))
    atot, bu, bv, b_minor, _b_major, b_theta = _moments(reg.astype(np.float64), xx, yy)
    rb, lb = capsule_from_moments(atot, b_minor)
    iou = _capsule_iou(reg, xx, yy, bu, bv, rb, lb, b_theta)
    # Small blobs are coarse: a disc of 3 px radius rasterised has IoU about 0.8 with itself.
    fill = float(np.clip((iou - 0.45) / 0.4, 0.0, 1.0))
    roundness = math.sqrt(2.0 * r / (2.0 * r + length))
    col = 1.0 if colour is None else colour.weight(frame[ya:yb, xa:xb], inner)
    return Candidate(frame=index, u=cu, v=cv, radius=r, length=length, angle=math.degrees(theta) % 180.0,
                     area=area, contrast=contrast, roundness=roundness, fill=fill, colour=col,
                     bbox=(x0, y0, bw, bh))


class CandidateFinder:
    """Finds and measures candidates frame by frame.

    ``background``: the static scene (BGR uint8) or None with a colour mask; ``ignore``: a uint8
    image, nonzero where nothing may be found (ROI outside, masked regions); ``threshold``:
    colour difference counted as foreground (default: from the frame's noise); radii in px.
    """

    def __init__(self, background: np.ndarray | None, colour: BallColour | None = None,
                 ignore: np.ndarray | None = None, threshold: float | None = None,
                 min_radius: float = 1.5, max_radius: float = 80.0, method: str = "background",
                 spread: np.ndarray | None = None) -> None:
        from .detection import require_cv2

        self.cv2 = require_cv2()
        if method not in ("background", "color"):
            raise ValueError(f"method = {method!r} is not allowed: choose 'background' or 'color'")
        if method == "color" and colour is None:
            raise ValueError("the colour method needs a ball colour (--ball-colour)")
        self.method = method
        self.background = background
        self.colour = colour
        self.keep = None if ignore is None else (ignore == 0).astype(np.uint8) * 255
        self.threshold = threshold
        self.noise: float | None = None
        self.min_area = max(MIN_AREA, int(math.pi * min_radius**2 * 0.5))
        self.min_radius = min_radius
        self._coarse: tuple[Any, Any, Any] | None = None
        self.max_radius = max_radius
        self.spread = spread
        self.gain = 1.0
        # The background under the current frame's light when the light is banded (mains
        # flicker under a rolling shutter, light.py); else the background itself.
        self.lit: np.ndarray | None = background
        self.banded = 0
        self.band: tuple[np.ndarray, int] | None = None  # the last frame's light profile and axis when banded
        self.band_axes: set[int] = set()  # 0: bands across rows, 1: across columns
        self._unsteady: list[tuple[slice, slice, np.ndarray]] | None = None

    def _unsteady_regions(self) -> list[tuple[slice, slice, np.ndarray]]:
        """Regions where the scene itself changes from frame to frame (a flickering stick, a
        screen, leaves), with their own per-pixel thresholds: UNSTEADY_FACTOR times the
        pixel's median absolute deviation over the background samples."""
        if self._unsteady is None:
            self._unsteady = []
            if self.spread is not None and self.threshold is not None:
                cv2 = self.cv2
                local = UNSTEADY_FACTOR * self.spread.astype(np.float32)
                hot = (local > self.threshold).astype(np.uint8)
                # Isolated pixels are noise (sensor, compression), not a flickering object.
                hot = cv2.morphologyEx(hot, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
                hot = cv2.dilate(hot, np.ones((5, 5), np.uint8))
                n, _, stats, _ = cv2.connectedComponentsWithStats(hot, connectivity=8)
                for k in range(1, n):
                    x, y, w, h, area = (int(v) for v in stats[k, :5])
                    if area < UNSTEADY_MIN_AREA:
                        continue
                    ys, xs = slice(y, y + h), slice(x, x + w)
                    thr = np.maximum(cv2.dilate(local[ys, xs], np.ones((3, 3), np.uint8)), self.threshold)
                    self._unsteady.append((ys, xs, thr))
        return self._unsteady

    def set_background(self, background: np.ndarray) -> None:
        self.background = background
        self.lit = background

    def _measure_gain(self, frame: np.ndarray) -> float:
        """Global light changes (auto exposure, a cloud, mains flicker): the frame's gain
        against the background from a sparse sample (scaled onto the background when it
        exceeds GAIN_TOLERANCE). Light banded across the frame has the background relit row
        by row (or column by column) instead (``lit``)."""
        from .light import banding, relit

        band = banding(frame, self.background)
        self.band = band
        if band is not None:
            self.lit, self.gain = relit(self.background, *band), 1.0
            self.banded += 1
            self.band_axes.add(band[1])
        else:
            self.lit = self.background
            gain = float(np.median(frame[::16, ::16])) / max(float(np.median(self.background[::16, ::16])), 1.0)
            self.gain = gain if abs(gain - 1.0) > GAIN_TOLERANCE else 1.0
        if self.threshold is None:
            # Most of the frame is background: a robust spread of a sparse sample of its
            # difference measures the noise (sensor and compression) once per video.
            bg = self.lit[::7, ::7].astype(np.float32) * self.gain
            sample = np.abs(frame[::7, ::7].astype(np.float32) - bg).max(axis=2)
            self.noise = float(np.percentile(sample, 90))
            self.threshold = max(12.0, 2.5 * self.noise)
        return self.gain

    def _region_mask(self, frame: np.ndarray, x0: int, y0: int, x1: int, y1: int) -> np.ndarray:
        """The full-resolution foreground mask of frame[y0:y1, x0:x1] (background method)."""
        cv2 = self.cv2
        bg = self.lit[y0:y1, x0:x1]  # type: ignore[index]
        if self.gain != 1.0:
            bg = cv2.convertScaleAbs(bg, alpha=self.gain)
        diff = cv2.absdiff(frame[y0:y1, x0:x1], bg)
        t = int(math.ceil(self.threshold))  # type: ignore[arg-type]
        # Any channel above the threshold: not all channels inside [0, t].
        mask = cv2.inRange(diff, (0, 0, 0), (t, t, t))
        cv2.bitwise_not(mask, mask)
        for ys, xs, thr in self._unsteady_regions():
            ya, yb, xa, xb = max(ys.start, y0), min(ys.stop, y1), max(xs.start, x0), min(xs.stop, x1)
            if ya >= yb or xa >= xb:
                continue
            d = diff[ya - y0 : yb - y0, xa - x0 : xb - x0]
            peak = cv2.max(cv2.max(d[:, :, 0], d[:, :, 1]), d[:, :, 2])
            local = thr[ya - ys.start : yb - ys.start, xa - xs.start : xb - xs.start]
            mask[ya - y0 : yb - y0, xa - x0 : xb - x0] = (peak > local).astype(np.uint8) * 255
        if self.keep is not None:
            cv2.bitwise_and(mask, self.keep[y0:y1, x0:x1], mask)
        return mask

    def foreground(self, frame: np.ndarray) -> np.ndarray:
        """The binary mask (255 = differs from the background, or has the ball's colour)."""
        cv2 = self.cv2
        if self.method == "color":
            mask = self.colour.mask(cv2, frame)  # type: ignore[union-attr]
            if self.keep is not None:
                cv2.bitwise_and(mask, self.keep, mask)
            return mask
        self._measure_gain(frame)
        return self._region_mask(frame, 0, 0, frame.shape[1], frame.shape[0])

    def _coarse_regions(self, frame: np.ndarray) -> tuple[list[tuple[int, int, int, int]], np.ndarray]:
        """Large frames: the foreground on every second pixel, and the full-resolution boxes
        (merged where they overlap) around its blobs."""
        cv2 = self.cv2
        h, w = frame.shape[:2]
        size = (w // 2, h // 2)
        self._measure_gain(frame)
        if self._coarse is None or self._coarse[0] is not self.lit:
            bg = cv2.resize(self.lit, size, interpolation=cv2.INTER_NEAREST)
            keep = None if self.keep is None else cv2.resize(self.keep, size, interpolation=cv2.INTER_NEAREST)
            self._coarse = (self.lit, bg, keep)
        _, bg, keep = self._coarse
        if self.gain != 1.0:
            bg = cv2.convertScaleAbs(bg, alpha=self.gain)
        small = cv2.resize(frame, size, interpolation=cv2.INTER_NEAREST)
        t = int(math.ceil(self.threshold))  # type: ignore[arg-type]
        mask = cv2.inRange(cv2.absdiff(small, bg), (0, 0, 0), (t, t, t))
        cv2.bitwise_not(mask, mask)
        if keep is not None:
            cv2.bitwise_and(mask, keep, mask)
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        boxes: list[list[int]] = []
        wide = 2.2 * self.max_radius + 6
        for c in contours:
            x, y, bw, bh = cv2.boundingRect(c)
            if min(bw, bh) * 2 > wide:
                continue
            boxes.append([max(2 * x - 4, 0), max(2 * y - 4, 0), min(2 * (x + bw) + 4, w), min(2 * (y + bh) + 4, h)])
        # Merge overlapping boxes so that no blob is measured twice.
        boxes.sort()
        merged: list[list[int]] = []
        for b in boxes:
            for m in merged:
                if b[0] <= m[2] and m[0] <= b[2] and b[1] <= m[3] and m[1] <= b[3]:
                    m[0], m[1], m[2], m[3] = min(m[0], b[0]), min(m[1], b[1]), max(m[2], b[2]), max(m[3], b[3])
                    break
            else:
                merged.append(b)
        return [tuple(m) for m in merged], mask  # type: ignore[misc]

    def _touches_ignored(self, contour: np.ndarray, box: tuple[int, int, int, int]) -> bool:
        """A blob cut by the ROI or the mask, like one cut by the image border, has a biased
        centre: does its outline, grown by one pixel, reach an ignored pixel?"""
        x, y, bw, bh = box
        h, w = self.keep.shape  # type: ignore[union-attr]
        xa, ya, xb, yb = max(x - 1, 0), max(y - 1, 0), min(x + bw + 1, w), min(y + bh + 1, h)
        keep = self.keep[ya:yb, xa:xb]  # type: ignore[index]
        if keep.all():
            return False
        region = np.zeros(keep.shape, np.uint8)
        self.cv2.drawContours(region, [contour], -1, 1, thickness=-1, offset=(-xa, -ya))
        region = self.cv2.dilate(region, np.ones((3, 3), np.uint8))
        return bool(np.any(region.astype(bool) & (keep == 0)))

    def find(self, frame: np.ndarray, index: int) -> tuple[list[Candidate], np.ndarray]:
        """Candidates in one frame, and its foreground mask (on every second pixel for large
        frames: see ``coarse``)."""
        cv2 = self.cv2
        h, w = frame.shape[:2]
        coarse = self.method == "background" and w >= COARSE_WIDTH and self.min_radius >= 1.5
        if coarse:
            regions, mask = self._coarse_regions(frame)
            groups = []
            for x0, y0, x1, y1 in regions:
                sub = self._region_mask(frame, x0, y0, x1, y1)
                groups.append(cv2.findContours(sub, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE, offset=(x0, y0))[0])
            contours = [c for g in groups for c in g]
        else:
            mask = self.foreground(frame)
            contours = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)[0]
        big = []
        for c in contours:
            if len(c) < 3:
                continue
            x, y, bw, bh = cv2.boundingRect(c)
            if bw * bh < self.min_area:
                continue
            # A ball cut by the image border has a biased centre; a blob wider than the
            # largest ball is not a ball in any direction (but may hold one: see below).
            whole = not (x <= 0 or y <= 0 or x + bw >= w or y + bh >= h or min(bw, bh) > 2.2 * self.max_radius + 2)
            a = cv2.contourArea(c)
            if a + 0.5 * cv2.arcLength(c, True) < self.min_area:
                continue
            if whole or a >= SPLIT_AREA:
                big.append((a, c, (x, y, bw, bh), whole))
        big.sort(key=lambda item: -item[0])
        out = []
        for a, c, box, whole in big[:MAX_PER_FRAME]:
            if a >= SPLIT_AREA and self.method == "background":
                out.extend(k for k in self._inner_blobs(frame, c, box, index)
                           if k.bbox[0] > 0 and k.bbox[1] > 0 and k.bbox[0] + k.bbox[2] < w and k.bbox[1] + k.bbox[3] < h)
            if not whole or (self.keep is not None and self._touches_ignored(c, box)):
                continue
            cand = measure(cv2, frame, self.lit, c, box, index, self.colour, self.gain)
            if cand is not None and cand.radius <= self.max_radius:
                out.append(cand)
        return out, mask

    def _inner_blobs(self, frame: np.ndarray, contour: np.ndarray, box: tuple[int, int, int, int], index: int) -> list[Candidate]:
        """Balls inside a large blob: the ball in front of a person walking by (or on a hand)
        merges with it in the difference from the background. Inside the blob, pixels that
        differ from the blob's own colour form the candidates, measured against the blob's
        colour around them."""
        cv2 = self.cv2
        x, y, bw, bh = box
        region = np.zeros((bh, bw), np.uint8)
        cv2.drawContours(region, [contour], -1, 1, thickness=-1, offset=(-x, -y))
        inside = cv2.erode(region, np.ones((5, 5), np.uint8)).astype(bool)
        patch = frame[y:y + bh, x:x + bw]
        if inside.sum() < SPLIT_AREA // 2:
            return []
        own = np.median(patch[inside], axis=0)
        diff = np.abs(patch.astype(np.int16) - own.astype(np.int16)).max(axis=2)
        t = float(self.threshold) if self.threshold is not None else 12.0
        # Twice the threshold: the blob's own shading and texture are not a ball.
        sub = ((diff > 2.0 * t) & inside).astype(np.uint8) * 255
        sub = cv2.morphologyEx(sub, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
        contours = cv2.findContours(sub, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE, offset=(x, y))[0]
        found = []
        for c in sorted(contours, key=lambda k: -cv2.contourArea(k))[:MAX_INNER]:
            bx, by, w2, h2 = cv2.boundingRect(c)
            if w2 * h2 < self.min_area or cv2.contourArea(c) >= 0.5 * inside.sum():
                continue
            cand = measure(cv2, frame, None, c, (bx, by, w2, h2), index, self.colour, 1.0)
            if cand is not None and cand.radius <= self.max_radius:
                found.append(cand)
        return found
