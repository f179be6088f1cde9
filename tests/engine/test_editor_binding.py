"""`ConstrainedEditor` reuses its last binding only for the same pose and switches, and an
edit through a reused binding is the edit a fresh one gives."""

from __future__ import annotations

import numpy as np

import scenes
from squidgets3d.curves import rig_curves
from squidgets3d.engine import ConstrainedEditor


def _edit(editor: ConstrainedEditor, scene: scenes.Scene, q: np.ndarray, off: frozenset[str]):
    curve = next(c for c in rig_curves(scene) if c.name == "rig:line_of_action")
    ws_points = np.arange(len(curve))
    scene.data.qpos[:] = q
    scene.forward()
    targets = curve.world_points(scene.data) + np.array([0.04, -0.02, 0.01])
    return editor.edit(scene, q, curve, ws_points, targets, disabled_constraints=off)


def test_reused_binding_gives_the_fresh_edit() -> None:
    scene = scenes.load("axe_chopper")
    stance, strike = scene.keyframe_qpos("stance"), scene.keyframe_qpos("strike")
    editor = ConstrainedEditor()
    off = frozenset({"balance"})
    first = editor.bound_constraints(scene, stance, off)
    assert editor.bound_constraints(scene, stance.copy(), off) is first
    assert editor.bound_constraints(scene, stance, frozenset()) is not first
    assert editor.bound_constraints(scene, strike, frozenset()) is not first
    # an edit from stance after the cache holds strike, then again from stance: both equal
    # the edit of a fresh editor
    fresh = _edit(ConstrainedEditor(), scene, stance, off)
    _edit(editor, scene, strike, off)
    for _ in range(2):
        again = _edit(editor, scene, stance, off)
        np.testing.assert_allclose(again.qpos, fresh.qpos, atol=1e-12)
        assert again.violations == fresh.violations
    assert ConstrainedEditor(constraints="none").bound_constraints(scene, stance, off) is None
