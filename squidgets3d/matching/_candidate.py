"""Matching one stroke against one curve: ICP and corner-DP correspondences, best kept.

``setup_curve`` resamples a curve into its view(s); ICP runs for several curves at once
(``_icp.icp_many``); ``match_curve`` then scores the correspondences of one curve.

Open curves are matched in both directions. Closed curves are first roughly aligned by ICP;
the curve is then unrolled into an open view whose cut lies opposite the stroke's middle, so
the curve's start point (its seam) plays no part: a stroke across it matches like anywhere.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from squidgets3d.matching._arcmap import ArcMap, fit_arc_map, unwrap_closed
from squidgets3d.matching._corners import Corners, detect_corners
from squidgets3d.matching._correspondence import corner_costs_many, match_corners
from squidgets3d.matching._energy import CurveGeometry, Scored, score_correspondence
from squidgets3d.matching._icp import IcpResult
from squidgets3d.matching._prepare import (
    CurveView,
    PreparedStroke,
    closed_view,
    curve_spacing,
    open_view,
    reversed_view,
)
from squidgets3d.matching._weights import MatchWeights

# Stroke samples used by ICP: every third of the prepared stroke.
_ICP_STRIDE = 3
# ICP's alignment is used when it reduces the RMS distance to the curve to this share.
_ICP_GAIN = 0.7
# Above this ICP rotation [rad], the unmoved correspondence is scored too.
_ICP_TURN = np.radians(20.0)


def _view_corners(view: CurveView, spacing: float, weights: MatchWeights) -> Corners:
    return detect_corners(
        view.points,
        view.params,
        spacing,
        min_angle=weights.corner_angle,
        corner_scale=weights.corner_scale,
    )


def _anchors_from_map(arc: ArcMap, length_p: float, length_q: float) -> np.ndarray:
    k, d = arc
    s0 = min(max(float(-d / k), 0.0), length_p)
    s1 = min(max(float((length_q - d) / k), 0.0), length_p)
    if s1 <= s0:  # no overlap: keep a degenerate match at the nearest end
        s0 = s1 = min(max(s0, 0.0), length_p)
    u0, u1 = (min(max(k * s + d, 0.0), length_q) for s in (s0, s1))
    return np.array([[s0, u0], [s1, u1]])


def _corners_inside(b: np.ndarray, lo: float, hi: float, margin: float) -> int:
    return int(np.count_nonzero((b > lo + margin) & (b < hi - margin)))


def _corner_margin(length: float, spacing: float) -> float:
    return max(4 * spacing, 0.06 * length)


class CurveSetup(NamedTuple):
    """A curve resampled for matching: sample ``spacing`` [m] and the ``base`` view ICP
    aligns to (forward; for closed curves cut at the start point)."""

    spacing: float
    base: CurveView


def setup_curve(
    stroke: PreparedStroke, curve: CurveGeometry, spacing: float | None = None
) -> CurveSetup:
    """Resample ``curve`` at about the stroke's spacing (``spacing``, see ``curve_spacing``)."""
    if spacing is None:
        spacing = curve_spacing(float(curve.params[-1]), stroke.spacing)
    if curve.closed:
        return CurveSetup(spacing, closed_view(curve.polyline, curve.params, spacing, 0.0, 1.0))
    return CurveSetup(spacing, open_view(curve.polyline, curve.params, spacing))


def _open_views(
    setup: CurveSetup, length_q: float, weights: MatchWeights
) -> dict[float, tuple[CurveView, np.ndarray]]:
    """Forward and reversed views of an open curve with their corners."""
    corners_f = _view_corners(setup.base, setup.spacing, weights).params
    return {
        1.0: (setup.base, corners_f),
        -1.0: (reversed_view(setup.base), length_q - corners_f[::-1]),
    }


def icp_samples(stroke: PreparedStroke) -> tuple[np.ndarray, np.ndarray]:
    """The stroke samples ICP aligns ``(k, 3)`` and their arc length ``(k,)``."""
    return stroke.points[::_ICP_STRIDE], stroke.params[::_ICP_STRIDE]


def match_curve(
    stroke: PreparedStroke,
    stroke_corners: Corners,
    curve: CurveGeometry,
    metric: np.ndarray,
    weights: MatchWeights,
    setup: CurveSetup,
    fit: IcpResult,
    limit: float = np.inf,
) -> Scored | None:
    """The best-scoring correspondence of ``stroke`` with one curve, given ICP's ``fit``;
    None when it cannot beat ``limit`` (an exact early exit: its corner, shape and spatial
    terms alone exceed it)."""
    spacing = setup.spacing
    length_p = float(stroke.params[-1])
    length_q = float(curve.params[-1])
    views = {} if curve.closed else _open_views(setup, length_q, weights)
    # Shape is relative to the stroke's length; the residual to a tolerance growing with it.
    shape = weights.shape / length_p
    tolerance = weights.residual_floor + weights.residual_share * length_p
    residual = weights.residual / tolerance**2
    _, sample_s = icp_samples(stroke)
    m = stroke_corners.params.shape[0]
    margin = _corner_margin(length_p, stroke.spacing)
    # ICP, unless it hardly explains the stroke better than where it was drawn: then the
    # stroke lies on the curve as drawn, and moving it would only slide it along a symmetric
    # shape (arcs, circles, helices), making rotation that is not there. When ICP turns the
    # stroke a lot (a far local minimum), the correspondence where it was drawn competes.
    if fit.rms > _ICP_GAIN * fit.rms_start:
        tries = [fit.u_start]
    elif fit.angle > _ICP_TURN:
        tries = [fit.u, fit.u_start]
    else:
        tries = [fit.u]
    best: Scored | None = None
    candidates: list[tuple[CurveView, np.ndarray]] = []
    # The corner DP runs on the views of the best try; on a closed curve two tries make
    # different views, so both are scored in full to know which is best.
    try_limit = np.inf if curve.closed and len(tries) > 1 else limit
    for u in tries:
        scored, dp_candidates = _score_arc_map(
            stroke,
            curve,
            u,
            sample_s,
            spacing,
            views,
            weights,
            metric,
            m,
            margin,
            shape,
            residual,
            try_limit if best is None else min(try_limit, best.energy),
        )
        if not candidates:
            candidates = dp_candidates
        if scored is not None and (best is None or scored.energy < best.energy):
            best, candidates = scored, dp_candidates
    if m == 0 or all(b.size == 0 for _, b in candidates):
        return best
    dp_best = None
    with_corners = [(view, b) for view, b in candidates if b.size]
    all_costs = corner_costs_many(
        stroke.points,
        stroke.params,
        stroke_corners.params,
        [(view.points, view.params, b) for view, b in with_corners],
        metric,
        weights.translation,
        weights.rotation,
    )
    for (view, b), costs in zip(with_corners, all_costs, strict=True):
        found = match_corners(
            stroke_corners.params,
            b,
            costs,
            length_p,
            length_q,
            corner=weights.corner,
            shape=shape,
            margin=margin,
        )
        if dp_best is None or (
            found.corner_energy + found.shape_energy
            < dp_best[1].corner_energy + dp_best[1].shape_energy
        ):
            dp_best = (view, found)
    assert dp_best is not None
    view, found = dp_best
    scored = score_correspondence(
        stroke,
        view,
        curve,
        found.anchors,
        metric,
        translation=weights.translation,
        rotation=weights.rotation,
        residual=residual,
        corner_energy=found.corner_energy,
        shape_energy=found.shape_energy,
        limit=limit if best is None else min(limit, best.energy),
    )
    if scored is None:
        return best
    return scored if best is None or scored.energy < best.energy else best


def _score_arc_map(
    stroke: PreparedStroke,
    curve: CurveGeometry,
    u: np.ndarray,
    sample_s: np.ndarray,
    spacing: float,
    views: dict[float, tuple[CurveView, np.ndarray]],
    weights: MatchWeights,
    metric: np.ndarray,
    m: int,
    margin: float,
    shape: float,
    residual: float,
    limit: float,
) -> tuple[Scored | None, list[tuple[CurveView, np.ndarray]]]:
    """Score the arc-length correspondence fitted to closest-point parameters ``u``; also
    return the views (with their corners) the corner DP should try."""
    length_p = float(stroke.params[-1])
    length_q = float(curve.params[-1])
    if curve.closed:
        u = unwrap_closed(u, length_q)
        direction, _ = fit_arc_map(sample_s, u, length_q, open_ends=False, spacing=spacing)
        middle = float(u[u.shape[0] // 2])
        cut = float(np.mod(middle - direction * 0.5 * length_q, length_q))
        view = closed_view(curve.polyline, curve.params, spacing, cut, direction)
        # View parameters: the stroke's middle sits at half the length, opposite the cut.
        u_view = 0.5 * length_q + direction * (u - middle)
        _, arc = fit_arc_map(sample_s, u_view, length_q, open_ends=False, spacing=spacing)
        b = _view_corners(view, spacing, weights).params
        candidates = [(view, b)]
    else:
        direction, arc = fit_arc_map(sample_s, u, length_q, open_ends=True, spacing=spacing)
        view, b = views[direction]
        candidates = [views[1.0], views[-1.0]]
    anchors = _anchors_from_map(arc, length_p, length_q)
    ds, du = (anchors[1] - anchors[0]).tolist()
    scored = score_correspondence(
        stroke,
        view,
        curve,
        anchors,
        metric,
        translation=weights.translation,
        rotation=weights.rotation,
        residual=residual,
        corner_energy=weights.corner
        * (m + _corners_inside(b, anchors[0, 1], anchors[1, 1], margin)),
        shape_energy=shape * (abs(ds - du) + (length_p - ds)),
        limit=limit,
    )
    return scored, candidates
