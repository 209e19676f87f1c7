"""Files a user names, read safely: only regular files, of a limited size, checked first.

Exports :func:`read_input_file` (the bytes of a scene, sweep or CSV file), :func:`read_text`
(the same, decoded as UTF-8, a binary file refused with the line of its first bad byte),
:func:`check_input_file` (the same checks for a file a library opens by its path: a background
image), :func:`show_path` (a path for messages, cut and on one line) and the size caps
:data:`MAX_TEXT_FILE_BYTES` and :data:`MAX_IMAGE_FILE_BYTES`.

Only a regular file is read: a FIFO would block, a device such as ``/dev/zero`` never ends. The
kind and size of a file are checked with ``stat`` before it is opened, the file is opened
non-blocking and checked again (``fstat``: the file opened is the file checked), and the read
stops one byte past the cap should the file grow meanwhile. Every refusal is an
:class:`~flickervideo.errors.InputError` ``"{path}: cannot read the {what}: {why}"`` that never
quotes the file's content.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable

from .errors import InputError

__all__ = [
    "MAX_IMAGE_FILE_BYTES",
    "MAX_TEXT_FILE_BYTES",
    "PATH_LIMIT",
    "check_input_file",
    "read_input_file",
    "read_text",
    "show_path",
]

#: The most characters of a file path a message shows (:func:`show_path`).
PATH_LIMIT = 160
#: The largest scene file, sweep file or CSV (waveform, spectrum, QE, filter) read: 16 MiB.
MAX_TEXT_FILE_BYTES = 16 * 2**20
#: The largest background image file read: 256 MiB.
MAX_IMAGE_FILE_BYTES = 256 * 2**20

_Refuse = Callable[[str], InputError]


def show_path(path: str | os.PathLike[str] | bytes, *, limit: int = PATH_LIMIT) -> str:
    """A file path for messages: whole if short, else its end (the file's name) after ``...``.

    Control characters and the like are escaped, so the message stays one line; a path that is
    not valid UTF-8 shows its undecodable bytes escaped.
    """
    text = os.fspath(path)
    if not isinstance(text, str):
        text = os.fsdecode(text)
    if not text.isprintable():
        text = repr(text)[1:-1]  # also the undecodable bytes, as surrogates (\udcff)
    return text if len(text) <= limit else "..." + text[-(limit - 3) :]


def check_input_file(
    path: str | os.PathLike[str], *, what: str, limit: int, missing: str | None = None
) -> None:
    """Check, without opening it, that ``path`` is a regular file of at most ``limit`` bytes.

    For a file that a library opens by its path (an image decoder). Parameters and errors as
    :func:`read_input_file`.
    """
    refuse = _refuser(path, what)
    _check_regular(_stat(path, refuse, missing), refuse, limit)


def read_input_file(
    path: str | os.PathLike[str], *, what: str, limit: int, missing: str | None = None
) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes, checked before it is read.

    Parameters
    ----------
    path : path-like
    what : str
        What the file is, for messages (``"scene file"``, ``"waveform CSV"``).
    limit : int
        The largest size allowed, bytes.
    missing : str, optional
        The message for a file that does not exist (default: ``cannot read the {what}: ...``).

    Returns
    -------
    bytes
        The whole file.

    Raises
    ------
    InputError
        ``"{path}: cannot read the {what}: {why}"`` (or ``"{path}: {missing}"``): a missing or
        unreadable file, a directory, FIFO, device or socket, a file larger than ``limit``.
    """
    refuse = _refuser(path, what)
    _check_regular(_stat(path, refuse, missing), refuse, limit)  # before opening: a FIFO blocks
    flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise refuse(_why(exc)) from None
    chunks: list[bytes] = []
    size = 0
    try:
        _check_regular(os.fstat(fd), refuse, limit)  # the file opened is the file checked
        while size <= limit:
            chunk = os.read(fd, min(limit + 1 - size, 1 << 20))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise refuse(_why(exc)) from None
    finally:
        os.close(fd)
    if size > limit:
        raise refuse(f"it grew beyond {_bytes(limit)}, the most allowed")
    return b"".join(chunks)


def read_text(
    path: str | os.PathLike[str], *, what: str, limit: int, missing: str | None = None
) -> str:
    """The text of a regular UTF-8 file of at most ``limit`` bytes (:func:`read_input_file`).

    Raises
    ------
    InputError
        As :func:`read_input_file`, and ``"{path}:{line}: the {what} is not UTF-8 text (byte
        0x.. at column N)"`` for a binary file (the byte's value, never the line's content).
    """
    raw = read_input_file(path, what=what, limit=limit, missing=missing)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        column = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise InputError(
            f"{show_path(path)}:{line}: the {what} is not UTF-8 text (byte "
            f"0x{raw[exc.start]:02x} at column {column})"
        ) from None


def _refuser(path: str | os.PathLike[str], what: str) -> _Refuse:
    shown = show_path(path)

    def refuse(why: str) -> InputError:
        return InputError(f"{shown}: cannot read the {what}: {why}")

    return refuse


def _stat(path: str | os.PathLike[str], refuse: _Refuse, missing: str | None) -> os.stat_result:
    try:
        return os.stat(path)
    except FileNotFoundError as exc:
        if missing:
            raise InputError(f"{show_path(path)}: {missing}") from None
        raise refuse(_why(exc)) from None
    except (OSError, ValueError) as exc:  # ValueError: a NUL in the path
        raise refuse(_why(exc)) from None


_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _check_regular(st: os.stat_result, refuse: _Refuse, limit: int) -> None:
    if not stat.S_ISREG(st.st_mode):
        kind = next((name for test, name in _KINDS if test(st.st_mode)), "not a file")
        raise refuse(f"not a regular file ({kind})")
    if st.st_size > limit:
        raise refuse(f"{_bytes(st.st_size)}, more than the {_bytes(limit)} allowed")


def _why(exc: Exception) -> str:
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    if isinstance(exc, ValueError):
        return "the path holds a NUL character"
    return type(exc).__name__


def _bytes(n: int) -> str:
    """``16 MiB`` for a whole number of MiB, else ``16777217 bytes``: never a rounded size."""
    return f"{n // 2**20} MiB" if n and n % 2**20 == 0 else f"{n} bytes"
