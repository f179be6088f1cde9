"""Real mid-air strokes (CHI 2017) select the right shape among same-size distractors.

The target is placed where the stroke was drawn (its centre and plane), so these tests rank
shapes; rejection is not tested here (``max_energy=inf``).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from squidgets3d import match_curves
from squidgets3d.midair_strokes import MidairStroke, load_midair_strokes, midair_strokes_dir

REPO_ROOT = Path(__file__).resolve().parents[2]


def _frame(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    centre = points.mean(axis=0)
    _, _, axes = np.linalg.svd(points - centre)
    return centre, axes  # rows: main direction, second direction, plane normal


def _circle(centre: np.ndarray, axes: np.ndarray, radius: float) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, 200, endpoint=False)
    return centre + radius * (np.cos(t)[:, None] * axes[0] + np.sin(t)[:, None] * axes[1])


def _line(centre: np.ndarray, direction: np.ndarray, length: float) -> np.ndarray:
    return centre + np.linspace(-0.5, 0.5, 100)[:, None] * length * direction


def _lines_around(centre: np.ndarray, axes: np.ndarray, length: float) -> list[np.ndarray]:
    angles = np.radians([0.0, 45.0, 90.0, 135.0])
    return [_line(centre, np.cos(a) * axes[0] + np.sin(a) * axes[1], length) for a in angles]


@pytest.fixture(scope="module")
def strokes() -> list[MidairStroke]:
    return load_midair_strokes(midair_strokes_dir(REPO_ROOT))


def test_a_real_circle_picks_the_circle_over_lines_of_its_size(
    strokes: list[MidairStroke],
) -> None:
    circles = [s for s in strokes if s.shape == "circle"]
    wrong = []
    for stroke in circles:
        centre, axes = _frame(stroke.points)
        curves = [
            _circle(centre, axes, stroke.size_m / 2),
            *_lines_around(centre, axes, stroke.size_m),
        ]
        best = match_curves(
            stroke.points, curves, closed=[True] + [False] * 4, top_k=1, max_energy=math.inf
        )
        if not best or best[0].index != 0:
            wrong.append(stroke.path.name)
    assert len(circles) == 162
    assert wrong == []


def test_a_real_line_picks_the_line_over_circles_and_turned_lines(
    strokes: list[MidairStroke],
) -> None:
    lines = [s for s in strokes if s.shape != "circle"]
    wrong = []
    for stroke in lines:
        centre, axes = _frame(stroke.points)
        turned = _lines_around(centre, axes, stroke.size_m)[1:]  # 45, 90 and 135 degrees off
        curves = [
            _line(centre, axes[0], stroke.size_m),
            _circle(centre, axes, stroke.size_m / 2),
            *turned,
        ]
        best = match_curves(
            stroke.points,
            curves,
            closed=[False, True, False, False, False],
            top_k=1,
            max_energy=math.inf,
        )
        if not best or best[0].index != 0:
            wrong.append(stroke.path.name)
    assert len(lines) == 324
    # Allowed: at most 1 % (one stroke, user3 sideways_vline_small2, is bent by +-8 mm over
    # its 11 cm, more like an arc than a line).
    assert len(wrong) <= 3, wrong
