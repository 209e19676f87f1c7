"""Outputs that appear whole or not at all, one writer at a time, never over what is not theirs.

Exports :func:`output_folder` and :func:`output_file` (the two ways a command writes),
:func:`check_target`, :func:`publish`, :func:`remove_stale`, :func:`resolve_target`,
:func:`reserve`, :func:`protect`, :func:`no_space` and :class:`OutputKind`.

- The work is written into a hidden temporary folder beside the target
  (``.<name>.partial-XXXXXXXX``, :mod:`~flickervideo.io.atomic`) holding its owner's record; only
  when it completes is it swapped with the target in one rename (``renameat2`` with
  ``RENAME_EXCHANGE``; two renames where the system has none). A failed or interrupted run
  removes its temporary folder and leaves the target as it was.
- The target is locked for the whole run (:mod:`~flickervideo.io.locks`): a second run into it
  refuses, naming the first. Holding the lock, a run removes what killed runs left beside the
  target (temporary folders whose owner is gone).
- A target that holds something other than an earlier output of the same kind
  (:class:`OutputKind`) is refused unless ``overwrite`` is set; a target that holds an input
  of the command (the scene, the measured video, :func:`protect`) is refused always.
- A symbolic link is followed: the folder it points to is replaced, the link stays. A dangling
  link, the current folder (or one holding it), a mount point and a name longer than the file
  system allows are refused before anything is written.
- A full disk (``ENOSPC``, ``EDQUOT``, ``EFBIG``) anywhere inside the block becomes one
  :class:`~flickervideo.errors.InputError` naming the target (:func:`no_space`).
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import os
import shutil
from collections.abc import Callable, Iterable, Iterator
from contextvars import ContextVar
from pathlib import Path

from ..errors import InputError
from .atomic import hidden_name, hidden_pattern, name_max, temporary_name
from .interrupts import deferred
from .locks import OWNER, claim, hold, is_stale
from .outkind import OutputKind

__all__ = [
    "OutputKind",
    "check_target",
    "no_space",
    "output_file",
    "output_folder",
    "protect",
    "publish",
    "remove_stale",
    "reserve",
    "resolve_target",
]

PathLike = str | os.PathLike[str]

_PROTECTED: ContextVar[tuple[str, ...]] = ContextVar("flickervideo_protected", default=())
_SPACE = {
    errno.ENOSPC: "the disk is full",
    errno.EDQUOT: "the disk quota is used up",
    errno.EFBIG: "the disk is full or a file reached the size limit",
}
_SPACE_TEXT = {os.strerror(e): e for e in _SPACE}


@contextlib.contextmanager
def protect(paths: Iterable[PathLike]) -> Iterator[None]:
    """Inside the block, no output may replace any of ``paths`` (a command's inputs)."""
    token = _PROTECTED.set((*_PROTECTED.get(), *(os.fspath(p) for p in paths)))
    try:
        yield
    finally:
        _PROTECTED.reset(token)


def no_space(exc: BaseException) -> str | None:
    """What a full disk did, if ``exc`` (or one it came from or groups) is one; else ``None``."""
    seen: set[int] = set()
    todo: list[BaseException | None] = [exc]
    while todo:
        e = todo.pop()
        if e is None or id(e) in seen:
            continue
        seen.add(id(e))
        code = getattr(e, "errno", None)
        if code not in _SPACE:
            code = next((c for t, c in _SPACE_TEXT.items() if t in str(e)), None)
        if code is not None:
            return f"{_SPACE[code]} ({os.strerror(code)})"
        todo += [e.__cause__, e.__context__, *getattr(e, "exceptions", ())]  # groups too
    return None


def resolve_target(path: PathLike, *, folder: bool = True) -> Path:
    """The real path an output at ``path`` is written to; refuse the places no output may go.

    Raises
    ------
    InputError
        For a dangling symbolic link (or a loop), the current folder or one holding it, a mount
        point, and a name longer than the file system takes.
    """
    given = Path(path)
    real = Path(os.path.realpath(given))
    if os.path.islink(given) and not os.path.exists(real):
        raise InputError(
            f"{given}: is a symbolic link to {os.readlink(given)}, which does not exist; remove "
            "the link or choose another output"
        )
    cwd = Path(os.path.realpath(os.getcwd()))
    if folder and (real == cwd or real in cwd.parents):
        raise InputError(
            f"{given}: is the current folder or holds it; an output folder is replaced whole, "
            "so give a folder outside the current one"
        )
    if real.parent == real or os.path.ismount(real):
        raise InputError(
            f"{given}: is a mount point; an output is replaced by a rename beside it, which "
            "cannot cross file systems: give a folder inside it"
        )
    limit = name_max(real.parent)
    if len(os.fsencode(real.name)) > limit:
        raise InputError(
            f"{given}: the name is {len(os.fsencode(real.name))} bytes long; this file system "
            f"takes at most {limit}"
        )
    return real


def _check_inputs(given: Path, target: Path, inputs: Iterable[PathLike]) -> None:
    for p in (*(os.fspath(i) for i in inputs), *_PROTECTED.get()):
        r = Path(os.path.realpath(p))
        if r == target or target in r.parents:
            relation = "is" if r == target else "holds"
            raise InputError(
                f"{given}: {relation} an input of this command ({p}); choose another output"
            )


def check_target(
    path: PathLike,
    *,
    kind: OutputKind,
    overwrite: bool = False,
    inputs: Iterable[PathLike] = (),
    target: Path | None = None,
) -> Path:
    """Refuse an output folder that cannot be (re)placed; return its real path.

    Raises
    ------
    InputError
        When the target is a file, holds an input of the command, or is a non-empty folder that
        is not an earlier output of ``kind`` and ``overwrite`` is False (and for what
        :func:`resolve_target` refuses).
    """
    given = Path(path)
    target = resolve_target(given) if target is None else target
    if target.exists() and not target.is_dir():
        raise InputError(f"{given}: exists and is not a folder; choose another output folder")
    _check_inputs(given, target, inputs)
    if target.is_dir() and not overwrite:
        try:
            with os.scandir(target) as entries:
                empty = not any(entries)
        except OSError as exc:
            raise InputError(f"{given}: cannot read the folder: {exc.strerror}") from None
        reason = None if empty else kind.reason(target)
        if reason is not None:
            raise InputError(
                f"{given}: {reason}; pass --overwrite to replace it, or choose another output "
                "folder"
            )
    return target


def _exchange(a: Path, b: Path) -> bool:
    """Swap ``a`` and ``b`` in one step (Linux ``renameat2``); False where that is not possible."""
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP, errno.ENOTSUP):
        return False
    raise OSError(code, os.strerror(code), os.fspath(b))


def publish(tmp: Path, target: Path) -> None:
    """Move the finished ``tmp`` into place at ``target`` (an earlier one is replaced).

    The swap is one rename where the system can (``RENAME_EXCHANGE``), so the target is never
    missing; signals wait until it is done.
    """
    with deferred():
        if not os.path.lexists(target):
            os.rename(tmp, target)
        elif _exchange(tmp, target):
            _remove(tmp)  # now the earlier output
        else:
            old = temporary_name(target, kind="old")
            os.rename(target, old)
            os.rename(tmp, target)
            _remove(old)


def _remove(path: Path, *, reraise: bool = False) -> None:
    """Remove a temporary file or folder; a signal meanwhile waits (``reraise``) or is dropped."""
    with deferred(reraise=reraise):
        if os.path.isdir(path) and not os.path.islink(path):
            shutil.rmtree(path, ignore_errors=True)
        else:
            with contextlib.suppress(OSError):
                os.unlink(path)


def remove_stale(target: Path) -> list[str]:
    """Remove what killed runs left beside ``target`` (call it holding the target's lock).

    Temporary folders and files (``.<name>.partial-*``, ``.<name>.old-*``) whose owner is
    gone are removed; a sweep's resumable ``.<name>.sweep-partial`` is not. Returns the names
    removed.
    """
    pattern = hidden_pattern(target, ("partial", "old"))
    try:
        names = os.listdir(target.parent)
    except OSError:
        return []
    removed = []
    for name in names:
        p = target.parent / name
        if pattern.fullmatch(name) and (not os.path.isdir(p) or is_stale(p)):
            _remove(p, reraise=True)
            removed.append(name)
    return removed


def _make_parents(folder: Path, given: Path) -> list[Path]:
    """Create ``folder`` and its missing parents; return those created (deepest last)."""
    missing = [p for p in (folder, *folder.parents) if not os.path.lexists(p)][::-1]
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        full = no_space(exc)
        raise InputError(
            f"{given.parent}: cannot create the output folder: {full or exc.strerror}"
        ) from None
    return missing


def _unmake(created: list[Path]) -> None:
    for p in reversed(created):
        with contextlib.suppress(OSError):
            p.rmdir()  # only if still empty


@contextlib.contextmanager
def reserve(path: PathLike, *, shared: bool = False, folder: bool = True) -> Iterator[Path]:
    """Hold the lock of the output ``path`` (or, ``shared``, of an input) inside the block.

    A command that works long before it writes may take it first (the sweep does), so that a
    second run into the same target refuses at once; :func:`output_folder` and
    :func:`output_file` take the lock themselves (again, harmlessly, inside the block).
    Yields the target's real path.
    """
    target = resolve_target(path, folder=folder) if not shared else Path(os.path.realpath(path))
    created = [] if shared else _make_parents(target.parent, Path(path))
    try:
        with hold(target, shared=shared, shown=path):
            yield target
    finally:
        _unmake(created)


def _space_error(exc: BaseException, given: Path) -> BaseException:
    full = no_space(exc)
    if full is None:
        return exc
    return InputError(f"{given}: not written: {full}; nothing was left behind")


@contextlib.contextmanager
def output_folder(
    path: PathLike,
    *,
    kind: OutputKind,
    overwrite: bool = False,
    inputs: Iterable[PathLike] = (),
) -> Iterator[Path]:
    """Yield a temporary folder to write into; on success it becomes ``path``.

    Parameters
    ----------
    path : path-like
        The output folder to create or replace (a symbolic link: the folder it points to).
    kind : OutputKind
        What the command writes; an existing folder that is an earlier output of this kind is
        replaced without asking.
    overwrite : bool
        Replace an existing, non-empty folder that is not such an output.
    inputs : iterable of path-like
        The command's inputs: a target holding one is refused, even with ``overwrite``.

    Raises
    ------
    InputError
        When the target cannot be used (see :func:`check_target`), another process writes it,
        or the disk is full.
    """
    given = Path(path)
    target = check_target(given, kind=kind, overwrite=overwrite, inputs=inputs)
    with reserve(given):
        remove_stale(target)
        check_target(given, kind=kind, overwrite=overwrite, inputs=inputs, target=target)
        tmp = temporary_name(target)
        try:
            tmp.mkdir()
            owner = claim(tmp)
        except OSError as exc:
            _remove(tmp)
            full = no_space(exc)
            raise InputError(f"{given}: cannot create the output: {full or exc}") from None
        try:
            yield tmp
            os.unlink(tmp / OWNER)
            publish(tmp, target)
        except BaseException as exc:
            _remove(tmp)
            error = _space_error(exc, given)
            if error is exc:
                raise
            raise error from None
        finally:
            os.close(owner)


@contextlib.contextmanager
def output_file(
    path: PathLike,
    *,
    overwrite: bool = False,
    replaceable: Callable[[Path], bool] | None = None,
    inputs: Iterable[PathLike] = (),
) -> Iterator[Path]:
    """Yield a temporary path to write one file to; on success it replaces ``path``.

    Parameters
    ----------
    path : path-like
        The file (a symbolic link: the file it points to); its folder is created if missing.
    overwrite : bool
        Replace an existing file.
    replaceable : callable, optional
        ``replaceable(path)`` is True for an existing file replaced without ``overwrite`` (an
        earlier output of the same command).
    inputs : iterable of path-like
        The command's inputs, which the file may not replace.

    Raises
    ------
    InputError
        For a folder, an existing file (without ``overwrite`` and not ``replaceable``), an
        input, another process writing it, or a full disk.
    """
    given = Path(path)
    target = resolve_target(given, folder=False)
    if target.is_dir():
        raise InputError(f"{given}: is a folder; give the output's file name")
    _check_inputs(given, target, inputs)
    with reserve(given, folder=False):
        remove_stale(target)
        if target.exists() and not overwrite and not (replaceable and replaceable(target)):
            raise InputError(
                f"{given}: exists; pass --overwrite to replace it, or choose another file name"
            )
        tmp = hidden_name(target, "partial")
        try:
            yield tmp
            os.replace(tmp, target)
        except BaseException as exc:
            _remove(tmp)
            error = _space_error(exc, given)
            if error is exc:
                raise
            raise error from None
