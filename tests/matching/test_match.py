"""match_curves: round trips, partial and closed strokes, clicks, rejection, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest
from matching_shapes import apply, blob, part, scene, small_motion

from squidgets3d import CurveMatch, MatchWeights, match_curves
from squidgets3d.matching import PRESETS
from squidgets3d.matching._rigid import rotation_angle

CURVES, CLOSED = scene()


def centred_motion(seed: int, points: np.ndarray) -> np.ndarray:
    """A small motion (8 degrees, 3 cm) turning about the centre of ``points``."""
    motion = small_motion(seed)
    centre = points.mean(axis=0)
    motion[:3, 3] += centre - motion[:3, :3] @ centre
    return motion


def assert_transform_close(found: np.ndarray, truth: np.ndarray, points: np.ndarray) -> None:
    angle = math.degrees(float(rotation_angle(found[:3, :3].T @ truth[:3, :3])))
    offset = float(np.abs(apply(found, points) - apply(truth, points)).max())
    assert angle < 1.0, f"rotation off by {angle:.3f} degrees"
    assert offset < 1e-3, f"matched part moved {offset * 1e3:.2f} mm off"


CASES = [
    (0, (0.2, 0.8)),
    (0, (0.0, 1.0)),
    (0, (0.5, 1.0)),
    (1, (0.2, 0.8)),
    (1, (0.0, 0.35)),
    (2, (0.2, 0.8)),
    (2, (0.0, 1.0)),
    (2, (0.5, 1.0)),
    (3, (0.2, 0.8)),
    (3, (0.0, 1.0)),
    (3, (0.85, 1.25)),
]


@pytest.mark.parametrize(("index", "share"), CASES)
def test_round_trip_recovers_the_part_and_the_motion(
    index: int, share: tuple[float, float]
) -> None:
    truth_part = part(CURVES[index], CLOSED[index], *share, 301)
    motion = centred_motion(index * 10 + int(share[0] * 10), truth_part)
    stroke = apply(motion, truth_part)
    matches = match_curves(stroke, CURVES, closed=CLOSED)
    best = matches[0]
    assert isinstance(best, CurveMatch) and best.index == index
    assert_transform_close(best.transform, motion, truth_part)
    # The matched curve part is the truth, to 1 cm at both ends.
    assert np.linalg.norm(best.curve_points[0] - truth_part[0]) < 0.01
    assert np.linalg.norm(best.curve_points[-1] - truth_part[-1]) < 0.01
    assert best.coverage == pytest.approx(min(share[1] - share[0], 1.0), abs=0.02)
    assert best.curve_params.shape == best.stroke_params.shape
    assert np.all(np.diff(best.stroke_params) > 0)


def test_reversed_stroke_maps_backwards() -> None:
    truth_part = part(CURVES[0], False, 0.3, 0.7, 200)[::-1]
    best = match_curves(truth_part, CURVES, closed=CLOSED)[0]
    assert best.index == 0
    assert np.all(np.diff(best.curve_params) < 0)
    np.testing.assert_allclose(best.transform, np.eye(4), atol=1e-3)


@pytest.mark.parametrize("share", [(0.0, 0.3), (0.35, 0.65), (0.7, 1.0)])
def test_partial_strokes_cover_their_share(share: tuple[float, float]) -> None:
    truth_part = part(CURVES[1], False, *share, 150)
    best = match_curves(truth_part, CURVES, closed=CLOSED)[0]
    assert best.index == 1
    length = float(np.sum(np.linalg.norm(np.diff(CURVES[1], axis=0), axis=1)))
    np.testing.assert_allclose(best.curve_params[[0, -1]], np.array(share) * length, atol=0.01)
    assert best.coverage == pytest.approx(0.3, abs=0.02)


def test_closed_curve_across_the_seam_matches_like_anywhere() -> None:
    t = np.linspace(0.0, 2.0 * np.pi, 300, endpoint=False)
    circle = np.c_[0.2 * np.cos(t), 0.2 * np.sin(t), 0.0 * t]
    energies = []
    for start in (0.9, 0.1, 0.4, 0.65):  # 0.9 runs across the start point (the seam)
        stroke = part(circle, True, start, start + 0.3, 120) + np.array([0.0, 0.0, 0.01])
        best = match_curves(stroke, [circle], closed=[True])[0]
        energies.append(best.energy)
        assert best.coverage == pytest.approx(0.3, abs=0.02)
    assert max(energies) - min(energies) < 0.02 * max(energies) + 1e-3
    across = match_curves(part(circle, True, 0.9, 1.2, 120), [circle], closed=[True])[0]
    assert across.curve_params.min() < 0.1 and across.curve_params.max() > 1.1  # it wraps


def test_closed_blob_round_trip_across_the_seam() -> None:
    loop = blob()
    truth_part = part(loop, True, 0.8, 1.3, 301)
    motion = centred_motion(3, truth_part)
    best = match_curves(apply(motion, truth_part), [loop], closed=[True])[0]
    assert_transform_close(best.transform, motion, truth_part)


def test_click_selects_the_nearest_curve_within_the_radius() -> None:
    target = CURVES[2][3]
    matches = match_curves([target + np.array([0.0, 0.0, 0.01])], CURVES, closed=CLOSED)
    assert [m.index for m in matches] == [2]
    best = matches[0]
    assert best.click and best.coverage == 0.0
    np.testing.assert_allclose(best.curve_points[0], target, atol=1e-9)
    np.testing.assert_allclose(best.transform[:3, 3], [0.0, 0.0, 0.01], atol=1e-9)
    # A tiny stroke is a click too; far from everything, a click selects nothing.
    tiny = target + np.array([[0.0, 0, 0.005], [0.001, 0, 0.005], [0.002, 0, 0.005]])
    assert match_curves(tiny, CURVES, closed=CLOSED)[0].click
    assert match_curves([[5.0, 5.0, 5.0]], CURVES, closed=CLOSED) == []


@pytest.mark.parametrize("preset", PRESETS)
def test_a_stroke_far_from_everything_selects_nothing(preset: str) -> None:
    stroke = part(CURVES[0], False, 0.2, 0.8, 100) + np.array([10.0, 0.0, 0.0])
    weights = MatchWeights.preset(preset)  # type: ignore[arg-type]
    assert match_curves(stroke, CURVES, closed=CLOSED, weights=weights) == []
    kept = match_curves(stroke, CURVES, closed=CLOSED, weights=weights, max_energy=math.inf)
    assert len(kept) == len(CURVES)


def test_deterministic_and_sorted() -> None:
    rng = np.random.default_rng(5)
    stroke = part(CURVES[1], False, 0.1, 0.6, 90) + rng.normal(0, 0.003, (90, 3))
    first = match_curves(stroke, CURVES, closed=CLOSED, max_energy=math.inf)
    second = match_curves(stroke, CURVES, closed=CLOSED, max_energy=math.inf)
    assert [m.energy for m in first] == [m.energy for m in second]
    assert all(np.array_equal(a.transform, b.transform) for a, b in zip(first, second, strict=True))
    assert [m.energy for m in first] == sorted(m.energy for m in first)
    top = match_curves(stroke, CURVES, closed=CLOSED, top_k=2, max_energy=math.inf)
    assert [m.index for m in top] == [m.index for m in first[:2]]


def test_same_results_whatever_the_curves_layout() -> None:
    """Column-major arrays, strided views and nested lists give the results of row-major ones."""
    stroke = part(CURVES[0], CLOSED[0], 0.2, 0.7, 80) + 0.004
    expected = match_curves(stroke, CURVES, closed=CLOSED, max_energy=math.inf)
    for layout in (np.asfortranarray, lambda c: c.tolist(), lambda c: c[::-1][::-1]):
        found = match_curves(
            stroke, [layout(c) for c in CURVES], closed=CLOSED, max_energy=math.inf
        )
        assert [(m.index, m.energy) for m in found] == [(m.index, m.energy) for m in expected]
        np.testing.assert_array_equal(found[0].transform, expected[0].transform)


def test_eye_weighs_depth_error_less() -> None:
    base = part(CURVES[0], False, 0.2, 0.8, 100)
    eye = base.mean(axis=0) + np.array([0.0, 0.0, 1.0])  # looking down -z
    deep = base + np.array([0.0, 0.0, 0.03])
    wide = base + np.array([0.0, 0.03, 0.0])  # across the curve, which runs along x
    e_deep = match_curves(deep, [CURVES[0]], eye=eye)[0].energy
    e_wide = match_curves(wide, [CURVES[0]], eye=eye)[0].energy
    assert e_deep < e_wide
    plain = match_curves(deep, [CURVES[0]])[0].energy
    assert e_deep < plain


def test_results_are_read_only() -> None:
    best = match_curves(part(CURVES[0], False, 0.2, 0.8, 50), CURVES, closed=CLOSED)[0]
    with pytest.raises(ValueError, match="read-only"):
        best.transform[0, 0] = 2.0
