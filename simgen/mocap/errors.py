"""The one error type the mocap readers raise for malformed input."""

from __future__ import annotations

from pathlib import Path

from pedrec.errors import InputError


class MocapParseError(InputError):
    """A malformed motion-capture file. ``str(err)`` is ``"<path>:<line>: <message>"`` (line is 1-based)."""

    def __init__(self, path: str | Path, line: int, message: str) -> None:
        self.path = str(path)
        self.line = int(line)
        self.message = message
        super().__init__(f"{self.path}:{self.line}: {message}", path=self.path)

    def __reduce__(self):  # keep the error picklable across processes
        return (type(self), (self.path, self.line, self.message))
