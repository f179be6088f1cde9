"""`CurveSet`: many squidget curves whose world shapes are computed in one vectorised pass."""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field

import mujoco
import numpy as np

from squidgets3d.curves._model import SquidgetCurve
from squidgets3d.errors import InputError


@dataclass(frozen=True, eq=False)
class CurveSet:
    """The curves of a scene, their points stacked: `bodies (n,)`, `local_points (n, 3)` [m].

    Curve i owns rows `offsets[i]:offsets[i + 1]`. `world_points(data)` runs one gather and
    one batched rotation for all curves (one curve at a time costs ~5 us each in numpy call
    overhead, so a scene's 50 curves would take 0.25 ms; the set takes ~0.05 ms).
    """

    curves: tuple[SquidgetCurve, ...]
    bodies: np.ndarray = field(init=False)
    local_points: np.ndarray = field(init=False)
    offsets: np.ndarray = field(init=False)
    _bounds: tuple[tuple[int, int], ...] = field(init=False, repr=False)
    _index: dict[str, int] = field(init=False, repr=False)

    def __init__(self, curves: Iterable[SquidgetCurve]) -> None:
        items = tuple(curves)
        for c in items:
            if not isinstance(c, SquidgetCurve):
                raise InputError(f"CurveSet: expected SquidgetCurve items, got {type(c).__name__}")
        names = [c.name for c in items]
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise InputError(f"CurveSet: curve names must be unique; repeated: {dup}")
        sizes = [len(c) for c in items]
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.intp)
        bodies = np.concatenate([c.bodies for c in items]) if items else np.zeros(0, dtype=np.intp)
        local = np.concatenate([c.local_points for c in items]) if items else np.zeros((0, 3))
        for arr in (offsets, bodies, local):
            arr.setflags(write=False)
        object.__setattr__(self, "curves", items)
        object.__setattr__(self, "bodies", bodies)
        object.__setattr__(self, "local_points", local)
        object.__setattr__(self, "offsets", offsets)
        bounds = tuple(zip(offsets[:-1].tolist(), offsets[1:].tolist(), strict=True))
        object.__setattr__(self, "_bounds", bounds)
        object.__setattr__(self, "_index", {n: i for i, n in enumerate(names)})

    def __len__(self) -> int:
        return len(self.curves)

    def __iter__(self) -> Iterator[SquidgetCurve]:
        return iter(self.curves)

    def index(self, name: str) -> int:
        """Position of the curve called `name`, with the known names in the error."""
        try:
            return self._index[name]
        except KeyError:
            raise InputError(
                f"unknown curve {name!r}; known: {', '.join(self._index) or 'none'}"
            ) from None

    def world_points(self, data: mujoco.MjData) -> np.ndarray:
        """(n, 3) [m] every curve's points, stacked (needs `mj_kinematics` on `data`)."""
        rot = data.xmat[self.bodies].reshape(-1, 3, 3)
        points: np.ndarray = data.xpos[self.bodies] + np.einsum(
            "kij,kj->ki", rot, self.local_points
        )
        return points

    def world_points_each(self, data: mujoco.MjData) -> tuple[np.ndarray, ...]:
        """Each curve's (k_i, 3) [m] world points (views into one stacked array)."""
        stacked = self.world_points(data)
        return tuple(stacked[a:b] for a, b in self._bounds)
