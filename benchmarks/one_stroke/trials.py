"""One-stroke edit trials on real characters: what a person meant, and the stroke they drew.

A trial starts at a scene pose, picks the curve a person means (any selectable curve the
viewer sees, rig or abstraction), moves that curve's attribute group by a random admissible
change and draws the moved curve as a mid-air stroke:

1. joint values of the group are perturbed within their ranges (free joints: a translation
   and a small turn);
2. the perturbed pose is projected onto the scene's plausibility constraints bound at the
   start pose (grips closed, planted feet where they were, clearance, balance): the nearest
   feasible pose over the same dofs, so the target is feasible by construction and is not
   a solve of the curve-fit problem the editor runs;
3. the move is the RMS displacement of the curve's points; trials are drawn until the move
   falls in the requested band;
4. the stroke follows the moved curve (a quarter of the strokes only a contiguous 40-70 %
   of it) with the participants' real noise (CHI 2017 mid-air strokes: tremor, wobble
   larger in depth, a depth offset, size error, hooks, uneven sampling, duplicate samples)
   plus ends cut short or overshooting, from the eye.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import mujoco
import numpy as np
from matching_trials.noise import NoiseModel, draw_stroke

from constraints import ConstraintSet
from scenes import Scene
from squidgets3d import solve_curve_fit
from squidgets3d.curves import SquidgetCurve
from squidgets3d.polyline import arc_length_params, points_at_arc_length, polyline_length

SIZE_BANDS: dict[str, tuple[float, float]] = {"4-10 cm": (0.04, 0.10), "10-25 cm": (0.10, 0.25)}
# Share of strokes drawn over only part of the curve meant (the rest cut short or overshot
# at the ends); a selection that assumed whole-curve strokes would pay for it here.
PARTIAL_SHARE = 0.25
FEASIBLE_TOL = 1e-3  # [m | rad] a projected target violating a constraint by more is dropped


@dataclass(frozen=True, eq=False)
class EditTrial:
    """One trial: from `q_start`, the person means `intended` moved to where it is at
    `q_target`, and draws `stroke` (n, 3) [m] from `eye` (3,) [m]."""

    scene: str
    seed: int
    band: str
    intended: str
    group: frozenset[int]  # the intended curve's attribute set (dof indices)
    q_start: np.ndarray
    q_target: np.ndarray
    target_points: np.ndarray  # (k, 3) [m] the intended curve at q_target
    move: float  # [m] RMS displacement of the intended curve's points
    eye: np.ndarray
    stroke: np.ndarray
    path: np.ndarray  # (m, 3) [m] what the stroke traces (the moved curve, cut or in part)
    draw_state: dict  # the random generator's state the stroke was drawn from (`redrawn`)
    partial: bool = False  # drawn over only part of the curve


def world_points(scene: Scene, qpos: np.ndarray, curve: SquidgetCurve) -> np.ndarray:
    """(k, 3) [m] the curve at pose `qpos`, on a scratch MjData (the scene is untouched)."""
    data = mujoco.MjData(scene.model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(scene.model, data)
    return curve.world_points(data)


def _perturbed(
    scene: Scene, q: np.ndarray, dofs: np.ndarray, scale: float, rng: np.random.Generator
) -> np.ndarray:
    """q with the joints owning `dofs` moved randomly: hinges and slides by up to `scale`
    of their range (clipped to it), free and ball joints by a small turn (and free joints by
    up to `scale` x 0.5 m)."""
    m = scene.model
    dq = np.zeros(m.nv)
    for j in sorted({int(m.dof_jntid[d]) for d in dofs}):
        adr = int(m.jnt_dofadr[j])
        kind = int(m.jnt_type[j])
        if kind in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
            lo, hi = m.jnt_range[j] if m.jnt_limited[j] else (-math.pi, math.pi)
            dq[adr] = rng.uniform(-1.0, 1.0) * scale * (hi - lo)
        elif kind == mujoco.mjtJoint.mjJNT_BALL:
            dq[adr : adr + 3] = rng.normal(0.0, scale * 0.8, 3)
        else:  # free: translation then rotation
            dq[adr : adr + 3] = rng.normal(0.0, scale * 0.5, 3)
            dq[adr + 3 : adr + 6] = rng.normal(0.0, scale * 0.8, 3)
    out = q.copy()
    mujoco.mj_integratePos(m, out, dq, 1.0)
    for j in range(m.njnt):
        if m.jnt_limited[j] and m.jnt_type[j] in (
            mujoco.mjtJoint.mjJNT_HINGE,
            mujoco.mjtJoint.mjJNT_SLIDE,
        ):
            a = int(m.jnt_qposadr[j])
            out[a] = np.clip(out[a], *m.jnt_range[j])
    return out


def _moved_bodies_probe(
    scene: Scene, q_start: np.ndarray, q_wish: np.ndarray, curve: SquidgetCurve
) -> tuple[SquidgetCurve, np.ndarray]:
    """A probe curve over every body the wish moves (its origin and points 10 cm along its
    axes, so orientation counts too), with its points at the wished pose as targets."""
    m = scene.model
    a, b = mujoco.MjData(m), mujoco.MjData(m)
    a.qpos[:], b.qpos[:] = q_start, q_wish
    mujoco.mj_kinematics(m, a)
    mujoco.mj_kinematics(m, b)
    moved = [
        i
        for i in range(1, m.nbody)
        if np.abs(a.xpos[i] - b.xpos[i]).max() > 1e-9 or np.abs(a.xmat[i] - b.xmat[i]).max() > 1e-9
    ]
    offsets = np.vstack([np.zeros(3), 0.1 * np.eye(3)])
    probe = SquidgetCurve(
        name="probe",
        kind="rig",
        bodies=np.repeat(moved, 4),
        local_points=np.tile(offsets, (len(moved), 1)),
        dofs=curve.dofs,
        joint_names=(),
    )
    return probe, probe.world_points(b)


def project(
    scene: Scene, q_start: np.ndarray, q_wish: np.ndarray, curve: SquidgetCurve
) -> np.ndarray | None:
    """A feasible pose near `q_wish` over the curve's dofs, with the scene's enabled default
    constraints bound at `q_start` (grips, planted feet where they were, clearance,
    balance); None when the result still violates one by more than FEASIBLE_TOL.

    Every body the wish moves is pulled to where the wish puts it (origin and axes), not
    the intended curve's points: a different problem from the edit the benchmark scores."""
    probe, wished = _moved_bodies_probe(scene, q_start, q_wish, curve)
    if len(probe) == 0:
        return None
    bound = ConstraintSet.from_scene(scene).build(scene, q_start)
    result = solve_curve_fit(
        scene, probe, wished, constraints=bound, q0=q_start, max_iters=80, tol=1e-4
    )
    bound.update(result.q)
    worst = max(bound.violations().values(), default=0.0)
    return np.array(result.q) if worst <= FEASIBLE_TOL else None


def _trimmed(path: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The path with each end cut short (up to 12 % of its length) or overshot (up to 6 %)
    along its end tangent, as people start and stop a traced stroke."""
    s = arc_length_params(path)
    length = float(s[-1])
    cut0, cut1 = (float(rng.uniform(-0.06, 0.12)) * length for _ in range(2))
    lo, hi = max(cut0, 0.0), length - max(cut1, 0.0)
    keep = (s > lo) & (s < hi)
    ends = points_at_arc_length(path, np.array([lo, hi]), params=s)
    inner = np.vstack([ends[:1], path[keep], ends[1:]])
    if cut0 < 0:
        t = inner[0] - inner[1]
        inner = np.vstack([inner[0] + t / max(np.linalg.norm(t), 1e-12) * -cut0, inner])
    if cut1 < 0:
        t = inner[-1] - inner[-2]
        inner = np.vstack([inner, inner[-1] + t / max(np.linalg.norm(t), 1e-12) * -cut1])
    return inner


def _part(path: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A contiguous 40-70 % of the path by arc length: a stroke over part of a curve."""
    s = arc_length_params(path)
    share = rng.uniform(0.4, 0.7)
    lo = rng.uniform(0.0, 1.0 - share) * s[-1]
    at = np.linspace(lo, lo + share * s[-1], max(8, int(path.shape[0] * share) + 2))
    return points_at_arc_length(path, at, params=s)


def plausible_eye(scene: Scene, centre: np.ndarray, base_eye: np.ndarray, rng) -> np.ndarray:
    """An eye a standing person could have: around the scene's default eye, turned up to
    25 degrees about the vertical through `centre`, 0.8-1.2 times as far, at 1.5-1.8 m."""
    v = base_eye - centre
    turn = np.radians(rng.uniform(-25.0, 25.0))
    c, s = math.cos(turn), math.sin(turn)
    v = np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]]) * rng.uniform(0.8, 1.2)
    eye = centre + v
    eye[2] = rng.uniform(1.5, 1.8)
    return eye


def make_trial(
    scene: Scene,
    name: str,
    q_start: np.ndarray,
    curves: list[SquidgetCurve],
    eye: np.ndarray,
    band: str,
    noise: NoiseModel,
    seed: int,
    *,
    attempts: int = 40,
) -> EditTrial | None:
    """A trial in move band `band`, or None if none was found in `attempts` draws."""
    rng = np.random.default_rng(seed)
    lo, hi = SIZE_BANDS[band]
    movable = [c for c in curves if c.kind != "bookmark" and c.dofs.size and len(c) >= 3]
    for _ in range(attempts):
        curve = movable[int(rng.integers(len(movable)))]
        start = world_points(scene, q_start, curve)
        if polyline_length(start) < 0.05:  # too small to trace in mid-air
            continue
        scale = rng.uniform(0.05, 0.35)
        wish = _perturbed(scene, q_start, curve.dofs, scale, rng)
        q_target = project(scene, q_start, wish, curve)
        if q_target is None:
            continue
        target = world_points(scene, q_target, curve)
        move = float(np.sqrt(np.mean(np.sum((target - start) ** 2, axis=1))))
        if not lo <= move < hi:
            continue
        partial = bool(rng.random() < PARTIAL_SHARE)  # over part of the curve only
        path = _part(target, rng) if partial else _trimmed(target, rng)
        draw_state = rng.bit_generator.state
        stroke = draw_stroke(noise, path, path.mean(axis=0) - eye, rng)
        return EditTrial(
            scene=name,
            seed=seed,
            band=band,
            intended=curve.name,
            group=frozenset(int(d) for d in curve.dofs),
            q_start=q_start.copy(),
            q_target=q_target,
            target_points=target,
            move=move,
            eye=eye,
            stroke=stroke,
            path=path,
            draw_state=draw_state,
            partial=partial,
        )
    return None


def redrawn(trial: EditTrial, noise: NoiseModel) -> EditTrial:
    """The trial with its path drawn again with `noise`, from the same random draws: a
    model with an error set to zero leaves the rest of the stroke as it was."""
    rng = np.random.default_rng()
    rng.bit_generator.state = trial.draw_state
    stroke = draw_stroke(noise, trial.path, trial.path.mean(axis=0) - trial.eye, rng)
    return dataclasses.replace(trial, stroke=stroke)
