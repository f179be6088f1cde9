"""The same sideways lean with and without an axis lock keeping the pelvis level.

    python examples/lean_with_and_without_axis_lock.py OUT_DIR

The line of action is pulled 30 cm to the character's right (and 5 cm down) with the
pelvis and legs free. Without a lock the pelvis tilts into the lean; with a rotation lock
about world x and y on the pelvis (the scene's declared-off `keep_pelvis_level`, switched
on) it stays exactly level and the spine does the bending. Prints the pelvis tilt and both
plausibility tables; writes pictures (from the front) and the reports to OUT_DIR.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import mujoco
import numpy as np

import scenes
from constraints import ConstraintSet
from squidgets3d.atomic_write import atomic_write_text
from squidgets3d.curves import rig_curves
from squidgets3d.rendering import COLOURS, Overlay, contact_sheet, render_image, save_png
from squidgets3d.solve import plausibility, solve_curve_fit

LEAN = np.array([0.0, -0.30, -0.05])  # [m]
SIZE = (480, 360)


def pelvis_tilt(model: mujoco.MjModel, start: np.ndarray, q: np.ndarray) -> float:
    """[deg] the pelvis's rotation from `start` about world x and y (roll and pitch)."""
    data = mujoco.MjData(model)
    mats = []
    for qpos in (start, q):
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        mats.append(data.body("pelvis").xmat.reshape(3, 3).copy())
    quat, rotvec = np.zeros(4), np.zeros(3)
    mujoco.mju_mat2Quat(quat, (mats[1] @ mats[0].T).ravel())
    mujoco.mju_quat2Vel(rotvec, quat, 1.0)
    return float(np.degrees(np.linalg.norm(rotvec[:2])))


def main(argv: list[str] | None = None) -> int:
    """Solve the lean with and without the lock; print, write pictures and JSON."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", type=Path, help="folder for the pictures and reports")
    args = parser.parse_args(argv)
    scene = scenes.load("axe_chopper")
    start = scene.qpos
    curve = next(c for c in rig_curves(scene) if c.name == "rig:line_of_action")
    targets = curve.world_points(scene.data) + LEAN
    free = scene.dofs(["root", "right_leg", "left_leg"])
    stroke = Overlay(targets, COLOURS["stroke"])
    pictures, labels, reports = [render_image(scene, camera="front", size=SIZE)], ["before"], {}
    for label, lock in (("free pelvis", False), ("pelvis level", True)):
        constraints = ConstraintSet.from_scene(scene)
        if lock:
            constraints.enable("keep_pelvis_level")
        result = solve_curve_fit(scene, curve, targets, constraints=constraints, extra_dofs=free)
        report = plausibility(scene, result.q, reference=start, hold_seconds=1.0)
        tilt = pelvis_tilt(scene.model, start, result.q)
        print(f"--- {label}: pelvis tilt {tilt:.4f} deg, fit {result.fit_error.max * 1e3:.0f} mm")
        print(report.table())
        reports[label] = {"pelvis_tilt_deg": tilt, "plausibility": json.loads(report.to_json())}
        scene.set_qpos(result.q)
        pictures.append(render_image(scene, camera="front", size=SIZE, overlays=[stroke]))
        labels.append(label)
        scene.set_qpos(start)
    args.out.mkdir(parents=True, exist_ok=True)
    for label, image in zip(labels, pictures, strict=True):
        save_png(image, args.out / f"{label.replace(' ', '_')}.png")
    save_png(contact_sheet(pictures, labels), args.out / "sheet.png")
    atomic_write_text(
        args.out / "reports.json", json.dumps(reports, indent=2, sort_keys=True) + "\n"
    )
    print(f"pictures and reports in {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
