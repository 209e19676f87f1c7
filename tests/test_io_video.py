"""Tests of the video writer and reader (flickervideo.io.video_writer and video_reader).

Expected values and where they come from:

- the frames written; read back by an independent reader, OpenCV's ``cv2.VideoCapture`` (its
  own FFmpeg build, not PyAV's), and by PyAV through :func:`read_video`;
- H.264 tolerance: 3 code values. Grey code g is stored as limited-range luma
  Y' = round(16 + 219 g / 255) and decoded as round((Y' - 16) 255 / 219), which alone can be off
  by 1; at crf 12 on smooth content (ramps, uniform patches) libx264's quantisation adds at
  most 1 more (measured: 2 at most on this content with crf 12);
- FFV1 is lossless: bit for bit, through PyAV and through OpenCV (with
  ``CAP_PROP_CONVERT_RGB`` off, its FFmpeg backend hands out gray16le frames as uint16);
- frame rates: NTSC rates are N * 1000 / 1001 (SMPTE ST 12-1), so 29.97 is 30000/1001;
- MP4 layout (ISO/IEC 14496-12): top-level boxes are a 32-bit size and a 4-letter type;
  "faststart" means ``moov`` comes before ``mdat``;
- colour tags: the ISO/IEC 23091-2 (H.273) code points 1 = BT.709 (primaries, matrix) and
  13 = IEC 61966-2-1 (sRGB transfer); libx264 writes its settings (``crf=12.0``) into the
  stream.
"""

from __future__ import annotations

import gc
import os
import struct
import tracemalloc
import wave
import weakref
from fractions import Fraction
from pathlib import Path

import av
import cv2
import numpy as np
import pytest

from flickervideo.errors import InputError, ParameterError
from flickervideo.io import VideoWriter, frame_rate, read_video

H, W, N = 32, 48, 6
H264_TOLERANCE = 3


def _grey_frames(n: int = N, h: int = H, w: int = W) -> list[np.ndarray]:
    """Smooth content: a horizontal ramp that brightens from frame to frame."""
    ramp = 40 + 3 * np.arange(w)[None, :] + np.zeros((h, 1))
    return [np.clip(ramp + 12 * k, 0, 255).astype(np.uint8) for k in range(n)]


def _grey16_frames(n: int = 4, h: int = 17, w: int = 23) -> list[np.ndarray]:
    """Full-range 16-bit noise: nothing a lossy coder could get right by luck."""
    return [np.random.default_rng(k).integers(0, 65536, (h, w), dtype=np.uint16) for k in range(n)]


def _write(path: Path, frames: list[np.ndarray], **kw) -> None:
    h, w = frames[0].shape[:2]
    kw.setdefault("fps", 25)
    with VideoWriter(path, width=w, height=h, **kw) as writer:
        for f in frames:
            writer.write(f)


def _opencv_frames(path: Path, *params: int) -> tuple[list[np.ndarray], cv2.VideoCapture]:
    cap = cv2.VideoCapture(str(path), cv2.CAP_FFMPEG, list(params))
    assert cap.isOpened()
    frames = []
    while True:
        ok, frame = cap.read()
        if not ok:
            break
        frames.append(frame)
    return frames, cap


def _top_level_boxes(path: Path) -> list[str]:
    data, pos, boxes = path.read_bytes(), 0, []
    while pos + 8 <= len(data):
        size, kind = struct.unpack_from(">I4s", data, pos)
        if size == 1:  # a 64-bit size follows
            (size,) = struct.unpack_from(">Q", data, pos + 8)
        boxes.append(kind.decode("latin-1"))
        if size == 0:
            break
        pos += size
    return boxes


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


# -- frame rates ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("fps", "expected"),
    [
        (29.97, Fraction(30000, 1001)),
        (23.976, Fraction(24000, 1001)),
        (59.94, Fraction(60000, 1001)),
        (30000 / 1001, Fraction(30000, 1001)),
        (25.0, Fraction(25)),
        (30, Fraction(30)),
        (12.5, Fraction(25, 2)),
        (120.0, Fraction(120)),
        (Fraction(30000, 1001), Fraction(30000, 1001)),
        (1 / 3, Fraction(1, 3)),
    ],
)
def test_frame_rate_is_an_exact_rational(fps, expected):
    assert frame_rate(fps) == expected


@pytest.mark.parametrize("fps", [0, -25.0, float("nan"), float("inf"), "25", True, 1e-9])
def test_bad_frame_rates_are_refused(fps):
    with pytest.raises(ParameterError, match=r"fps must be"):
        frame_rate(fps)


# -- H.264 ----------------------------------------------------------------------------------


def test_h264_reads_back_in_opencv(tmp_path):
    frames = _grey_frames()
    path = tmp_path / "v.mp4"
    _write(path, frames, crf=12)
    seen, cap = _opencv_frames(path)
    assert int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) == N
    assert (int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)), int(cap.get(cv2.CAP_PROP_FRAME_HEIGHT))) == (
        W,
        H,
    )
    cap.release()
    assert len(seen) == N
    for got, want in zip(seen, frames, strict=True):
        assert got.shape == (H, W, 3)
        err = np.abs(got.astype(int) - want[:, :, None].astype(int))
        assert err.max() <= H264_TOLERANCE


def test_h264_stream_info(tmp_path):
    path = tmp_path / "v.mp4"
    _write(path, _grey_frames(), fps=29.97, crf=12)
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        ctx = stream.codec_context
        assert ctx.name == "h264" and ctx.pix_fmt == "yuv420p"
        assert stream.average_rate == Fraction(30000, 1001)
        assert stream.frames == N
        # frame k at k / fps: consecutive time stamps 1001 apart in a 1/30000 time base
        pts = [f.pts * f.time_base for f in container.decode(stream)]
        assert pts == [Fraction(1001 * k, 30000) for k in range(N)]
        assert (int(ctx.color_primaries), int(ctx.colorspace), int(ctx.color_trc)) == (1, 1, 13)
        assert int(ctx.color_range) == 1  # limited ("MPEG", "tv") range
    info = read_video(path).info
    assert info.codec == "h264" and info.pix_fmt == "yuv420p" and info.frames == N
    assert info.fps == pytest.approx(30000 / 1001, rel=1e-12)
    assert (info.width, info.height) == (W, H)
    boxes = _top_level_boxes(path)
    assert boxes.index("moov") < boxes.index("mdat")  # faststart: playable while loading
    assert b"crf=12.0" in path.read_bytes()


def test_h264_preset_and_transfer_reach_the_file(tmp_path):
    fast, slow = tmp_path / "fast.mp4", tmp_path / "slow.mp4"
    _write(fast, _grey_frames(2), preset="ultrafast", transfer="bt709")
    _write(slow, _grey_frames(2), preset="veryslow")
    # x264's preset table: ultrafast uses subme=0, veryslow subme=10
    assert b"subme=0 " in fast.read_bytes() and b"subme=10 " in slow.read_bytes()
    with av.open(str(fast)) as c:
        assert int(c.streams.video[0].codec_context.color_trc) == 1  # BT.709


def test_h264_rgb_frames(tmp_path):
    colours = [(200, 100, 50), (20, 180, 90), (128, 128, 255)]
    frames = [np.full((H, W, 3), c, np.uint8) for c in colours]
    path = tmp_path / "rgb.mp4"
    _write(path, frames, crf=12)
    got = list(read_video(path))
    assert len(got) == 3
    for g, want in zip(got, frames, strict=True):
        assert g.shape == (H, W, 3) and g.dtype == np.uint8
        assert np.abs(g.astype(int) - want).max() <= H264_TOLERANCE
    seen, cap = _opencv_frames(path)  # OpenCV gives BGR
    cap.release()
    for g, want in zip(seen, frames, strict=True):
        assert np.abs(g[:, :, ::-1].astype(int) - want).max() <= H264_TOLERANCE


def test_odd_sizes_are_padded_by_repeating_the_edge(tmp_path):
    h, w = 17, 23
    base = _grey_frames(2, h, w)
    base[0][-1, :] = 250  # a bright last row and a dark last column show what is repeated
    base[0][:, -1] = 10
    path = tmp_path / "odd.mp4"
    _write(path, base, crf=12)
    info = read_video(path).info
    assert (info.height, info.width) == (18, 24)
    first = next(iter(read_video(path, format="gray"))).astype(int)
    assert np.abs(first[:h, :w] - base[0]).max() <= H264_TOLERANCE
    assert np.abs(first[h, : w - 1] - 250).max() <= H264_TOLERANCE  # the last row, again
    assert np.abs(first[: h - 1, w] - 10).max() <= H264_TOLERANCE  # the last column, again


# -- FFV1 -----------------------------------------------------------------------------------


def test_ffv1_is_bit_exact_in_pyav(tmp_path):
    frames = _grey16_frames()
    path = tmp_path / "v.mkv"
    _write(path, frames, codec="ffv1", fps=29.97)
    reader = read_video(path)
    assert reader.format == "gray16le"
    info = reader.info
    assert info.codec == "ffv1" and info.pix_fmt == "gray16le"
    assert (info.height, info.width) == (17, 23)  # FFV1 takes odd sizes: no padding
    assert info.frames is None  # Matroska records no frame count
    assert info.fps == pytest.approx(30000 / 1001, rel=1e-9)
    got = list(reader)
    assert len(got) == len(frames) == reader.count()
    for g, want in zip(got, frames, strict=True):
        assert g.dtype == np.uint16
        np.testing.assert_array_equal(g, want)


def test_ffv1_is_bit_exact_in_opencv(tmp_path):
    frames = _grey16_frames()
    path = tmp_path / "v.mkv"
    _write(path, frames, codec="ffv1")
    # OpenCV logs a warning of its own (not a Python warning) when RGB conversion is off
    level = cv2.utils.logging.getLogLevel()
    cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_ERROR)
    try:
        seen, cap = _opencv_frames(path, cv2.CAP_PROP_CONVERT_RGB, 0)
    finally:
        cv2.utils.logging.setLogLevel(level)
    cap.release()
    assert len(seen) == len(frames)
    for g, want in zip(seen, frames, strict=True):
        assert g.dtype == np.uint16 and g.shape == want.shape
        np.testing.assert_array_equal(g, want)


def test_ffv1_every_frame_is_a_key_frame(tmp_path):
    path = tmp_path / "v.mkv"
    _write(path, _grey16_frames(), codec="ffv1")
    with av.open(str(path)) as c:
        assert all(p.is_keyframe for p in c.demux(video=0) if p.size)


# -- whole or not at all --------------------------------------------------------------------


@pytest.mark.parametrize(("codec", "name"), [("h264", "v.mp4"), ("ffv1", "v.mkv")])
def test_nothing_appears_until_close(tmp_path, codec, name):
    frames = _grey_frames(2) if codec == "h264" else _grey16_frames(2, H, W)
    writer = VideoWriter(tmp_path / name, fps=25, width=W, height=H, codec=codec)
    writer.write(frames[0])
    (partial,) = _leftovers(tmp_path)
    assert partial.startswith(f".{name}.partial-") and partial.endswith(Path(name).suffix)
    assert not (tmp_path / name).exists()
    writer.write(frames[1])
    writer.close()
    assert _leftovers(tmp_path) == [] and (tmp_path / name).is_file()
    writer.close()  # harmless
    assert len(list(read_video(tmp_path / name))) == 2


def test_an_exception_mid_write_leaves_nothing(tmp_path):
    path = tmp_path / "v.mp4"
    with pytest.raises(RuntimeError, match="renderer failed"):
        with VideoWriter(path, fps=25, width=W, height=H) as writer:
            for k, f in enumerate(_grey_frames()):
                if k == 3:
                    raise RuntimeError("renderer failed")
                writer.write(f)
    assert list(tmp_path.iterdir()) == []


def test_abort_keeps_the_earlier_file(tmp_path):
    path = tmp_path / "v.mkv"
    old = _grey16_frames(2)
    _write(path, old, codec="ffv1")
    before = path.read_bytes()
    writer = VideoWriter(path, fps=25, width=23, height=17, codec="ffv1")
    writer.write(_grey16_frames(1)[0])
    writer.abort()
    assert path.read_bytes() == before and _leftovers(tmp_path) == []
    with pytest.raises(ParameterError, match=r"the video writer is closed"):
        writer.write(old[0])


def test_close_replaces_the_earlier_file(tmp_path):
    path = tmp_path / "v.mkv"
    _write(path, _grey16_frames(2), codec="ffv1")
    new = _grey16_frames(3)
    _write(path, new, codec="ffv1")
    got = list(read_video(path))
    assert len(got) == 3 and np.array_equal(got[2], new[2])


def test_writer_keeps_no_frames(tmp_path):
    # streaming: once written, a frame is the encoder's copy, not a reference to the array
    with VideoWriter(tmp_path / "v.mp4", fps=25, width=W, height=H) as writer:
        refs = []
        for f in _grey_frames():
            refs.append(weakref.ref(f))
            writer.write(f)
            del f
        gc.collect()
        assert all(r() is None for r in refs)


def test_writer_memory_does_not_grow_with_the_frames(tmp_path):
    # 100 more frames of 64 x 96 would hold 600 kB if kept; numpy's buffers are traced
    frame = np.zeros((64, 96), np.uint8)
    with VideoWriter(tmp_path / "v.mp4", fps=25, width=96, height=64, preset="ultrafast") as w:
        tracemalloc.start()
        try:
            for k in range(10):
                w.write(frame + k)
            before = tracemalloc.get_traced_memory()[0]
            for k in range(100):
                w.write(frame + k)
            grown = tracemalloc.get_traced_memory()[0] - before
        finally:
            tracemalloc.stop()
    assert grown < 100_000


# -- bad frames and arguments ---------------------------------------------------------------


@pytest.mark.parametrize(
    ("frame", "message"),
    [
        (np.zeros((H, W), np.float32), r"uint8 array of shape \(32, 48\) or \(32, 48, 3\)"),
        (np.zeros((H, W), np.uint16), r"for a h264 video, got uint16 of shape \(32, 48\)"),
        (np.zeros((W, H), np.uint8), r"got uint8 of shape \(48, 32\)"),
        (np.zeros((H, W, 4), np.uint8), r"got uint8 of shape \(32, 48, 4\)"),
    ],
)
def test_h264_frames_of_another_kind_are_refused(tmp_path, frame, message):
    with VideoWriter(tmp_path / "v.mp4", fps=25, width=W, height=H) as writer:
        with pytest.raises(ParameterError, match=r"frame 0 must be a .*" + message):
            writer.write(frame)
        writer.write(_grey_frames(1)[0])


def test_ffv1_frames_must_be_uint16_grey(tmp_path):
    with VideoWriter(tmp_path / "v.mkv", fps=25, width=W, height=H, codec="ffv1") as writer:
        with pytest.raises(ParameterError, match=r"must be a uint16 array of shape \(32, 48\)"):
            writer.write(np.zeros((H, W), np.uint8))
        with pytest.raises(ParameterError, match=r"got uint16 of shape \(32, 48, 3\)"):
            writer.write(np.zeros((H, W, 3), np.uint16))
        writer.write(np.zeros((H, W), np.uint16))


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"codec": "vp9"}, r"codec 'vp9' is invalid, it must be one of \('h264', 'ffv1'\)"),
        ({"codec": "ffv1"}, r"a ffv1 video must be written to a \.mkv file"),
        ({"width": 0}, r"width must be a positive integer, got 0"),
        ({"height": 2.5}, r"height must be a positive integer, got 2.5"),
        ({"crf": 52}, r"crf must be in \[0, 51\], got 52"),
        ({"preset": "fastest"}, r"preset 'fastest' is invalid, it must be one of \('ultrafast'"),
        ({"transfer": "log"}, r"transfer 'log' is invalid"),
        ({"fps": 0}, r"fps must be > 0"),
    ],
)
def test_bad_arguments_are_refused(tmp_path, kw, message):
    args = {"fps": 25, "width": W, "height": H, **kw}
    with pytest.raises(ParameterError, match=message):
        VideoWriter(tmp_path / "v.mp4", **args)
    assert list(tmp_path.iterdir()) == []


def test_an_unwritable_folder_names_the_path(tmp_path):
    with pytest.raises(InputError, match=r"missing/v\.mp4: cannot create the video file"):
        VideoWriter(tmp_path / "missing" / "v.mp4", fps=25, width=W, height=H)


# -- reading --------------------------------------------------------------------------------


def test_read_formats(tmp_path):
    path = tmp_path / "rgb.mp4"
    _write(path, [np.full((H, W, 3), (200, 100, 50), np.uint8)], crf=12)
    rgb = next(iter(read_video(path)))
    bgr = next(iter(read_video(path, format="bgr24")))
    grey = next(iter(read_video(path, format="gray")))
    deep = next(iter(read_video(path, format="rgb48le")))
    np.testing.assert_array_equal(bgr, rgb[:, :, ::-1])
    assert grey.shape == (H, W) and grey.dtype == np.uint8
    assert deep.shape == (H, W, 3) and deep.dtype == np.uint16
    # 16-bit full scale is 65535 = 257 * 255: the colour written, in 16-bit units
    want = 257 * np.array([200, 100, 50])
    assert np.abs(deep.astype(int) - want).max() <= 257 * H264_TOLERANCE
    with pytest.raises(ParameterError, match=r"format 'yuv' is invalid, it must be one of"):
        read_video(path, format="yuv")


def test_reading_is_streaming_and_repeatable(tmp_path):
    path = tmp_path / "v.mkv"
    frames = _grey16_frames()
    _write(path, frames, codec="ffv1")
    reader = read_video(path)
    it = iter(reader)
    first = next(it)
    ref = weakref.ref(first)
    del first
    second = next(it)
    gc.collect()
    assert ref() is None  # the reader keeps no frame it handed out
    np.testing.assert_array_equal(second, frames[1])
    assert len(list(reader)) == len(frames)  # a new iteration starts from the beginning


def test_reading_a_missing_file(tmp_path):
    with pytest.raises(InputError, match=r"nope\.mp4: no such video file"):
        read_video(tmp_path / "nope.mp4")


def test_reading_something_else(tmp_path):
    path = tmp_path / "notes.mp4"
    path.write_text("not a video at all")
    with pytest.raises(InputError, match=r"notes\.mp4: cannot open as a video"):
        read_video(path)


def test_reading_a_file_without_video(tmp_path):
    path = tmp_path / "tone.wav"
    with wave.open(str(path), "wb") as w:  # the standard library's WAV writer
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(8000)
        w.writeframes(np.zeros(800, np.int16).tobytes())
    with pytest.raises(InputError, match=r"tone\.wav: the file has no video stream"):
        read_video(path)


def test_a_truncated_video_names_the_frame_that_fails(tmp_path):
    path = tmp_path / "v.mp4"
    noise = [np.random.default_rng(k).integers(0, 256, (H, W), dtype=np.uint8) for k in range(10)]
    _write(path, noise)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])  # moov is at the front: the frames are cut
    reader = read_video(path)
    assert reader.info.frames == 10
    with pytest.raises(InputError, match=r"v\.mp4: cannot decode frame \d+"):
        for _ in reader:
            pass


def test_video_info_fields(tmp_path):
    path = tmp_path / "v.mp4"
    _write(path, _grey_frames(2))
    info = read_video(os.fspath(path)).info
    assert info.path == path
    assert info.fps == 25.0
