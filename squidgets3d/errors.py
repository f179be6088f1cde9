"""Exceptions of the squidgets3d core: one base, subclasses per kind of problem."""

from __future__ import annotations


class SquidgetsError(Exception):
    """Base of every error squidgets3d raises on purpose."""


class InputError(SquidgetsError, ValueError):
    """An argument or input file is malformed; the message names it and what is valid."""
