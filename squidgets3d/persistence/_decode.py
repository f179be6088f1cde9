"""The JSON object of a session file to a `SavedSession`, every field checked first.

Checks run in file order: `format` and `version` before anything else (a foreign or newer
file is named as such), then every table. Each problem raises `FieldError` with the field
path; the constructors' own `InputError`s (a canvas with a zero normal, a chain through an
unknown bookmark) are wrapped with the path of the row they came from.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import partial
from typing import Any, TypeVar

import numpy as np

from scenes.json_fields import MAX_ABS_COORDINATE
from squidgets3d.bookmarks import Board, Bookmark, Canvas, Chain
from squidgets3d.document import HistoryEntry, SessionState
from squidgets3d.errors import InputError
from squidgets3d.events import WORKFLOWS
from squidgets3d.persistence import _encode as E
from squidgets3d.persistence import _fields as F
from squidgets3d.persistence._saved import SavedSession

_T = TypeVar("_T")

EXACT_TOLERANCE = 1e-12
"""A stored canvas normal (up) within this of unit length (of orthonormal) is kept bit for bit
instead of being renormalised by `Canvas`, which would move most of them by an ulp."""


class VersionTooNew(F.FieldError):
    """The file's version is newer than this reader."""


def check_header(obj: Any) -> None:
    """`format` and `version`, before anything else; raises `FieldError` / `VersionTooNew`."""
    if not isinstance(obj, dict):
        raise F.FieldError(
            "",
            f"foreign file: expected a JSON object with format {E.FORMAT_NAME!r}, got a JSON "
            f"{F.kind_of(obj)}",
        )
    if "format" not in obj:
        raise F.FieldError(
            "format",
            f"foreign file: no 'format' field; a session file has format {E.FORMAT_NAME!r}",
        )
    if obj["format"] != E.FORMAT_NAME:
        raise F.FieldError(
            "format",
            f"foreign file: format is {F.show(obj['format'])}, expected {E.FORMAT_NAME!r}",
        )
    version = obj.get("version")
    if "version" not in obj:
        raise F.FieldError(
            "version", f"missing; expected an integer (this reader reads 1..{E.FORMAT_VERSION})"
        )
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise F.FieldError(
            "version",
            f"expected an integer >= 1 (this reader reads 1..{E.FORMAT_VERSION}), "
            f"got {F.show(version)}",
        )
    if version > E.FORMAT_VERSION:
        raise VersionTooNew(
            "version",
            f"session format version {version} is newer than this squidgets3d reads "
            f"(up to {E.FORMAT_VERSION}); upgrade squidgets3d to read it",
        )


def _wrapped(path: str, make: Callable[[], _T]) -> _T:
    try:
        return make()
    except InputError as exc:
        raise F.FieldError(path, str(exc)) from None


def _vector(value: Any, path: str) -> np.ndarray:
    want = f"[x, y, z]: 3 finite numbers within +-{MAX_ABS_COORDINATE:g} [m]"
    vector = F.numbers(value, path, 3, want)
    if any(abs(v) > MAX_ABS_COORDINATE for v in vector):
        raise F.FieldError(path, f"expected {want}, got {F.show(value)}")
    return np.array(vector, dtype=float)


def _canvas(row: Any, path: str) -> Canvas:
    F.obj(row, path, E.CANVAS_FIELDS)
    name = F.text(row["name"], F.join(path, "name"))
    centre = _vector(row["centre"], F.join(path, "centre"))
    normal = _vector(row["normal"], F.join(path, "normal"))
    up = _vector(row["up"], F.join(path, "up"))
    size = F.numbers(row["size"], F.join(path, "size"), 2, "[width, height]: 2 numbers > 0 [m]")
    attributes = F.texts(row["attributes"], F.join(path, "attributes"))
    visible = F.boolean(row["visible"], F.join(path, "visible"))
    canvas = _wrapped(
        path,
        lambda: Canvas(name, centre, normal, up, (size[0], size[1]), tuple(attributes), visible),
    )
    # Canvas renormalises normal and up; a stored unit/orthonormal pair is kept exactly.
    unit = abs(math.sqrt(float(normal @ normal)) - 1.0) <= EXACT_TOLERANCE
    ortho = abs(float(up @ normal)) <= EXACT_TOLERANCE
    if unit and ortho and abs(math.sqrt(float(up @ up)) - 1.0) <= EXACT_TOLERANCE:
        for attr, value in (("normal", normal), ("up", up)):
            value.setflags(write=False)
            object.__setattr__(canvas, attr, value)
    return canvas


def _bookmark(row: Any, path: str, nq: int) -> Bookmark:
    F.obj(row, path, E.BOOKMARK_FIELDS)
    name = F.text(row["name"], F.join(path, "name"))
    canvas = F.text(row["canvas"], F.join(path, "canvas"))
    ppath = F.join(path, "points")
    items = F.array(row["points"], ppath, "an array of [x, y, z] points")
    if not items:
        raise F.FieldError(ppath, "expected at least one [x, y, z] point, got none")
    points = [_vector(p, F.join(ppath, i)) for i, p in enumerate(items)]
    qpos = F.numbers(row["qpos"], F.join(path, "qpos"), nq, f"{nq} finite numbers (model.nq)")
    joints = F.texts(row["joints"], F.join(path, "joints"))
    return _wrapped(
        path, lambda: Bookmark(name, canvas, np.array(points), np.array(qpos), tuple(joints))
    )


def _chain(row: Any, path: str) -> Chain:
    F.obj(row, path, E.CHAIN_FIELDS)
    name = F.text(row["name"], F.join(path, "name"))
    canvas = F.text(row["canvas"], F.join(path, "canvas"))
    marks = F.texts(row["bookmarks"], F.join(path, "bookmarks"))
    parameter = F.number(row["parameter"], F.join(path, "parameter"))
    return _wrapped(path, lambda: Chain(name, canvas, tuple(marks), parameter))


def _picked(row: dict[str, Any], path: str, kind: str, table: Sequence[_T]) -> tuple[_T, ...]:
    """The items of `table` that the board `row` at `path` lists under `kind`."""
    indices = F.indices(row[kind], F.join(path, kind), len(table), kind)
    return tuple(table[k] for k in indices)


def _rows(obj: dict[str, Any], name: str) -> list[Any]:
    return F.array(obj[name], name, f"an array of {name} rows")


class TableReader:
    """The decoded tables of a session file, extended by each journal line (`add_rows`).

    Rows are checked as they are read; indices refer to everything read so far (a journal
    line's rows continue the numbering of its base file and of the lines before it).
    """

    def __init__(self, nq: int) -> None:
        self.nq = nq
        self.canvases: list[Canvas] = []
        self.bookmarks: list[Bookmark] = []
        self.chains: list[Chain] = []
        self.boards: list[Board] = []
        self.states: list[SessionState] = []

    def add_rows(self, obj: dict[str, Any]) -> None:
        """Read the five tables' rows of `obj` (a file or a journal line), in file order."""
        nq = self.nq
        for i, r in enumerate(_rows(obj, "canvases")):
            self.canvases.append(_canvas(r, f"canvases[{i}]"))
        for i, r in enumerate(_rows(obj, "bookmarks")):
            self.bookmarks.append(_bookmark(r, f"bookmarks[{i}]", nq))
        for i, r in enumerate(_rows(obj, "chains")):
            self.chains.append(_chain(r, f"chains[{i}]"))
        for i, row in enumerate(_rows(obj, "boards")):
            path = f"boards[{i}]"
            F.obj(row, path, E.BOARD_FIELDS)
            canvases = _picked(row, path, "canvases", self.canvases)
            bookmarks = _picked(row, path, "bookmarks", self.bookmarks)
            chains = _picked(row, path, "chains", self.chains)
            self.boards.append(_wrapped(path, partial(Board, canvases, bookmarks, chains)))
        for i, row in enumerate(_rows(obj, "states")):
            path = f"states[{i}]"
            F.obj(row, path, E.STATE_FIELDS)
            qpos = F.numbers(
                row["qpos"], F.join(path, "qpos"), nq, f"{nq} finite numbers (model.nq)"
            )
            boards = self.boards
            board = boards[F.index(row["board"], F.join(path, "board"), len(boards), "boards")]
            dpath = F.join(path, "disabled_constraints")
            disabled = F.texts(row["disabled_constraints"], dpath)
            if len(set(disabled)) != len(disabled):
                raise F.FieldError(dpath, f"a constraint is listed twice in {F.show(disabled)}")
            self.states.append(
                _wrapped(
                    path,
                    partial(SessionState, np.array(qpos), board, frozenset(disabled)),
                )
            )

    def state(self, value: Any, path: str) -> SessionState:
        """The state an index names."""
        return self.states[F.index(value, path, len(self.states), "states")]

    def entries(self, value: Any, path: str) -> tuple[HistoryEntry, ...]:
        """History entry rows (label, before, after) to `HistoryEntry`s."""
        out = []
        for i, row in enumerate(F.array(value, path, "an array of history entries")):
            where = f"{path}[{i}]"
            F.obj(row, where, E.ENTRY_FIELDS)
            label = row["label"]
            if not isinstance(label, str):
                raise F.FieldError(
                    F.join(where, "label"), f"expected a string, got {F.show(label)}"
                )
            if label:
                F.text(label, F.join(where, "label"))  # valid Unicode
            before = self.state(row["before"], F.join(where, "before"))
            after = self.state(row["after"], F.join(where, "after"))
            out.append(HistoryEntry(label, before, after))
        return tuple(out)


def workflow_field(value: Any) -> str:
    """A `workflow` field's value, checked."""
    if not isinstance(value, str) or value not in WORKFLOWS:
        raise F.FieldError(
            "workflow", f"expected one of {', '.join(WORKFLOWS)}, got {F.show(value)}"
        )
    return value


def decode_tables(obj: Any) -> tuple[SavedSession, TableReader]:
    """A `SavedSession` from a decoded session file, and the tables it was built from (a
    journal continues them); raises `FieldError` for the first problem."""
    check_header(obj)
    F.obj(obj, "", E.TOP_FIELDS)
    scene = F.text(obj["scene"], "scene")
    mjcf = None if obj["mjcf"] is None else F.text(obj["mjcf"], "mjcf")
    workflow = workflow_field(obj["workflow"])
    model = F.obj(obj["model"], "model", E.MODEL_FIELDS)
    nq = model["nq"]
    if not isinstance(nq, int) or isinstance(nq, bool) or not 0 < nq < F.MAX_INT:
        raise F.FieldError("model.nq", f"expected a positive integer, got {F.show(nq)}")
    joints = F.texts(model["joints"], "model.joints")
    if not isinstance(obj["meta"], dict):
        raise F.FieldError("meta", f"expected an object, got {F.kind_of(obj['meta'])}")
    meta = F.meta_value(obj["meta"], "meta")
    tables = TableReader(nq)
    tables.add_rows(obj)
    current = tables.state(obj["state"], "state")
    done, undone = tables.entries(obj["done"], "done"), tables.entries(obj["undone"], "undone")
    saved = _wrapped(
        "",
        lambda: SavedSession(
            scene, mjcf, workflow, current, done, undone, meta, joint_names=tuple(joints)
        ),
    )
    return saved, tables


def decode_session(obj: Any) -> SavedSession:
    """A `SavedSession` from a decoded session file; raises `FieldError` for the first problem."""
    return decode_tables(obj)[0]
