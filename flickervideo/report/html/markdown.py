"""The Markdown the tool writes (``summary.md``), as HTML for a report page.

Exports :func:`markdown_html`. Not a general Markdown parser: it reads the subset the tool's
own summaries use (CommonMark's ATX headings ``#``, paragraphs, ``-`` lists with indented
continuation lines, GitHub-style pipe tables with their ``| --- |`` line, and inline code,
``**strong**`` and ``*emphasis*``), so that a page needs no Markdown library, which the package
does not depend on. Every piece of text is escaped before markup is added around it.
"""

from __future__ import annotations

import re

from .page import Cell, esc, table

__all__ = ["markdown_html"]

_HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
_ITEM = re.compile(r"^[-*]\s+(.*)$")
_RULE = re.compile(r"^\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)*\|?\s*$")
_STRONG = re.compile(r"\*\*(.+?)\*\*")
_EM = re.compile(r"(?<![\w*])\*(?!\s)(.+?)(?<!\s)\*(?![\w*])")


def _inline(text: str) -> str:
    """Escaped text with code spans, strong and emphasis made markup (code left as it is)."""
    parts = text.split("`")
    if len(parts) % 2 == 0:  # an unmatched backtick is a character
        parts[-2:] = ["`".join(parts[-2:])]
    out = []
    for i, part in enumerate(parts):
        if i % 2:
            out.append(f"<code>{esc(part)}</code>")
        else:
            s = _STRONG.sub(r"<strong>\1</strong>", esc(part))
            out.append(_EM.sub(r"<em>\1</em>", s))
    return "".join(out)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _table(lines: list[str]) -> str:
    head = _cells(lines[0])
    rows = [_cells(line) for line in lines[2:]]
    return table(head, [[Cell(c, classes="text" if j == 0 else "") for j, c in enumerate(r)]
                        for r in rows], sortable=False)  # fmt: skip


def markdown_html(text: str, *, shift: int = 0) -> str:
    """``text`` (Markdown, the subset of the module docstring) as HTML.

    ``shift`` moves every heading down that many levels (``#`` becomes ``<h3>`` with 2), so a
    document's own title fits under a page section's heading.
    """
    out: list[str] = []
    para: list[str] = []
    items: list[str] = []
    lines = text.splitlines()

    def flush() -> None:
        if para:
            out.append(f"<p>{_inline(' '.join(para))}</p>")
            para.clear()
        if items:
            out.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in items) + "</ul>")
            items.clear()

    i = 0
    while i < len(lines):
        line = lines[i]
        stripped = line.strip()
        heading = _HEADING.match(stripped)
        item = _ITEM.match(stripped) if not line.startswith((" ", "\t")) else None
        if not stripped:
            flush()
        elif heading:
            flush()
            level = min(len(heading.group(1)) + shift, 6)
            out.append(f"<h{level}>{_inline(heading.group(2))}</h{level}>")
        elif stripped.startswith("|") and i + 1 < len(lines) and _RULE.match(lines[i + 1]):
            flush()
            block = [line, lines[i + 1]]
            i += 2
            while i < len(lines) and lines[i].strip().startswith("|"):
                block.append(lines[i])
                i += 1
            out.append(_table(block))
            continue
        elif item:
            if para:
                flush()
            items.append(item.group(1))
        elif items and line.startswith((" ", "\t")):  # an item's continuation line
            items[-1] += " " + stripped
        else:
            if items:
                flush()
            para.append(stripped)
        i += 1
    flush()
    return "\n".join(out)
