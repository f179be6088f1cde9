"""A `SavedSession` to the JSON object of a session file (docs/session-format.md).

Canvases, bookmarks, chains, boards and states are each stored once, in tables, and referred
to by index: a long history of pose edits stores each bookmark's points and pose once, not
once per state. Items are deduplicated by their exact bits (so 0.0 and -0.0 stay distinct and
everything reads back bit for bit), in the order they are first met.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any, Final

import numpy as np

from squidgets3d.bookmarks import Board, Bookmark, Canvas, Chain
from squidgets3d.document import HistoryEntry, SessionState
from squidgets3d.persistence import _fields as F
from squidgets3d.persistence._keys import Key, bookmark_key, canvas_key, chain_key
from squidgets3d.persistence._saved import SavedSession

FORMAT_NAME: Final = "squidgets3d-session"
FORMAT_VERSION: Final = 1

TOP_FIELDS: Final = (
    "format",
    "version",
    "scene",
    "mjcf",
    "workflow",
    "model",
    "meta",
    "canvases",
    "bookmarks",
    "chains",
    "boards",
    "states",
    "state",
    "done",
    "undone",
)
MODEL_FIELDS: Final = ("nq", "joints")
CANVAS_FIELDS: Final = ("name", "centre", "normal", "up", "size", "attributes", "visible")
BOOKMARK_FIELDS: Final = ("name", "canvas", "points", "qpos", "joints")
CHAIN_FIELDS: Final = ("name", "canvas", "bookmarks", "parameter")
BOARD_FIELDS: Final = ("canvases", "bookmarks", "chains")
STATE_FIELDS: Final = ("qpos", "board", "disabled_constraints")
ENTRY_FIELDS: Final = ("label", "before", "after")


class _Table:
    """Items stored once each, by exact key, in first-met order."""

    def __init__(self) -> None:
        self.rows: list[Any] = []
        self._index: dict[Key, int] = {}

    def add(self, key: Key, make: Callable[[], Any]) -> int:
        if key not in self._index:
            self._index[key] = len(self.rows)
            self.rows.append(make())
        return self._index[key]


def _floats(a: Any, path: str) -> list[float]:
    arr = np.asarray(a, dtype=float)
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr.reshape(-1)))[0])
        raise F.FieldError(
            path, f"values must be finite; value {bad} is {float(arr.reshape(-1)[bad])!r}"
        )
    values: list[float] = arr.tolist()  # `a` is one-dimensional (a qpos)
    return values


def _canvas(c: Canvas) -> dict[str, Any]:
    return {
        "name": c.name,
        "centre": np.asarray(c.centre).tolist(),
        "normal": np.asarray(c.normal).tolist(),
        "up": np.asarray(c.up).tolist(),
        "size": [float(s) for s in c.size],
        "attributes": list(c.attributes),
        "visible": bool(c.visible),
    }


def _bookmark(b: Bookmark) -> dict[str, Any]:
    return {
        "name": b.name,
        "canvas": b.canvas,
        "points": np.asarray(b.points).tolist(),
        "qpos": np.asarray(b.qpos).tolist(),
        "joints": list(b.joints),
    }


def _chain(c: Chain) -> dict[str, Any]:
    return {
        "name": c.name,
        "canvas": c.canvas,
        "bookmarks": list(c.bookmarks),
        "parameter": float(c.parameter),
    }


TABLES: Final = ("canvases", "bookmarks", "chains", "boards", "states")
"""The tables of a session file, in file order (a journal line appends to each)."""


class TableWriter:
    """Encodes states and history entries into the tables, each item stored once.

    The tables outlive one call: `encode_session` fills them for a whole file, and a
    journal (`_journal`) keeps the writer of its base file to encode each later step as
    the rows it adds (`new_rows`) plus indices into everything written before.
    """

    def __init__(self, nq: int) -> None:
        self.nq = nq
        self.tables = {name: _Table() for name in TABLES}
        self._taken = dict.fromkeys(TABLES, 0)
        # Boards and states are immutable and shared between history entries: each object is
        # encoded once (by identity, kept alive here so an id is never reused), and equal
        # ones are merged by their exact contents.
        self._boards: dict[int, tuple[Board, int]] = {}
        self._states: dict[int, tuple[SessionState, int]] = {}

    def _bookmark(self, m: Bookmark) -> int:
        i = self.tables["bookmarks"].add(bookmark_key(m), lambda: _bookmark(m))
        if np.asarray(m.qpos).shape != (self.nq,):
            raise F.FieldError(
                f"bookmarks[{i}].qpos",
                f"bookmark {m.name!r} stores {np.asarray(m.qpos).size} joint values; the "
                f"states have nq = {self.nq}",
            )
        return i

    def _board(self, b: Board) -> int:
        if id(b) not in self._boards:
            t = self.tables
            row = {
                "canvases": [
                    t["canvases"].add(canvas_key(c), partial(_canvas, c)) for c in b.canvases
                ],
                "bookmarks": [self._bookmark(m) for m in b.bookmarks],
                "chains": [t["chains"].add(chain_key(c), partial(_chain, c)) for c in b.chains],
            }
            key = (tuple(row["canvases"]), tuple(row["bookmarks"]), tuple(row["chains"]))
            self._boards[id(b)] = (b, t["boards"].add(key, lambda: row))
        return self._boards[id(b)][1]

    def state(self, s: SessionState, path: str) -> int:
        """The index of `s` in the states table (added with its board when new)."""
        if id(s) in self._states:
            return self._states[id(s)][1]
        q = np.asarray(s.qpos, dtype=float)
        if q.shape != (self.nq,):
            raise F.FieldError(
                f"{path}.qpos",
                f"expected {self.nq} joint values (nq of the current state), got {q.shape}",
            )
        row = {
            "qpos": _floats(q, f"{path}.qpos"),
            "board": self._board(s.board),
            "disabled_constraints": sorted(s.disabled_constraints),
        }
        key = (q.tobytes(), row["board"], tuple(sorted(s.disabled_constraints)))
        self._states[id(s)] = (s, self.tables["states"].add(key, lambda: row))
        return self._states[id(s)][1]

    def entry(self, e: HistoryEntry, path: str) -> dict[str, Any]:
        """A history entry row: its label and the indices of its states."""
        return {
            "label": e.label,
            "before": self.state(e.before, f"{path}.before"),
            "after": self.state(e.after, f"{path}.after"),
        }

    def new_rows(self) -> dict[str, list[Any]]:
        """The rows added to each table since the last call (all of them the first time)."""
        out = {}
        for name, table in self.tables.items():
            out[name] = table.rows[self._taken[name] :]
            self._taken[name] = len(table.rows)
        return out


def encode_session(saved: SavedSession, writer: TableWriter | None = None) -> dict[str, Any]:
    """The JSON object of a session file. Raises `FieldError` (with the field path) for
    what cannot be saved: non-finite qpos, states of different nq, no joint names.
    `writer` (a fresh `TableWriter(saved.nq)` by default) is left holding the tables."""
    nq = saved.nq
    if not saved.joint_names:
        raise F.FieldError(
            "model.joints",
            "the saved session has no joint_names; build it with SavedSession.from_scene(scene, "
            "...) or pass joint_names=scene.joint_names",
        )
    w = TableWriter(nq) if writer is None else writer
    done = [w.entry(e, f"done[{i}]") for i, e in enumerate(saved.done)]
    undone = [w.entry(e, f"undone[{i}]") for i, e in enumerate(saved.undone)]
    current = w.state(saved.state, "state")
    rows = w.new_rows()
    return {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "scene": saved.scene,
        "mjcf": saved.mjcf,
        "workflow": saved.workflow,
        "model": {"nq": nq, "joints": list(saved.joint_names)},
        "meta": F.thaw(saved.meta),
        **rows,
        "state": current,
        "done": done,
        "undone": undone,
    }


def _dump(value: Any) -> str:
    return F.json_text(value)


def session_text(obj: dict[str, Any]) -> str:
    """The file text: one top-level field per line and one table row per line (valid JSON,
    diff- and grep-friendly), floats in Python's shortest repr, UTF-8, ending in a newline."""
    lines = []
    for key, value in obj.items():
        if isinstance(value, list) and value and isinstance(value[0], dict):
            rows = ",\n".join(_dump(v) for v in value)
            lines.append(f"{_dump(key)}:[\n{rows}\n]")
        else:
            lines.append(f"{_dump(key)}:{_dump(value)}")
    return "{\n" + ",\n".join(lines) + "\n}\n"
