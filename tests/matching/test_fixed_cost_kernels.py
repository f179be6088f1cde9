"""The compiled kernels of the matcher's fixed cost (checks, pruning bounds, corners,
smoothing) against straightforward numpy evaluations of their definitions."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.ndimage import maximum_filter1d

from squidgets3d.matching._corners import _sharp_peaks, detect_corners
from squidgets3d.matching._corners_kernels import sharp_peaks, turn_parts
from squidgets3d.matching._prepare_kernels import convolve_reflected
from squidgets3d.matching._prune_kernels import curve_bounds, polyline_bounds
from squidgets3d.matching._validate_kernels import curve_summaries


def _curves(rng: np.random.Generator, count: int) -> list[np.ndarray]:
    return [
        rng.normal(size=3)
        + np.cumsum(rng.normal(size=(int(rng.integers(2, 40)), 3)), axis=0)
        * rng.uniform(0.001, 0.1)
        for _ in range(count)
    ]


def _stacked(curves: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    starts = np.concatenate([[0], np.cumsum([c.shape[0] for c in curves])[:-1]])
    return np.concatenate(curves), starts.astype(np.int64)


@pytest.mark.parametrize("seed", range(5))
def test_curve_summaries_match_their_definition(seed: int) -> None:
    rng = np.random.default_rng(seed)
    curves = _curves(rng, int(rng.integers(1, 30)))
    bad, lengths, longest, closing, low, high = curve_summaries(*_stacked(curves))
    assert bad == -1
    for k, curve in enumerate(curves):
        steps = np.linalg.norm(np.diff(curve, axis=0), axis=1)
        assert lengths[k] == pytest.approx(steps.sum(), rel=1e-13)
        assert longest[k] == steps.max()
        assert closing[k] == pytest.approx(np.linalg.norm(curve[-1] - curve[0]), rel=1e-15)
        np.testing.assert_array_equal(low[k], curve.min(axis=0))
        np.testing.assert_array_equal(high[k], curve.max(axis=0))


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("where", [0, 1, -1])
def test_curve_summaries_find_the_first_curve_that_is_not_finite(value: float, where: int) -> None:
    curves = _curves(np.random.default_rng(7), 6)
    curves[4][where, 1] = value
    curves[2][where, 2] = value
    assert curve_summaries(*_stacked(curves))[0] == 2


def test_curve_summaries_huge_finite_coordinates_are_finite() -> None:
    # Steps overflow to infinity, but every coordinate is finite.
    curves = [np.array([[-1e200, 0.0, 0.0], [1e200, 0.0, 0.0]]), np.eye(3)]
    bad, lengths, _, _, _, _ = curve_summaries(*_stacked(curves))
    assert bad == -1
    assert lengths[0] == np.inf


def test_curve_summaries_zero_length_curve() -> None:
    curves = [np.zeros((3, 3)), np.eye(3)]
    _, lengths, longest, closing, _, _ = curve_summaries(*_stacked(curves))
    assert lengths[0] == longest[0] == closing[0] == 0.0


def _bounds_by_numpy(probes, curves, origin, metric, longest, translation, limit):
    """The bounds of ``_prune``'s docstring, directly."""
    mapped = probes @ metric.T
    out = []
    for curve, most in zip(curves, longest, strict=True):
        vertices = (curve - origin) @ metric.T
        nearest = np.linalg.norm(mapped[:, None, :] - vertices[None, :, :], axis=2).min(axis=1)
        fine = translation * np.maximum(nearest - 0.5 * most, 0.0).mean() * (1 - 1e-9) - 1e-12
        low, high = curve.min(axis=0) - origin, curve.max(axis=0) - origin
        gap = np.linalg.norm(mapped - metric @ (0.5 * (low + high)), axis=1)
        slack = gap - 0.5 * np.linalg.norm(high - low) - 0.5 * most
        coarse = translation * np.maximum(slack, 0.0).mean() * (1 - 1e-6) - 1e-9
        use_coarse = np.isfinite(limit) and len(curves) > 1 and coarse > limit
        out.append(coarse if use_coarse else fine)
    return np.array(out)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("limit", [np.inf, 2.0, 0.0])
def test_curve_bounds_match_their_definition(seed: int, limit: float) -> None:
    rng = np.random.default_rng(seed)
    curves = _curves(rng, int(rng.integers(1, 20)))
    stacked, starts = _stacked(curves)
    probes = rng.normal(size=(int(rng.integers(1, 30)), 3)) * 0.5
    origin = rng.normal(size=3)
    ray = rng.normal(size=3)
    ray /= np.linalg.norm(ray)
    metric = np.eye(3) - rng.uniform(0.0, 0.5) * np.outer(ray, ray) if seed % 2 else np.eye(3)
    longest = rng.uniform(0.0, 0.05, size=len(curves))
    _, _, _, _, low, high = curve_summaries(stacked, starts)
    found = curve_bounds(
        np.ascontiguousarray((probes @ metric.T).T), stacked, starts, low, high, origin, metric,
        longest, 10.0, limit,
    )  # fmt: skip
    expected = _bounds_by_numpy(probes, curves, origin, metric, longest, 10.0, limit)
    np.testing.assert_allclose(found, expected, rtol=1e-12, atol=1e-12)


def _angles_by_numpy(points: np.ndarray, k: int) -> np.ndarray:
    n = points.shape[0]
    angles = np.zeros(n)
    if n >= 2 * k + 1:
        back, ahead = points[k:-k] - points[: n - 2 * k], points[2 * k :] - points[k:-k]
        sine = np.linalg.norm(np.cross(back, ahead), axis=1)
        angles[k:-k] = np.arctan2(sine, np.einsum("ij,ij->i", back, ahead))
    return angles


@pytest.mark.parametrize("seed", range(8))
def test_turning_angles_match_numpy_bit_for_bit(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, k = int(rng.integers(1, 150)), int(rng.integers(1, 12))
    points = np.cumsum(rng.normal(size=(n, 3)), axis=0) * rng.uniform(0.001, 1.0)
    np.testing.assert_array_equal(np.arctan2(*turn_parts(points, k)), _angles_by_numpy(points, k))


def test_turning_angles_of_a_right_angle_and_a_straight_line() -> None:
    corner = np.concatenate(
        [np.linspace([-1, 0, 0], [0, 0, 0], 11), np.linspace([0, 0, 0], [0, 1, 0], 11)[1:]]
    )
    angles = np.arctan2(*turn_parts(corner, 3))
    assert angles[10] == pytest.approx(np.pi / 2)
    assert np.all(angles[:3] == 0.0) and np.all(angles[-3:] == 0.0)
    line = np.linspace([0, 0, 0], [1, 2, 3], 20)
    np.testing.assert_allclose(np.arctan2(*turn_parts(line, 4)), 0.0, atol=1e-7)


@pytest.mark.parametrize("seed", range(8))
def test_sharp_peaks_match_their_definition(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, k = int(rng.integers(9, 150)), int(rng.integers(4, 12))
    points = np.cumsum(rng.normal(size=(n, 3)), axis=0)
    full = _angles_by_numpy(points, k)
    half = _angles_by_numpy(points, k // 2)
    peak = full >= maximum_filter1d(full, 2 * k + 1, mode="constant", cval=-1.0)
    sharp = maximum_filter1d(half, 2 * (k // 2) + 1, mode="constant", cval=0.0) >= 0.68 * full
    expected = np.flatnonzero((full >= 0.5) & peak & sharp)
    np.testing.assert_array_equal(sharp_peaks(full, half, k, 0.5, 0.68), expected)


@pytest.mark.parametrize("seed", range(8))
def test_convolve_reflected_matches_padded_windows(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 100))
    radius = int(rng.integers(0, n))
    kernel = rng.uniform(size=2 * radius + 1)
    kernel = (kernel + kernel[::-1]) / (2 * kernel.sum())
    points = rng.normal(size=(n, 3))
    head = 2.0 * points[0] - points[radius:0:-1]
    tail = 2.0 * points[-1] - points[-2 : -radius - 2 : -1]
    padded = np.concatenate([head, points, tail])
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * radius + 1, axis=0)
    expected = np.einsum("nck,k->nc", windows, kernel)
    np.testing.assert_allclose(convolve_reflected(points, kernel), expected, rtol=0, atol=1e-13)


def test_convolve_reflected_keeps_a_straight_line() -> None:
    line = np.linspace([0.0, 1.0, 2.0], [1.0, -1.0, 0.5], 30)
    kernel = np.exp(-0.5 * (np.arange(-6, 7) / 2.5) ** 2)
    np.testing.assert_allclose(convolve_reflected(line, kernel / kernel.sum()), line, atol=1e-14)


def _segment_distances(probes: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Exact distances ``(n,)`` from each probe to the polyline, segment by segment."""
    start, step = polyline[:-1], np.diff(polyline, axis=0)
    rel = probes[:, None, :] - start[None, :, :]
    len2 = np.einsum("mi,mi->m", step, step)
    t = np.divide(
        np.einsum("nmi,mi->nm", rel, step),
        len2,
        out=np.zeros((probes.shape[0], len2.shape[0])),
        where=len2 > 0,
    )
    t = np.clip(t, 0.0, 1.0)
    off = rel - t[:, :, None] * step[None, :, :]
    return np.sqrt(np.einsum("nmi,nmi->nm", off, off)).min(axis=1)


@pytest.mark.parametrize("seed", range(8))
def test_polyline_bounds_match_their_definition(seed: int) -> None:
    rng = np.random.default_rng(seed)
    polylines = _curves(rng, int(rng.integers(1, 9)))
    polylines[0] = np.concatenate([polylines[0], polylines[0][-1:]])  # a zero-length segment
    spatial = int(rng.integers(1, 25))
    probes = rng.normal(size=(spatial + int(rng.integers(0, 4)), 3)) * 0.3
    slacks = rng.uniform(0.0, 0.01, size=len(polylines))
    stacked, starts = _stacked(polylines)
    found = polyline_bounds(probes, spatial, stacked, starts, slacks, 150.0, 1.0)
    for k, polyline in enumerate(polylines):
        slack = np.maximum(_segment_distances(probes, polyline) - 1e-7 - slacks[k], 0.0)
        bound = 150.0 * slack[:spatial].mean() + np.minimum(1.0, 150.0 * slack[spatial:]).sum()
        assert found[k] == pytest.approx(bound * (1 - 1e-9) - 1e-12, rel=1e-12, abs=1e-12)


def test_polyline_bounds_of_probes_on_the_polyline_are_zero() -> None:
    polyline = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    probes = np.array([[0.5, 0.0, 0.0], [1.0, 0.3, 0.0], [0.0, 0.0, 0.0]])
    found = polyline_bounds(
        probes, 2, polyline, np.zeros(1, dtype=np.int64), np.zeros(1), 150.0, 1.0
    )
    assert found[0] <= 0.0


def _corners_by_numpy(points, params, spacing, min_angle, corner_scale):
    """``detect_corners`` as numpy arrays: stable argsort, tent offsets elementwise."""
    candidates, angles, k, full = _sharp_peaks(points, params, spacing, min_angle, corner_scale)
    length = params[-1]
    margin = max(k * spacing, 0.06 * length)
    inside = (params[candidates] >= margin) & (params[candidates] <= length - margin)
    candidates, angles = candidates[inside], angles[inside]
    kept: list[int] = []
    for order in np.argsort(-angles, kind="stable"):
        if all(abs(int(candidates[order]) - other) > k for other in kept):
            kept.append(int(candidates[order]))
        if len(kept) == 8:
            break
    indices = np.array(sorted(kept), dtype=int)
    left = full[np.maximum(indices - 1, 0)]
    mid = full[indices]
    right = full[np.minimum(indices + 1, full.shape[0] - 1)]
    drop = np.where(right > left, mid - left, mid - right)
    offset = np.divide(right - left, 2.0 * drop, out=np.zeros_like(mid), where=drop > 1e-12)
    return indices, params[indices] + spacing * np.clip(offset, -0.5, 0.5)


@pytest.mark.parametrize("seed", range(10))
def test_detect_corners_matches_numpy_selection(seed: int) -> None:
    rng = np.random.default_rng(seed)
    # A zig-zag with many sharp turns (more than the kept eight), evenly resampled.
    turns = rng.normal(size=(int(rng.integers(3, 20)), 3)) * rng.uniform(0.02, 0.2)
    dense = np.concatenate(
        [np.linspace(a, b, 30, endpoint=False) for a, b in itertools.pairwise(turns)]
    )
    params = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    grid = np.linspace(0.0, params[-1], 300)
    points = np.stack([np.interp(grid, params, dense[:, c]) for c in range(3)], axis=1)
    spacing = grid[1]
    found = detect_corners(points, grid, spacing, min_angle=0.5, corner_scale=0.004)
    indices, at = _corners_by_numpy(points, grid, spacing, 0.5, 0.004)
    np.testing.assert_array_equal(found.indices, indices)
    np.testing.assert_array_equal(found.params, at)
