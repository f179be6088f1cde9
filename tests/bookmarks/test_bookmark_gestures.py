"""2D gesture geometry: segment crossings, crossing order, closest and crossing parameters."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from squidgets3d.bookmarks import (
    SCRATCH_CROSSINGS,
    closest_parameter,
    crossing_order,
    parameter_at_crossing,
    segment_crossings,
)

FAST = settings(max_examples=60, deadline=None)
seeds = st.integers(0, 2**32 - 1)


def _polyline(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.uniform(-1.0, 1.0, (n, 2))


def _orient(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    return float((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))


def reference_crossings(stroke: np.ndarray, curve: np.ndarray) -> list[float]:
    """Brute force: every pair of segments, proper crossings by orientation signs, the
    position along the stroke by similar triangles (general position assumed)."""
    out = []
    run = 0.0
    for i in range(len(stroke) - 1):
        p, q = stroke[i], stroke[i + 1]
        length = float(np.linalg.norm(q - p))
        for j in range(len(curve) - 1):
            a, b = curve[j], curve[j + 1]
            d1, d2 = _orient(a, b, p), _orient(a, b, q)
            d3, d4 = _orient(p, q, a), _orient(p, q, b)
            if d1 * d2 < 0 and d3 * d4 < 0:
                out.append(run + length * d1 / (d1 - d2))
        run += length
    return sorted(out)


def _general_position(stroke: np.ndarray, curve: np.ndarray, tol: float = 1e-6) -> bool:
    """No vertex of one polyline within `tol` of the other's segments' lines near them."""
    for pts, other in ((stroke, curve), (curve, stroke)):
        for k in range(len(other) - 1):
            a, b = other[k], other[k + 1]
            ab = b - a
            length = np.linalg.norm(ab)
            t = np.clip((pts - a) @ ab / length**2, 0, 1)
            if np.min(np.linalg.norm(a + t[:, None] * ab - pts, axis=1)) < tol:
                return False
    return True


@FAST
@given(seeds, st.integers(2, 12), st.integers(2, 12))
def test_segment_crossings_match_brute_force(seed: int, n: int, m: int) -> None:
    rng = np.random.default_rng(seed)
    stroke, curve = _polyline(rng, n), _polyline(rng, m)
    if not _general_position(stroke, curve):
        return
    got = segment_crossings(stroke, curve)
    want = reference_crossings(stroke, curve)
    assert got.shape == (len(want),)
    np.testing.assert_allclose(got, want, atol=1e-9)
    assert np.all(np.diff(got) >= 0)


@FAST
@given(seeds, st.integers(2, 10), st.integers(2, 10), st.floats(0, 2 * np.pi))
def test_segment_crossings_invariant_under_rigid_motion_and_scale(
    seed: int, n: int, m: int, angle: float
) -> None:
    rng = np.random.default_rng(seed)
    stroke, curve = _polyline(rng, n), _polyline(rng, m)
    if not _general_position(stroke, curve, 1e-4):
        return
    scale = float(rng.uniform(0.01, 100.0))
    shift = rng.uniform(-50, 50, 2)
    c, s = np.cos(angle), np.sin(angle)
    rot = np.array([[c, -s], [s, c]])
    if rng.random() < 0.5:
        rot = rot @ np.diag([1.0, -1.0])  # a reflection too: crossings do not care

    def move(x: np.ndarray) -> np.ndarray:
        return scale * x @ rot.T + shift

    base = segment_crossings(stroke, curve)
    moved = segment_crossings(move(stroke), move(curve))
    assert moved.shape == base.shape
    np.testing.assert_allclose(moved, scale * base, rtol=1e-9, atol=1e-9 * scale)


def test_segment_crossings_degenerate_cases() -> None:
    vertical = np.array([[0.0, -1.0], [0.0, 0.0], [0.0, 1.0]])
    # through an interior vertex of the curve: one crossing, not two
    np.testing.assert_array_equal(segment_crossings(np.array([[-1, 0], [1, 0.0]]), vertical), [1])
    # through an interior vertex of the stroke: one crossing
    bent = np.array([[-1, 0.5], [0, 0.5], [1, 0.5]])
    np.testing.assert_array_equal(segment_crossings(bent, vertical), [1])
    # touching the curve's end points: no crossing
    assert segment_crossings(np.array([[-1, 1], [1, 1.0]]), vertical).size == 0
    assert segment_crossings(np.array([[-1, -1], [1, -1.0]]), vertical).size == 0
    # stroke starting or ending on the curve: no crossing
    assert segment_crossings(np.array([[-1, 0.5], [0, 0.5]]), vertical).size == 0
    assert segment_crossings(np.array([[0, 0.5], [1, 0.5]]), vertical).size == 0
    # collinear overlap and parallel: none
    assert segment_crossings(np.array([[0, -0.5], [0, 0.5]]), vertical).size == 0
    assert segment_crossings(np.array([[0.1, -0.5], [0.1, 0.5]]), vertical).size == 0
    # too short to be polylines
    assert segment_crossings(np.zeros((1, 2)), vertical).size == 0
    assert segment_crossings(bent, np.zeros((1, 2))).size == 0
    # a repeated stroke point (zero-length segment) changes nothing
    again = np.array([[-1, 0.5], [-0.5, 0.5], [-0.5, 0.5], [1, 0.5]])
    np.testing.assert_allclose(segment_crossings(again, vertical), [1.0])


def _zigzag(k: int, amplitude: float, rng: np.random.Generator) -> np.ndarray:
    """Back and forth k times across the vertical segment x=0, |y| <= 0.5."""
    xs = np.where(np.arange(k + 1) % 2 == 0, -amplitude, amplitude)
    xs = xs * rng.uniform(0.5, 1.5, k + 1)
    ys = np.linspace(-0.4, 0.4, k + 1) + rng.uniform(-0.02, 0.02, k + 1)
    return np.column_stack([xs, ys])


@FAST
@given(seeds, st.integers(SCRATCH_CROSSINGS, 10), st.floats(0.01, 0.5))
def test_zigzag_across_a_segment_crosses_at_least_scratch_crossings(
    seed: int, k: int, amplitude: float
) -> None:
    rng = np.random.default_rng(seed)
    curve = np.array([[0.0, -0.5], [0.0, 0.5]])
    at = segment_crossings(_zigzag(k, amplitude, rng), curve)
    assert at.size == k >= SCRATCH_CROSSINGS
    assert crossing_order(_zigzag(k, amplitude, rng), [curve]) == [(0, k)]


@FAST
@given(seeds, st.integers(2, 6))
def test_crossing_order_is_the_order_along_the_stroke(seed: int, count: int) -> None:
    rng = np.random.default_rng(seed)
    xs = np.sort(rng.uniform(-1, 1, count))
    if np.min(np.diff(xs)) < 1e-3:
        return
    ticks = [np.array([[x, -0.1], [x, 0.1]]) for x in xs]
    perm = rng.permutation(count)
    curves = [ticks[i] for i in perm]
    stroke = np.array([[-1.5, 0.01], [0.2, -0.02], [1.5, 0.03]])
    order = crossing_order(stroke, curves)
    # index in `curves` of the tick at sorted position r is where perm == r
    assert [i for i, _ in order] == [int(np.flatnonzero(perm == r)[0]) for r in range(count)]
    assert all(n == 1 for _, n in order)
    reverse = crossing_order(stroke[::-1], curves)
    assert [i for i, _ in reverse] == [i for i, _ in order][::-1]


def test_crossing_order_counts_and_skips_uncrossed() -> None:
    a = np.array([[0.0, -1.0], [0.0, 1.0]])
    far = np.array([[5.0, -1.0], [5.0, 1.0]])
    stroke = np.array([[-1, 0.0], [1, 0.1], [-1, 0.2], [1, 0.3]])
    assert crossing_order(stroke, [far, a]) == [(1, 3)]
    assert crossing_order(stroke, []) == []


def _monotone_path(rng: np.random.Generator, m: int) -> np.ndarray:
    x = np.cumsum(rng.uniform(0.05, 0.3, m))
    return np.column_stack([x, rng.uniform(-0.3, 0.3, m)])


@FAST
@given(seeds, st.integers(2, 8), st.integers(2, 20))
def test_closest_parameter_monotone_along_a_path(seed: int, m: int, k: int) -> None:
    rng = np.random.default_rng(seed)
    path = _monotone_path(rng, m)
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    shares = np.sort(rng.uniform(0, 1, k))
    points = np.array(
        [np.array([np.interp(s * cum[-1], cum, path[:, d]) for d in (0, 1)]) for s in shares]
    )
    got = np.array([closest_parameter(path, p) for p in points])
    np.testing.assert_allclose(got, shares, atol=1e-9)
    assert np.all(np.diff(got) >= -1e-12)
    assert closest_parameter(path, path[0] - [1.0, 0.0]) == 0.0
    assert closest_parameter(path, path[-1] + [1.0, 0.0]) == 1.0


def test_closest_parameter_off_the_path_and_degenerate() -> None:
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    assert closest_parameter(path, np.array([0.5, -0.2])) == pytest.approx(0.25)
    assert closest_parameter(path, np.array([1.3, 0.5])) == pytest.approx(0.75)
    assert closest_parameter(np.zeros((3, 2)), np.array([1.0, 1.0])) == 0.0


def test_parameter_at_crossing_is_where_the_stroke_first_crosses_the_path() -> None:
    path = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [4.0, 0.0]])
    tick = np.array([[1.5, -0.1], [1.5, 0.1]])
    assert parameter_at_crossing(tick, path) == pytest.approx(0.375)
    # the first crossing along the stroke, wherever it is on the path
    back = np.array([[3.0, -0.1], [3.0, 0.1], [0.5, 0.1], [0.5, -0.1]])
    assert parameter_at_crossing(back, path) == pytest.approx(0.75)
    assert parameter_at_crossing(np.array([[0.5, 0.1], [0.6, 0.2]]), path) is None
