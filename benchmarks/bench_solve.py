"""Benchmark the constrained curve-fit solve on the axe chopper, against mink and scipy.

The same problem for every solver: the axe-handle curve (4 points: knob, both grips, head
centre), free dofs = both arms, the spine and the axe's free joint (the rest frozen), joint
limits, and the two grips as equality constraints. Three measurements:

* full solve: from the stance pose to targets = the curve moved rigidly by a random offset
  (about 8 cm, 10 degrees), to convergence;
* drag update: 90 frames of a rigid drag (2 mm and 0.3 degrees per frame), warm-started,
  `DragSolver`'s default steps per frame (one Gauss-Newton step; mink: 4 IK steps per frame);
* violations of every plausibility constraint of the scene at the end (ours is also run
  with all of the scene's default constraints: feet planted, axe clear, balance).

Every trial (and every drag frame) is solved by all solvers back to back in a rotating
order, `--repeats` times, so the load of other processes on a shared machine hits them
alike; violations and fits are from the first round (the rounds are identical). Wall
time (`perf_counter`) and this thread's CPU time (`thread_time`, which excludes time the
process was preempted) are both reported.

Peers: mink (`solve_ik` with daqp; FrameTask position tasks on the curve sites, a posture
task as the pull, ConfigurationLimit, EqualityConstraintTask + DofFreezingTask as hard
constraints) and an unconstrained scipy `least_squares` (no grips, no limits).

    python benchmarks/bench_solve.py [--trials 60] [--frames 90] [--repeats 3]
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


def mink_full_solve(mk: MinkSolver, curve: SquidgetCurve, q0: np.ndarray, t: np.ndarray) -> float:
    """mink to convergence: the same stopping rule as ours (every point within 0.1 mm) or a
    stall (error improved by < 1e-7 m), at most 100 steps. Returns the worst point error."""
    mk.start(q0)
    mk.set_targets(t)
    err_prev = np.inf
    for _ in range(100):
        mk.step()
        err = mk.error(curve, t)
        if err < 1e-4 or err_prev - err < 1e-7:
            break
        err_prev = err
    return err


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=60)
    ap.add_argument("--frames", type=int, default=90)
    ap.add_argument("--repeats", type=int, default=3, help="interleaved rounds over the trials")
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
    ws_points = violations.bound.workspace

    def ours(cs):
        def run(t):
            r = solve_curve_fit(scene, curve, t, constraints=cs, q0=q0)
            return r.q, r.fit_error.max, r.converged

        return run

    def mink_run(t):
        err = mink_full_solve(mk, curve, q0, t)
        return mk.cfg.q.copy(), err, err < 1e-3

    def scipy_run(t):
        q = scipy_solve(scene, curve, t, q0, active)
        err = float(np.max(np.linalg.norm(curve.world_points(ws_points.data) - t, axis=1)))
        return q, err, err < 1e-3

    solvers = {
        "ours (limits+grips)": ours(limits_and_grips),
        "ours (all defaults)": ours("default"),
        "mink 1.3 (limits+grips)": mink_run,
        "scipy least_squares (none)": scipy_run,
    }
    for run in solvers.values():  # warm caches
        run(target_sets[0])
    results = {label: ([], [], [], 0) for label in solvers}
    cpu: dict[str, list[float]] = {label: [] for label in solvers}
    labels = list(solvers)
    # Interleaved: every trial is solved by every solver back to back (in a rotating
    # order), so load from other processes hits all of them alike.
    for rep in range(args.repeats):
        for i, t in enumerate(target_sets):
            shift = (i + rep) % len(labels)
            for label in labels[shift:] + labels[:shift]:
                t0, c0 = time.perf_counter(), time.thread_time()
                q, err, ok = solvers[label](t)
                elapsed, cpu_elapsed = time.perf_counter() - t0, time.thread_time() - c0
                times, fits, viols, conv = results[label]
                times.append(elapsed)
                cpu[label].append(cpu_elapsed)
                if rep == 0:
                    fits.append(err)
                    viols.append(violations(np.asarray(q)))
                    results[label] = (times, fits, viols, conv + bool(ok))

    print(
        f"full solve, {args.trials} random rigid moves of the axe-handle curve from stance "
        f"({args.repeats} interleaved rounds)"
    )
    print(
        f"{'solver':<28} {'p50 ms':>7} {'p95 ms':>7} {'p99 ms':>7} {'cpu p50':>7} {'cpu p95':>7} "
        f"{'cpu p99':>7} {'conv':>5} {'fit p95 mm':>10} "
        f"{'grips mm':>9} {'limits rad':>10} {'feet mm':>8} {'pen mm':>7} {'balance mm':>10}"
    )
    for label, (times, fits, viols, conv) in results.items():
        print(
            f"{label:<28} {pct(times)} {pct(cpu[label])} {conv:>3}/{len(fits):<2} "
            f"{np.percentile(fits, 95) * 1e3:10.3f} "
            f"{worst(viols, 'grips') * 1e3:9.4f} {worst(viols, 'joint_limits'):10.2e} "
            f"{worst(viols, 'planted_feet') * 1e3:8.4f} {worst(viols, 'axe_clear') * 1e3:7.3f} "
            f"{worst(viols, 'balance') * 1e3:10.3f}"
        )

    # drag: the three solvers advance frame by frame, interleaved
    print(
        f"\ndrag update, {args.frames} frames (2 mm + 0.3 deg per frame), warm start "
        f"({args.repeats} interleaved rounds)"
    )
    drag_labels = ["ours (limits+grips)", "ours (all defaults)", "mink 1.3 (limits+grips)"]
    drag_rows = {label: ([], [], []) for label in drag_labels}
    drag_cpu: dict[str, list[float]] = {label: [] for label in drag_labels}
    for rep in range(args.repeats):
        drags = {
            "ours (limits+grips)": DragSolver(scene, curve, constraints=limits_and_grips, q0=q0),
            "ours (all defaults)": DragSolver(scene, curve, constraints="default", q0=q0),
        }
        mk.start(q0)
        for f in range(1, args.frames + 1):
            rot = Rotation.from_rotvec([0.0, 0.0, np.radians(0.3) * f]).as_matrix()
            move = [0.0, 0.002 * f, 0.001 * f]
            t = (start_points - centre) @ rot.T + centre + move
            shift = (f + rep) % len(drag_labels)
            for label in drag_labels[shift:] + drag_labels[:shift]:
                times, fits, viols = drag_rows[label]
                t0, c0 = time.perf_counter(), time.thread_time()
                if label in drags:
                    r = drags[label].update_rigid(rot, move)
                else:
                    mk.set_targets(t)
                    for _ in range(4):
                        mk.step()
                        if mk.error(curve, t) < 1e-4:
                            break
                times.append(time.perf_counter() - t0)
                drag_cpu[label].append(time.thread_time() - c0)
                if label in drags:
                    q, err = r.q, r.fit_error.max
                else:
                    q, err = mk.cfg.q.copy(), mk.error(curve, t)
                if rep == 0:
                    fits.append(err)
                    viols.append(violations(np.asarray(q)))
    print(
        f"{'solver':<28} {'p50 ms':>7} {'p95 ms':>7} {'p99 ms':>7} {'cpu p50':>7} {'cpu p95':>7} "
        f"{'cpu p99':>7} {'fit p95 mm':>10} {'grips mm':>9} {'limits rad':>10}"
    )
    for label, (times, fits, viols) in drag_rows.items():
        print(
            f"{label:<28} {pct(times)} {pct(drag_cpu[label])} "
            f"{np.percentile(fits, 95) * 1e3:10.3f} "
            f"{worst(viols, 'grips') * 1e3:9.4f} {worst(viols, 'joint_limits'):10.2e}"
        )


if __name__ == "__main__":
    main()
