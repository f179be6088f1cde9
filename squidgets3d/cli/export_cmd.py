"""`squidgets3d export`: poses as files other tools open: glTF, PNG frames, mp4, USD."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from squidgets3d.cli._args import add_scene_source, image_size, load_scene_source
from squidgets3d.errors import InputError


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "export",
        help="export poses or a keyframe sequence as glTF, PNG frames, mp4 or USD",
        description=(
            "Export a scene's poses for other tools. The poses are the keys of --keyframes "
            "FILE.xml (what replay, demo and session export write; timed keys play at their "
            "times, others 1 s apart), or the scene's --keyframe names (default: all of its "
            "keyframes, or its start pose). --gltf writes a binary glTF (.glb): one node per "
            "body, animated over the poses; --frames DIR and --video FILE.mp4 render the "
            "sequence played at --fps; --usd DIR writes USD through mujoco.usd."
        ),
    )
    add_scene_source(p)
    src = p.add_mutually_exclusive_group()
    src.add_argument("--keyframes", type=Path, metavar="FILE.xml", help="poses from this file")
    src.add_argument("--keyframe", action="append", metavar="NAME", help="a keyframe (repeat)")
    p.add_argument("--gltf", type=Path, metavar="FILE.glb", help="binary glTF to write")
    p.add_argument("--frames", type=Path, metavar="DIR", help="folder for frame_NNNNN.png")
    p.add_argument("--video", type=Path, metavar="FILE.mp4", help="mp4 to write (needs [video])")
    p.add_argument("--usd", type=Path, metavar="DIR", help="folder for USD (needs [usd])")
    p.add_argument("--fps", type=float, default=30.0, help="frames per second (default 30)")
    p.add_argument("--camera", help="a named camera for frames and video (default: framing)")
    p.add_argument("--size", type=image_size, default=(640, 480), metavar="WxH")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from squidgets3d.exporting import gltf_bytes, pose_frames, write_frames, write_usd, write_video
    from squidgets3d.replay import read_keyframes

    if not (args.gltf or args.frames or args.video or args.usd):
        raise InputError("export: give at least one of --gltf, --frames, --video, --usd")
    scene = load_scene_source(args)
    if args.keyframes is not None:
        keys = read_keyframes(args.keyframes, scene.model)
    else:
        names = args.keyframe or list(scene.keyframe_names)
        keys = [(n, 0.0, scene.keyframe_qpos(n)) for n in names] or [("start", 0.0, scene.qpos)]
    times = np.array([k[1] for k in keys], dtype=float)
    if len(keys) > 1 and np.any(np.diff(times) <= 0):  # untimed keys: one second apart
        keys = [(n, float(i), q) for i, (n, _, q) in enumerate(keys)]
    names = ", ".join(k[0] or "-" for k in keys)
    if args.gltf:
        from squidgets3d.atomic_write import atomic_write_bytes

        args.gltf.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(args.gltf, gltf_bytes(scene, [k[2] for k in keys], [k[1] for k in keys]))
        print(f"glTF: {args.gltf} ({len(keys)} poses: {names})")
    if args.frames or args.video:
        poses = pose_frames(scene.model, keys, args.fps)
        if args.frames:
            files = write_frames(scene, poses, args.frames, camera=args.camera, size=args.size)
            print(f"frames: {len(files)} PNGs in {args.frames}/ at {args.fps:g} fps")
        if args.video:
            path = write_video(
                scene, poses, args.video, fps=args.fps, camera=args.camera, size=args.size
            )
            print(f"video: {path} ({len(poses)} frames at {args.fps:g} fps)")
    if args.usd:
        path = write_usd(scene, [k[2] for k in keys], args.usd, scene.name)
        print(f"USD: {path}")
    return 0
