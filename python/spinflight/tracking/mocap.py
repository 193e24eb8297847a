"""Motion-capture exports: Vicon Nexus/Tracker CSV, OptiTrack Motive CSV, Qualisys TSV.

Each is turned into the columns of one object (time or frame number, x, y, z with their unit)
over the export's own rows, which the table reader then reads like any table. The layouts, as
the programs write them:

- **Vicon** (Nexus "Trajectories", Vicon Tracker "Objects"; CSV or tab-separated text): a block
  heading line (``Trajectories``), the frame rate on the next line, a line of names over their
  columns (``,,Ball:Ball,,,Bat:Tip,,``, each name over its first column), the column line
  (``Frame,Sub Frame,X,Y,Z,...``; ``TX,TY,TZ`` for a Tracker object, beside its ``RX,RY,RZ``),
  the units line (``,,mm,mm,mm``), then one row per frame; a marker not seen leaves its cells
  empty; a blank line ends the block. Nexus may write a ``Devices`` block (force plates,
  another rate) before it. Vicon's frame is z up.
- **OptiTrack Motive** (CSV format version 1.2 to 1.25): one metadata line of key, value pairs
  (``Format Version,1.23,Take Name,...,Export Frame Rate,240.000000,...,Length Units,Millimeters``),
  a blank line, rows labelled ``Type`` (``Rigid Body``, ``Rigid Body Marker``, ``Marker``,
  ``Bone``...), ``Name``, ``ID`` (and ``Parent`` in 1.24+) over the data columns, a row naming
  each column's quantity (``Rotation``, ``Position``, ``Mean Marker Error``, ``Marker Quality``),
  then ``Frame,Time (Seconds),X,Y,Z,...`` and the rows; occluded frames have empty cells.
  Motive's frame is y up unless its export was set otherwise. The older format 1.1 (Motive 1.x)
  writes one typed line per frame instead (see :func:`_motive11`).
- **Qualisys** QTM TSV (3D): ``KEY<tab>value`` lines (``NO_OF_FRAMES``, ``FREQUENCY``,
  ``MARKER_NAMES`` with one name per marker, ``TIME_STAMP``, ``EVENT``, ...; newer QTM starts
  with ``FILE_VERSION``), then either a column line (``Frame  Time  ball X  ball Y  ball Z``, or
  only ``ball X ...``) or the data at once, three columns (mm) per marker. A marker not seen on a
  frame is written as ``0 0 0`` (or empty cells). QTM's frame is z up.
- **OpenSim TRC** (written by OpenSim, Pose2Sim, Vicon, Motive, Qualisys and others; tab
  separated): ``PathFileType  4  (X/Y/Z)  name.trc``, a line of keys ``DataRate CameraRate
  NumFrames NumMarkers Units OrigDataRate OrigDataStartFrame OrigNumFrames`` over their values,
  ``Frame#  Time  name1  <empty>  <empty>  name2 ...`` (each name over its X column), then
  ``X1 Y1 Z1 X2 ...`` and, often after a blank line, one row per frame (frame numbers and times
  need not start at 1 and 0); a marker not seen is empty cells, NaN or (some writers) 0 0 0;
  Units mm or m; the
  header's NumFrames may disagree with the rows (said in the notes). OpenSim's frame is y up,
  but many writers keep their lab's z up: the reader takes the up axis the marks show (see
  :func:`~spinflight.tracking.readers.read_flight`).

The object is chosen by name (``object=``, ``--object``; a Vicon ``Subject:Marker`` name also by
the part after the colon); a file with one object needs none. A ball that the system lost and
found again under a new name (Motive's ``Unlabeled 1000``, then ``Unlabeled 1003``) is read as
one track with ``object="Unlabeled 1000+Unlabeled 1003"``: on each frame the piece that was
seen; two pieces seen on one frame are refused.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field

#: Vicon block headings whose rows hold positions (Nexus trajectories and model outputs,
#: Vicon Tracker objects); other headings (Devices, Joints, ...) are blocks to pass over.
VICON_POSITION_BLOCKS = ("trajectories", "objects", "model outputs")
VICON_BLOCKS = VICON_POSITION_BLOCKS + ("devices", "joints", "segments", "global angle", "events")
#: The first key of a Qualisys TSV (QTM 2.x writes FILE_VERSION first).
QUALISYS_FIRST_KEYS = ("NO_OF_FRAMES", "FILE_VERSION")
#: Motive's length units (metadata ``Length Units``) as the unit names the reader knows.
MOTIVE_UNITS = {"meters": "m", "metres": "m", "centimeters": "cm", "centimetres": "cm", "millimeters": "mm", "millimetres": "mm"}

FORMAT_NAMES = {"vicon": "Vicon", "motive": "OptiTrack Motive", "qualisys": "Qualisys QTM", "trc": "OpenSim TRC"}
#: TRC length units (its ``Units`` value) as the unit names the reader knows.
TRC_UNITS = {"m": "m", "meters": "m", "metres": "m", "cm": "cm", "centimeters": "cm", "centimetres": "cm",
             "mm": "mm", "millimeters": "mm", "millimetres": "mm"}


@dataclass
class MocapColumns:
    """One object's columns of a motion-capture export: cell indices into the rows."""

    format: str
    time: tuple[int, str, str | None]  # (index, header text, unit); unit "frame" for frame numbers
    coords: dict[str, tuple[int, str]]  # axis -> (index, header text)
    unit: str | None  # length unit of the coordinates
    rows: list[tuple[int, str]]  # (line number, text)
    delim: str
    header_line: int
    frame_rate: float | None = None  # Hz, for a frame-number clock
    vertical: str = "z"  # the program's up axis
    notes: list[str] = field(default_factory=list)
    zero_is_gap: bool = False  # Qualisys writes 0 0 0 for a marker not seen
    quality: tuple[int, str] | None = None  # (index, header) of a per-row quality column


class MocapError(ValueError):
    """A motion-capture export that cannot be read (line may be None)."""

    def __init__(self, line: int | None, problem: str) -> None:
        super().__init__(problem)
        self.line = line
        self.problem = problem


def _split(line: str, delim: str) -> list[str]:
    return [c.strip().strip('"').strip() for c in line.rstrip("\r\n").split(delim)]


def _first_cell(line: str) -> str:
    for d in ("\t", ","):
        if d in line:
            return line.split(d, 1)[0].strip().strip('"').strip()
    return line.strip().strip('"').strip()


def detect(numbered: Sequence[tuple[int, str]], start: int) -> str | None:
    """The motion-capture format whose layout the lines from ``start`` have, or None."""
    first = numbered[start][1].lstrip("\ufeff")
    head = _first_cell(first)
    if head == "Format Version" or head.startswith("Format Version"):
        return "motive"
    if head.lower() in ("comment", "info", "righthanded", "lefthanded"):
        # Motive 1.1: typed lines; a table whose header starts with "frame" is not one
        typed = [_split(t, ",")[:2] for _, t in numbered[start:start + 400] if t.strip()]
        if (any(c[0].lower() == "frame" for c in typed)
                and any(c[0].lower() in ("righthanded", "lefthanded") or (len(c) > 1 and c[0].lower() == "info"
                        and c[1].lower() in ("version", "framecount")) for c in typed)):
            return "motive"
    if head.lower() == "pathfiletype" or first.lstrip().lower().startswith("pathfiletype"):
        return "trc"
    if head.upper() in QUALISYS_FIRST_KEYS and "\t" in first:
        return "qualisys"
    if head.lower() in VICON_BLOCKS and start + 1 < len(numbered):
        rate = _first_cell(numbered[start + 1][1])
        try:
            float(rate)
        except ValueError:
            return None
        return "vicon"
    return None


def _rate(text: str, line: int, what: str) -> float:
    try:
        rate = float(text.strip().replace(",", "."))
    except ValueError:
        raise MocapError(line, f"{what} {text.strip()[:30]!r} is not a number (frames per second)") from None
    if not (math.isfinite(rate) and 0.0 < rate <= 1e7):
        raise MocapError(line, f"{what} {rate:g} is not a frame rate (> 0 and <= 1e7 frames per second)")
    return rate


def choose_object(names: list[str], obj: str | None, what: str, kinds: dict[str, str] | None = None) -> str:
    """The object asked for (exact, any case, or the part after ``Subject:``), else the only one."""
    def listing() -> str:
        shown = [f"{n!r} ({kinds[n]})" if kinds and kinds.get(n) else repr(n) for n in names[:12]]
        more = f" and {len(names) - 12} more" if len(names) > 12 else ""
        return ", ".join(shown) + more

    whats = what[:-1] + "ies" if what.endswith("y") else what + "s"
    if not names:
        raise MocapError(None, f"the export holds no {what} with x, y and z positions")
    if obj is None:
        if len(names) == 1:
            return names[0]
        raise MocapError(None, f"the export holds {len(names)} {whats}: {listing()}; choose one with --object NAME (object=)")
    for test in (lambda n: n == obj, lambda n: n.lower() == obj.lower(),
                 lambda n: n.rsplit(":", 1)[-1].lower() == obj.lower()):
        match = [n for n in names if test(n)]
        if len(match) == 1:
            return match[0]
        if len(match) > 1:
            raise MocapError(None, f"object = {obj!r} matches {len(match)} {whats}: {', '.join(repr(m) for m in match)}; give the full name")
    raise MocapError(None, f"object = {obj!r}: no such {what}; the export holds {listing()}")


def _rows_until_blank(numbered: Sequence[tuple[int, str]], i: int) -> list[tuple[int, str]]:
    rows = []
    while i < len(numbered) and numbered[i][1].strip() != "":
        rows.append(numbered[i])
        i += 1
    return rows


# ---------------------------------------------------------------------------------------------
# Vicon


def _vicon(numbered: Sequence[tuple[int, str]], start: int, obj: str | None) -> MocapColumns:
    blocks: list[tuple[str, int]] = []
    for i in range(start, len(numbered) - 1):
        cell = _first_cell(numbered[i][1])
        if cell.lower() in VICON_BLOCKS and (i == start or numbered[i - 1][1].strip() == ""):
            blocks.append((cell, i))
    usable = [(name, i) for name, i in blocks if name.lower() in VICON_POSITION_BLOCKS]
    if not usable:
        found = ", ".join(name for name, _ in blocks)
        raise MocapError(numbered[start][0], f"Vicon export with no Trajectories block (blocks: {found}): export the trajectories")
    # Trajectories (measured markers) before model outputs
    usable.sort(key=lambda b: VICON_POSITION_BLOCKS.index(b[0].lower()))
    heading, i = usable[0]
    if i + 4 >= len(numbered):
        raise MocapError(numbered[i][0], f"Vicon {heading} block cut short: it needs a rate line, a name line, a column line and a units line")
    text = numbered[i + 1][1]
    delim = "\t" if "\t" in numbered[i + 3][1] else ","
    rate = _rate(_split(text, delim)[0], numbered[i + 1][0], f"Vicon {heading} frame rate")
    names_row = _split(numbered[i + 2][1], delim)
    cols_line, cols_row = numbered[i + 3][0], _split(numbered[i + 3][1], delim)
    units_row = _split(numbered[i + 4][1], delim)
    if not cols_row or cols_row[0].lower() != "frame":
        raise MocapError(cols_line, f"Vicon {heading} block: the column line starts with {cols_row[0] if cols_row else ''!r}, not Frame")
    # each name stands over its object's first column and covers the empty cells to its right
    owner: list[str | None] = []
    current: str | None = None
    for k in range(len(cols_row)):
        cell = names_row[k] if k < len(names_row) else ""
        if cell:
            for prefix in ("Global Angle ", "Global Position "):
                if cell.startswith(prefix):
                    cell = cell[len(prefix):]
            current = cell
        owner.append(current if k >= 2 else None)
    objects: dict[str, dict[str, int]] = {}
    for k, col in enumerate(cols_row):
        axis = {"X": "x", "Y": "y", "Z": "z", "TX": "x", "TY": "y", "TZ": "z"}.get(col.upper())
        name = owner[k]
        if axis is not None and name is not None:
            objects.setdefault(name, {}).setdefault(axis, k)
    names = [n for n, axes in objects.items() if len(axes) == 3]
    chosen = choose_object(names, obj, "marker" if heading.lower() == "trajectories" else "object")
    axes = objects[chosen]
    units = {units_row[k] for k in axes.values() if k < len(units_row) and units_row[k]}
    if len(units) > 1:
        raise MocapError(numbered[i + 4][0], f"Vicon {heading} block: {chosen!r} has columns in different units ({', '.join(sorted(units))})")
    unit = units.pop() if units else None
    rows = _rows_until_blank(numbered, i + 5)
    notes = [f"Vicon {heading}: {chosen!r} of {len(names)} {'markers' if len(names) != 1 else 'marker'}, "
             f"{rate:g} frames/s from the rate line, frame numbers from column Frame"]
    if len(blocks) > 1:
        notes.append("blocks in the file: " + ", ".join(name for name, _ in blocks) + f"; read: {heading}")
    return MocapColumns(
        "vicon", (0, cols_row[0], "frame"),
        {a: (k, f"{chosen} {cols_row[k]}") for a, k in axes.items()}, unit, rows, delim, cols_line,
        frame_rate=rate, vertical="z", notes=notes,
    )


# ---------------------------------------------------------------------------------------------
# OptiTrack Motive


def _motive(numbered: Sequence[tuple[int, str]], start: int, obj: str | None) -> MocapColumns:
    meta_line, meta_text = numbered[start]
    meta_cells = _split(meta_text.lstrip("\ufeff"), ",")
    meta: dict[str, str] = {}
    for k in range(0, len(meta_cells) - 1, 2):
        if meta_cells[k]:
            meta[meta_cells[k]] = meta_cells[k + 1]
    # the header rows down to the Frame line
    labelled: dict[str, list[str]] = {}
    quantity: list[str] | None = None
    i = start + 1
    while i < len(numbered):
        line_no, text = numbered[i]
        if text.strip() == "" or text.strip(", \r\n") == "":
            i += 1
            continue
        cells = _split(text, ",")
        if cells[0].lower() == "frame":
            break
        label = next((c for c in cells[:3] if c in ("Type", "Name", "ID", "Parent")), None)
        if label is not None:
            labelled[label] = cells
        elif any(c in ("Position", "Rotation", "Mean Marker Error", "Marker Quality") for c in cells):
            quantity = cells
        i += 1
    if i == len(numbered):
        raise MocapError(meta_line, "Motive export with no column line (Frame,Time (Seconds),X,Y,Z,...)")
    cols_line, cols = numbered[i][0], _split(numbered[i][1], ",")
    if len(cols) < 2 or not cols[1].lower().startswith("time"):
        raise MocapError(cols_line, f"Motive column line: the second column is {cols[1] if len(cols) > 1 else ''!r}, not Time (Seconds)")
    names_row = labelled.get("Name")
    if names_row is None or quantity is None:
        raise MocapError(cols_line, "Motive export without its Name row and Position row over the columns")
    types_row = labelled.get("Type", [])

    def cell(row: list[str], k: int) -> str:
        return row[k] if k < len(row) else ""

    objects: dict[str, dict[str, int]] = {}
    kinds: dict[str, str] = {}
    errors: dict[str, int] = {}
    quality_kind: dict[str, str] = {}
    for k, col in enumerate(cols):
        name = cell(names_row, k)
        if k < 2 or not name:
            continue
        q = cell(quantity, k)
        if q == "Position" and col.upper() in ("X", "Y", "Z"):
            objects.setdefault(name, {}).setdefault(col.lower(), k)
            kinds.setdefault(name, cell(types_row, k))
        elif q in ("Mean Marker Error", "Marker Quality"):
            errors.setdefault(name, k)
            quality_kind.setdefault(name, q)
    names = [n for n, axes in objects.items() if len(axes) == 3]
    if obj is None and len(names) > 1:
        bodies = [n for n in names if kinds.get(n) == "Rigid Body"]
        rest_are_its_markers = len(bodies) == 1 and all(kinds.get(n) == "Rigid Body Marker" for n in names if n != bodies[0])
        if rest_are_its_markers:
            names = bodies
    chosen = choose_object(names, obj, "object", kinds)
    raw_unit = meta.get("Length Units")
    notes = [f"OptiTrack Motive export (format version {meta.get('Format Version', '?')}): {kinds.get(chosen) or 'object'} "
             f"{chosen!r}, time from column {cols[1]!r}"]
    unit: str | None
    if raw_unit is None:
        unit = None
        notes.append("the export names no Length Units: coordinates taken as metres")
    else:
        unit = MOTIVE_UNITS.get(raw_unit.lower())
        if unit is None:
            raise MocapError(meta_line, f"Motive Length Units {raw_unit!r} is not known; known: {', '.join(sorted(MOTIVE_UNITS))}")
    space = meta.get("Coordinate Space")
    if space and space.lower() != "global":
        raise MocapError(meta_line, f"Motive Coordinate Space {space!r}: positions relative to another body; export in the Global space")
    rows = _rows_until_blank(numbered, i + 1)
    quality = (errors[chosen], f"{chosen} {quality_kind[chosen]}") if chosen in errors else None
    return MocapColumns(
        "motive", (1, cols[1], None), {a: (k, f"{chosen} {cols[k]}") for a, k in objects[chosen].items()}, unit,
        rows, ",", cols_line, vertical="y", notes=notes, quality=quality,
    )


# ---------------------------------------------------------------------------------------------
# Qualisys


def _qualisys(numbered: Sequence[tuple[int, str]], start: int, obj: str | None) -> MocapColumns:
    meta: dict[str, list[str]] = {}
    i = start
    while i < len(numbered):
        text = numbered[i][1]
        if text.strip() == "":
            i += 1
            continue
        cells = text.rstrip("\r\n").split("\t")
        key = cells[0].strip().lstrip("\ufeff")
        if not key or not key.replace("_", "").isalnum() or not key.upper() == key or not key[0].isalpha():
            break
        meta.setdefault(key, [c.strip() for c in cells[1:]])
        i += 1
    if "MARKER_NAMES" not in meta:
        raise MocapError(numbered[start][0], "Qualisys TSV without a MARKER_NAMES line: export the 3D data with its header")
    markers = [m for m in meta["MARKER_NAMES"] if m]
    if "FREQUENCY" not in meta or not meta["FREQUENCY"]:
        raise MocapError(numbered[start][0], "Qualisys TSV without a FREQUENCY line")
    rate = _rate(meta["FREQUENCY"][0], numbered[start][0], "Qualisys FREQUENCY")
    header_line = numbered[i - 1][0] if i > start else numbered[start][0]
    time: tuple[int, str, str | None]
    offset = 0
    rows_from = i
    cols: list[str] = []
    if i < len(numbered):
        cols = [c.strip() for c in numbered[i][1].rstrip("\r\n").split("\t")]
        try:
            float(cols[0])
            cols = []  # data at once: no column line
        except ValueError:
            header_line = numbered[i][0]
            rows_from = i + 1
    notes = []
    if cols and cols[0].lower() == "frame" and len(cols) > 1 and cols[1].lower() == "time":
        time, offset = (1, "Time", "s"), 2
        notes.append(f"Qualisys TSV: time from column Time ({rate:g} frames/s)")
        prepend = False
    else:
        # no frame and time columns: the row number is the frame, the rate is FREQUENCY
        time, offset = (0, "frame (row number)", "frame"), 1
        notes.append(f"Qualisys TSV without Frame and Time columns: frame k (row order) at t = k / {rate:g} s (FREQUENCY)")
        prepend = True
    chosen = choose_object(markers, obj, "marker")
    m = markers.index(chosen)
    axes = {a: (offset + 3 * m + j, f"{chosen} {a.upper()}") for j, a in enumerate("xyz")}
    rows = [(n, t) for n, t in numbered[rows_from:] if t.strip() != ""]
    if prepend:
        rows = [(n, f"{k}\t{t}") for k, (n, t) in enumerate(rows)]
    notes.insert(0, f"Qualisys marker {chosen!r} of {len(markers)}")
    return MocapColumns(
        "qualisys", time, axes, "mm", rows, "\t", header_line,
        frame_rate=rate if time[2] == "frame" else None, vertical="z", notes=notes, zero_is_gap=True,
    )


# ---------------------------------------------------------------------------------------------
# OpenSim TRC

#: A TRC axis cell of the line under the marker names: ``X1``, ``Y1``, ``Z1``, ``X2``...
_TRC_AXIS = re.compile(r"^([XYZ])(\d+)$", re.IGNORECASE)


def _trc_cells(text: str, delim: str = "\t") -> list[str]:
    line = text.rstrip("\r\n")
    cells = line.split(delim) if delim != " " else line.split()
    return [c.strip().strip('"').strip() for c in cells]


def _trc(numbered: Sequence[tuple[int, str]], start: int, obj: str | None) -> MocapColumns:
    """OpenSim's TRC: ``PathFileType 4 (X/Y/Z) name.trc``, a line of keys (``DataRate CameraRate
    NumFrames NumMarkers Units OrigDataRate OrigDataStartFrame OrigNumFrames``) over a line of
    their values, ``Frame# Time name1 <empty> <empty> name2 ...`` (each name over its X column),
    ``<empty> <empty> X1 Y1 Z1 X2 ...``, often a blank line, then one row per frame; tab
    separated, trailing tabs common; a marker not seen is empty cells or NaN."""
    head: list[tuple[int, str]] = []
    i = start
    while i < len(numbered) and len(head) < 4:
        if numbered[i][1].strip():
            head.append(numbered[i])
        i += 1
    if len(head) < 4:
        raise MocapError(numbered[start][0], "TRC file cut short: it needs the PathFileType line, the key line "
                                             "(DataRate, CameraRate, NumFrames, ...), their values and the marker names")
    (path_no, path_text), (keys_no, keys_text), (vals_no, vals_text), (names_no, names_text) = head
    delim = "\t" if "\t" in keys_text else " "
    keys, vals = _trc_cells(keys_text, delim), _trc_cells(vals_text, delim)
    meta = {k.lower(): v for k, v in zip(keys, vals) if k}
    if "datarate" not in meta and "camerarate" not in meta:
        raise MocapError(keys_no, f"TRC key line {keys_text.strip()[:80]!r} names no DataRate (nor CameraRate)")
    rate_key = "datarate" if meta.get("datarate") else "camerarate"
    rate = _rate(meta.get(rate_key, ""), vals_no, "TRC " + ("DataRate" if rate_key == "datarate" else "CameraRate"))
    notes: list[str] = []
    raw_unit = meta.get("units", "").strip()
    unit: str | None
    if not raw_unit:
        unit = None
        notes.append("the TRC header names no Units: lengths taken as metres (checked against the marks' acceleration)")
    else:
        unit = TRC_UNITS.get(raw_unit.lower())
        if unit is None:
            raise MocapError(vals_no, f"TRC Units {raw_unit!r} is not a length unit known here; known: m, cm, mm")
    names_cells = _trc_cells(names_text, "\t" if "\t" in names_text else " ")
    if not names_cells or not names_cells[0].lower().startswith("frame"):
        raise MocapError(names_no, f"TRC marker line starts with {names_cells[0] if names_cells else ''!r}, not Frame#: "
                                   "the fourth line of a TRC file is Frame#, Time and the marker names")
    has_time = len(names_cells) > 1 and names_cells[1].lower().startswith("time")
    first_coord = 2 if has_time else 1
    # the X1 Y1 Z1 line, when there is one (some writers leave it out)
    axis_line = None
    while i < len(numbered) and not numbered[i][1].strip():
        i += 1
    columns: dict[int, dict[str, int]] = {}
    if i < len(numbered):
        cells = _trc_cells(numbered[i][1], "\t" if "\t" in numbered[i][1] else " ")
        for j, c in enumerate(cells):
            m = _TRC_AXIS.match(c)
            if m is not None:
                columns.setdefault(int(m.group(2)), {}).setdefault(m.group(1).lower(), j)
        if columns:
            axis_line = numbered[i][0]
            i += 1
    named = [(j, c) for j, c in enumerate(names_cells) if j >= first_coord and c]
    if not columns:  # no axis line: three columns per marker after Frame# and Time
        columns = {k + 1: {a: first_coord + 3 * k + n for n, a in enumerate("xyz")} for k in range(len(named))}
        notes.append("no X1 Y1 Z1 line under the marker names: three columns per marker, in order")
    numbers = sorted(k for k, axes in columns.items() if set(axes) >= {"x", "y", "z"})
    if not numbers:
        raise MocapError(axis_line or names_no, "TRC file with no marker whose X, Y and Z columns are named (X1 Y1 Z1 ...)")
    # each name stands over its marker's X column; names not lined up so are taken in order
    at = dict(named)
    if all(at.get(columns[k]["x"]) for k in numbers) and len(named) == len(numbers):
        marker_name = {k: at[columns[k]["x"]] for k in numbers}
    else:
        ordered = [c for _, c in named]
        marker_name = {k: ordered[n] if n < len(ordered) else f"marker {k}" for n, k in enumerate(numbers)}
        notes.append(f"the TRC's {len(ordered)} marker names do not stand over the X columns of its {len(numbers)} "
                     "markers: names taken in order")
    names = [marker_name[k] for k in numbers]
    chosen = choose_object(names, obj, "marker")
    k = numbers[names.index(chosen)]
    rows = [(n, t) for n, t in numbered[i:] if t.strip()]
    data_delim = "\t" if "\t" in names_text or any("\t" in t for _, t in rows[:20]) else " "
    # what the header says against what the file holds
    for key, shown, have, what in (("numframes", "NumFrames", len(rows), "rows"), ("nummarkers", "NumMarkers", len(numbers), "markers")):
        said = meta.get(key)
        try:
            said_n = int(float(said)) if said else None
        except ValueError:
            said_n = None
        if said_n is not None and said_n != have:
            notes.append(f"the TRC header says {shown} {said_n}, the file holds {have} {what}: the {what} are read")
    span = _trc_span(rows, has_time, data_delim)
    where = f"{chosen!r} of {len(names)} {'markers' if len(names) != 1 else 'marker'}"
    if span is not None:
        (f0, f1), (t0, t1) = span
        clock = f"frames {f0:g}..{f1:g}"
        if has_time and t0 is not None and t1 is not None:
            clock += f", time {t0:g}..{t1:g} s from column {names_cells[1]!r}"
            if f1 > f0 and abs((t1 - t0) - (f1 - f0) / rate) > 0.01 * (f1 - f0) / rate:
                notes.append(f"the TRC's Time column spans {t1 - t0:.6g} s over frames {f0:g}..{f1:g}, while {rate:g} frames/s "
                             f"({'DataRate' if rate_key == 'datarate' else 'CameraRate'}) would make it {(f1 - f0) / rate:.6g} s: "
                             "the Time column is used")
    else:
        clock = "no frame with a number"
    notes.insert(0, f"OpenSim TRC ({path_text.strip()[:80]}): marker {where}, {rate:g} frames/s, {clock}, "
                    f"lengths in {raw_unit or 'no stated unit'}")
    time: tuple[int, str, str | None] = (1, names_cells[1], "s") if has_time else (0, names_cells[0], "frame")
    return MocapColumns(
        "trc", time, {a: (columns[k][a], f"{chosen} {a.upper()}{k}") for a in "xyz"}, unit, rows, data_delim,
        names_no, frame_rate=None if has_time else rate, vertical="y", notes=notes, zero_is_gap=True,
    )


def _trc_span(rows: list[tuple[int, str]], has_time: bool, delim: str) -> tuple[tuple[float, float], tuple[float | None, float | None]] | None:
    """(first, last frame number), (first, last time) of a TRC's rows, from the rows that have them."""
    def clock(text: str) -> tuple[float, float | None] | None:
        cells = _trc_cells(text, delim)
        try:
            f = float(cells[0])
        except (ValueError, IndexError):
            return None
        try:
            t = float(cells[1]) if has_time else None
        except (ValueError, IndexError):
            t = None
        if not math.isfinite(f) or (t is not None and not math.isfinite(t)):
            return None
        return f, t

    first = next((c for c in (clock(t) for _, t in rows) if c is not None), None)
    last = next((c for c in (clock(t) for _, t in reversed(rows)) if c is not None), None)
    if first is None or last is None:
        return None
    return (first[0], last[0]), (first[1], last[1])


#: Row types of Motive's older CSV (format version 1.1, Motive 1.x and Arena): every line starts
#: with its type.
_MOTIVE11_ROWS = ("comment", "info", "righthanded", "lefthanded", "rigidbody", "frame")
#: Fields of a rigid body and of a marker on a 1.1 frame line.
_RB_FIELDS, _MARKER_FIELDS = 11, 5


def _motive11(numbered: Sequence[tuple[int, str]], start: int, obj: str | None) -> MocapColumns:
    """Motive's CSV format 1.1 (learned from two public readers of it that agree): lines typed
    by their first cell: ``comment``, ``info,version,1.1``, ``info,framecount,N``,
    ``info,rigidbodycount,K`` followed by K definitions ``rigidbody,name,id,markers,...``,
    ``righthanded`` or ``lefthanded``, then per frame ``frame,index,time (s),K`` with K rigid
    bodies of 11 fields (id, x, y, z, qx, qy, qz, qw, yaw, pitch, roll), a marker count and 5
    fields per marker (x, y, z, id, name); a field holding ``#`` is not valid. No unit is
    written (Motive 1.x exported metres) and the markers seen differ from frame to frame: the
    object is a marker (by name, or ``id N`` when it has none) or a rigid body (by name)."""
    version = None
    left = False
    bodies: dict[str, str] = {}  # rigid body id -> name
    frames: list[tuple[int, list[str]]] = []
    for line_no, text in numbered[start:]:
        cells = _split(text, ",")
        kind = cells[0].lower() if cells else ""
        if kind == "info" and len(cells) > 2 and cells[1].lower() == "version":
            version = cells[2]
        elif kind == "lefthanded":
            left = True
        elif kind == "rigidbody" and not frames and len(cells) > 2:
            bodies[cells[2]] = cells[1] or f"rigid body {cells[2]}"
        elif kind == "frame":
            frames.append((line_no, cells))
    if not frames:
        raise MocapError(None, "Motive 1.1 export without frame lines")
    names: dict[str, str] = {}  # object name -> kind
    seen: list[dict[str, tuple[str, str, str]]] = []  # per frame: object name -> x, y, z
    times: list[str] = []
    for line_no, cells in frames:
        here: dict[str, tuple[str, str, str]] = {}
        try:
            n_rb = int(cells[3])
            k = 4
            for _ in range(max(n_rb, 0)):
                f = cells[k:k + _RB_FIELDS]
                name = bodies.get(f[0], f"rigid body {f[0]}") if f else ""
                names.setdefault(name, "rigid body")
                if len(f) == _RB_FIELDS and not any("#" in c for c in f[1:4]):
                    here[name] = (f[1], f[2], f[3])
                k += _RB_FIELDS
            n_markers = int(cells[k])
            k += 1
            for _ in range(max(n_markers, 0)):
                f = cells[k:k + _MARKER_FIELDS]
                if len(f) < _MARKER_FIELDS:
                    raise IndexError
                name = f[4] or f"id {f[3]}"
                names.setdefault(name, "marker")
                if not any("#" in c for c in f[:3]):
                    here[name] = (f[0], f[1], f[2])
                k += _MARKER_FIELDS
        except (IndexError, ValueError):
            raise MocapError(line_no, "Motive 1.1 frame line cut short or damaged (its counts of rigid bodies and "
                                      "markers do not match its fields)") from None
        seen.append(here)
        times.append(cells[2] if len(cells) > 2 else "")
    listed = list(names)
    # a marker without a name is "id N": --object N finds it too
    wanted = [f"id {w.strip()}" if w is not None and w.strip().isdigit() and f"id {w.strip()}" in names else w
              for w in (pieces(obj) or [obj])]
    try:
        chosen = [choose_object(listed, w, "object", names) for w in wanted]
    except MocapError as exc:
        raise MocapError(frames[0][0], exc.problem) from None
    rows: list[tuple[int, str]] = []
    counts = [0] * len(chosen)
    for (line_no, _), here, t in zip(frames, seen, times):
        hits = [j for j, c in enumerate(chosen) if c in here]
        if len(hits) > 1:
            raise MocapError(line_no, f"pieces {chosen[hits[0]]!r} and {chosen[hits[1]]!r} are both seen on this frame: "
                                      "they are two objects, not pieces of one track")
        x, y, z = here[chosen[hits[0]]] if hits else ("", "", "")
        if hits:
            counts[hits[0]] += 1
        if left and z:
            z = z[1:] if z.startswith("-") else "-" + z  # a left-handed frame made right-handed
        rows.append((line_no, ",".join((t, x, y, z))))
    label = "+".join(chosen)
    notes = [f"OptiTrack Motive CSV format {version or '1.1'} (one line per frame): {names[chosen[0]]} {label!r} "
             f"of {len(listed)} objects; no length unit written: metres (Motive 1.x's unit)"]
    if len(chosen) > 1:
        notes.append("one track joined from pieces: " + ", ".join(f"{c!r} ({n} frames)" for c, n in zip(chosen, counts)))
    if left:
        notes.append("the export is left-handed: its z taken negative to make the frame right-handed")
    return MocapColumns("motive", (0, "time", "s"), {a: (j + 1, f"{label} {a.upper()}") for j, a in enumerate("xyz")},
                        "m", rows, ",", frames[0][0], vertical="y", notes=notes)


def pieces(obj: str | None) -> list[str] | None:
    """``"Unlabeled 1000+Unlabeled 1003"`` -> the names of the pieces of one track (None: no +)."""
    if obj is None or "+" not in obj:
        return None
    names = [p.strip() for p in obj.split("+")]
    if len(names) < 2 or any(not n for n in names):
        raise MocapError(None, f"object = {obj!r}: join the pieces of one track as NAME+NAME (no empty names)")
    return names


def _is_gap(values: list[str], zero_is_gap: bool) -> bool:
    if all(v == "" for v in values):
        return True
    if zero_is_gap:
        try:
            return all(float(v) == 0.0 for v in values)
        except ValueError:
            return False
    return False


def _joined(parts: list[MocapColumns], names: list[str]) -> MocapColumns:
    """One track from pieces (a marker that the system named anew after each occlusion): per
    row the piece that was seen; two pieces seen on one row are two objects and refused."""
    first = parts[0]
    if len({tuple(sorted((a, c[0]) for a, c in p.coords.items())) for p in parts}) < len(parts):
        raise MocapError(None, f"object = {'+'.join(names)!r}: a piece is named twice")
    rows: list[tuple[int, str]] = []
    counts = [0] * len(parts)
    d = first.delim
    for line_no, text in first.rows:
        cells = text.rstrip("\r\n").split(d)
        seen: tuple[int, list[str]] | None = None
        for k, part in enumerate(parts):
            values = [cells[part.coords[a][0]].strip() if part.coords[a][0] < len(cells) else "" for a in "xyz"]
            if _is_gap(values, first.zero_is_gap):
                continue
            if seen is not None:
                raise MocapError(line_no, f"pieces {names[seen[0]]!r} and {names[k]!r} are both seen on this frame: "
                                          "they are two objects, not pieces of one track")
            seen = (k, values)
        if seen is None:
            values = ["", "", ""]
        else:
            values = seen[1]
            counts[seen[0]] += 1
        rows.append((line_no, d.join(values) + d + text))  # the joined x, y, z in front
    shifted = (first.time[0] + 3, first.time[1], first.time[2])
    label = "+".join(names)
    coords = {a: (j, f"{label} {a.upper()}") for j, a in enumerate("xyz")}
    notes = first.notes + ["one track joined from pieces: " + ", ".join(f"{n!r} ({c} frames)" for n, c in zip(names, counts))]
    return MocapColumns(first.format, shifted, coords, first.unit, rows, d, first.header_line,
                        frame_rate=first.frame_rate, vertical=first.vertical, notes=notes, zero_is_gap=False)


def parse(numbered: Sequence[tuple[int, str]], start: int, fmt: str, obj: str | None) -> MocapColumns:
    """The columns of the object ``obj`` (None: the only one) of a ``fmt`` export; ``A+B``
    joins the pieces of one track."""
    reader = {"vicon": _vicon, "motive": _motive, "qualisys": _qualisys, "trc": _trc}[fmt]
    if fmt == "motive" and _first_cell(numbered[start][1].lstrip("\ufeff")).lower() in ("comment", "info", "righthanded", "lefthanded"):
        return _motive11(numbered, start, obj)  # pieces joined there: its rows differ per object
    names = pieces(obj)
    if names is None:
        return reader(numbered, start, obj)
    parts = [reader(numbered, start, n) for n in names]
    units = {p.unit for p in parts}
    if len(units) > 1:
        raise MocapError(None, f"object = {obj!r}: the pieces have different units")
    return _joined(parts, names)


__all__ = ["FORMAT_NAMES", "MocapColumns", "MocapError", "choose_object", "detect", "parse", "pieces"]
