"""Corner detection: real mid-air strokes make no corners, a V makes one at its apex."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.ndimage import gaussian_filter1d

from squidgets3d.matching import MatchWeights
from squidgets3d.matching._corners import detect_corners
from squidgets3d.matching._prepare import prepare_stroke
from squidgets3d.midair_strokes import load_midair_strokes, midair_strokes_dir
from squidgets3d.polyline import drop_duplicate_points

REPO_ROOT = Path(__file__).resolve().parents[2]
WEIGHTS = MatchWeights.preset("one_stroke")


def corners_of(points: np.ndarray, weights: MatchWeights = WEIGHTS) -> np.ndarray:
    stroke = prepare_stroke(
        drop_duplicate_points(points),
        smoothing=weights.smoothing,
        min_angle=weights.corner_angle,
        corner_scale=weights.corner_scale,
    )
    return detect_corners(
        stroke.points,
        stroke.params,
        stroke.spacing,
        min_angle=weights.corner_angle,
        corner_scale=weights.corner_scale,
    ).params


@pytest.mark.parametrize("shape", ["uline", "vline", "circle"])
def test_real_midair_strokes_have_no_corners(shape: str) -> None:
    strokes = load_midair_strokes(midair_strokes_dir(REPO_ROOT), shape=shape)
    with_corners = [s.path.name for s in strokes if corners_of(s.points).size]
    assert with_corners == []


@pytest.mark.parametrize("seed", range(12))
def test_a_noisy_v_has_one_corner_at_its_apex(seed: int) -> None:
    rng = np.random.default_rng(seed)
    arm = rng.uniform(0.05, 0.3)
    turn = math.radians(rng.uniform(70.0, 150.0))
    apex = np.zeros(3)
    first = apex - arm * np.array([1.0, 0.0, 0.0])
    last = apex + arm * np.array([math.cos(turn), math.sin(turn), 0.0])
    points = np.concatenate([np.linspace(first, apex, 60), np.linspace(apex, last, 60)[1:]])
    # Tremor like the real strokes: ~1 mm, correlated over ~1 cm; depth error larger.
    noise = gaussian_filter1d(rng.normal(size=points.shape), 3.0, axis=0)
    noise *= np.array([1.0, 1.0, 2.5]) * 0.001 / noise.std(axis=0)
    found = corners_of(points + noise)
    assert found.size == 1
    assert abs(found[0] - arm) < 0.01


def test_straight_and_gently_curved_polylines_have_none() -> None:
    t = np.linspace(0.0, 1.0, 200)
    assert corners_of(np.c_[t, 0 * t, 0 * t]).size == 0
    assert corners_of(np.c_[0.3 * np.cos(t), 0.3 * np.sin(t), 0.05 * t]).size == 0


def test_a_zigzag_curve_has_all_its_corners() -> None:
    points = np.array([[0, 0, 0], [0.1, 0.1, 0], [0.2, 0, 0], [0.3, 0.1, 0], [0.4, 0, 0.0]])
    np.testing.assert_allclose(corners_of(points), np.sqrt(0.02) * np.arange(1, 4), atol=2e-3)
