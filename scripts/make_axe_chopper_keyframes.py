"""Author the axe-chopping character's keyframes (stance, raise, strike) by optimisation.

Each keyframe is a small nonlinear least-squares problem over the whole configuration
(character root, every hinge, the axe's free joint): hard terms (grips, flat feet on the
ground, no penetration, joints inside their ranges as bounds) weigh 1000x the soft terms
(where the axe should be, a natural posture, the centre of mass over the feet). MuJoCo does
all the kinematics. The result is written to `scenes/axe_chopper/axe_chopper_keyframes.xml`,
which the scene includes, so the keyframes in the repository are reproducible:

    python scripts/make_axe_chopper_keyframes.py              # poses and controls
    python scripts/make_axe_chopper_keyframes.py --ctrl-only  # the controls of the poses there

Each key's `ctrl` holds its pose under plain MuJoCo physics: `squidgets3d.holding.
holding_controls` (gravity and the static load of the feet and grips compensated), so
`mj_step` from `mj_resetDataKeyframe` keeps every body within 2 cm for 2 s (tests/scenes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from squidgets3d.atomic_write import atomic_write_text

SCENE_DIR = Path(__file__).resolve().parents[1] / "scenes" / "axe_chopper"
XML = SCENE_DIR / "axe_chopper.xml"
OUT = SCENE_DIR / "axe_chopper_keyframes.xml"

HARD = 1000.0
AXE_FIRST_GUESS = (0.45, -0.1, 0.05, 0.7071068, 0.0, 0.7071068, 0.0)  # pos [m], quat (w, x, y, z)
SOLE_CLEARANCE = 0.0003  # [m] feet rest this far above the ground: touching, never inside


@dataclass
class KeySpec:
    name: str
    feet: dict[str, tuple[float, float, float]]  # foot -> (x, y, yaw deg) of the ankle
    site_targets: dict[str, tuple[tuple[float, float, float], float]]  # site -> (pos, weight)
    posture: dict[str, float] = field(default_factory=dict)  # joint -> nominal angle [deg]
    axe_rests_on_ground: bool = False
    blade_on_log: bool = False
    com_forward: float = 0.0  # [m] where over the feet the centre of mass should be
    posture_weight: float = 0.5  # per radian away from the nominal posture


SPECS = [
    KeySpec(
        # Ready stance: upright, arms long, the blade resting on the near edge of the log
        # where the swing will land (how a chopper lines up a swing).
        name="stance",
        feet={"right_foot": (0.0, -0.15, -8.0), "left_foot": (0.0, 0.15, 8.0)},
        site_targets={"axe_blade_edge": ((0.86, 0.0, 0.7005), 100.0)},
        posture={
            "right_shoulder_flex": 40,
            "left_shoulder_flex": 35,
            "right_elbow": 10,
            "left_elbow": 10,
            "lumbar_flex": 10,
            "thoracic_flex": 5,
            "neck_flex": 25,
            "right_hip_flex": 10,
            "left_hip_flex": 10,
            "right_knee": 8,
            "left_knee": 8,
            "right_ankle_flex": 3,
            "left_ankle_flex": 3,
        },
        blade_on_log=True,
        com_forward=0.03,
        posture_weight=2.0,
    ),
    KeySpec(
        name="raise",
        feet={"right_foot": (0.0, -0.17, -10.0), "left_foot": (0.0, 0.17, 10.0)},
        site_targets={
            "axe_grip_low": ((0.08, -0.02, 1.86), 30.0),
            "axe_head_centre": ((-0.32, -0.02, 2.30), 30.0),
        },
        posture={
            "right_shoulder_flex": 160,
            "left_shoulder_flex": 160,
            "right_elbow": 45,
            "left_elbow": 35,
            "lumbar_flex": -8,
            "thoracic_flex": -5,
            "neck_flex": 15,
            "right_knee": 8,
            "left_knee": 8,
            "right_hip_flex": 5,
            "left_hip_flex": 5,
        },
        com_forward=0.02,
    ),
    KeySpec(
        name="strike",
        feet={"right_foot": (0.0, -0.17, -10.0), "left_foot": (0.0, 0.17, 10.0)},
        site_targets={"axe_blade_edge": ((0.95, 0.0, 0.7005), 100.0)},
        posture={
            "right_shoulder_flex": 55,
            "left_shoulder_flex": 50,
            "right_elbow": 10,
            "left_elbow": 10,
            "lumbar_flex": 25,
            "thoracic_flex": 15,
            "neck_flex": 20,
            "right_hip_flex": 35,
            "left_hip_flex": 35,
            "right_knee": 30,
            "left_knee": 30,
            "right_ankle_flex": 10,
            "left_ankle_flex": 10,
        },
        blade_on_log=True,
        com_forward=0.04,
    ),
]


class Problem:
    """Maps a flat parameter vector to qpos and evaluates the residuals of one keyframe."""

    def __init__(self, model: mujoco.MjModel, spec: KeySpec) -> None:
        self.m, self.spec = model, spec
        self.d = mujoco.MjData(model)
        self.hinges = [
            j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE
        ]
        self.frees = [model.joint("root").id]  # the axe's free joint follows the left hand
        self.axe_qadr = model.jnt_qposadr[model.joint("axe_root").id]
        grip = model.site("axe_grip_low")
        # pose of the axe body in the grip site's frame: inverse of the site's pose in the axe
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, grip.quat)
        self.site_rot_in_axe = rot.reshape(3, 3)
        self.site_pos_in_axe = grip.pos.copy()
        self.n = 6 * len(self.frees) + len(self.hinges)
        self.site = lambda name: model.site(name).id
        self.body = lambda name: model.body(name).id
        self.head_geom = model.geom("axe_head").id
        mesh = model.mesh("axe_head").id
        adr, num = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
        self.head_verts = model.mesh_vert[adr : adr + num].astype(float)
        self.char_bodies = [
            b for b in range(model.nbody) if model.body_rootid[b] == self.body("pelvis")
        ]
        self.axe_body = self.body("axe")

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = np.full(self.n, -np.inf), np.full(self.n, np.inf)
        k = 6 * len(self.frees)
        for i, j in enumerate(self.hinges):
            lo[k + i], hi[k + i] = self.m.jnt_range[j] + np.array([1e-3, -1e-3])
        return lo, hi

    def x0(self, qpos: np.ndarray) -> np.ndarray:
        x = []
        for j in self.frees:
            a = self.m.jnt_qposadr[j]
            w, xq, yq, zq = qpos[a + 3 : a + 7]
            x += [*qpos[a : a + 3], *Rotation.from_quat([xq, yq, zq, w]).as_rotvec()]
        x += [qpos[self.m.jnt_qposadr[j]] for j in self.hinges]
        return np.array(x, dtype=float)

    def qpos(self, x: np.ndarray) -> np.ndarray:
        q = self.m.qpos0.copy()
        for i, j in enumerate(self.frees):
            a = self.m.jnt_qposadr[j]
            q[a : a + 3] = x[6 * i : 6 * i + 3]
            xq, yq, zq, w = Rotation.from_rotvec(x[6 * i + 3 : 6 * i + 6]).as_quat()
            q[a + 3 : a + 7] = [w, xq, yq, zq]
        k = 6 * len(self.frees)
        for i, j in enumerate(self.hinges):
            q[self.m.jnt_qposadr[j]] = x[k + i]
        # Place the axe where the left grip holds it: site frame == left_grip frame.
        self.d.qpos[:] = q
        mujoco.mj_kinematics(self.m, self.d)
        hand = self.d.site("left_grip")
        hand_rot = hand.xmat.reshape(3, 3)
        axe_rot = hand_rot @ self.site_rot_in_axe.T
        axe_pos = hand.xpos - axe_rot @ self.site_pos_in_axe
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, axe_rot.ravel())
        q[self.axe_qadr : self.axe_qadr + 3] = axe_pos
        q[self.axe_qadr + 3 : self.axe_qadr + 7] = quat
        return q

    def initial(self) -> np.ndarray:
        """Start from the nominal posture, standing on the ground: a good basin."""
        x = np.zeros(self.n)
        x[2] = 0.96
        for i, j in enumerate(self.hinges):
            name = mujoco.mj_id2name(self.m, mujoco.mjtObj.mjOBJ_JOINT, j)
            x[6 + i] = math.radians(self.spec.posture.get(name, 0.0))
        return x

    def head_vertices(self) -> np.ndarray:
        g = self.head_geom
        return self.d.geom_xpos[g] + self.head_verts @ self.d.geom_xmat[g].reshape(3, 3).T

    def residuals(self, x: np.ndarray) -> np.ndarray:
        m, d, spec = self.m, self.d, self.spec
        d.qpos[:] = self.qpos(x)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        site_pos = lambda n: d.site_xpos[self.site(n)]  # noqa: E731
        site_rot = lambda n: d.site_xmat[self.site(n)].reshape(3, 3)  # noqa: E731
        r: list[np.ndarray] = []
        # Grips (hard): left weld (position + orientation), right connect (position).
        r.append(HARD * (site_pos("right_grip") - site_pos("axe_grip_high")))
        # The right fist lines up with the handle it holds (soft: it is a connect).
        r.append(3.0 * (site_rot("right_grip")[:, 2] - site_rot("axe_grip_high")[:, 2]))
        # Feet (hard): flat, at their place and yaw, soles just touching the ground.
        support = []
        for foot, (fx, fy, yaw) in spec.feet.items():
            b = self.body(foot)
            target = Rotation.from_euler("z", yaw, degrees=True).as_matrix()
            rot = d.xmat[b].reshape(3, 3)
            r.append(HARD * 0.2 * Rotation.from_matrix(target.T @ rot).as_rotvec())
            r.append(HARD * (d.xpos[b][:2] - np.array([fx, fy])))
            g = m.geom(foot).id
            half = m.geom_size[g]
            corners = np.array(
                [[sx * half[0], sy * half[1], -half[2]] for sx in (-1, 1) for sy in (-1, 1)]
            )
            world = d.geom_xpos[g] + corners @ d.geom_xmat[g].reshape(3, 3).T
            r.append(HARD * (world[:, 2] - SOLE_CLEARANCE))
            support.append(world[:, :2])
        # Centre of mass (character + axe) over the middle of the feet (soft, but firm).
        masses = m.body_mass[[*self.char_bodies, self.axe_body]]
        com = (d.xipos[[*self.char_bodies, self.axe_body]] * masses[:, None]).sum(0) / masses.sum()
        centre = np.mean(np.vstack(support), axis=0) + np.array([spec.com_forward, 0.0])
        r.append(30.0 * (com[:2] - centre))
        # Where the axe should be.
        for name, (pos, weight) in spec.site_targets.items():
            r.append(weight * (site_pos(name) - np.array(pos)))
        verts = self.head_vertices()
        knob = site_pos("axe_knob_end")
        lowest = np.append(verts[:, 2], knob[2])
        r.append(HARD * np.minimum(lowest - 0.0003, 0.0))  # nothing of the axe in the ground
        if spec.axe_rests_on_ground:
            r.append(np.array([HARD * (verts[:, 2].min() - 0.0005)]))
        if spec.blade_on_log:
            toe, heel = site_pos("axe_blade_toe"), site_pos("axe_blade_heel")
            r.append(np.array([100.0 * (toe[2] - heel[2])]))  # the edge level on the log
            log_top = 0.70
            over_log = np.linalg.norm(verts[:, :2] - np.array([0.95, 0.0]), axis=1) < 0.12
            r.append(HARD * np.where(over_log, np.minimum(verts[:, 2] - log_top, 0.0), 0.0))
            r.append(np.array([20.0 * (site_rot("axe_grip_low")[2, 0] + 0.95)]))  # blade down
        # Posture: a natural pose, and an upright, level pelvis facing the block.
        k = 6 * len(self.frees)
        nominal = np.zeros(len(self.hinges))
        for i, j in enumerate(self.hinges):
            nominal[i] = math.radians(
                spec.posture.get(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j), 0.0)
            )
        r.append(spec.posture_weight * (x[k:] - nominal))
        pelvis = d.xmat[self.body("pelvis")].reshape(3, 3)
        r.append(np.array([5.0 * pelvis[2, 1], 5.0 * pelvis[1, 0], 2.0 * pelvis[2, 0]]))
        return np.concatenate([np.atleast_1d(v).ravel() for v in r])


def solve(model: mujoco.MjModel, spec: KeySpec, start: np.ndarray) -> np.ndarray:
    problem = Problem(model, spec)
    lo, hi = problem.bounds()
    x0 = np.clip(problem.initial(), lo + 1e-6, hi - 1e-6)
    result = least_squares(
        problem.residuals,
        x0,
        bounds=(lo, hi),
        xtol=1e-12,
        ftol=1e-12,
        gtol=1e-12,
        max_nfev=400,
        x_scale="jac",
    )
    return problem.qpos(result.x)


def holding_ctrl(keys: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The holding controls of each pose, on the scene as squidgets3d loads it (after the
    poses were written: the scene includes this file)."""
    import scenes
    from squidgets3d.holding import holding_controls

    scene = scenes.load("axe_chopper")
    return {name: holding_controls(scene, q) for name, q in keys.items()}


def read_keyframes() -> dict[str, np.ndarray]:
    """The poses now in OUT, as written (9 significant digits)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(OUT).getroot()
    return {
        key.get("name", ""): np.array([float(v) for v in key.get("qpos", "").split()])
        for key in root.iter("key")
    }


def write_keyframes(
    model: mujoco.MjModel,
    keys: dict[str, np.ndarray],
    ctrls: dict[str, np.ndarray] | None = None,
) -> None:
    hinge_ctrl = []
    lines = [
        "<!-- Generated by scripts/make_axe_chopper_keyframes.py: do not edit by hand. -->",
        "<mujoco>",
        "  <keyframe>",
    ]
    for name, q in keys.items():
        ctrl = np.array([q[model.jnt_qposadr[model.actuator_trnid[a, 0]]] for a in range(model.nu)])
        if ctrls is not None:
            ctrl = ctrls[name]
        hinge_ctrl.append(ctrl)
        qtext = " ".join(f"{v:.9g}" for v in q)
        ctext = " ".join(f"{v:.9g}" for v in ctrl)
        lines.append(f'    <key name="{name}" qpos="{qtext}"\n         ctrl="{ctext}"/>')
    lines += ["  </keyframe>", "</mujoco>", ""]
    atomic_write_text(OUT, "\n".join(lines))


def main() -> None:
    import sys

    if "--ctrl-only" in sys.argv[1:]:
        keys = read_keyframes()
        model = mujoco.MjModel.from_xml_path(str(XML))
        write_keyframes(model, keys, holding_ctrl(keys))
        print(f"wrote the holding controls of {', '.join(keys)} into {OUT}")
        return
    atomic_write_text(OUT, "<mujoco><keyframe/></mujoco>\n")
    model = mujoco.MjModel.from_xml_path(str(XML))
    keys: dict[str, np.ndarray] = {}
    start = model.qpos0.copy()
    # the first guess for the axe: where it lay on the ground when the keys were authored
    # (qpos0 now holds it between the hands), so the keys come out as they were
    axe = int(model.jnt_qposadr[model.joint("axe_root").id])
    start[axe : axe + 7] = AXE_FIRST_GUESS
    for spec in SPECS:
        q = solve(model, spec, start)
        keys[spec.name] = q
        start = q
        data = mujoco.MjData(model)
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        left = np.linalg.norm(data.site("left_grip").xpos - data.site("axe_grip_low").xpos)
        right = np.linalg.norm(data.site("right_grip").xpos - data.site("axe_grip_high").xpos)
        print(
            f"{spec.name:7s} grips {left * 1e3:.3f} / {right * 1e3:.3f} mm, "
            f"blade {np.round(data.site('axe_blade_edge').xpos, 3)}, "
            f"head top {data.site('head_top').xpos[2]:.3f} m, contacts {data.ncon}"
        )
    write_keyframes(model, keys)  # the poses first: the scene includes this file
    write_keyframes(model, keys, holding_ctrl(keys))
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
