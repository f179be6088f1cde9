"""Argument parsing helpers shared by subcommands: clear messages for malformed values."""

from __future__ import annotations

import argparse
import math

import scenes


def vector3(text: str) -> tuple[float, float, float]:
    """Parse `x,y,z` (metres) for options such as `--eye`."""
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected x,y,z (three numbers), got {text!r}")
    return values  # type: ignore[return-value]


def image_size(text: str) -> tuple[int, int]:
    """Parse `WxH` in pixels for `--size`."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT, e.g. 1280x960, got {text!r}"
        ) from None
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise argparse.ArgumentTypeError(f"size must be 16..8192 pixels each, got {text!r}")
    return w, h


def add_scene_arguments(parser: argparse.ArgumentParser) -> None:
    """`--scene NAME | --mjcf FILE` and `--keyframe K`, for commands that show one pose."""
    from pathlib import Path

    src = parser.add_mutually_exclusive_group()
    src.add_argument("--scene", default="axe_chopper", help="registered scene name (see `scenes`)")
    src.add_argument("--mjcf", type=Path, help="any MJCF file instead of a registered scene")
    parser.add_argument("--keyframe", help="keyframe name (default: the scene's default keyframe)")


def scene_from_args(args: argparse.Namespace) -> scenes.Scene:
    """The scene `add_scene_arguments` asked for, at the requested keyframe."""
    scene = scenes.load_mjcf(args.mjcf) if args.mjcf else scenes.load(args.scene)
    if args.keyframe:
        scene.reset(args.keyframe)
    return scene
