"""``match_curves``: which curve (and which part of it) a stroke means."""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Sequence
from typing import overload

import numpy as np
import numpy.typing as npt

from squidgets3d.matching._candidate import icp_samples, match_curve, setup_curve
from squidgets3d.matching._click import match_click
from squidgets3d.matching._corners import Corners, detect_corners
from squidgets3d.matching._energy import CurveGeometry, Scored, sample_segments
from squidgets3d.matching._fast import arc_params, at_arc_length
from squidgets3d.matching._icp import icp_many
from squidgets3d.matching._prepare import (
    MAX_CURVE_SAMPLES,
    MAX_CURVE_SPACING,
    PreparedStroke,
    curve_spacing,
    depth_metric,
    prepare_stroke,
)
from squidgets3d.matching._prune import energy_lower_bounds, refined_lower_bounds
from squidgets3d.matching._result import CurveMatch, EnergyTerms
from squidgets3d.matching._rigid import homogeneous, kabsch
from squidgets3d.matching._validate import CheckedInput, check_inputs
from squidgets3d.matching._weights import MatchWeights
from squidgets3d.polyline import drop_duplicate_points

_log = logging.getLogger(__name__)

_DEFAULT_WEIGHTS = MatchWeights.preset("one_stroke")
# Curves given the exact bound at a time, and aligned by one batched ICP at most.
_CHUNK = 8
_BATCH = 4
# Curves whose bound is at most this many times the best bound join its (first) batch.
_REACH = 1.5


def match_curves(
    stroke: npt.ArrayLike,
    curves: Sequence[npt.ArrayLike],
    *,
    closed: Sequence[bool] | None = None,
    weights: MatchWeights = _DEFAULT_WEIGHTS,
    eye: npt.ArrayLike | None = None,
    top_k: int | None = None,
    max_energy: float | None = None,
) -> list[CurveMatch]:
    """Match a stroke against curves; the best match first.

    Args:
        stroke: ``(n, 3)`` [m] stroke samples in drawing order, ``n >= 1`` (repeated samples
            are dropped). One point, or a stroke shorter than ``weights.click_radius``, is a
            click.
        curves: sequence of ``(m_i, 3)`` [m] polylines, ``m_i >= 2``, of positive length.
        closed: one bool per curve (default: all open).
        weights: the workflow's weights (:meth:`MatchWeights.preset`).
        eye: ``(3,)`` [m] viewer eye position: error along the view ray then weighs
            ``weights.depth`` times lateral error.
        top_k: return only the best ``k`` matches.
        max_energy: drop matches worse than this (default ``weights.max_energy``; pass
            ``math.inf`` to keep all). An empty list means nothing is selected.

    Returns:
        Matches sorted by energy (ties by index). Deterministic, and invariant to a rigid
        motion applied to stroke, curves and eye together.

    Raises:
        MatchInputError: (a ``ValueError``) on malformed input, naming the argument.
    """
    return _match_curves(
        stroke,
        curves,
        closed=closed,
        weights=weights,
        eye=eye,
        top_k=top_k,
        max_energy=max_energy,
        prune=True,
    )


def _match_curves(
    stroke: npt.ArrayLike,
    curves: Sequence[npt.ArrayLike],
    *,
    closed: Sequence[bool] | None,
    weights: MatchWeights,
    eye: npt.ArrayLike | None,
    top_k: int | None,
    max_energy: float | None,
    prune: bool,
) -> list[CurveMatch]:
    """:func:`match_curves`; ``prune=False`` matches every curve fully (for tests)."""
    checked = check_inputs(stroke, curves, closed, weights, eye, top_k, max_energy)
    # Work relative to the stroke's centre: rounding then does not depend on where the scene
    # sits (translation invariance to the last bits that decide nearest neighbours).
    origin = checked.stroke.mean(axis=0)
    checked = checked._replace(
        stroke=checked.stroke - origin,
        curves=_Slices(checked.curves, origin),
        eye=None if checked.eye is None else checked.eye - origin,
    )
    return _match_centred(checked, origin, weights, prune)


class _Slices(Sequence[np.ndarray]):
    """The curves relative to ``origin``, made only when asked for (most are pruned without
    being looked at)."""

    def __init__(self, curves: Sequence[np.ndarray], origin: np.ndarray) -> None:
        self._curves = curves
        self._origin = origin

    def __len__(self) -> int:
        return len(self._curves)

    @overload
    def __getitem__(self, index: int) -> np.ndarray: ...

    @overload
    def __getitem__(self, index: slice) -> list[np.ndarray]: ...

    def __getitem__(self, index: int | slice) -> np.ndarray | list[np.ndarray]:
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(len(self)))]
        if index < 0:
            index += len(self)
        if not 0 <= index < len(self):
            raise IndexError(index)
        # Row-major whatever the caller's layout (rounding of later products may depend on it).
        curve: np.ndarray = np.ascontiguousarray(self._curves[index]) - self._origin
        return curve


def _uncentred(transform: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """A transform of coordinates relative to ``origin`` in the caller's coordinates."""
    moved = transform.copy()
    moved[:3, 3] += origin - moved[:3, :3] @ origin
    return moved


def _moved(match: CurveMatch, origin: np.ndarray) -> CurveMatch:
    """The match of centred input back in the caller's coordinates."""
    return dataclasses.replace(
        match,
        curve_points=match.curve_points + origin,
        stroke_points=match.stroke_points + origin,
        transform=_uncentred(match.transform, origin),
    )


def _match_centred(
    checked: CheckedInput, origin: np.ndarray, weights: MatchWeights, prune: bool
) -> list[CurveMatch]:
    """:func:`match_curves` on input relative to ``origin`` (``checked.stacked`` is not: the
    curves that matter are moved as needed); the matches in the caller's coordinates."""
    points = _drop_repeats(checked.stroke)
    metric = depth_metric(checked.eye, points.mean(axis=0), weights.depth)
    input_params = arc_params(points)
    if points.shape[0] == 1 or input_params[-1] < weights.click_radius:
        click = points.mean(axis=0)
        bounds = (
            energy_lower_bounds(
                click[None, :],
                checked.stacked,
                origin,
                checked.starts,
                checked.low,
                checked.high,
                checked.longest,
                metric,
                weights.translation,
            )
            if prune
            else np.zeros(len(checked.curves))
        )
        found = match_click(
            click,
            checked.curves,
            checked.closed,
            bounds,
            metric,
            translation=weights.translation,
            click_radius=weights.click_radius,
            max_energy=checked.max_energy,
        )
        return [_moved(m, origin) for m in _finish(found, checked.top_k)]
    prepared, corners = _prepare(points, weights)
    count = len(checked.curves)
    if prune:
        bounds = _coarse_bounds(prepared, checked, origin, metric, weights, checked.max_energy)
    else:
        bounds = np.full(count, -np.inf)
    order = np.argsort(bounds, kind="stable")
    scored: list[tuple[float, int, Scored, CurveGeometry]] = []
    limit = checked.max_energy
    examined = 0
    samples, _ = icp_samples(prepared)
    mapped_samples = prepared.spatial @ metric.T
    mapped_corners = at_arc_length(prepared.points, prepared.params, corners.params) @ metric.T
    position = 0
    first = True
    while position < count and bounds[order[position]] <= limit:
        # Curves in the order of the coarse bound, a chunk at a time: the chunk gets the exact,
        # tighter bound and is aligned in batches (one compiled ICP call a batch) in the
        # order of that bound. The first chunk is the best curve and those near it: usually
        # the match is among them, and then prunes the rest.
        size = _CHUNK
        if first:
            reach = min(limit, _REACH * max(float(bounds[order[0]]), 0.0))
            size = 1
            while size < min(_BATCH, count) and bounds[order[size]] <= reach:
                size += 1
        chunk = [int(i) for i in order[position : position + size] if bounds[i] <= limit]
        position += len(chunk)
        geometries = {
            i: _geometry(checked.curves[i], bool(checked.closed[i]), metric) for i in chunk
        }
        spacings = {
            i: curve_spacing(float(geometries[i].params[-1]), prepared.spacing) for i in chunk
        }
        fine = {i: float(bounds[i]) for i in chunk}
        queue = chunk
        if prune and (len(chunk) > 1 or not first):
            refined = _exact_bounds(
                mapped_samples,
                mapped_corners,
                [geometries[i] for i in chunk],
                [spacings[i] for i in chunk],
                weights,
            )
            fine = {i: max(fine[i], r) for i, r in zip(chunk, refined.tolist(), strict=True)}
            queue = sorted(chunk, key=lambda i: fine[i])
        batch_size = _BATCH
        if first:
            # The first batch: the best by the exact bound and those within reach of it.
            reach = _REACH * max(fine[queue[0]], 0.0)
            batch_size = 1
            while batch_size < len(queue) and fine[queue[batch_size]] <= reach:
                batch_size += 1
            first = False
        while queue and fine[queue[0]] <= limit:
            batch = [i for i in queue[:batch_size] if fine[i] <= limit]
            queue = queue[batch_size:]
            batch_size = _BATCH
            setups = [setup_curve(prepared, geometries[i], spacings[i]) for i in batch]
            fits = icp_many(
                samples,
                [(s.base.points, s.base.params) for s in setups],
                [not geometries[i].closed for i in batch],
                [s.spacing for s in setups],
            )
            for index, setup, fit in zip(batch, setups, fits, strict=True):
                if fine[index] > limit:
                    continue
                examined += 1
                geometry = geometries[index]
                # The early exit inside is pruning too: brute force scores everything.
                result = match_curve(
                    prepared,
                    corners,
                    geometry,
                    metric,
                    weights,
                    setup,
                    fit,
                    limit if prune else np.inf,
                )
                if result is None or result.energy > checked.max_energy:
                    continue
                scored.append((result.energy, index, result, geometry))
                if checked.top_k is not None and len(scored) >= checked.top_k:
                    scored.sort(key=lambda item: (item[0], item[1]))
                    del scored[checked.top_k :]
                    limit = min(checked.max_energy, scored[-1][0])
    _log.debug("matched %d of %d curves fully", examined, count)
    scored.sort(key=lambda item: (item[0], item[1]))
    if checked.top_k is not None:
        del scored[checked.top_k :]
    return [
        _to_match(index, result, geometry, prepared, points, input_params, origin)
        for _, index, result, geometry in scored
    ]


def _exact_bounds(
    mapped_samples: np.ndarray,
    mapped_corners: np.ndarray,
    geometries: list[CurveGeometry],
    spacings: list[float],
    weights: MatchWeights,
) -> np.ndarray:
    """The exact lower bounds (``_prune.refined_lower_bounds``) of some curves' energies."""
    return refined_lower_bounds(
        mapped_samples,
        mapped_corners,
        [g.metric_polyline for g in geometries],
        0.5 * np.array(spacings),
        weights.translation,
        weights.corner,
    )


def _lower_bounds(
    stroke: npt.ArrayLike,
    curves: Sequence[npt.ArrayLike],
    *,
    closed: Sequence[bool] | None,
    weights: MatchWeights,
    eye: npt.ArrayLike | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Both pruning bounds of every curve, ``(coarse, exact)`` (for tests; not for clicks)."""
    checked = check_inputs(stroke, curves, closed, weights, eye, None, None)
    origin = checked.stroke.mean(axis=0)
    points = drop_duplicate_points(checked.stroke - origin)
    eye_c = None if checked.eye is None else checked.eye - origin
    metric = depth_metric(eye_c, points.mean(axis=0), weights.depth)
    prepared, corners = _prepare(points, weights)
    coarse = _coarse_bounds(prepared, checked, origin, metric, weights)
    slices = _Slices(checked.curves, origin)
    geometries = [_geometry(slices[i], bool(checked.closed[i]), metric) for i in range(len(slices))]
    exact = _exact_bounds(
        prepared.spatial @ metric.T,
        at_arc_length(prepared.points, prepared.params, corners.params) @ metric.T,
        geometries,
        [curve_spacing(float(g.params[-1]), prepared.spacing) for g in geometries],
        weights,
    )
    return coarse, exact


def _prepare(points: np.ndarray, weights: MatchWeights) -> tuple[PreparedStroke, Corners]:
    """The prepared stroke (resampled, smoothed, hooks cut) and its corners."""
    prepared = prepare_stroke(
        points,
        smoothing=weights.smoothing,
        min_angle=weights.corner_angle,
        corner_scale=weights.corner_scale,
    )
    corners = detect_corners(
        prepared.points,
        prepared.params,
        prepared.spacing,
        min_angle=weights.corner_angle,
        corner_scale=weights.corner_scale,
    )
    return prepared, corners


def _coarse_bounds(
    prepared: PreparedStroke,
    checked: CheckedInput,
    origin: np.ndarray,
    metric: np.ndarray,
    weights: MatchWeights,
    limit: float = np.inf,
) -> np.ndarray:
    """The coarse lower bound of every curve's energy (`energy_lower_bounds`). The spatial
    energy measures distances to the resampled curve, whose chords lie within half a sample
    spacing of the input polyline: that slack joins the bound's."""
    view_spacing = np.maximum(
        min(prepared.spacing, MAX_CURVE_SPACING), checked.lengths / (MAX_CURVE_SAMPLES - 1)
    )
    return energy_lower_bounds(
        prepared.spatial,
        checked.stacked,
        origin,
        checked.starts,
        checked.low,
        checked.high,
        checked.longest + view_spacing,
        metric,
        weights.translation,
        limit,
    )


def _drop_repeats(points: np.ndarray) -> np.ndarray:
    """``polyline.drop_duplicate_points`` of a checked stroke (same arithmetic)."""
    if points.shape[0] == 1:
        return points.copy()
    steps = points[1:] - points[:-1]
    keep = np.empty(points.shape[0], dtype=bool)
    keep[0] = True
    np.greater(np.sqrt(np.add.reduce(steps * steps, axis=1)), 0.0, out=keep[1:])
    return points[keep]


def _geometry(curve: np.ndarray, closed: bool, metric: np.ndarray) -> CurveGeometry:
    # ``polyline.close_polyline`` without its checks (the curve is checked).
    polyline = np.concatenate([curve, curve[:1]]) if closed else curve
    return CurveGeometry(polyline, arc_params(polyline), polyline @ metric.T, closed)


def _finish(matches: list[CurveMatch], top_k: int | None) -> list[CurveMatch]:
    matches.sort(key=lambda m: (m.energy, m.index))
    return matches if top_k is None else matches[:top_k]


def _to_match(
    index: int,
    result: Scored,
    geometry: CurveGeometry,
    stroke: PreparedStroke,
    points: np.ndarray,
    input_params: np.ndarray,
    origin: np.ndarray,
) -> CurveMatch:
    """The match of centred input, in the caller's coordinates (built once: no ``_moved``)."""
    samples = sample_segments(result.anchors, stroke.spacing)
    keep = np.ones(samples.s.shape[0], dtype=bool)
    keep[1:] = (np.diff(samples.s) != 0.0) | (np.diff(samples.u) != 0.0)
    s, u = samples.s[keep], samples.u[keep]
    stroke_params = np.interp(s, stroke.params, stroke.input_params)
    stroke_points = at_arc_length(points, input_params, stroke_params)
    curve_params = result.view.to_input(u)
    if geometry.closed:
        curve_params = np.where(curve_params >= geometry.params[-1], 0.0, curve_params)
    curve_points = at_arc_length(geometry.polyline, geometry.params, curve_params)
    rotation, translation = kabsch(curve_points, stroke_points)
    return CurveMatch(
        index=index,
        energy=result.energy,
        coverage=result.coverage,
        curve_params=curve_params,
        stroke_params=stroke_params,
        curve_points=curve_points + origin,
        stroke_points=stroke_points + origin,
        transform=_uncentred(homogeneous(rotation, translation), origin),
        terms=EnergyTerms(**result.terms),
    )
