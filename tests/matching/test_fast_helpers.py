"""The matcher's unchecked (and partly compiled) polyline helpers give bit for bit what the
checked ``squidgets3d.polyline`` functions give."""

from __future__ import annotations

import numpy as np

from squidgets3d.matching._fast import arc_params, at_arc_length
from squidgets3d.polyline import arc_length_params, points_at_arc_length


def test_at_arc_length_is_points_at_arc_length_bit_for_bit() -> None:
    rng = np.random.default_rng(2)
    for trial in range(300):
        m = int(rng.integers(1, 120))
        points = np.cumsum(rng.normal(0.0, 0.01, (m, int(rng.choice([2, 3])))), axis=0)
        if trial % 4 == 0 and m > 2:  # a repeated vertex: a segment of length 0
            points[m // 2] = points[m // 2 - 1]
        if trial % 5 == 0:  # a reversed view (negative strides)
            points = points[::-1]
        params = arc_length_params(points)
        s = rng.uniform(-0.2, 1.2, int(rng.integers(1, 60))) * params[-1]
        s = np.concatenate([s, params])  # on the vertices exactly, and past both ends
        np.testing.assert_array_equal(arc_params(points), params)
        np.testing.assert_array_equal(
            at_arc_length(points, params, s), points_at_arc_length(points, s, params=params)
        )
    points = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 2.0]])
    np.testing.assert_array_equal(at_arc_length(points, arc_params(points), 1.5), [[0.5, 1, 1]])
