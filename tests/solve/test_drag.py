"""Select-drag: warm-started per-frame updates follow a rigidly moved curve plausibly."""

from __future__ import annotations

import numpy as np
import pytest
from _solve_curves import axe_curve
from scipy.spatial.transform import Rotation

import scenes
from squidgets3d.errors import InputError
from squidgets3d.solve import DragSolver


@pytest.fixture(scope="module")
def scene() -> scenes.Scene:
    return scenes.load("axe_chopper")


def test_drag_follows_a_rigid_motion_and_keeps_the_grips(scene: scenes.Scene) -> None:
    scene.reset("stance")
    drag = DragSolver(scene, axe_curve(scene))
    np.testing.assert_allclose(drag.grab_points, axe_curve(scene).world_points(scene.data))
    for frame in range(1, 61):
        rot = Rotation.from_rotvec([0.0, 0.0, 0.004 * frame]).as_matrix()
        result = drag.update_rigid(rot, [0.0, 0.002 * frame, 0.003 * frame])
        assert result.feasible
        assert result.violations["grips"] <= 1e-4
        assert result.violations["planted_feet"] <= 1e-4
        assert np.all(np.isfinite(result.q))
    assert result.fit_error.max < 2e-3
    assert drag.frames == 60
    np.testing.assert_array_equal(drag.q, result.q)


def test_drag_matches_a_full_solve_at_rest(scene: scenes.Scene) -> None:
    scene.reset("stance")
    drag = DragSolver(scene, axe_curve(scene), points=[0, 3])
    result = drag.update(drag.grab_points)
    assert result.fit_error.max < 1e-5  # the projection tightens the keyframe's 7 um grip gap
    np.testing.assert_allclose(result.q, scene.qpos, atol=1e-4)


def test_drag_rejects_bad_frames(scene: scenes.Scene) -> None:
    scene.reset("stance")
    drag = DragSolver(scene, axe_curve(scene))
    with pytest.raises(InputError, match="rotation"):
        drag.update_rigid(np.ones((3, 3)), [0.0, 0.0, 0.0])
    with pytest.raises(InputError, match="translation"):
        drag.update_rigid(np.eye(3), [0.0, np.nan, 0.0])
    with pytest.raises(InputError, match="targets"):
        drag.update(np.zeros((2, 3)))
    with pytest.raises(InputError, match="iters_per_update"):
        DragSolver(scene, axe_curve(scene), iters_per_update=0)
