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

Units understood in headers: s, ms for time; m, cm, mm for lengths. A column without a unit is
taken as SI. The vertical column is ``z`` when there is one, else ``y``; ``vertical=`` chooses.
Cells left empty (a frame without a mark) drop that row and are counted in ``skipped``.
"""

from __future__ import annotations

import csv
import io
import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

#: Fewest points a flight may have (the paper's estimate alone uses four).
MIN_POINTS = 5

TIME_UNITS: dict[str, float] = {"s": 1.0, "sec": 1.0, "second": 1.0, "seconds": 1.0, "ms": 1e-3}
LENGTH_UNITS: dict[str, float] = {
    "m": 1.0, "meter": 1.0, "meters": 1.0, "metre": 1.0, "metres": 1.0,
    "cm": 1e-2, "mm": 1e-3,
}
_TIME_NAMES = {"t", "time"}
_AXIS_NAMES = {
    axis: {axis, f"{axis}position", f"position{axis}", f"{axis}pos"} for axis in ("x", "y", "z")
}
FORMATS = ("logger-pro", "tracker", "csv")


class TrackingFileError(ValueError):
    """A tracked-flight file that cannot be read: names the file, the line and the problem."""

    def __init__(self, source: str, line: int | None, problem: str) -> None:
        self.source = source
        self.line = line
        self.problem = problem
        where = f"{source}:{line}" if line is not None else source
        super().__init__(f"{where}: {problem}")


@dataclass(frozen=True)
class TrackedFlight:
    """One tracked flight in the launch plane, SI units: x horizontal, z vertical (up).

    ``columns`` are the header cells that gave t, x and z; ``skipped`` counts rows dropped because
    one of those cells was empty; ``lines`` holds the file line of every point.
    """

    t: np.ndarray  # s
    x: np.ndarray  # m
    z: np.ndarray  # m
    source: str = "<arrays>"
    format: str = "arrays"
    columns: tuple[str, str, str] = ("t", "x", "z")
    units: tuple[str, str, str] = ("s", "m", "m")
    skipped: int = 0
    data_set: str | None = None
    data_sets: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()
    lines: np.ndarray | None = field(default=None, repr=False)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def name(self) -> str:
        """A short label: the file name, with the data set when there are several."""
        base = os.path.basename(self.source)
        return f"{base} [{self.data_set}]" if self.data_set and len(self.data_sets) > 1 else base

    @classmethod
    def from_arrays(
        cls, t: Sequence[float], x: Sequence[float], z: Sequence[float], source: str = "<arrays>", **info: object
    ) -> TrackedFlight:
        """A flight from arrays (s, m), checked like a file: finite, enough points, t increasing."""
        ta, xa, za = (np.asarray(a, dtype=float) for a in (t, x, z))
        if not (ta.ndim == xa.ndim == za.ndim == 1 and ta.shape == xa.shape == za.shape):
            raise TrackingFileError(source, None, f"t, x and z must be 1-D arrays of one length, got shapes {ta.shape}, {xa.shape}, {za.shape}")
        for name, a in (("t", ta), ("x", xa), ("z", za)):
            bad = np.flatnonzero(~np.isfinite(a))
            if bad.size:
                raise TrackingFileError(source, None, f"{name}[{bad[0]}] = {a[bad[0]]} is not a finite number")
        flight = cls(ta, xa, za, source=source, **info)  # type: ignore[arg-type]
        _check_points(flight, None)
        return flight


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


@dataclass
class _Column:
    index: int
    text: str  # the header cell as written
    group: str | None  # data set
    name: str  # normalised: lower case, no spaces or underscores
    unit: str | None


_HEADER = re.compile(r"^(?P<name>.*?)\s*(?:[\(\[](?P<unit>[^\)\]]*)[\)\]])?\s*$")


def _parse_header_cell(index: int, text: str, group: str | None) -> _Column:
    cell = text.strip().strip('"').strip()
    if ":" in cell:
        prefix, rest = cell.split(":", 1)
        if prefix.strip() and rest.strip():
            group, cell = prefix.strip(), rest.strip()
    m = _HEADER.match(cell)
    assert m is not None
    name = re.sub(r"[\s_]+", "", m.group("name")).lower()
    unit = m.group("unit")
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
    for d in ("\t", ",", ";"):
        if d in line:
            return d
    return " "


def _cells(line: str, delim: str) -> list[str]:
    if delim == " ":
        return line.split()
    return next(csv.reader(io.StringIO(line), delimiter=delim))


_DECIMAL_COMMA = re.compile(r"^[+-]?\d+,\d+(?:[eE][+-]?\d+)?$")


def _number(text: str, delim: str) -> float | None:
    """A cell's value; None for an empty cell; ValueError when it is not a number."""
    s = text.strip().strip('"').strip()
    if s == "":
        return None
    if delim != "," and _DECIMAL_COMMA.match(s):  # Logger Pro in locales with a decimal comma
        s = s.replace(",", ".")
    value = float(s)
    if not math.isfinite(value):
        raise ValueError(s)
    return value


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
    rows: list[tuple[int, list[str]]]  # (line number, cells)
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


def _select(
    source: str, table: _Table, vertical: str | None, data_set: str | None
) -> tuple[str | None, list[str | None], dict[str, _Column]]:
    """Pick the data set and its t, x and vertical columns."""
    groups: list[str | None] = []
    for col in table.columns:
        if col.group not in groups:
            groups.append(col.group)
    named = [g for g in groups if g is not None]
    group: str | None = groups[0]
    if data_set is not None or len(groups) > 1:
        group = _choose_data_set(source, table.header_line, named, data_set)
        if group is None:  # no "Latest": the first data set with a time column
            group = next(g for g in groups if any(_role(c) == "t" for c in table.columns if c.group == g))
    cols = [c for c in table.columns if c.group == group]
    found: dict[str, _Column] = {}
    for c in cols:
        r = _role(c)
        if r is not None and r not in found:
            found[r] = c
    names = ", ".join(repr(c.text) for c in cols)
    label = f" of data set {group!r}" if group else ""
    if "t" not in found:
        raise TrackingFileError(source, table.header_line, f"no time column (t or Time){label} in the header; columns: {names}")
    if "x" not in found:
        raise TrackingFileError(source, table.header_line, f"no horizontal column (x){label} in the header; columns: {names}")
    if vertical is not None:
        want = vertical.strip()
        if want.lower() in ("y", "z"):
            key = want.lower()
            if key not in found:
                raise TrackingFileError(source, table.header_line, f"vertical = {vertical!r}: no {key} column{label}; columns: {names}")
            found["v"] = found[key]
        else:
            match = [c for c in cols if c.text == want or c.name == re.sub(r"[\s_]+", "", want).lower()]
            if not match:
                raise TrackingFileError(source, table.header_line, f"vertical = {vertical!r} names no column{label}; columns: {names}")
            found["v"] = match[0]
    elif "z" in found:
        found["v"] = found["z"]
    elif "y" in found:
        found["v"] = found["y"]
    else:
        raise TrackingFileError(source, table.header_line, f"no vertical column (y or z){label} in the header; columns: {names}")
    return group, named, found


def _build(
    source: str, fmt: str, table: _Table, vertical: str | None, data_set: str | None, notes: list[str]
) -> TrackedFlight:
    group, named, found = _select(source, table, vertical, data_set)
    roles = (("t", found["t"]), ("x", found["x"]), ("z", found["v"]))
    scales, units = [], []
    for role, col in roles:
        s, u = _scale(source, table.unit_line or table.header_line, col, role)
        scales.append(s)
        units.append(u)
    values: list[list[float]] = [[], [], []]
    lines: list[int] = []
    skipped = 0
    for line_no, cells in table.rows:
        row: list[float] = []
        for _, col in roles:
            text = cells[col.index] if col.index < len(cells) else ""
            try:
                v = _number(text, table.delim)
            except ValueError:
                raise TrackingFileError(
                    source, line_no, f"column {col.text!r}: {text.strip()!r} is not a number"
                ) from None
            if v is None:
                break
            row.append(v)
        if len(row) < 3:
            # A row of this data set with nothing in it at all is padding after a shorter set.
            if any((cells[c.index].strip() if c.index < len(cells) else "") for _, c in roles):
                skipped += 1
            continue
        for k in range(3):
            values[k].append(row[k] * scales[k])
        lines.append(line_no)
    line_arr = np.asarray(lines, dtype=int)
    flight = TrackedFlight(
        t=np.asarray(values[0]),
        x=np.asarray(values[1]),
        z=np.asarray(values[2]),
        source=source,
        format=fmt,
        columns=(found["t"].text, found["x"].text, found["v"].text),
        units=(units[0], units[1], units[2]),
        skipped=skipped,
        data_set=group,
        data_sets=tuple(named),
        notes=tuple(notes),
        lines=line_arr,
    )
    _check_points(flight, line_arr)
    return flight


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
        rows.append((line_no, _cells(text, delim)))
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


def _has_time_column(line: str) -> bool:
    cells = _cells(line, _delimiter(line))
    return any(_role(_parse_header_cell(j, c, None)) == "t" for j, c in enumerate(cells))


def parse_flight(
    text: str,
    source: str = "<text>",
    format: str | None = None,
    vertical: str | None = None,
    data_set: str | None = None,
) -> TrackedFlight:
    """Read a tracked flight from the text of an export (see the module docstring for formats).

    ``format`` is ``"logger-pro"``, ``"tracker"``, ``"csv"`` or None to detect it; ``vertical``
    names the vertical column (``"y"``, ``"z"`` or a header) when the default (z, else y) is
    wrong; ``data_set`` picks one of several Logger Pro data sets (default ``Latest``, else the
    first). Raises :class:`TrackingFileError` naming the line and problem.
    """
    if format is not None and format not in FORMATS:
        raise ValueError(f"format = {format!r} is not allowed: use one of {', '.join(FORMATS)}")
    numbered = list(enumerate(text.splitlines(), start=1))
    notes: list[str] = []
    i = 0
    while i < len(numbered) and (numbered[i][1].strip() == "" or numbered[i][1].lstrip().startswith("#")):
        if numbered[i][1].strip():
            notes.append(numbered[i][1].lstrip()[1:].strip())
        i += 1
    if i == len(numbered):
        raise TrackingFileError(source, None, "no header and no data: the file is empty")
    first_line, first = numbered[i]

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
        table = next(tab for tab in tables if target is None or any(c.group == target for c in tab.columns))
        flight = _build(source, format or "logger-pro", table, vertical, target, notes)
        return TrackedFlight(**{**flight.__dict__, "data_sets": tuple(sets)})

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
            raise TrackingFileError(source, line_no, "data before any header: the first table line must name the columns (e.g. t (s), x (m), z (m))")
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
    group_cells = _cells(group_line, delim) if group_line is not None and delim in group_line else None
    if group_cells is not None:
        # Names over the columns, each one covering the empty cells to its right.
        current: str | None = None
        for j in range(len(header_cells)):
            if j < len(group_cells) and group_cells[j].strip():
                current = group_cells[j].strip().strip('"')
            groups[j] = current
    columns = [_parse_header_cell(j, c, groups[j]) for j, c in enumerate(header_cells)]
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
    table = _Table(header_no, columns, rows, delim, unit_line=unit_line)
    return _build(source, fmt, table, vertical, data_set, notes)


def read_flight(
    path: str | os.PathLike[str],
    format: str | None = None,
    vertical: str | None = None,
    data_set: str | None = None,
) -> TrackedFlight:
    """Read a tracked flight from a Logger Pro, Tracker or plain CSV export (SI units out).

    See :func:`parse_flight` for the options. Raises :class:`TrackingFileError` (a ``ValueError``)
    naming the file, line and problem, and ``OSError`` when the file cannot be opened.
    """
    source = os.fspath(path)
    try:
        with open(source, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        # Same exception class, a message without Python's "[Errno N]".
        raise type(exc)(f"cannot read the tracked flight {source!r}: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    return parse_flight(text, source=source, format=format, vertical=vertical, data_set=data_set)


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
