"""What the session's parts share: the selection, a drag in progress, small helpers."""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco
import numpy as np

from squidgets3d.engine._editor import DragHandle, EditOutcome
from squidgets3d.engine._state import SessionState
from squidgets3d.matching import CurveMatch


@dataclass
class _Selection:
    index: int
    match: CurveMatch
    alternates: list[CurveMatch]
    pending: bool  # one_stroke: selected by a click, the next stroke manipulates it
    applied_edit: bool  # a one-stroke edit was made with this match (next candidate redoes)


@dataclass
class _Drag:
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


def _subsample(points: np.ndarray, k: int) -> np.ndarray:
    """At most k rows of points, evenly by index, keeping both ends (deterministic)."""
    if points.shape[0] <= k:
        return points
    return points[np.unique(np.linspace(0, points.shape[0] - 1, k).round().astype(int))]


def _rotation(quat: np.ndarray) -> np.ndarray:
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    return mat.reshape(3, 3)


def _reindexed(m: CurveMatch, index: int) -> CurveMatch:
    """The same match pointing at curve `index` of a new curve list."""
    return replace(m, index=index)


def _click_match(index: int, world: np.ndarray, point: np.ndarray) -> CurveMatch:
    """A one-correspondence match: the nearest point of polyline `world` (k, 3) to `point`."""
    a, b = world[:-1], world[1:]
    ab = b - a
    t = np.clip(
        np.einsum("ij,ij->i", point - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-18),
        0.0,
        1.0,
    )
    near = a + t[:, None] * ab
    i = int(np.argmin(np.linalg.norm(near - point, axis=1)))
    cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(ab, axis=1))])
    param = cum[i] + t[i] * np.linalg.norm(ab[i])
    transform = np.eye(4)
    transform[:3, 3] = point - near[i]
    return CurveMatch(
        index,
        float(np.linalg.norm(point - near[i])),
        0.0,
        np.array([param]),
        np.zeros(1),
        near[i][None, :].copy(),
        np.array(point, dtype=float)[None, :],
        transform,
        click=True,
    )
