"""Exceptions of the constraints package."""

from __future__ import annotations


class ConstraintError(Exception):
    """Base of every error the constraints package raises on purpose."""


class UnknownConstraintError(ConstraintError, KeyError):
    """A constraint name that is not in the set; the message lists the known ones."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class ConstraintValueError(ConstraintError, ValueError):
    """A constraint's parameters are malformed or name things the model does not have."""
