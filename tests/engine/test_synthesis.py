"""The geometry of choosing a one-stroke edit by what it does: correspondence hypotheses,
the score of a solved curve against the stroke, reach and rank (engine/_synthesis.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from squidgets3d import match_curves
from squidgets3d.engine._synthesis import (
    COVERAGE_PENALTY,
    MOTION_COST,
    REACH_FLOOR,
    REACH_SHARE,
    claimed_stretch,
    correspondence_hypotheses,
    reaches,
    scene_motion,
    synthesis_rank,
    synthesis_score,
)
from squidgets3d.polyline import polyline_length

MM = 1e-3


def arc(radius: float, angle: float, n: int = 40) -> np.ndarray:
    t = np.linspace(0.0, angle, n)
    return np.c_[radius * np.cos(t), radius * np.sin(t), np.zeros(n)]


def rigid(seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return Rotation.random(random_state=rng).as_matrix(), rng.uniform(-1.0, 1.0, 3)


@settings(max_examples=60, deadline=None)
@given(
    radius=st.floats(0.05, 0.5),
    angle=st.floats(0.5, 4.0),
    offset=st.floats(0.0, 0.1),
    seed=st.integers(0, 2**31 - 1),
)
def test_score_of_a_curve_moved_off_its_stroke_is_the_distance(
    radius: float, angle: float, offset: float, seed: int
) -> None:
    """A solved curve lying on the stroke scores 0; moved off it along the plane's normal
    by `offset` it scores `offset`, whatever rigid motion carries both."""
    stroke = arc(radius, angle)
    solved = stroke + np.array([0.0, 0.0, offset])
    rot, shift = rigid(seed)
    claimed = np.arange(len(solved))
    for a, b in ((stroke, stroke), (solved, stroke)):
        moved_a, moved_b = a @ rot.T + shift, b @ rot.T + shift
        score = synthesis_score(moved_a, False, claimed, moved_b, 0.0)
        expected = 0.0 if a is b else offset
        assert math.isclose(score, expected, abs_tol=1e-9)


def test_a_violation_counts_against_a_solved_curve() -> None:
    stroke = arc(0.2, 2.0)
    claimed = np.arange(len(stroke))
    score = synthesis_score(stroke, False, claimed, stroke, 2 * MM)
    assert math.isclose(score, 2 * MM, abs_tol=1e-12)  # resampling leaves ~1e-17 m


def test_a_part_claimed_is_judged_on_that_part() -> None:
    """A stroke over half a curve: claiming that half scores 0; claiming the whole curve
    counts the unclaimed half's distance to the stroke."""
    curve = arc(0.2, 3.0, 61)
    stroke = curve[:31]
    half = synthesis_score(curve, False, np.arange(31), stroke, 0.0)
    whole = synthesis_score(curve, False, np.arange(61), stroke, 0.0)
    assert half < 1e-12 < 10 * MM < whole


def line(length: float, n: int, start: float = 0.0) -> np.ndarray:
    x = np.linspace(start, start + length, n)
    return np.c_[x, np.zeros(n), np.zeros(n)]


@settings(max_examples=60, deadline=None)
@given(
    vertices=st.integers(2, 12),
    overhang=st.floats(0.0, 0.1),
    bend=st.floats(0.0, 0.05),
    seed=st.integers(0, 2**31 - 1),
)
def test_the_score_does_not_depend_on_how_densely_the_curve_is_sampled(
    vertices: int, overhang: float, bend: float, seed: int
) -> None:
    """The same solved geometry scores the same with few vertices or many: a straight
    curve over a slightly bent stroke, overhanging its ends, whatever rigid motion."""
    stroke = line(0.6, 50)
    stroke[:, 1] = bend * np.sin(np.pi * stroke[:, 0] / 0.6)
    coarse = line(0.6 + 2 * overhang, vertices, -overhang)
    fine = line(0.6 + 2 * overhang, 10 * (vertices - 1) + 1, -overhang)
    rot, shift = rigid(seed)
    scores = [
        synthesis_score(c @ rot.T + shift, False, np.arange(len(c)), stroke @ rot.T + shift, 0.0)
        for c in (coarse, fine)
    ]
    assert math.isclose(scores[0], scores[1], abs_tol=1e-9)


def test_sliding_along_a_straight_stroke_does_not_win_by_claiming_less() -> None:
    """A stroke over the middle 86 % of a straight 4-vertex rig curve (both ends cut short):
    the curve centred on it and claimed whole ranks before the curve slid to the stroke's
    start with its last vertex (off the stroke) left unclaimed."""
    curve_length, stroke = 0.73, line(0.63, 40, 0.05)
    centred = line(curve_length, 4, 0.05 - 0.05)
    slid = line(curve_length, 4, 0.05)
    whole = synthesis_rank(synthesis_score(centred, False, np.arange(4), stroke, 0.0), 1.0, 0.0)
    part = synthesis_rank(synthesis_score(slid, False, np.arange(3), stroke, 0.0), 2 / 3, 0.0)
    assert whole < part


@pytest.mark.parametrize("closed", [False, True])
def test_the_claimed_stretch_runs_between_the_claimed_vertices(closed: bool) -> None:
    t = np.linspace(0.0, 2 * np.pi, 12, endpoint=False)
    curve = np.c_[np.cos(t), np.sin(t), np.zeros(12)]
    claimed = np.array([0, 1, 10, 11]) if closed else np.array([3, 4, 5])
    stretch = claimed_stretch(curve, closed, claimed, 25)
    assert stretch.shape == (25, 3)
    first, last = (10, 1) if closed else (3, 5)
    assert np.allclose(stretch[[0, -1]], curve[[first, last]], rtol=0.0, atol=1e-12)
    steps = np.linalg.norm(np.diff(stretch, axis=0), axis=1)
    assert np.allclose(steps, steps.mean(), rtol=1e-9, atol=1e-12)  # even by arc length
    single = claimed_stretch(curve, closed, np.array([7]), 25)
    assert np.array_equal(single, curve[[7]])


@settings(max_examples=40, deadline=None)
@given(share=st.floats(0.3, 0.8), reverse=st.booleans(), seed=st.integers(0, 10_000))
def test_the_spread_hypothesis_covers_the_whole_curve_the_matched_way(
    share: float, reverse: bool, seed: int
) -> None:
    curve = arc(0.25, 3.5, 80)
    stroke = curve[: int(80 * share)]
    stroke = stroke[::-1] if reverse else stroke
    stroke = stroke + np.random.default_rng(seed).normal(0.0, 0.5 * MM, stroke.shape)
    (m,) = match_curves(stroke, [curve], top_k=1, max_energy=math.inf)
    hypotheses = correspondence_hypotheses(m, curve, False, stroke)
    labels = [h.label for h in hypotheses]
    assert labels[0] == "matched" and hypotheses[0].match is m
    if m.coverage >= 0.9:
        assert labels == ["matched"]
        return
    spread = hypotheses[1].match
    length = polyline_length(curve)
    assert labels == ["matched", "spread"] and spread.coverage == 1.0
    ends = sorted((spread.curve_params[0], spread.curve_params[-1]))
    assert np.allclose(ends, [0.0, length], atol=1e-9)
    assert math.isclose(spread.stroke_params[-1], polyline_length(stroke), rel_tol=1e-9)
    matched_backwards = m.curve_params[-1] < m.curve_params[0]
    assert (spread.curve_params[-1] < spread.curve_params[0]) == matched_backwards
    assert matched_backwards == reverse  # the stroke was drawn the other way round


def test_a_closed_curve_is_spread_once_round_from_the_matched_start() -> None:
    t = np.linspace(0.0, 2 * np.pi, 64, endpoint=False)
    loop = np.c_[0.2 * np.cos(t), 0.12 * np.sin(t), np.zeros(64)]
    stroke = loop[10:40]
    (m,) = match_curves(stroke, [loop], closed=[True], top_k=1, max_energy=math.inf)
    hypotheses = correspondence_hypotheses(m, loop, True, stroke)
    spread = hypotheses[-1].match
    length = polyline_length(np.vstack([loop, loop[:1]]))
    assert math.isclose(abs(spread.curve_params[-1] - spread.curve_params[0]), length)
    assert math.isclose(spread.curve_params[0], m.curve_params[0])


@settings(max_examples=60, deadline=None)
@given(length=st.floats(0.01, 2.0), score=st.floats(0.0, 0.5))
def test_reach_is_relative_to_the_stroke_with_a_floor(length: float, score: float) -> None:
    stroke = np.c_[np.linspace(0.0, length, 20), np.zeros(20), np.zeros(20)]
    assert reaches(score, stroke) == (score <= max(REACH_SHARE * length, REACH_FLOOR) + 1e-15)


@given(score=st.floats(0.0, 0.2), coverage=st.floats(0.0, 1.0))
def test_the_rank_adds_at_most_the_coverage_penalty(score: float, coverage: float) -> None:
    ranked = synthesis_rank(score, coverage, 0.0)
    assert score <= ranked <= score + COVERAGE_PENALTY
    assert synthesis_rank(score, 1.0, 0.0) == score


@given(
    score=st.floats(0.0, 0.2),
    coverage=st.floats(0.0, 1.0),
    motion=st.floats(0.0, 1.0),
    more=st.floats(1e-4, 1.0),
)
def test_of_two_edits_that_fit_alike_the_one_moving_less_ranks_first(
    score: float, coverage: float, motion: float, more: float
) -> None:
    """The rank adds MOTION_COST per metre of scene motion: equal fits and coverage, the
    edit moving the scene `more` metres further ranks behind by exactly that cost."""
    lazy = synthesis_rank(score, coverage, motion)
    busy = synthesis_rank(score, coverage, motion + more)
    assert math.isclose(busy - lazy, MOTION_COST * more, rel_tol=1e-9, abs_tol=1e-12)
    assert math.isclose(
        lazy - synthesis_rank(score, coverage, 0.0), MOTION_COST * motion, abs_tol=1e-12
    )


def test_a_closer_fit_still_beats_moving_less() -> None:
    """The motion cost breaks near-ties only: 5 mm nearer the stroke outweighs moving the
    scene 3 cm less (0.1 x 3 cm = 3 mm)."""
    near_but_busy = synthesis_rank(0.004, 1.0, 0.05)
    far_but_lazy = synthesis_rank(0.009, 1.0, 0.02)
    assert near_but_busy < far_but_lazy


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), bodies=st.integers(1, 30))
def test_scene_motion_is_the_rms_body_displacement_in_any_frame(seed: int, bodies: int) -> None:
    """Translating every body by v moves the scene |v|; a rigid change of frame applied to
    both poses changes nothing; the motion is the RMS of the displacements."""
    rng = np.random.default_rng(seed)
    before = rng.uniform(-1.0, 1.0, (bodies, 3))
    v = rng.normal(size=3) * 0.1
    assert math.isclose(scene_motion(before, before + v), float(np.linalg.norm(v)), rel_tol=1e-9)
    after = before + rng.normal(size=(bodies, 3)) * 0.05
    rms = math.sqrt(float(np.mean(np.sum((after - before) ** 2, axis=1))))
    assert math.isclose(scene_motion(before, after), rms, rel_tol=1e-12)
    rot, shift = rigid(seed)
    moved = scene_motion(before @ rot.T + shift, after @ rot.T + shift)
    assert math.isclose(moved, rms, rel_tol=1e-9, abs_tol=1e-15)
    assert scene_motion(before[:0], after[:0]) == 0.0
