"""Exceptions of the squidgets3d core: one base, subclasses per kind of problem."""

from __future__ import annotations


class SquidgetsError(Exception):
    """Base of every error squidgets3d raises on purpose."""


class InputError(SquidgetsError, ValueError):
    """An argument or input file is malformed; the message names it and what is valid."""


class MatchInputError(InputError):
    """An argument of curve matching is malformed (the message names the argument)."""


class MidairStrokeDataError(InputError):
    """A file of the shared mid-air stroke data is missing or malformed (names file and line)."""


class RecordingError(SquidgetsError, ValueError):
    """A recording that cannot be read or written: names the file, line and field."""


class RecordingVersionError(RecordingError):
    """A recording in a newer format version than this squidgets3d reads."""
