"""The same lean with and without the balance constraint: plausibility reports and pictures.

    python examples/lean_with_and_without_balance.py OUT_DIR

The line of action is pulled 35 cm back (and 10 cm down) with the pelvis and both legs free
to follow (`extra_dofs`). With the scene's default constraints the solve stops where the
centre of mass is still 2 cm inside the support polygon; with `balance` switched off it
reaches the stroke and the pose would fall: compare the balance margins, the unsupported
root force and the simulated hold. Writes before/balanced/unbalanced PNGs, a contact sheet
and both reports as JSON to OUT_DIR.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import scenes
from constraints import ConstraintSet
from squidgets3d.atomic_write import atomic_write_text
from squidgets3d.curves import rig_curves
from squidgets3d.rendering import COLOURS, Overlay, contact_sheet, render_image, save_png
from squidgets3d.solve import plausibility, solve_curve_fit

LEAN = np.array([-0.35, 0.0, -0.10])  # [m] where the line of action should go
SIZE = (480, 360)


def main(argv: list[str] | None = None) -> int:
    """Solve the lean twice, print both plausibility tables, write pictures and JSON."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", type=Path, help="folder for the pictures and reports")
    args = parser.parse_args(argv)
    scene = scenes.load("axe_chopper")
    start = scene.qpos
    curve = next(c for c in rig_curves(scene) if c.name == "rig:line_of_action")
    targets = curve.world_points(scene.data) + LEAN
    free = scene.dofs(["root", "right_leg", "left_leg"])
    stroke = Overlay(targets, COLOURS["stroke"])
    pictures, labels, reports = [render_image(scene, camera="side", size=SIZE)], ["before"], {}
    for label, disabled in (("balanced", ()), ("balance off", ("balance",))):
        constraints = ConstraintSet.from_scene(scene)
        for name in disabled:
            constraints.disable(name)
        result = solve_curve_fit(scene, curve, targets, constraints=constraints, extra_dofs=free)
        report = plausibility(scene, result.q, reference=start, hold_seconds=1.0)
        print(f"--- {label}: fit {result.fit_error.max * 1e3:.0f} mm, {result.status}")
        print(report.table())
        reports[label] = json.loads(report.to_json())
        scene.set_qpos(result.q)
        pictures.append(render_image(scene, camera="side", size=SIZE, overlays=[stroke]))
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
