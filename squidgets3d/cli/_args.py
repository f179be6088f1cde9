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
    return values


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


def add_scene_source(
    parser: argparse.ArgumentParser, *, default: str | None = "axe_chopper"
) -> None:
    """`--scene NAME | --mjcf FILE` and `--sidecar FILE` (docs/scenes.md, "Sidecar")."""
    from pathlib import Path

    src = parser.add_mutually_exclusive_group()
    src.add_argument("--scene", default=default, help="registered scene name (see `scenes`)")
    src.add_argument(
        "--mjcf",
        type=Path,
        metavar="FILE",
        help="any MJCF file instead of a registered scene (groups, curves and constraints "
        "derived from it; `squidgets3d scenes --mjcf FILE` lists them)",
    )
    parser.add_argument(
        "--sidecar",
        type=Path,
        metavar="FILE",
        help="with --mjcf: the sidecar to apply (default: FILE's <stem>.squidgets.json if any)",
    )


def load_scene_source(args: argparse.Namespace) -> scenes.Scene:
    """The scene `add_scene_source` asked for (not reset to any keyframe)."""
    if getattr(args, "sidecar", None) is not None and getattr(args, "mjcf", None) is None:
        raise scenes.SceneValueError("--sidecar goes with --mjcf FILE")
    if getattr(args, "mjcf", None) is not None:
        return scenes.load_mjcf(args.mjcf, sidecar=args.sidecar)
    return scenes.load(args.scene)


def add_scene_arguments(parser: argparse.ArgumentParser) -> None:
    """`--scene NAME | --mjcf FILE`, `--sidecar FILE` and `--keyframe K`, for commands that
    show one pose."""
    add_scene_source(parser)
    parser.add_argument("--keyframe", help="keyframe name (default: the scene's default keyframe)")


def scene_from_args(args: argparse.Namespace) -> scenes.Scene:
    """The scene `add_scene_arguments` asked for, at the requested keyframe."""
    scene = load_scene_source(args)
    if args.keyframe:
        scene.reset(args.keyframe)
    return scene
