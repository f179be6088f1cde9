"""Polyline utilities: exact values and properties (hypothesis)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from squidgets3d.errors import InputError
from squidgets3d.polyline import (
    arc_length_params,
    close_polyline,
    closest_points_on_polyline,
    drop_duplicate_points,
    points_at_arc_length,
    polyline_length,
    resample_by_count,
    resample_to_spacing,
)

polylines = arrays(
    float,
    st.tuples(st.integers(2, 12), st.just(3)),
    elements=st.floats(-1.0, 1.0, allow_nan=False, width=64),
)


def test_arc_length_of_a_right_angle() -> None:
    points = np.array([[0.0, 0, 0], [3, 0, 0], [3, 4, 0]])
    np.testing.assert_allclose(arc_length_params(points), [0, 3, 7])
    assert polyline_length(points) == 7.0
    np.testing.assert_allclose(
        points_at_arc_length(points, [0, 1.5, 5, 9]), [[0, 0, 0], [1.5, 0, 0], [3, 2, 0], [3, 4, 0]]
    )


def test_resample_to_spacing_and_count() -> None:
    points = np.array([[0.0, 0, 0], [1, 0, 0]])
    out = resample_to_spacing(points, 0.3)
    assert out.shape == (5, 3)  # ceil(1 / 0.3) + 1
    np.testing.assert_allclose(np.diff(out[:, 0]), 0.25)
    np.testing.assert_allclose(resample_by_count(points, 3)[:, 0], [0, 0.5, 1])


def test_close_and_duplicates() -> None:
    points = np.array([[0.0, 0, 0], [0, 0, 0], [1, 0, 0], [1, 0, 0], [1, 1, 0]])
    assert drop_duplicate_points(points).shape == (3, 3)
    assert close_polyline(points[[0, 2, 4]]).shape == (4, 3)


def test_closest_point_exact() -> None:
    points = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0]])
    closest, params, dist = closest_points_on_polyline(points, [[0.5, -2, 0], [2, 0.5, 0]])
    np.testing.assert_allclose(closest, [[0.5, 0, 0], [1, 0.5, 0]])
    np.testing.assert_allclose(params, [0.5, 1.5])
    np.testing.assert_allclose(dist, [2, 1])


@settings(max_examples=40, deadline=None)
@given(polylines, st.integers(2, 60))
def test_resampling_keeps_the_ends_and_never_lengthens(points: np.ndarray, count: int) -> None:
    out = resample_by_count(points, count)
    np.testing.assert_allclose(out[[0, -1]], points[[0, -1]], atol=1e-12)
    assert polyline_length(out) <= polyline_length(points) + 1e-9


@settings(max_examples=40, deadline=None)
@given(polylines, arrays(float, (5, 3), elements=st.floats(-2, 2, allow_nan=False)))
def test_closest_point_is_no_farther_than_any_dense_sample(
    points: np.ndarray, queries: np.ndarray
) -> None:
    _, params, dist = closest_points_on_polyline(points, queries)
    dense = resample_by_count(points, 400)
    brute = np.linalg.norm(queries[:, None] - dense[None], axis=2).min(axis=1)
    assert np.all(dist <= brute + 1e-9)
    on = points_at_arc_length(points, params)
    np.testing.assert_allclose(np.linalg.norm(on - queries, axis=1), dist, atol=1e-9)


def test_bad_input_names_the_argument() -> None:
    with pytest.raises(InputError, match="points"):
        arc_length_params(np.array([[np.nan, 0, 0]]))
    with pytest.raises(InputError, match="spacing"):
        resample_to_spacing(np.eye(3), 0.0)
    with pytest.raises(InputError, match="count"):
        resample_by_count(np.eye(3), 0)
