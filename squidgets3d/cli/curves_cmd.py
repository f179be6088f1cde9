"""`squidgets3d curves`: a scene's squidget curves seen from an eye, as a picture and JSON."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from squidgets3d.atomic_write import atomic_write_text
from squidgets3d.cli._args import add_scene_arguments, image_size, scene_from_args, vector3
from squidgets3d.curves import abstraction_curves, rig_curves
from squidgets3d.rendering import (
    COLOURS,
    Overlay,
    camera_looking_from,
    default_camera,
    render_image,
    save_png,
)

_KINDS = ("silhouette", "crease", "boundary")


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "curves",
        help="find a scene's squidget curves from an eye; draw them and write them as JSON",
        description=(
            "Find the abstraction curves (silhouettes, creases, boundaries) a person at --eye "
            "sees on the scene, and its rig curves; render the scene from the eye with every "
            "curve drawn in the paper's colours, and write the curves in the JSON format "
            "`squidgets3d match` reads (world points of the current pose)."
        ),
    )
    add_scene_arguments(p)
    p.add_argument(
        "--eye",
        type=vector3,
        metavar="X,Y,Z",
        help="eye position [m] (default: the default camera's position)",
    )
    p.add_argument(
        "--look-at",
        type=vector3,
        metavar="X,Y,Z",
        help="where the picture's camera looks (default: the character's centre)",
    )
    p.add_argument("--spacing", type=float, default=0.01, help="point spacing [m] (default 0.01)")
    p.add_argument(
        "--kinds",
        default=",".join(_KINDS),
        help=f"abstraction features, comma separated (default {','.join(_KINDS)})",
    )
    p.add_argument("--no-rig", action="store_true", help="leave out the rig curves")
    p.add_argument("--size", type=image_size, default=(1280, 960), metavar="WxH")
    p.add_argument("--out", type=Path, required=True, help="PNG file to write")
    p.add_argument("--json", type=Path, help="also write the curves to this JSON file")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    scene = scene_from_args(args)
    kinds = tuple(k.strip() for k in args.kinds.split(",") if k.strip())
    view = default_camera(scene)
    default_eye, default_lookat = view.eye, np.asarray(view.lookat, dtype=float)
    eye = np.asarray(args.eye, dtype=float) if args.eye is not None else default_eye
    lookat = np.asarray(args.look_at, dtype=float) if args.look_at is not None else default_lookat
    start = time.perf_counter()
    curves = list(abstraction_curves(scene, eye, kinds=kinds, spacing=args.spacing))
    elapsed = time.perf_counter() - start
    if not args.no_rig:
        curves.extend(rig_curves(scene))
    overlays = [
        Overlay(c.world_points(scene.data), rgb=COLOURS[c.kind], width=0.006, closed=c.closed)
        for c in curves
    ]
    image = render_image(
        scene, camera=camera_looking_from(eye, lookat), size=args.size, overlays=overlays
    )
    path = save_png(image, args.out)
    counts = {k: sum(c.name.startswith(f"{k}:") for c in curves) for k in (*kinds, "rig")}
    summary = ", ".join(f"{n} {k}" for k, n in counts.items())
    print(
        f"{len(curves)} curves ({summary}) of {scene.name} from eye "
        f"{np.round(eye, 3).tolist()} in {elapsed * 1e3:.1f} ms (with the one-off tessellation); "
        f"wrote {path}"
    )
    if args.json:
        payload = {
            "curves": [
                {
                    "name": c.name,
                    "points": np.round(c.world_points(scene.data), 6).tolist(),
                    "closed": bool(c.closed),
                }
                for c in curves
            ]
        }
        args.json.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.json, json.dumps(payload, indent=1) + "\n")
        print(f"wrote {args.json} ({len(curves)} curves)")
    return 0
