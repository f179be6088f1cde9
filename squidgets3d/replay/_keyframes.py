"""Poses as MJCF keyframes: a `<mujoco><keyframe>` file MuJoCo includes or copies from."""

from __future__ import annotations

from collections.abc import Sequence
from xml.sax.saxutils import quoteattr

import mujoco
import numpy as np

from squidgets3d.errors import InputError


def position_controls(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray | None:
    """(nu,) controls holding `qpos` with position servos: each joint actuator's target is
    its joint's value. None when some actuator does not drive a hinge or slide joint."""
    ctrl = np.zeros(model.nu)
    for a in range(model.nu):
        if int(model.actuator_trntype[a]) != int(mujoco.mjtTrn.mjTRN_JOINT):
            return None
        joint = int(model.actuator_trnid[a, 0])
        if int(model.jnt_type[joint]) not in (
            int(mujoco.mjtJoint.mjJNT_HINGE),
            int(mujoco.mjtJoint.mjJNT_SLIDE),
        ):
            return None
        ctrl[a] = qpos[int(model.jnt_qposadr[joint])]
    return ctrl


def keyframes_xml(
    model: mujoco.MjModel, poses: Sequence[tuple[str, np.ndarray]], *, comment: str = ""
) -> str:
    """MJCF text `<mujoco><keyframe><key name=... qpos=... [ctrl=...]/>...` for (name, qpos
    (nq,)) pairs. Numbers are written in Python's shortest round-trip repr, so loading the
    file gives the poses bit for bit. Include it from the scene's MJCF, or copy the keys."""
    names = [n for n, _ in poses]
    if len(set(names)) != len(names) or any(not n for n in names):
        raise InputError(f"keyframes: names must be unique and non-empty, got {names}")
    lines = ["<mujoco>"]
    if comment:
        lines.append(f"  <!-- {comment.replace('--', '- -')} -->")
    lines.append("  <keyframe>")
    for name, q in poses:
        qq = np.asarray(q, dtype=float)
        if qq.shape != (model.nq,) or not np.all(np.isfinite(qq)):
            raise InputError(f"keyframe {name!r}: expected finite ({model.nq},), got {qq.shape}")
        text = f"    <key name={quoteattr(name)} qpos={quoteattr(_numbers(qq))}"
        ctrl = position_controls(model, qq)
        if ctrl is not None and model.nu:
            text += f" ctrl={quoteattr(_numbers(ctrl))}"
        lines.append(text + "/>")
    lines += ["  </keyframe>", "</mujoco>", ""]
    return "\n".join(lines)


def _numbers(values: np.ndarray) -> str:
    return " ".join(repr(float(v)) for v in values)
