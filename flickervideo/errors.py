"""The exception hierarchy of flickervideo.

Every error the package raises on purpose derives from :class:`FlickerVideoError`, so a caller
can catch the whole family at once (as librosa's ``LibrosaError``). Messages name the parameter,
the value and what is allowed: ``duty_cycle must be in (0, 1), got 1.2``.

An error can also carry the parameter as data: ``param`` is its key path relative to the object
that raised it (``"duty_cycle"``, ``"lights[1].duty_cycle"``) and ``detail`` the message without
it (``"must be in (0, 1), got 1.2"``). A scene loader prefixes ``param`` with the key path of
that object and finds the line in the file, without reading the message.
"""

from __future__ import annotations

import re
from typing import Self

__all__ = ["FlickerVideoError", "InputError", "ParameterError", "SceneError"]

#: A key path: names joined by dots, list indices in brackets.
_KEY_PATH = re.compile(r"[A-Za-z_]\w*(\[\d+\])*(\.[A-Za-z_]\w*(\[\d+\])*)*")


class FlickerVideoError(Exception):
    """Root of all errors raised by flickervideo.

    Parameters
    ----------
    message : str
        The whole message; when ``param`` is given and ``detail`` is not, a message that starts
        with ``param`` and a space has that prefix removed to make ``detail``.
    param : str, optional
        The key path of the parameter at fault, relative to the raising object; ``None`` when no
        single parameter is.
    detail : str, optional
        The message without the parameter's name.
    """

    def __init__(self, message: str, *, param: str | None = None, detail: str | None = None):
        super().__init__(message)
        self.param = param
        if detail is None:
            detail = message
            for head in (f"{param}: ", f"{param} "):
                if param and message.startswith(head):
                    detail = message[len(head) :]
                    break
        self.detail = detail

    @classmethod
    def of(cls, param: str, detail: str) -> Self:
        """The error ``"{param} {detail}"`` about one parameter.

        ``param`` is kept as the parameter's path only if it is one (``"duty_cycle"``,
        ``"offsets_s[1]"``); a descriptive name such as ``"transfer gamma"`` stays in the
        message alone.
        """
        path = param if _KEY_PATH.fullmatch(param) else None
        return cls(f"{param} {detail}", param=path, detail=detail if path else None)

    def within(self, prefix: str) -> Self:
        """The same error seen from the object that holds this one at key path ``prefix``.

        ``prefix`` is a key (``"light"``) or an indexed key (``"lights[1]"``); an error without
        a parameter gains ``prefix`` as its parameter.
        """
        if self.param is None:  # the message is not about a named parameter: "where: what"
            return type(self)(f"{prefix}: {self.detail}", param=prefix, detail=self.detail)
        param = _join(prefix, self.param)
        return type(self)(f"{param} {self.detail}", param=param, detail=self.detail)


def _join(prefix: str, param: str) -> str:
    return f"{prefix}{param}" if param.startswith("[") else f"{prefix}.{param}"


class ParameterError(FlickerVideoError, ValueError):
    """A parameter is outside what the model allows (wrong range, NaN, unknown name, ...)."""


class SceneError(FlickerVideoError, ValueError):
    """A scene file cannot be read or does not follow the schema; the message gives the key path."""


class InputError(FlickerVideoError, OSError):
    """A file or folder given as input (or as an output target) cannot be used as asked."""
