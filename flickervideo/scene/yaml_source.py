"""Scene files read as YAML, with the line of every key kept for messages.

Exports :func:`read_yaml` and :class:`Where`. PyYAML's safe loader builds the document; a
subclass records the line (1-based, as editors show it) of every mapping, key and sequence, and
refuses duplicate keys and keys that are not names. :class:`Where` turns a key path of the
document (``("lights", 2, "source", "duty_cycle")``) into ``file:line: lights[2].source.duty_cycle``
for error messages.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml

from ..errors import InputError, SceneError

__all__ = ["Where", "format_path", "parse_path", "read_yaml"]

Key = str | int


class _LineLoader(yaml.SafeLoader):
    """Safe loader that records the line (1-based) of every mapping and key."""

    lines: dict[int, dict[str, int]]


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    loader.flatten_mapping(node)
    out: dict[Any, Any] = {}
    lines = {"": node.start_mark.line + 1}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, (str, int, float, bool)) or key is None:
            raise yaml.constructor.ConstructorError(
                None, None, f"mapping keys must be names, got {key!r}", key_node.start_mark
            )
        if key in out:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        out[key] = loader.construct_object(value_node, deep=True)
        lines[str(key)] = key_node.start_mark.line + 1
    loader.lines[id(out)] = lines
    return out


def _construct_sequence(loader: _LineLoader, node: yaml.SequenceNode) -> list[Any]:
    out = [loader.construct_object(child, deep=True) for child in node.value]
    loader.lines[id(out)] = {"": node.start_mark.line + 1}
    return out


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


def format_path(parts: Iterable[Key]) -> str:
    """``("lights", 2, "source")`` as ``lights[2].source``."""
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def parse_path(param: str) -> list[Key]:
    """``"lights[1].duty_cycle"`` as ``["lights", 1, "duty_cycle"]``."""
    out: list[Key] = []
    for name in param.split("."):
        head, *indices = name.split("[")
        out.append(head)
        out.extend(int(i.rstrip("]")) for i in indices)
    return out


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

    def walk(self, parts: Iterable[Key]) -> tuple[Any, int | None]:
        """The value at a key path (``None`` where it stops) and the line of its deepest key."""
        node, line = self.root, self._line_of(self.root)
        for key in parts:
            if isinstance(node, dict) and key in node:
                line = self._line_of(node, key) or line
                node = node[key]
            elif isinstance(node, list) and isinstance(key, int) and 0 <= key < len(node):
                node = node[key]
                line = self._line_of(node) or line
            else:
                if isinstance(node, dict):
                    line = self._line_of(node) or line
                return None, line
        return node, line

    def error(
        self, parts: Iterable[Key], message: str, *, line: Iterable[Key] | None = None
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
        path = format_path(parts)
        return SceneError(
            f"{where}: {path}: {message}" if path else f"{where}: {message}",
            param=path or None,
            detail=message,
        )


def read_yaml(path: Path, *, what: str = "scene") -> tuple[Any, Where]:
    """Parse a YAML file safely; return the document and where its keys sit.

    ``what`` names the document in messages (``scene file not found``, ``sweep file ...``).

    Raises
    ------
    InputError
        When the file cannot be read.
    SceneError
        For a YAML syntax error (with its line and column), a duplicate key or a key that is
        not a name.
    """
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: {what} file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read the {what} file: {exc}") from None
    loader = _LineLoader(text)
    loader.lines = {}
    try:
        data = loader.get_single_data()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        problem = exc.problem or exc.context or "invalid YAML"
        raise SceneError(f"{where}: YAML syntax error: {problem}") from None
    except yaml.YAMLError as exc:
        raise SceneError(f"{path}: YAML error: {exc}") from None
    finally:
        loader.dispose()
    return data, Where(str(path), data, loader.lines, what=what)
