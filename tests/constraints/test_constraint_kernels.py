"""The compiled constraint kernels agree with plain numpy evaluations of their definitions."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import constraints as C
import scenes
from constraints._kernels import near_pairs, planted_residuals
from constraints._so3 import left_jacobian_inverse, rotation_log


def _rotations(rng: np.random.Generator) -> list[np.ndarray]:
    """Random rotations, and the awkward ones: identity, tiny, near pi, each trace branch."""
    out = [m for m in Rotation.random(40, random_state=1).as_matrix()]
    out += [np.eye(3), Rotation.from_rotvec([1e-13, 0.0, 0.0]).as_matrix()]
    for axis in np.eye(3):
        out += [Rotation.from_rotvec(axis * (math.pi - 1e-7)).as_matrix()]
        out += [Rotation.from_rotvec(axis * 2.5).as_matrix()]
    out += [Rotation.from_rotvec(rng.normal(size=3) * 1e-7).as_matrix()]
    return out


def test_planted_residuals_match_the_numpy_definition() -> None:
    rng = np.random.default_rng(0)
    rotations = _rotations(rng)
    n = len(rotations)
    xmat = np.array([r.reshape(9) for r in rotations])
    xpos = rng.normal(size=(n, 3))
    body_ids = np.arange(n, dtype=np.int64)
    ref_rot = Rotation.random(n, random_state=2).as_matrix()
    ref_pos = rng.normal(size=(n, 3))
    residual, jinv = np.empty(6 * n), np.empty((n, 3, 3))
    planted_residuals(xpos, xmat, body_ids, ref_pos, ref_rot, residual, jinv)
    for i in range(n):
        rel = rotations[i] @ ref_rot[i].T
        phi = rotation_log(rel)
        np.testing.assert_allclose(residual[6 * i : 6 * i + 3], xpos[i] - ref_pos[i], atol=1e-15)
        np.testing.assert_allclose(residual[6 * i + 3 : 6 * i + 6], phi, atol=1e-9)
        np.testing.assert_allclose(jinv[i], left_jacobian_inverse(phi), atol=1e-8)


def test_rotation_log_branches_near_pi_agree_up_to_sign() -> None:
    """At an angle of pi the log's sign is arbitrary; just below it they must agree."""
    for axis in np.eye(3):
        rel = Rotation.from_rotvec(axis * (math.pi - 1e-4)).as_matrix()
        residual, jinv = np.empty(6), np.empty((1, 3, 3))
        planted_residuals(
            np.zeros((1, 3)),
            rel.reshape(1, 9),
            np.zeros(1, dtype=np.int64),
            np.zeros((1, 3)),
            np.eye(3)[None],
            residual,
            jinv,
        )
        np.testing.assert_allclose(residual[3:], axis * (math.pi - 1e-4), atol=1e-9)


def _near_numpy(d: mujoco.MjData, g: int, o: int, plane: bool, rbound, activation) -> bool:
    """The definition: a plane's height test, else the bounding spheres' gap."""
    if plane:
        normal = d.geom_xmat[o].reshape(3, 3)[:, 2]
        height = float((d.geom_xpos[g] - d.geom_xpos[o]) @ normal)
        return height - rbound[g] < activation
    gap = np.linalg.norm(d.geom_xpos[g] - d.geom_xpos[o]) - rbound[g] - rbound[o]
    return bool(gap < activation)


@pytest.mark.parametrize("keyframe", ["stance", "raise", "strike"])
def test_near_pairs_match_the_numpy_definition(keyframe: str) -> None:
    scene = scenes.load("axe_chopper")
    bound = C.ConstraintSet.from_scene(scene).build(scene, scene.keyframe_qpos(keyframe))
    axe = bound["axe_clear"]
    assert isinstance(axe, C.NonPenetration)
    ws = bound.workspace
    rng = np.random.default_rng(5)
    m = ws.model
    plane_type = int(mujoco.mjtGeom.mjGEOM_PLANE)
    plane = np.array([int(m.geom_type[o]) == plane_type for _, o in axe.pairs])
    geoms = np.array([g for g, _ in axe.pairs], dtype=np.int64)
    obstacles = np.array([o for _, o in axe.pairs], dtype=np.int64)
    seen = set()
    for scale in (0.0, 0.02, 0.1, 0.3):
        for _ in range(5):
            ws.update(ws.integrate(bound.reference, rng.normal(scale=scale, size=ws.nv)))
            for activation in (0.01, 0.05, 0.3, 2.0):
                near = np.zeros(len(axe.pairs), dtype=np.bool_)
                near_pairs(
                    ws.data.geom_xpos, ws.data.geom_xmat, geoms, obstacles, plane,
                    m.geom_rbound, activation, near,
                )  # fmt: skip
                want = [
                    _near_numpy(ws.data, g, o, bool(p), m.geom_rbound, activation)
                    for (g, o), p in zip(axe.pairs, plane, strict=True)
                ]
                assert near.tolist() == want
                seen.update(want)
    assert seen == {True, False}  # both outcomes were exercised
