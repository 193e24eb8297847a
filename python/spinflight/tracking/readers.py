"""Read tracked flights: tables of (t, x, z) from video-analysis tools, in SI units.

Formats (``format=None`` detects them):

- ``logger-pro``: Logger Pro text exports, tab- or comma-separated. Column headers carry the
  name and unit (``Time (s)``, ``X (m)``, ``Y (m)``); several data sets may sit side by side,
  named by a line above the headers (``Latest``, ``Data Set 1``) or by a prefix
  (``Latest: Time (s)``). The "Vernier Format" export (a data-set name line, then long names,
  short names and units on three lines) is read too. In Logger Pro's video analysis Y is up.
- ``tracker``: Tracker data exports: a first line naming the tracked mass (``mass A``), then a
  header such as ``t,x,y`` (y up).
- ``csv``: plain CSV with one header line, optional leading ``#`` comment lines and units in the
  headers, e.g. ``t (s),x (m),z (m)``.
- ``vicon``, ``motive``, ``qualisys``: motion-capture exports (Vicon Nexus/Tracker CSV, OptiTrack
  Motive CSV, Qualisys QTM TSV; see :mod:`.mocap`), one marker or rigid body chosen with
  ``object=``; their frame rate, length unit and gaps are read from the export. Motive's frame is
  taken as y up, the others' as z up.
- ``trc``: OpenSim TRC marker files (as OpenSim, Pose2Sim, Vicon, Motive and Qualisys write them;
  see :mod:`.mocap`), one marker chosen with ``object=``; time from its Time column, lengths in
  its Units; y up as OpenSim has it unless the marks fall along another of its axes (then that
  one, said in the notes).
- ``c3d``: C3D files (binary, told from their bytes; see :mod:`.c3d_file`): one point chosen
  with ``object=``, time from its frame numbers and rate, the up axis from its ``POINT:Y_SCREEN``,
  frames where the point was not seen left out.

A wide table with one column triple per tracked point (``ball_x, ball_y, ball_z, ball_error,
ball_ncams``, as anipose writes, with a frame column ``fnum``) reads the point named by
``object=``, its quality columns under their plain names (``error``, ``ncams``). DLTdv and Argus
``*xyzpts.csv`` (``pt1_X,pt1_Y,pt1_Z`` or ``ball_x,...``, no time column: row k is frame k from
1, timed by ``frame_rate=``) are such tables; the ``*xyzres.csv`` saved beside one is joined to it
as each point's residual, DLTdv's ``*xyzCI.csv`` as each point's standard deviation (``sigma``). ``kinovea``: Kinovea trajectory exports (see :mod:`.kinovea`), CSV
(``"Time","ball/0/X","ball/0/Y"``) or gnuplot text, their millisecond-rounded times put back on
the video's frame clock.

The up axis may point down in the file (``vertical="-y"``: a camera frame with y down); the
level frame then takes its negative as up. Every flight read is checked against gravity (see
:mod:`.gravity`): an up axis the marks contradict is refused, naming the axis they show.

Units understood in headers, in brackets or as a suffix (``t (ms)``, ``x [mm]``, ``time_ms``,
``x_mm``): s, ms, us, ns for time; m, cm, mm for lengths. A column without a unit is taken as
SI. The clock may be clock readings (ISO 8601 ``2025-03-14T10:21:07.125Z``, a time of day
``10:21:07.125``, also over midnight) or absolute numbers (seconds since 1970): times are then
counted from the first row, as the notes say. A frame-number column is timed by ``frame_rate=``
or by a header line that states the rate (``# frame rate: 240``, ``Sampling rate = 500 Hz``). The vertical column is ``z`` when there is one, else ``y``; ``vertical=`` chooses.
Cells left empty (a frame without a mark) drop that row and are counted in ``skipped``.
"""

from __future__ import annotations

import csv
import datetime as _dt
import io
import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from . import kinovea, mocap
from .c3d_file import C3DError, is_c3d, read_c3d
from .gravity import G, check_gravity
from .tracker_project import TrackerProject, TrackerProjectError, parse_tracker_project, read_tracker_project

#: Fewest points a flight may have (the paper's estimate alone uses four).
MIN_POINTS = 5
#: Largest coordinate (m) and time (s) accepted: a tracked flight spans metres and seconds; a
#: value beyond these is a unit or export mistake and would overflow the model's arithmetic.
MAX_COORDINATE = 1e6
MAX_TIME = 1e7
#: Largest file read as a tracked flight (bytes; reading needs about 20 times the file size in
#: memory); a larger one is refused before it is read.
MAX_FILE_BYTES = 128 * 1024 * 1024
#: Bytes looked at to tell the kind of a file (text, XML, zip, other binary).
SNIFF_BYTES = 8192

TIME_UNITS: dict[str, float] = {
    "s": 1.0, "sec": 1.0, "second": 1.0, "seconds": 1.0, "ms": 1e-3,
    "us": 1e-6, "\u00b5s": 1e-6, "\u03bcs": 1e-6, "ns": 1e-9,
}
LENGTH_UNITS: dict[str, float] = {
    "m": 1.0, "meter": 1.0, "meters": 1.0, "metre": 1.0, "metres": 1.0,
    "cm": 1e-2, "mm": 1e-3,
    "millimeter": 1e-3, "millimeters": 1e-3, "millimetre": 1e-3, "millimetres": 1e-3,
    "centimeter": 1e-2, "centimeters": 1e-2, "centimetre": 1e-2, "centimetres": 1e-2,
}
_TIME_NAMES = {"t", "time", "times", "timestamp", "timestamps", "datetime", "clock", "elapsed", "elapsedtime",
               "capturetime", "timeofday", "utc"}
#: Columns that number frames (a time column when the frame rate is given).
_FRAME_NAMES = {"frame", "frames", "frameno", "framenumber", "framenr", "frameindex", "frame#", "framecount",
                "fnum", "framenum", "frameid", "frameidx"}
#: Columns that tell several tracked objects apart in one table.
_ID_NAMES = {"id", "object", "objectid", "obj", "marker", "markerid", "ball", "ballid", "trackid", "target", "targetid", "label"}
_AXIS_NAMES = {
    axis: {axis, f"{axis}position", f"position{axis}", f"{axis}pos"} for axis in ("x", "y", "z")
}
FORMATS = ("logger-pro", "tracker", "csv", "vicon", "motive", "qualisys", "kinovea", "trc")
#: Formats told from the bytes (``format=`` is for text tables).
BINARY_FORMATS = ("tracker-project", "c3d")


class TrackingFileError(ValueError):
    """A tracked-flight file that cannot be read: names the file, the line and the problem."""

    def __init__(self, source: str, line: int | None, problem: str) -> None:
        self.source = source
        self.line = line
        self.problem = problem
        where = f"{source}:{line}" if line is not None else source
        super().__init__(f"{where}: {problem}")


@dataclass(frozen=True)
class QualityColumn:
    """One quality column of a flight: ``name`` is its plain name (lower case, no spaces or
    underscores: ``residual``, ``ncams``, ``meanmarkererror``), ``text`` the header as written,
    ``unit`` its unit when the file gives one, ``kind`` what it measures ("error": a length or
    pixel error, larger is worse; "count": cameras that saw the point; "score": a confidence)."""

    name: str
    text: str
    unit: str | None
    kind: str
    values: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class TrackedFlight:
    """One tracked flight, SI units, in a level frame: x (and y in 3D) horizontal, z up.

    2D data give x and z; 3D data also give y, the second horizontal coordinate, with (x, y, z)
    right-handed. ``axes`` names the data's own axis behind each of x, (y,) z: ``("x", "z")``
    for 2D data with z up, ``("z", "x", "y")`` for 3D data whose up axis is y (its horizontal
    axes taken in the order that keeps the frame right-handed). ``columns`` are the header cells
    that gave t and those coordinates; ``skipped`` counts rows dropped because one of those cells
    was empty; ``lines`` holds the file line of every point.
    """

    t: np.ndarray  # s
    x: np.ndarray  # m
    z: np.ndarray  # m
    source: str = "<arrays>"
    format: str = "arrays"
    columns: tuple[str, ...] = ("t", "x", "z")
    units: tuple[str, ...] = ("s", "m", "m")
    skipped: int = 0
    data_set: str | None = None
    data_sets: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    lines: np.ndarray | None = field(default=None, repr=False)
    y: np.ndarray | None = None  # m, second horizontal coordinate of 3D data
    axes: tuple[str, ...] = ("x", "z")
    track: str | None = None  # the Tracker track read
    #: Quality columns of the points (residual, reprojection error, cameras...), one value per
    #: point in the column's own unit (NaN where the file left the cell empty).
    quality: tuple[QualityColumn, ...] = field(default=(), repr=False)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def is_3d(self) -> bool:
        return self.y is not None

    @property
    def name(self) -> str:
        """A short label: the file name, with the data set when there are several."""
        base = os.path.basename(self.source)
        if self.track:
            return f"{base} [{self.track}]"
        return f"{base} [{self.data_set}]" if self.data_set and len(self.data_sets) > 1 else base

    def to_level(self, vector: Sequence[float]) -> np.ndarray:
        """A vector given in the data's own frame (components along its x, y, z) in this level
        frame (x, y, z with z up; y = z x x, so the frame is right-handed when the data's is)."""
        v = np.asarray(vector, dtype=float)
        if v.shape != (3,):
            raise ValueError(f"a vector in the data's frame needs three components, got {vector!r}")
        unit = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]), "z": np.array([0.0, 0.0, 1.0])}
        unit.update({f"-{k}": -u for k, u in list(unit.items())})
        horizontal, up = self.axes[0], self.axes[-1]
        if up not in unit:  # a vertical column named by its header: the data's z taken as up
            up = "z" if horizontal != "z" else "y"
        e_x, e_z = unit.get(horizontal, unit["x"]), unit[up]
        e_y = np.cross(e_z, e_x)
        return np.array([v @ e_x, v @ e_y, v @ e_z])

    def select(self, keep: np.ndarray, note: str | None = None) -> TrackedFlight:
        """The same flight restricted to the points where ``keep`` is true."""
        keep = np.asarray(keep, dtype=bool)
        notes = self.notes + ((note,) if note else ())
        return replace(
            self, t=self.t[keep], x=self.x[keep], z=self.z[keep],
            y=None if self.y is None else self.y[keep],
            lines=None if self.lines is None else self.lines[keep], notes=notes,
            quality=tuple(replace(q, values=q.values[keep]) for q in self.quality),
        )

    def quality_column(self, name: str) -> QualityColumn:
        """The quality column called ``name`` (its header, or its plain name such as ``residual``
        or ``ncams``, any case); ValueError listing the ones there are."""
        key = "".join(name.split()).replace("_", "").lower()
        for q in self.quality:
            if q.text == name or q.name == key or "".join(q.text.split()).replace("_", "").lower() == key:
                return q
        have = ", ".join(repr(q.text) for q in self.quality) or "none"
        raise ValueError(f"{self.name}: no quality column {name!r}; quality columns: {have}")

    @classmethod
    def from_arrays(
        cls, t: Sequence[float], x: Sequence[float], z: Sequence[float], source: str = "<arrays>",
        y: Sequence[float] | None = None, **info: object
    ) -> TrackedFlight:
        """A flight from arrays (s, m), checked like a file: finite, enough points, t increasing.
        Give ``y`` for a 3D flight (x, y horizontal, z up)."""
        ta, xa, za = (np.asarray(a, dtype=float) for a in (t, x, z))
        ya = None if y is None else np.asarray(y, dtype=float)
        arrays = [("t", ta), ("x", xa), ("z", za)] + ([("y", ya)] if ya is not None else [])
        if not all(a.ndim == 1 and a.shape == ta.shape for _, a in arrays):
            shapes = ", ".join(f"{n} {a.shape}" for n, a in arrays)
            raise TrackingFileError(source, None, f"t, x, z (and y) must be 1-D arrays of one length, got {shapes}")
        for name, a in arrays:
            bad = np.flatnonzero(~np.isfinite(a))
            if bad.size:
                raise TrackingFileError(source, None, f"{name}[{bad[0]}] = {a[bad[0]]} is not a finite number")
            big = np.flatnonzero(np.abs(a) > (MAX_TIME if name == "t" else MAX_COORDINATE))
            if big.size:
                limit = f"{MAX_TIME:g} s" if name == "t" else f"{MAX_COORDINATE:g} m"
                raise TrackingFileError(source, None, f"{name}[{big[0]}] = {a[big[0]]:g} is beyond +-{limit} (not a tracked flight)")
        if ya is not None:
            info.setdefault("axes", ("x", "y", "z"))
            info.setdefault("columns", ("t", "x", "y", "z"))
            info.setdefault("units", ("s", "m", "m", "m"))
        flight = cls(ta, xa, za, source=source, y=ya, **info)  # type: ignore[arg-type]
        _check_points(flight, None)
        return flight


def _axis_name(axis: str, sign: int) -> str:
    negative = axis.startswith("-") != (sign < 0)
    return ("-" if negative else "") + axis.lstrip("-")


#: Unit-less lengths whose acceleration across the path exceeds this many g are not metres: a
#: ball's lift stays below ~10 g (a table-tennis loop at 30 m/s: ~8 g); centimetres read as
#: metres give ~100 g, millimetres ~1000 g.
ACROSS_LIMIT_G = 20.0


def check_up_axis(flight: TrackedFlight, explicit: bool = False, units_stated: bool = True) -> None:
    """Refuse a flight whose marks show gravity along another axis than the chosen up axis
    (see :mod:`.gravity`), with the axis they show and how to choose it; with ``units_stated``
    False (the file names no length or time unit), also one whose marks accelerate across their
    path far beyond a ball's (:data:`ACROSS_LIMIT_G`): lengths in cm or mm taken as metres."""
    level = [flight.x] + ([flight.y] if flight.y is not None else []) + [flight.z]
    result = check_gravity(flight.t, np.column_stack(level))
    if not units_stated and result.windows >= 2 and result.across > ACROSS_LIMIT_G * G:
        ratio = result.across / G
        guess = "centimetres" if ratio < 300 else "millimetres"
        unit = "cm" if ratio < 300 else "mm"
        coords = ",".join(["t"] + [f"{a} ({unit})" for a in sorted(a.lstrip("-") for a in flight.axes)])
        raise TrackingFileError(
            flight.source, None,
            f"the file names no units, and read as metres and seconds the marks accelerate across their path at "
            f"{result.across:.4g} m/s^2 ({ratio:.0f} g; a ball's lift is a few g at most): the lengths are likely "
            f"{guess} (or the times not seconds); write the units in the header or pass --columns '{coords}' "
            f"(columns=); if they really are metres and seconds, say so: --columns with (m) and (s), "
            f"or skip the check with --no-gravity-check (gravity_check=False)",
        )
    if not result.contradicts or result.best is None:
        return
    i, sign = result.best
    want = _axis_name(flight.axes[i], sign)
    now = flight.axes[-1]
    # in the file's own axes
    acc = ", ".join(f"{a.lstrip('-')} {v * (-1 if a.startswith('-') else 1):+.2f}"
                    for a, v in sorted(zip(flight.axes, result.acceleration), key=lambda p: p[0].lstrip("-")))
    down = "+" + want[1:] if want.startswith("-") else "-" + want  # gravity's direction
    seen = f"the marks accelerate at ({acc}) m/s^2 (median over {result.windows} windows of free flight)"
    if flight.format == "tracker-project":
        raise TrackingFileError(
            flight.source, None,
            f"gravity points along {down} of the project's coordinate system, "
            f"not along -y: {seen}; the axes are turned: in Tracker turn the coordinate axes so that y points up, and save again "
            f"(a flight that truly moves so, e.g. on a tilted table, can be read with --no-gravity-check, gravity_check=False)",
        )
    how = "by default" if not explicit else "as given"
    option = f"--vertical={want}" if want.startswith("-") else f"--vertical {want}"
    raise TrackingFileError(
        flight.source, None,
        f"up axis {now} ({how}) contradicts the data: gravity points along {down}, "
        f"{seen}; pass {option} (vertical={want!r}), or, for a flight that truly moves so (on a tilted table, "
        f"in a centrifuge...), skip this check with --no-gravity-check (gravity_check=False)",
    )


#: The note of a flight read with ``gravity_check=False`` (``--no-gravity-check``).
GRAVITY_CHECK_SKIPPED = ("up axis and units not checked against gravity (--no-gravity-check, gravity_check=False): "
                         "a wrong up axis or unit is not caught")


def _check_points(flight: TrackedFlight, lines: np.ndarray | None) -> None:
    n = len(flight)
    if n < MIN_POINTS:
        raise TrackingFileError(
            flight.source, None,
            f"too few points: {n} with t, x and z (at least {MIN_POINTS} are needed)",
        )
    dt = np.diff(flight.t)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        line = int(lines[i]) if lines is not None else None
        prev = f" (line {int(lines[i - 1])})" if lines is not None else ""
        raise TrackingFileError(
            flight.source, line,
            f"time not increasing: t = {flight.t[i]:.9g} s after t = {flight.t[i - 1]:.9g} s{prev}",
        )


# ---------------------------------------------------------------------------------------------
# Header cells


#: The index of the column made up for a table whose rows are frames: the row's position.
ROW_NUMBER = -1


@dataclass
class _Column:
    index: int
    text: str  # the header cell as written
    group: str | None  # data set
    name: str  # normalised: lower case, no spaces or underscores
    unit: str | None


def _split_unit(cell: str) -> tuple[str, str | None]:
    """``"X (m)"`` -> ("X", "m"), ``"t"`` -> ("t", None), in one pass (no backtracking regex:
    a header cell of thousands of spaces costs linear time)."""
    cell = cell.strip()
    if cell.endswith(")") or cell.endswith("]"):
        opener = "(" if cell.endswith(")") else "["
        i = cell.rfind(opener)
        inner = cell[i + 1:-1] if i >= 0 else ""
        if i >= 0 and ")" not in inner and "]" not in inner:
            return cell[:i].strip(), inner
    return cell, None


def _parse_header_cell(index: int, text: str, group: str | None) -> _Column:
    cell = text.strip().strip('"').strip()
    if ":" in cell:
        prefix, rest = cell.split(":", 1)
        if prefix.strip() and rest.strip():
            group, cell = prefix.strip(), rest.strip()
    name_text, unit = _split_unit(cell)
    if unit is None and "_" in name_text.strip():
        # a unit written as a suffix, as scripts name columns: t_s, time_ms, x_mm
        base, suffix = name_text.strip().rsplit("_", 1)
        key = "".join(base.split()).replace("_", "").lower()
        if suffix.lower() in TIME_UNITS and key in _TIME_NAMES or suffix.lower() in LENGTH_UNITS and any(
                key in names for names in _AXIS_NAMES.values()):
            name_text, unit = base, suffix
    name = "".join(name_text.split()).replace("_", "").lower()
    return _Column(index, text.strip().strip('"'), group, name, unit.strip() if unit is not None else None)


def _role(col: _Column) -> str | None:
    if col.name in _TIME_NAMES:
        return "t"
    for axis, names in _AXIS_NAMES.items():
        if col.name in names:
            return axis
    return None


def _scale(source: str, line: int, col: _Column, role: str) -> tuple[float, str]:
    table = TIME_UNITS if role == "t" else LENGTH_UNITS
    kind = "time" if role == "t" else "length"
    if col.unit is None or col.unit == "":
        return 1.0, "s" if role == "t" else "m"
    key = col.unit.strip().lower()
    if key not in table:
        allowed = "s, ms" if role == "t" else "m, cm, mm"
        hint = " (calibrate the video's scale in the tracking tool first)" if key in ("px", "pixel", "pixels") else ""
        raise TrackingFileError(
            source, line,
            f"column {col.text!r}: unit {col.unit!r} is not a {kind} unit; use one of {allowed}{hint}",
        )
    return table[key], key


# ---------------------------------------------------------------------------------------------
# Parsing


def _delimiter(line: str) -> str:
    # A semicolon before a comma: "0,5;1,25" is semicolon-separated with decimal commas.
    for d in ("\t", ";", ","):
        if d in line:
            return d
    return " "


def _detect_delimiter(lines: Sequence[str]) -> str:
    """The delimiter of headerless numeric lines: the first of tab, semicolon, comma and
    whitespace that splits every sample line into the same number (>= 2) of numbers."""
    for d in ("\t", ";", ",", " "):
        counts = set()
        for line in lines:
            cells = _cells(line, d)
            if len(cells) < 2 or not all(_is_number_or_missing(c, d) for c in cells) or not any(_is_number(c, d) for c in cells):
                break
            counts.add(len(cells))
        else:
            if len(counts) == 1:
                return d
    return _delimiter(lines[0]) if lines else ","


class _BadLine(Exception):
    """A line that cannot be split into cells (the caller adds file and line)."""

    def __init__(self, text: str, problem: str) -> None:
        super().__init__(problem)
        self.text = text
        self.problem = problem


def _cells(line: str, delim: str) -> list[str]:
    if delim == " ":
        return line.split()
    if '"' not in line:  # no quoting: a plain split gives what the csv module would, much faster
        return line.split(delim)
    try:
        return next(csv.reader(io.StringIO(line), delimiter=delim))
    except csv.Error as exc:  # e.g. a cell over the csv module's 128 KiB field limit
        raise _BadLine(line, f"cannot split the line into cells: {exc}") from None
    except StopIteration:
        return []


_DECIMAL_COMMA = re.compile(r"^[+-]?\d+,\d+(?:[eE][+-]?\d+)?$")


#: Cells that mean "no value here": a tracker's dropout (NaN), spreadsheet gaps (#N/A, NA).
MISSING_TOKENS = frozenset({"nan", "-nan", "+nan", "na", "n/a", "#n/a", "#nv", "null", "none", "--", "?"})


def _number(text: str, delim: str) -> float | None:
    """A cell's value; None for an empty cell or a dropout (NaN, #N/A, ...); ValueError when it
    is not a number."""
    try:
        value = float(text)  # the common case, fast
    except ValueError:
        s = text.strip().strip('"').strip()
        if s == "" or s.lower() in MISSING_TOKENS:
            return None
        if delim != "," and _DECIMAL_COMMA.match(s):  # Logger Pro in locales with a decimal comma
            s = s.replace(",", ".")
        value = float(s)
    if math.isnan(value):  # a stereo system's dropout: no position on that frame
        return None
    if not math.isfinite(value):
        raise ValueError(text)
    return value


#: Days of clock readings with a date are counted from here.
_CLOCK_BASE = _dt.datetime(2000, 1, 1, tzinfo=_dt.timezone.utc)


def _clock(text: str) -> tuple[int, float, str] | None:
    """A clock reading as seconds: an ISO 8601 date and time (``2025-03-14T10:21:07.125Z``,
    ``2025-03-14 10:21:07,125+01:00``; a time without zone taken as UTC, so differences are
    right) -> (days since 2000-01-01 UTC, s into that day, "date"), a time of day
    ``hh:mm:ss(.fff)`` -> (0, s since midnight, "day"); None when the text is neither. Days and
    seconds apart keep the microseconds that one double of 1.7e9 s would lose."""
    s = text.strip().strip('"').strip()
    if ":" not in s or len(s) > 40:
        return None
    if len(s) >= 10 and s[4:5] == "-" and s[7:8] == "-":
        try:
            when = _dt.datetime.fromisoformat(s.replace(",", ".").replace("Z", "+00:00").replace(" ", "T", 1))
        except ValueError:
            return None
        if when.tzinfo is None:
            when = when.replace(tzinfo=_dt.timezone.utc)
        delta = when - _CLOCK_BASE
        return delta.days, delta.seconds + delta.microseconds * 1e-6, "date"
    parts = s.replace(",", ".").split(":")
    if len(parts) != 3:
        return None
    try:
        h, m, sec = int(parts[0]), int(parts[1]), float(parts[2])
    except ValueError:
        return None
    if not (0 <= h <= 24 and 0 <= m < 60 and 0.0 <= sec < 61.0):
        return None
    return 0, h * 3600.0 + m * 60.0 + sec, "day"


def _is_number(text: str, delim: str) -> bool:
    try:
        return _number(text, delim) is not None
    except ValueError:
        return False


def _is_number_or_missing(text: str, delim: str) -> bool:
    try:
        _number(text, delim)
    except ValueError:
        return False
    return True


def _is_numeric_row(cells: list[str], delim: str) -> bool:
    seen = False
    for c in cells:
        try:
            v = _number(c, delim)
        except ValueError:
            return False
        seen = seen or v is not None
    return seen


@dataclass
class _Table:
    header_line: int
    columns: list[_Column]
    rows: list[tuple[int, str]]  # (line number, text): split only when read, so a long file is held once
    delim: str
    unit_line: int | None = None


def _choose_data_set(source: str, line: int, named: Sequence[str], data_set: str | None) -> str | None:
    """The data set asked for (any case), else the one Logger Pro calls "Latest" (its most
    recent run); None when none was asked for and there is no "Latest"."""
    if data_set is not None:
        match = next((g for g in named if g.lower() == data_set.lower()), None)
        if match is None:
            have = ", ".join(repr(g) for g in named) or "none (the file has one unnamed data set)"
            raise TrackingFileError(source, line, f"no data set {data_set!r}; data sets: {have}")
        return match
    return next((g for g in named if g.lower() == "latest"), None)


#: The level frame's horizontal axes (right-handed with the up axis last) for each up axis.
_LEVEL_ORDER = {
    "z": ("x", "y", "z"), "y": ("z", "x", "y"), "x": ("y", "z", "x"),
    # an axis pointing down (a camera's y in image order, a frame with z down): the level
    # frame takes minus that axis as up and stays right-handed
    "-z": ("x", "-y", "-z"), "-y": ("x", "z", "-y"), "-x": ("z", "y", "-x"),
}


@dataclass(frozen=True)
class _Options:
    """What the user said about a table beyond its header."""

    obj: str | None = None  # the object to read from a table of several (id column)
    frame_rate: float | None = None  # Hz, for a table timed by frame numbers
    units: dict[str, str] = field(default_factory=dict)  # role -> unit given with --columns
    vertical_is_default: bool = False  # the up axis is the format's default, not the user's
    frame_rate_from: str | None = None  # the header line that gave the frame rate
    reject: tuple[tuple[str, str, float], ...] = ()  # (column, "<" or ">", limit): rows to drop
    extra_notes: tuple[str, ...] = ()  # said by the caller (a residual file joined to the table)
    gravity_check: bool = True  # False: the up axis and the units are not checked against gravity


def _select(
    source: str, table: _Table, vertical: str | None, data_set: str | None, use: Sequence[str] | None = None,
    opts: _Options = _Options(),
) -> tuple[str | None, list[str | None], list[tuple[str, _Column]], tuple[str, ...]]:
    """Pick the data set and its columns: (group, data sets, [(level axis, column)...] with t
    first, data axes behind the level axes)."""
    groups: list[str | None] = []
    for col in table.columns:
        if col.group not in groups:
            groups.append(col.group)
    named = [g for g in groups if g is not None]
    if not groups:
        raise TrackingFileError(source, table.header_line, "the header names no columns")
    group: str | None = groups[0]
    if data_set is not None or len(groups) > 1:
        group = _choose_data_set(source, table.header_line, named, data_set)
        if group is None:  # no "Latest": the only data set with a time column and coordinates
            timed = [g for g in groups if any(_role(c) == "t" for c in table.columns if c.group == g)
                     and any(_role(c) in ("x", "y", "z") for c in table.columns if c.group == g)]
            if len(timed) > 1:
                listed = ", ".join(repr(g) for g in timed if g is not None)
                raise TrackingFileError(
                    source, table.header_line,
                    f"the table holds {len(timed)} data sets side by side ({listed}; several runs, or several tracks "
                    "of a Tracker export), none called Latest: choose one with --data-set NAME (data_set=)")
            group = timed[0] if timed else groups[0]
    cols = [c for c in table.columns if c.group == group]
    found: dict[str, _Column] = {}
    for c in cols:
        r = _role(c)
        if r is not None and r not in found:
            found[r] = c
    names = ", ".join(repr(c.text) for c in cols)
    label = f" of data set {group!r}" if group else ""
    if use is not None:
        framed = any(c.name in _FRAME_NAMES for c in cols)  # t from a frame column and the rate
        missing = [r for r in use if r not in found and not (r == "t" and framed)]
        if missing:
            raise TrackingFileError(
                source, table.header_line,
                f"--columns {','.join(use)}: no {', '.join(missing)} column{label} in the header; columns: {names}",
            )
        found = {r: c for r, c in found.items() if r in use}
    if "t" not in found:
        frame_col = next((c for c in cols if c.name in _FRAME_NAMES), None)
        if frame_col is None:
            raise TrackingFileError(source, table.header_line, f"no time column (t or Time){label} in the header; columns: {names}")
        if opts.frame_rate is None and frame_col.index == ROW_NUMBER:
            raise TrackingFileError(
                source, table.header_line,
                f"no time column{label}: the rows are video frames (as DLTdv and Argus write them, from frame 1); "
                "give the frame rate with --frame-rate FPS (frame_rate=)",
            )
        if opts.frame_rate is None:
            raise TrackingFileError(
                source, table.header_line,
                f"no time column{label}; column {frame_col.text!r} numbers the frames: give the frame rate with --frame-rate FPS (frame_rate=)",
            )
        found["t"] = frame_col
    up_col: _Column | None = None
    if vertical is not None:
        want = vertical.strip()
        signed = want.lower().lstrip("+")
        if signed.lstrip("-") in ("x", "y", "z") and signed.count("-") <= 1:
            up = signed
            if up.lstrip("-") not in found:
                raise TrackingFileError(source, table.header_line, f"vertical = {vertical!r}: no {up} column{label}; columns: {names}")
        else:
            key = "".join(want.split()).replace("_", "").lower()
            match = [c for c in cols if c.text == want or c.name == key]
            if not match:
                raise TrackingFileError(source, table.header_line, f"vertical = {vertical!r} names no column{label}; columns: {names}")
            up, up_col = want, match[0]
    elif "z" in found:
        up = "z"
    elif "y" in found:
        up = "y"
    else:
        raise TrackingFileError(source, table.header_line, f"no vertical column (y or z){label} in the header; columns: {names}")
    if up_col is not None:  # a vertical column named by its header: 2D against x
        if "x" not in found:
            raise TrackingFileError(source, table.header_line, f"no horizontal column (x){label} in the header; columns: {names}")
        return group, named, [("t", found["t"]), ("x", found["x"]), ("z", up_col)], ("x", up)
    horizontal = [a for a in ("x", "y", "z") if a != up.lstrip("-") and a in found]
    if not horizontal:
        raise TrackingFileError(source, table.header_line, f"no horizontal column (x){label} in the header; columns: {names}")
    if len(horizontal) == 2:
        order = _LEVEL_ORDER[up]
        return group, named, [("t", found["t"])] + [(r, found[a.lstrip("-")]) for r, a in zip("xyz", order)], order
    return group, named, [("t", found["t"]), ("x", found[horizontal[0]]), ("z", found[up.lstrip("-")])], (horizontal[0], up)


def _same_id(a: str, b: str) -> bool:
    if a == b:
        return True
    try:
        return float(a) == float(b)
    except ValueError:
        return a.lower() == b.lower()


def _wide_objects(source: str, table: _Table, opts: _Options, notes: list[str]) -> tuple[_Table, _Options]:
    """A wide table with a column triple per object (``ball_x, ball_y, ball_z, ball_error,
    ball_ncams``, as anipose and other triangulation scripts write) and no plain x, y, z: the
    object's triple as x, y, z (chosen with ``object=`` when there are several) and its own
    quality columns under their plain names."""
    if any(_role(c) in ("x", "y", "z") for c in table.columns):
        return table, opts
    objects: dict[str, dict[str, _Column]] = {}
    for c in table.columns:
        text = _split_unit(c.text)[0].strip()
        cut = max(text.rfind("_"), text.rfind("."), text.rfind(" "), text.rfind("/"))
        if cut <= 0:
            continue
        prefix, tail = text[:cut].strip(), "".join(text[cut + 1:].split()).lower()
        if prefix.endswith("/0"):  # Kinovea: "ball/0/X", the one point of trajectory "ball"
            prefix = prefix[:-2].strip()
        if prefix:
            objects.setdefault(prefix, {})[tail] = c
    names = [n for n, cols in objects.items() if all(a in cols for a in ("x", "y", "z"))]
    if not names:  # 2D points (Kinovea): a pair per point
        names = [n for n, cols in objects.items() if "x" in cols and "y" in cols]
    if not names:
        return table, opts
    try:
        chosen = mocap.choose_object(names, opts.obj, "object")
    except mocap.MocapError as exc:
        first = objects[names[0]]
        raise TrackingFileError(source, table.header_line, f"{exc.problem} (columns {first['x'].text}, {first['y'].text}, ...)") from None
    columns = []
    for c in table.columns:
        mine = next((tail for tail, col in objects[chosen].items() if col is c), None)
        columns.append(replace(c, name=mine) if mine is not None else c)
    own = ", ".join(objects[chosen][a].text for a in ("x", "y", "z") if a in objects[chosen])
    notes.append(f"object {chosen!r} of {len(names)} in a wide table (its columns {own})")
    return replace(table, columns=columns), replace(opts, obj=None)


def _build(
    source: str, fmt: str, table: _Table, vertical: str | None, data_set: str | None, notes: list[str],
    use: Sequence[str] | None = None, opts: _Options = _Options(),
) -> TrackedFlight:
    table, opts = _wide_objects(source, table, opts, notes)
    group, named, roles, axes = _select(source, table, vertical, data_set, use, opts)
    scales, units = [], []
    for role, col in roles:
        given = opts.units.get("t" if role == "t" else (_role(col) or ""))
        if given is not None:
            col = replace(col, unit=given)
        if role == "t" and col.name in _FRAME_NAMES:
            assert opts.frame_rate is not None
            sc, u = 1.0 / opts.frame_rate, "frame"
            said = f" (from the header line {opts.frame_rate_from!r})" if opts.frame_rate_from else ""
            if col.index == ROW_NUMBER:
                notes.append(f"no time column: row k is video frame k (from 1), at {opts.frame_rate:g} frames/s{said}")
            else:
                notes.append(f"time from column {col.text!r} (frame numbers) at {opts.frame_rate:g} frames/s{said}")
        else:
            sc, u = _scale(source, table.unit_line or table.header_line, col, "t" if role == "t" else "x")
        scales.append(sc)
        units.append(u)
    id_cols = [c for c in table.columns if c.group == group and c.name in _ID_NAMES]
    id_col = id_cols[0] if id_cols else None
    if opts.obj is not None and id_col is None:
        names = ", ".join(repr(c.text) for c in table.columns if c.group == group)
        raise TrackingFileError(source, table.header_line, f"object = {opts.obj!r}: the table has no id column (id, object, marker, ...); columns: {names}")
    group_cols = [c for c in table.columns if c.group == group]
    rejects: list[tuple[_Column, str, float, str]] = []
    for name, op, limit in opts.reject:
        col = _find_column(group_cols, name)
        if col is None:
            listed = ", ".join(repr(c.text) for c in group_cols)
            raise TrackingFileError(source, table.header_line, f"reject = '{name}{op}{limit:g}': no column {name!r}; columns: {listed}")
        rejects.append((col, op, limit, f"{name}{op}{limit:g}"))
    quality_cols = [c for c in group_cols if c.name in QUALITY_NAMES]
    quality_values: list[list[float]] = [[] for _ in quality_cols]
    rejected = [0] * len(rejects)
    first_rejected: int | None = None
    k_roles = len(roles)
    values: list[list[float]] = [[] for _ in roles]
    lines: list[int] = []
    ids: list[str] = []
    skipped_ids: list[str] = []
    skipped = 0
    clock_kinds: set[str] = set()
    clock_first: tuple[int, str] | None = None
    clock_day = 0
    numeric_t: int | None = None
    for position, (line_no, text_line) in enumerate(table.rows):
        cells = _cells(text_line, table.delim)
        ident = ""
        if id_col is not None:
            ident = (cells[id_col.index] if id_col.index < len(cells) else "").strip().strip('"').strip()
            if opts.obj is not None and not _same_id(ident, opts.obj):
                ids.append(ident)
                continue
        row: list[float] = []
        for role, col in roles:
            if col.index == ROW_NUMBER:
                row.append(float(position + 1))
                continue
            text = cells[col.index] if col.index < len(cells) else ""
            try:
                v = _number(text, table.delim)
            except ValueError:
                reading = _clock(text) if role == "t" and units[0] != "frame" else None
                if reading is None:
                    raise TrackingFileError(
                        source, line_no, f"column {col.text!r}: {text.strip()[:40]!r} is not a number"
                        + (" or a clock reading (2025-03-14T10:21:07.125Z, 10:21:07.125)" if role == "t" else "")
                    ) from None
                if clock_first is None:
                    clock_first = (line_no, text.strip().strip('"'))
                    clock_day = reading[0]
                v = ((reading[0] - clock_day) * 86400.0 + reading[1]) / scales[0]
                clock_kinds.add(reading[2])
            else:
                if role == "t" and v is not None:
                    numeric_t = numeric_t or line_no
            if v is None:
                break
            if role == "t":
                pass  # absolute times (epoch seconds) are counted from the first below
            elif abs(v * scales[len(row)]) > MAX_COORDINATE:
                limit = MAX_COORDINATE
                unit = "s" if role == "t" else "m"
                raise TrackingFileError(
                    source, line_no, f"column {col.text!r}: {v:g} {units[len(row)]} is beyond +-{limit:g} {unit} (not a tracked flight)"
                )
            row.append(v)
        if len(row) < k_roles:
            # A row of this data set with nothing in it at all is padding after a shorter set.
            if any((cells[c.index].strip() if 0 <= c.index < len(cells) else "") for _, c in roles):
                skipped += 1
                skipped_ids.append(ident)
            continue
        dropped = False
        for j, (col, op, limit, _) in enumerate(rejects):
            try:
                q = _number(cells[col.index] if col.index < len(cells) else "", table.delim)
            except ValueError:
                raise TrackingFileError(source, line_no, f"column {col.text!r}: {cells[col.index].strip()[:40]!r} is not a number") from None
            if q is not None and (q > limit if op == ">" else q < limit):
                rejected[j] += 1
                dropped = True
        if dropped:
            first_rejected = first_rejected or line_no
            continue
        for qc, qvals in zip(quality_cols, quality_values):
            try:
                q = _number(cells[qc.index] if 0 <= qc.index < len(cells) else "", table.delim)
            except ValueError:
                q = None
            qvals.append(math.nan if q is None else q)
        for k in range(k_roles):
            values[k].append(row[k] * scales[k])
        lines.append(line_no)
        ids.append(ident)
    if id_col is not None:
        distinct: dict[str, int] = {}
        for ident in ids:
            distinct[ident] = distinct.get(ident, 0) + 1
        if opts.obj is not None:
            if not any(_same_id(i, opts.obj) for i in distinct):
                listed = ", ".join(repr(i) for i in list(distinct)[:12])
                raise TrackingFileError(source, table.header_line, f"object = {opts.obj!r}: no such value in column {id_col.text!r}; it holds {listed}")
            notes.append(f"object {opts.obj} of column {id_col.text!r}")
        elif len(distinct) > 1:
            listed = ", ".join(f"{i!r} ({n} rows)" for i, n in list(distinct.items())[:12])
            more = f" and {len(distinct) - 12} more" if len(distinct) > 12 else ""
            raise TrackingFileError(
                source, table.header_line,
                f"the table holds {len(distinct)} objects in column {id_col.text!r}: {listed}{more}; choose one with --object ID (object=)",
            )
    for (col, op, limit, text), n in zip(rejects, rejected):
        notes.append(f"{n} rows with {col.text} {op} {limit:g} left out (reject {text!r})"
                     + (f", first at line {first_rejected}" if n and first_rejected else ""))
    quality = []
    for qc, qvals in zip(quality_cols, quality_values):
        qa = np.asarray(qvals, dtype=float)
        quality.append(QualityColumn(qc.name, qc.text, qc.unit, _quality_kind(qc.name), qa))
    if quality and not rejects:
        first = quality[0]
        qv = first.values[np.isfinite(first.values)]
        if qv.size:
            plain = _split_unit(first.text)[0]
            if "".join(plain.split()).replace("_", "").lower() != first.name:
                plain = first.name  # a wide table's column (pt1_dltres) by its plain name
            notes.append(f"quality column {first.text!r}: median {np.median(qv):.4g}, range {qv.min():.4g}..{qv.max():.4g} "
                         f"(used only when asked: --reject '{plain}>LIMIT' or '<LIMIT', --weight {plain!r})")
    line_arr = np.asarray(lines, dtype=int)
    arrays = {role: np.asarray(values[k]) for k, (role, _) in enumerate(roles)}
    arrays["t"] = _absolute_times(source, roles[0][1], arrays["t"], line_arr, clock_kinds, clock_first, numeric_t, notes)
    if fmt == "kinovea":
        arrays["t"] = _kinovea_clock(roles, units, arrays["t"], opts, notes)
    _check_units(source, table.header_line, roles, units, arrays, opts)
    for (role, _), axis in zip(roles[1:], axes):
        if axis.startswith("-"):  # an axis pointing down: its negative is the level axis
            arrays[role] = -arrays[role]
    for k, q in enumerate(quality):
        arrays[f"quality {k}"] = q.values
    arrays, line_arr = _order_in_time(source, arrays, line_arr, notes, id_col)
    quality = [replace(q, values=arrays.pop(f"quality {k}")) for k, q in enumerate(quality)]
    flight = TrackedFlight(
        t=arrays["t"],
        x=arrays["x"],
        z=arrays["z"],
        y=arrays.get("y"),
        axes=axes,
        source=source,
        format=fmt,
        columns=tuple(col.text for _, col in roles),
        units=tuple(units),
        skipped=skipped,
        data_set=group,
        data_sets=tuple(named),
        notes=tuple(notes),
        lines=line_arr,
        quality=tuple(quality),
    )
    _check_points(flight, line_arr)
    stated = all(col.unit or opts.units.get("t" if role == "t" else (_role(col) or "")) or unit == "frame"
                 for (role, col), unit in zip(roles, units))
    if opts.gravity_check:
        check_up_axis(flight, explicit=vertical is not None and not opts.vertical_is_default, units_stated=stated)
    else:
        flight = replace(flight, notes=flight.notes + (GRAVITY_CHECK_SKIPPED,))
    return flight


def _absolute_times(
    source: str, col: _Column, t: np.ndarray, lines: np.ndarray, kinds: set[str], first: tuple[int, str] | None,
    numeric: int | None, notes: list[str],
) -> np.ndarray:
    """Times counted from the first row when the file gives clock readings (ISO 8601, time of
    day) or absolute numbers (seconds since 1970...), said in the notes; refused when the span
    itself is beyond a recording."""
    if t.size == 0:
        return t
    if kinds:
        if numeric is not None:
            raise TrackingFileError(source, numeric, f"column {col.text!r} mixes numbers with clock readings ({first[1] if first else ''!r})")
        if kinds == {"date", "day"}:
            raise TrackingFileError(source, first[0] if first else None, f"column {col.text!r} mixes dates with times of day")
        if kinds == {"day"}:
            # a recording over midnight: the time of day starts again from 0
            back = np.flatnonzero(np.diff(t) < -43200.0)
            for i in back:
                t[i + 1:] += 86400.0
    elif float(np.max(np.abs(t))) <= MAX_TIME:
        return t
    span = float(np.max(t) - np.min(t))
    if span > MAX_TIME:
        i = int(np.argmax(np.abs(t)))
        raise TrackingFileError(source, int(lines[i]), f"column {col.text!r}: times span {span:g} s, beyond +-{MAX_TIME:g} s (not a tracked flight)")
    t0 = float(t[0])
    if kinds:
        notes.append(f"time from the clock readings of column {col.text!r}, counted from the first ({first[1] if first else ''}, line {int(lines[0])})")
    else:
        notes.append(f"absolute times in column {col.text!r} (t = {t0:.6f} s at line {int(lines[0])}, e.g. seconds since 1970) counted from the first row")
    return t - t0


#: Unit-less times stepping by this much (s) or more are not a ball's flight: milliseconds or
#: frame numbers written without a unit.
SUSPECT_TIME_STEP = 1.0
#: Unit-less coordinates spanning more than this (m) are millimetres written without a unit.
SUSPECT_EXTENT = 1000.0


def _check_units(
    source: str, line: int, roles: list[tuple[str, _Column]], units: list[str], arrays: dict[str, np.ndarray], opts: _Options
) -> None:
    """Refuse (with the fix) unit-less columns whose values cannot be seconds and metres."""
    problems: list[str] = []
    fix_t = fix_x = False
    for (role, col), unit in zip(roles, units):
        if col.unit or opts.units.get("t" if role == "t" else (_role(col) or "")) or unit == "frame":
            continue  # the unit is written: trusted
        a = arrays[role]
        if a.size < 3:
            continue
        if role == "t":
            step = float(np.median(np.abs(np.diff(a))))
            if step >= SUSPECT_TIME_STEP:
                fix_t = True
                problems.append(f"column {col.text!r} has no unit and its times step by {step:g} (median), not seconds of a ball's flight")
        else:
            extent = float(np.max(a) - np.min(a))
            if extent > SUSPECT_EXTENT:
                fix_x = True
                problems.append(f"column {col.text!r} has no unit and spans {extent:g}, not metres of a ball's flight")
    if not problems:
        return
    spec = ",".join(
        ("t (ms)" if fix_t else "t") if r == "t" else (_role(c) or r) + (" (mm)" if fix_x else "") for r, c in roles
    )
    what = " and ".join(w for w, on in (("milliseconds", fix_t), ("millimetres", fix_x)) if on)
    frames = "; frame numbers need --frame-rate FPS" if fix_t else ""
    raise TrackingFileError(
        source, line,
        f"{'; '.join(problems)}: if they are {what}, write the units in the header or pass --columns {spec!r}{frames}",
    )


#: Columns that tell how good a position is: an error (residual, reprojection error), a count
#: (cameras that saw the point) or a confidence; reported, and used with ``reject=``.
QUALITY_NAMES = {
    "residual", "residuals", "error", "err", "reprojectionerror", "reprojerror", "reprojection", "rmse",
    "meanmarkererror", "markererror", "triangulationerror", "cameras", "ncameras", "ncams", "numcameras", "cams",
    "camerascount", "cameracount", "views", "nviews", "markercount", "confidence", "conf", "quality",
    "markerquality", "score", "likelihood",
    # DLTdv / Argus residuals (pt1_dltres), standard deviations and uncertainties of a position
    "dltres", "res", "sigma", "sd", "std", "stdev", "uncertainty", "ci",
}


#: Quality columns that count something (cameras, views): more is better.
_COUNT_NAMES = {"cameras", "ncameras", "ncams", "numcameras", "cams", "camerascount", "cameracount", "views", "nviews",
                "markercount"}
#: Quality columns that score a point from 0 to 1 (or a likelihood): more is better, no unit.
_SCORE_NAMES = {"confidence", "conf", "quality", "markerquality", "score", "likelihood"}


def _quality_kind(name: str) -> str:
    return "count" if name in _COUNT_NAMES else "score" if name in _SCORE_NAMES else "error"


def parse_reject(conditions: str | Sequence[str] | None) -> tuple[tuple[str, str, float], ...]:
    """``"residual>2"`` (or several) -> ((column, ">", 2.0), ...): rows whose value in that column
    is above (``>``) or below (``<``) the limit are left out. Raises ``ValueError``."""
    if conditions is None:
        return ()
    items = [conditions] if isinstance(conditions, str) else list(conditions)
    out = []
    for item in items:
        text = str(item).strip()
        op = next((o for o in (">", "<") if o in text), None)
        name, _, limit = text.partition(op) if op else (text, "", "")
        name = name.strip().strip("'\"").strip()
        try:
            value = float(limit.strip().lstrip("="))
        except ValueError:
            value = float("nan")
        if op is None or not name or not math.isfinite(value):
            raise ValueError(f"reject = {item!r}: write COLUMN>LIMIT or COLUMN<LIMIT, e.g. residual>2 or cameras<2")
        out.append((name, op, value))
    return tuple(out)


def _find_column(columns: Sequence[_Column], name: str) -> _Column | None:
    key = "".join(name.split()).replace("_", "").lower()
    return next((c for c in columns if c.text == name), None) or next(
        (c for c in columns if c.name == key or "".join(c.text.split()).replace("_", "").lower() == key), None)


#: Rows this far (in positions) from their place in time order are sorted silently no more:
#: a larger disorder is two recordings in one file.
MAX_DISORDER = 3


def _order_in_time(
    source: str, arrays: dict[str, np.ndarray], lines: np.ndarray, notes: list[str], id_col: _Column | None
) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Rows in time order: repeated rows (the same time and position) dropped, a few rows out of
    order sorted (both said in the notes); two positions at one time, or time that goes far back,
    refused with the lines."""
    t = arrays["t"]
    if t.size < 2 or bool(np.all(np.diff(t) > 0)):
        return arrays, lines
    order = np.argsort(t, kind="stable")
    displaced = np.abs(order - np.arange(t.size))
    if int(displaced.max()) > MAX_DISORDER:
        i = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
        raise TrackingFileError(
            source, int(lines[i]),
            f"time goes back: t = {t[i]:.9g} s after t = {t[i - 1]:.9g} s (line {int(lines[i - 1])}); "
            "the file may hold several recordings: split it into one file per recording",
        )
    coords = [k for k in arrays if k in ("x", "y", "z")]
    st = t[order]
    same = np.flatnonzero(np.diff(st) == 0)
    drop = np.zeros(t.size, dtype=bool)
    conflicts: list[list[int]] = []  # rows (in time order) of one time with different positions
    for i in same:
        a, b = order[i], order[i + 1]
        if all(arrays[k][a] == arrays[k][b] for k in coords):
            drop[b] = True
            continue
        if conflicts and conflicts[-1][-1] == i:
            conflicts[-1].append(i + 1)
        else:
            conflicts.append([i, i + 1])
    if conflicts and len(conflicts) > MAX_CONFLICT_SHARE * t.size:
        a, b = order[conflicts[0][0]], order[conflicts[0][1]]
        hint = (f"choose one object with --object ID (column {id_col.text!r})" if id_col is not None
                else "several objects in one file? keep one object's rows")
        raise TrackingFileError(
            source, int(lines[max(a, b)]),
            f"two different positions at t = {t[a]:.9g} s (lines {int(lines[min(a, b)])} and {int(lines[max(a, b)])}): {hint}",
        )
    if conflicts:
        _resolve_conflicts(arrays, coords, order, st, conflicts, drop, lines, notes)
    n_drop = int(drop.sum()) - sum(len(c) - 1 for c in conflicts)
    if n_drop:
        notes.append(f"{n_drop} repeated rows (same time and position) dropped, first at line {int(lines[np.flatnonzero(drop)[0]])}")
    moved = int(np.count_nonzero(order != np.arange(t.size)))
    if moved:
        first = int(lines[int(np.flatnonzero(np.diff(t) < 0)[0]) + 1]) if np.any(np.diff(t) < 0) else None
        if first is not None:
            notes.append(f"{moved} rows were out of time order (first at line {first}) and were sorted")
    keep = order[~drop[order]]
    return {k: v[keep] for k, v in arrays.items()}, lines[keep]


#: Times with two or more different positions (a second blob triangulated on the frame) are
#: resolved from the track around them while they are at most this share of the rows; more are
#: two objects in one file.
MAX_CONFLICT_SHARE = 0.05


def _resolve_conflicts(
    arrays: dict[str, np.ndarray], coords: list[str], order: np.ndarray, st: np.ndarray, conflicts: list[list[int]],
    drop: np.ndarray, lines: np.ndarray, notes: list[str],
) -> None:
    """At each time with several positions keep the one nearest the straight line between the
    nearest single positions before and after it (the one of them when it is at an end); the
    others are marked in ``drop`` and said in the notes."""
    pos = np.column_stack([arrays[k] for k in coords])
    torder = arrays["t"][order]
    in_conflict = np.zeros(order.size, dtype=bool)
    for group in conflicts:
        in_conflict[group] = True
    single = np.flatnonzero(~in_conflict & ~drop[order])  # positions in time order with one position
    left: list[int] = []
    for group in conflicts:
        at = float(st[group[0]])
        k = int(np.searchsorted(torder[single], at))
        before = single[k - 1] if k > 0 else None
        after = single[k] if k < single.size else None
        if before is not None and after is not None:
            t0, t1 = float(torder[before]), float(torder[after])
            w = (at - t0) / (t1 - t0)
            guess = (1 - w) * pos[order[before]] + w * pos[order[after]]
        else:
            guess = pos[order[before if before is not None else after]] if (before is not None or after is not None) else None
        rows = [int(order[g]) for g in group]
        if guess is None:
            keep = rows[0]
        else:
            keep = min(rows, key=lambda r: float(np.linalg.norm(pos[r] - guess)))
        for r in rows:
            if r != keep:
                drop[r] = True
                left.append(r)
    first = min(left, key=lambda r: int(lines[r]))
    notes.append(f"{len(conflicts)} time{'s' if len(conflicts) > 1 else ''} with more than one position (a second object "
                 f"on the frame; first at line {int(lines[first])}, t = {arrays['t'][first]:.9g} s): kept the one nearest "
                 f"the track between the points around it, {len(left)} row{'s' if len(left) > 1 else ''} left out "
                 f"(lines {', '.join(str(int(lines[r])) for r in sorted(left, key=lambda r: int(lines[r]))[:8])})")


def _data_rows(
    source: str, numbered: list[tuple[int, str]], start: int, delim: str, stop_at_blank: bool = False
) -> tuple[list[tuple[int, list[str]]], int]:
    rows = []
    i = start
    while i < len(numbered):
        line_no, text = numbered[i]
        if text.strip() == "":
            if stop_at_blank and rows:
                break
            i += 1
            continue
        if text.startswith("Vernier Format"):
            break
        if text.lstrip().startswith("#"):
            i += 1
            continue
        rows.append((line_no, text))
        i += 1
    return rows, i


def _parse_vernier(source: str, numbered: list[tuple[int, str]], notes: list[str]) -> list[_Table]:
    """Logger Pro's 'Vernier Format' blocks: name line, long names, short names, units, data."""
    tables = []
    i = 0
    while i < len(numbered):
        line_no, text = numbered[i]
        if not text.startswith("Vernier Format"):
            i += 1
            continue
        if i + 5 >= len(numbered):
            raise TrackingFileError(source, line_no, "incomplete Vernier Format header (needs source, data set, names, short names and units lines)")
        notes.append(numbered[i + 1][1].strip())
        set_line, long_line, short_line, unit_line = numbered[i + 2], numbered[i + 3], numbered[i + 4], numbered[i + 5]
        delim = "\t" if "\t" in long_line[1] else _delimiter(long_line[1])
        longs = _cells(long_line[1], delim)
        shorts = _cells(short_line[1], delim)
        units = _cells(unit_line[1], delim)
        sets = _cells(set_line[1], delim) if delim in set_line[1] else [set_line[1].strip()]
        filled: list[str | None] = []
        current: str | None = None
        for k in range(len(longs)):
            if k < len(sets) and sets[k].strip():
                current = sets[k].strip()
            filled.append(current)
        columns = []
        for k, long_name in enumerate(longs):
            col = _parse_header_cell(k, long_name, filled[k])
            short = _parse_header_cell(k, shorts[k], None) if k < len(shorts) else None
            if _role(col) is None and short is not None and _role(short) is not None:
                col.name = short.name
            col.unit = units[k].strip() if k < len(units) and units[k].strip() else col.unit
            columns.append(col)
        rows, i = _data_rows(source, numbered, i + 6, delim)
        tables.append(_Table(long_line[0], columns, rows, delim, unit_line=unit_line[0]))
    return tables


def _wide_triples(texts: Sequence[str]) -> list[str]:
    """The point names of a header with one column triple per point (``pt1_X, pt1_Y, pt1_Z`` as
    DLTdv writes, ``ball_x`` as Argus and anipose write, ``ball/0/X`` as Kinovea writes in 2D:
    then pairs), in order."""
    axes: dict[str, set[str]] = {}
    for text in texts:
        name = _split_unit(text)[0].strip().strip('"').strip()
        cut = max(name.rfind("_"), name.rfind("."), name.rfind(" "), name.rfind("/"))
        if cut <= 0:
            continue
        tail = name[cut + 1:].strip().lower()
        if tail in ("x", "y", "z"):
            axes.setdefault(name[:cut].strip(), set()).add(tail)
    return [p for p, a in axes.items() if {"x", "y", "z"} <= a]


#: A header of 2D camera points (DLTdv / Argus ``-xypts.csv``: ``pt1_cam1_X``), in pixels.
_CAMERA_POINTS = re.compile(r"^\s*\"?[^,;\t]*_cam_?\d+_[xy]\"?\s*$", re.IGNORECASE)


def _untimed_wide(line: str) -> bool:
    """A header with only point triples and no time or frame column (DLTdv, Argus: the rows are
    frames from 1)."""
    cells = [c for c in _cells(line, _delimiter(line)) if c.strip()]
    heads = [_parse_header_cell(j, c, None) for j, c in enumerate(cells)]
    if any(_role(h) == "t" or h.name in _FRAME_NAMES for h in heads):
        return False
    return bool(cells) and bool(_wide_triples(cells))


def _has_time_column(line: str) -> bool:
    cells = _cells(line, _delimiter(line))
    heads = [_parse_header_cell(j, c, None) for j, c in enumerate(cells)]
    if any(_role(h) == "t" for h in heads):
        return True
    if _untimed_wide(line):
        return True
    # a frame-number clock beside coordinates (timed with --frame-rate), plain or one triple per
    # object (ball_x, ball_y, ball_z)
    wide = any(_split_unit(h.text)[0].strip().lower().endswith(("_x", ".x", " x", "/x")) for h in heads)
    return any(h.name in _FRAME_NAMES for h in heads) and (wide or any(_role(h) in ("x", "y", "z") for h in heads))


COLUMN_ROLES = ("t", "x", "y", "z")


def parse_columns(columns: str | Sequence[str]) -> list[str | None]:
    """``"t,x,y,z"`` (or a sequence) -> the role of each column, None for ``-`` (ignored).

    Names are t, x, y, z, each at most once, optionally with a unit (``"t (ms)"``); t and two or
    three coordinates are required. Raises ``ValueError`` naming the problem.
    """
    items = [c.strip() for c in columns.split(",")] if isinstance(columns, str) else [str(c).strip() for c in columns]
    roles: list[str | None] = []
    for item in items:
        if item in ("-", "_", ""):
            roles.append(None)
            continue
        col = _parse_header_cell(0, item, None)
        role = _role(col)
        if role is None:
            raise ValueError(f"columns = {columns!r}: {item!r} is not one of t, x, y, z (or - for a column to ignore)")
        if role in roles:
            raise ValueError(f"columns = {columns!r}: {role} is named twice")
        roles.append(role)
    coords = [r for r in roles if r in ("x", "y", "z")]
    if "t" not in roles or len(coords) < 2:
        raise ValueError(f"columns = {columns!r}: name t and two or three of x, y, z (e.g. t,x,z or t,x,y,z)")
    return roles


def parse_flight(
    text: str,
    source: str = "<text>",
    format: str | None = None,
    vertical: str | None = None,
    data_set: str | None = None,
    columns: str | Sequence[str] | None = None,
    object: str | None = None,
    frame_rate: float | None = None,
    reject: str | Sequence[str] | None = None,
    gravity_check: bool = True,
    _notes: Sequence[str] = (),
) -> TrackedFlight:
    """Read a tracked flight from the text of an export (see the module docstring for formats).

    ``format`` is ``"logger-pro"``, ``"tracker"``, ``"csv"`` or None to detect it; ``vertical``
    names the up axis or column (``"z"``, ``"y"``, ``"x"`` or a header) when the default (z,
    else y) is wrong; ``data_set`` picks one of several Logger Pro data sets (default
    ``Latest``, else the first). ``columns`` (``"t,x,y,z"``, any order, ``-`` for a column to
    ignore) names the columns of a file without a header; in a file with a header it chooses
    which of t, x, y, z are used, and a unit given there (``t (ms)``) replaces the header's. With
    t and three coordinates the flight is 3D. ``object`` picks one object of a table that holds
    several, told apart by an id column (``id``, ``object``, ``marker``, ...); ``frame_rate``
    (frames/s) times a table whose only clock is a frame-number column. Cells that are empty or
    a dropout (``NaN``, ``#N/A``) drop their row (counted in ``skipped``); repeated rows are
    dropped and a few rows out of time order are sorted, both said in ``notes``. ``reject``
    (``"residual>2"``, ``"cameras<2"``, or several) leaves out the rows whose value in that
    column (by its header, in the column's own unit) is above or below the limit, counted in the
    notes; a quality column (residual, reprojection error, cameras, confidence...) found in the
    table is described in the notes but used only when asked (``reject=``, or as weights in
    :func:`~spinflight.tracking.fit`), and kept per point in ``quality``. Every flight is checked
    against gravity: an up axis the marks contradict is refused, and so are unit-less lengths
    whose acceleration shows centimetres or millimetres; ``gravity_check=False`` skips both
    checks for a flight that truly moves so (a ball on a tilted table), said in the notes.
    Raises :class:`TrackingFileError` naming the line and problem.
    """
    if format is not None and format not in FORMATS:
        raise ValueError(f"format = {format!r} is not allowed: use one of {', '.join(FORMATS)}")
    spec = parse_columns(columns) if columns is not None else None
    if frame_rate is not None:
        fr = float(frame_rate)
        if not (math.isfinite(fr) and 0.0 < fr <= 1e7):
            raise ValueError(f"frame_rate = {frame_rate!r} is not allowed: give the frames per second, > 0 and <= 1e7")
        frame_rate = fr
    units: dict[str, str] = {}
    if columns is not None:
        items = [c.strip() for c in columns.split(",")] if isinstance(columns, str) else [str(c).strip() for c in columns]
        for item, role in zip(items, spec or []):
            unit = _parse_header_cell(0, item, None).unit
            if role is not None and unit:
                units[role] = unit
    opts = _Options(obj=None if object is None else str(object).strip(), frame_rate=frame_rate, units=units,
                    reject=parse_reject(reject), extra_notes=tuple(_notes), gravity_check=bool(gravity_check))
    numbered = list(enumerate(text.splitlines(), start=1))
    try:
        return _parse_numbered(numbered, source, format, vertical, data_set, spec, columns, opts)
    except _BadLine as exc:
        line = next((n for n, t in numbered if t == exc.text), None)
        raise TrackingFileError(source, line, exc.problem) from None


def _headerless(
    source: str, numbered: list[tuple[int, str]], start: int, spec: list[str | None], raw_spec: object,
    vertical: str | None, fmt: str | None, notes: list[str], opts: _Options = _Options(),
) -> TrackedFlight:
    sample = [t for _, t in numbered[start:start + 40] if t.strip() and not t.lstrip().startswith("#")][:20]
    delim = _detect_delimiter(sample)
    rows, _ = _data_rows(source, numbered, start, delim)
    named = [r for r in spec]
    first_no, first_text = rows[0]
    first_cells = _cells(first_text, delim)
    if len(first_cells) != len(named):
        raise TrackingFileError(
            source, first_no,
            f"--columns {raw_spec if isinstance(raw_spec, str) else ','.join(map(str, raw_spec))} names {len(named)} columns "
            f"but the line has {len(first_cells)} cells; name every column (- for one to ignore)",
        )
    items = [c.strip() for c in raw_spec.split(",")] if isinstance(raw_spec, str) else [str(c) for c in raw_spec]  # type: ignore[union-attr]
    cols = [_parse_header_cell(j, items[j], None) for j, r in enumerate(named) if r is not None]
    table = _Table(first_no, cols, rows, delim)
    notes.append(f"no header: columns named by --columns {','.join(items)}")
    return _build(source, fmt or "csv", table, vertical, None, notes, opts=replace(opts, units={}))


def _parse_numbered(
    numbered: list[tuple[int, str]], source: str, format: str | None, vertical: str | None,
    data_set: str | None, spec: list[str | None] | None, raw_spec: object, opts: _Options = _Options(),
) -> TrackedFlight:
    use = [r for r in spec if r is not None] if spec is not None else None
    notes: list[str] = list(opts.extra_notes)
    i = 0
    first_text = next((t for _, t in numbered if t.strip()), "")
    if first_text.strip() == kinovea.GNUPLOT_TITLE and format in (None, "kinovea"):
        return _kinovea_gnuplot(numbered, source, vertical, use, notes, opts)
    while i < len(numbered) and (numbered[i][1].strip() == "" or numbered[i][1].lstrip().startswith("#")):
        if numbered[i][1].strip():
            notes.append(numbered[i][1].lstrip()[1:].strip()[:200])
        i += 1
    if i == len(numbered):
        raise TrackingFileError(source, None, "no header and no data: the file is empty")
    first_line, first = numbered[i]

    mocap_format = mocap.detect(numbered, i)
    if format in mocap.FORMAT_NAMES and mocap_format != format:
        raise TrackingFileError(source, first_line, f"format = {format!r}: the file does not have the layout of {'an' if mocap.FORMAT_NAMES[format][0] in 'AEIOU' else 'a'} "
                                                    f"{mocap.FORMAT_NAMES[format]} export")
    if mocap_format is not None and format in (None, mocap_format):
        return _mocap_flight(numbered, i, mocap_format, source, vertical, use, notes, opts)

    if first.startswith("Vernier Format"):
        tables = _parse_vernier(source, numbered[i:], notes)
        sets: list[str] = []
        for tab in tables:
            for c in tab.columns:
                if c.group is not None and c.group not in sets:
                    sets.append(c.group)
        target = _choose_data_set(source, first_line, sets, data_set)
        if target is None and sets:
            target = sets[0]
        table = next((tab for tab in tables if target is None or any(c.group == target for c in tab.columns)), tables[0])
        flight = _build(source, format or "logger-pro", table, vertical, target, notes, use, opts)
        return replace(flight, data_sets=tuple(sets))

    if spec is not None and _is_numeric_row(_cells(first, _detect_delimiter([first])), _detect_delimiter([first])):
        return _headerless(source, numbered, i, spec, raw_spec, vertical, format, notes, opts)

    fmt = format
    header_index = i
    group_line: str | None = None
    group_line_no = first_line
    following = next((line for _, line in numbered[i + 1:] if line.strip()), "")
    if not any(d in first for d in ("\t", ",", ";")) and not _is_numeric_row(first.split(), " ") and (
        _role(_parse_header_cell(0, first, None)) is None and _has_time_column(following)
    ):
        # Tracker: a first line such as "mass A" names the tracked object; the header follows.
        notes.append(first.strip())
        fmt = fmt or "tracker"
        header_index = i + 1
    # The header is the first line with a time column; lines above it are extra header lines,
    # the last of which may name the data set of each column (Logger Pro).
    k = header_index
    while k < len(numbered):
        line_no, line = numbered[k]
        if line.strip() == "" or line.lstrip().startswith("#"):
            k += 1
            continue
        d = _delimiter(line)
        cells = _cells(line, d)
        if _is_numeric_row(cells, d):
            if group_line is not None:
                raise TrackingFileError(source, group_line_no, f"no time column (t or Time) in the header {group_line.strip()!r}")
            raise TrackingFileError(
                source, line_no,
                "no header: the first table line holds numbers; name the columns with --columns "
                "(columns=), e.g. --columns t,x,y,z, or add a header line such as t (s),x (m),z (m)",
            )
        named = [c for c in cells if c.strip()]
        if named and all(_CAMERA_POINTS.match(c) for c in named):
            raise TrackingFileError(
                source, line_no,
                f"the columns ({named[0].strip()}, ...) are 2D points of each camera in pixels (a DLTdv or Argus "
                "-xypts.csv file): read the 3D points of the -xyzpts.csv file saved beside it",
            )
        if _has_time_column(line):
            break
        group_line, group_line_no = line, line_no
        notes.append(line.strip())
        k += 1
    if k == len(numbered):
        raise TrackingFileError(source, first_line, "no header with a time column (t or Time) found")
    header_no, header = numbered[k]
    delim = _delimiter(header)
    header_cells = _cells(header, delim)
    groups: list[str | None] = [None] * len(header_cells)
    group_cells = (_cells(group_line, delim) if group_line is not None and delim in group_line
                   and _stated_rate(group_line) is None else None)
    if group_cells is not None:
        # Names over the columns, each one covering the empty cells to its right.
        current: str | None = None
        for j in range(len(header_cells)):
            if j < len(group_cells) and group_cells[j].strip():
                current = group_cells[j].strip().strip('"')
            groups[j] = current
    columns = [_parse_header_cell(j, c, groups[j]) for j, c in enumerate(header_cells)]
    if not columns:
        raise TrackingFileError(source, header_no, "the header line holds no column names")
    if _untimed_wide(header):
        # DLTdv / Argus: one row per video frame, from frame 1, and no time column
        columns.append(_Column(ROW_NUMBER, "row number", None, "frame", None))
    if fmt is None and kinovea.is_csv_header(header_cells):
        fmt = "kinovea"
    if fmt is None:
        logger_like = any(c.group for c in columns) or any(c.text.startswith("Time") for c in columns)
        fmt = "logger-pro" if logger_like or delim == "\t" else "csv"
    # A line of units under the header (as some exports write) is read as units.
    start = k + 1
    unit_line = None
    while start < len(numbered) and numbered[start][1].strip() == "":
        start += 1
    if start < len(numbered):
        cells = _cells(numbered[start][1], delim)
        known = set(TIME_UNITS) | set(LENGTH_UNITS)
        if cells and all(c.strip().strip("()[]").lower() in known or c.strip() == "" for c in cells) and any(c.strip() for c in cells):
            for j, c in enumerate(cells):
                if j < len(columns) and c.strip() and columns[j].unit is None:
                    columns[j].unit = c.strip().strip("()[]")
            unit_line = numbered[start][0]
            start += 1
    rows, _ = _data_rows(source, numbered, start, delim)
    if delim == ",":
        rows = _comma_decimals(source, header_cells, rows, notes)
    table = _Table(header_no, columns, rows, delim, unit_line=unit_line)
    if opts.frame_rate is None:
        for line in notes:
            rate = _stated_rate(line)
            if rate is not None:
                opts = replace(opts, frame_rate=rate, frame_rate_from=line[:80])
                break
    return _build(source, fmt, table, vertical, data_set, notes, use, opts)


#: A number as Tracker's unformatted export writes it in a locale with decimal commas
#: (pattern ``0.000000000E0``: one integer digit), cut in two by a comma delimiter.
_SPLIT_HEAD = re.compile(r"^[+-]?\d$")
_SPLIT_TAIL = re.compile(r"^\d+[eE][+-]?\d+$")


def _comma_decimals(source: str, header: list[str], rows: list[tuple[int, str]], notes: list[str]) -> list[tuple[int, str]]:
    """Rows of a comma-separated table whose numbers hold decimal commas too (Tracker's data
    export with the comma delimiter in a German or French locale): numbers in Tracker's
    unformatted form (``3,333333333E-2``: one digit, a comma, the digits and an exponent) are put
    back together, with a note; other rows with cells beyond the header are refused, since which
    comma parts a number cannot be told."""
    width = len(header)
    while width and not header[width - 1].strip():
        width -= 1

    def beyond(cells: list[str]) -> bool:
        return any(c.strip() for c in cells[width:])

    first_bad = None
    for line_no, text in rows:
        if beyond(_cells(text, ",")):
            first_bad = (line_no, text)
            break
    if first_bad is None:
        return rows
    repaired: list[tuple[int, str]] = []
    for line_no, text in rows:
        cells = _cells(text, ",")
        out: list[str] = []
        i = 0
        while i < len(cells):
            c = cells[i].strip().strip('"')
            if _SPLIT_HEAD.match(c) and i + 1 < len(cells) and _SPLIT_TAIL.match(cells[i + 1].strip().strip('"')):
                out.append(c + "." + cells[i + 1].strip().strip('"'))
                i += 2
            else:
                out.append(cells[i])
                i += 1
        if beyond(out):
            raise TrackingFileError(
                source, line_no,
                f"the line has {len([c for c in cells if c.strip()])} cells with values under a header of {width} columns; "
                "if its numbers have decimal commas (a comma-separated export in a locale with decimal commas, e.g. "
                "Tracker's Export Data with the comma delimiter), export again with the tab or semicolon delimiter; "
                "else give every column a header",
            )
        repaired.append((line_no, ",".join(out)))
    notes.append(f"commas both between cells and as decimal marks (from line {first_bad[0]}): each number in Tracker's "
                 "unformatted form (one digit, a comma, its digits and an exponent) put back together")
    return repaired


def _kinovea_clock(roles: list[tuple[str, _Column]], units: list[str], t: np.ndarray, opts: _Options, notes: list[str]) -> np.ndarray:
    """Kinovea's times: the unit said in the notes, seconds rounded to the millisecond put back
    on the video's frame clock (see :mod:`.kinovea`)."""
    t_col = roles[0][1]
    stated_t = bool(t_col.unit or opts.units.get("t"))
    stated_x = all(c.unit or opts.units.get(_role(c) or "") for _, c in roles[1:])
    if not (stated_t and stated_x):
        notes.append("Kinovea writes no units: " + ", ".join(
            w for w, stated in (("times taken as seconds", stated_t), ("lengths as metres (the calibration's unit)", stated_x))
            if not stated) + "; pass --columns 't (ms),x (cm),y (cm)' (columns=) if Kinovea was set otherwise")
    if units[0] != "s":
        return t
    restored = kinovea.restore_frame_clock(t)
    if restored is None:
        return t
    new, dt = restored
    notes.append(f"times rounded to the millisecond (as Kinovea writes seconds) put back on the video's frame clock: "
                 f"{1.0 / dt:.6g} frames/s, each time moved by up to {1000 * float(np.max(np.abs(new - t))):.2f} ms")
    return new


def _kinovea_gnuplot(
    numbered: list[tuple[int, str]], source: str, vertical: str | None, use: Sequence[str] | None, notes: list[str],
    opts: _Options,
) -> TrackedFlight:
    """Kinovea's gnuplot text export: a section per trajectory (``# name``, then ``t x y``)."""
    sections = kinovea.gnuplot_sections(numbered, 0)
    if not sections:
        raise TrackingFileError(source, None, "a Kinovea trajectory export with no trajectory in it")
    names = [name for name, _, _ in sections]
    try:
        chosen = mocap.choose_object(names, opts.obj, "trajectory")
    except mocap.MocapError as exc:
        raise TrackingFileError(source, sections[0][1], exc.problem) from None
    name, line, rows = sections[names.index(chosen)]
    notes.append(f"Kinovea trajectory {chosen!r}" + (f" of {len(names)}" if len(names) > 1 else ""))
    columns = [_Column(0, "T", None, "t", None), _Column(1, "X", None, "x", None), _Column(2, "Y", None, "y", None)]
    table = _Table(line, columns, rows, " ")
    return _build(source, "kinovea", table, vertical, None, notes, use, replace(opts, obj=None))


_RATE_LINE = re.compile(
    r"(?:frame\s*rate|fps|frames\s*per\s*second|sampl(?:e|ing)\s*rate|capture\s*rate|frequency)\s*(?:\(hz\)|\[hz\])?"
    r"\s*[:=,;\t ]\s*([0-9]+(?:[.,][0-9]+)?)\s*(?:hz|fps|frames/s)?\s*$",
    re.IGNORECASE,
)


def _stated_rate(line: str) -> float | None:
    """The frame rate a header or comment line states (``# frame rate: 240``, ``fps,120``,
    ``Sampling rate = 500 Hz``), else None."""
    m = _RATE_LINE.search(line.strip().strip('"').rstrip(",;\t "))
    if m is None:
        return None
    rate = float(m.group(1).replace(",", "."))
    return rate if 0.0 < rate <= 1e7 else None


def _mocap_flight(
    numbered: list[tuple[int, str]], start: int, fmt: str, source: str, vertical: str | None,
    use: Sequence[str] | None, notes: list[str], opts: _Options,
) -> TrackedFlight:
    """One object of a motion-capture export (see :mod:`.mocap`) read as a table."""
    try:
        mc = mocap.parse(numbered, start, fmt, opts.obj)
    except mocap.MocapError as exc:
        raise TrackingFileError(source, exc.line, exc.problem) from None
    notes = notes + mc.notes
    t_index, t_text, t_unit = mc.time
    frame_rate = opts.frame_rate
    if t_unit == "frame":
        if frame_rate is not None and mc.frame_rate is not None and frame_rate != mc.frame_rate:
            notes.append(f"frame rate {frame_rate:g} frames/s from --frame-rate (frame_rate=) instead of the file's {mc.frame_rate:g}")
        frame_rate = frame_rate if frame_rate is not None else mc.frame_rate
        columns = [_Column(t_index, t_text, None, "frame", None)]
    else:
        columns = [_Column(t_index, t_text, None, "time", t_unit if t_unit is not None else _split_unit(t_text)[1])]
    for axis in ("x", "y", "z"):
        k, text = mc.coords[axis]
        columns.append(_Column(k, text, None, axis, mc.unit))
    rows = mc.rows
    if mc.zero_is_gap:
        # Qualisys writes a marker it did not see on a frame as 0, 0, 0
        idx = [mc.coords[a][0] for a in ("x", "y", "z")]
        kept = []
        for line_no, text in rows:
            cells = text.split(mc.delim)
            try:
                zero = all(k < len(cells) and float(cells[k]) == 0.0 for k in idx)
            except ValueError:
                zero = False
            if not zero:
                kept.append((line_no, text))
        if len(kept) < len(rows):
            code = "Qualisys's code for not seen" if fmt == "qualisys" else "as some writers mark a marker not seen"
            notes.append(f"{len(rows) - len(kept)} frames where the marker is at 0, 0, 0 ({code}) left out")
        rows = kept
    if mc.quality is not None:
        k, text = mc.quality
        kind = next((q for q in ("Mean Marker Error", "Marker Quality") if text.endswith(q)), text)
        # an error in the length unit, or a quality from 0 to 1
        columns.append(_Column(k, text, None, "".join(kind.split()).lower(), mc.unit if kind == "Mean Marker Error" else None))
    table = _Table(mc.header_line, columns, rows, mc.delim)
    up = vertical
    opts = replace(opts, obj=None, frame_rate=frame_rate, vertical_is_default=vertical is None)
    if up is None and fmt == "trc" and opts.gravity_check:
        up = _trc_up(source, table, mc.vertical, notes, use, opts)
    elif up is None:
        up = mc.vertical
        notes.append(f"{mocap.FORMAT_NAMES[fmt]}'s frame taken as {up} up (pass --vertical (vertical=) if the export was set otherwise)")
    return _build(source, fmt, table, up, None, notes, use, opts)


def _trc_up(source: str, table: _Table, default: str, notes: list[str], use: Sequence[str] | None, opts: _Options) -> str:
    """The up axis of a TRC file: OpenSim's y, unless the marks fall along another axis of the
    file (a writer that kept its lab's z up), said in the notes either way."""
    trial = _build(source, "trc", table, default, None, list(notes), use, replace(opts, gravity_check=False))
    level = [trial.x] + ([trial.y] if trial.y is not None else []) + [trial.z]
    result = check_gravity(trial.t, np.column_stack(level))
    if result.contradicts and result.best is not None:
        i, sign = result.best
        want = _axis_name(trial.axes[i], sign)
        notes.append(f"up axis {want}, not OpenSim's {default}: the marks fall along {'+' + want[1:] if want.startswith('-') else '-' + want} "
                     f"of the file (median over {result.windows} windows of free flight; the file's writer kept its own up axis); "
                     f"pass --vertical (vertical=) to choose another")
        return want
    shown = f", as the marks confirm ({result.windows} windows of free flight)" if result.windows >= 2 else ""
    notes.append(f"OpenSim TRC's frame taken as {default} up{shown} (pass --vertical (vertical=) if the file was written otherwise)")
    return default


_SIGNATURES = (
    (b"\x89PNG", "a PNG image"), (b"\xff\xd8\xff", "a JPEG image"), (b"GIF8", "a GIF image"),
    (b"%PDF", "a PDF document"), (b"RIFF", "a RIFF file (AVI video or WAV audio)"),
    (b"\x1f\x8b", "a gzip archive"), (b"\x7fELF", "an executable"), (b"\xd0\xcf\x11\xe0", "an old Office document"),
)


def _kind_of_binary(head: bytes) -> str:
    if head[4:8] == b"ftyp":
        return "an MP4/MOV video"
    for sig, what in _SIGNATURES:
        if head.startswith(sig):
            return what
    if head and head.count(0) == len(head[:SNIFF_BYTES]):
        return "nothing but zero bytes"
    return "binary data (starts with bytes " + " ".join(f"{b:02x}" for b in head[:8]) + ")"


def flight_from_project(
    project: TrackerProject, track: str | None = None, vertical: str | None = None, gravity_check: bool = True
) -> TrackedFlight:
    """A point track of a Tracker project as a flight: Tracker's x horizontal, y up (as in its
    data table), times from the clip, converted to SI."""
    if vertical not in (None, "y"):
        raise TrackingFileError(project.source, None, f"vertical = {vertical!r}: a Tracker project is two-dimensional with y up")
    picked_note = None
    if track is None:
        # several tracks with marks, but one of them alone a flight: the others are stray clicks
        marked = [tr for tr in project.tracks if tr.frames.size]
        on_clip = {tr.name: int(np.count_nonzero(project.clip.includes(tr.frames))) for tr in marked}
        enough = [tr for tr in marked if on_clip[tr.name] >= MIN_POINTS]
        if len(marked) > 1 and len(enough) == 1:
            track = enough[0].name
            others = ", ".join(f"{tr.name!r} ({on_clip[tr.name]} mark{'s' if on_clip[tr.name] != 1 else ''})"
                               for tr in marked if tr is not enough[0])
            picked_note = (f"track {track!r} ({on_clip[track]} marks on the clip) read: the other tracks with marks, "
                           f"{others}, have fewer than the {MIN_POINTS} a flight needs (--track NAME chooses)")
    try:
        chosen = project.track(track)
    except TrackerProjectError as exc:
        raise TrackingFileError(exc.source, exc.line, exc.problem) from None
    frames, t, x, y = project.world_positions(chosen.name)
    used = {id(project.coords.at(int(f))) for f in frames} or {id(project.coords.at(0))}
    transforms = [tr for tr in project.coords.transforms if id(tr) in used]
    if all(tr.scale_x == 1.0 and tr.scale_y == 1.0 for tr in transforms):
        # Tracker's scale before any calibration is 1 pixel per unit: positions in pixels.
        raise TrackingFileError(
            project.source, None,
            f"the project's scale is Tracker's default of 1 pixel per {project.length_unit}: it was never calibrated, "
            f"so track {chosen.name!r} is in pixels; set the scale in Tracker (calibration stick, tape or points) and save again",
        )
    notes = list(project.notes) + ([picked_note] if picked_note else [])
    if chosen.unplaced:
        shown = ", ".join(str(n) for n in chosen.unplaced[:8]) + (" ..." if len(chosen.unplaced) > 8 else "")
        notes.append(f"{len(chosen.unplaced)} marks of {chosen.name!r} saved without a position (NaN; frames {shown}) left out")
    dropped = chosen.frames.size - frames.size
    if dropped:
        notes.append(f"{dropped} marks of {chosen.name!r} lie on frames outside the clip's steps and are left out, as in Tracker's data table")
    notes.append(
        f"Tracker project{f' (version {project.version})' if project.version else ''}: track {chosen.name!r}, "
        f"clip frames {project.clip.start_frame} + k*{project.clip.step_size}, frame duration "
        f"{project.clip.frame_duration * 1000:.6g} ms, length unit {project.length_unit}"
    )
    source = project.source
    for name, a in (("t", t), ("x", x), ("y", y)):
        big = np.flatnonzero(np.abs(a) > (MAX_TIME if name == "t" else MAX_COORDINATE))
        if big.size:
            raise TrackingFileError(source, None, f"track {chosen.name!r}, frame {int(frames[big[0]])}: {name} = {a[big[0]]:g} is beyond the range of a tracked flight")
    flight = TrackedFlight(
        t=np.asarray(t, dtype=float), x=np.asarray(x, dtype=float), z=np.asarray(y, dtype=float),
        source=source, format="tracker-project", columns=("t", "x", "y"), units=("s", "m", "m"),
        notes=tuple(notes), axes=("x", "y"), track=chosen.name, lines=None,
    )
    _check_points(flight, None)
    if gravity_check:
        check_up_axis(flight)
    else:
        flight = replace(flight, notes=flight.notes + (GRAVITY_CHECK_SKIPPED,))
    return flight


def _c3d_flight(
    data: bytes, source: str, vertical: str | None, obj: str | None, frame_rate: float | None,
    reject: tuple[tuple[str, str, float], ...] = (), gravity_check: bool = True,
) -> TrackedFlight:
    """One point of a C3D file (see :mod:`.c3d_file`) as a flight: time from its frame numbers
    and rate, its up axis from Y_SCREEN unless ``vertical`` says, points not seen left out."""
    try:
        c3d = read_c3d(data)
        names = mocap.pieces(obj) or [obj]
        picked = [mocap.choose_object(list(c3d.labels), n, "point") for n in names]
    except (C3DError, mocap.MocapError) as exc:
        raise TrackingFileError(source, None, str(exc)) from None
    if frame_rate is not None:
        raise TrackingFileError(source, None, f"frame_rate = {frame_rate!r}: a C3D file gives its own rate ({c3d.rate:g} frames/s); leave --frame-rate out")
    if len(set(picked)) < len(picked):
        raise TrackingFileError(source, None, f"object = {obj!r}: a piece is named twice")
    ks = [c3d.labels.index(p) for p in picked]
    seen_each = c3d.residual[:, ks] >= 0
    both = np.flatnonzero(seen_each.sum(axis=1) > 1)
    if both.size:
        a, b = (picked[j] for j in np.flatnonzero(seen_each[both[0]])[:2])
        raise TrackingFileError(source, None, f"frame {int(c3d.frames[both[0]])}: pieces {a!r} and {b!r} are both seen: "
                                              "they are two objects, not pieces of one track")
    seen = seen_each.any(axis=1)
    which = np.argmax(seen_each, axis=1)  # the piece seen on each frame
    chosen = "+".join(picked)
    xyz_all = c3d.xyz[np.arange(c3d.xyz.shape[0]), np.asarray(ks)[which]]
    notes = [f"C3D: point {chosen!r} of {len(c3d.labels)}, {c3d.rate:g} frames/s, frames {c3d.first_frame}.."
             f"{c3d.first_frame + c3d.xyz.shape[0] - 1}, {'float' if c3d.is_float else 'integer'} data in {c3d.units}"
             + ("" if c3d.processor == "Intel" else f", {c3d.processor} number format")]
    if len(picked) > 1:
        notes.append("one track joined from pieces: " + ", ".join(
            f"{p!r} ({int(np.count_nonzero(seen_each[:, j]))} frames)" for j, p in enumerate(picked)))
    if not np.all(seen):
        notes.append(f"{int(np.count_nonzero(~seen))} frames where {chosen!r} was not seen (residual -1) left out")
    up = vertical
    if up is None:
        screen = (c3d.y_screen or "").strip().upper()
        if len(screen) == 2 and screen[0] in "+-" and screen[1] in "XYZ":
            up = ("-" if screen[0] == "-" else "") + screen[1].lower()
            notes.append(f"up axis {up} from the file's POINT:Y_SCREEN {screen}")
    rows_index = np.flatnonzero(seen)
    frames, xyz = c3d.frames[seen], xyz_all[seen]
    pick = np.asarray(ks)[which][seen]
    residual, cameras = c3d.residual[rows_index, pick], c3d.cameras[rows_index, pick]
    # the points as a table, so units, the up axis and the checks are those of every table
    columns = [_Column(0, "frame", None, "frame", None)] + [
        _Column(j + 1, f"{chosen} {a.upper()}", None, a, c3d.units.strip()) for j, a in enumerate("xyz")] + [
        _Column(4, "residual", None, "residual", c3d.units.strip()), _Column(5, "cameras", None, "cameras", None)]
    rows = [(int(f), f"{int(f)}\t{a!r}\t{b!r}\t{c!r}\t{r!r}\t{int(n)}")
            for f, (a, b, c), r, n in zip(frames, xyz.tolist(), residual.tolist(), cameras.tolist())]
    table = _Table(None, columns, rows, "\t")  # type: ignore[arg-type]  # no header line: errors name the file
    opts = _Options(frame_rate=c3d.rate, vertical_is_default=vertical is None, reject=reject, gravity_check=gravity_check)
    return _build(source, "c3d", table, up, None, notes, None, opts)


def _project_only_options(source: str, obj: str | None, frame_rate: float | None, reject: object = None) -> None:
    if reject is not None:
        raise TrackingFileError(source, None, f"reject = {reject!r}: a Tracker project has no quality columns; leave --reject out")
    if obj is not None:
        raise TrackingFileError(source, None, f"object = {obj!r}: a Tracker project's tracks are chosen with --track NAME (track=), not --object")
    if frame_rate is not None:
        raise TrackingFileError(source, None, f"frame_rate = {frame_rate!r}: a Tracker project has its own clip timing; leave --frame-rate out")


def read_flight(
    path: str | os.PathLike[str],
    format: str | None = None,
    vertical: str | None = None,
    data_set: str | None = None,
    columns: str | Sequence[str] | None = None,
    track: str | None = None,
    max_bytes: int | None = None,
    object: str | None = None,
    frame_rate: float | None = None,
    reject: str | Sequence[str] | None = None,
    gravity_check: bool = True,
) -> TrackedFlight:
    """Read a tracked flight: a Tracker project (``.trk``, ``.trz``), a C3D file, a Logger Pro,
    Tracker, motion-capture (Vicon, Motive, Qualisys, OpenSim TRC) or plain CSV export, or a headerless table
    with ``columns`` (SI units out).

    The kind is told from the content (XML root class, zip signature, text), never from the
    name, and a binary file is refused without being decoded as text. ``track`` picks the point
    track of a Tracker project. See :func:`parse_flight` for the other options. Files larger
    than ``max_bytes`` (default :data:`MAX_FILE_BYTES`) are refused before they are read.
    Raises :class:`TrackingFileError` (a ``ValueError``) naming the file, line and problem, and
    ``OSError`` when the file cannot be opened.
    """
    source = os.fspath(path)
    limit = MAX_FILE_BYTES if max_bytes is None else int(max_bytes)
    try:
        with open(source, "rb") as fh:
            head = fh.read(SNIFF_BYTES)
            if head[:4] == b"PK\x03\x04":
                fh.close()
                _project_only_options(source, object, frame_rate, reject)
                project = read_tracker_project(source, track)
                return flight_from_project(project, track, vertical, gravity_check)
            raw = head + fh.read(limit + 1 - len(head)) if len(head) == SNIFF_BYTES and (b"\x00" not in head or is_c3d(head)) else head
    except OSError as exc:
        # Same exception class, a message without Python's "[Errno N]".
        raise type(exc)(f"cannot read the tracked flight {source!r}: {exc.strerror or exc}") from None
    except TrackerProjectError as exc:
        raise TrackingFileError(source, exc.line, exc.problem) from None
    if is_c3d(head):
        if track is not None:
            raise TrackingFileError(source, None, f"track = {track!r}: a C3D file has points, chosen with --object NAME (object=)")
        if len(raw) > limit:
            raise TrackingFileError(source, None, f"file is larger than the {limit} bytes read at most (max_bytes); split it or raise the limit")
        return _c3d_flight(raw, source, vertical, object, frame_rate, parse_reject(reject), gravity_check)
    if b"\x00" in head:
        if head.startswith((b"\xff\xfe", b"\xfe\xff")):
            raise TrackingFileError(source, None, "UTF-16 text: save the export as UTF-8 (or plain text) and try again")
        raise TrackingFileError(source, None, f"not a text table or a Tracker project: the file holds {_kind_of_binary(head)}")
    if len(raw) > limit:
        raise TrackingFileError(
            source, None, f"file is larger than the {limit} bytes read at most (max_bytes); split it or raise the limit"
        )
    stripped = raw.lstrip(b"\xef\xbb\xbf \t\r\n")
    if stripped.startswith(b"<"):
        _project_only_options(source, object, frame_rate, reject)
        try:
            project = parse_tracker_project(raw, source, track)
        except TrackerProjectError as exc:
            raise TrackingFileError(exc.source, exc.line, exc.problem) from None
        return flight_from_project(project, track, vertical, gravity_check)
    extra: list[str] = []
    if track is not None:
        if data_set is not None:
            raise TrackingFileError(source, None, f"track = {track!r} and data_set = {data_set!r}: a text table's tracks are "
                                                  "its data sets; give one of them")
        # a Tracker export with tracks side by side: each track's columns are a data set
        data_set = track
        extra.append(f"--track {track!r} (track=) taken as the data set of that name (a text table)")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    text, joined = _join_residuals(source, text, limit)
    joined = extra + joined
    return parse_flight(text, source=source, format=format, vertical=vertical, data_set=data_set, columns=columns,
                        object=object, frame_rate=frame_rate, reject=reject, gravity_check=gravity_check, _notes=joined)


#: DLTdv and Argus save a point file and a residual file side by side: PREFIXxyzpts.csv and
#: PREFIXxyzres.csv, one row per frame in both; DLTdv may add PREFIXxyzCI.csv, the 95 %
#: confidence interval of each coordinate (``pt1_X+-CI``).
_POINTS_SUFFIX, _RESIDUALS_SUFFIX, _CI_SUFFIX = "xyzpts.csv", "xyzres.csv", "xyzci.csv"
#: A 95 % confidence half-width in standard deviations (normal errors).
_CI95 = 1.959964


def _sidecar(folder: str, base: str, suffix: str, limit: int) -> tuple[str | None, list[str] | str]:
    """(file name, its non-blank lines) of PREFIX+suffix beside a points file, (None, []) when
    there is none, (name, problem) when it cannot be read."""
    want = (base[: -len(_POINTS_SUFFIX)] + suffix).lower()
    try:
        match = next((n for n in os.listdir(folder or ".") if n.lower() == want), None)
    except OSError:
        return None, []
    if match is None:
        return None, []
    try:
        with open(os.path.join(folder, match), "rb") as fh:
            raw = fh.read(limit + 1)
    except OSError as exc:
        return match, f"not read: {exc.strerror or exc}"
    return match, [ln for ln in raw.decode("utf-8-sig", errors="replace").splitlines() if ln.strip()]


def _names(line: str) -> list[str]:
    cells = [c.strip().strip('"') for c in line.split(",")]
    while cells and not cells[-1]:  # MATLAB's writer leaves a comma after the last name
        cells.pop()
    return cells


def _row_cells(line: str, k: int) -> list[str]:
    c = line.split(",")[:k]
    return c + [""] * (k - len(c))


def _ci_sigma(head: list[str], rows: list[str]) -> tuple[list[str], list[list[str]]]:
    """DLTdv's ``pt1_X+-CI, pt1_Y+-CI, pt1_Z+-CI`` as one standard deviation per point and row,
    ``pt1_sigma`` = rms of the three half-widths / 1.96 (the calibration's unit)."""
    index: dict[str, dict[str, int]] = {}
    for j, name in enumerate(head):
        base = name.replace(" ", "")
        if base.lower().endswith("+-ci") and "_" in base:
            point, axis = base[:-4].rsplit("_", 1)
            index.setdefault(point, {})[axis.lower()] = j
    points = [p for p, axes in index.items() if set(axes) >= {"x", "y", "z"}]
    out_rows = []
    for line in rows:
        cells = _row_cells(line, len(head))
        row = []
        for p in points:
            try:
                v = [float(cells[index[p][a]]) for a in "xyz"]
            except ValueError:
                v = [math.nan]
            ok = all(math.isfinite(x) and x >= 0 for x in v)
            row.append(repr(math.sqrt(sum(x * x for x in v) / 3.0) / _CI95) if ok else "")
        out_rows.append(row)
    return [f"{p}_sigma" for p in points], out_rows


def _join_residuals(source: str, text: str, limit: int) -> tuple[str, list[str]]:
    """The text of a DLTdv / Argus ``*xyzpts.csv`` with the columns of the files saved beside
    it appended, and notes: the ``*xyzres.csv`` (each point's residual as its quality column
    ``pt1_dltres``, or ``ball_residual`` for Argus, which names the residual column by the
    point) and DLTdv's ``*xyzCI.csv`` (each point's standard deviation ``pt1_sigma`` from its
    three 95 % confidence half-widths). The text unchanged when there are none."""
    folder, base = os.path.split(source)
    if not base.lower().endswith(_POINTS_SUFFIX):
        return text, []
    pts_lines = [ln for ln in text.splitlines() if ln.strip()]
    if not pts_lines or "," not in pts_lines[0]:
        return text, []
    head = _names(pts_lines[0])
    points = set(_wide_triples(head))
    rows = [_row_cells(a, len(head)) for a in pts_lines[1:]]
    notes: list[str] = []
    joined = False
    for suffix in (_RESIDUALS_SUFFIX, _CI_SUFFIX):
        match, lines = _sidecar(folder, base, suffix, limit)
        what = "residual file" if suffix == _RESIDUALS_SUFFIX else "confidence-interval file"
        if match is None:
            continue
        if isinstance(lines, str):
            notes.append(f"{what} {match} beside it {lines}")
            continue
        if len(lines) != len(pts_lines):
            notes.append(f"{what} {match} beside it not used: {len(lines) - 1} rows for {len(pts_lines) - 1} "
                         "frames of points (they were not saved together)")
            continue
        extra_head = _names(lines[0])
        if suffix == _RESIDUALS_SUFFIX:
            extra_head = [f"{c}_residual" if c in points else c for c in extra_head]
            extra = [_row_cells(b, len(extra_head)) for b in lines[1:]]
            notes.append(f"residuals of each point from {match} (the DLT residual, in pixels)")
        else:
            extra_head, extra = _ci_sigma(extra_head, lines[1:])
            if not extra_head:
                notes.append(f"{what} {match} beside it not used: no pt_X+-CI, pt_Y+-CI, pt_Z+-CI columns")
                continue
            notes.append(f"standard deviation of each point from the 95 % confidence intervals of {match} "
                         "(rms of the three / 1.96, in the calibration's unit)")
        head = head + extra_head
        rows = [a + b for a, b in zip(rows, extra)]
        joined = True
    if not joined:
        return text, notes
    return "\n".join([",".join(head)] + [",".join(r) for r in rows]) + "\n", notes


# ---------------------------------------------------------------------------------------------
# Writers (the same three formats)


def _fmt(v: float, digits: int) -> str:
    return f"{v:.{digits}f}"


def write_csv(flight: TrackedFlight, path: str | os.PathLike[str], comments: Sequence[str] = (), digits: int = 5) -> None:
    """Plain CSV: ``# comment`` lines, then ``t (s),x (m),z (m)`` and one row per point."""
    with open(path, "w", newline="") as fh:
        for c in comments:
            fh.write(f"# {c}\n")
        fh.write("t (s),x (m),z (m)\n")
        for t, x, z in zip(flight.t, flight.x, flight.z):
            fh.write(f"{t:.6f},{_fmt(x, digits)},{_fmt(z, digits)}\n")


def write_tracker(
    flight: TrackedFlight, path: str | os.PathLike[str], mass: str = "mass A", missing: Sequence[int] = (), digits: int = 4
) -> None:
    """Tracker data export: the mass name, ``t,x,y`` (y up), rows; ``missing`` rows have no mark."""
    gaps = set(missing)
    with open(path, "w", newline="") as fh:
        fh.write(f"{mass}\n")
        fh.write("t,x,y\n")
        for i, (t, x, z) in enumerate(zip(flight.t, flight.x, flight.z)):
            if i in gaps:
                fh.write(f"{t:.6f},,\n")
            else:
                fh.write(f"{t:.6f},{_fmt(x, digits)},{_fmt(z, digits)}\n")


def write_logger_pro(
    flights: Sequence[tuple[str, TrackedFlight]],
    path: str | os.PathLike[str],
    delimiter: str = "\t",
    title: str | None = None,
    digits: int = 4,
) -> None:
    """Logger Pro text export: a data-set name line over ``Time (s)  X (m)  Y (m)`` per data set.

    ``flights`` are (data set name, flight) pairs written side by side; shorter sets leave their
    cells empty. ``title`` is an extra header line above the data-set names.
    """
    n = max(len(f) for _, f in flights)
    with open(path, "w", newline="") as fh:
        if title:
            fh.write(title + "\n")
        fh.write(delimiter.join(delimiter.join([name, "", ""]) for name, _ in flights) + "\n")
        fh.write(delimiter.join(delimiter.join(["Time (s)", "X (m)", "Y (m)"]) for _ in flights) + "\n")
        for i in range(n):
            cells: list[str] = []
            for _, f in flights:
                if i < len(f):
                    cells += [f"{f.t[i]:.6f}", _fmt(f.x[i], digits), _fmt(f.z[i], digits)]
                else:
                    cells += ["", "", ""]
            fh.write(delimiter.join(cells) + "\n")
