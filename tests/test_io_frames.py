"""Tests of frame sources for measurement (flickervideo.io.frames).

Expected values and where they come from:

- sequences: the arrays written (EXR by ``write_exr``, PNG and TIFF by ``cv2.imwrite``), read
  back exactly; the luma is whatever ``cv2.cvtColor(cv2.imread(f), cv2.COLOR_BGR2GRAY)`` gives on
  the same file (the documented definition), and its BT.601 weights are checked against
  ITU-R BT.601 (0.299, 0.587, 0.114) on a pure colour;
- videos: FFV1 frames bit for bit; H.264 within 3 code values of the written grey (see
  tests/test_io_video.py for that tolerance); a "camera video" written by an independent
  writer, OpenCV's ``cv2.VideoWriter`` with the MJPG fourcc in AVI, whose luma must equal
  ``cv2.cvtColor`` on the frames OpenCV's own ``cv2.VideoCapture`` decodes;
- natural order: "frame2" before "frame10" (the order a person reads the numbers in).
"""

from __future__ import annotations

import gc
import json
import weakref
from fractions import Fraction
from pathlib import Path

import cv2
import numpy as np
import pytest

from flickervideo.errors import InputError, ParameterError
from flickervideo.io import VideoWriter, open_frames, read_video, write_exr
from flickervideo.io.formats import FRAME_KINDS

H, W = 12, 16


def _exr_frames(n: int = 4) -> list[np.ndarray]:
    rng = np.random.default_rng(0)
    return [(rng.random((H, W)) * 10 + k).astype(np.float32) for k in range(n)]


def _render_folder(root: Path, frames: list[np.ndarray], fps: Fraction | None) -> Path:
    (root / "frames").mkdir(parents=True)
    for k, y in enumerate(frames):
        attrs = {"framesPerSecond": fps} if fps is not None else None
        write_exr(root / "frames" / f"{k:06d}.exr", {"Y": y}, attributes=attrs)
    (root / "run.json").write_text(json.dumps({"frames": len(frames)}))
    return root


def _colour(seed: int, dtype=np.uint8) -> np.ndarray:
    top = np.iinfo(dtype).max
    return np.random.default_rng(seed).integers(0, top + 1, (H, W, 3), dtype=dtype)


# -- render folders and EXR sequences -------------------------------------------------------


def test_render_folder(tmp_path):
    frames = _exr_frames()
    root = _render_folder(tmp_path / "run", frames, Fraction(30000, 1001))
    src = open_frames(root)
    assert src.kind == "render" and src.kind in FRAME_KINDS
    assert src.path == root
    assert src.n_frames == len(src) == 4
    assert src.names == ("000000.exr", "000001.exr", "000002.exr", "000003.exr")
    assert src.fps == pytest.approx(30000 / 1001)
    assert (src.height, src.width) == (H, W)
    assert src.channel == "Y" and src.channels == ("Y",)
    assert src.saturation_level is None  # float frames
    got = list(src)
    assert len(got) == 4
    for g, want in zip(got, frames, strict=True):
        assert g.dtype == np.float64 and g.shape == (H, W)
        np.testing.assert_array_equal(g, want.astype(np.float64))
    np.testing.assert_array_equal(src.frame(2), frames[2])


def test_exr_folder_in_natural_order(tmp_path):
    for k in (10, 2, 1, 33):
        write_exr(tmp_path / f"frame{k}.exr", {"Y": np.full((H, W), float(k))})
    src = open_frames(tmp_path)
    assert src.kind == "exr-sequence"
    assert src.names == ("frame1.exr", "frame2.exr", "frame10.exr", "frame33.exr")
    assert [f[0, 0] for f in src] == [1.0, 2.0, 10.0, 33.0]
    assert src.fps is None  # no framesPerSecond attribute


@pytest.mark.parametrize(
    ("channels", "default"),
    [(("Y", "R", "G", "B"), "Y"), (("Z",), "Z"), (("R", "G", "B"), "G"), (("A", "G"), "G")],
)
def test_exr_default_channel(tmp_path, channels, default):
    write_exr(tmp_path / "a.exr", {c: np.full((H, W), float(i)) for i, c in enumerate(channels)})
    src = open_frames(tmp_path / "a.exr")
    assert src.channel == default and set(src.channels) == set(channels)
    assert next(iter(src))[0, 0] == float(channels.index(default))


def test_exr_named_channel_and_unknown_channel(tmp_path):
    write_exr(tmp_path / "a.exr", {"Y": np.zeros((H, W)), "hdr.Y": np.full((H, W), 7.0)})
    assert next(iter(open_frames(tmp_path, channel="hdr.Y")))[0, 0] == 7.0
    with pytest.raises(ParameterError, match=r"channel 'R' is invalid for .*a\.exr, it must be "
                                             r"one of \('Y', 'hdr\.Y'\)"):  # fmt: skip
        open_frames(tmp_path, channel="R")


def test_exr_without_a_default_channel(tmp_path):
    write_exr(tmp_path / "a.exr", {"depth": np.zeros((H, W)), "id": np.zeros((H, W))})
    with pytest.raises(ParameterError, match=r"no default channel .* \('depth', 'id'\)"):
        open_frames(tmp_path)
    assert open_frames(tmp_path, channel="id").channel == "id"


def test_exr_frame_missing_the_channel(tmp_path):
    write_exr(tmp_path / "f1.exr", {"Y": np.zeros((H, W))})
    write_exr(tmp_path / "f2.exr", {"R": np.zeros((H, W))})
    src = open_frames(tmp_path)
    with pytest.raises(InputError, match=r"f2\.exr: has no channel 'Y' \(it has 'R'\)"):
        list(src)


def test_glob_pattern(tmp_path):
    shots = tmp_path / "shots"
    shots.mkdir()
    for k in (3, 12, 1):
        cv2.imwrite(str(shots / f"img_{k}.png"), np.full((H, W), 10 * k, np.uint8))
    cv2.imwrite(str(shots / "other_5.png"), np.zeros((H, W), np.uint8))  # not matched
    src = open_frames(str(shots / "img_*.png"))
    assert src.kind == "image-sequence"
    assert src.names == ("img_1.png", "img_3.png", "img_12.png")
    assert [f[0, 0] for f in src] == [10.0, 30.0, 120.0]


# -- PNG and TIFF ---------------------------------------------------------------------------


def test_colour_png_luma_is_opencvs(tmp_path):
    images = [_colour(k) for k in range(3)]
    for k, img in enumerate(images):
        cv2.imwrite(str(tmp_path / f"{k}.png"), img)
    src = open_frames(tmp_path)
    assert src.kind == "image-sequence" and src.channel == "Y"
    assert src.channels == ("Y", "R", "G", "B") and src.saturation_level == 255.0
    for k, got in enumerate(src):
        decoded = cv2.imread(str(tmp_path / f"{k}.png"), cv2.IMREAD_UNCHANGED)
        np.testing.assert_array_equal(got, cv2.cvtColor(decoded, cv2.COLOR_BGR2GRAY))
    for name, index in (("B", 0), ("G", 1), ("R", 2)):  # OpenCV keeps BGR order
        np.testing.assert_array_equal(open_frames(tmp_path, channel=name).frame(1),
                                      images[1][:, :, index])  # fmt: skip


def test_luma_weights_are_bt601(tmp_path):
    # pure red, green and blue: Y = 0.299 R + 0.587 G + 0.114 B of 200, rounded
    for name, bgr in (("r", (0, 0, 200)), ("g", (0, 200, 0)), ("b", (200, 0, 0))):
        cv2.imwrite(str(tmp_path / f"{name}.png"), np.full((H, W, 3), bgr, np.uint8))
    src = open_frames(tmp_path)
    assert src.names == ("b.png", "g.png", "r.png")
    assert [f[0, 0] for f in src] == [round(0.114 * 200), round(0.587 * 200), round(0.299 * 200)]


def test_grey_16_bit_png(tmp_path):
    grey = np.random.default_rng(1).integers(0, 65536, (H, W), dtype=np.uint16)
    cv2.imwrite(str(tmp_path / "a.png"), grey)
    src = open_frames(tmp_path / "a.png")
    assert src.channels == ("Y",) and src.saturation_level == 65535.0 and src.n_frames == 1
    np.testing.assert_array_equal(src.frame(0), grey)
    # one plane is named as such, not as a one-item list ("one of ('Y')")
    one_plane = (
        r"channel 'R' is invalid for .*a\.png: the input has one plane, 'Y', so the channel "
        r"must be 'Y' \(or left out\)$"
    )
    with pytest.raises(ParameterError, match=one_plane):
        open_frames(tmp_path / "a.png", channel="R")


def test_colour_16_bit_tiff(tmp_path):
    images = [_colour(k, np.uint16) for k in range(2)]
    for k, img in enumerate(images):
        cv2.imwrite(str(tmp_path / f"f{k}.tif"), img)
    cv2.imwrite(str(tmp_path / "f2.tiff"), images[0])  # .tif and .tiff are one kind
    src = open_frames(tmp_path)
    assert src.n_frames == 3 and src.saturation_level == 65535.0
    got = list(src)
    np.testing.assert_array_equal(got[1], cv2.cvtColor(images[1], cv2.COLOR_BGR2GRAY))
    np.testing.assert_array_equal(open_frames(tmp_path, channel="R").frame(0), images[0][:, :, 2])


def test_side_files_and_hidden_files_are_ignored(tmp_path):
    cv2.imwrite(str(tmp_path / "a.png"), np.zeros((H, W), np.uint8))
    (tmp_path / "rois.json").write_text("[]")
    (tmp_path / "notes.txt").write_text("shot at 1/100 s")
    (tmp_path / ".a.png.partial-1234.png").write_bytes(b"")
    (tmp_path / "sub").mkdir()
    assert open_frames(tmp_path).names == ("a.png",)


# -- videos ---------------------------------------------------------------------------------


def test_h264_video(tmp_path):
    ramp = 40 + 8 * np.arange(W)[None, :] + np.zeros((H, 1))
    frames = [np.clip(ramp + 10 * k, 0, 255).astype(np.uint8) for k in range(5)]
    path = tmp_path / "v.mp4"
    with VideoWriter(path, fps=29.97, width=W, height=H, crf=12) as w:
        for f in frames:
            w.write(f)
    src = open_frames(path)
    assert src.kind == "video" and src.names is None and src.n_frames == 5
    assert src.fps == pytest.approx(30000 / 1001)
    assert src.channels == ("Y", "R", "G", "B") and src.saturation_level == 255.0
    got = list(src)
    assert len(got) == 5
    decoded = list(read_video(path, format="bgr24"))  # the same decoder, by hand
    for g, f, bgr in zip(got, frames, decoded, strict=True):
        np.testing.assert_array_equal(g, cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY))
        assert np.abs(g - f).max() <= 3
    np.testing.assert_array_equal(src.frame(3), got[3])


def test_ffv1_video_counts_frames_by_decoding(tmp_path):
    frames = [
        np.random.default_rng(k).integers(0, 65536, (H, W), dtype=np.uint16) for k in range(3)
    ]
    path = tmp_path / "v.mkv"
    with VideoWriter(path, fps=25, width=W, height=H, codec="ffv1") as w:
        for f in frames:
            w.write(f)
    src = open_frames(path)
    assert read_video(path).info.frames is None  # the container does not say ...
    assert src.n_frames == 3  # ... so they are counted
    assert src.channels == ("Y",) and src.saturation_level == 65535.0 and src.fps == 25.0
    for g, f in zip(src, frames, strict=True):
        np.testing.assert_array_equal(g, f)
    with pytest.raises(ParameterError, match=r"frame index must be in \[0, 3\), got 3"):
        src.frame(3)


def test_camera_video_from_an_independent_writer(tmp_path):
    path = tmp_path / "camera.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 30.0, (W, H))
    assert writer.isOpened()
    rng = np.random.default_rng(2)
    base = rng.integers(30, 220, (H // 4, W // 4, 3), dtype=np.uint8)
    for k in range(4):
        frame = np.repeat(np.repeat(base, 4, axis=0), 4, axis=1)  # blocky, MJPEG-friendly
        writer.write(np.clip(frame.astype(int) + 8 * k, 0, 255).astype(np.uint8))
    writer.release()
    cap = cv2.VideoCapture(str(path), cv2.CAP_FFMPEG)
    opencv = []
    while True:
        ok, frame = cap.read()
        if not ok:
            break
        opencv.append(frame)
    cap.release()
    src = open_frames(path)
    assert src.kind == "video" and src.n_frames == len(opencv) == 4 and src.fps == 30.0
    for ours, theirs in zip(src, opencv, strict=True):
        np.testing.assert_array_equal(ours, cv2.cvtColor(theirs, cv2.COLOR_BGR2GRAY))
    green = open_frames(path, channel="G")
    np.testing.assert_array_equal(green.frame(1), opencv[1][:, :, 1])


# -- streaming ------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["exr", "video"])
def test_iteration_keeps_no_frames(tmp_path, kind):
    if kind == "exr":
        for k, y in enumerate(_exr_frames(3)):
            write_exr(tmp_path / f"{k}.exr", {"Y": y})
        path = tmp_path
    else:
        path = tmp_path / "v.mkv"
        with VideoWriter(path, fps=25, width=W, height=H, codec="ffv1") as w:
            for k in range(3):
                w.write(np.full((H, W), k, np.uint16))
    it = iter(open_frames(path))
    first = next(it)
    ref = weakref.ref(first)
    del first
    second = next(it)
    gc.collect()
    assert ref() is None  # the source holds no frame it handed out
    assert second.shape == (H, W)


# -- errors ---------------------------------------------------------------------------------


def test_missing_path(tmp_path):
    with pytest.raises(InputError, match=r"nowhere: no such file or folder"):
        open_frames(tmp_path / "nowhere")


def test_empty_folder(tmp_path):
    with pytest.raises(InputError, match=r"no frames \(no \.exr, \.png, \.tif, \.tiff files"):
        open_frames(tmp_path)
    (tmp_path / "rois.json").write_text("[]")
    with pytest.raises(InputError, match=r"no frames"):
        open_frames(tmp_path)


def test_empty_frames_folder_of_a_render(tmp_path):
    (tmp_path / "frames").mkdir()
    with pytest.raises(InputError, match=r"frames: no frames"):
        open_frames(tmp_path)


def test_render_folder_without_frames_points_to_its_videos(tmp_path):
    (tmp_path / "run.json").write_text("{}")
    (tmp_path / "video.mp4").write_bytes(b"")
    with pytest.raises(InputError, match=r"render folder without frames/ .* video\.mp4"):
        open_frames(tmp_path)


def test_render_frames_must_be_exr(tmp_path):
    (tmp_path / "frames").mkdir()
    cv2.imwrite(str(tmp_path / "frames" / "000000.png"), np.zeros((H, W), np.uint8))
    with pytest.raises(InputError, match=r"a render's frames are EXR files, found 000000\.png"):
        open_frames(tmp_path)


def test_mixed_kinds_in_a_folder(tmp_path):
    write_exr(tmp_path / "a.exr", {"Y": np.zeros((H, W))})
    cv2.imwrite(str(tmp_path / "b.png"), np.zeros((H, W), np.uint8))
    with pytest.raises(InputError, match=r"mixes frame files of different kinds \(\.exr, \.png\)"):
        open_frames(tmp_path)


def test_png_and_tiff_do_not_mix(tmp_path):
    cv2.imwrite(str(tmp_path / "a.tif"), np.zeros((H, W), np.uint8))
    cv2.imwrite(str(tmp_path / "b.png"), np.zeros((H, W), np.uint8))
    with pytest.raises(InputError, match=r"mixes frame files of different kinds"):
        open_frames(tmp_path)


def test_unsupported_files_in_a_folder(tmp_path):
    cv2.imwrite(str(tmp_path / "a.png"), np.zeros((H, W), np.uint8))
    cv2.imwrite(str(tmp_path / "b.jpg"), np.zeros((H, W), np.uint8))
    with pytest.raises(InputError, match=r"holds files that are not frames \(b\.jpg\)"):
        open_frames(tmp_path)


def test_unsupported_single_file(tmp_path):
    cv2.imwrite(str(tmp_path / "b.jpg"), np.zeros((H, W), np.uint8))
    with pytest.raises(InputError, match=r"b\.jpg: unsupported file type '\.jpg'"):
        open_frames(tmp_path / "b.jpg")


def test_glob_errors(tmp_path):
    with pytest.raises(InputError, match=r"img_\*\.png: no files match the pattern"):
        open_frames(str(tmp_path / "img_*.png"))
    cv2.imwrite(str(tmp_path / "img_1.jpg"), np.zeros((H, W), np.uint8))
    with pytest.raises(InputError, match=r"matches files that are not frames \(img_1\.jpg\)"):
        open_frames(str(tmp_path / "img_*"))


def test_a_damaged_frame_is_named(tmp_path):
    for k in range(3):
        cv2.imwrite(str(tmp_path / f"f{k}.png"), np.full((H, W), k, np.uint8))
    (tmp_path / "f1.png").write_bytes(b"\x89PNG\r\n\x1a\n but then nothing good")
    src = open_frames(tmp_path)  # the first frame is fine
    with pytest.raises(InputError, match=r"f1\.png: cannot decode the image"):
        list(src)
    with pytest.raises(InputError, match=r"f1\.png: cannot decode the image"):
        src.frame(1)


def test_a_damaged_first_exr_is_named(tmp_path):
    (tmp_path / "f0.exr").write_bytes(b"v/1\x01 no EXR here")
    with pytest.raises(InputError, match=r"f0\.exr: cannot read as an EXR file"):
        open_frames(tmp_path)


def test_frames_of_another_size_are_named(tmp_path):
    sizes = [(H, W), (H, W), (H + 1, W), (H, W + 2)]
    for k, shape in enumerate(sizes):
        write_exr(tmp_path / f"f{k}.exr", {"Y": np.zeros(shape)})
    src = open_frames(tmp_path)
    with pytest.raises(InputError, match=r"f2\.exr: frame size 13x16 .* first frame's 12x16"):
        list(src)
    with pytest.raises(InputError, match=r"f3\.exr: frame size 12x18"):
        src.frame(3)


def test_a_truncated_video_names_the_frame(tmp_path):
    path = tmp_path / "v.mp4"
    with VideoWriter(path, fps=25, width=32, height=32) as w:
        for k in range(10):
            w.write(np.random.default_rng(k).integers(0, 256, (32, 32), dtype=np.uint8))
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    src = open_frames(path)
    assert src.n_frames == 10  # as the container records it
    with pytest.raises(InputError, match=r"v\.mp4: cannot decode frame \d+"):
        list(src)


@pytest.mark.parametrize("k", [-1, 4, 1.0, True])
def test_bad_frame_index(tmp_path, k):
    for j, y in enumerate(_exr_frames()):
        write_exr(tmp_path / f"{j}.exr", {"Y": y})
    with pytest.raises(ParameterError, match=r"frame index must be"):
        open_frames(tmp_path).frame(k)
