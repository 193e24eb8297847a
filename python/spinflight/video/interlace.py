"""Interlaced footage: a frame woven from two fields exposed half a frame apart.

An interlaced camera (broadcast and older camcorders, some action cameras' "i" modes, 1080i
television recordings) exposes the even image rows and the odd ones 1/(2 fps) apart and stores
them in one frame. A moving ball then shows as two half-images shifted by its motion over half
a frame, interleaved row by row ("combing"): its centroid is the mean of two times' positions
and its shape is torn. The sign is a difference image that alternates from row to row far more
than from column to column where the ball is.
"""

from __future__ import annotations

import numpy as np

#: A row-to-row alternation this many times the column-to-column one is combing.
COMBED = 2.0


def combing(frame: np.ndarray, background: np.ndarray, u: float, v: float, reach: float) -> float:
    """How much more the difference from the background alternates along the columns (row to
    row) than along the rows, in the box of half-size ``reach`` px about (u, v): the mean
    absolute second difference down the columns over that across the rows. About 1 for a
    progressive frame; well above it where a moving object is torn into two fields. NaN when
    the box is too small or flat."""
    h, w = frame.shape[:2]
    r = int(np.ceil(reach)) + 2
    x0, x1 = max(int(u) - r, 0), min(int(u) + r + 1, w)
    y0, y1 = max(int(v) - r, 0), min(int(v) + r + 1, h)
    if x1 - x0 < 5 or y1 - y0 < 5:
        return float("nan")
    f = frame[y0:y1, x0:x1].astype(np.float32)
    b = background[y0:y1, x0:x1].astype(np.float32)
    d = (f - b).sum(axis=2) if f.ndim == 3 else f - b
    down = np.abs(d[1:-1, 1:-1] - 0.5 * (d[:-2, 1:-1] + d[2:, 1:-1])).mean()
    across = np.abs(d[1:-1, 1:-1] - 0.5 * (d[1:-1, :-2] + d[1:-1, 2:])).mean()
    return float(down / across) if across > 0 else float("nan")


def field_image(cv2, frame: np.ndarray, parity: int) -> np.ndarray:
    """Field ``parity`` (0: the even rows, the top field; 1: the odd rows) of a woven frame as a
    full-size image: each field row r put back at its own frame row 2 r + parity, the rows
    between filled linearly. Pixel coordinates are the frame's, so the half-line offset between
    the two fields is kept where it belongs (a ball's centre in either field image is where it
    was in the frame) and the calibration applies as it is."""
    h, w = frame.shape[:2]
    rows = frame[parity::2]
    # dst(x, y) = rows(x, (y - parity) / 2)
    m = np.array([[1.0, 0.0, 0.0], [0.0, 0.5, -0.5 * parity]])
    return cv2.warpAffine(rows, m, (w, h), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP, borderMode=cv2.BORDER_REPLICATE)


def fields_of(cv2, items, first: int = 0):
    """Each (index, stamp, frame) as two (2 index + j, stamp, field image) in time order: the
    field of parity ``first`` (0: top field first) then the other. The stamps stay the frame's;
    the fields' times are set from the field index."""
    for index, stamp, frame in items:
        for j, parity in enumerate((first, 1 - first)):
            yield 2 * index + j, stamp, field_image(cv2, frame, parity)
