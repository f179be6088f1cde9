"""Checking the arguments of :func:`match_curves`: clear errors naming the argument."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from squidgets3d.errors import MatchInputError
from squidgets3d.matching._weights import MatchWeights

_BOOL_TYPES = {bool, np.bool_}


class CheckedInput(NamedTuple):
    """Validated input: ``stroke (n, 3)``, ``curves`` list of ``(m_i, 3)`` (also kept as
    ``arrays``: the matcher replaces ``curves`` by centred ones), their vertices as coordinate
    rows ``columns (3, N)`` with ``starts (C,)``, ``closed (C,)`` bools, the ``longest (C,)``
    segment of each curve [m] and its ``lengths (C,)`` [m] (closing segment included),
    ``eye (3,)`` or None, ``top_k``, ``max_energy``."""

    stroke: np.ndarray
    curves: Sequence[np.ndarray]
    arrays: list[np.ndarray]
    columns: np.ndarray
    starts: np.ndarray
    closed: np.ndarray
    longest: np.ndarray
    lengths: np.ndarray
    eye: np.ndarray | None
    top_k: int | None
    max_energy: float


def _float_array(value: npt.ArrayLike, name: str) -> np.ndarray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise MatchInputError(f"{name}: expected numbers, got {type(value).__name__}") from exc


def _curve_arrays(curves: Sequence[npt.ArrayLike]) -> list[np.ndarray]:
    """The curves as float arrays ``(m_i, 3)``, ``m_i >= 2``."""
    arrays = [
        c if type(c) is np.ndarray and c.dtype == np.float64 else _float_array(c, f"curves[{i}]")
        for i, c in enumerate(curves)
    ]
    for i, array in enumerate(arrays):
        shape = array.shape
        if len(shape) != 2 or shape[1] != 3 or shape[0] < 2:
            raise MatchInputError(f"curves[{i}]: expected an (m, 3) array with m >= 2, got {shape}")
    return arrays


def check_inputs(
    stroke: npt.ArrayLike,
    curves: Sequence[npt.ArrayLike],
    closed: Sequence[bool] | None,
    weights: MatchWeights,
    eye: npt.ArrayLike | None,
    top_k: int | None,
    max_energy: float | None,
) -> CheckedInput:
    """Validate and convert; raises :class:`MatchInputError` naming the bad argument."""
    points = _float_array(stroke, "stroke")
    if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 1:
        raise MatchInputError(f"stroke: expected an (n, 3) array with n >= 1, got {points.shape}")
    if not np.all(np.isfinite(points)):
        raise MatchInputError("stroke: contains NaN or infinite values")
    if isinstance(curves, np.ndarray) and curves.ndim == 2:
        raise MatchInputError("curves: expected a sequence of (m, 3) arrays, got one array")
    try:
        count = len(curves)
    except TypeError as exc:
        raise MatchInputError(f"curves: expected a sequence, got {type(curves).__name__}") from exc
    if count == 0:
        raise MatchInputError("curves: expected at least one curve, got an empty sequence")
    arrays = _curve_arrays(curves)
    # Coordinate rows (3, N): elementwise work on (N, 3) runs a 3-long inner loop, much slower.
    columns = np.concatenate([a.T for a in arrays], axis=1)
    sizes = np.array([a.shape[0] for a in arrays])
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    if not np.isfinite(columns.sum()):  # finite when all are (unless it overflows)
        bad = [i for i, a in enumerate(arrays) if not np.all(np.isfinite(a))]
        if bad:
            raise MatchInputError(f"curves[{bad[0]}]: contains NaN or infinite values")
    diffs = columns[:, 1:] - columns[:, :-1]  # ``np.diff``
    diffs *= diffs
    steps = diffs[0] + diffs[1]
    steps += diffs[2]
    np.sqrt(steps, out=steps)
    steps[starts[1:] - 1] = 0.0  # no step between curves
    lengths = np.add.reduceat(np.append(steps, 0.0), starts)
    if np.any(lengths <= 0.0):
        bad = int(np.flatnonzero(lengths <= 0.0)[0])
        raise MatchInputError(f"curves[{bad}]: zero-length curve (all points coincide)")
    if closed is None:
        flags = np.zeros(count, dtype=bool)
    else:
        try:
            values = list(closed)
        except TypeError as exc:
            raise MatchInputError("closed: expected a sequence of bools, one per curve") from exc
        if len(values) != count:
            raise MatchInputError(
                f"closed: expected one bool per curve ({count}), got {len(values)}"
            )
        if not set(map(type, values)) <= _BOOL_TYPES:  # bool and np.bool_ have no subclasses
            raise MatchInputError("closed: expected bools (True/False)")
        flags = np.array(values, dtype=bool)
    if not isinstance(weights, MatchWeights):
        raise MatchInputError(
            f"weights: expected MatchWeights (e.g. MatchWeights.preset('select')), got "
            f"{type(weights).__name__}"
        )
    eye_array = None
    if eye is not None:
        eye_array = _float_array(eye, "eye")
        if eye_array.shape != (3,) or not np.all(np.isfinite(eye_array)):
            raise MatchInputError(f"eye: expected 3 finite numbers [m], got {eye!r}")
    if top_k is not None and (
        isinstance(top_k, bool) or not isinstance(top_k, int | np.integer) or top_k < 1
    ):
        raise MatchInputError(f"top_k: expected None or an integer >= 1, got {top_k!r}")
    limit = weights.max_energy if max_energy is None else max_energy
    if not isinstance(limit, int | float | np.floating) or math.isnan(limit):
        raise MatchInputError(f"max_energy: expected None or a number, got {max_energy!r}")
    ends = np.append(starts[1:], columns.shape[1]) - 1
    longest = np.maximum.reduceat(np.append(steps, 0.0), starts)
    closing = np.linalg.norm((columns[:, ends] - columns[:, starts]).T, axis=1)
    longest = np.where(flags, np.maximum(longest, closing), longest)
    lengths = np.where(flags, lengths + closing, lengths)
    return CheckedInput(
        points,
        arrays,
        arrays,
        columns,
        starts,
        flags,
        longest,
        lengths,
        eye_array,
        None if top_k is None else int(top_k),
        float(limit),
    )
