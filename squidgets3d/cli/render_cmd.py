"""`squidgets3d render`: render a scene headless to PNG."""

from __future__ import annotations

import argparse
from pathlib import Path

import scenes
from squidgets3d.cli._args import add_scene_arguments, image_size, scene_from_args, vector3
from squidgets3d.rendering import camera_looking_from, render_image, save_png


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "render",
        help="render a scene (or any MJCF file) to PNG, headless",
        description=(
            "Render a scene in one of its keyframes to a PNG file, without a display. "
            "The camera is a named camera of the model, a free camera given by --eye and "
            "--look-at, or (default) one that frames the character."
        ),
    )
    add_scene_arguments(p)
    cam = p.add_mutually_exclusive_group()
    cam.add_argument("--camera", help="a named camera of the model (e.g. front, side)")
    cam.add_argument("--eye", type=vector3, metavar="X,Y,Z", help="free camera position [m]")
    p.add_argument(
        "--look-at", type=vector3, metavar="X,Y,Z", help="point the free camera looks at"
    )
    p.add_argument("--size", type=image_size, default=(1280, 960), metavar="WxH")
    p.add_argument("--out", type=Path, required=True, help="PNG file to write")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    scene = scene_from_args(args)
    camera = args.camera
    if args.eye is not None or args.look_at is not None:
        if args.eye is None or args.look_at is None:
            raise scenes.SceneValueError("--eye and --look-at go together")
        camera = camera_looking_from(args.eye, args.look_at)
    image = render_image(scene, camera=camera, size=args.size)
    path = save_png(image, args.out)
    print(f"wrote {path} ({image.shape[1]}x{image.shape[0]}) of {scene.summary()}")
    return 0
