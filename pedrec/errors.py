"""The error family for bad input: what both command lines print as one line, ``<command>: error: <message>``.

:class:`InputError` is the root: a problem with a file, an option or a folder that the user can fix. Its
message reads ``<file>: <what is wrong> (<one short detail>)``; a longer account (every missing key, the
library's own text) goes in ``detail``, which the command lines print only under ``--verbose``. The older
project errors (config, dataset validation, mocap parse, photo set, rig map, CLI option) are subclasses.

Torch- and mujoco-free.
"""

from __future__ import annotations

import os
import re
from typing import Any


class InputError(ValueError):
    """Bad input the user can fix. ``str(err)`` is one line naming the file; ``detail`` holds the long form.

    The constructor takes the message as its only positional argument (as ValueError does), so that the error
    survives a pickle round trip and torch's DataLoader re-raising it from a worker process.
    """

    def __init__(self, message: str, *, detail: str | None = None, path: str | os.PathLike | None = None) -> None:
        super().__init__(message)
        self.detail = detail
        self.path = None if path is None else str(path)

    def __reduce__(self) -> tuple[Any, ...]:  # subclasses keep their own attributes (the state) too
        return (_rebuild, (type(self), str(self)), dict(self.__dict__))


def _rebuild(cls: type, message: str) -> InputError:
    err = cls.__new__(cls)
    ValueError.__init__(err, message)
    return err


def _plain(name: str) -> str:
    return name if name.isidentifier() else repr(name)


def where(*parts: str | int) -> str:
    """A location inside a file, e.g. ``where("shards", 2, "frames")`` -> ``shards[2].frames``."""
    out = ""
    for p in parts:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + _plain(p)
    return out


def describe(value: Any, limit: int = 40) -> str:
    """A short description of a JSON value for an error message: its type and, when short, the value."""
    kind = {dict: "an object", list: "a list", str: "a string", bool: "a boolean", type(None): "null",
            int: "a number", float: "a number"}.get(type(value), type(value).__name__)
    text = repr(value)
    return f"{kind} {text}" if len(text) <= limit and not isinstance(value, (dict, list)) else kind


_WORKER_HEADER = re.compile(r"^Caught \w+ in DataLoader worker process \d+\.")
_EXC_PREFIX = re.compile(r"^(?:[A-Za-z_][\w.]*(?:Error|Exception)): ")


def one_line(exc: BaseException) -> str:
    """The one-line message of a user-facing error: an OSError as ``<file>: <reason>``, a DataLoader worker's
    re-raised error as the worker's own message, a multi-line message cut to its first line."""
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        target = f" -> {exc.filename2}" if exc.filename2 else ""
        return f"{exc.filename}{target}: {exc.strerror}"
    if isinstance(exc, KeyError) and exc.args:
        text = str(exc.args[0])
    else:
        text = str(exc)
    if _WORKER_HEADER.match(text):  # torch re-raises a worker's error with the worker's traceback in the text
        lines = [ln for ln in text.splitlines() if ln.strip()]
        text = _EXC_PREFIX.sub("", lines[-1].strip()) if lines else text
    lines = text.strip().splitlines()
    return lines[0] if lines else type(exc).__name__


def full_detail(exc: BaseException) -> str:
    """What ``--verbose`` adds below the one-line message: the error's detail, or its other lines."""
    detail = getattr(exc, "detail", None)
    if detail:
        return str(detail)
    text = str(exc.args[0]) if isinstance(exc, KeyError) and exc.args else str(exc)
    lines = text.strip().splitlines()
    return "\n".join(lines[1:])


__all__ = ["InputError", "describe", "full_detail", "one_line", "where"]
