"""The page itself: a self-contained HTML document with inline CSS, JS and images.

Exports :class:`Page`, :func:`table`, :func:`facts`, :func:`figure`, :func:`png_uri` and
:func:`cell`. Everything the page needs is inside it (the stylesheet and script of
``assets/``, images as ``data:`` URIs) except videos, which it references by a relative path
beside it. Text is escaped once, here: callers pass plain strings, and markup only through these
helpers.
"""

from __future__ import annotations

import base64
import html
import math
import numbers
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from importlib import resources
from typing import Any

__all__ = ["Cell", "Page", "cell", "esc", "facts", "figure", "notes", "png_uri", "table"]


def _asset(name: str) -> str:
    return (resources.files(__package__) / "assets" / name).read_text(encoding="utf-8")


def esc(text: Any) -> str:
    """``text`` as HTML text (quotes escaped too: safe in attributes)."""
    return html.escape(str(text), quote=True)


def png_uri(data: bytes) -> str:
    """A PNG's bytes as a ``data:`` URI, for an inline image."""
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


@dataclass(frozen=True)
class Cell:
    """A table cell: its text, the value it sorts by, CSS classes, and a link (a relative URL)."""

    text: str
    sort: str = ""
    classes: str = ""
    href: str = ""


def cell(value: Any, *, digits: int = 4, classes: str = "") -> Cell:
    """A table cell of a number (``digits`` significant), a flag, a string or a missing value."""
    if hasattr(value, "item") and not isinstance(value, str):  # a numpy scalar: its Python value
        value = value.item()
    if value is None or (isinstance(value, numbers.Real) and not math.isfinite(float(value))):
        return Cell("\u2013", "", f"na {classes}".strip())
    if isinstance(value, bool):
        return Cell(
            "yes" if value else "no",
            str(int(value)),
            f"{'flag-yes' if value else ''} {classes}".strip(),
        )
    if isinstance(value, numbers.Integral):  # ids and counts: every digit
        return Cell(str(int(value)), str(int(value)), classes)
    if isinstance(value, numbers.Real):
        return Cell(f"{float(value):.{digits}g}", repr(float(value)), classes)
    return Cell(str(value), "", f"text {classes}".strip())


def table(
    headers: Sequence[str],
    rows: Iterable[Sequence[Cell | Any]],
    *,
    sortable: bool = True,
    caption: str | None = None,
    table_id: str | None = None,
) -> str:
    """A data table; cells that are not :class:`Cell` go through :func:`cell`.

    The table scrolls in its own box when it is wider than the page (or taller than most of the
    window: the box's scroll bar stays in view), its first column and header fixed; the
    caption goes below the box, as wide as the page, so that no part of it is cut off.
    """
    head = "".join(
        f'<th scope="col"{" class=text" if i == 0 else ""}>{esc(h)}</th>'
        for i, h in enumerate(headers)
    )
    body = []
    for row in rows:
        tds = []
        for c in row:
            c = c if isinstance(c, Cell) else cell(c)
            attrs = f' class="{c.classes}"' if c.classes else ""
            attrs += f' data-v="{esc(c.sort)}"' if c.sort else ""
            text = f'<a href="{esc(c.href)}">{esc(c.text)}</a>' if c.href else esc(c.text)
            tds.append(f"<td{attrs}>{text}</td>")
        body.append("<tr>" + "".join(tds) + "</tr>")
    ident = f' id="{esc(table_id)}"' if table_id else ""
    sort = " data-sortable" if sortable else ""
    cap = f'<p class="hint caption">{esc(caption)}</p>' if caption else ""
    return (
        f'<div class="table"><div class="scroll"><table class="data"{ident}{sort}><thead><tr>'
        f"{head}</tr></thead><tbody>{''.join(body)}</tbody></table></div>{cap}</div>"
    )


def facts(items: Iterable[tuple[str, Any]]) -> str:
    """A definition list of (name, value) pairs; values of None are left out."""
    rows = "".join(f"<dt>{esc(k)}</dt><dd>{esc(v)}</dd>" for k, v in items if v is not None)
    return f'<dl class="facts">{rows}</dl>'


def notes(lines: Sequence[str]) -> str:
    """A highlighted list of notes (what the reader must know to read the numbers)."""
    if not lines:
        return ""
    return '<ul class="notes">' + "".join(f"<li>{esc(n)}</li>" for n in lines) + "</ul>"


def figure(uri: str, caption: str, *, alt: str | None = None, attrs: str = "") -> str:
    """An inline image (``data:`` URI) with its caption."""
    alt_text = esc(alt or caption)
    return (
        f'<figure{attrs}><img src="{uri}" alt="{alt_text}">'
        f"<figcaption>{esc(caption)}</figcaption></figure>"
    )


@dataclass
class Page:
    """A report page being assembled: a title, a lead, and sections in order."""

    title: str
    lead: str = ""
    sections: list[tuple[str, str, str]] = field(default_factory=list)  # (id, heading, html)

    def add(self, ident: str, heading: str, body: str) -> None:
        """Append a section (``body`` is HTML made with this module's helpers)."""
        self.sections.append((ident, heading, body))

    def html(self, *, footer: str = "") -> str:
        """The whole document."""
        toc = "".join(f'<a href="#{esc(i)}">{esc(h)}</a>' for i, h, _ in self.sections)
        parts = [
            "<!DOCTYPE html>",
            '<html lang="en"><head><meta charset="utf-8">',
            '<meta name="viewport" content="width=device-width, initial-scale=1">',
            '<meta name="color-scheme" content="light dark">',
            f"<title>{esc(self.title)}</title>",
            f"<style>{_asset('report.css')}</style></head><body><main>",
            f"<header><h1>{esc(self.title)}</h1>",
            f'<p class="lead">{esc(self.lead)}</p>' if self.lead else "",
            f'<nav class="toc">{toc}</nav></header>',
        ]
        for ident, heading, body in self.sections:
            parts.append(f'<section id="{esc(ident)}" tabindex="-1"><h2>{esc(heading)}</h2>')
            parts.append(body)
            parts.append("</section>")
        parts.append(f"<footer>{esc(footer)}</footer>" if footer else "")
        parts.append(f"</main><script>{_asset('report.js')}</script></body></html>")
        return "\n".join(p for p in parts if p)
