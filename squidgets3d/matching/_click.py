"""Click strokes: one point, or a stroke shorter than the click radius.

The paper treats point-and-click as a degenerate stroke. The click point (the mean of the
stroke's points) selects the nearest curves within ``click_radius`` (in the depth metric when
the eye is known); the correspondence is the single nearest point.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from squidgets3d.matching._result import CurveMatch, EnergyTerms
from squidgets3d.matching._rigid import homogeneous
from squidgets3d.polyline import close_polyline, closest_points_on_polyline


def match_click(
    point: np.ndarray,
    curves: Sequence[np.ndarray],
    closed: np.ndarray,
    bounds: np.ndarray,
    metric: np.ndarray,
    *,
    translation: float,
    click_radius: float,
    max_energy: float,
) -> list[CurveMatch]:
    """Matches of a click at ``point (3,)`` [m], unsorted.

    ``bounds`` are the pruning lower bounds (``translation`` times a lower bound of the
    distance); curves whose bound exceeds the radius are not examined.
    """
    matches: list[CurveMatch] = []
    probe = metric @ point
    for index, curve in enumerate(curves):
        if bounds[index] > translation * click_radius:
            continue
        polyline = close_polyline(curve) if closed[index] else curve
        _, params, dist = closest_points_on_polyline(polyline @ metric.T, probe)
        distance = float(dist[0])
        energy = translation * distance
        if distance > click_radius or energy > max_energy:
            continue
        # The parameter is measured along the metric-mapped polyline: convert it.
        mapped = np.linalg.norm(np.diff(polyline @ metric.T, axis=0), axis=1)
        plain = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
        s = float(
            np.interp(
                params[0],
                np.concatenate([[0], np.cumsum(mapped)]),
                np.concatenate([[0], np.cumsum(plain)]),
            )
        )
        on_curve = _point_at(polyline, plain, s)
        length = float(plain.sum())
        if closed[index] and s >= length:
            s = 0.0
        matches.append(
            CurveMatch(
                index=index,
                energy=energy,
                coverage=0.0,
                curve_params=np.array([s]),
                stroke_params=np.array([0.0]),
                curve_points=on_curve[None, :],
                stroke_points=point[None, :].copy(),
                transform=homogeneous(np.eye(3), point - on_curve),
                terms=EnergyTerms(spatial=energy),
                click=True,
            )
        )
    return matches


def _point_at(polyline: np.ndarray, steps: np.ndarray, s: float) -> np.ndarray:
    cumulative = np.concatenate([[0.0], np.cumsum(steps)])
    i = int(np.clip(np.searchsorted(cumulative, s, side="right") - 1, 0, steps.shape[0] - 1))
    frac = 0.0 if steps[i] <= 0 else (s - cumulative[i]) / steps[i]
    point: np.ndarray = polyline[i] + min(max(frac, 0.0), 1.0) * (polyline[i + 1] - polyline[i])
    return point
