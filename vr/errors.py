"""Exceptions of the vr package."""

from __future__ import annotations

# The recording format is core data (squidgets3d.recording); its errors live there.
from squidgets3d.errors import InputError, SquidgetsError
from squidgets3d.errors import RecordingError as RecordingError
from squidgets3d.errors import RecordingVersionError as RecordingVersionError


class VRError(SquidgetsError):
    """Base of every error the vr package raises on purpose (one of the project's errors:
    the CLI prints it as one line without knowing the vr package)."""


class RuntimeUnavailable(VRError):
    """No usable OpenXR runtime: says what to install or start."""

    advice: str | None = None
    """Lines a command attaches for the CLI to print below the error (`squidgets3d vr`)."""


class MonadoNotFound(RuntimeUnavailable):
    """Monado (the OpenXR runtime of the headless tests) is missing: says how to install it."""


class MonadoStartError(VRError):
    """monado-service did not start or did not become ready: names the log file to read."""


class RemoteDriverError(VRError):
    """Talking to Monado's remote driver failed (connect, send or a malformed record)."""


class RuntimeLost(VRError):
    """The OpenXR runtime went away mid-session (service stopped, instance or session lost)."""


class SessionNotFocused(VRError):
    """The OpenXR session never reached FOCUSED, so controllers deliver no data: says why."""


class BindingsError(VRError, InputError):
    """A bindings file (`squidgets3d vr --bindings`) is malformed: names file, key, allowed."""
