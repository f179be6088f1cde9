"""Checking the arguments of :func:`match_curves`: clear errors naming the argument."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from scenes.json_fields import MAX_ABS_COORDINATE
from squidgets3d.errors import MatchInputError
from squidgets3d.matching._validate_kernels import curve_summaries
from squidgets3d.matching._weights import MatchWeights

_BOOL_TYPES = {bool, np.bool_}


class CheckedInput(NamedTuple):
    """Validated input: ``stroke (n, 3)``, ``curves`` list of ``(m_i, 3)`` (also kept as
    ``arrays``: the matcher replaces ``curves`` by centred ones), their vertices one curve
    after another ``stacked (N, 3)`` with each curve's first row ``starts (C,)``, ``closed
    (C,)`` bools, the ``longest (C,)`` segment of each curve [m] and its ``lengths (C,)`` [m]
    (closing segment included), the corners ``low``, ``high`` ``(C, 3)`` of their bounding
    boxes, ``eye (3,)`` or None, ``top_k``, ``max_energy``."""

    stroke: np.ndarray
    curves: Sequence[np.ndarray]
    arrays: list[np.ndarray]
    stacked: np.ndarray
    starts: np.ndarray
    closed: np.ndarray
    longest: np.ndarray
    lengths: np.ndarray
    low: np.ndarray
    high: np.ndarray
    eye: np.ndarray | None
    top_k: int | None
    max_energy: float


def _float_array(value: npt.ArrayLike, name: str) -> np.ndarray:
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise MatchInputError(f"{name}: expected numbers, got {type(value).__name__}") from exc


def _curve_arrays(curves: Sequence[npt.ArrayLike]) -> tuple[list[np.ndarray], np.ndarray]:
    """The curves as float arrays ``(m_i, 3)``, ``m_i >= 2``, and their sizes ``m_i``."""
    arrays = [
        c if type(c) is np.ndarray and c.dtype == np.float64 else _float_array(c, f"curves[{i}]")
        for i, c in enumerate(curves)
    ]
    sizes = np.empty(len(arrays), dtype=np.int64)
    for i, array in enumerate(arrays):
        shape = array.shape
        if len(shape) != 2 or shape[1] != 3 or shape[0] < 2:
            raise MatchInputError(f"curves[{i}]: expected an (m, 3) array with m >= 2, got {shape}")
        sizes[i] = shape[0]
    return arrays, sizes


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
    if np.any(np.abs(points) > MAX_ABS_COORDINATE):
        raise MatchInputError(
            f"stroke: coordinates must lie within +-{MAX_ABS_COORDINATE:g} m, got "
            f"{float(np.max(np.abs(points))):g}"
        )
    if isinstance(curves, np.ndarray) and curves.ndim == 2:
        raise MatchInputError("curves: expected a sequence of (m, 3) arrays, got one array")
    try:
        count = len(curves)
    except TypeError as exc:
        raise MatchInputError(f"curves: expected a sequence, got {type(curves).__name__}") from exc
    if count == 0:
        raise MatchInputError("curves: expected at least one curve, got an empty sequence")
    arrays, sizes = _curve_arrays(curves)
    stacked = np.ascontiguousarray(np.concatenate(arrays))  # one layout: one compilation
    starts = np.zeros(count, dtype=np.int64)
    np.cumsum(sizes[:-1], out=starts[1:])
    bad, lengths, longest, closing, low, high = curve_summaries(stacked, starts)
    if bad >= 0:
        raise MatchInputError(f"curves[{bad}]: contains NaN or infinite values")
    outside = np.flatnonzero(np.any((low < -MAX_ABS_COORDINATE) | (high > MAX_ABS_COORDINATE), 1))
    if outside.size:  # bounded coordinates keep every length (sums of segments) finite
        raise MatchInputError(
            f"curves[{int(outside[0])}]: coordinates must lie within +-{MAX_ABS_COORDINATE:g} m"
        )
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
        if (
            eye_array.shape != (3,)
            or not np.all(np.isfinite(eye_array))
            or np.any(np.abs(eye_array) > MAX_ABS_COORDINATE)
        ):
            raise MatchInputError(
                f"eye: expected 3 finite numbers [m] within +-{MAX_ABS_COORDINATE:g}, got {eye!r}"
            )
    if top_k is not None and (
        isinstance(top_k, bool) or not isinstance(top_k, int | np.integer) or top_k < 1
    ):
        raise MatchInputError(f"top_k: expected None or an integer >= 1, got {top_k!r}")
    limit = weights.max_energy if max_energy is None else max_energy
    if not isinstance(limit, int | float | np.floating) or math.isnan(limit):
        raise MatchInputError(f"max_energy: expected None or a number, got {max_energy!r}")
    longest = np.where(flags, np.maximum(longest, closing), longest)
    lengths = np.where(flags, lengths + closing, lengths)
    return CheckedInput(
        points,
        arrays,
        arrays,
        stacked,
        starts,
        flags,
        longest,
        lengths,
        low,
        high,
        eye_array,
        None if top_k is None else int(top_k),
        float(limit),
    )
