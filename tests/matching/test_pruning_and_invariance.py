"""Pruning never changes the result against brute force, and it does prune; both bounds are
lower bounds of every curve's energy; batched ICP gives every curve the same result as alone;
matching is invariant to rigid motions of stroke, curves and eye together (hypothesis)."""

from __future__ import annotations

import logging
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matching_shapes import apply, part, scene, small_motion
from scipy.ndimage import gaussian_filter1d
from scipy.spatial.transform import Rotation

from squidgets3d import MatchWeights, match_curves
from squidgets3d.matching._icp import icp_many
from squidgets3d.matching._match import _lower_bounds, _match_curves
from squidgets3d.polyline import arc_length_params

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


def spatial_distractors(seed: int) -> tuple[list[np.ndarray], list[bool], np.ndarray, np.ndarray]:
    """A random scene plus three copies of the target 2-4 cm away (turned a little): curves
    the coarse bound cannot tell from the target, so several reach the full match."""
    curves, closed, stroke, target = random_scene(seed, 16)
    rng = np.random.default_rng(seed + 1000)
    for k in range(3):
        motion = small_motion(seed * 10 + k, angle_deg=5.0, shift=0.0)
        offset = rng.normal(size=3)
        motion[:3, 3] = offset * rng.uniform(0.02, 0.04) / np.linalg.norm(offset)
        centre = curves[target].mean(axis=0)
        curves.append(apply(motion, curves[target] - centre) + centre)
        closed.append(closed[target])
    eye = stroke.mean(axis=0) + np.array([0.2, -0.3, 0.6])
    return curves, closed, stroke, eye


def examined(caplog: pytest.LogCaptureFixture) -> list[int]:
    return [
        int(r.getMessage().split()[1])
        for r in caplog.records
        if r.getMessage().startswith("matched")
    ]


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("preset", ["one_stroke", "select"])
@pytest.mark.parametrize("busy", [False, True])
def test_pruning_never_changes_the_result(
    seed: int, preset: str, busy: bool, caplog: pytest.LogCaptureFixture
) -> None:
    if busy:
        curves, closed, stroke, eye = spatial_distractors(seed)
    else:
        (curves, closed, stroke, _), eye = random_scene(seed, 16), None
    weights = MatchWeights.preset(preset)  # type: ignore[arg-type]
    caplog.set_level(logging.DEBUG, logger="squidgets3d.matching._match")
    for top_k, max_energy in ((1, None), (3, None), (None, None), (2, math.inf)):
        caplog.clear()
        pruned, brute = (
            _match_curves(
                stroke,
                curves,
                closed=closed,
                weights=weights,
                eye=eye,
                top_k=top_k,
                max_energy=max_energy,
                prune=prune,
            )
            for prune in (True, False)
        )
        assert [m.index for m in pruned] == [m.index for m in brute]
        assert [m.energy for m in pruned] == [m.energy for m in brute]
        np.testing.assert_array_equal(pruned[0].transform, brute[0].transform)
        matched, brute_matched = examined(caplog)
        assert brute_matched == len(curves)
        if top_k == 1:
            # The test means something: pruning skipped most curves.
            assert matched < len(curves) // 2


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("with_eye", [False, True])
def test_bounds_are_lower_bounds_of_every_energy(seed: int, with_eye: bool) -> None:
    curves, closed, stroke, eye = spatial_distractors(seed)
    if not with_eye:
        eye = None
    for preset in ("one_stroke", "select", "manipulate"):
        weights = MatchWeights.preset(preset)  # type: ignore[arg-type]
        energies = np.full(len(curves), np.inf)
        for m in _match_curves(
            stroke,
            curves,
            closed=closed,
            weights=weights,
            eye=eye,
            top_k=None,
            max_energy=math.inf,
            prune=False,
        ):
            energies[m.index] = m.energy
        coarse, exact = _lower_bounds(stroke, curves, closed=closed, weights=weights, eye=eye)
        assert np.all(coarse <= energies)
        assert np.all(exact <= energies)
        # The exact bound is the tighter one near the stroke (where it matters).
        near = energies < 0.5 * weights.max_energy
        assert np.mean(exact[near] >= coarse[near]) > 0.5


def test_batched_icp_matches_icp_alone() -> None:
    """A curve's ICP result does not depend on the other curves of its batch (curves of other
    sizes, strokes running past a curve's end), so pruning cannot change results through
    batching (test_icp_kernel checks batch orders and repeats)."""
    rng = np.random.default_rng(7)
    for trial in range(20):
        sizes = rng.integers(40, 260, 4)
        pairs = []
        for size in sizes:
            angle = np.linspace(0.0, rng.uniform(1.0, 3.0), size)
            radius = rng.uniform(0.1, 0.3)
            curve = np.c_[np.cos(angle), np.sin(angle), 0.1 * angle] * radius
            curve = Rotation.random(random_state=rng).apply(curve) + rng.normal(0, 0.2, 3)
            pairs.append((curve, arc_length_params(curve)))
        # A stroke over the end of the first curve and beyond it.
        curve = pairs[0][0]
        tail = curve[-1] + np.outer(np.linspace(0.0, 0.05, 12), curve[-1] - curve[-2]) * 50
        source = np.vstack([curve[-40::2], tail]) + rng.normal(0.0, 0.002, 3)
        ends = [bool(trial % 2), True, False, True]
        spacings = [0.004, 0.0045, 0.005, 0.003]
        together = icp_many(source, pairs, ends, spacings)
        for k in range(len(pairs)):
            (alone,) = icp_many(source, pairs[k : k + 1], ends[k : k + 1], spacings[k : k + 1])
            np.testing.assert_array_equal(alone.u, together[k].u)
            np.testing.assert_array_equal(alone.u_start, together[k].u_start)
            assert (alone.rms, alone.angle) == (together[k].rms, together[k].angle)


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
