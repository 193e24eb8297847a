"""Kinovea trajectory exports: what Kinovea writes, and the clock it rounds.

Kinovea (a video-analysis program) exports a trajectory two ways (learned from its exporters,
Kinovea.ScreenManager/Exporters/Spreadsheet):

- CSV: one table indexed by time, the header ``"Time","ball/0/X","ball/0/Y"`` (object name,
  point key -- ``0`` for a trajectory's single point -- and axis), every cell quoted, an empty
  cell where an object has no point at that time; a decimal comma with ``;`` between cells when
  the user's locale or preference writes one.
- Gnuplot text: ``#Kinovea Trajectory data export``, ``#T X Y``, then one section per
  trajectory: ``# name`` and lines ``t x y`` separated by spaces.

Neither names a unit. Lengths are in the unit of the video's calibration (Kinovea's calibration
dialogs offer mm, cm, m, inches...); times in the user's time-code preference: seconds rounded to
the millisecond by default, else milliseconds, frames, microseconds, hundredths of a minute... The
reader takes seconds and metres unless told otherwise (``--columns 't (ms),x (cm),y (cm)'``), and
the gravity check refuses lengths whose acceleration shows centimetres or millimetres.

Seconds rounded to the millisecond shift every frame's time by up to 0.5 ms: at 240 frames/s
(4.17 ms a frame) that is 12 % of a frame, a velocity error of 12 % from one frame to the next.
The frames are evenly spaced on the video's clock, so the rounding is undone here: the frame
number of every time on a grid of one frame interval, the interval and the clock's start fitted
to the rounded times (the nominal rate, a whole number of frames per second or an NTSC rate, when
the fit agrees with it), and each time replaced by its frame's time when every rounded time lies
within 0.5 ms of it.
"""

from __future__ import annotations

import math
import re

import numpy as np

#: First line of Kinovea's gnuplot text export.
GNUPLOT_TITLE = "#Kinovea Trajectory data export"
#: A Kinovea CSV coordinate header: object name / point key / axis.
_CELL = re.compile(r"^.+/[^/]+/[XY]$")
#: Kinovea writes seconds rounded to this (s).
ROUNDING = 1e-3


def is_csv_header(cells: list[str]) -> bool:
    """A Kinovea CSV trajectory header: ``Time`` first, then ``name/key/X`` and ``name/key/Y``."""
    names = [c.strip().strip('"').strip() for c in cells if c.strip()]
    return len(names) >= 3 and names[0].lower() == "time" and all(_CELL.match(n) for n in names[1:])


def restore_frame_clock(t: np.ndarray, rounding: float = ROUNDING) -> tuple[np.ndarray, float] | None:
    """Times rounded to ``rounding`` (s) put back on an even frame clock: (times, frame interval),
    or None when they are not such a clock (frames missing is fine; a time off the clock by more
    than the rounding is not) or were not rounded (already on the clock within 1e-9 s)."""
    t = np.asarray(t, dtype=float)
    n = t.size
    if n < 5 or not np.all(np.diff(t) > 0):
        return None
    on_grid = np.abs(t / rounding - np.round(t / rounding))
    if float(np.max(on_grid)) > 1e-6:
        return None  # not written on the rounding grid: nothing to undo
    span = float(t[-1] - t[0])
    smallest = float(np.min(np.diff(t)))
    # the frame interval: the largest span/m whose grid holds every time within the rounding
    for m in range(n - 1, min(4 * (n - 1), int(span / max(smallest - rounding, rounding * 0.5)) + 1) + 1):
        c0, c1 = float(t[0]), span / m
        for _ in range(3):  # frame numbers, then the clock fitted to them, twice more
            k = np.round((t - c0) / c1)
            k -= k[0]
            if np.any(np.diff(k) <= 0):
                break
            (c0, c1), *_ = np.linalg.lstsq(np.vstack([np.ones(n), k]).T, t, rcond=None)
        if np.any(np.diff(k) <= 0):
            continue
        fitted = c0 + c1 * k
        if float(np.max(np.abs(fitted - t))) <= 0.55 * rounding:  # half the rounding, and the fit's own error
            if float(np.max(np.abs(fitted - t))) <= 1e-9 or c1 <= 0 or not math.isfinite(c1):
                return None
            return _nominal(t, k, float(c0), float(c1), rounding)
    return None


def _nominal(t: np.ndarray, k: np.ndarray, c0: float, c1: float, rounding: float) -> tuple[np.ndarray, float]:
    """The clock with the video's nominal rate when the fitted interval agrees with one (a whole
    number of frames per second, or an NTSC rate N x 1000/1001) within three of its standard
    errors; else the fitted clock. Rounding errors are uniform: sigma = rounding / sqrt(12)."""
    centred = k - k.mean()
    sd = rounding / math.sqrt(12.0) / math.sqrt(float(centred @ centred))
    rate = 1.0 / c1
    for nominal in (round(rate), round(rate * 1.001) / 1.001):
        if nominal <= 0:
            continue
        dt = 1.0 / nominal
        if abs(dt - c1) <= 3.0 * sd:
            start = float(np.mean(t - dt * k))
            clock = start + dt * k
            if float(np.max(np.abs(clock - t))) <= 0.55 * rounding:
                return clock, dt
    return c0 + c1 * k, c1


def gnuplot_sections(numbered: list[tuple[int, str]], start: int) -> list[tuple[str, int, list[tuple[int, str]]]]:
    """The sections of a gnuplot export from line index ``start``: (name, line of the name,
    [(line number, text) of its rows])."""
    sections: list[tuple[str, int, list[tuple[int, str]]]] = []
    for line_no, text in numbered[start:]:
        s = text.strip()
        if not s:
            continue
        if s.startswith("#"):
            body = s[1:].strip()
            if s == GNUPLOT_TITLE or body.upper().replace(" ", "") == "TXY":
                continue
            sections.append((body, line_no, []))
            continue
        if not sections:
            sections.append(("", line_no, []))
        sections[-1][2].append((line_no, text))
    return [sec for sec in sections if sec[2]]


__all__ = ["GNUPLOT_TITLE", "ROUNDING", "gnuplot_sections", "is_csv_header", "restore_frame_clock"]
