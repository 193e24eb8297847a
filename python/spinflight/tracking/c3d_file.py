"""C3D files (the motion-capture exchange format of Vicon, Qualisys, OptiTrack and others): the
3D points, read after the format's published description (c3d.org, "The C3D File Format User
Guide").

A C3D file is a sequence of 512-byte blocks:

- the header block: byte 0 the first parameter block, byte 1 the key 0x50, then 16-bit words:
  points, analog words per frame, first and last frame, the largest interpolation gap, the
  scale (a 32-bit float: below 0 the data are floats in the point units, else 16-bit integers
  times the scale), the first data block, analog samples per frame and the frame rate;
- the parameter section: 4 bytes (the key, the number of blocks and the processor type: 84
  Intel, 85 DEC, 86 MIPS), then groups (a negative id) and parameters (their group's id), each
  ``name length, id, name, offset to the next, ...``; a parameter holds its type (-1 text, 1
  byte, 2 int16, 4 float), its dimensions and its data. POINT holds USED, SCALE, RATE,
  DATA_START, FRAMES, LABELS (and LABELS2... past 255 points), UNITS and the screen axes
  X_SCREEN, Y_SCREEN (``+Z`` as Y_SCREEN: z up);
- the data: per frame, x, y, z and a fourth word per point (low byte the residual in units of the
  scale, high byte the cameras that saw it, -1 for a point not seen), then the analog samples.

The processor type says how numbers are stored: Intel (what Vicon Nexus, QTM and Motive write)
little-endian integers and IEEE floats; MIPS (SGI) big-endian integers and IEEE floats; DEC (VAX)
little-endian integers and VAX F floats (:func:`vax_f_to_float`).
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from typing import Any

import numpy as np

KEY = 0x50
BLOCK = 512
PROCESSORS = {84: "Intel", 85: "DEC", 86: "MIPS"}
#: Most points and frames read (a ball's track is a few thousand frames of a few markers).
MAX_POINTS = 65535
MAX_FRAMES = 10_000_000


class C3DError(ValueError):
    """A C3D file that cannot be read (the caller adds the file name)."""


@dataclass(frozen=True)
class C3DPoints:
    """The 3D points of a C3D file: ``xyz[frame, point]`` in ``units``, ``residual`` (-1 where
    the point was not seen), ``cameras`` (how many cameras saw it), frame numbers and rate."""

    labels: tuple[str, ...]
    rate: float  # frames/s
    first_frame: int
    units: str
    xyz: np.ndarray  # (frames, points, 3)
    residual: np.ndarray  # (frames, points), in units; -1 = not seen
    cameras: np.ndarray  # (frames, points)
    x_screen: str | None
    y_screen: str | None
    is_float: bool
    processor: str = "Intel"  # how the file stores numbers: Intel, DEC or MIPS

    @property
    def frames(self) -> np.ndarray:
        return self.first_frame + np.arange(self.xyz.shape[0])


def is_c3d(head: bytes) -> bool:
    """Whether bytes start like a C3D file (the key 0x50 in the second byte)."""
    return len(head) >= BLOCK and head[1] == KEY and 1 <= head[0] <= 64


def vax_f_to_float(words: np.ndarray) -> np.ndarray:
    """VAX F floats (DEC C3D files) as numbers, from their 32 bits read as little-endian unsigned
    integers. The longword holds, from bit 0: 7 high fraction bits, 8 exponent bits (excess 128),
    the sign, then 16 low fraction bits; the value is (-1)^s x 0.1f (binary, hidden leading 1)
    x 2^(e - 128). An exponent of 0 is zero (with the sign set: VAX's reserved operand, NaN)."""
    w = np.asarray(words, dtype=np.uint64)
    sign = (w >> np.uint64(15)) & np.uint64(1)
    exponent = ((w >> np.uint64(7)) & np.uint64(0xFF)).astype(np.int64)
    fraction = ((w & np.uint64(0x7F)) << np.uint64(16)) | (w >> np.uint64(16))
    mantissa = (fraction | np.uint64(1 << 23)).astype(np.float64)  # 0.1f x 2^24
    value = np.ldexp(mantissa, exponent - 128 - 24) * np.where(sign == 1, -1.0, 1.0)
    return np.where(exponent == 0, np.where(sign == 1, np.nan, 0.0), value)


@dataclass(frozen=True)
class _Order:
    """How a file stores numbers: the struct byte order and how its 32-bit floats read."""

    char: str  # "<" or ">"
    dec: bool  # VAX F floats

    def floats(self, raw: bytes | np.ndarray) -> np.ndarray:
        if self.dec:
            return vax_f_to_float(np.frombuffer(raw, dtype="<u4"))
        return np.frombuffer(raw, dtype=self.char + "f4").astype(float)

    def float_at(self, data: bytes, pos: int) -> float:
        return float(self.floats(data[pos:pos + 4])[0])


def _order(data: bytes, start: int) -> tuple[_Order, str]:
    """The number storage the parameter section's processor byte states (84 Intel, 85 DEC, 86 MIPS)."""
    if start + 4 > len(data):
        raise C3DError(f"the parameter section (block {start // BLOCK + 1}) lies beyond the end of the file")
    processor = data[start + 3]
    if processor not in PROCESSORS:
        raise C3DError(f"processor type {processor}: not one of 84 (Intel), 85 (DEC), 86 (MIPS); the file is damaged")
    return _Order(">" if processor == 86 else "<", processor == 85), PROCESSORS[processor]


def _parameters(data: bytes, start: int, order: _Order) -> dict[str, dict[str, tuple[int, tuple[int, ...], bytes]]]:
    """{group: {parameter: (type, dimensions, data bytes)}} of the parameter section."""
    n_blocks = data[start + 2]
    end = min(len(data), start + max(int(n_blocks), 1) * BLOCK)
    groups: dict[int, str] = {}
    params: list[tuple[int, str, tuple[int, tuple[int, ...], bytes]]] = []
    pos = start + 4
    while pos + 2 <= end:
        nchars, gid = struct.unpack_from("<bb", data, pos)
        if nchars == 0:
            break
        n = abs(nchars)
        name = data[pos + 2: pos + 2 + n].decode("latin-1").strip().upper()
        at = pos + 2 + n
        if at + 2 > end:
            break
        (offset,) = struct.unpack_from(order.char + "h", data, at)
        body = at + 2
        if gid < 0:
            groups[-gid] = name
        elif gid > 0:
            if body + 2 > end:
                break
            kind, ndim = struct.unpack_from("<bB", data, body)
            dims = tuple(data[body + 2: body + 2 + ndim])
            size = abs(kind) * int(np.prod(dims)) if ndim else abs(kind)
            first = body + 2 + ndim
            if kind not in (-1, 1, 2, 4) or first + size > end:
                raise C3DError(f"parameter {name!r} (group {gid}) is damaged: type {kind}, dimensions {dims}")
            params.append((gid, name, (kind, dims, data[first:first + size])))
        if offset <= 0:
            break
        pos = at + offset
    out: dict[str, dict[str, tuple[int, tuple[int, ...], bytes]]] = {}
    for gid, name, value in params:
        out.setdefault(groups.get(gid, f"GROUP{gid}"), {})[name] = value
    return out


def _value(p: tuple[int, tuple[int, ...], bytes] | None, order: _Order = _Order("<", False)) -> Any:
    """A parameter's value: text (or a list of texts for a 2-D char array), a number, or a list."""
    if p is None:
        return None
    kind, dims, raw = p
    if kind == -1:
        text = raw.decode("latin-1")
        if len(dims) >= 2 and dims[0] > 0:
            return [text[i:i + dims[0]].strip() for i in range(0, len(text), dims[0])]
        return text.strip()
    if kind == 4:
        values = [float(v) for v in order.floats(raw[: len(raw) // 4 * 4])]
    else:
        fmt = {1: "b", 2: "h"}[kind]
        values = list(struct.unpack(order.char + fmt * (len(raw) // abs(kind)), raw))
    return values[0] if not dims or (len(values) == 1) else values


def _text(value: Any) -> str | None:
    """A text parameter as one string (the first of a text array), None when it is not text."""
    if isinstance(value, list):
        value = next((v for v in value if isinstance(v, str) and v), None)
    return value.strip() or None if isinstance(value, str) else None


def read_c3d(data: bytes) -> C3DPoints:
    """The points of the C3D file held in ``data`` (raises :class:`C3DError`)."""
    if not is_c3d(data):
        raise C3DError("not a C3D file (no key 0x50 in the header block)")
    param_block = data[0]
    order, processor = _order(data, (param_block - 1) * BLOCK)
    params = _parameters(data, (param_block - 1) * BLOCK, order)
    point = params.get("POINT", {})
    c = order.char
    n_points, analog_words, first, last, _gap = struct.unpack_from(c + "hhHHh", data, 2)
    data_block, _analog_per_frame = struct.unpack_from(c + "hh", data, 16)
    scale, rate = order.float_at(data, 12), order.float_at(data, 20)
    used = _value(point.get("USED"), order)
    if isinstance(used, int):
        n_points = used & 0xFFFF
    scale_p = _value(point.get("SCALE"), order)
    if isinstance(scale_p, float) and scale_p != 0.0:
        scale = scale_p
    rate_p = _value(point.get("RATE"), order)
    if isinstance(rate_p, float) and rate_p > 0:
        rate = rate_p
    start_p = _value(point.get("DATA_START"), order)
    if isinstance(start_p, int) and start_p > 0:
        data_block = start_p
    if not (0 < n_points <= MAX_POINTS):
        raise C3DError(f"{n_points} 3D points: the file holds no point data")
    if not (math.isfinite(rate) and 0 < rate <= 1e7):
        raise C3DError(f"frame rate {rate:g}: not a rate (> 0 and <= 1e7 frames per second)")
    if not (math.isfinite(scale) and scale != 0.0):
        raise C3DError(f"point scale {scale:g}: must be a finite number other than 0")
    n_frames = last - first + 1
    if not (0 < n_frames <= MAX_FRAMES):
        raise C3DError(f"frames {first}..{last}: no frames to read")
    is_float = scale < 0
    word = 4 if is_float else 2
    per_frame = (4 * n_points + max(analog_words, 0)) * word
    offset = (data_block - 1) * BLOCK
    if data_block < 2 or offset >= len(data):
        raise C3DError(f"the point data (block {data_block}) lie beyond the end of the file")
    available = (len(data) - offset) // per_frame
    if available < n_frames:
        raise C3DError(f"the file ends after {available} of its {n_frames} frames (truncated?)")
    frames = np.frombuffer(data, dtype=np.uint8, count=n_frames * per_frame, offset=offset).reshape(n_frames, per_frame)
    pts = frames[:, : 4 * n_points * word].copy()
    if is_float:
        with np.errstate(invalid="ignore", over="ignore"):  # damaged words: NaN, inf, huge
            values = order.floats(pts.tobytes()).reshape(n_frames, n_points, 4)
            xyz = values[:, :, :3]
            last = values[:, :, 3]
            fourth = np.where(np.isfinite(last) & (np.abs(last) < 2**31), last, -1.0).astype(np.int64)
    else:
        values = pts.view(c + "i2").reshape(n_frames, n_points, 4).astype(np.int64)
        xyz = values[:, :, :3] * scale
        fourth = values[:, :, 3]
    unseen = (fourth < 0) | ~np.all(np.isfinite(xyz), axis=2)
    residual = np.where(unseen, -1.0, (fourth & 0xFF) * abs(scale))
    mask = ((fourth & 0x7F00) >> 8).astype(np.uint8)
    cameras = np.where(unseen, 0, np.unpackbits(mask[..., None], axis=-1).sum(axis=-1))
    labels: list[str] = []
    for key in ["LABELS"] + [f"LABELS{k}" for k in range(2, 260)]:
        more = _value(point.get(key), order)
        if more is None:
            break
        labels += [str(m) for m in more] if isinstance(more, list) else [str(more)]
    labels = labels[:n_points] + [f"point {k + 1}" for k in range(len(labels), n_points)]
    return C3DPoints(
        labels=tuple(labels), rate=float(rate), first_frame=int(first),
        units=_text(_value(point.get("UNITS"))) or "mm",
        xyz=np.asarray(xyz, dtype=float), residual=residual, cameras=np.asarray(cameras, dtype=int),
        x_screen=_text(_value(point.get("X_SCREEN"))), y_screen=_text(_value(point.get("Y_SCREEN"))),
        is_float=is_float, processor=processor,
    )


__all__ = ["C3DError", "C3DPoints", "is_c3d", "read_c3d", "vax_f_to_float"]
