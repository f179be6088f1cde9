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
from squidgets3d.matching._corners import detect_corners
from squidgets3d.matching._energy import CurveGeometry, Scored, sample_segments
from squidgets3d.matching._icp import icp_many
from squidgets3d.matching._prepare import (
    MAX_CURVE_SAMPLES,
    MAX_CURVE_SPACING,
    PreparedStroke,
    depth_metric,
    prepare_stroke,
)
from squidgets3d.matching._prune import energy_lower_bounds
from squidgets3d.matching._result import CurveMatch, EnergyTerms
from squidgets3d.matching._rigid import homogeneous, kabsch
from squidgets3d.matching._validate import CheckedInput, check_inputs
from squidgets3d.matching._weights import MatchWeights
from squidgets3d.polyline import (
    arc_length_params,
    close_polyline,
    drop_duplicate_points,
    points_at_arc_length,
)

_log = logging.getLogger(__name__)

_DEFAULT_WEIGHTS = MatchWeights.preset("one_stroke")
# Candidates aligned by one batched ICP: few first (the best is usually among them and then
# prunes the rest), more in later batches.
_FIRST_BATCH = 1
_BATCH = 4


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
    stacked = checked.stacked - origin
    checked = checked._replace(
        stroke=checked.stroke - origin,
        stacked=stacked,
        curves=_Slices(stacked, checked.starts),
        eye=None if checked.eye is None else checked.eye - origin,
    )
    return [_moved(m, origin) for m in _match_centred(checked, weights, prune)]


class _Slices(Sequence[np.ndarray]):
    """The curves as views into the stacked vertices, made only when asked for (most are
    pruned without being looked at)."""

    def __init__(self, stacked: np.ndarray, starts: np.ndarray) -> None:
        self._stacked = stacked
        self._bounds = np.append(starts, stacked.shape[0]).tolist()

    def __len__(self) -> int:
        return len(self._bounds) - 1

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
        return self._stacked[self._bounds[index] : self._bounds[index + 1]]


def _moved(match: CurveMatch, origin: np.ndarray) -> CurveMatch:
    """The match of centred input back in the caller's coordinates."""
    transform = match.transform.copy()
    transform[:3, 3] += origin - transform[:3, :3] @ origin
    return dataclasses.replace(
        match,
        curve_points=match.curve_points + origin,
        stroke_points=match.stroke_points + origin,
        transform=transform,
    )


def _match_centred(checked: CheckedInput, weights: MatchWeights, prune: bool) -> list[CurveMatch]:
    points = drop_duplicate_points(checked.stroke)
    metric = depth_metric(checked.eye, points.mean(axis=0), weights.depth)
    input_params = arc_length_params(points)
    if points.shape[0] == 1 or input_params[-1] < weights.click_radius:
        click = points.mean(axis=0)
        bounds = (
            energy_lower_bounds(
                click[None, :],
                checked.stacked,
                checked.starts,
                checked.longest,
                _metric_or_none(metric),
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
        return _finish(found, checked.top_k)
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
    count = len(checked.curves)
    if prune:
        # The spatial energy measures distances to the resampled curve, whose chords lie
        # within half a sample spacing of the input polyline: that slack joins the bound's.
        view_spacing = np.maximum(
            min(prepared.spacing, MAX_CURVE_SPACING), checked.lengths / (MAX_CURVE_SAMPLES - 1)
        )
        bounds = energy_lower_bounds(
            prepared.spatial,
            checked.stacked,
            checked.starts,
            checked.longest + view_spacing,
            _metric_or_none(metric),
            weights.translation,
            checked.max_energy,
        )
    else:
        bounds = np.full(count, -np.inf)
    order = np.argsort(bounds, kind="stable")
    scored: list[tuple[float, int, Scored, CurveGeometry]] = []
    limit = checked.max_energy
    examined = 0
    samples, _ = icp_samples(prepared)
    position = 0
    while position < count and bounds[order[position]] <= limit:
        # ICP for a batch of the next candidates at once (numpy overhead is paid once).
        size = _FIRST_BATCH if position == 0 else _BATCH
        batch = [int(i) for i in order[position : position + size] if bounds[i] <= limit]
        position += len(batch)
        geometries = [_geometry(checked.curves[i], bool(checked.closed[i]), metric) for i in batch]
        setups = [setup_curve(prepared, g) for g in geometries]
        fits = icp_many(
            samples,
            [(s.base.points, s.base.params) for s in setups],
            [not g.closed for g in geometries],
            [s.spacing for s in setups],
        )
        for index, geometry, setup, fit in zip(batch, geometries, setups, fits, strict=True):
            if bounds[index] > limit:
                break
            examined += 1
            result = match_curve(prepared, corners, geometry, metric, weights, setup, fit)
            if result.energy > checked.max_energy:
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
        _to_match(index, result, geometry, prepared, points, input_params)
        for _, index, result, geometry in scored
    ]


def _metric_or_none(metric: np.ndarray) -> np.ndarray | None:
    return None if np.array_equal(metric, np.eye(3)) else metric


def _geometry(curve: np.ndarray, closed: bool, metric: np.ndarray) -> CurveGeometry:
    polyline = close_polyline(curve) if closed else curve
    return CurveGeometry(polyline, arc_length_params(polyline), polyline @ metric.T, closed)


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
) -> CurveMatch:
    samples = sample_segments(result.anchors, stroke.spacing)
    keep = np.ones(samples.s.shape[0], dtype=bool)
    keep[1:] = (np.diff(samples.s) != 0.0) | (np.diff(samples.u) != 0.0)
    s, u = samples.s[keep], samples.u[keep]
    stroke_params = np.interp(s, stroke.params, stroke.input_params)
    stroke_points = points_at_arc_length(points, stroke_params, params=input_params)
    curve_params = result.view.to_input(u)
    if geometry.closed:
        curve_params = np.where(curve_params >= geometry.params[-1], 0.0, curve_params)
    curve_points = points_at_arc_length(geometry.polyline, curve_params, params=geometry.params)
    rotation, translation = kabsch(curve_points, stroke_points)
    return CurveMatch(
        index=index,
        energy=result.energy,
        coverage=result.coverage,
        curve_params=curve_params,
        stroke_params=stroke_params,
        curve_points=curve_points,
        stroke_points=stroke_points,
        transform=homogeneous(rotation, translation),
        terms=EnergyTerms(**result.terms),
    )
