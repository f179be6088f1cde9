"""Scenes: MJCF characters and props, their squidget definitions, a registry, a loader."""

from __future__ import annotations

from scenes._gl_backend import choose_gl_backend as _choose_gl_backend

_choose_gl_backend()
