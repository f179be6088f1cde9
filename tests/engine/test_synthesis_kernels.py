"""The one-stroke score's compiled kernel agrees with `closest_points_on_polyline`."""

from __future__ import annotations

import numpy as np
import pytest

from squidgets3d.engine._synthesis_kernels import mean_distance_to_polyline
from squidgets3d.polyline import closest_points_on_polyline


@pytest.mark.parametrize("n", [1, 2, 5, 40])
def test_mean_distance_matches_closest_points_on_polyline(n: int) -> None:
    rng = np.random.default_rng(n)
    vertices = np.cumsum(rng.normal(scale=0.05, size=(n, 3)), axis=0)
    if n > 2:
        vertices[2] = vertices[1]  # a segment of length zero
    for k in (1, 7, 32):
        queries = rng.normal(scale=0.2, size=(k, 3))
        want = float(closest_points_on_polyline(vertices, queries)[2].mean())
        assert mean_distance_to_polyline(vertices, queries) == pytest.approx(want, abs=1e-15)
    on = vertices[:1] + 0.0  # a query on a vertex is at distance zero
    assert mean_distance_to_polyline(vertices, on) == pytest.approx(0.0, abs=1e-15)
