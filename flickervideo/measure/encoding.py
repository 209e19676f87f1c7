"""What the values of an input stand for: linear light or display codes, and their decoding.

Exports :data:`LINEARIZE_CHOICES`, :func:`parse_linearize` and :class:`MeasuredSource`, the
frames as ``measure`` reads them. FMI, FDI and MMP are defined on a signal proportional to the
light (the seed paper's eqs. 1-3 on the exposure integral); a display-encoded video holds
``code = round(top x OETF(v))`` instead, and the curve compresses the bright end: on the default
chart's MP4 (sRGB) FDI falls from 1 to 0 on the 10 %-duty patches, and the traffic light's red
lamp has FMI 0.817 on codes against 0.977 on the linear signal. So a display-encoded input is
decoded pixel by pixel, before the ROI means (the curve is not linear: the decoded mean of codes
is not the mean of the decoded codes), or measured on its codes with a note that says so.

Which curve (``linearize``):

- ``"auto"`` (default): the stream's transfer tag (ITU-T H.273 ``TransferCharacteristics``, the
  codec context's ``color_trc``): sRGB (IEC 61966-2-1, tag 13, what the project's MP4 carries),
  BT.709 and the curves H.273 defines as BT.709's (BT.601 = SMPTE 170M, BT.2020), gamma 2.2 and
  2.8; a ``linear`` tag is measured as it is. An untagged video beside the ``run.json`` of the
  render that wrote it takes the curve that record names (the lossless MKV: linear codes).
  Other inputs with integer codes (untagged videos, PNG, TIFF) are measured on their codes, with
  a note; float frames (EXR) are linear.
- ``"srgb"``, ``"bt709"``, ``"gamma:G"``: that curve, whatever the tag says.
- ``"none"``: the codes as they are (a display-encoded input gets the note
  ``display-encoded (sRGB): metrics on codes``).

Decoded values are linear light relative to the code maximum (code 255 or 65535 decodes to 1).
The curves are colour-science's: ``colour.models.eotf_sRGB`` (IEC 61966-2-1's decoding),
``colour.models.oetf_inverse_BT709`` (ITU-R BT.709-6's OETF, inverted) and
``colour.gamma_function``, evaluated once per code value into a table (colour is imported only
when a curve is applied: it takes seconds).

A render's own video has one more thing to say (:func:`render_record`, its entry in the
``run.json`` beside it): the display mapping of an au render puts the
largest signal its scene can reach at the code maximum (``output.display.white: auto``), so a
pixel at code 255 there is that signal, not a clipped one (:attr:`MeasuredSource.clip_free`).

References
----------
ITU-T H.273 (12/2016), *Coding-independent code points for video signal type identification*,
Table 3 (TransferCharacteristics). IEC 61966-2-1:1999, clause 5. ITU-R BT.709-6, item 1.2.
colour-science 0.4, ``colour.models.rgb.transfer_functions``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import one_of, show
from .._files import MAX_TEXT_FILE_BYTES, read_text
from ..errors import ParameterError
from ..io.frame_source import FloatFrame, FrameSource

__all__ = [
    "DEFAULT_LINEARIZE",
    "LINEARIZE_CHOICES",
    "MeasuredSource",
    "decoding_table",
    "parse_linearize",
    "render_record",
]

#: What ``--linearize`` accepts (G: a display gamma > 0).
LINEARIZE_CHOICES = ("auto", "srgb", "bt709", "gamma:G", "none")
#: The default: by the input's transfer tag (or its render's record).
DEFAULT_LINEARIZE = "auto"

Curve = str | float
"""A decoding curve: ``"srgb"``, ``"bt709"`` or a display gamma."""

# H.273 TransferCharacteristics, by PyAV's ColorTrc name, -> the curve that decodes them. BT.601
# (SMPTE 170M) and BT.2020 (10 and 12 bits) are BT.709's OETF by H.273's own definition.
_TAG_CURVES: dict[str, Curve] = {
    "iec61966_2_1": "srgb",
    "bt709": "bt709",
    "smpte170m": "bt709",
    "bt2020_10": "bt709",
    "bt2020_12": "bt709",
    "gamma22": 2.2,
    "gamma28": 2.8,
}
_NAMES = {"srgb": "sRGB", "bt709": "BT.709"}


def _name(curve: Curve) -> str:
    return _NAMES[curve] if isinstance(curve, str) else f"gamma {curve:g}"


def _spec(curve: Curve) -> str:
    return curve if isinstance(curve, str) else f"gamma:{curve:g}"


def parse_linearize(spec: Any) -> Curve | None:
    """Parse a ``linearize`` choice: ``"auto"``, ``"srgb"``, ``"bt709"``, a gamma, or None.

    ``"none"`` gives None; ``"gamma:G"`` the float G.

    Raises
    ------
    ParameterError
        For anything but :data:`LINEARIZE_CHOICES`, or a gamma that is not a number > 0.
    """
    if spec in ("auto", "srgb", "bt709"):
        return str(spec)
    if spec == "none":
        return None
    if isinstance(spec, str) and spec.startswith("gamma:"):
        try:
            g = float(spec[len("gamma:") :])
        except ValueError:
            g = math.nan
        if not (math.isfinite(g) and g > 0):
            raise ParameterError(f"linearize {spec!r}: G of gamma:G must be a number > 0")
        return g
    raise one_of("linearize", spec, ("auto", "srgb", "bt709", "none"), more="or gamma:G (G > 0)")


def _decoder(curve: Curve) -> Callable[[npt.NDArray[np.float64]], npt.ArrayLike]:
    import colour  # seconds to import: only when a curve is applied

    if curve == "srgb":
        return colour.models.eotf_sRGB
    if curve == "bt709":
        return colour.models.oetf_inverse_BT709
    return lambda v: colour.gamma_function(v, float(curve))


def decoding_table(curve: Curve, *, top: int) -> npt.NDArray[np.float64]:
    """Linear light of every code 0 .. ``top`` (code ``top`` decodes to 1), by colour-science."""
    v = np.arange(top + 1, dtype=np.float64) / top
    table = np.asarray(_decoder(curve)(v), dtype=np.float64)
    table.setflags(write=False)
    return table


def render_record(path: Path) -> dict[str, Any] | None:
    """What the ``run.json`` beside a video says about it (its ``outputs`` entry), if anything.

    A render folder's videos sit beside its record; a copy elsewhere, or a record that cannot
    be read, says nothing (the stream's own tag still counts).
    """
    record = path.parent / "run.json"
    try:
        if not record.is_file():
            return None
        text = read_text(record, what="render record", limit=MAX_TEXT_FILE_BYTES)
        run = json.loads(text)
        entry = run["outputs"][path.name]
        display = run["scene"]["output"]
    except (OSError, ValueError, KeyError, TypeError, RecursionError):  # InputError: an OSError
        return None
    if run.get("kind") != "flickervideo render" or not isinstance(entry, dict):
        return None
    return {**entry, "_display": display}


def _record_curve(record: dict[str, Any]) -> Curve | None:
    """The curve a render's video was made with; None for linear codes (FFV1, ``linear``)."""
    transfer = record.get("transfer")
    if record.get("codec") == "ffv1" or transfer in (None, "linear"):
        return None
    return transfer if isinstance(transfer, str) else float(transfer)


def _clip_free(record: dict[str, Any] | None, top: int) -> str | None:
    """Why the code maximum of a render's au video is no clipping, or None if it may be."""
    if record is None:
        return None
    display = record["_display"] if isinstance(record.get("_display"), dict) else {}
    auto = (display.get("display") or {}).get("white") == "auto"
    if "display_white_au" in record and auto:
        white = record["display_white_au"]
    elif "white_au" in record and auto and display.get("lossless_white") is None:
        white = record["white_au"]
    else:
        return None
    return (
        f"code {top} is not clipping here: the render mapped the largest signal its scene can "
        f"reach ({white:g} au, output.display.white auto in run.json) to code {top}"
    )


def _shown(known: Curve | str) -> str:
    """A curve's name for messages; a tag this module does not decode by its tag name."""
    return _name(known) if isinstance(known, float) or known in _NAMES else str(known)


def _decide(
    choice: Curve | None,
    known: Curve | str | None,
    origin: str | None,
    *,
    tag: str | None,
    top: int,
) -> tuple[Curve | None, str | None, str | None, list[str]]:
    """(curve applied, what the values are, where that is known from, notes) for integer codes.

    ``known`` is what the input says its codes are: a decodable curve, ``"linear"``, the name of
    a tag this module does not decode, or None (unknown).
    """
    wheres = {"tag": f"the stream's transfer tag, {tag}", "run.json": "the render's run.json"}
    where = wheres.get(origin or "", "")
    decodable = isinstance(known, float) or known in _NAMES
    done = f"codes decoded to linear light (code {top} = 1) pixel by pixel before the ROI means"
    if choice not in ("auto", None):  # an explicit curve, whatever the input says
        curve: Curve = choice
        notes = [f"linearized: {_name(curve)} {done}; the curve from --linearize {_spec(curve)}"]
        if known is not None and known != curve:
            notes.append(f"--linearize {_spec(curve)} overrides {where} ({_shown(known)})")
        return curve, _spec(curve), "--linearize", notes
    if known is None:
        unknown = (
            "transfer unknown (no transfer tag read from the input): metrics on the codes as "
            "they are; if they are display-encoded, --linearize srgb, bt709 or gamma:G decodes "
            "them"
        )
        return None, None, None, [unknown] if choice == "auto" else []
    if known == "linear":
        return None, "linear", origin, []
    if choice == "auto" and decodable:
        notes = [f"linearized: {_name(known)} {done}; the curve from {where}"]
        return known, _spec(known), origin, notes
    fix = (
        "--linearize auto decodes them" if decodable
        else "flickervideo decodes sRGB, BT.709 and gamma curves; --linearize gamma:G for a "
        "power law"
    )  # fmt: skip
    note = (
        f"display-encoded ({_shown(known)}): metrics on codes, not on linear light, so FMI, FDI "
        f"and MMP differ from the light's (the curve from {where}; {fix})"
    )
    return None, _spec(known) if decodable else str(known), origin, [note]


class MeasuredSource(FrameSource):
    """An input's frames as ``measure`` reads them: decoded to linear light, or as they are.

    Parameters
    ----------
    inner : FrameSource
        The frames (:func:`~flickervideo.io.open_frames`).
    linearize : {"auto", "srgb", "bt709", "gamma:G", "none"}
        The decoding (module docstring).

    Attributes
    ----------
    curve : str, float or None
        The curve the frames are decoded with (None: they are measured as they are).
    transfer : str or None
        What the input's values are known to be: ``"linear"``, a curve (``"srgb"``,
        ``"bt709"``, ``"gamma:2.2"``, the codes' before decoding), a tag's name, or None.
    transfer_from : str or None
        Where that is known from: ``"tag"``, ``"run.json"``, ``"--linearize"``, ``"float"``.
    clip_free : str or None
        Why the input's code maximum is not clipping (a render's au video), or None.
    notes : list of str
        What a reader of the numbers must know about the values.
    saturation_level : float or None
        The input's, decoded (1.0 for decoded codes).

    Raises
    ------
    ParameterError
        For a bad ``linearize``, or a curve asked of float frames (they hold no codes).
    """

    def __init__(self, inner: FrameSource, *, linearize: str = DEFAULT_LINEARIZE) -> None:
        for attr in ("kind", "path", "fps", "height", "width", "channel", "channels", "names"):
            setattr(self, attr, getattr(inner, attr))
        self.attributes = inner.attributes
        self.transfer_tag = inner.transfer_tag
        self.inner = inner
        self.linearize = linearize
        choice = parse_linearize(linearize)
        record = render_record(Path(inner.path)) if inner.kind == "video" else None
        self._table: npt.NDArray[np.float64] | None = None
        self.clip_free: str | None = None
        self.curve: Curve | None = None
        self.transfer: str | None = "linear"
        self.transfer_from: str | None = "float"
        self.notes: list[str] = []
        level = inner.saturation_level
        if level is None:  # float frames: linear light already, no codes to decode
            if choice not in ("auto", None):
                raise ParameterError(
                    f"linearize {linearize!r} is invalid for {inner.path}: it holds float "
                    "frames, not codes; --linearize decodes the integer codes of a video, PNG "
                    "or TIFF"
                )
            self.saturation_level = None
            return
        top = round(level)
        known, origin = self._known(record)
        self.curve, self.transfer, self.transfer_from, self.notes = _decide(
            choice, known, origin, tag=self.transfer_tag, top=top
        )
        content = str((record or {}).get("content", ""))
        if "tone-mapped" in content:
            self.notes.append(
                f"the video is {content} (run.json): decoding its transfer curve gives the "
                "tone-mapped signal, not the sensor's; the render's EXR layers hold that"
            )
        if self.curve is not None:
            self._table = decoding_table(self.curve, top=top)
        self.clip_free = _clip_free(record, top)
        self.saturation_level = level if self._table is None else float(self._table[top])

    def _known(self, record: dict[str, Any] | None) -> tuple[Curve | str | None, str | None]:
        """What the codes are by the tag, else by the render record: a curve, "linear", None."""
        tag = self.transfer_tag
        if tag == "linear":
            return "linear", "tag"
        if tag in _TAG_CURVES:
            return _TAG_CURVES[tag], "tag"
        if tag not in (None, "unspecified"):
            return tag, "tag"  # a curve this module does not decode (PQ, HLG, log, ...)
        if record is not None:
            curve = _record_curve(record)
            return ("linear" if curve is None else curve), "run.json"
        return None, None

    @property
    def n_frames(self) -> int:
        """Number of frames (the input's)."""
        return self.inner.n_frames

    def __iter__(self) -> Iterator[FloatFrame]:
        """Yield the frames in order, decoded, each a new (R, C) float64 array."""
        for f in self.inner:
            yield self._decode(f)

    def frame(self, k: int) -> FloatFrame:
        """Return frame ``k`` (0-based), decoded."""
        return self._decode(self.inner.frame(k))

    def iter_channels(
        self, extra: tuple[str, ...] = ()
    ) -> Iterator[tuple[FloatFrame, dict[str, FloatFrame]]]:
        """Yield each decoded frame with the same frame's ``extra`` channels (EXR only, as is)."""
        for f, more in self.inner.iter_channels(extra):
            yield self._decode(f), more

    def render_run(self) -> dict[str, Any] | None:
        """The record the input carries in memory, if any (:meth:`FrameSource.render_run`)."""
        return self.inner.render_run()

    def _decode(self, frame: FloatFrame) -> FloatFrame:
        if self._table is None:
            return frame
        # the frames hold integer codes (decoded uint8/uint16 planes) in float64
        return self._table[frame.astype(np.intp)]

    def describe(self) -> dict[str, Any]:
        """The record of the values for ``metrics.json``."""
        return {
            "transfer_tag": self.transfer_tag,
            "transfer": self.transfer,
            "transfer_from": self.transfer_from,
            "linearize": self.linearize,
            "linearized": None if self.curve is None else _spec(self.curve),
        }

    def __repr__(self) -> str:
        return f"<MeasuredSource {self.inner!r} linearized={show(self.describe()['linearized'])}>"
