"""`squidgets3d demo`: the main job. For now: the axe-chopping scene, rendered headless.

Renders every keyframe of the flagship scene from two cameras into one contact sheet plus one
PNG per keyframe, and prints a summary of the scene. (The replay of the bundled recording
replaces this once the interaction engine exists.)
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import scenes
from squidgets3d.rendering import contact_sheet, render_image, save_png


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "demo",
        help="the main job: render the axe-chopping scene and summarise it",
        description="Render each keyframe of the axe-chopping scene headless and summarise it.",
    )
    p.add_argument("--out", type=Path, default=Path("out/demo"), help="folder for the pictures")
    p.add_argument("--scene", default="axe_chopper", help="registered scene name")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    scene = scenes.load(args.scene)
    m = scene.model
    print(scene.summary())
    print(f"  character mass {scene.character_mass():.1f} kg, {len(scene.joints)} joints")
    print(f"  attribute groups: {', '.join(scene.definition.attribute_groups)}")
    print(f"  rig curves: {', '.join(c.name for c in scene.definition.rig_curves)}")
    print(
        f"  default constraints: {', '.join(c.name for c in scene.definition.default_constraints)}"
    )
    images, labels = [], []
    cameras = [c for c in ("front", "side") if c in {m.camera(i).name for i in range(m.ncam)}]
    for key in scene.keyframe_names:
        scene.reset(key)
        views = [render_image(scene, camera=c or None, size=(800, 600)) for c in cameras or [""]]
        save_png(np.hstack(views), args.out / f"{key}.png")
        images += views
        labels += [f"{key} ({c or 'auto'})" for c in cameras or [""]]
        top = scene.data.xpos[scene.character_bodies()][:, 2].max()
        print(f"  keyframe {key:8s} highest body origin {top:.2f} m, contacts {scene.data.ncon}")
    sheet = save_png(
        contact_sheet(images, labels, columns=max(1, len(cameras))), args.out / "keyframes.png"
    )
    print(f"pictures: {sheet} and one PNG per keyframe in {args.out}/")
    return 0
