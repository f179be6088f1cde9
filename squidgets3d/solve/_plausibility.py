"""`plausibility(scene, q)`: how physically plausible a pose is, as numbers and a hold test.

Reads the scene's declared constraints to know its feet (planted contacts), its grips
(MJCF equalities) and its balance margin. Reports grip drift, foot penetration and slip,
joint-limit margins, the balance margin, the static wrench the root would need beyond
what the feet can push (`mj_inverse` for the forces the pose needs, then the best contact
and grip forces by bounded least squares over friction pyramids), and a short
simulated hold with the model's position actuators holding the pose.
"""

from __future__ import annotations

import copy
import json
import weakref
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

import mujoco
import numpy as np
import numpy.typing as npt
from scipy.optimize import lsq_linear

from constraints import (
    MjcfEquality,
    PlantedContact,
    contact_points,
    equality_bodies,
    plane_geom,
    polygon_margin,
    support_halfplanes,
    workspace_for,
)
from scenes import Scene
from squidgets3d.errors import InputError

FALL_DROP = 0.15  # [m] a pelvis drop beyond this during the hold counts as a fall
# Grip forces (per equality row) are bounded by this many body weights: two grips on one
# rigid handle have nearly internal rows, and unbounded forces of 1e6 N along them leak
# enough (their rows are consistent only to the grips' 1e-6 residual) to "hold up" a
# character whose centre of mass is outside its feet.
GRIP_FORCE_LIMIT = 2.0
_NO_CONSTRAINTS: weakref.WeakKeyDictionary[mujoco.MjModel, mujoco.MjModel]
_NO_CONSTRAINTS = weakref.WeakKeyDictionary()
_HOLD_MODELS: weakref.WeakKeyDictionary[mujoco.MjModel, mujoco.MjModel]
_HOLD_MODELS = weakref.WeakKeyDictionary()


@dataclass(frozen=True)
class HoldResult:
    """A simulated hold: `seconds` of physics with the joint actuators holding the pose.

    pelvis_drop [m] (largest fall of the root body), foot_slip [m] (largest horizontal
    motion of a planted body), grip_drift [m] (largest equality position error), fell;
    peak_torque [N m] the largest actuator force (static feed-forward included);
    feedforward: whether the servos carried the pose's static joint torques as a bias.
    """

    seconds: float
    pelvis_drop: float
    foot_slip: float
    grip_drift: float
    fell: bool
    peak_torque: float = 0.0
    feedforward: bool = True


@dataclass(frozen=True)
class PlausibilityReport:
    """Plausibility of one pose. Lengths [m], angles [rad], forces [N], torques [N m]."""

    grip_drift: Mapping[str, float]
    grip_rotation: Mapping[str, float]
    foot_penetration: Mapping[str, float]
    foot_slip: Mapping[str, float]
    joint_limit_margin: float
    tightest_joint: str
    balance_margin: float
    root_force: float
    root_torque: float
    weight: float
    hold: HoldResult | None = None
    thresholds: Mapping[str, float] = field(
        default_factory=lambda: {"drift": 1e-3, "penetration": 1e-3, "slip": 1e-3, "force": 0.05}
    )

    @property
    def plausible(self) -> bool:
        t = self.thresholds
        return (
            max(self.grip_drift.values(), default=0.0) <= t["drift"]
            and max(self.foot_penetration.values(), default=0.0) <= t["penetration"]
            and max(self.foot_slip.values(), default=0.0) <= t["slip"]
            and self.joint_limit_margin >= 0.0
            and self.balance_margin >= 0.0
            and self.root_force <= t["force"] * self.weight
            and (self.hold is None or not self.hold.fell)
        )

    def to_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["plausible"] = self.plausible
        return out

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, sort_keys=True)

    def table(self) -> str:
        """A short fixed-width text table, one quantity per line."""
        rows: list[tuple[str, str]] = []
        for name, v in self.grip_drift.items():
            rows.append((f"grip drift {name}", f"{v * 1e3:.3f} mm"))
        for name, v in self.grip_rotation.items():
            rows.append((f"grip rotation {name}", f"{np.degrees(v):.3f} deg"))
        for name, v in self.foot_penetration.items():
            rows.append((f"penetration {name}", f"{v * 1e3:.3f} mm"))
        for name, v in self.foot_slip.items():
            rows.append((f"slip {name}", f"{v * 1e3:.3f} mm"))
        rows.append(
            (
                "joint-limit margin",
                f"{np.degrees(self.joint_limit_margin):.2f} deg ({self.tightest_joint})",
            )
        )
        rows.append(("balance margin", f"{self.balance_margin * 1e3:.1f} mm"))
        rows.append(("root force", f"{self.root_force:.1f} N of {self.weight:.0f} N weight"))
        rows.append(("root torque", f"{self.root_torque:.1f} N m"))
        if self.hold is not None:
            h = self.hold
            rows.append((f"hold {h.seconds:.1f} s: pelvis drop", f"{h.pelvis_drop * 1e3:.1f} mm"))
            rows.append(("hold: foot slip", f"{h.foot_slip * 1e3:.1f} mm"))
            rows.append(("hold: grip drift", f"{h.grip_drift * 1e3:.2f} mm"))
            rows.append(("hold: fell", "yes" if h.fell else "no"))
        rows.append(("plausible", "yes" if self.plausible else "no"))
        width = max(len(k) for k, _ in rows)
        return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)

    def __str__(self) -> str:
        return self.table()


def _no_constraint_model(model: mujoco.MjModel) -> mujoco.MjModel:
    m = _NO_CONSTRAINTS.get(model)
    if m is None:
        m = copy.copy(model)
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
        _NO_CONSTRAINTS[model] = m
    return m


def _specs(scene: Scene, kind: str) -> list[Mapping[str, Any]]:
    return [dict(c.params) for c in scene.definition.default_constraints if c.type == kind]


def _actuated_dofs(model: mujoco.MjModel) -> set[int]:
    out = set()
    for a in range(model.nu):
        if int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT):
            out.add(int(model.jnt_dofadr[model.actuator_trnid[a, 0]]))
    return out


def static_forces(
    scene: Scene, q: np.ndarray, feet: list[tuple[int, int]], grips: MjcfEquality | None
) -> np.ndarray:
    """Generalised forces (nv,) the pose still needs after the best contact and grip forces.

    `mj_inverse` (constraints off, qacc = 0) gives what holding q takes; bounded least
    squares over friction-pyramid edges at the feet's contact points (>= 0) and two-sided
    grip forces (at most GRIP_FORCE_LIMIT body weights) then supplies as much of it as
    possible on the unactuated dofs (the root and carried free bodies). What remains on the
    unactuated dofs is unsupported; what remains on the actuated dofs is the joint torque
    the muscles must give.
    """
    m = _no_constraint_model(scene.model)
    d = mujoco.MjData(m)
    d.qpos[:] = q
    mujoco.mj_forward(m, d)
    d.qacc[:] = 0.0
    mujoco.mj_inverse(m, d)
    tau: np.ndarray = d.qfrc_inverse.copy()
    unactuated = np.array(sorted(set(range(m.nv)) - _actuated_dofs(m)), dtype=int)
    columns = []
    jac = np.zeros((3, m.nv))
    for body, plane in feet:
        normal = d.geom_xmat[plane].reshape(3, 3)[:, 2]
        t1 = np.cross(normal, [1.0, 0.0, 0.0])
        if np.linalg.norm(t1) < 1e-6:
            t1 = np.cross(normal, [0.0, 1.0, 0.0])
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(normal, t1)
        mu = float(min(m.geom_friction[plane, 0], 1.0))
        _, world = contact_points(m, d, body, plane)
        for p in world:
            mujoco.mj_jac(m, d, jac, None, p, body)
            for edge in (normal + mu * t1, normal - mu * t1, normal + mu * t2, normal - mu * t2):
                columns.append(jac.T @ edge)
    n_contact = len(columns)
    if grips is not None:
        ws = workspace_for(scene.model)
        ws.update(q)
        columns.extend(grips.compute_jacobian(ws))
    if not columns:
        return tau
    b = np.array(columns).T
    weight = float(np.sum(m.body_mass)) * float(np.linalg.norm(m.opt.gravity))
    grip_limit = GRIP_FORCE_LIMIT * max(weight, 1.0)
    lower = np.full(b.shape[1], -grip_limit)
    lower[:n_contact] = 0.0
    upper = np.full(b.shape[1], grip_limit)
    upper[:n_contact] = np.inf
    x = lsq_linear(b[unactuated], tau[unactuated], bounds=(lower, upper), method="bvls").x
    residual: np.ndarray = tau - b @ x
    return residual


def _root_wrench(scene: Scene, residual: np.ndarray) -> tuple[float, float]:
    """Unsupported root (force [N], torque [N m]) from `static_forces`; zero for a
    character fixed to the world (no free root joint: the world carries it)."""
    root_dofs = _root_dofs(scene)
    if root_dofs is None:
        return 0.0, 0.0
    return float(np.linalg.norm(residual[root_dofs[:3]])), float(
        np.linalg.norm(residual[root_dofs[3:]])
    )


def _root_dofs(scene: Scene) -> np.ndarray | None:
    """The six dofs of the character's free root joint, or None if it has none."""
    m = scene.model
    j = int(m.body_jntadr[scene.character_root])
    if j < 0 or int(m.jnt_type[j]) != int(mujoco.mjtJoint.mjJNT_FREE):
        return None
    adr = int(m.jnt_dofadr[j])
    return np.arange(adr, adr + 6)


def _hold_model(model: mujoco.MjModel) -> mujoco.MjModel:
    """The scene's model with control ranges lifted (the feed-forward shifts the servo
    targets by tau / kp, which may pass a joint's range); force ranges stay."""
    m = _HOLD_MODELS.get(model)
    if m is None:
        m = copy.copy(model)
        m.actuator_ctrllimited[:] = 0
        _HOLD_MODELS[model] = m
    return m


def servo_controls(
    m: mujoco.MjModel, q: np.ndarray, tau: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """Controls (nu,) that make each joint actuator give `tau` (nv,) [N m] at rest at q.

    Affine actuators (position servos, motors): force = gain ctrl + b0 + b1 length at zero
    velocity, solved for ctrl. The static torque is clipped to the actuator's force range:
    a pose that needs more than the muscles have is not held. Without `tau` the position
    servos simply target q. Returns (ctrl, clipped torque per actuator [N m]).
    """
    ctrl = np.zeros(m.nu)
    force = np.zeros(m.nu)
    joint = int(mujoco.mjtTrn.mjTRN_JOINT)
    per_dof: dict[int, int] = {}
    for a in range(m.nu):
        if int(m.actuator_trntype[a]) == joint:
            dof = int(m.jnt_dofadr[m.actuator_trnid[a, 0]])
            per_dof[dof] = per_dof.get(dof, 0) + 1
    for a in range(m.nu):
        if int(m.actuator_trntype[a]) != joint:
            continue
        jnt = int(m.actuator_trnid[a, 0])
        dof, adr = int(m.jnt_dofadr[jnt]), int(m.jnt_qposadr[jnt])
        gear = float(m.actuator_gear[a, 0])
        gain, bias = float(m.actuator_gainprm[a, 0]), m.actuator_biasprm[a]
        if tau is None or gain == 0.0 or gear == 0.0:
            ctrl[a] = q[adr]
            continue
        f = float(tau[dof]) / gear / per_dof[dof]
        if m.actuator_forcelimited[a]:
            f = float(np.clip(f, *m.actuator_forcerange[a]))
        force[a] = f * gear
        length = gear * float(q[adr])
        ctrl[a] = (f - float(bias[0]) - float(bias[1]) * length) / gain
    return ctrl, force


def _hold(
    scene: Scene,
    q: np.ndarray,
    seconds: float,
    feet: list[tuple[int, int]],
    grips: list[int],
    tau: np.ndarray | None,
) -> HoldResult:
    m = _hold_model(scene.model) if tau is not None else scene.model
    d = mujoco.MjData(m)
    d.qpos[:] = q
    ctrl, static = servo_controls(m, q, tau)
    if tau is None:
        lo, hi = m.actuator_ctrlrange[:, 0], m.actuator_ctrlrange[:, 1]
        ctrl = np.where(m.actuator_ctrllimited.astype(bool), np.clip(ctrl, lo, hi), ctrl)
    d.ctrl[:] = ctrl
    mujoco.mj_forward(m, d)
    root = scene.character_root
    z0 = float(d.xpos[root, 2])
    feet0 = {b: d.xpos[b, :2].copy() for b, _ in feet}
    drop = slip = drift = 0.0
    peak = float(np.max(np.abs(static))) if static.size else 0.0
    steps = max(1, round(seconds / m.opt.timestep))
    for i in range(steps):
        mujoco.mj_step(m, d)
        if not np.all(np.isfinite(d.qpos)):
            return HoldResult(seconds, float("inf"), float("inf"), float("inf"), True, peak)
        if i % 10 == 0 or i == steps - 1:
            drop = max(drop, z0 - float(d.xpos[root, 2]))
            for b, p0 in feet0.items():
                slip = max(slip, float(np.linalg.norm(d.xpos[b, :2] - p0)))
            eq_rows = d.efc_type == int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)
            mine = eq_rows & np.isin(d.efc_id, grips)
            if np.any(mine):
                drift = max(drift, float(np.max(np.abs(d.efc_pos[mine]))))
            if m.nu:
                peak = max(peak, float(np.max(np.abs(d.actuator_force))))
    return HoldResult(seconds, drop, slip, drift, drop > FALL_DROP, peak, tau is not None)


def plausibility(
    scene: Scene,
    q: npt.ArrayLike | None = None,
    *,
    reference: npt.ArrayLike | None = None,
    hold_seconds: float = 2.0,
    feedforward: bool = True,
) -> PlausibilityReport:
    """Plausibility of pose q (nq,) (default: the scene's pose). Foot slip is measured from
    `reference` (default: q itself, i.e. none). `hold_seconds=0` skips the hold.

    The hold simulates `hold_seconds` with every joint actuator holding q: position servos
    on q plus, with `feedforward` (the default), the pose's static joint torques (what
    `static_forces` leaves on the actuated dofs once the feet and grips carry what they
    can) as a bias, clipped to each actuator's force range. Without it the servos must
    deflect by tau / kp to make those torques, and the sagging pose tips over.
    """
    m = scene.model
    qq = scene.qpos if q is None else np.array(q, dtype=float)
    if qq.shape != (m.nq,) or not np.all(np.isfinite(qq)):
        raise InputError(f"q: expected finite ({m.nq},), got {qq.shape}")
    mujoco.mj_normalizeQuat(m, qq)
    ref = qq if reference is None else np.array(reference, dtype=float)
    if ref.shape != (m.nq,) or not np.all(np.isfinite(ref)):
        raise InputError(f"reference: expected finite ({m.nq},), got {ref.shape}")
    if not np.isfinite(hold_seconds) or hold_seconds < 0:
        raise InputError(f"hold_seconds: expected >= 0, got {hold_seconds!r}")
    ws = workspace_for(m)
    ws.update(qq)
    d = ws.data
    eq_names = [n for spec in _specs(scene, "equality") for n in spec["equalities"]]
    grips = MjcfEquality(m, "grips", eq_names) if eq_names else None
    grip_drift = grips.drifts(ws) if grips else {}
    grip_rotation: dict[str, float] = {}
    if grips is not None:
        weld = int(mujoco.mjtEq.mjEQ_WELD)
        for eq, name in zip(grips.eq_ids, grips.names, strict=True):
            if int(m.eq_type[eq]) == weld:
                rows = np.flatnonzero(
                    (d.efc_type == int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)) & (d.efc_id == eq)
                )
                v = float(np.linalg.norm(d.efc_pos[rows[3:6]]))
                grip_rotation[name] = 2.0 * float(np.arcsin(min(1.0, v)))
    feet: list[tuple[int, int]] = []
    penetration: dict[str, float] = {}
    slip: dict[str, float] = {}
    support = []
    fromto = np.zeros(6)
    for spec in _specs(scene, "planted_contact"):
        plane = plane_geom(m, spec["surface"], "plausibility")
        ref_data = mujoco.MjData(m)
        ref_data.qpos[:] = ref
        mujoco.mj_kinematics(m, ref_data)
        planted = PlantedContact(m, ref_data, "feet", spec["bodies"], spec["surface"])
        slip.update(planted.slips(d))
        for name, body in zip(planted.body_names, planted.body_ids, strict=True):
            feet.append((int(body), plane))
            deepest = 0.0
            for g in range(
                int(m.body_geomadr[body]), int(m.body_geomadr[body] + m.body_geomnum[body])
            ):
                dist = mujoco.mj_geomDistance(m, d, g, plane, 0.1, fromto)
                deepest = max(deepest, -dist)
            penetration[name] = deepest
            support.append(contact_points(m, d, int(body), plane)[1])
    pts = np.concatenate(support) if support else np.zeros((0, 3))
    a, b = support_halfplanes(pts[:, :2]) if pts.shape[0] else (np.zeros((0, 2)), np.zeros(0))
    mass = float(m.body_subtreemass[scene.character_root])
    com = d.subtree_com[scene.character_root].copy() * mass
    carried = []
    if grips is not None:
        char = set(np.flatnonzero(m.body_rootid == scene.character_root).tolist())
        carried = sorted(
            {x for e in grips.eq_ids for x in equality_bodies(m, int(e)) if x > 0} - char
        )
    for body in carried:
        com += m.body_mass[body] * d.xipos[body]
        mass += float(m.body_mass[body])
    balance = polygon_margin(a, b, (com / mass)[:2])
    margins = []
    for j in scene.joints:
        if j.range is not None:
            v = qq[j.qpos.start]
            margins.append((min(v - j.range[0], j.range[1] - v), j.name))
    limit_margin, tightest = min(margins) if margins else (float("inf"), "")
    residual = static_forces(scene, qq, feet, grips)
    force, torque = _root_wrench(scene, residual)
    weight = mass * float(np.linalg.norm(m.opt.gravity))
    hold = (
        _hold(
            scene,
            qq,
            hold_seconds,
            feet,
            list(grips.eq_ids) if grips else [],
            residual if feedforward else None,
        )
        if hold_seconds > 0
        else None
    )
    return PlausibilityReport(
        grip_drift=grip_drift,
        grip_rotation=grip_rotation,
        foot_penetration=penetration,
        foot_slip=slip,
        joint_limit_margin=float(limit_margin),
        tightest_joint=tightest,
        balance_margin=float(balance) if np.isfinite(balance) else -1.0,
        root_force=force,
        root_torque=torque,
        weight=weight,
        hold=hold,
    )
