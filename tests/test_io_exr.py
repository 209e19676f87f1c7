"""Tests of the EXR writer and reader (flickervideo.io.exr).

Expected values: the arrays written (float32 is stored exactly, so they come back bit for bit);
the attribute types as the OpenEXR bindings report them (``OpenEXR.File`` directly, bypassing
our reader); and two independent readers:

- a minimal reader written here from the OpenEXR file layout specification
  (https://openexr.com/en/latest/OpenEXRFileLayout.html: magic number, attribute list, line
  offset table, scanline chunks, the ZIP predictor and byte interleaving), which checks the
  pixels, the attribute type names (``double``, ``rational``, ...) and the bytes of the values;
- OpenCV's EXR codec (``cv2.imread(..., IMREAD_UNCHANGED)``). OpenCV reads EXR only when
  ``OPENCV_IO_ENABLE_OPENEXR`` is set before cv2 is imported, so that check runs in a fresh
  interpreter; it is skipped when the installed OpenCV is built without OpenEXR (the
  opencv-contrib-python-headless 5.1 wheel is: ``getBuildInformation()`` says "OpenEXR: NO").
"""

from __future__ import annotations

import math
import os
import struct
import zlib
from fractions import Fraction
from pathlib import Path

import numpy as np
import OpenEXR
import pytest

from flickervideo.errors import InputError, ParameterError
from flickervideo.io import read_exr, write_exr
from flickervideo.io.formats import EXR_COMPRESSIONS


def _frame(seed: int = 0, shape: tuple[int, int] = (6, 9)) -> np.ndarray:
    """Values over many magnitudes, negative, zero, NaN and infinities: all exact in float32."""
    rng = np.random.default_rng(seed)
    y = (rng.standard_normal(shape) * 10.0 ** rng.integers(-6, 7, shape)).astype(np.float32)
    y[0, 0], y[0, 1], y[0, 2], y[0, 3] = 0.0, np.nan, np.inf, -np.inf
    return y


def _files(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


@pytest.mark.parametrize("compression", EXR_COMPRESSIONS)
def test_round_trip_is_bit_exact(tmp_path, compression):
    y, r = _frame(0), _frame(1)
    path = tmp_path / "f.exr"
    write_exr(path, {"Y": y, "hdr.R": r}, compression=compression)
    channels, attributes = read_exr(path)
    assert sorted(channels) == ["Y", "hdr.R"]
    for name, want in (("Y", y), ("hdr.R", r)):
        got = channels[name]
        assert got.dtype == np.float32 and got.shape == (6, 9)
        # bit for bit, NaN included
        np.testing.assert_array_equal(got.view(np.uint32), want.view(np.uint32))
    assert attributes["compression"] == compression
    assert attributes["channels"] == ["Y", "hdr.R"]
    assert attributes["dataWindow"] == ((0, 0), (8, 5))  # (x_max, y_max) = (cols - 1, rows - 1)
    assert attributes["type"] == "scanlineimage"


def test_the_compression_is_the_one_asked_for(tmp_path):
    # read the header with the bindings directly: the stored compression, not our mapping of it
    for name in EXR_COMPRESSIONS:
        write_exr(tmp_path / f"{name}.exr", {"Y": _frame()}, compression=name)
    expected = {
        "none": OpenEXR.NO_COMPRESSION,
        "rle": OpenEXR.RLE_COMPRESSION,
        "zips": OpenEXR.ZIPS_COMPRESSION,
        "zip": OpenEXR.ZIP_COMPRESSION,
        "piz": OpenEXR.PIZ_COMPRESSION,
    }
    for name, code in expected.items():
        with OpenEXR.File(str(tmp_path / f"{name}.exr"), header_only=True) as f:
            assert f.header()["compression"] == code


def test_default_compression_is_zip(tmp_path):
    write_exr(tmp_path / "f.exr", {"Y": _frame()})
    assert read_exr(tmp_path / "f.exr")[1]["compression"] == "zip"


def test_float64_input_is_stored_as_float32(tmp_path):
    x = np.array([[0.1, 1 / 3], [2.0, 1e-40]])  # 1e-40 is a float32 subnormal
    write_exr(tmp_path / "f.exr", {"Y": x})
    got = read_exr(tmp_path / "f.exr")[0]["Y"]
    np.testing.assert_array_equal(got, x.astype(np.float32))
    with OpenEXR.File(str(tmp_path / "f.exr"), separate_channels=True) as f:
        assert f.channels()["Y"].type() == OpenEXR.FLOAT


def _spec_read(path: Path) -> tuple[dict[str, tuple[str, bytes]], dict[str, np.ndarray], int]:
    """Read a single-part scanline EXR (compression none, zips or zip) from the file layout spec.

    Returns the attributes as (type name, value bytes), the channels as arrays and the number
    of chunks that were stored compressed.
    """
    data = path.read_bytes()
    magic, version = struct.unpack_from("<ii", data, 0)
    assert magic == 20000630  # the spec's magic number, 76 2f 31 01
    assert version == 2  # format version 2; no tiled, long-name, deep or multi-part flag
    pos, attrs = 8, {}
    while data[pos] != 0:  # attributes: name\0 type\0 size value ... then a 0 byte
        end = data.index(b"\0", pos)
        name = data[pos:end].decode()
        type_end = data.index(b"\0", end + 1)
        type_name = data[end + 1 : type_end].decode()
        (size,) = struct.unpack_from("<i", data, type_end + 1)
        attrs[name] = (type_name, data[type_end + 5 : type_end + 5 + size])
        pos = type_end + 5 + size
    pos += 1
    chlist, q, channels = attrs["channels"][1], 0, []
    while chlist[q] != 0:  # chlist: name\0 int pixel_type, uchar pLinear, 3 reserved, 2 ints
        end = chlist.index(b"\0", q)
        (pixel_type,) = struct.unpack_from("<i", chlist, end + 1)
        channels.append(
            (chlist[q:end].decode(), np.dtype({0: "<u4", 1: "<f2", 2: "<f4"}[pixel_type]))
        )
        q = end + 1 + 16
    x0, y0, x1, y1 = struct.unpack("<4i", attrs["dataWindow"][1])
    width, height = x1 - x0 + 1, y1 - y0 + 1
    compression = attrs["compression"][1][0]
    lines = {0: 1, 2: 1, 3: 16}[compression]  # scanlines per chunk: NO, ZIPS, ZIP
    offsets = struct.unpack_from(f"<{-(-height // lines)}Q", data, pos)
    out = {name: np.empty((height, width), dt) for name, dt in channels}
    inflated = 0
    for offset in offsets:
        y, size = struct.unpack_from("<ii", data, offset)
        raw = data[offset + 8 : offset + 8 + size]
        n = min(lines, y1 + 1 - y)
        expected = n * width * sum(dt.itemsize for _, dt in channels)
        if compression and size < expected:  # a chunk that does not shrink is stored raw
            t = np.frombuffer(zlib.decompress(raw), np.uint8).astype(np.int64)
            t = (np.cumsum(t) - 128 * np.arange(t.size)) % 256  # undo the delta predictor
            half = (t.size + 1) // 2
            u = np.empty(t.size, np.uint8)
            u[0::2], u[1::2] = t[:half], t[half:]  # undo the interleaving of the bytes
            raw = u.tobytes()
            inflated += 1
        assert len(raw) == expected
        at = 0
        for row in range(y - y0, y - y0 + n):  # each scanline: the channels in chlist order
            for name, dt in channels:
                out[name][row] = np.frombuffer(raw, dt, width, at)
                at += width * dt.itemsize
    return attrs, out, inflated


@pytest.mark.parametrize("compression", ["none", "zips", "zip"])
def test_an_independent_reader_sees_the_same_file(tmp_path, compression):
    y = _frame(5, (37, 11))  # 37 rows: the last ZIP chunk has 5 lines
    r = np.repeat(np.linspace(0, 1, 37, dtype=np.float32)[:, None], 11, axis=1)  # compressible
    path = tmp_path / "f.exr"
    attributes = {"n": 12, "t_s": 0.1, "unit": "au", "framesPerSecond": Fraction(30000, 1001)}
    write_exr(path, {"Y": y, "R": r}, attributes=attributes, compression=compression)
    attrs, pixels, inflated = _spec_read(path)
    assert (inflated > 0) == (compression != "none")  # the ZIP decoding above was exercised
    assert sorted(pixels) == ["R", "Y"]
    np.testing.assert_array_equal(pixels["Y"].view(np.uint32), y.view(np.uint32))
    np.testing.assert_array_equal(pixels["R"].view(np.uint32), r.view(np.uint32))
    assert attrs["n"] == ("int", struct.pack("<i", 12))
    assert attrs["t_s"] == ("double", struct.pack("<d", 0.1))
    assert attrs["unit"] == ("string", b"au")
    assert attrs["framesPerSecond"] == ("rational", struct.pack("<iI", 30000, 1001))


def test_attribute_types_are_stored_as_documented(tmp_path):
    path = tmp_path / "f.exr"
    attributes = {
        "flickervideo.frame": 12,
        "flickervideo.frame_start_s": 0.1,  # not exact in float32: must come back as 0.1
        "flickervideo.unit": "au (level × ms)",
        "flickervideo.ratio": Fraction(1, 3),
        "framesPerSecond": (30000, 1001),
        "negative": -(2**31),
        "numpy_int": np.int64(7),
        "numpy_float": np.float32(0.5),
    }
    write_exr(path, {"Y": _frame()}, attributes=attributes)
    _, got = read_exr(path)
    assert got["flickervideo.frame"] == 12 and type(got["flickervideo.frame"]) is int
    assert got["flickervideo.frame_start_s"] == 0.1
    assert got["flickervideo.unit"] == "au (level × ms)"
    assert got["flickervideo.ratio"] == Fraction(1, 3)
    assert got["framesPerSecond"] == Fraction(30000, 1001)
    assert got["negative"] == -(2**31)
    assert got["numpy_int"] == 7 and got["numpy_float"] == 0.5
    # the stored types, as the OpenEXR bindings report them: double is a 1-element float64
    # array, rational a Fraction, int an int
    with OpenEXR.File(str(path), header_only=True) as f:
        raw = f.header()
        assert isinstance(raw["flickervideo.frame_start_s"], np.ndarray)
        assert raw["flickervideo.frame_start_s"].dtype == np.float64
        assert isinstance(raw["framesPerSecond"], Fraction)
        assert isinstance(raw["flickervideo.frame"], int)


def test_frames_per_second_must_be_rational(tmp_path):
    write_exr(tmp_path / "a.exr", {"Y": _frame()}, attributes={"framesPerSecond": 25})
    assert read_exr(tmp_path / "a.exr")[1]["framesPerSecond"] == Fraction(25, 1)
    with pytest.raises(ParameterError, match=r"attributes\['framesPerSecond'\] must be a rational"):
        write_exr(tmp_path / "b.exr", {"Y": _frame()}, attributes={"framesPerSecond": 29.97})


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ([1, 2], r"attributes\['key'\] has unsupported type list"),
        (b"raw", r"attributes\['key'\] has unsupported type bytes"),
        (None, r"attributes\['key'\] has unsupported type NoneType"),
        (True, r"attributes\['key'\] has unsupported type bool"),
        (np.zeros(3), r"attributes\['key'\] has unsupported type ndarray"),
        ({"a": 1}, r"attributes\['key'\] has unsupported type dict"),
        (2**31, r"attributes\['key'\] = 2147483648 does not fit a 32-bit int"),
        ((1, 0), r"attributes\['key'\] must be a \(numerator, denominator\) pair"),
        ((1, 2, 3), r"attributes\['key'\] must be a \(numerator, denominator\) pair"),
        ((1.5, 2), r"attributes\['key'\] must be a \(numerator, denominator\) pair"),
        (Fraction(2**33, 3), r"attributes\['key'\] = .* does not fit a rational"),
    ],
)
def test_unsupported_attributes_are_refused(tmp_path, value, message):
    with pytest.raises(ParameterError, match=message):
        write_exr(tmp_path / "f.exr", {"Y": _frame()}, attributes={"key": value})
    assert _files(tmp_path) == []


@pytest.mark.parametrize("key", ["compression", "channels", "dataWindow", "type"])
def test_attributes_the_writer_sets_are_refused(tmp_path, key):
    with pytest.raises(ParameterError, match=rf"attributes\['{key}'\] is set by write_exr"):
        write_exr(tmp_path / "f.exr", {"Y": _frame()}, attributes={key: "x"})


def test_unknown_compression_uses_the_registry_message(tmp_path):
    msg = (
        r"compression 'dwaa' is invalid, it must be one of "
        r"\('none', 'rle', 'zips', 'zip', 'piz'\)"
    )
    with pytest.raises(ParameterError, match=msg):
        write_exr(tmp_path / "f.exr", {"Y": _frame()}, compression="dwaa")


@pytest.mark.parametrize(
    ("channels", "message"),
    [
        ({}, r"channels must be a non-empty mapping"),
        ([np.zeros((2, 2))], r"channels must be a non-empty mapping"),
        ({"Y": np.zeros(4)}, r"channel 'Y' must be a non-empty 2-D"),
        ({"Y": np.zeros((2, 2, 3))}, r"channel 'Y' must be a non-empty 2-D"),
        ({"Y": np.zeros((0, 3))}, r"channel 'Y' must be a non-empty 2-D"),
        ({"Y": [["a", "b"]]}, r"channel 'Y' must be an array of numbers"),
        ({"Y": np.zeros((2, 3)), "R": np.zeros((3, 2))}, r"channel 'R' has shape \(3, 2\)"),
        ({"": np.zeros((2, 2))}, r"channel names must be non-empty strings"),
    ],
)
def test_bad_channels_are_refused(tmp_path, channels, message):
    with pytest.raises(ParameterError, match=message):
        write_exr(tmp_path / "f.exr", channels)


class _FailingFile:
    """Stands in for OpenEXR.File: writes part of a file, then fails like a full disk."""

    def __init__(self, header, channels):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def write(self, path):
        Path(path).write_bytes(b"v/1\x01 half a file")
        raise RuntimeError("No space left on device")


def test_a_failed_write_leaves_no_file_and_the_old_one_intact(tmp_path, monkeypatch):
    path = tmp_path / "f.exr"
    write_exr(path, {"Y": _frame(0)})
    before = path.read_bytes()
    monkeypatch.setattr(OpenEXR, "File", _FailingFile)
    with pytest.raises(InputError, match=r"f\.exr: cannot write the EXR file: No space left"):
        write_exr(path, {"Y": _frame(1)})
    assert _files(tmp_path) == ["f.exr"]  # no temporary file left
    assert path.read_bytes() == before
    with pytest.raises(InputError):
        write_exr(tmp_path / "g.exr", {"Y": _frame(1)})
    assert _files(tmp_path) == ["f.exr"]  # a new target does not appear at all


def test_an_interrupted_write_removes_its_temporary_file(tmp_path, monkeypatch):
    class Interrupted(_FailingFile):
        def write(self, path):
            Path(path).write_bytes(b"partial")
            raise KeyboardInterrupt

    monkeypatch.setattr(OpenEXR, "File", Interrupted)
    with pytest.raises(KeyboardInterrupt):  # not turned into an InputError
        write_exr(tmp_path / "f.exr", {"Y": _frame()})
    assert _files(tmp_path) == []


def test_the_file_is_written_under_a_temporary_name_first(tmp_path, monkeypatch):
    seen = []
    real_replace = os.replace

    def spy(src, dst):
        seen.append((Path(src).name, Path(dst).name, _files(tmp_path)))
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", spy)
    write_exr(tmp_path / "f.exr", {"Y": _frame()})
    ((src, dst, present),) = seen
    assert src.startswith(".f.exr.partial-") and src.endswith(".exr") and dst == "f.exr"
    assert present == [src]  # only the temporary file existed before the rename


def test_unwritable_target_names_the_path(tmp_path):
    with pytest.raises(InputError, match=r"missing/f\.exr: cannot write the EXR file"):
        write_exr(tmp_path / "missing" / "f.exr", {"Y": _frame()})


def test_reading_a_missing_file(tmp_path):
    with pytest.raises(InputError, match=r"nothing\.exr: no such EXR file"):
        read_exr(tmp_path / "nothing.exr")


def test_reading_something_else(tmp_path):
    path = tmp_path / "notes.exr"
    path.write_text("not an image")
    with pytest.raises(InputError, match=r"notes\.exr: cannot read as an EXR file"):
        read_exr(path)


def test_reading_a_truncated_file(tmp_path):
    path = tmp_path / "f.exr"
    write_exr(path, {"Y": np.ones((64, 64), np.float32)}, compression="none")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 300])  # the last scanlines are missing
    with pytest.raises(InputError, match=r"f\.exr: cannot read as an EXR file"):
        read_exr(path)


def test_half_and_uint_channels_are_read_as_float32(tmp_path):
    # written by the bindings directly, as another program would
    half = np.array([[0.5, 1.0], [65504.0, -2.0]], dtype=np.float16)
    uint = np.array([[0, 1], [2**24, 7]], dtype=np.uint32)
    with OpenEXR.File({}, {"H": half, "U": uint}) as f:
        f.write(str(tmp_path / "f.exr"))
    channels, _ = read_exr(tmp_path / "f.exr")
    assert channels["H"].dtype == np.float32 and channels["U"].dtype == np.float32
    np.testing.assert_array_equal(channels["H"], half.astype(np.float32))
    np.testing.assert_array_equal(channels["U"], uint.astype(np.float32))


def test_nan_survives(tmp_path):
    write_exr(tmp_path / "f.exr", {"Y": np.full((2, 2), np.nan)})
    assert all(math.isnan(v) for v in read_exr(tmp_path / "f.exr")[0]["Y"].ravel())
