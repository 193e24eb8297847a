"""A view whose scale changes during the clip: an optical zoom, or the camera moving along its axis.

The calibration maps one frame's pixels to metres; where the view's scale changes, the same
point of the scene moves away from or towards the image centre and the ball's positions scale
with it (a zoom of 2 % over a hand toss moved g by 0.9 %, 5 % by 2.5 %). Camera shake is lined
up with the background (track.py, Steadier), but a zoom is not undone: lining up needs the zoom
the calibration was taken at, which the clip does not tell. So the scale is measured and a
change reported: corners of the background (OpenCV's goodFeaturesToTrack) are followed into
frames spread over the clip by pyramidal Lucas-Kanade flow and a rotation, uniform scale and
shift fitted to them with RANSAC (estimateAffinePartial2D), which the ball, a hand or a person
walking by do not move.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

#: The scale changing by this much (px at the frame's corners, from its centre) is reported.
ZOOM_PX = 1.0
#: Fewest corners followed for a frame's scale to count.
MIN_POINTS = 20


def _grey(cv2: Any, img: np.ndarray, factor: float, size: tuple[int, int]) -> np.ndarray:
    g = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY) if img.ndim == 3 else img
    return cv2.resize(g, size, interpolation=cv2.INTER_AREA) if factor > 1.0 else g


def view_scales(cv2: Any, reference: np.ndarray, frames: list[np.ndarray]) -> np.ndarray:
    """Each frame's scale against ``reference`` (1: the same; NaN where too few corners could be
    followed), on images at most 640 px wide."""
    h, w = reference.shape[:2]
    factor = max(1.0, w / 640.0)
    size = (int(round(w / factor)), int(round(h / factor)))
    ref = _grey(cv2, reference, factor, size)
    pts = cv2.goodFeaturesToTrack(ref, maxCorners=400, qualityLevel=0.01, minDistance=8, blockSize=7)
    out = np.full(len(frames), math.nan)
    if pts is None or len(pts) < MIN_POINTS:
        return out
    for i, f in enumerate(frames):
        if f.shape[:2] != reference.shape[:2]:
            continue
        nxt, status, _ = cv2.calcOpticalFlowPyrLK(ref, _grey(cv2, f, factor, size), pts, None, winSize=(21, 21), maxLevel=3)
        ok = status.ravel() == 1
        if ok.sum() < MIN_POINTS:
            continue
        m, inliers = cv2.estimateAffinePartial2D(pts[ok], nxt[ok], method=cv2.RANSAC, ransacReprojThreshold=1.0)
        if m is None or inliers is None or int(inliers.sum()) < MIN_POINTS:
            continue
        out[i] = math.sqrt(abs(float(np.linalg.det(m[:, :2]))))
    return out


def zoom_warning(scales: np.ndarray, width: int, height: int) -> str | None:
    """A warning when the scales spread by more than ZOOM_PX at the frame's corners."""
    s = scales[np.isfinite(scales)]
    if len(s) < 3:
        return None
    spread = float(s.max() - s.min())
    corner = 0.5 * math.hypot(width - 1, height - 1) * spread
    if corner <= ZOOM_PX:
        return None
    return (f"the view zooms: its scale changes by {100 * spread:.2g} % over the clip ({float(s.min()):.4f} to "
            f"{float(s.max()):.4f} of the background's, in {len(s)} frames spread over it: an optical zoom, or the camera "
            f"moving along its axis); zooming is not undone and one calibration holds for one zoom only, so the positions "
            f"scale with it (by up to {corner:.1f} px at the frame's corners) and so do speeds and g: track the frames of "
            "one zoom (--start/--end)")
