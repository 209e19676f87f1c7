"""Which of a render's written outputs its page measures, and what its values mean.

Exports :class:`RenderOutput` and :func:`render_output`. A render writes any of its EXR frames
(``frames/``), ``video_lossless.mkv`` and ``video.mp4`` (``--format``); its page measures the
best of those it holds, in that order:

- the EXR frames: the linear signal in float32, the ground truth's metrics up to float32
  rounding;
- ``video_lossless.mkv``: 16-bit codes linear in the signal, ``code = round(65535 x clip(x /
  white, 0, 1))`` with ``white`` in ``run.json`` (``outputs``), the ground truth's metrics up to
  16-bit rounding (a physical render's MKV holds exposure 0's raw codes instead);
- ``video.mp4``: 8-bit display codes, decoded to linear light by their transfer tag as
  ``flickervideo measure`` decodes them: each pixel within 1.6 codes, FMI within about 0.01 of
  the linear frames', FDI and MMP the same except for frames that close to a threshold (the
  README's "Which input gives which numbers"); a physical render's MP4 is tone-mapped.

Every pass of the page over the frames (the measurement, the banding view, the still frame)
reads the one output chosen, through the reader ``measure`` uses
(:class:`~flickervideo.measure.MeasuredSource` over :func:`~flickervideo.io.frames.open_frames`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ...errors import InputError
from ...io.frame_source import FrameSource

__all__ = ["RenderOutput", "render_output"]

_LOSSLESS, _DISPLAY = "video_lossless.mkv", "video.mp4"


@dataclass(frozen=True)
class RenderOutput:
    """The output a render page measures.

    Attributes
    ----------
    path : Path
        What ``measure`` is given: the render folder (its EXR frames) or the video file.
    name : str
        How the page names it: ``frames/``, ``video_lossless.mkv`` or ``video.mp4``.
    white : float or None
        The signal, in ``run.json``'s unit, at the code maximum of a video of an au render (the
        measured values times ``white`` over the source's top value are in that unit); None for
        the EXR frames (already in it) and for videos whose codes are no scale of the signal.
    about : str or None
        What the measured values are, for a note on the page; None for the EXR frames.
    """

    path: Path
    name: str
    white: float | None = None
    about: str | None = None

    @property
    def exr(self) -> bool:
        """Whether these are the EXR frames."""
        return self.name == "frames/"

    def open(self) -> FrameSource:
        """The frames as ``measure`` reads them (a video decoded by its transfer tag)."""
        from ...io.frames import open_frames
        from ...measure import MeasuredSource

        return MeasuredSource(open_frames(self.path))

    def scale(self, src: FrameSource) -> float | None:
        """The factor from the values of ``src`` (:meth:`open`) to run.json's unit, or None.

        1 for the EXR frames; ``white`` over the value of the code maximum for a video (65535
        for the MKV's codes, 1 for the MP4's codes decoded to linear light).
        """
        if self.exr:
            return 1.0
        top = src.saturation_level
        return None if self.white is None or not top else self.white / float(top)


def render_output(folder: Path, run: dict[str, Any], *, physical: bool) -> RenderOutput:
    """The best output ``folder`` holds: its EXR frames, else its MKV, else its MP4.

    ``run`` is its ``run.json``; ``physical``: a render with a sensor model (photo-electrons
    and DN rather than au).

    Raises
    ------
    InputError
        When the folder holds none of them (naming what a render writes).
    """
    if (folder / "frames").is_dir():
        return RenderOutput(folder, "frames/")
    outputs = run.get("outputs")
    for name in (_LOSSLESS, _DISPLAY):
        if (folder / name).is_file():
            entry = outputs.get(name) if isinstance(outputs, dict) else None
            entry = entry if isinstance(entry, dict) else {}
            white = _white(entry, name)
            about = _about(name, entry, white, physical)
            return RenderOutput(folder / name, name, None if physical else white, about)
    raise InputError(
        f"{folder}: a render folder without an output to measure: none of frames/ (EXR), "
        f"{_LOSSLESS} or {_DISPLAY}"
    )


def _white(entry: dict[str, Any], name: str) -> float | None:
    """The signal at the code maximum, as the render recorded it (au renders only)."""
    v = entry.get("white_au" if name == _LOSSLESS else "display_white_au")
    return float(v) if isinstance(v, (int, float)) and v > 0 else None


def _about(name: str, entry: dict[str, Any], white: float | None, physical: bool) -> str:
    """What the values measured on the video are, and how far they are from the EXR frames'."""
    missing = "this render has no EXR frames (render with --format exr for the linear signal"
    missing += ")" if name == _LOSSLESS else ", or --format mkv for linear 16-bit codes)"
    if name == _LOSSLESS and physical:
        return (
            f"measured on {name}: exposure 0's raw mosaic codes (DN, black level included, "
            "run.json outputs), not the merged signal: saturation is in them, the HDR merge is "
            f"not; {missing}"
        )
    if name == _LOSSLESS:
        at = f", white {white:g} au" if white is not None else ""
        return (
            f"measured on {name}: 16-bit codes linear in the signal (run.json outputs: code = "
            f"round(65535 x clip(x / white, 0, 1)){at}), the ground truth's metrics up to "
            f"16-bit rounding; {missing}"
        )
    transfer = _curve(entry.get("transfer"))
    if physical:
        return (
            f"measured on {name}: the merged HDR signal tone-mapped for display "
            f"({entry.get('tonemap')}) in 8-bit {transfer} codes, decoded by their transfer "
            "tag as flickervideo measure decodes them: the tone curve is in the values, so "
            f"they are not the sensor's; {missing}"
        )
    at = f", white {white:g} au" if white is not None else ""
    return (
        f"measured on {name}: its 8-bit {transfer} display codes (run.json outputs{at}) "
        "decoded to linear light by their transfer tag, as flickervideo measure decodes them: "
        "FMI within about 0.01 of the linear frames', FDI and MMP the same except for frames "
        f"that close to a threshold (README: Which input gives which numbers); {missing}"
    )


def _curve(transfer: Any) -> str:
    """A display transfer as run.json records it, by its usual name."""
    if isinstance(transfer, (int, float)):
        return f"gamma {transfer:g}"
    names = {"srgb": "sRGB", "bt709": "BT.709"}
    return names.get(str(transfer), str(transfer or "display"))
