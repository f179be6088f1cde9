"""Benchmark of squidget curves on the axe scene: abstraction curves for a new eye, and the
world shape of every curve after a pose change.

Peers in the same run: visibility by open3d's RaycastingScene (BVH rebuilt per pose) against
MuJoCo's mj_multiRay (the default); world points of all curves by `CurveSet` (one batched
pass) against one `SquidgetCurve.world_points` call per curve and against a brute-force
Python loop over points (MuJoCo's `mju_rotVecQuat` per point).
Budgets (docs/ARCHITECTURE.md): new eye p95 <= 11 ms; all world points p95 <= 0.2 ms.

    python3 benchmarks/bench_curves.py [--trials 200]
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable

import mujoco
import numpy as np

import scenes
from squidgets3d.curves import CurveSet, SquidgetCurve, abstraction_curves, rig_curves


def percentiles(ns: list[int], unit: str = "ms") -> str:
    scale = {"ms": 1e6, "us": 1e3}[unit]
    p50, p95, p99 = np.percentile(np.array(ns) / scale, [50, 95, 99])
    return f"p50 {p50:8.3f} {unit}   p95 {p95:8.3f} {unit}   p99 {p99:8.3f} {unit}"


def head_positions(count: int, seed: int = 0) -> np.ndarray:
    """Eyes of a person walking around the character: 1.5-3.5 m away, 1.2-1.9 m high."""
    rng = np.random.default_rng(seed)
    angle = rng.uniform(-math.pi, math.pi, count)
    radius = rng.uniform(1.5, 3.5, count)
    centre = np.array([0.3, 0.0, 0.0])
    return centre + np.column_stack(
        [radius * np.cos(angle), radius * np.sin(angle), rng.uniform(1.2, 1.9, count)]
    )


def random_poses(scene: scenes.Scene, count: int, seed: int = 1) -> list[np.ndarray]:
    """Keyframe poses with every hinge moved by up to 0.2 rad (kept in range)."""
    rng = np.random.default_rng(seed)
    keys = [scene.keyframe_qpos(k) for k in scene.keyframe_names]
    out = []
    for i in range(count):
        q = keys[i % len(keys)].copy()
        for j in scene.joints:
            if j.type == "hinge":
                lo, hi = j.range if j.range else (-math.pi, math.pi)
                q[j.qpos.start] = np.clip(q[j.qpos.start] + rng.uniform(-0.2, 0.2), lo, hi)
        out.append(q)
    return out


def brute_force_world_points(curves: list[SquidgetCurve], data: mujoco.MjData) -> list[np.ndarray]:
    out = []
    rotated = np.empty(3)
    for c in curves:
        pts = np.empty((len(c), 3))
        for i in range(len(c)):
            b = int(c.bodies[i])
            mujoco.mju_rotVecQuat(rotated, c.local_points[i], data.xquat[b])
            pts[i] = data.xpos[b] + rotated
        out.append(pts)
    return out


def timed(fn: Callable[[], object]) -> int:
    start = time.perf_counter_ns()
    fn()
    return time.perf_counter_ns() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=200)
    args = parser.parse_args()
    scene = scenes.load("axe_chopper")
    eyes = head_positions(args.trials)
    poses = random_poses(scene, args.trials)

    print(f"axe_chopper: {scene.summary()}")
    first = timed(lambda: abstraction_curves(scene, eyes[0]))
    first_o3d = timed(lambda: abstraction_curves(scene, eyes[0], ray_caster="open3d"))
    print(
        f"first call (tessellation, cached per scene): mujoco {first / 1e6:.1f} ms, "
        f"open3d {first_o3d / 1e6:.1f} ms"
    )

    print("\nabstraction curves for a new eye (pose changes every 4 eyes), budget p95 <= 11 ms")
    results: dict[str, list[int]] = {"mujoco": [], "open3d": []}
    counts = []
    for i, eye in enumerate(eyes):
        if i % 4 == 0:
            scene.set_qpos(poses[i])
        for caster in ("mujoco", "open3d") if i % 2 == 0 else ("open3d", "mujoco"):

            def run(c: str = caster, e: np.ndarray = eye) -> None:
                counts.append(len(abstraction_curves(scene, e, ray_caster=c)))  # type: ignore[arg-type]

            ns = timed(run)
            results[caster].append(ns)
    print(
        f"  curves per eye: median {int(np.median(counts))}, min {min(counts)}, max {max(counts)}"
    )
    for caster, ns in results.items():
        print(f"  {caster + ' rays':12s} {percentiles(ns)}")

    print("\nworld points of every curve after a pose change, budget p95 <= 0.2 ms")
    scene.reset()
    curves = [*abstraction_curves(scene, eyes[0]), *rig_curves(scene)]
    every = CurveSet(curves)
    print(f"  {len(curves)} curves, {len(every.bodies)} points")
    set_ns, loop_ns, brute_ns, fk_ns = [], [], [], []
    model, data = scene.model, scene.data
    for q in poses:
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        set_ns.append(timed(lambda: every.world_points_each(data)))
        loop_ns.append(timed(lambda: [c.world_points(data) for c in curves]))
        brute_ns.append(timed(lambda: brute_force_world_points(curves, data)))
        data.qpos[:] = q
        fk_ns.append(
            timed(lambda: (mujoco.mj_kinematics(model, data), every.world_points_each(data)))
        )
    print(f"  {'CurveSet':24s} {percentiles(set_ns)}")
    print(f"  {'per-curve world_points':24s} {percentiles(loop_ns)}")
    print(f"  {'brute-force point loop':24s} {percentiles(brute_ns)}")
    print(f"  {'mj_kinematics + CurveSet':24s} {percentiles(fk_ns)}")
    scene.reset()


if __name__ == "__main__":
    main()
