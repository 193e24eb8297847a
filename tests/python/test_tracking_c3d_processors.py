"""C3D files in the other two number formats the format defines: MIPS (SGI: big-endian integers
and IEEE floats) and DEC (VAX: little-endian integers, VAX F floats). The files are the `c3d`
package's Intel files of test_tracking_c3d turned into MIPS or DEC here, field by field
(header words and floats, parameter offsets and values, point data), with a VAX F encoder
written from the format's definition and checked on hand-computed bit patterns; the `c3d`
package's own reader (an independent implementation of both formats) reads the turned MIPS files
back to the same points, and its VAX decoder the turned DEC floats, before the spinflight reader
is tried on them."""

from __future__ import annotations

import io
import math
import struct
import warnings

import numpy as np
import pytest

import c3d
from spinflight.tracking import read_flight
from spinflight.tracking.c3d_file import vax_f_to_float
from test_tracking_c3d import KEEP, _c3d_bytes
from test_tracking_mocap import P, RATE

BLOCK = 512


def _vax_f(value: float) -> bytes:
    """A number as a VAX F float (4 bytes as a DEC machine stores them): sign, 8-bit exponent
    excess 128 and a 23-bit fraction after a hidden 1, value = 0.1f x 2^(e-128), the word
    holding sign/exponent/high fraction first, both words little-endian."""
    if value == 0.0:
        return b"\0\0\0\0"
    m, e = math.frexp(abs(value))  # abs(value) = m 2^e, 0.5 <= m < 1: exactly VAX's 0.1f
    mant = int(round(m * (1 << 24)))
    if mant == 1 << 24:  # rounded up to the next power of two
        mant, e = 1 << 23, e + 1
    exponent = e + 128
    assert 0 < exponent < 256, value
    fraction = mant - (1 << 23)
    high = (1 << 15 if value < 0 else 0) | exponent << 7 | fraction >> 16
    return struct.pack("<HH", high, fraction & 0xFFFF)


def test_vax_f_encoder_and_decoder_on_hand_computed_patterns():
    # 1.0 = 0.1b x 2^1: exponent 129, fraction 0 -> word 0x4080: bytes 80 40 00 00
    assert _vax_f(1.0) == bytes([0x80, 0x40, 0, 0])
    # -2.5 = -0.101b x 2^2: sign, exponent 130, fraction .01b (bit 21) -> 0xC120, 0x0000
    assert _vax_f(-2.5) == bytes([0x20, 0xC1, 0, 0])
    # 0.1 = 0.110011001100...b x 2^-3: exponent 125, fraction 0x4CCCCD -> 0x3ECC, 0xCCCD
    assert _vax_f(0.1) == bytes([0xCC, 0x3E, 0xCD, 0xCC])
    words = np.frombuffer(b"".join(_vax_f(v) for v in (1.0, -2.5, 0.1, 1234.5, -1e-20)) + b"\0\0\0\0"
                          + bytes([0, 0x80, 0, 0]), dtype="<u4")
    out = vax_f_to_float(words)
    np.testing.assert_allclose(out[:5], [1.0, -2.5, 0.1, 1234.5, -1e-20], rtol=6e-8)
    assert out[5] == 0.0 and math.isnan(out[6])  # zero, and the reserved operand (sign set, exponent 0)


def _convert(intel: bytes, processor: int) -> bytes:
    """The Intel file written in MIPS (86) or DEC (85) numbers."""
    mips = processor == 86

    def i16(b: bytes) -> bytes:
        return b[::-1] if mips else b

    def f32(b: bytes) -> bytes:
        (v,) = struct.unpack("<f", b)
        return struct.pack(">f", v) if mips else _vax_f(v)

    out = bytearray(intel)
    for pos in (2, 4, 6, 8, 10, 16, 18):  # header words
        out[pos:pos + 2] = i16(intel[pos:pos + 2])
    for pos in (12, 20):  # header floats: scale, rate
        out[pos:pos + 4] = f32(intel[pos:pos + 4])
    start = (intel[0] - 1) * BLOCK
    out[start + 3] = processor
    pos = start + 4
    while True:
        nchars, gid = struct.unpack_from("<bb", intel, pos)
        if nchars == 0:
            break
        at = pos + 2 + abs(nchars)
        (offset,) = struct.unpack_from("<h", intel, at)
        out[at:at + 2] = i16(intel[at:at + 2])
        if gid > 0:
            kind, ndim = struct.unpack_from("<bB", intel, at + 2)
            dims = intel[at + 4: at + 4 + ndim]
            first = at + 4 + ndim
            count = int(np.prod(list(dims))) if ndim else 1
            for k in range(count):
                q = first + k * abs(kind)
                if kind == 2:
                    out[q:q + 2] = i16(intel[q:q + 2])
                elif kind == 4:
                    out[q:q + 4] = f32(intel[q:q + 4])
        if offset <= 0:
            break
        pos = at + offset
    (n_points,) = struct.unpack_from("<h", intel, 2)
    (first_frame, last_frame) = struct.unpack_from("<HH", intel, 6)
    (scale,) = struct.unpack_from("<f", intel, 12)
    (block,) = struct.unpack_from("<h", intel, 16)
    word = 4 if scale < 0 else 2
    begin = (block - 1) * BLOCK
    for q in range(begin, begin + (last_frame - first_frame + 1) * n_points * 4 * word, word):
        out[q:q + word] = f32(intel[q:q + 4]) if word == 4 else i16(intel[q:q + 2])
    return bytes(out)


def _points_by_c3d_package(data: bytes) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = c3d.Reader(io.BytesIO(data))
        return np.array([pts for _, pts, _ in r.read_frames()])


@pytest.mark.parametrize("processor, name", [(86, "MIPS"), (85, "DEC")])
@pytest.mark.parametrize("scale", [-1.0, 0.25])
def test_mips_and_dec_c3d_read_as_their_intel_original(tmp_path, processor, name, scale):
    intel = _c3d_bytes(P * 1000.0, scale=scale)
    other = _convert(intel, processor)
    assert other != intel
    if processor == 86:
        # the c3d package (an independent reader of all three formats) sees the same points
        a, b = _points_by_c3d_package(intel), _points_by_c3d_package(other)
        np.testing.assert_allclose(b[:, :, :3], a[:, :, :3], rtol=1e-7, atol=1e-9)
    elif scale < 0:
        # its DEC reader takes a VAX zero for -1.7e38 (its own comment: exponent 0 is not handled)
        # and so refuses the file's ANALOG:RATE of 0; its decoder still checks the encoder here
        # on every nonzero float of the point data
        begin = (struct.unpack_from("<h", intel, 16)[0] - 1) * BLOCK
        size = (len(intel) - begin) // 4 * 4
        mine = np.frombuffer(intel[begin:begin + size], dtype="<f4")
        theirs = c3d.c3d.DEC_to_IEEE_BYTES(other[begin:begin + size])
        nonzero = mine != 0
        assert np.count_nonzero(nonzero) > 500
        np.testing.assert_array_equal(theirs[nonzero], mine[nonzero])
    (tmp_path / "intel.c3d").write_bytes(intel)
    (tmp_path / "other.c3d").write_bytes(other)
    f0 = read_flight(tmp_path / "intel.c3d", object="Ball")
    f1 = read_flight(tmp_path / "other.c3d", object="Ball")
    np.testing.assert_allclose(f1.t, (11 + KEEP) / RATE, rtol=0, atol=1e-12)
    # float32 of mm: VAX F and IEEE singles carry the same 24-bit mantissa
    np.testing.assert_allclose(np.c_[f1.x, f1.y, f1.z], np.c_[f0.x, f0.y, f0.z], rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.c_[f1.x, f1.y, f1.z], P[KEEP], rtol=0, atol=3e-7 if scale < 0 else 2.5e-4 + 1e-9)
    np.testing.assert_array_equal(f1.quality_column("residual").values, f0.quality_column("residual").values)
    assert any(f"{name} number format" in n for n in f1.notes)
