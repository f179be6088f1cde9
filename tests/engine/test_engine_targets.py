"""From a match to solve targets (`vertex_targets`)."""

from __future__ import annotations

import numpy as np

from squidgets3d.engine import vertex_targets

UP = np.array([0.0, 0.0, 0.1])
LINE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 0.0, 0.0]])


def test_vertices_inside_the_matched_stretch_move_by_the_displacement() -> None:
    params = np.linspace(0.5, 2.5, 9)
    curve_points = np.column_stack([params, np.zeros(9), np.zeros(9)])
    stroke = curve_points + UP
    index, targets = vertex_targets(LINE, False, params, curve_points, stroke)
    np.testing.assert_array_equal(index, [1, 2])
    np.testing.assert_allclose(targets, LINE[1:3] + UP)
    # a stroke running against the curve gives the same
    index2, targets2 = vertex_targets(LINE, False, params[::-1], curve_points[::-1], stroke[::-1])
    np.testing.assert_array_equal(index2, index)
    np.testing.assert_allclose(targets2, targets)


def test_a_click_moves_the_nearest_vertex() -> None:
    index, targets = vertex_targets(LINE, False, [1.2], [[1.2, 0.0, 0.0]], [[1.2, 0.0, 0.05]])
    np.testing.assert_array_equal(index, [1])
    np.testing.assert_allclose(targets, [[1.0, 0.0, 0.05]])


def test_closed_curve_across_the_seam() -> None:
    square = np.array([[0.0, 0, 0], [1.0, 0, 0], [1.0, 1, 0], [0.0, 1, 0]])
    params = np.array([3.5, 3.8, 0.2, 0.5])  # wraps past the seam at 4.0
    pts = np.array([[0.0, 0.5, 0], [0.0, 0.2, 0], [0.2, 0.0, 0], [0.5, 0.0, 0]])
    index, targets = vertex_targets(square, True, params, pts, pts + UP)
    np.testing.assert_array_equal(index, [0])
    np.testing.assert_allclose(targets, [[0.0, 0.0, 0.1]])
