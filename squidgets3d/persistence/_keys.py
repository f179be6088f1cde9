"""Exact identities of canvases, bookmarks, chains, boards and states, for deduplication.

Two items have the same key exactly when every name and every bit of every number agree
(stricter than `==`, for which 0.0 equals -0.0): what the session file stores once.
"""

from __future__ import annotations

from collections.abc import Hashable
from typing import Any, TypeAlias

import numpy as np

from squidgets3d.bookmarks import Board, Bookmark, Canvas, Chain
from squidgets3d.document import SessionState

Key: TypeAlias = tuple[Hashable, ...]
"""An item's exact identity: names, flags and the bytes of its numbers."""


def _bits(a: Any) -> bytes:
    return np.asarray(a, dtype=float).tobytes()


def canvas_key(c: Canvas) -> Key:
    """Exact identity of a canvas (bits of every number)."""
    return (
        c.name,
        _bits(c.centre),
        _bits(c.normal),
        _bits(c.up),
        _bits(c.size),
        c.attributes,
        c.visible,
    )


def bookmark_key(b: Bookmark) -> Key:
    """Exact identity of a bookmark."""
    return (b.name, b.canvas, np.shape(b.points), _bits(b.points), _bits(b.qpos), b.joints)


def chain_key(c: Chain) -> Key:
    """Exact identity of a chain."""
    return (c.name, c.canvas, c.bookmarks, _bits(c.parameter))


def board_key(b: Board) -> Key:
    """Exact identity of a board."""
    return (
        tuple(canvas_key(c) for c in b.canvases),
        tuple(bookmark_key(m) for m in b.bookmarks),
        tuple(chain_key(c) for c in b.chains),
    )


def state_key(s: SessionState) -> Key:
    """Exact identity of a session state (qpos bits, board, constraints)."""
    return (_bits(s.qpos), board_key(s.board), tuple(sorted(s.disabled_constraints)))
