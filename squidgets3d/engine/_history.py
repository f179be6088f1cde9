"""Undo/redo of pose edits: an unbounded stack of (qpos before, qpos after, label)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from squidgets3d.errors import InputError


@dataclass(frozen=True, eq=False)
class HistoryEntry:
    """One edit: qpos (nq,) before and after, and a label naming the edit."""

    label: str
    before: np.ndarray = field(repr=False)
    after: np.ndarray = field(repr=False)


class History:
    """Unbounded linear undo/redo. Undo returns the exact qpos before an edit, bit for bit."""

    def __init__(self) -> None:
        self._done: list[HistoryEntry] = []
        self._undone: list[HistoryEntry] = []

    def push(self, label: str, before: npt.ArrayLike, after: npt.ArrayLike) -> HistoryEntry:
        """Record an edit (copies the arrays); clears the redo stack."""
        b = np.array(before, dtype=float)
        a = np.array(after, dtype=float)
        if b.ndim != 1 or b.shape != a.shape:
            raise InputError(f"history: before/after must be equal (nq,), got {b.shape}, {a.shape}")
        b.setflags(write=False)
        a.setflags(write=False)
        entry = HistoryEntry(label, b, a)
        self._done.append(entry)
        self._undone.clear()
        return entry

    @property
    def can_undo(self) -> bool:
        """Whether there is an edit to undo."""
        return bool(self._done)

    @property
    def can_redo(self) -> bool:
        """Whether there is an undone edit to redo."""
        return bool(self._undone)

    def undo(self) -> HistoryEntry | None:
        """Move the last edit to the redo stack and return it (its `before` is the pose)."""
        if not self._done:
            return None
        entry = self._done.pop()
        self._undone.append(entry)
        return entry

    def redo(self) -> HistoryEntry | None:
        """Re-apply the last undone edit and return it (its `after` is the pose)."""
        if not self._undone:
            return None
        entry = self._undone.pop()
        self._done.append(entry)
        return entry

    def __len__(self) -> int:
        return len(self._done)
