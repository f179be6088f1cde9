"""The spatial energy's distances (compiled): windowed distances against a brute-force
evaluation of their definition, never below the distance to the whole curve."""

from __future__ import annotations

import numpy as np

from squidgets3d.matching._energy import _windowed_kernel
from squidgets3d.matching._prepare import CurveView, open_view, reversed_view
from squidgets3d.polyline import arc_length_params, closest_points_on_polyline


def _brute_force(
    view: CurveView,
    probes: np.ndarray,
    u: np.ndarray,
    window: float,
    u_lo: float,
    u_hi: float,
    metric: np.ndarray,
) -> tuple[np.ndarray, bool]:
    """Per probe, the distance to the allowed segments (each on its own polyline); the whole
    view for every probe if some probe has none (and then True)."""
    points = view.points @ metric.T
    rows = []
    for probe, uk in zip(probes, u, strict=True):
        lo, hi = max(uk - window, u_lo), min(uk + window, u_hi)
        near = [
            closest_points_on_polyline(points[j : j + 2], probe[None])[2][0]
            for j in range(points.shape[0] - 1)
            if max(view.params[j], u_lo) <= hi
            and min(view.params[j + 1], u_hi) >= lo
            and min(view.params[j + 1], u_hi) >= max(view.params[j], u_lo)
        ]
        rows.append(min(near) if near else None)
    if any(row is None for row in rows):
        return closest_points_on_polyline(points, probes)[2], True
    return np.array(rows), False


def test_windowed_distances_match_their_definition() -> None:
    rng = np.random.default_rng(4)
    fallbacks = 0
    for trial in range(40):
        t = np.linspace(0.0, rng.uniform(2.0, 6.0), int(rng.integers(20, 80)))
        curve = np.c_[np.cos(t), np.sin(t), 0.2 * t] * rng.uniform(0.1, 0.3)
        params = arc_length_params(curve)
        view = open_view(curve, params, float(params[-1]) / 60)
        if trial % 2:
            view = reversed_view(view)
        metric = np.diag([1.0, 1.0, rng.uniform(0.3, 1.0)])
        probes = (
            curve[rng.integers(0, curve.shape[0], 25)] + rng.normal(0, 0.03, (25, 3))
        ) @ metric.T
        u_lo, u_hi = np.sort(rng.uniform(0.0, view.length, 2))
        if trial % 5 == 0:
            u_hi = u_lo  # a degenerate matched part
        u = rng.uniform(u_lo - 0.05, u_hi + 0.05, 25)
        window = float(rng.uniform(0.01, 0.2))
        found = _windowed_kernel(view.points @ metric.T, view.params, probes, u, window, u_lo, u_hi)
        expected, fallback = _brute_force(view, probes, u, window, u_lo, u_hi, metric)
        fallbacks += fallback
        np.testing.assert_allclose(found, expected, rtol=1e-12, atol=1e-15)
        whole = closest_points_on_polyline(view.points @ metric.T, probes)[2]
        assert (found >= whole - 1e-15).all()
    assert 0 < fallbacks < 40  # both cases seen
