"""Benchmark the constrained curve-fit solve on the axe chopper, against mink and scipy.

The same problem for every solver: the axe-handle curve (4 points: knob, both grips, head
centre), free dofs = both arms, the spine and the axe's free joint (the rest frozen), joint
limits, and the two grips as equality constraints. Three measurements:

* full solve: from the stance pose to targets = the curve moved rigidly by a random offset
  (about 8 cm, 10 degrees), to convergence;
* drag update: 90 frames of a rigid drag (2 mm and 0.3 degrees per frame), warm-started,
  at most 4 Gauss-Newton steps per frame (mink: 4 IK steps per frame);
* violations of every plausibility constraint of the scene at the end (ours is also run
  with all of the scene's default constraints: feet planted, axe clear, balance).

Peers: mink (`solve_ik` with daqp; FrameTask position tasks on the curve sites, a posture
task as the pull, ConfigurationLimit, EqualityConstraintTask + DofFreezingTask as hard
constraints) and an unconstrained scipy `least_squares` (no grips, no limits).

    python benchmarks/bench_solve.py [--trials 60] [--frames 90]
"""

from __future__ import annotations

import argparse
import time

import mink
import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

import scenes
from constraints import ConstraintSet
from squidgets3d.curves import SquidgetCurve
from squidgets3d.solve import DragSolver, build_curve_fit, solve_curve_fit

SITES = ("axe_knob_end", "axe_grip_low", "axe_grip_high", "axe_head_centre")
ATTRIBUTES = ("right_arm", "left_arm", "spine", "axe")
REG = 1e-4


def axe_curve(scene: scenes.Scene) -> SquidgetCurve:
    m = scene.model
    ids = [scene.id("site", s) for s in SITES]
    return SquidgetCurve(
        "axe_handle", "rig", m.site_bodyid[ids], m.site_pos[ids], scene.dofs(ATTRIBUTES), ATTRIBUTES
    )


class Violations:
    """Every default constraint of the scene, bound at the start pose, measured at q."""

    def __init__(self, scene: scenes.Scene, curve: SquidgetCurve) -> None:
        self.bound = build_curve_fit(scene, curve, np.zeros((len(curve), 3))).bound

    def __call__(self, q: np.ndarray) -> dict[str, float]:
        self.bound.update(q)
        return self.bound.violations()


class MinkSolver:
    def __init__(self, scene: scenes.Scene, active: np.ndarray) -> None:
        self.model = scene.model
        self.cfg = mink.Configuration(self.model)
        self.tasks = [
            mink.FrameTask(s, "site", position_cost=1.0, orientation_cost=0.0) for s in SITES
        ]
        self.posture = mink.PostureTask(self.model, cost=np.sqrt(REG))
        self.limits = [mink.ConfigurationLimit(self.model)]
        frozen = sorted(set(range(self.model.nv)) - set(active.tolist()))
        self.constraints = [
            mink.EqualityConstraintTask(
                self.model, cost=1.0, equalities=["grip_left", "grip_right"]
            ),
            mink.DofFreezingTask(self.model, dof_indices=frozen),
        ]

    def start(self, q0: np.ndarray) -> None:
        self.cfg.update(q0)
        self.posture.set_target(q0)

    def set_targets(self, targets: np.ndarray) -> None:
        for task, p in zip(self.tasks, targets, strict=True):
            task.set_target(mink.SE3.from_translation(p))

    def step(self) -> None:
        vel = mink.solve_ik(
            self.cfg,
            [*self.tasks, self.posture],
            1.0,
            "daqp",
            damping=1e-6,
            limits=self.limits,
            constraints=self.constraints,
        )
        self.cfg.integrate_inplace(vel, 1.0)

    def error(self, curve: SquidgetCurve, targets: np.ndarray) -> float:
        return float(np.max(np.linalg.norm(curve.world_points(self.cfg.data) - targets, axis=1)))


def scipy_solve(scene, curve, targets, q0, active):
    from constraints import workspace_for

    ws = workspace_for(scene.model)

    def pose(x):
        dq = np.zeros(scene.model.nv)
        dq[active] = x
        return ws.integrate(q0, dq)

    def residual(x):
        ws.update(pose(x))
        return np.concatenate([(curve.world_points(ws.data) - targets).ravel(), np.sqrt(REG) * x])

    sol = least_squares(residual, np.zeros(active.size), method="lm", xtol=1e-10, ftol=1e-10)
    return pose(sol.x)


def pct(values: list[float]) -> str:
    a = np.array(values) * 1e3
    return f"{np.percentile(a, 50):7.3f} {np.percentile(a, 95):7.3f} {np.percentile(a, 99):7.3f}"


def worst(rows: list[dict[str, float]], key: str) -> float:
    return max(r[key] for r in rows)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=60)
    ap.add_argument("--frames", type=int, default=90)
    args = ap.parse_args()
    scene = scenes.load("axe_chopper")
    scene.reset("stance")
    q0 = scene.qpos
    curve = axe_curve(scene)
    start_points = curve.world_points(scene.data).copy()
    centre = start_points.mean(axis=0)
    rng = np.random.default_rng(0)
    target_sets = []
    for _ in range(args.trials):
        rot = Rotation.from_rotvec(rng.normal(scale=np.radians(6), size=3)).as_matrix()
        target_sets.append(
            (start_points - centre) @ rot.T + centre + rng.normal(scale=0.05, size=3)
        )
    limits_and_grips = ConstraintSet.from_scene(scene)
    for name in ("planted_feet", "axe_clear", "balance"):
        limits_and_grips.disable(name)
    violations = Violations(scene, curve)
    active = build_curve_fit(scene, curve, start_points, constraints=limits_and_grips).dofs
    mk = MinkSolver(scene, active)

    results = {}
    for label, cs in (
        ("ours (limits+grips)", limits_and_grips),
        ("ours (all defaults)", "default"),
    ):
        solve_curve_fit(scene, curve, target_sets[0], constraints=cs, q0=q0)  # warm caches
        times, fits, viols, conv = [], [], [], 0
        for t in target_sets:
            t0 = time.perf_counter()
            r = solve_curve_fit(scene, curve, t, constraints=cs, q0=q0)
            times.append(time.perf_counter() - t0)
            fits.append(r.fit_error.max)
            viols.append(violations(r.q))
            conv += r.converged
        results[label] = (times, fits, viols, conv)

    times, fits, viols, conv = [], [], [], 0
    for t in target_sets:
        t0 = time.perf_counter()
        mk.start(q0)
        mk.set_targets(t)
        err_prev = np.inf
        for _ in range(100):
            mk.step()
            err = mk.error(curve, t)
            if err < 1e-4 or err_prev - err < 1e-7:
                break
            err_prev = err
        times.append(time.perf_counter() - t0)
        fits.append(err)
        viols.append(violations(mk.cfg.q.copy()))
        conv += err < 1e-3
    results["mink 1.3 (limits+grips)"] = (times, fits, viols, conv)

    times, fits, viols, conv = [], [], [], 0
    for t in target_sets:
        t0 = time.perf_counter()
        q = scipy_solve(scene, curve, t, q0, active)
        times.append(time.perf_counter() - t0)
        ws_points = violations.bound.workspace
        fits.append(float(np.max(np.linalg.norm(curve.world_points(ws_points.data) - t, axis=1))))
        viols.append(violations(q))
        conv += fits[-1] < 1e-3
    results["scipy least_squares (none)"] = (times, fits, viols, conv)

    print(f"full solve, {args.trials} random rigid moves of the axe-handle curve from stance")
    print(
        f"{'solver':<28} {'p50 ms':>7} {'p95 ms':>7} {'p99 ms':>7} {'conv':>5} {'fit p95 mm':>10} "
        f"{'grips mm':>9} {'limits rad':>10} {'feet mm':>8} {'pen mm':>7} {'balance mm':>10}"
    )
    for label, (times, fits, viols, conv) in results.items():
        print(
            f"{label:<28} {pct(times)} {conv:>3}/{len(times):<2} "
            f"{np.percentile(fits, 95) * 1e3:10.3f} "
            f"{worst(viols, 'grips') * 1e3:9.4f} {worst(viols, 'joint_limits'):10.2e} "
            f"{worst(viols, 'planted_feet') * 1e3:8.4f} {worst(viols, 'axe_clear') * 1e3:7.3f} "
            f"{worst(viols, 'balance') * 1e3:10.3f}"
        )

    # drag
    print(f"\ndrag update, {args.frames} frames (2 mm + 0.3 deg per frame), warm start")
    rows = []
    for label, cs in (
        ("ours (limits+grips)", limits_and_grips),
        ("ours (all defaults)", "default"),
    ):
        drag = DragSolver(scene, curve, constraints=cs, q0=q0)
        times, fits, viols = [], [], []
        for f in range(1, args.frames + 1):
            rot = Rotation.from_rotvec([0.0, 0.0, np.radians(0.3) * f]).as_matrix()
            t0 = time.perf_counter()
            r = drag.update_rigid(rot, [0.0, 0.002 * f, 0.001 * f])
            times.append(time.perf_counter() - t0)
            fits.append(r.fit_error.max)
            viols.append(violations(r.q))
        rows.append((label, times, fits, viols))
    mk.start(q0)
    times, fits, viols = [], [], []
    for f in range(1, args.frames + 1):
        rot = Rotation.from_rotvec([0.0, 0.0, np.radians(0.3) * f]).as_matrix()
        t = (start_points - centre) @ rot.T + centre + [0.0, 0.002 * f, 0.001 * f]
        t0 = time.perf_counter()
        mk.set_targets(t)
        for _ in range(4):
            mk.step()
            if mk.error(curve, t) < 1e-4:
                break
        times.append(time.perf_counter() - t0)
        fits.append(mk.error(curve, t))
        viols.append(violations(mk.cfg.q.copy()))
    rows.append(("mink 1.3 (limits+grips)", times, fits, viols))
    print(
        f"{'solver':<28} {'p50 ms':>7} {'p95 ms':>7} {'p99 ms':>7} {'fit p95 mm':>10} "
        f"{'grips mm':>9} {'limits rad':>10}"
    )
    for label, times, fits, viols in rows:
        print(
            f"{label:<28} {pct(times)} {np.percentile(fits, 95) * 1e3:10.3f} "
            f"{worst(viols, 'grips') * 1e3:9.4f} {worst(viols, 'joint_limits'):10.2e}"
        )


if __name__ == "__main__":
    main()
