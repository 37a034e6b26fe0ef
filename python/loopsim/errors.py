"""The exceptions of loopsim.

Every exception carries, as its text, exactly what the ``loopsim`` CLI prints for the same
problem: the file, line and column where there is one, what failed, and a ``help:`` line on
what to try.
"""

from __future__ import annotations


class LoopsimError(Exception):
    """Base class of loopsim's errors."""

    def __init__(
        self,
        text: str,
        *,
        path: str | None = None,
        line: str | int | None = None,
        column: str | int | None = None,
        message: str | None = None,
        help: str | None = None,  # noqa: A002 - the CLI's word
    ) -> None:
        super().__init__(text)
        #: The file the error is about (None for a bad argument of a call).
        self.path = path
        #: 1-based line and column in that file, when the error has a place in it.
        self.line = int(line) if line is not None else None
        self.column = int(column) if column is not None else None
        #: What failed, without the place.
        self.message = message if message is not None else text
        #: What to try.
        self.help = help


class InputError(LoopsimError, ValueError):
    """A scenario, URDF or argument that is malformed or holds an impossible value."""


class FileError(LoopsimError, OSError):
    """A file that could not be read or written."""


class DesignError(LoopsimError):
    """A controller synthesis (Riccati equation, LMIs) that failed or is infeasible."""


class RecordingError(LoopsimError):
    """Writing or reading a rerun recording failed."""


class DivergedError(LoopsimError):
    """A simulation left the region where its numbers mean anything."""


__all__ = [
    "LoopsimError",
    "InputError",
    "FileError",
    "DesignError",
    "RecordingError",
    "DivergedError",
]
