"""Bookmarks, chains of them, and the `Board` that holds every canvas, bookmark and chain.

A discrete bookmark is a curve drawn on a canvas plus the values of the canvas's attributes
when it was drawn (the whole pose is kept too, for keyframe export). A chain (the paper's
continuous bookmark) is an ordered run of two or more bookmarks of one canvas; its path is
the polyline through their arc-length midpoints, and its `parameter` (0..1 along the path)
says where along it the pose is interpolated. Everything here is immutable: an edit makes a
new `Board`, which is what undo/redo and saved sessions store.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field, replace

import numpy as np
import numpy.typing as npt

from squidgets3d.bookmarks._canvas import Canvas
from squidgets3d.bookmarks._motion import Similarity
from squidgets3d.errors import InputError


def _frozen(a: npt.ArrayLike, shape_tail: tuple[int, ...], what: str) -> np.ndarray:
    arr = np.array(a, dtype=float)
    if arr.ndim != 1 + len(shape_tail) or arr.shape[1:] != shape_tail or arr.shape[0] < 1:
        raise InputError(f"{what}: expected shape (n, {shape_tail}) with n >= 1, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{what}: values must be finite")
    arr.setflags(write=False)
    return arr


def arc_midpoint(points: np.ndarray) -> np.ndarray:
    """(3,) [m] the point halfway along polyline `points` (k, 3) by arc length."""
    if points.shape[0] == 1:
        point: np.ndarray = points[0].copy()
        return point
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    half = cum[-1] / 2.0
    i = int(np.clip(np.searchsorted(cum, half, side="right") - 1, 0, seg.size - 1))
    t = 0.0 if seg[i] == 0.0 else (half - cum[i]) / seg[i]
    midpoint: np.ndarray = points[i] + t * (points[i + 1] - points[i])
    return midpoint


@dataclass(frozen=True, eq=False)
class Bookmark:
    """A discrete bookmark: `points` (k, 3) [m] world, on canvas `canvas`; `qpos` (nq,) the
    pose when it was drawn; `joints` the names of the joints whose values it restores (the
    canvas's attributes, resolved when it was drawn)."""

    name: str
    canvas: str
    points: np.ndarray = field(repr=False)
    qpos: np.ndarray = field(repr=False)
    joints: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"bookmark name: expected a non-empty string, got {self.name!r}")
        where = f"bookmark {self.name!r}"
        object.__setattr__(self, "points", _frozen(self.points, (3,), f"{where}: points"))
        q = _frozen(np.asarray(self.qpos, dtype=float).reshape(-1), (), f"{where}: qpos")
        object.__setattr__(self, "qpos", q)
        if (
            isinstance(self.joints, str)
            or not self.joints
            or not all(isinstance(j, str) and j for j in self.joints)
        ):
            raise InputError(f"{where}: joints must be non-empty names, got {self.joints!r}")
        object.__setattr__(self, "joints", tuple(self.joints))

    @property
    def midpoint(self) -> np.ndarray:
        """(3,) [m] the arc-length midpoint: where chain paths pass through it."""
        return arc_midpoint(self.points)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Bookmark):
            return NotImplemented
        return (
            (self.name, self.canvas, self.joints) == (other.name, other.canvas, other.joints)
            and np.array_equal(self.points, other.points)
            and np.array_equal(self.qpos, other.qpos)
        )

    # unhashable (array fields; == compares them): object's __hash__ is a method to mypy
    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True)
class Chain:
    """A continuous bookmark: bookmarks `bookmarks` (>= 2 distinct names, in path order) of
    one canvas, interpolated at `parameter` in [0, 1] of the path's length."""

    name: str
    canvas: str
    bookmarks: tuple[str, ...]
    parameter: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"chain name: expected a non-empty string, got {self.name!r}")
        names = tuple(self.bookmarks)
        if len(names) < 2 or len(set(names)) != len(names):
            raise InputError(
                f"chain {self.name!r}: needs at least 2 distinct bookmarks, got {list(names)}"
            )
        p = float(self.parameter)
        if not 0.0 <= p <= 1.0:
            raise InputError(f"chain {self.name!r}: parameter must be in [0, 1], got {p}")
        object.__setattr__(self, "bookmarks", names)
        object.__setattr__(self, "parameter", p)


@dataclass(frozen=True)
class ChainPoint:
    """Where a chain parameter falls: between bookmarks `first` and `second` (names) at
    blend weight `weight` in [0, 1] (0: `first`, 1: `second`)."""

    first: str
    second: str
    weight: float


def _unique(kind: str, names: list[str]) -> None:
    seen: set[str] = set()
    for n in names:
        if n in seen:
            raise InputError(f"{kind} names must be unique; {n!r} appears twice")
        seen.add(n)


@dataclass(frozen=True, eq=False)
class Board:
    """Every canvas, bookmark and chain of a session (immutable; edits return a new one)."""

    canvases: tuple[Canvas, ...] = ()
    bookmarks: tuple[Bookmark, ...] = ()
    chains: tuple[Chain, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "canvases", tuple(self.canvases))
        object.__setattr__(self, "bookmarks", tuple(self.bookmarks))
        object.__setattr__(self, "chains", tuple(self.chains))
        _unique("canvas", [c.name for c in self.canvases])
        _unique("bookmark", [b.name for b in self.bookmarks])
        _unique("chain", [c.name for c in self.chains])
        canvases = {c.name for c in self.canvases}
        marks = {b.name: b for b in self.bookmarks}
        for b in self.bookmarks:
            if b.canvas not in canvases:
                raise InputError(f"bookmark {b.name!r}: unknown canvas {b.canvas!r}")
        for c in self.chains:
            if c.canvas not in canvases:
                raise InputError(f"chain {c.name!r}: unknown canvas {c.canvas!r}")
            for n in c.bookmarks:
                if n not in marks:
                    raise InputError(f"chain {c.name!r}: unknown bookmark {n!r}")
                if marks[n].canvas != c.canvas:
                    raise InputError(
                        f"chain {c.name!r}: bookmark {n!r} is on canvas {marks[n].canvas!r}, "
                        f"not {c.canvas!r}"
                    )

    @classmethod
    def from_canvases(cls, canvases: Iterable[Canvas]) -> Board:
        """A board with these canvases and nothing drawn yet."""
        return cls(tuple(canvases))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Board):
            return NotImplemented
        return (self.canvases, self.bookmarks, self.chains) == (
            other.canvases,
            other.bookmarks,
            other.chains,
        )

    # unhashable (array fields; == compares them): object's __hash__ is a method to mypy
    __hash__ = None  # type: ignore[assignment]

    # ------------------------------------------------------------------ lookup
    def canvas(self, name: str) -> Canvas:
        """The canvas `name` (InputError listing the known ones)."""
        for c in self.canvases:
            if c.name == name:
                return c
        raise InputError(f"unknown canvas {name!r}; known: {[c.name for c in self.canvases]}")

    def bookmark(self, name: str) -> Bookmark:
        """The bookmark `name` (InputError listing the known ones)."""
        for b in self.bookmarks:
            if b.name == name:
                return b
        raise InputError(f"unknown bookmark {name!r}; known: {[b.name for b in self.bookmarks]}")

    def chain(self, name: str) -> Chain:
        """The chain `name` (InputError listing the known ones)."""
        for c in self.chains:
            if c.name == name:
                return c
        raise InputError(f"unknown chain {name!r}; known: {[c.name for c in self.chains]}")

    def on_canvas(self, canvas: str) -> tuple[tuple[Bookmark, ...], tuple[Chain, ...]]:
        """The bookmarks and chains drawn on canvas `canvas`."""
        return (
            tuple(b for b in self.bookmarks if b.canvas == canvas),
            tuple(c for c in self.chains if c.canvas == canvas),
        )

    def visible_canvases(self) -> tuple[Canvas, ...]:
        """The canvases that are shown (and take strokes)."""
        return tuple(c for c in self.canvases if c.visible)

    def new_name(self, prefix: str) -> str:
        """`prefix_N` for the smallest N >= 1 not used by any canvas, bookmark or chain."""
        used = {c.name for c in self.canvases} | {b.name for b in self.bookmarks}
        used |= {c.name for c in self.chains}
        n = 1
        while f"{prefix}_{n}" in used:
            n += 1
        return f"{prefix}_{n}"

    # ------------------------------------------------------------------ paths
    def path(self, chain: Chain | str) -> np.ndarray:
        """(m, 3) [m] a chain's path: its bookmarks' arc-length midpoints in order."""
        c = self.chain(chain) if isinstance(chain, str) else chain
        return np.array([self.bookmark(n).midpoint for n in c.bookmarks])

    def chain_point(self, chain: Chain | str, parameter: float | None = None) -> ChainPoint:
        """Which pair of bookmarks a parameter (default: the chain's own) falls between."""
        c = self.chain(chain) if isinstance(chain, str) else chain
        p = c.parameter if parameter is None else float(parameter)
        if not 0.0 <= p <= 1.0:
            raise InputError(f"chain {c.name!r}: parameter must be in [0, 1], got {p}")
        path = self.path(c)
        seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
        total = float(seg.sum())
        if total <= 0.0:  # every midpoint in one place: split the parameter evenly
            seg, total = np.ones(seg.size), float(seg.size)
        s = p * total
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        i = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, seg.size - 1))
        w = 0.0 if seg[i] == 0.0 else float(np.clip((s - cum[i]) / seg[i], 0.0, 1.0))
        return ChainPoint(c.bookmarks[i], c.bookmarks[i + 1], w)

    def bookmark_parameters(self, chain: Chain | str) -> np.ndarray:
        """(m,) the parameter in [0, 1] at which the path passes each of its bookmarks."""
        path = self.path(chain)
        seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
        if float(seg.sum()) <= 0.0:
            return np.linspace(0.0, 1.0, path.shape[0])
        cum = np.concatenate([[0.0], np.cumsum(seg)])
        parameters: np.ndarray = cum / cum[-1]
        return parameters

    # ------------------------------------------------------------------ edits
    def with_canvas(self, canvas: Canvas) -> Board:
        """This board with `canvas` added, or replacing the canvas of that name."""
        names = [c.name for c in self.canvases]
        if canvas.name in names:
            canvases = tuple(canvas if c.name == canvas.name else c for c in self.canvases)
        else:
            canvases = (*self.canvases, canvas)
        return replace(self, canvases=canvases)

    def with_canvas_transformed(self, name: str, motion: Similarity) -> Board:
        """This board with canvas `name` (InputError listing the known ones) moved, turned
        and scaled by `motion`, and every bookmark on it with it (their world points: each
        keeps its canvas coordinates, times the scale); chain paths follow their bookmarks."""
        canvas = self.canvas(name).transformed(motion)
        marks = tuple(
            replace(b, points=motion.apply(b.points)) if b.canvas == name else b
            for b in self.bookmarks
        )
        return replace(self.with_canvas(canvas), bookmarks=marks)

    def with_bookmark(self, bookmark: Bookmark) -> Board:
        """This board with a new bookmark (its name must be new)."""
        return replace(self, bookmarks=(*self.bookmarks, bookmark))

    def without_bookmark(self, name: str) -> Board:
        """This board without bookmark `name`; chains through it lose it, and a chain left
        with fewer than two bookmarks goes too."""
        self.bookmark(name)
        chains = []
        for c in self.chains:
            rest = tuple(n for n in c.bookmarks if n != name)
            if len(rest) == len(c.bookmarks):
                chains.append(c)
            elif len(rest) >= 2:
                chains.append(replace(c, bookmarks=rest, parameter=0.0))
        return Board(
            self.canvases, tuple(b for b in self.bookmarks if b.name != name), tuple(chains)
        )

    def with_chain(self, chain: Chain) -> Board:
        """This board with a new chain, or replacing the chain of that name."""
        if any(c.name == chain.name for c in self.chains):
            return replace(
                self, chains=tuple(chain if c.name == chain.name else c for c in self.chains)
            )
        return replace(self, chains=(*self.chains, chain))

    def without_chain(self, name: str) -> Board:
        """This board without chain `name` (its bookmarks stay)."""
        self.chain(name)
        return replace(self, chains=tuple(c for c in self.chains if c.name != name))
