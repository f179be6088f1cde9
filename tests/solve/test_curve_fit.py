"""The issue's scenarios on the axe chopper: round trip, axe onto the log, locks, limits,
unreachable targets, input validation."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from _solve_curves import axe_curve, line_of_action

import scenes
from constraints import ConstraintSet, UnknownConstraintError
from squidgets3d.errors import InputError
from squidgets3d.solve import SolveResult, build_curve_fit, solve_curve_fit, solve_problem


@pytest.fixture(scope="module")
def scene() -> scenes.Scene:
    return scenes.load("axe_chopper")


def _within_limits(scene: scenes.Scene, q: np.ndarray) -> bool:
    for j in scene.joints:
        if j.range is not None and not j.range[0] <= q[j.qpos.start] <= j.range[1]:
            return False
    return True


def _assert_feasible(result: SolveResult) -> None:
    assert np.all(np.isfinite(result.q))
    assert result.feasible
    assert result.violations["grips"] <= 1e-4
    assert result.violations["planted_feet"] <= 1e-4
    assert result.violations["joint_limits"] == 0.0
    assert result.violations.get("axe_clear", 0.0) <= 1e-4
    assert result.violations.get("balance", 0.0) <= 1e-4


def test_round_trip_recovers_the_curve(scene: scenes.Scene) -> None:
    curve = axe_curve(scene)
    scene.reset("strike")
    targets = curve.world_points(scene.data).copy()
    scene.reset("stance")
    before = scene.qpos
    result = solve_curve_fit(scene, curve, targets)
    assert result.converged, result.status
    assert result.fit_error.max < 1e-3
    _assert_feasible(result)
    np.testing.assert_array_equal(scene.qpos, before)  # the scene's pose is not touched
    scene.set_qpos(result.q)
    assert np.max(np.linalg.norm(curve.world_points(scene.data) - targets, axis=1)) < 1e-3
    scene.reset("stance")


def test_round_trip_of_a_subset_of_points(scene: scenes.Scene) -> None:
    curve = axe_curve(scene)
    scene.reset("strike")
    targets = curve.world_points(scene.data)[[1, 3]].copy()
    scene.reset("stance")
    result = solve_curve_fit(scene, curve, targets, points=[1, 3], weights=[1.0, 2.0])
    assert result.converged
    assert result.fit_error.max < 1e-3


def test_axe_head_onto_the_log(scene: scenes.Scene) -> None:
    """From the raised axe, the head's curve point onto the log top: grips and feet hold,
    the axe does not go into the log, and the fit is within 1 cm."""
    curve = axe_curve(scene)
    scene.reset("strike")
    head_on_log = curve.world_points(scene.data)[3].copy()
    scene.reset("raise")
    result = solve_curve_fit(scene, curve, [head_on_log], points=[3])
    _assert_feasible(result)
    assert result.fit_error.max < 1e-2
    assert _distance(scene, result.q, "axe_head", "log") >= -1e-4
    # pushed into the middle of the log: stopped at its surface, still plausible
    pushed = solve_curve_fit(scene, curve, [[0.95, 0.0, 0.55]], points=[3])
    _assert_feasible(pushed)
    assert not pushed.converged
    assert pushed.fit_error.max > 0.05  # it could not get there through the log
    assert _distance(scene, pushed.q, "axe_head", "log") >= -1e-4
    assert _distance(scene, pushed.q, "axe_handle", "log") >= -1e-4


def _distance(scene: scenes.Scene, q: np.ndarray, geom1: str, geom2: str) -> float:
    """Signed distance [m] of two geoms at q, from MuJoCo directly (not the workspace)."""
    data = mujoco.MjData(scene.model)
    data.qpos[:] = q
    mujoco.mj_kinematics(scene.model, data)
    fromto = np.zeros(6)
    g1, g2 = scene.id("geom", geom1), scene.id("geom", geom2)
    return float(mujoco.mj_geomDistance(scene.model, data, g1, g2, 0.5, fromto))


def test_axis_locks_hold_exactly_while_the_rest_moves(scene: scenes.Scene) -> None:
    curve = axe_curve(scene)
    scene.reset("strike")
    targets = curve.world_points(scene.data).copy()
    scene.reset("stance")
    cs = ConstraintSet.from_scene(scene)
    cs.add("elbow_lock", "joint_lock", joints=["right_elbow", "lumbar_twist"])
    cs.add("chest_level", "rotation_lock", body="thorax", axes=["x", "y"])
    result = solve_curve_fit(scene, curve, targets, constraints=cs)
    q0 = scene.qpos
    for name in ("right_elbow", "lumbar_twist"):
        s = scene.joint(name).qpos
        assert result.q[s] == pytest.approx(q0[s], abs=1e-12)
    assert result.violations["chest_level"] < 1e-6
    moved = np.abs(result.q[7:42] - q0[7:42])
    assert np.count_nonzero(moved > 1e-3) >= 5  # the rest of the arms and spine did move
    _assert_feasible(result)


@pytest.mark.parametrize("seed", range(4))
def test_joint_limits_never_exceeded(scene: scenes.Scene, seed: int) -> None:
    rng = np.random.default_rng(seed)
    curve = axe_curve(scene)
    scene.reset("stance")
    targets = curve.world_points(scene.data) + rng.normal(scale=0.4, size=3)
    result = solve_curve_fit(scene, curve, targets, max_iters=20)
    assert _within_limits(scene, result.q)
    _assert_feasible(result)


def test_unreachable_target_gives_the_best_feasible_pose(scene: scenes.Scene) -> None:
    curve = axe_curve(scene)
    scene.reset("stance")
    start = curve.world_points(scene.data).copy()
    targets = start + np.array([3.0, 0.0, 0.0])
    result = solve_curve_fit(scene, curve, targets)
    assert not result.converged
    _assert_feasible(result)
    assert np.all(np.isfinite(result.q))
    # it got as close as it could: closer than where it started
    assert result.fit_error.max < np.max(np.linalg.norm(start - targets, axis=1))
    assert len(result.trace) == result.iterations


def test_unconstrained_solve_drops_the_axe(scene: scenes.Scene) -> None:
    """Without the grips the axe's free joint floats away from the hands."""
    curve = axe_curve(scene)
    scene.reset("strike")
    targets = curve.world_points(scene.data).copy()
    scene.reset("stance")
    free = solve_curve_fit(scene, curve, targets, constraints=None)
    assert free.fit_error.max < 1e-3
    problem = build_curve_fit(scene, curve, targets)
    problem.bound.update(free.q)
    assert problem.bound.violations()["grips"] > 1e-3


def test_constraint_names_select_a_subset(scene: scenes.Scene) -> None:
    curve = line_of_action(scene)
    scene.reset("stance")
    targets = curve.world_points(scene.data) + np.array([0.0, 0.1, 0.0])
    result = solve_curve_fit(scene, curve, targets, constraints=["joint_limits", "grips"])
    assert set(result.violations) == {"joint_limits", "grips"}
    with pytest.raises(UnknownConstraintError, match="known: joint_limits, grips"):
        solve_curve_fit(scene, curve, targets, constraints=["gripz"])


def test_dofs_include_what_the_grips_carry(scene: scenes.Scene) -> None:
    curve = line_of_action(scene)
    scene.reset("stance")
    problem = build_curve_fit(scene, curve, curve.world_points(scene.data))
    axe = scene.joint("axe_root").dofs
    assert set(range(axe.start, axe.stop)) <= set(problem.dofs.tolist())
    bare = build_curve_fit(scene, curve, curve.world_points(scene.data), constraints=None)
    assert not set(range(axe.start, axe.stop)) & set(bare.dofs.tolist())


def test_solve_problem_matches_solve_curve_fit(scene: scenes.Scene) -> None:
    curve = axe_curve(scene)
    scene.reset("stance")
    targets = curve.world_points(scene.data) + np.array([0.05, 0.0, 0.05])
    a = solve_curve_fit(scene, curve, targets)
    b = solve_problem(build_curve_fit(scene, curve, targets))
    np.testing.assert_allclose(a.q, b.q, atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"targets": np.zeros((3, 3))}, "targets: expected shape"),
        ({"targets": np.full((4, 3), np.nan)}, "targets: must be finite"),
        ({"points": [0, 9], "targets": np.zeros((2, 3))}, "points: indices"),
        ({"weights": [1.0, -1.0, 1.0, 1.0]}, "weights"),
        ({"regularization": -1.0}, "regularization"),
        ({"q0": np.zeros(3)}, "q0: expected shape"),
        ({"constraints": "everything"}, "constraints"),
    ],
)
def test_malformed_requests_raise_input_errors(
    scene: scenes.Scene, kwargs: dict, message: str
) -> None:
    curve = axe_curve(scene)
    args = {"targets": np.zeros((4, 3)), **kwargs}
    targets = args.pop("targets")
    with pytest.raises(InputError, match=message):
        solve_curve_fit(scene, curve, targets, **args)
