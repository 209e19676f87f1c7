"""Files read as YAML (scenes, sweeps, datasets), with the line of every key kept for messages.

Exports :func:`read_yaml`, :class:`Where` and :func:`check_document`, and the reader's limits
(:data:`MAX_DEPTH`, :data:`MAX_NODES`, :data:`MAX_ALIAS_NODES`, :data:`BAD_CHARACTERS`).
PyYAML's safe loader builds the document; a
subclass records the line (1-based, as editors show it) of every mapping, key and sequence, and
refuses duplicate keys and keys that are not names. :class:`Where` turns a key path of the
document (``("lights", 2, "source", "duty_cycle")``) into ``file:line: lights[2].source.duty_cycle``
for error messages, the path printed in the one dialect of :mod:`~flickervideo.config.keys`.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml

from .._checks import show
from .._files import MAX_TEXT_FILE_BYTES, read_text, show_path
from ..errors import SceneError
from .keys import Key, Named, find_named, format_key

__all__ = [
    "BAD_CHARACTERS",
    "MAX_ALIAS_NODES",
    "MAX_DEPTH",
    "MAX_NODES",
    "Where",
    "check_document",
    "read_yaml",
]


#: The characters no string of a document may hold, as a regular-expression class: control
#: characters but tab, line feed and carriage return, and lone surrogates (no encoding holds them).
BAD_CHARACTERS = r"\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f\ud800-\udfff"
_BAD = re.compile(f"[{BAD_CHARACTERS}]")

#: The deepest nesting of lists and mappings a document may have.
MAX_DEPTH = 64
#: The most nodes (scalars, lists, mappings) a document may have, each alias counted as the
#: nodes it repeats.
MAX_NODES = 100_000
#: The most nodes one alias may repeat.
MAX_ALIAS_NODES = 10_000


class _LimitError(yaml.MarkedYAMLError):
    """A document beyond the limits (depth, nodes, aliases): not a syntax error."""


class _LineLoader(yaml.SafeLoader):
    """Safe loader that records the line (1-based) of every mapping and key.

    It also counts, as it composes the document, the nodes (an alias as the nodes it repeats)
    and the nesting depth, and stops at :data:`MAX_NODES`, :data:`MAX_ALIAS_NODES` and
    :data:`MAX_DEPTH`, before the parser's recursion or an alias bomb's expansion costs anything.
    """

    def __init__(self, stream: str):
        super().__init__(stream)
        self.lines: dict[int, dict[str, int]] = {}
        self._nodes = 0
        self._chars = 0  # characters of the scalars, those that aliases repeat too
        self._depth = 0  # collections open around the node being composed
        self._deepest = 0  # the deepest depth reached inside the collection being composed
        self._seen: dict[int, tuple[int, int, int]] = {}  # id(node) -> (nodes, chars, depth)

    def compose_node(self, parent: Any, index: Any) -> Any:
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            target = self.anchors.get(event.anchor)
            if target is not None:
                self._alias(target, event)
            return super().compose_node(parent, index)
        nested = isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent))
        first, chars = self._nodes, self._chars
        self._count(1, len(event.value) if isinstance(event, yaml.ScalarEvent) else 0, event)
        self._depth += nested
        if self._depth > MAX_DEPTH:
            raise _LimitError(None, None, _TOO_DEEP, event.start_mark)
        outer, self._deepest = self._deepest, self._depth
        node = super().compose_node(parent, index)
        height = self._deepest - self._depth + nested
        self._seen[id(node)] = (self._nodes - first, self._chars - chars, height)
        self._depth -= nested
        self._deepest = max(outer, self._deepest)
        return node

    def _count(self, nodes: int, chars: int, event: Any) -> None:
        self._nodes += nodes
        self._chars += chars
        if self._nodes > MAX_NODES:
            problem = f"more than {MAX_NODES} values, keys, lists and mappings"
        elif self._chars > MAX_TEXT_FILE_BYTES:
            problem = f"more than {MAX_TEXT_FILE_BYTES} characters of values"
        else:
            return
        if isinstance(event, yaml.AliasEvent):
            problem = f"aliases repeat values to {problem}"
        raise _LimitError(None, None, f"the document holds {problem}", event.start_mark)

    def _alias(self, target: Any, event: Any) -> None:
        """Count the nodes and characters an alias repeats, and the depth it reaches."""
        if id(target) not in self._seen:
            raise _LimitError(
                None,
                None,
                "an alias inside the value it names (a recursive value)",
                event.start_mark,
            )
        nodes, chars, depth = self._seen[id(target)]
        if nodes > MAX_ALIAS_NODES:
            raise _LimitError(
                None,
                None,
                f"an alias repeating {nodes} values, keys, lists and mappings; at most "
                f"{MAX_ALIAS_NODES} may be repeated",
                event.start_mark,
            )
        self._count(nodes, chars, event)
        self._deepest = max(self._deepest, self._depth + depth)
        if self._deepest > MAX_DEPTH:
            raise _LimitError(None, None, _TOO_DEEP, event.start_mark)


_TOO_DEEP = f"lists and mappings nested more than {MAX_DEPTH} deep"


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    loader.flatten_mapping(node)
    out: dict[Any, Any] = {}
    lines = {"": node.start_mark.line + 1}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, (str, int, float, bool)) or key is None:
            raise yaml.constructor.ConstructorError(
                None, None, f"mapping keys must be names, got {show(key)}", key_node.start_mark
            )
        if key in out:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {show(key)}", key_node.start_mark
            )
        out[key] = loader.construct_object(value_node, deep=True)
        lines[str(key)] = key_node.start_mark.line + 1
    loader.lines[id(out)] = lines
    return out


def _construct_sequence(loader: _LineLoader, node: yaml.SequenceNode) -> list[Any]:
    out = [loader.construct_object(child, deep=True) for child in node.value]
    lines = {"": node.start_mark.line + 1}  # and each item's: a number has no id of its own
    lines.update((str(i), child.start_mark.line + 1) for i, child in enumerate(node.value))
    loader.lines[id(out)] = lines
    return out


def _construct_int(loader: _LineLoader, node: yaml.ScalarNode) -> int:
    try:
        return int(loader.construct_yaml_int(node))
    except ValueError:  # beyond Python's limit of 4300 digits for int('...')
        raise _LimitError(
            None,
            None,
            f"an integer of {len(node.value)} characters: at most {sys.get_int_max_str_digits()} "
            "digits are read",
            node.start_mark,
        ) from None


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)
_LineLoader.add_constructor("tag:yaml.org,2002:int", _construct_int)


class Where:
    """Where the values of a document sit: its file and the line of each key.

    Parameters
    ----------
    file : str or None
        The file name shown in messages (``None``: ``what``).
    root : object
        The parsed document (the very objects whose lines were recorded).
    lines : mapping of id -> {key: line}, optional
        What :func:`read_yaml` recorded; empty for a document built in code.
    what : str
        What the document is, for messages without a file (``scene``, ``sweep``).
    """

    def __init__(
        self,
        file: str | None,
        root: Any,
        lines: Mapping[int, Mapping[str, int]] | None = None,
        *,
        what: str = "scene",
    ):
        self.file = file
        self.what = what
        self.root = root
        self._lines = lines or {}

    def _line_of(self, node: Any, key: Key | None = None) -> int | None:
        entry = self._lines.get(id(node))
        if entry is None:
            return None
        return entry.get("" if key is None else str(key), entry.get(""))

    def walk(self, parts: Iterable[Key | Named]) -> tuple[Any, int | None]:
        """The value at a key path (``None`` where it stops) and the line of its deepest key."""
        node, line = self.root, self._line_of(self.root)
        for key in parts:
            if isinstance(key, Named):  # an item by its name: its index (-1: none, stop here)
                index = find_named(node, key)
                key = -1 if index is None else index
            if isinstance(node, dict) and key in node:
                line = self._line_of(node, key) or line
                node = node[key]
            elif isinstance(node, list) and isinstance(key, int) and 0 <= key < len(node):
                line = self._line_of(node, key) or line
                node = node[key]
                line = self._line_of(node) or line
            else:
                if isinstance(node, dict):
                    line = self._line_of(node) or line
                return None, line
        return node, line

    def error(
        self,
        parts: Iterable[Key | Named],
        message: str,
        *,
        line: Iterable[Key | Named] | None = None,
    ) -> SceneError:
        """``file:line: path: message`` for the key path ``parts``.

        The line is that of the deepest key of ``parts`` found in the file, or of ``line``
        (another key path) when given.
        """
        parts = list(parts)
        _, found = self.walk(parts if line is None else list(line))
        where = self.file or self.what
        if found is not None:
            where += f":{found}"
        path = format_key(parts)
        return SceneError(
            f"{where}: {path}: {message}" if path else f"{where}: {message}",
            param=path or None,
            detail=message,
        )


def read_yaml(path: Path, *, what: str = "scene") -> tuple[Any, Where]:
    """Parse a YAML file safely; return the document and where its keys sit.

    ``what`` names the document in messages (``scene file not found``, ``sweep file ...``). Only a
    regular file of at most 16 MB is read (:data:`~flickervideo._files.MAX_TEXT_FILE_BYTES`);
    the document may nest at most :data:`MAX_DEPTH` deep and hold at most :data:`MAX_NODES`
    nodes, aliases counted as what they repeat; its strings are checked by
    :func:`check_document`.

    Raises
    ------
    InputError
        When the file cannot be read (missing, not a regular file, too large) or is not UTF-8
        text.
    SceneError
        For a file that holds control characters, a YAML syntax error (with
        its line and column), a document beyond the limits, a duplicate key or a key that is not
        a name.
    """
    shown = show_path(path)
    text = read_text(
        path, what=f"{what} file", limit=MAX_TEXT_FILE_BYTES, missing=f"{what} file not found"
    )
    loader: _LineLoader | None = None
    try:
        loader = _LineLoader(text)  # the reader refuses control characters here
        data = loader.get_single_data()
        lines = loader.lines
    except yaml.reader.ReaderError as exc:
        raise SceneError(_control_character(text, exc.position, shown)) from None
    except _LimitError as exc:
        raise SceneError(f"{_at(shown, exc.problem_mark)}: {exc.problem}") from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = _cut(exc.problem or exc.context or "invalid YAML")
        raise SceneError(f"{_at(shown, mark)}: YAML syntax error: {problem}") from None
    except yaml.YAMLError as exc:
        raise SceneError(f"{shown}: YAML error: {_cut(str(exc))}") from None
    except RecursionError:  # not reached within MAX_DEPTH; a last guard
        raise SceneError(f"{shown}: {_TOO_DEEP}") from None
    finally:
        if loader is not None:
            loader.dispose()
    where = Where(shown, data, lines, what=what)
    check_document(data, where)
    return data, where


def _control_character(text: str, position: int, shown: str) -> str:
    line = text.count("\n", 0, position) + 1
    column = position - (text.rfind("\n", 0, position) + 1) + 1
    code = ord(text[position]) if 0 <= position < len(text) else 0
    return (
        f"{shown}:{line}:{column}: not a text file: control character U+{code:04X} (a YAML file "
        "may hold tabs, line breaks and printable characters)"
    )


def _at(shown: str, mark: Any) -> str:
    return f"{shown}:{mark.line + 1}:{mark.column + 1}" if mark else shown


def _cut(text: str, limit: int = 120) -> str:
    """A YAML error's wording on one line, cut (it may quote the file)."""
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def check_document(data: Any, where: Where) -> None:
    """Refuse what no key of a document may hold, wherever it is (keys and values alike).

    A string with a control character (but tab and line breaks) or a lone surrogate (which no
    file encoding holds: it could not be written to an EXR header or a JSON record), and lists
    and mappings nested more than :data:`MAX_DEPTH` deep (a document built in code may even
    hold itself).

    Raises
    ------
    SceneError
        ``file:line: key.path: ...`` for the first such value (or key).
    """
    stack: list[tuple[Any, tuple[Key, ...]]] = [(data, ())]
    done: set[int] = set()
    while stack:
        value, parts = stack.pop()
        if id(value) in done:
            continue  # a value met again through an alias is checked once
        if isinstance(value, str):
            done.add(id(value))
            _check_text(value, parts, where, key=False)
            continue
        if not isinstance(value, (dict, list)):
            continue
        done.add(id(value))
        if len(parts) >= MAX_DEPTH:
            raise where.error(list(parts), f"lists and mappings nested more than {MAX_DEPTH} deep")
        items = value.items() if isinstance(value, dict) else enumerate(value)
        for key, item in items:
            if isinstance(value, dict) and isinstance(key, str):
                _check_text(key, (*parts, key), where, key=True)
            stack.append((item, (*parts, key)))


def _check_text(text: str, parts: tuple[Key, ...], where: Where, *, key: bool) -> None:
    bad = _BAD.search(text)
    if bad is None:
        return
    code = ord(bad.group())
    what = (
        "a lone surrogate, which no text encoding holds"
        if 0xD800 <= code <= 0xDFFF
        else ("a control character (only tab and line breaks are allowed)")
    )
    where_ = "the key" if key else "the text"
    raise where.error(
        list(parts), f"{where_} holds U+{code:04X} at character {bad.start() + 1}: {what}"
    )
