"""The solve's compiled kernels agree with plain numpy evaluations of their definitions."""

from __future__ import annotations

import mujoco
import numpy as np

import scenes
from squidgets3d.solve._kernels import curve_residuals


def test_curve_residuals_match_the_numpy_definition() -> None:
    scene = scenes.load("axe_chopper")
    m = scene.model
    d = mujoco.MjData(m)
    rng = np.random.default_rng(4)
    d.qpos[:] = scene.qpos
    d.qpos[7:] += rng.normal(scale=0.2, size=m.nq - 7)
    mujoco.mj_kinematics(m, d)
    k = 9
    bodies = rng.integers(0, m.nbody, size=k).astype(np.int64)
    local = rng.normal(scale=0.1, size=(k, 3))
    targets = rng.normal(size=(k, 3))
    sqrt_w = rng.uniform(0.0, 2.0, size=k)
    world, e, distances = np.empty((k, 3)), np.empty(3 * k), np.empty(k)
    curve_residuals(d.xpos, d.xmat, bodies, local, targets, sqrt_w, world, e, distances)
    rot = d.xmat[bodies].reshape(-1, 3, 3)
    want = d.xpos[bodies] + np.einsum("kij,kj->ki", rot, local)
    np.testing.assert_allclose(world, want, atol=1e-14)
    np.testing.assert_allclose(e, (sqrt_w[:, None] * (want - targets)).reshape(-1), atol=1e-14)
    np.testing.assert_allclose(distances, np.linalg.norm(want - targets, axis=1), atol=1e-14)


def test_warm_up_runs_every_kernel() -> None:
    from squidgets3d.solve import warm_up

    assert warm_up() >= 0.0
