"""Digests of short renders of every shipped scene, to prove that refactors change no output.

``python tests/_render_digest.py --write`` renders each shipped scene cut to three frames (with
every format: EXR, MP4 and MKV) and stores the digests in ``tests/data/render_digests.json``;
``test_render_digests.py`` renders them again and compares. What is digested:

- the EXR frames as OpenEXR reads them back: every channel's float32 pixels and every header
  attribute (sorted by name);
- the code values handed to the H.264 and FFV1 encoders (captured at ``VideoWriter.write``),
  not the MP4's bytes: libx264 reads memory it has not written on some content (the same codes
  encoded twice in one process gave other bytes once freed buffers were reused, with any thread
  setting), so its file is reproducible only in what it was given; the lossless MKV's decoded
  frames (its file holds a random Matroska segment id);
- ``measure`` on each short render: ``metrics.json`` without provenance, and ``timeseries.csv``;
- ``results.csv`` of the default ``study p2020``;
- ``groundtruth.csv`` and ``rois.json`` byte for byte, and ``run.json`` parsed, without the
  fields that name the time, the machine, the command, the output paths and the software
  versions.

The short version of a scene keeps everything but the number of frames (3) and the measurement
stretches that need more frames; the chart starts at 2.1 s, where its lamps flicker.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from _pins import pin_kernels

SCENES = Path(str(resources.files("flickervideo") / "scenes"))
DIGESTS = Path(__file__).parent / "data" / "render_digests.json"
FRAMES = 3
#: Exposure start of the short version, ms (where the scene's lights do something).
START_MS = {"p2020_chart": 2100.0}
#: run.json keys that name the time, machine, command, paths, software or threads, not the render.
VOLATILE = ("created_utc", "platform", "command", "software", "scene_file", "threads")


def short_scene(name: str) -> Any:
    """The shipped scene ``name`` (without .yaml) cut to :data:`FRAMES` frames."""
    from flickervideo.scene import scene_from_dict

    data = yaml.safe_load((SCENES / f"{name}.yaml").read_text(encoding="utf-8"))
    data["camera"]["frames"] = FRAMES
    data["camera"]["start_ms"] = START_MS.get(name, data["camera"].get("start_ms", 0.0))
    m = data.get("measure") or {}
    for key in ("start_frame", "reference_off_frames", "reference_on_frames"):
        m.pop(key, None)
    data.setdefault("output", {})["formats"] = ["exr", "mp4", "mkv"]
    return scene_from_dict(data, base=SCENES, name=name)


def _array_digest(h: Any, a: np.ndarray) -> None:
    a = np.ascontiguousarray(a)
    h.update(f"{a.dtype.str}{a.shape}".encode())
    h.update(a.tobytes())


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


@contextmanager
def captured_video_codes() -> Iterator[dict[str, Any]]:
    """Hash every frame handed to a ``VideoWriter``, per file name."""
    from flickervideo.io.video_writer import VideoWriter

    hashes: dict[str, Any] = {}
    original = VideoWriter.write

    def write(self: Any, frame: Any) -> None:
        h = hashes.setdefault(self.path.name, hashlib.sha256())
        _array_digest(h, np.asarray(frame))
        original(self, frame)

    VideoWriter.write = write  # type: ignore[method-assign]
    try:
        yield hashes
    finally:
        VideoWriter.write = original  # type: ignore[method-assign]


def library_versions() -> dict[str, Any]:
    """The PyAV version and its FFmpeg libraries: what the video files' bytes depend on."""
    import av

    return {"av": av.__version__, "libs": {k: list(v) for k, v in av.library_versions.items()}}


def render_digest(name: str, out: Path, *, threads: int | None = None) -> dict[str, Any]:
    """Render the short version of ``name`` into ``out`` and digest what it wrote."""
    import OpenEXR

    from flickervideo.render import render

    scene = short_scene(name)
    with captured_video_codes() as codes:
        render(scene, out, overwrite=True, command=["digest"], threads=threads)
    exr = hashlib.sha256()
    for f in sorted((out / "frames").glob("*.exr")):
        with OpenEXR.File(str(f), separate_channels=True) as fh:
            header = fh.header()
            for key in sorted(header):
                if key in ("channels",):
                    continue
                value = header[key]  # arrays as lists: numpy's repr depends on print options
                value = value.tolist() if isinstance(value, np.ndarray) else value
                if isinstance(value, tuple):
                    value = [v.tolist() if isinstance(v, np.ndarray) else v for v in value]
                exr.update(f"{key}={value!r};".encode())
            for cname, ch in sorted(fh.channels().items()):
                exr.update(cname.encode())
                _array_digest(exr, ch.pixels)
    record = json.loads((out / "run.json").read_text(encoding="utf-8"))
    for key in VOLATILE:
        record.pop(key, None)
    return {
        "exr": exr.hexdigest(),
        "mp4_codes": codes["video.mp4"].hexdigest(),
        "mkv_codes": codes["video_lossless.mkv"].hexdigest(),
        "mkv_decoded": _decoded_digest(out / "video_lossless.mkv"),
        "groundtruth_csv": _sha((out / "groundtruth.csv").read_bytes()),
        "rois_json": _sha((out / "rois.json").read_bytes()),
        "run_json": _sha(json.dumps(record, sort_keys=True).encode()),
    }


def _decoded_digest(path: Path) -> str:
    """Digest of a lossless video's decoded frames (Matroska files hold a random segment id)."""
    import av

    h = hashlib.sha256()
    with av.open(str(path)) as container:
        for vf in container.decode(container.streams.video[0]):
            _array_digest(h, vf.to_ndarray())
    return h.hexdigest()


def study_digest(out: Path) -> str:
    """Digest of ``results.csv`` of the default P2020 study (the seed paper's Table 2)."""
    from flickervideo.study import run_p2020_study, write_p2020_report

    write_p2020_report(run_p2020_study(), out, overwrite=True)
    return _sha((out / "results.csv").read_bytes())


def measure_digest(render_dir: Path, out: Path) -> str:
    """Digest of ``metrics.json`` (without provenance) and ``timeseries.csv`` of a render."""
    from flickervideo.measure import measure, open_measurement, write_measure_report

    src, rois, opts = open_measurement(render_dir)
    write_measure_report(measure(src, rois, opts), src, out, overwrite=True)
    record = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    for key in (*VOLATILE, "input"):
        record.pop(key, None)
    h = hashlib.sha256(json.dumps(record, sort_keys=True).encode())
    h.update((out / "timeseries.csv").read_bytes())
    return h.hexdigest()


def shipped() -> list[str]:
    """Names of the shipped scenes."""
    return sorted(p.stem for p in SCENES.glob("*.yaml"))


def main() -> None:
    """Write the digests file (``--write``)."""
    import tempfile

    if sys.argv[1:] != ["--write"]:
        raise SystemExit("usage: python tests/_render_digest.py --write")
    pinned = dict(os.environ)
    pin_kernels(pinned)
    if pinned != dict(os.environ):  # numpy is loaded already: run again with the tests' pins
        os.execve(sys.executable, [sys.executable, *sys.argv], pinned)
    out: dict[str, Any] = {"versions": library_versions(), "scenes": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for name in shipped():
            out["scenes"][name] = render_digest(name, Path(tmp) / name)
            out["scenes"][name]["measure"] = measure_digest(Path(tmp) / name, Path(tmp) / "m")
            print(name, out["scenes"][name]["exr"][:12])
        out["study_p2020_results_csv"] = study_digest(Path(tmp) / "study")
    DIGESTS.parent.mkdir(exist_ok=True)
    DIGESTS.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
