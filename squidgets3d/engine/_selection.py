"""The selection state the session's parts share (`Picked`), a drag in progress (`Drag`),
and the small match helpers they use."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from squidgets3d.document import SessionState
from squidgets3d.engine._editor import DragHandle, EditOutcome
from squidgets3d.matching import CurveMatch
from squidgets3d.polyline import closest_points_on_polyline


@dataclass
class Selection:
    """The selected curve (`index` into the shown curves), its match and the next
    candidates."""

    index: int
    match: CurveMatch
    alternates: list[CurveMatch]
    pending: bool  # one_stroke: selected by a click, the next stroke manipulates it
    applied_edit: bool  # a one-stroke edit was made with this match (next candidate redoes)


@dataclass
class Drag:
    """A select-drag (or chain scrub) in progress, held by one hand."""

    hand: str
    index: int
    points: np.ndarray  # (v,) dragged vertex indices
    start_points: np.ndarray  # (v, 3) [m] their world positions when the drag began
    start_rot: np.ndarray  # (3, 3) controller orientation when the drag began
    start_pos: np.ndarray  # (3,) [m] controller position when the drag began
    qpos_before: np.ndarray
    handle: DragHandle | None  # None for a chain scrub (each sample restores a blend)
    state_before: SessionState
    last: EditOutcome | None = None
    chain: str | None = None  # scrubbing along this chain's path
    parameter: float = 0.0


@dataclass
class Picked:
    """What is picked now: the selection (None: nothing), whether the last attempt
    selected nothing, and the live match of the stroke being drawn (curve name, energy)."""

    selection: Selection | None = None
    nothing: bool = False
    live: tuple[str, float] | None = None

    def select(self, selection: Selection | None) -> None:
        """A new selection (None: cleared); the last attempt did select something."""
        self.selection, self.nothing = selection, False

    def select_nothing(self) -> None:
        """A stroke selected nothing: the selection is cleared and the view says so."""
        self.selection, self.nothing = None, True

    def clear(self) -> None:
        """Nothing selected, nothing reported, no live match (a new workflow or document)."""
        self.selection, self.nothing, self.live = None, False, None


def subsample(points: np.ndarray, k: int) -> np.ndarray:
    """At most k rows of points, evenly by index, keeping both ends (deterministic)."""
    if points.shape[0] <= k:
        return points
    rows: np.ndarray = points[np.unique(np.linspace(0, points.shape[0] - 1, k).round().astype(int))]
    return rows


def reindexed(m: CurveMatch, index: int) -> CurveMatch:
    """The same match pointing at curve `index` of a new curve list."""
    return replace(m, index=index)


def click_match(index: int, world: np.ndarray, point: np.ndarray) -> CurveMatch:
    """A one-correspondence match: the nearest point of polyline `world` (k, 3) to `point`."""
    closest, params, distances = closest_points_on_polyline(world, point)
    transform = np.eye(4)
    transform[:3, 3] = point - closest[0]
    return CurveMatch(
        index,
        float(distances[0]),
        0.0,
        params,
        np.zeros(1),
        closest,
        np.array(point, dtype=float)[None, :],
        transform,
        click=True,
    )
