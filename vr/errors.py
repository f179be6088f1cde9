"""Exceptions of the vr package."""

from __future__ import annotations


class VRError(Exception):
    """Base of every error the vr package raises on purpose."""


class RecordingError(VRError, ValueError):
    """A recording that cannot be read: names the file, line and field."""


class RuntimeUnavailable(VRError):
    """No usable OpenXR runtime: says what to install or start."""
