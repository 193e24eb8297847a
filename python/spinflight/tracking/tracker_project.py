"""Tracker projects (``.trk`` XML, ``.trz`` zip): coordinate system, clip timing and tracks.

Tracker (Open Source Physics) saves a project as the XML of its ``TrackerPanel``. What a flight
needs from it, read as Tracker itself reads it:

- ``coords``, an ``ImageCoordSystem``: ``framedata`` entries ``[n]`` at frame 0 and at key frames,
  each with ``xorigin``, ``yorigin`` (image pixels of the world origin), ``angle`` (of the world
  x axis, counter-clockwise from the image x axis as seen on screen, saved in **degrees**) and
  ``xscale``, ``yscale`` (image pixels per world length unit). A key frame's values hold until
  the next key frame; with ``fixedorigin``/``fixedangle``/``fixedscale`` the one saved value holds
  for every frame. Image v points down, world y up::

      u = (px - xorigin) / xscale,   v = (yorigin - py) / yscale
      x =  cos(angle) u + sin(angle) v,   y = -sin(angle) u + cos(angle) v

- ``videoclip`` (``startframe``, ``stepsize``, ``stepcount``, ``starttime`` in ms) and
  ``clipcontrol`` (``delta_t``, the frame duration in ms): frame n is at
  ``t = (starttime + (n - startframe) delta_t) / 1000`` s, and only the clip's frames
  ``startframe + k stepsize`` (k < stepcount) appear in Tracker's data tables.
- ``tracks``: a ``PointMass`` saves its marks as ``framedata`` ``[n]`` (frame number n) with ``x``,
  ``y`` in image pixels; a ``TapeMeasure`` (also the calibration stick and tape) saves its ends
  ``x1, y1, x2, y2`` in pixels at its key frames and ``worldlengths``.
- ``length_unit`` (Tracker 5 and later): the world unit of the scales; older projects have none and
  Tracker shows their lengths unlabelled (taken as metres here, with a note).

:func:`read_tracker_project` returns a :class:`TrackerProject` with the transforms for every
frame, so other readers (video calibration) can map image points to world points and back exactly
as Tracker does. The XML is read with entity declarations refused (:mod:`.safe_xml`) and a
``.trz`` is checked for size before anything in it is unpacked.
"""

from __future__ import annotations

import io
import math
import os
import zipfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .safe_xml import Element, UnsafeXMLError, parse_xml

#: Largest project (the XML, or the XML inside a ``.trz``) read, in bytes.
MAX_PROJECT_BYTES = 64 * 1024 * 1024
#: Largest ``.trz`` file opened (it also holds the video, which is not unpacked).
MAX_ARCHIVE_BYTES = 4 * 1024 * 1024 * 1024
#: Highest frame number accepted in a project (about 4.6 days at 240 fps).
MAX_FRAME = 100_000_000

#: Metres per world unit for the length units Tracker offers and people type.
LENGTH_UNITS_M: dict[str, float] = {
    "m": 1.0, "cm": 0.01, "mm": 0.001, "km": 1000.0, "um": 1e-6, "µm": 1e-6, "nm": 1e-9,
    "in": 0.0254, "ft": 0.3048, "yd": 0.9144, "mi": 1609.344,
}

_PANEL = "org.opensourcephysics.cabrillo.tracker.TrackerPanel"
_COORDS = "ImageCoordSystem"


class TrackerProjectError(ValueError):
    """A Tracker project that cannot be read: names the file and the problem."""

    def __init__(self, source: str, problem: str, line: int | None = None) -> None:
        self.source = source
        self.problem = problem
        self.line = line
        where = f"{source}:{line}" if line is not None else source
        super().__init__(f"{where}: {problem}")


# ---------------------------------------------------------------------------------------------
# OSP XMLControl documents: <object class=...> holding <property name=... type=...> children.


@dataclass
class OSPObject:
    """An ``<object class="...">`` of an OSP XML document with its properties decoded."""

    cls: str
    props: dict[str, Any]
    line: int

    @property
    def short_class(self) -> str:
        return self.cls.rsplit(".", 1)[-1].rsplit("$", 1)[-1]

    def get(self, name: str, default: Any = None) -> Any:
        return self.props.get(name, default)


def _decode_property(source: str, el: Element) -> Any:
    kind = el.attrib.get("type", "string")
    if kind in ("string",):
        return el.text
    if kind == "int":
        try:
            return int(el.text.strip())
        except ValueError:
            raise TrackerProjectError(source, f"property {el.attrib.get('name')!r}: {el.text.strip()[:40]!r} is not an integer", el.line) from None
    if kind == "double":
        try:
            return float(el.text.strip())
        except ValueError:
            raise TrackerProjectError(source, f"property {el.attrib.get('name')!r}: {el.text.strip()[:40]!r} is not a number", el.line) from None
    if kind == "boolean":
        return el.text.strip().lower() == "true"
    if kind == "object":
        objs = [c for c in el.children if c.tag == "object"]
        return _decode_object(source, objs[0]) if objs else None
    if kind == "array":
        items: dict[int, Any] = {}
        for c in el.children:
            if c.tag != "property":
                continue
            name = c.attrib.get("name", "")
            if name == "array" and c.attrib.get("type") == "string":
                # OSP writes a primitive array (int[], double[][]) as one string child
                # <property name="array" type="string">{0,5,9}</property>
                return _compact_array(c.text)
            if name.startswith("[") and name.endswith("]"):
                try:
                    index = int(name[1:-1])
                except ValueError:
                    continue
                items[index] = _decode_property(source, c)
        if items or el.children:
            return items
        return _compact_array(el.text)
    if kind == "collection":
        return [_decode_property(source, c) for c in el.children if c.tag == "property"]
    return el.text


def _compact_array(text: str) -> dict[int, Any]:
    """OSP's compact array text ``{1,2,3}`` or ``{{1,2},{3,4}}`` as {index: value} (nested
    arrays as nested dicts); numbers as floats, anything else kept as text."""
    text = text.strip()
    pos = 0

    def value() -> Any:
        nonlocal pos
        if pos < len(text) and text[pos] == "{":
            pos += 1
            out: dict[int, Any] = {}
            while pos < len(text) and text[pos] != "}":
                if text[pos] in ", \t\r\n":
                    pos += 1
                    continue
                out[len(out)] = value()
            pos += 1
            return out
        end = pos
        while end < len(text) and text[end] not in ",}":
            end += 1
        cell, pos = text[pos:end].strip(), end
        try:
            return float(cell)
        except ValueError:
            return cell

    if not text.startswith("{"):
        return {}
    out = value()
    return out if isinstance(out, dict) else {}


def _decode_object(source: str, el: Element) -> OSPObject:
    props: dict[str, Any] = {}
    for c in el.children:
        if c.tag == "property" and "name" in c.attrib:
            props[c.attrib["name"]] = _decode_property(source, c)
    return OSPObject(el.attrib.get("class", ""), props, el.line)


# ---------------------------------------------------------------------------------------------
# The pieces of a project


@dataclass(frozen=True)
class FrameTransform:
    """Tracker's image <-> world transform for one frame (pixels, world units, radians)."""

    origin_x: float
    origin_y: float
    angle: float  # rad, world x axis counter-clockwise from the image x axis (as seen)
    scale_x: float  # pixels per world unit along the image x axis
    scale_y: float

    def image_to_world(self, px: Any, py: Any) -> tuple[np.ndarray, np.ndarray]:
        u = (np.asarray(px, dtype=float) - self.origin_x) / self.scale_x
        v = (self.origin_y - np.asarray(py, dtype=float)) / self.scale_y
        c, s = math.cos(self.angle), math.sin(self.angle)
        return c * u + s * v, -s * u + c * v

    def world_to_image(self, x: Any, y: Any) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        c, s = math.cos(self.angle), math.sin(self.angle)
        return self.origin_x + self.scale_x * (c * x - s * y), self.origin_y - self.scale_y * (s * x + c * y)


@dataclass(frozen=True)
class CoordinateSystem:
    """Per-frame transforms of a project's ``ImageCoordSystem``: ``key_frames`` (sorted) and the
    transform that starts at each; a frame uses the last key frame at or before it."""

    key_frames: tuple[int, ...]
    transforms: tuple[FrameTransform, ...]
    fixed_origin: bool
    fixed_angle: bool
    fixed_scale: bool

    def at(self, frame: int) -> FrameTransform:
        """The transform of ``frame`` (frames before the first key frame use frame 0's)."""
        i = max(0, int(np.searchsorted(self.key_frames, frame, side="right")) - 1)
        return self.transforms[i]

    def _apply(self, frames: Sequence[int], a: Any, b: Any, method: str) -> tuple[np.ndarray, np.ndarray]:
        """Apply each frame's own transform (``method`` of FrameTransform) to points (a, b)."""
        f = np.asarray(frames, dtype=int)
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        u, v = np.empty(f.shape), np.empty(f.shape)
        idx = np.clip(np.searchsorted(self.key_frames, f, side="right") - 1, 0, None)
        for k in np.unique(idx):
            sel = idx == k
            u[sel], v[sel] = getattr(self.transforms[int(k)], method)(a[sel], b[sel])
        return u, v

    def image_to_world(self, frames: Sequence[int], px: Any, py: Any) -> tuple[np.ndarray, np.ndarray]:
        """World (x, y) in project units of image points ``(px, py)`` seen on ``frames``."""
        return self._apply(frames, px, py, "image_to_world")

    def world_to_image(self, frames: Sequence[int], x: Any, y: Any) -> tuple[np.ndarray, np.ndarray]:
        """Image pixels of world points ``(x, y)`` (project units) on ``frames``."""
        return self._apply(frames, x, y, "world_to_image")


@dataclass(frozen=True)
class ClipTiming:
    """The video clip of a project: which frames are steps and when each frame was taken."""

    start_frame: int
    step_size: int
    step_count: int
    start_time: float  # s, time of the start frame
    frame_duration: float  # s (Tracker's delta_t)

    @property
    def frames(self) -> np.ndarray:
        """Frame numbers of the clip's steps."""
        return self.start_frame + self.step_size * np.arange(self.step_count)

    def includes(self, frame: Any) -> np.ndarray:
        f = np.asarray(frame)
        k = f - self.start_frame
        return (k >= 0) & (k % self.step_size == 0) & (k // self.step_size < self.step_count)

    def time(self, frame: Any) -> np.ndarray:
        """Time (s) of frames, as Tracker shows it."""
        return self.start_time + (np.asarray(frame, dtype=float) - self.start_frame) * self.frame_duration


@dataclass(frozen=True)
class PointTrack:
    """A point track's marks: frame numbers and image pixels (y down), sorted by frame."""

    name: str
    kind: str  # Tracker class, e.g. "PointMass"
    frames: np.ndarray
    image_x: np.ndarray
    image_y: np.ndarray
    #: Marks saved without a position (``NaN``: a step the autotracker created but could not
    #: place), left out of ``frames``.
    unplaced: tuple[int, ...] = ()


@dataclass(frozen=True)
class TapeTrack:
    """A tape measure or calibration stick: its ends in image pixels at its key frames
    (``ends[k] = (x1, y1, x2, y2)`` on ``frames[k]``) and the world lengths it was given."""

    name: str
    kind: str
    frames: np.ndarray
    ends: np.ndarray
    world_lengths: dict[int, float]
    fixed_position: bool
    read_only: bool
    stick_mode: bool


@dataclass(frozen=True)
class TrackerProject:
    """What a Tracker project says about a recording (see the module docstring)."""

    source: str
    version: str | None
    length_unit: str
    metres_per_unit: float
    coords: CoordinateSystem
    clip: ClipTiming
    tracks: tuple[PointTrack, ...]
    tapes: tuple[TapeTrack, ...]
    other_tracks: tuple[tuple[str, str], ...]  # (name, Tracker class) of tracks not read
    image_size: tuple[float, float] | None
    notes: tuple[str, ...] = ()

    @property
    def track_names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.tracks)

    def track(self, name: str | None = None) -> PointTrack:
        """The point track called ``name`` (any case); with no name, the only track with marks.
        Errors list the names there are."""
        have = ", ".join(repr(t.name) for t in self.tracks) or "none"
        if name is not None:
            match = [t for t in self.tracks if t.name == name] or [t for t in self.tracks if t.name.lower() == name.lower()]
            if not match:
                other = [kind for n, kind in self.other_tracks if n.lower() == name.lower()]
                other += [t.kind for t in self.tapes if t.name.lower() == name.lower()]
                what = (f"track {name!r} is a {other[0]} (not a point track marked on the video)"
                        if other else f"no point track {name!r}")
                raise TrackerProjectError(self.source, f"{what}; point tracks: {have}; pass one with --track NAME")
            return match[0]
        marked = [t for t in self.tracks if t.frames.size > 0]
        if len(marked) == 1:
            return marked[0]
        if not marked:
            others = ", ".join(f"{n!r} ({kind})" for n, kind in self.other_tracks if kind not in ("CoordAxes",))
            more = f"; other tracks: {others}" if others else ""
            raise TrackerProjectError(self.source, f"no point track with marks; point tracks: {have}{more}")
        names = ", ".join(repr(t.name) for t in marked)
        raise TrackerProjectError(self.source, f"{len(marked)} point tracks have marks: {names}; choose one with --track NAME")

    def world_positions(self, name: str | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(frames, t in s, x in m, y in m, y up) of a track's marks on the clip's steps, as in
        Tracker's data table converted to SI."""
        tr = self.track(name)
        keep = self.clip.includes(tr.frames)
        frames = tr.frames[keep]
        x, y = self.coords.image_to_world(frames, tr.image_x[keep], tr.image_y[keep])
        return frames, self.clip.time(frames), x * self.metres_per_unit, y * self.metres_per_unit


# ---------------------------------------------------------------------------------------------
# Reading


def _number(source: str, obj: OSPObject, name: str, default: float | None = None) -> float:
    value = obj.get(name, default)
    if value is None:
        raise TrackerProjectError(source, f"{obj.short_class} has no {name!r}", obj.line)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TrackerProjectError(source, f"{obj.short_class} {name!r} = {value!r} is not a number", obj.line)
    v = float(value)
    if not math.isfinite(v):
        raise TrackerProjectError(source, f"{obj.short_class} {name!r} = {v} is not a finite number", obj.line)
    return v


def _coords(source: str, obj: OSPObject | None) -> CoordinateSystem:
    if obj is None:  # no coordinate system saved: Tracker's default (origin at the top left, 1 px per unit)
        return CoordinateSystem((0,), (FrameTransform(0.0, 0.0, 0.0, 1.0, 1.0),), True, True, True)
    data = obj.get("framedata") or {}
    if not isinstance(data, dict):
        raise TrackerProjectError(source, "coords framedata is not an array", obj.line)
    entries: list[tuple[int, FrameTransform]] = []
    for n in sorted(data):
        fd = data[n]
        if not isinstance(fd, OSPObject):
            continue
        if not 0 <= n <= MAX_FRAME:
            raise TrackerProjectError(source, f"coords framedata [{n}]: frame number outside 0..{MAX_FRAME}", fd.line)
        t = FrameTransform(
            _number(source, fd, "xorigin"), _number(source, fd, "yorigin"),
            math.radians(_number(source, fd, "angle", 0.0)),
            _number(source, fd, "xscale", 1.0), _number(source, fd, "yscale", 1.0),
        )
        if t.scale_x == 0.0 or t.scale_y == 0.0:
            raise TrackerProjectError(source, f"coords framedata [{n}]: scale {t.scale_x:g}, {t.scale_y:g} px per unit cannot be inverted", fd.line)
        entries.append((n, t))
    if not entries:
        raise TrackerProjectError(source, "coords has no framedata", obj.line)
    fixed = (bool(obj.get("fixedorigin", True)), bool(obj.get("fixedangle", True)), bool(obj.get("fixedscale", True)))
    # Tracker loads the entries in frame order; a fixed quantity is set for all frames each time,
    # so the last saved value holds everywhere; a free one holds from its key frame on.
    last = entries[-1][1]
    frames = tuple(n for n, _ in entries)
    if entries[0][0] != 0:
        frames = (0,) + frames
        entries = [(0, entries[0][1])] + entries
    out = []
    for _, t in entries:
        ox, oy = (last.origin_x, last.origin_y) if fixed[0] else (t.origin_x, t.origin_y)
        an = last.angle if fixed[1] else t.angle
        sx, sy = (last.scale_x, last.scale_y) if fixed[2] else (t.scale_x, t.scale_y)
        out.append(FrameTransform(ox, oy, an, sx, sy))
    return CoordinateSystem(frames, tuple(out), *fixed)


def _clip(source: str, clip: OSPObject | None, control: OSPObject | None, notes: list[str]) -> ClipTiming:
    video = clip.get("video") if clip is not None else None
    video = video if isinstance(video, OSPObject) else None
    if control is not None and isinstance(control.get("delta_t"), (int, float)) and math.isfinite(float(control.get("delta_t"))):
        dt_ms = _number(source, control, "delta_t")
    elif video is not None and isinstance(video.get("delta_t"), (int, float)):
        # an image-sequence video saves its own frame duration; Tracker uses it when the clip
        # control has none
        dt_ms = _number(source, video, "delta_t")
        notes.append(f"frame duration {dt_ms:g} ms taken from the video (the clip control saves none)")
    else:
        raise TrackerProjectError(source, "no clipcontrol delta_t (the frame duration): the project does not say when its frames were taken")
    if not dt_ms > 0:
        raise TrackerProjectError(source, f"clipcontrol delta_t = {dt_ms:g} ms: the frame duration must be > 0", control.line)
    start, step, count, t0_ms = 0, 1, None, 0.0
    if clip is not None:
        start = int(_number(source, clip, "startframe", 0))
        step = int(_number(source, clip, "stepsize", 1))
        if clip.get("stepcount") is not None:
            count = int(_number(source, clip, "stepcount"))
        st = clip.get("starttime")
        if isinstance(st, (int, float)) and not isinstance(st, bool) and math.isfinite(float(st)):
            t0_ms = float(st)
    if step < 1:
        raise TrackerProjectError(source, f"videoclip stepsize = {step}: it must be >= 1")
    if not 0 <= start <= MAX_FRAME:
        raise TrackerProjectError(source, f"videoclip startframe = {start}: it must be in 0..{MAX_FRAME}")
    if count is None or count < 1:
        count = (MAX_FRAME - start) // step + 1
        notes.append("no clip step count saved: every frame from the start frame in steps of the step size is used")
    count = min(count, (MAX_FRAME - start) // step + 1)
    kind = video.short_class if video is not None else ""
    if kind and not kind.startswith(("Image", "Gif")):
        notes.append(f"frame times from the clip's frame duration ({dt_ms:.6g} ms, t = start time + (frame - start frame) "
                     "x duration), as Tracker shows them for a video of constant frame rate; Tracker times a video of "
                     "variable frame rate (many phones) by its own frame times, which the project does not hold")
    return ClipTiming(start, step, count, t0_ms / 1000.0, dt_ms / 1000.0)


def _point_track(source: str, obj: OSPObject) -> PointTrack:
    data = obj.get("framedata") or {}
    frames, xs, ys, unplaced = [], [], [], []
    if isinstance(data, dict):
        for n in sorted(data):
            fd = data[n]
            if not isinstance(fd, OSPObject) or fd.get("x") is None or fd.get("y") is None:
                continue
            if not 0 <= n <= MAX_FRAME:
                raise TrackerProjectError(source, f"track {obj.get('name')!r} framedata [{n}]: frame number outside 0..{MAX_FRAME}", fd.line)
            if any(isinstance(fd.get(k), float) and math.isnan(fd.get(k)) for k in ("x", "y")):
                unplaced.append(int(n))  # Java's NaN: a step without a position
                continue
            x, y = _number(source, fd, "x"), _number(source, fd, "y")
            frames.append(n)
            xs.append(x)
            ys.append(y)
    return PointTrack(str(obj.get("name") or obj.short_class), obj.short_class,
                      np.asarray(frames, dtype=int), np.asarray(xs, dtype=float), np.asarray(ys, dtype=float),
                      tuple(unplaced))


def _tape(source: str, obj: OSPObject) -> TapeTrack:
    data = obj.get("framedata") or {}
    frames, ends = [], []
    if isinstance(data, dict):
        for n in sorted(data):
            fd = data[n]
            if isinstance(fd, OSPObject) and fd.get("x1") is not None:
                frames.append(n)
                ends.append([_number(source, fd, k) for k in ("x1", "y1", "x2", "y2")])
    lengths: dict[int, float] = {}
    raw = obj.get("worldlengths") or {}
    if isinstance(raw, dict):
        for n, v in raw.items():
            if isinstance(v, OSPObject):  # a boxed Double
                v = v.get("value")
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(float(v)):
                lengths[int(n)] = float(v)
    return TapeTrack(
        str(obj.get("name") or obj.short_class), obj.short_class, np.asarray(frames, dtype=int),
        np.asarray(ends, dtype=float).reshape(-1, 4), lengths,
        bool(obj.get("fixedtape", True)), bool(obj.get("readonly", False)), bool(obj.get("stickmode", False)),
    )


def _iter_tracks(value: Any) -> Iterator[OSPObject]:
    if isinstance(value, list):
        for v in value:
            if isinstance(v, OSPObject):
                yield v


def _tabset_names(root: OSPObject) -> list[str]:
    tabs = root.get("tabs")
    names: list[str] = []
    for v in (tabs.values() if isinstance(tabs, dict) else tabs if isinstance(tabs, list) else []):
        if isinstance(v, str) and v.strip():
            names.append(v.strip())
    return names


def _reference_frame(
    source: str, coords: CoordinateSystem, name: str, tracks: list[PointTrack], other: list[tuple[str, str]],
    clip: ClipTiming, notes: list[str], unit: str = "m",
) -> CoordinateSystem:
    """The coordinate system of a Tracker reference frame: the project's own (saved as
    ``coords``) with its origin on each frame at the image position of the point track ``name``
    (saved as ``referenceframe``), as Tracker's ``ReferenceFrame.setOrigins`` places it: a frame
    without a mark keeps the last one before it, frames before the first mark take the first; no
    marks at all leave frame 0's origin. Angle and scale stay the project's."""
    origin = next((t for t in tracks if t.name == name), None)
    if origin is None:
        kind = next((k for n, k in other if n == name), None)
        if kind is None:
            notes.append(f"the project names a reference frame {name!r} but has no track of that name: "
                         "positions in its own coordinate system (as Tracker shows them then)")
            return coords
        raise TrackerProjectError(
            source, f"the project's data are in the reference frame of {name!r}, a {kind} whose positions the "
                    "project does not save; in Tracker set the reference frame back to the default and save again")
    # the transform changes where the origin track has a mark or the project's own system a key
    keys = np.unique(np.concatenate([[0], origin.frames, np.asarray(coords.key_frames)])).astype(int)

    def origin_at(frames: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if not origin.frames.size:
            return np.full(frames.size, coords.at(0).origin_x), np.full(frames.size, coords.at(0).origin_y)
        at = np.clip(np.searchsorted(origin.frames, frames, side="right") - 1, 0, None)  # the mark at or before
        return origin.image_x[at], origin.image_y[at]

    ox, oy = origin_at(keys)
    transforms = []
    for n, x, y in zip(keys, ox, oy):
        base = coords.at(int(n))
        transforms.append(FrameTransform(float(x), float(y), base.angle, base.scale_x, base.scale_y))
    # how far the origin moves in the project's own (fixed) coordinate system over the clip
    steps = clip.frames
    wx, wy = coords.image_to_world(steps, *origin_at(steps))
    moved = float(np.max(np.hypot(wx - wx[0], wy - wy[0]))) if steps.size else 0.0
    notes.append(
        f"positions in the reference frame of {name!r}, as Tracker shows them: its origin follows that track's "
        f"marks, {moved:.4g} {unit} from where it starts at most in the video's own coordinates (right for a camera "
        "that moved, with the origin on something at rest; an origin on a moving object makes the flight in it "
        "no free flight)")
    return CoordinateSystem(tuple(int(n) for n in keys), tuple(transforms), False, coords.fixed_angle, coords.fixed_scale)


def project_from_root(root: OSPObject, source: str, notes: list[str] | None = None) -> TrackerProject:
    """A :class:`TrackerProject` from the decoded root object of a ``.trk``."""
    if root.cls.endswith("TFrame"):
        # A tabset: Tracker's frame with the paths of the projects open in its tabs.
        names = _tabset_names(root)
        listed = ", ".join(repr(n) for n in names[:10]) or "no projects"
        raise TrackerProjectError(source, f"a Tracker tabset (several projects in tabs: {listed}), not one project; read one of its .trk files")
    if not root.cls.endswith("TrackerPanel"):
        raise TrackerProjectError(source, f"the XML's root object is {root.cls or 'unnamed'!r}, not a Tracker project ({_PANEL})")
    notes = [] if notes is None else notes
    unit = root.get("length_unit")
    if not unit:
        unit = "m"
        notes.append("the project names no length unit (saved before Tracker 5): lengths taken as metres")
    unit = str(unit).strip()
    if unit not in LENGTH_UNITS_M:
        raise TrackerProjectError(source, f"length unit {unit!r} is not known; known units: {', '.join(LENGTH_UNITS_M)}")
    coords_obj = root.get("coords")
    if coords_obj is not None and not (isinstance(coords_obj, OSPObject) and coords_obj.cls.endswith(_COORDS)):
        raise TrackerProjectError(source, "the project's coords is not an ImageCoordSystem")
    clip_obj = root.get("videoclip")
    control = root.get("clipcontrol")
    coords = _coords(source, coords_obj)
    clip = _clip(source, clip_obj if isinstance(clip_obj, OSPObject) else None,
                 control if isinstance(control, OSPObject) else None, notes)
    tracks, tapes, other = [], [], []
    for obj in _iter_tracks(root.get("tracks")):
        kind = obj.short_class
        if kind == "PointMass":
            tracks.append(_point_track(source, obj))
        elif kind == "TapeMeasure":
            tapes.append(_tape(source, obj))
        else:
            other.append((str(obj.get("name") or kind), kind))
    frame_name = root.get("referenceframe")
    if isinstance(frame_name, str) and frame_name.strip():
        coords = _reference_frame(source, coords, frame_name, tracks, other, clip, notes, unit)
    width, height = root.get("width"), root.get("height")
    size = (float(width), float(height)) if isinstance(width, (int, float)) and isinstance(height, (int, float)) else None
    version = root.get("semantic_version") or root.get("version")
    return TrackerProject(
        source=source, version=str(version) if version is not None else None, length_unit=unit,
        metres_per_unit=LENGTH_UNITS_M[unit], coords=coords, clip=clip, tracks=tuple(tracks),
        tapes=tuple(tapes), other_tracks=tuple(other), image_size=size, notes=tuple(notes),
    )


#: Characters XML 1.0 forbids; OSP's own line reader passes them through, so a project
#: description pasted from elsewhere can hold them.
_XML_ILLEGAL = {c: None for c in range(0x20) if c not in (0x09, 0x0A, 0x0D)}


def _declared_encoding(data: bytes) -> str | None:
    head = data[:200].lstrip(b"\xef\xbb\xbf \t\r\n")
    if not head.startswith(b"<?xml"):
        return None
    end = head.find(b"?>")
    decl = head[: end if end > 0 else len(head)].decode("ascii", "replace")
    for quote in ('"', "'"):
        key = "encoding=" + quote
        i = decl.find(key)
        if i >= 0:
            j = decl.find(quote, i + len(key))
            return decl[i + len(key):j].strip().lower() if j > 0 else None
    return None


def _readable_xml(data: bytes, notes: list[str]) -> bytes:
    """The bytes expat should parse. Tracker writes ``encoding="UTF-8"``, but projects saved by
    old versions on Windows (the platform's Windows-1252 writer) or edited by hand may hold bytes
    that are not UTF-8; Java's reader decodes them anyway, so they are read as Windows-1252 here
    (with a note). Control characters XML forbids are dropped the same way."""
    declared = _declared_encoding(data)
    if declared not in (None, "utf-8", "utf8"):
        return data  # another declared encoding (ISO-8859-1, ...): expat decodes it
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        text = data.decode("cp1252", errors="replace")
        notes.append(f"the project is not valid UTF-8 (first bad byte on line {line}): read as Windows-1252")
    cleaned = text.translate(_XML_ILLEGAL)
    if len(cleaned) != len(text):
        notes.append(f"{len(text) - len(cleaned)} control characters that XML does not allow were left out")
    return cleaned.encode("utf-8")


def _root(data: bytes, source: str, notes: list[str] | None = None) -> OSPObject:
    notes = [] if notes is None else notes
    try:
        el = parse_xml(_readable_xml(data, notes))
    except UnsafeXMLError as exc:
        raise TrackerProjectError(source, str(exc)) from None
    except ValueError as exc:
        raise TrackerProjectError(source, str(exc)) from None
    if el.tag != "object":
        tag = el.tag.rsplit("}", 1)[-1]
        if tag == "KinoveaVideoAnalysis":
            raise TrackerProjectError(source, "a Kinovea annotation file (.kva): export the trajectory from Kinovea as CSV "
                                              "(File > Export to spreadsheet, or the CSV of the Linear kinematics dialog) and read that")
        if tag == "Workbook":
            raise TrackerProjectError(source, "an Excel 2003 XML workbook (SpreadsheetML, as Kinovea's Excel export writes): "
                                              "save the sheet with the flight as CSV and read that")
        raise TrackerProjectError(source, f"XML whose root element is <{el.tag[:40]}>, not a Tracker project (<object class=\"{_PANEL}\">)")
    return _decode_object(source, el)


def _from_xml(data: bytes, source: str) -> TrackerProject:
    notes: list[str] = []
    root = _root(data, source, notes)
    return project_from_root(root, source, notes)


def parse_tracker_project(data: bytes, source: str = "<bytes>", track: str | None = None) -> TrackerProject:
    """A project from the bytes of a ``.trk`` (XML) or a ``.trz`` (zip holding one or more;
    ``track`` picks the project holding that point track when there are several)."""
    if data[:4] == b"PK\x03\x04":
        return _from_zip(io.BytesIO(data), source, track)
    if len(data) > MAX_PROJECT_BYTES:
        raise TrackerProjectError(source, f"project of {len(data)} bytes is larger than the limit of {MAX_PROJECT_BYTES} bytes")
    return _from_xml(data, source)


#: Most projects read from one archive (Tracker saves one per tab).
MAX_ARCHIVE_PROJECTS = 20


def _from_zip(fh: Any, source: str, track: str | None = None) -> TrackerProject:
    projects: list[TrackerProject] = []
    errors: list[TrackerProjectError] = []
    total = 0
    try:
        with zipfile.ZipFile(fh) as zf:
            infos = [i for i in zf.infolist() if i.filename.lower().endswith(".trk") and not i.is_dir()]
            if not infos:
                members = {i.filename for i in zf.infolist()}
                if "xl/workbook.xml" in members or "content.xml" in members and "mimetype" in members:
                    kind = "an Excel workbook (.xlsx)" if "xl/workbook.xml" in members else "an OpenDocument spreadsheet (.ods)"
                    raise TrackerProjectError(source, f"{kind}, not a table of text: save the sheet with the flight as CSV "
                                                      "(or export CSV from the tracking program) and read that")
                names = ", ".join(i.filename for i in zf.infolist()[:10]) or "nothing"
                raise TrackerProjectError(source, f"zip archive with no Tracker project (.trk) in it; it holds {names}")
            infos = sorted(infos, key=lambda i: (i.filename.count("/"), i.filename))[:MAX_ARCHIVE_PROJECTS]
            for info in infos:
                if info.file_size > MAX_PROJECT_BYTES or total + info.file_size > MAX_PROJECT_BYTES:
                    raise TrackerProjectError(source, f"{info.filename} unpacks to {info.file_size} bytes, more than the limit of {MAX_PROJECT_BYTES} bytes")
                with zf.open(info) as member:
                    data = member.read(MAX_PROJECT_BYTES + 1 - total)  # never trust the stated size alone
                total += len(data)
                if total > MAX_PROJECT_BYTES:
                    raise TrackerProjectError(source, f"{info.filename} unpacks to more than the limit of {MAX_PROJECT_BYTES} bytes")
                inner = f"{source}!{info.filename}"
                try:
                    projects.append(_from_xml(data, inner))
                except TrackerProjectError as exc:
                    # another member (a tabset's other tabs) may be the project: the first
                    # error is raised when none can be read
                    errors.append(exc)
    except zipfile.BadZipFile as exc:
        raise TrackerProjectError(source, f"not a readable zip archive: {exc}") from None
    except (RuntimeError, NotImplementedError, zipfile.LargeZipFile) as exc:  # encrypted or unsupported compression
        raise TrackerProjectError(source, f"cannot unpack the project: {exc}") from None
    readable = projects
    if not readable:
        raise errors[0]
    if len(readable) == 1:
        return readable[0]
    # Several projects (Tracker saves one per tab): the one holding the track asked for, else
    # the only one with marks.
    def names_of(p: TrackerProject) -> str:
        return p.source.rsplit("!", 1)[-1]
    if track is not None:
        having = [p for p in readable if any(t.name.lower() == track.lower() for t in p.tracks)]
        if len(having) == 1:
            return having[0]
        if not having:
            listed = "; ".join(f"{names_of(p)}: {', '.join(repr(n) for n in p.track_names) or 'none'}" for p in readable)
            raise TrackerProjectError(source, f"no point track {track!r} in the archive's {len(readable)} projects ({listed})")
        readable = having
    marked = [p for p in readable if any(t.frames.size for t in p.tracks)]
    if len(marked) == 1:
        return marked[0]
    listed = "; ".join(f"{names_of(p)}: {', '.join(repr(t.name) for t in p.tracks if t.frames.size) or 'no marks'}" for p in readable)
    raise TrackerProjectError(
        source, f"the archive holds {len(readable)} projects ({listed}); choose the track with --track NAME"
        + (" (the name is in more than one project: unpack the archive and read one .trk)" if track is not None else "")
    )


def read_tracker_project(path: str | os.PathLike[str], track: str | None = None) -> TrackerProject:
    """Read a Tracker project (``.trk`` or ``.trz``, recognised by content, not by name).

    Raises :class:`TrackerProjectError` (a ``ValueError``) naming the file and the problem, and
    ``OSError`` when the file cannot be opened.
    """
    source = os.fspath(path)
    try:
        with open(source, "rb") as fh:
            head = fh.read(4)
            fh.seek(0, os.SEEK_END)
            size = fh.tell()
            fh.seek(0)
            if head == b"PK\x03\x04":
                if size > MAX_ARCHIVE_BYTES:
                    raise TrackerProjectError(source, f"archive of {size} bytes is larger than the limit of {MAX_ARCHIVE_BYTES} bytes")
                return _from_zip(fh, source, track)
            data = fh.read(MAX_PROJECT_BYTES + 1)
    except OSError as exc:
        raise type(exc)(f"cannot read the Tracker project {source!r}: {exc.strerror or exc}") from None
    if len(data) > MAX_PROJECT_BYTES:
        raise TrackerProjectError(source, f"file is larger than the limit of {MAX_PROJECT_BYTES} bytes for a project")
    return _from_xml(data, source)


__all__ = [
    "ClipTiming",
    "CoordinateSystem",
    "FrameTransform",
    "LENGTH_UNITS_M",
    "PointTrack",
    "TapeTrack",
    "TrackerProject",
    "TrackerProjectError",
    "parse_tracker_project",
    "read_tracker_project",
]

