"""Running and scoring one-stroke trials: a fresh `Session` fed the stroke as a recording
would (a head sample at the eye, then 90 Hz controller samples with the trigger held)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from one_stroke.trials import EditTrial, world_points
from scenes import Scene
from squidgets3d import Session, SquidgetCurve
from squidgets3d.events import ControllerSample, HeadSample, Pose

FIT_OK = 0.020  # [m] RMS of the intended curve's points: the trial succeeded
ANGULAR_TYPES = {"joint_limits", "rotation_lock", "joint_lock"}  # violations in rad


@dataclass(frozen=True)
class Outcome:
    """What one method did on one trial."""

    method: str
    picked: str | None
    kind: str
    exact: bool
    group: bool
    fit: float  # [m] RMS distance of the intended curve's points to where they were meant
    violation_m: float  # [m] worst violation of a constraint measured in metres
    violation_rad: float  # [rad] worst of joint limits (declared or not) and rotation locks
    seconds: float  # stroke end to edit record (matching + solve)
    score: float  # [m] the picked edit's solved curve to the stroke (SelectionReport.score)
    hypothesis: str = ""  # the picked edit's correspondence hypothesis (SelectionReport)

    @property
    def success(self) -> bool:
        return self.fit < FIT_OK


def _look(eye: np.ndarray, at: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a head at `eye` looking at `at` (camera -z forward, y up, z up world)."""
    f = at - eye
    f /= np.linalg.norm(f)
    right = np.cross(f, [0.0, 0.0, 1.0])
    right /= max(np.linalg.norm(right), 1e-9)
    up = np.cross(right, f)
    mat = np.column_stack([right, up, -f]).reshape(-1)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, mat)
    return quat


def stroke_events(trial: EditTrial) -> list[object]:
    """The trial's stroke as a recording holds it: one head sample, then the trigger
    pressed at the first sample, held while drawing at 90 Hz, released at the last."""
    look = _look(trial.eye, trial.stroke.mean(axis=0))
    events: list[object] = [HeadSample(0.0, Pose(trial.eye, look))]
    n = trial.stroke.shape[0]
    for i, p in enumerate(trial.stroke):
        events.append(ControllerSample(0.02 + i / 90.0, "right", Pose(p, look), trigger=1.0))
    events.append(
        ControllerSample(0.02 + n / 90.0, "right", Pose(trial.stroke[-1], look), trigger=0.0)
    )
    return events


def limit_excess(scene: Scene, qpos: np.ndarray) -> float:
    """[rad | m] how far any hinge or slide with a range is past it, declared or not."""
    m = scene.model
    worst = 0.0
    for j in range(m.njnt):
        if m.jnt_type[j] in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE) and (
            m.jnt_range[j, 1] > m.jnt_range[j, 0]
        ):
            q = qpos[m.jnt_qposadr[j]]
            worst = max(worst, m.jnt_range[j, 0] - q, q - m.jnt_range[j, 1])
    return float(worst)


def run_session(
    method: str,
    scene: Scene,
    trial: EditTrial,
    make: Callable[[Scene, EditTrial], Session],
    curve_of: Callable[[Session, str], SquidgetCurve | None],
    intended: SquidgetCurve,
) -> Outcome:
    """Feed the trial to the session `make` builds and score the record it ends with."""
    scene.data.qpos[:] = trial.q_start
    mujoco.mj_forward(scene.model, scene.data)
    session = make(scene, trial)
    events = stroke_events(trial)
    session.feed_all(events[:-1])
    t0 = time.perf_counter()
    records = session.feed(events[-1])
    seconds = time.perf_counter() - t0
    record = records[-1] if records else None
    picked = record.curve if record is not None else None
    kind = record.kind if record is not None else "none"
    q_after = record.qpos_after if record is not None else trial.q_start
    picked_curve = curve_of(session, picked) if picked is not None else None
    group = picked_curve is not None and frozenset(int(d) for d in picked_curve.dofs) == trial.group
    landed = world_points(scene, q_after, intended)
    fit = float(np.sqrt(np.mean(np.sum((landed - trial.target_points) ** 2, axis=1))))
    types = {c.name: c.type for c in scene.definition.default_constraints}
    v_m, v_rad = 0.0, limit_excess(scene, q_after)
    if record is not None and record.solve is not None:
        for name, value in record.solve.violations:
            if types.get(name) in ANGULAR_TYPES:
                v_rad = max(v_rad, value)
            else:
                v_m = max(v_m, value)
    return Outcome(
        method=method,
        picked=picked,
        kind=kind,
        exact=picked == trial.intended,
        group=bool(group),
        fit=fit if math.isfinite(fit) else math.inf,
        violation_m=v_m,
        violation_rad=v_rad,
        seconds=seconds,
        score=record.selection.score
        if record is not None and record.selection is not None
        else math.nan,
        hypothesis=record.selection.hypothesis
        if record is not None and record.selection is not None
        else "",
    )
