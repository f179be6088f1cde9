"""Pruning never changes the result against brute force; matching is invariant to rigid
motions of stroke, curves and eye together (hypothesis)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matching_shapes import apply, part, scene, small_motion
from scipy.ndimage import gaussian_filter1d
from scipy.spatial.transform import Rotation

from squidgets3d import MatchWeights, match_curves
from squidgets3d.matching._match import _match_curves

BASE, BASE_CLOSED = scene()


def random_scene(seed: int, count: int) -> tuple[list[np.ndarray], list[bool], np.ndarray, int]:
    """``count`` curves of the test shapes, moved about a 1 m box, and a noisy stroke over
    part of one of them."""
    rng = np.random.default_rng(seed)
    curves, closed = [], []
    for i in range(count):
        shape = BASE[i % 4]
        motion = small_motion(seed * 100 + i, angle_deg=float(rng.uniform(0, 180)), shift=0.0)
        motion[:3, 3] = rng.uniform(-0.5, 0.5, 3)
        curves.append(apply(motion, shape - shape.mean(axis=0)))
        closed.append(BASE_CLOSED[i % 4])
    target = int(rng.integers(count))
    start = float(rng.uniform(0.0, 0.5))
    stroke = part(curves[target], closed[target], start, start + rng.uniform(0.3, 0.5), 80)
    # Tremor like the real strokes: correlated over a few samples, about 2 mm.
    tremor = gaussian_filter1d(rng.normal(size=stroke.shape), 2.0, axis=0)
    stroke = stroke + 0.002 * tremor / tremor.std() + rng.normal(0.0, 0.01, 3)
    return curves, closed, stroke, target


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("preset", ["one_stroke", "select"])
def test_pruning_never_changes_the_result(seed: int, preset: str) -> None:
    curves, closed, stroke, _ = random_scene(seed, 16)
    weights = MatchWeights.preset(preset)  # type: ignore[arg-type]
    for top_k, max_energy in ((1, None), (3, None), (None, None), (2, math.inf)):
        pruned = _match_curves(
            stroke,
            curves,
            closed=closed,
            weights=weights,
            eye=None,
            top_k=top_k,
            max_energy=max_energy,
            prune=True,
        )
        brute = _match_curves(
            stroke,
            curves,
            closed=closed,
            weights=weights,
            eye=None,
            top_k=top_k,
            max_energy=max_energy,
            prune=False,
        )
        assert [m.index for m in pruned] == [m.index for m in brute]
        assert [m.energy for m in pruned] == [m.energy for m in brute]


def test_pruning_keeps_clicks_exact() -> None:
    curves, closed, stroke, _ = random_scene(3, 16)
    click = stroke[:1]
    pruned = _match_curves(
        click,
        curves,
        closed=closed,
        weights=MatchWeights(),
        eye=None,
        top_k=None,
        max_energy=None,
        prune=True,
    )
    brute = _match_curves(
        click,
        curves,
        closed=closed,
        weights=MatchWeights(),
        eye=None,
        top_k=None,
        max_energy=None,
        prune=False,
    )
    assert [(m.index, m.energy) for m in pruned] == [(m.index, m.energy) for m in brute]


motions = st.tuples(
    st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
        lambda q: sum(v * v for v in q) > 0.1
    ),
    st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3),
)


@settings(max_examples=25, deadline=None)
@given(motions, st.integers(0, 5), st.booleans())
def test_invariant_to_a_rigid_motion_of_everything(
    motion: tuple[list[float], list[float]], seed: int, with_eye: bool
) -> None:
    quaternion, shift = motion
    rotation = Rotation.from_quat(quaternion).as_matrix()
    transform = np.eye(4)
    transform[:3, :3], transform[:3, 3] = rotation, shift
    curves, closed, stroke, _ = random_scene(seed, 6)
    eye = stroke.mean(axis=0) + np.array([0.1, 0.2, 0.8]) if with_eye else None
    # The good matches (energy at most 35 % of the rejection threshold). Poorer ones are not
    # compared: ICP on a poor match may end in another local minimum after rounding-level
    # changes (see docs/matching.md).
    good = 0.35 * MatchWeights.preset("one_stroke").max_energy
    before = match_curves(stroke, curves, closed=closed, eye=eye, max_energy=good)
    after = match_curves(
        apply(transform, stroke),
        [apply(transform, c) for c in curves],
        closed=closed,
        eye=None if eye is None else apply(transform, eye[None])[0],
        max_energy=good,
    )
    assert before, "the stroke should select its curve"
    assert [m.index for m in before] == [m.index for m in after]
    for a, b in zip(before, after, strict=True):
        assert b.energy == pytest.approx(a.energy, rel=1e-6, abs=1e-9)
        assert b.coverage == pytest.approx(a.coverage, abs=1e-6)
        np.testing.assert_allclose(b.curve_params, a.curve_params, atol=1e-6)
        np.testing.assert_allclose(b.stroke_points, apply(transform, a.stroke_points), atol=1e-6)
        # The transform is conjugated by the motion.
        np.testing.assert_allclose(
            b.transform, transform @ a.transform @ np.linalg.inv(transform), atol=1e-6
        )
