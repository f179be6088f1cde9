"""The compiled kernels of the correspondence energies against straightforward numpy (or
brute-force) evaluations of their definitions on random input, and known motions."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from squidgets3d.matching._arcmap import SLOPE_RANGE, fit_arc_map
from squidgets3d.matching._correspondence import corner_costs_many, match_corners
from squidgets3d.matching._energy import _spatial_mean, _windowed_kernel, sample_segments
from squidgets3d.matching._prepare import open_view
from squidgets3d.matching._score_kernels import fit_rotation, segment_fits
from squidgets3d.polyline import (
    arc_length_params,
    closest_points_on_polyline,
    points_at_arc_length,
)


def _random_rotation(rng: np.random.Generator, angle: float) -> np.ndarray:
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def _rotation(h: np.ndarray, regularisation: float) -> np.ndarray:
    """The regularised Kabsch rotation by its definition (numpy)."""
    h = h + np.eye(3) * (regularisation * np.linalg.norm(h) + 1e-300)
    u, _, vt = np.linalg.svd(h)
    d = 1.0 if np.linalg.det(vt.T @ u.T) >= 0 else -1.0
    return vt.T @ np.diag([1.0, 1.0, d]) @ u.T


def _angle(rotation: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(rotation) - 1.0) / 2.0, -1.0, 1.0)))


def _walk(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    points = np.cumsum(rng.normal(0.0, 0.01, (n, 3)), axis=0)
    return points, arc_length_params(points)


def _metric(rng: np.random.Generator) -> np.ndarray:
    ray = rng.normal(size=3)
    ray /= np.linalg.norm(ray)
    return np.eye(3) - rng.uniform(0.0, 0.8) * np.outer(ray, ray)


def test_fit_rotation_recovers_a_known_rotation() -> None:
    rng = np.random.default_rng(0)
    for angle in (0.0, 0.3, 2.0, 3.1):
        truth = _random_rotation(rng, angle)
        source = rng.normal(size=(30, 3))
        source -= source.mean(axis=0)
        h = source.T @ (source @ truth.T)
        rotation = np.empty((3, 3))
        found = fit_rotation(h.copy(), 1e-9, rotation)
        np.testing.assert_allclose(rotation, truth, atol=1e-7)
        assert found == pytest.approx(angle, abs=1e-6)
        # Regularised: the numpy evaluation of the definition.
        fit_rotation(h.copy(), 0.05, rotation)
        np.testing.assert_allclose(rotation, _rotation(h, 0.05), atol=1e-12)


def test_sample_segments_is_one_linspace_per_segment_bit_for_bit() -> None:
    rng = np.random.default_rng(1)
    for trial in range(200):
        anchors = np.cumsum(rng.uniform(0.0, 0.1, (int(rng.integers(2, 7)), 2)), axis=0)
        if trial % 3 == 0:
            anchors[1] = anchors[0]  # an empty segment
        if trial % 4 == 0:
            anchors[:, 1] = anchors[::-1, 1]  # the view backwards
        spacing = 0.01
        s, u, starts = sample_segments(anchors, spacing)
        ends = np.append(starts[1:], s.shape[0])
        for j, (lo, hi) in enumerate(zip(starts, ends, strict=True)):
            delta = np.abs(anchors[j + 1] - anchors[j]).max()
            count = max(int(np.ceil(delta / spacing - 1e-6)) + 1, 3)
            assert hi - lo == count
            np.testing.assert_array_equal(s[lo:hi], np.linspace(*anchors[j : j + 2, 0], count))
            np.testing.assert_array_equal(u[lo:hi], np.linspace(*anchors[j : j + 2, 1], count))


def _segment_fits_numpy(stroke, stroke_params, view, view_params, anchors, spacing, metric, reg):
    s, u, starts = sample_segments(anchors, spacing)
    ends = np.append(starts[1:], s.shape[0])
    angles, mse = [], []
    for lo, hi in zip(starts, ends, strict=True):
        p = points_at_arc_length(stroke, s[lo:hi], params=stroke_params)
        q = points_at_arc_length(view, u[lo:hi], params=view_params)
        p, q = p - p.mean(axis=0), q - q.mean(axis=0)
        rotation = _rotation(q.T @ p, reg)
        angles.append(_angle(rotation))
        mse.append(np.mean(np.sum(((q @ rotation.T - p) @ metric.T) ** 2, axis=1)))
    lengths = np.abs(np.diff(anchors[:, 0]))
    share = lengths / lengths.sum() if lengths.sum() > 0 else np.full(len(angles), 1 / len(angles))
    return float(share @ angles), float(share @ mse)


def test_segment_fits_match_their_definition() -> None:
    rng = np.random.default_rng(2)
    for trial in range(60):
        stroke, stroke_params = _walk(rng, int(rng.integers(20, 100)))
        view, view_params = _walk(rng, int(rng.integers(20, 200)))
        count = int(rng.integers(2, 6))
        anchors = np.c_[
            np.sort(rng.uniform(0.0, stroke_params[-1], count)),
            np.sort(rng.uniform(-0.01, view_params[-1] + 0.01, count)),  # clipped past ends
        ]
        if trial % 5 == 0:
            # A stroke segment of length 0 (no share; the rotation of a point onto a segment
            # is left to rounding, so the whole stroke is not made a point).
            anchors[1, 0] = anchors[0, 0]
        metric = _metric(rng)
        spacing = float(stroke_params[-1]) / 90
        reg = float(rng.choice([1e-6, 0.05]))
        args = (stroke, stroke_params, view, view_params, anchors, spacing, metric, reg)
        np.testing.assert_allclose(segment_fits(*args), _segment_fits_numpy(*args), rtol=1e-9)


def test_segment_fits_recover_a_rigid_copy() -> None:
    rng = np.random.default_rng(3)
    stroke, params = _walk(rng, 80)
    truth = _random_rotation(rng, 0.7)
    view = stroke @ truth.T + np.array([0.3, -0.2, 1.0])  # the view onto the stroke: truth^T
    anchors = np.array([[0.0, 0.0], [params[30], params[30]], [params[-1], params[-1]]])
    angle, mse = segment_fits(stroke, params, view, params, anchors, 0.002, np.eye(3), 1e-9)
    assert angle == pytest.approx(0.7, abs=1e-6)
    assert mse < 1e-16


def _frame(points, params, at, back, ahead):
    """A corner frame: the corner and the unit chords ``back`` and ``ahead`` along."""
    o, pb, pf = points_at_arc_length(points, [at, at - back, at + ahead], params=params)
    return o, [(x - o) / np.linalg.norm(x - o) for x in (pb, pf)]


def test_corner_costs_match_their_definition() -> None:
    rng = np.random.default_rng(4)
    translation, rotation = 150.0, 9.0
    for _ in range(30):
        stroke, stroke_params = _walk(rng, 60)
        view, view_params = _walk(rng, 120)
        a = np.sort(rng.uniform(0.0, stroke_params[-1], int(rng.integers(1, 5))))
        b = np.sort(rng.uniform(0.0, view_params[-1], int(rng.integers(1, 6))))
        metric = _metric(rng)
        (found,) = corner_costs_many(
            stroke, stroke_params, a, [(view, view_params, b)], metric, translation, rotation
        )
        ends = np.r_[0.0, a, stroke_params[-1]]
        for i, j in itertools.product(range(a.size), range(b.size)):
            back, ahead = a[i] - ends[i], ends[i + 2] - a[i]

            po, (ub, uf) = _frame(stroke, stroke_params, a[i], back, ahead)
            qo, (vb, vf) = _frame(view, view_params, b[j], back, ahead)
            h = np.outer(ub, vb) + np.outer(uf, vf)
            expected = translation * np.linalg.norm(metric @ (po - qo))
            expected += rotation * _angle(_rotation(h, 1e-6))
            assert found[i, j] == pytest.approx(expected, rel=1e-9)


def _chain_energy(chain, a, b, costs, length_p, length_q, corner, shape, margin):
    """The corner DP's energy of one monotone chain of (stroke, view) corner pairs, and its
    shape part, by the definition (the module docstring of ``_correspondence``)."""
    m = a.size
    (i0, j0), (i1, j1) = chain[0], chain[-1]
    left_out_before = sum(b[jp] > b[j0] - a[i0] + margin for jp in range(j0))
    reach = length_p - a[i1]
    left_out_after = sum(b[jp] < b[j1] + reach - margin for jp in range(j1 + 1, b.size))
    shape_part = shape * max(0.0, a[i0] - b[j0]) + shape * max(
        0.0, (length_p - a[i1]) - (length_q - b[j1])
    )
    corners = corner * (i0 + left_out_before + (m - 1 - i1) + left_out_after)
    for (ip, jp), (i, j) in itertools.pairwise(chain):
        corners += corner * ((i - ip - 1) + (j - jp - 1))
        shape_part += shape * abs((a[i] - a[ip]) - (b[j] - b[jp]))
    return corners + sum(costs[i, j] for i, j in chain) + shape_part, shape_part


def test_corner_dp_finds_the_best_chain_by_brute_force() -> None:
    rng = np.random.default_rng(5)
    for trial in range(150):
        m, k = int(rng.integers(1, 4)), int(rng.integers(1, 5))
        a = np.sort(rng.uniform(0.0, 1.0, m))
        b = np.sort(rng.uniform(0.0, 1.3, k))
        costs = rng.uniform(0.0, 3.0, (m, k))
        if trial % 3 == 0:  # ties
            a, b, costs = np.round(a * 4) / 4, np.round(b * 4) / 4, np.round(costs)
        kw = {"corner": 1.0, "shape": 1.5, "margin": 0.05}
        problem = (a, b, costs, 1.0, 1.3, *kw.values())
        best = np.inf
        for size in range(1, min(m, k) + 1):
            for rows in itertools.combinations(range(m), size):
                for cols in itertools.combinations(range(k), size):
                    chain = list(zip(rows, cols, strict=True))
                    best = min(best, _chain_energy(chain, *problem)[0])
        found = match_corners(a, b, costs, 1.0, 1.3, **kw)
        energy, shape_part = _chain_energy([tuple(p) for p in found.pairs.tolist()], *problem)
        assert found.corner_energy + found.shape_energy == pytest.approx(best, rel=1e-12)
        assert energy == pytest.approx(best, rel=1e-12)
        assert found.shape_energy == pytest.approx(shape_part, rel=1e-12, abs=1e-15)


def _fit_arc_map_numpy(s, u, length, open_ends, spacing):
    """The arc-length map fit by its definition (numpy)."""
    valid = np.ones(s.size, dtype=bool)
    if open_ends:
        valid = (u > 0.25 * spacing) & (u < length - 0.25 * spacing)
        if valid.sum() < 2:
            valid[:] = True
    sv, uv = s[valid], u[valid]
    slopes = np.array([0.65, 0.8, 1.0, 1.25, 1.55, -0.65, -0.8, -1.0, -1.25, -1.55])
    costs = []
    for k in slopes:
        offset = np.median(uv - k * sv)
        spread = np.median(np.abs(uv - k * sv - offset))
        penalty = 1 + 0.25 * abs(np.log(abs(k)))
        costs.append(((spread + 0.05 * spacing) * penalty, offset, spread))
    pick = int(np.argmin([c[0] for c in costs]))
    _, offset, spread = costs[pick]
    direction = float(np.sign(slopes[pick]))
    slope = abs(slopes[pick])
    if direction < 0:
        uv, offset = length - uv, length - offset
    weight = 1.0 / (1.0 + ((uv - (slope * sv + offset)) / (2.0 * spread + spacing)) ** 4)
    mean_s, mean_u = np.average(sv, weights=weight), np.average(uv, weights=weight)
    var = np.sum(weight * (sv - mean_s) ** 2)
    if var > 0:
        slope = np.clip(np.sum(weight * (sv - mean_s) * (uv - mean_u)) / var, *SLOPE_RANGE)
        offset = mean_u - slope * mean_s
    return direction, slope, offset


def test_fit_arc_map_matches_its_definition_and_recovers_a_map() -> None:
    rng = np.random.default_rng(6)
    for trial in range(200):
        n = int(rng.integers(2, 40))
        s = np.sort(rng.uniform(0.0, 0.4, n))
        slope, offset, length = rng.uniform(0.7, 1.4), rng.uniform(-0.1, 0.2), 0.6
        u = slope * s + offset + rng.normal(0.0, 0.002, n)
        jumps = rng.uniform(size=n) < 0.15
        u[jumps] += rng.uniform(-0.2, 0.2, jumps.sum())  # closest points that jump
        if trial % 2:
            u = length - u  # against the view
        u = np.clip(u, 0.0, length) if trial % 3 else u
        open_ends, spacing = bool(trial % 4), 0.004
        direction, arc = fit_arc_map(s, u, length, open_ends=open_ends, spacing=spacing)
        expected = _fit_arc_map_numpy(s, u, length, open_ends, spacing)
        assert direction == expected[0]
        np.testing.assert_allclose([arc.slope, arc.offset], expected[1:], rtol=1e-9, atol=1e-12)
    s = np.linspace(0.0, 0.4, 40)
    u = 0.9 * s + 0.1
    u[::7] += 0.15
    direction, arc = fit_arc_map(s, u, 1.0, open_ends=True, spacing=0.004)
    assert direction == 1.0
    assert (arc.slope, arc.offset) == pytest.approx((0.9, 0.1), abs=1e-3)


def test_spatial_mean_matches_its_definition() -> None:
    rng = np.random.default_rng(7)
    for trial in range(60):
        t = np.linspace(0.0, rng.uniform(2.0, 6.0), 60)
        curve = np.c_[np.cos(t), np.sin(t), 0.2 * t] * 0.2
        params = arc_length_params(curve)
        view = open_view(curve, params, float(params[-1]) / 80)
        metric = _metric(rng)
        samples = curve[rng.integers(0, 60, 24)] + rng.normal(0.0, 0.02, (24, 3))
        sample_params = np.sort(rng.uniform(0.0, 0.5, 24))
        anchors = np.c_[
            np.sort(rng.uniform(0.0, 0.5, 3)), np.sort(rng.uniform(0.0, view.length, 3))
        ]
        if trial % 6 == 0:
            anchors[:, 1] = anchors[0, 1]  # a degenerate matched part
        window, tol = 0.12, 1e-9
        found = _spatial_mean(
            samples, sample_params, anchors, view.points, view.params, curve @ metric.T,
            metric, window, tol,
        )  # fmt: skip
        inside = (sample_params >= anchors[0, 0] - tol) & (sample_params <= anchors[-1, 0] + tol)
        dist = np.empty(24)
        if inside.any():
            u = np.interp(sample_params[inside], anchors[:, 0], anchors[:, 1])
            probes = samples[inside] @ metric.T
            dist[inside] = _windowed_kernel(
                view.points @ metric.T,
                view.params,
                probes,
                u,
                window,
                anchors[0, 1],
                anchors[-1, 1],
            )
        if not inside.all():
            dist[~inside] = closest_points_on_polyline(
                curve @ metric.T, samples[~inside] @ metric.T
            )[2]
        assert found == pytest.approx(dist.mean(), rel=1e-12)
