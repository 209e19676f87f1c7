"""``flickervideo plot [SCENE] [-o FILE|DIR]``: draw a scene's timing diagram.

Without SCENE it draws the default scene, the one ``render`` renders without one.

The format is chosen by the file's extension (:data:`FORMATS`); ``-o`` naming a folder (an
existing one, or a path ending in ``/``) writes ``<scene name>_timing.png`` into it. An existing
file is replaced only when it is an earlier plot (it carries flickervideo's signature in its
metadata) or with ``--overwrite``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..errors import InputError
from ._args import names

__all__ = ["DESCRIPTION", "FORMATS", "HELP", "add_arguments", "run"]

#: The extensions ``-o`` may have, and matplotlib's format for each.
FORMATS = {
    ".png": "png",
    ".jpg": "jpg",
    ".jpeg": "jpg",
    ".svg": "svg",
    ".pdf": "pdf",
    ".eps": "eps",
    ".tif": "tiff",
    ".tiff": "tiff",
    ".webp": "webp",
}
#: The mark written into a plot's metadata, by which a later run recognises it as its own.
_SIGNATURE = b"flickervideo timing diagram"

HELP = "draw a scene's timing diagram (PNG, SVG, PDF, JPEG, ...)"
DESCRIPTION = (
    "Draw each light's waveform over a few frames with the exposure windows (every exposure of "
    "an HDR sensor) of the first and last rows it covers shaded, above the exposure windows of "
    "a selection of rows drawn as bars. It starts at the scene's first measured frame "
    "(measure.start_frame), where its lights flicker, unless --start-ms says otherwise."
)


def rows(text: str) -> int | tuple[int, ...]:
    """``9`` (a count of rows, spread from top to bottom) or ``0,540,1079`` (those rows)."""
    try:
        if "," not in text:
            return int(text)
        return tuple(int(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a number of rows N or the rows R1,R2,..., got {text!r}"
        ) from None


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument(
        "scene",
        nargs="?",
        default=None,
        metavar="SCENE",
        help="scene file, or a shipped scene's name (flickervideo scenes lists them; default: "
        "p2020_chart, as render)",
    )
    p.add_argument(
        "-o",
        "--output",
        default=None,
        metavar="FILE|DIR",
        help="the figure's file; the extension chooses the format (png, jpg, svg, pdf, eps, "
        "tif, webp); a folder gets <scene name>_timing.png (default: "
        "outputs/<scene name>_timing.png)",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace FILE even if it is not an earlier timing diagram",
    )
    p.add_argument("--frames", type=int, default=3, help="frame periods shown (default 3)")
    p.add_argument(
        "--start-ms",
        type=float,
        default=None,
        metavar="T",
        help="start with the first frame whose exposure starts at or after T ms, on the "
        "scene's time axis (default: the first measured frame, measure.start_frame)",
    )
    p.add_argument(
        "--lights",
        type=names,
        default=None,
        metavar="NAME,...",
        help="the lights to draw, by name, and 'background' (default: the first few; the "
        "title says how many of how many)",
    )
    p.add_argument(
        "--rows",
        type=rows,
        default=9,
        metavar="N|R1,R2,...",
        help="the rows whose exposure windows the lower panel draws as bars: a number of rows "
        "spread from the top to the bottom (default 9), or the rows themselves, e.g. 0,540,1079 "
        "(each light's panel shades the first and last rows that light covers)",
    )
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Draw and write the figure."""
    from ..io.outdir import output_file
    from ..report import timing_diagram
    from ..scene import load_scene

    scene = load_scene(args.scene)
    out, fmt = _output(args.output, scene.name)
    fig = timing_diagram(
        scene, frames=args.frames, lights=args.lights, rows=args.rows, start_ms=args.start_ms
    )
    inputs = [] if scene.path is None else [scene.path]
    with (
        output_file(
            out, overwrite=args.overwrite, replaceable=_is_earlier_plot, inputs=inputs
        ) as tmp,
        open(tmp, "wb") as fh,
    ):
        fig.savefig(fh, dpi=110, format=fmt, **_signed(fmt))
    print(f"wrote {out}")
    return 0


def _output(given: str | None, scene_name: str) -> tuple[Path, str]:
    """The file to write and its matplotlib format, from ``-o``."""
    default = f"{scene_name}_timing.png"
    if given is None:
        return Path("outputs") / default, "png"
    out = Path(given)
    if given.endswith("/") or out.is_dir():
        return out / default, "png"
    fmt = FORMATS.get(out.suffix.lower())
    if fmt is None:
        allowed = ", ".join(FORMATS)
        shown = f"extension {out.suffix!r}" if out.suffix else "no extension"
        raise InputError(
            f"{given}: {shown}; the figure's format is chosen by it, one of {allowed} (or give "
            "a folder)"
        )
    return out, fmt


def _signed(fmt: str) -> dict[str, Any]:
    """The savefig keywords that put :data:`_SIGNATURE` into a file of format ``fmt``."""
    text = _SIGNATURE.decode()
    if fmt == "png":
        return {"metadata": {"Software": text}}
    if fmt in ("svg", "pdf", "eps"):
        return {"metadata": {"Creator": text}}
    if fmt == "jpg":
        return {"pil_kwargs": {"comment": _SIGNATURE}}
    return {}


def _is_earlier_plot(path: Path) -> bool:
    """Whether ``path`` is a regular file holding :data:`_SIGNATURE` near its start or end."""
    window = 1 << 16
    try:
        if not path.is_file() or path.is_symlink():
            return False
        with open(path, "rb") as fh:
            head = fh.read(window)
            fh.seek(max(fh.seek(0, 2) - window, 0))
            tail = fh.read(window)
    except OSError:
        return False
    return _SIGNATURE in head or _SIGNATURE in tail
