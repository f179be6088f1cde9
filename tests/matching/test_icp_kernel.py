"""The compiled ICP (``icp_many``): a part of a curve moved by a small known rigid motion is
put back (parameters within a few mm, small residual, the motion's angle); results are
deterministic and bit for bit the same whatever the batch; short targets work."""

from __future__ import annotations

import numpy as np
import pytest
from matching_shapes import blob, conical_spiral, part
from scipy.spatial.transform import Rotation

from squidgets3d.matching._icp import icp_many
from squidgets3d.polyline import arc_length_params

ANGLE_DEG = 4.0
SHIFT = 0.02  # [m]


def _loop(curve: np.ndarray, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    poly = np.vstack([curve, curve[:1]]) if closed else curve
    return poly, arc_length_params(poly)


def _moved_part(
    curve: np.ndarray, closed: bool, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """32 points over 40 % of the curve, turned by ``ANGLE_DEG`` about their centroid and
    shifted by ``SHIFT``, and their true arc-length parameters on the curve."""
    start = float(rng.uniform(0.1, 0.4))
    points = part(curve, closed, start, start + 0.4, 32)
    truth = np.linspace(start, start + 0.4, 32) * _loop(curve, closed)[1][-1]
    axis = rng.normal(size=3)
    turn = Rotation.from_rotvec(np.radians(ANGLE_DEG) * axis / np.linalg.norm(axis))
    shift = rng.normal(size=3)
    centre = points.mean(axis=0)
    moved = turn.apply(points - centre) + centre + SHIFT * shift / np.linalg.norm(shift)
    return moved, truth


@pytest.mark.parametrize(("curve", "closed"), [(conical_spiral(), False), (blob(), True)])
def test_small_rigid_motion_is_recovered(curve: np.ndarray, closed: bool) -> None:
    rng = np.random.default_rng(5)
    target = _loop(curve, closed)
    spacing = float(target[1][-1]) / (target[0].shape[0] - 1)
    for _ in range(5):
        source, truth = _moved_part(curve, closed, rng)
        (fit,) = icp_many(source, [target], [not closed], [spacing])
        assert fit.rms_start > 0.01  # the motion is felt...
        assert fit.rms < 5e-4  # ...and undone
        assert np.abs(fit.u - truth).max() < 5e-3
        assert abs(np.degrees(fit.angle) - ANGLE_DEG) < 1.0


def test_deterministic_and_batch_independent() -> None:
    rng = np.random.default_rng(11)
    curves = [(conical_spiral(), False), (blob(), True), (conical_spiral(60)[::-1], False)]
    targets = [_loop(curve, closed) for curve, closed in curves]
    ends = [not closed for _, closed in curves]
    spacings = [0.004, 0.005, 0.02]
    source, _ = _moved_part(*curves[0], rng)
    alone = [
        icp_many(source, [t], [e], [s])[0] for t, e, s in zip(targets, ends, spacings, strict=True)
    ]
    for order in ([0, 1, 2], [2, 0, 1], [1, 1, 0, 2]):
        batch = icp_many(
            source,
            [targets[k] for k in order],
            [ends[k] for k in order],
            [spacings[k] for k in order],
        )
        for k, fit in zip(order, batch, strict=True):
            np.testing.assert_array_equal(fit.u, alone[k].u)
            np.testing.assert_array_equal(fit.u_start, alone[k].u_start)
            assert fit[2:] == alone[k][2:]
    again = icp_many(source, targets, ends, spacings)
    for fit, first in zip(again, icp_many(source, targets, ends, spacings), strict=True):
        np.testing.assert_array_equal(fit.u, first.u)
        assert fit[2:] == first[2:]


def test_two_vertex_target_and_repeated_vertices() -> None:
    """A straight segment (its spin about itself undetermined: no spin) is fitted exactly; a
    polyline with repeated vertices (zero-length segments and tangents) gives finite results
    on it."""
    source = np.c_[np.linspace(0.1, 0.9, 12), np.full(12, 0.01), np.zeros(12)]
    line = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    doubled = np.repeat(np.c_[np.linspace(0, 1, 6), np.zeros(6), np.zeros(6)], 2, axis=0)
    straight, repeated = icp_many(
        source,
        [(line, arc_length_params(line)), (doubled, arc_length_params(doubled))],
        [True, False],
        [0.05, 0.05],
    )
    np.testing.assert_allclose(straight.u, source[:, 0], atol=1e-12)
    assert straight.rms < 1e-12 and straight.angle < 1e-9
    assert np.isfinite(repeated.u).all() and np.isfinite([repeated.rms, repeated.angle]).all()
    assert ((repeated.u >= 0.0) & (repeated.u <= 1.0)).all()
