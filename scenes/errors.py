"""Exceptions of the scenes package."""

from __future__ import annotations


class SceneError(Exception):
    """Base of every error the scenes package raises on purpose."""


class UnknownSceneError(SceneError, KeyError):
    """A scene name that is not registered; the message lists the known ones."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


class SceneLoadError(SceneError, ValueError):
    """An MJCF file that cannot be used: broken, missing include, nothing articulated."""


class SceneValueError(SceneError, ValueError):
    """A bad value for a scene accessor (qpos shape, unknown joint or keyframe name)."""
