"""`squidgets3d render`: render a scene headless to PNG."""

from __future__ import annotations

import argparse
from pathlib import Path

import scenes
from squidgets3d.cli._args import image_size, vector3
from squidgets3d.rendering import camera_looking_from, render_image, save_png


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "render",
        help="render a scene (or any MJCF file) to PNG, headless",
        description=(
            "Render a scene in one of its keyframes to a PNG file, without a display. "
            "The camera is a named camera of the model, a free camera given by --eye and "
            "--look-at, or (default) one that frames the character."
        ),
    )
    src = p.add_mutually_exclusive_group()
    src.add_argument("--scene", default="axe_chopper", help="registered scene name (see `scenes`)")
    src.add_argument("--mjcf", type=Path, help="render any MJCF file instead of a registered scene")
    p.add_argument("--keyframe", help="keyframe name (default: the scene's default keyframe)")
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
    scene = scenes.load_mjcf(args.mjcf) if args.mjcf else scenes.load(args.scene)
    if args.keyframe:
        scene.reset(args.keyframe)
    camera = args.camera
    if args.eye is not None or args.look_at is not None:
        if args.eye is None or args.look_at is None:
            raise scenes.SceneValueError("--eye and --look-at go together")
        camera = camera_looking_from(args.eye, args.look_at)
    image = render_image(scene, camera=camera, size=args.size)
    path = save_png(image, args.out)
    print(f"wrote {path} ({image.shape[1]}x{image.shape[0]}) of {scene.summary()}")
    return 0
