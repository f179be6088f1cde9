"""`squidgets3d scenes [NAME | --mjcf FILE]`: list the registered scenes, or show one's
definition (groups, rig curves, default constraints)."""

from __future__ import annotations

import argparse
from pathlib import Path

import scenes


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "scenes",
        help="list the built-in scenes, or show one scene's groups, curves and constraints",
        description=(
            "Without arguments: the registered scenes, one line each (DoF, bodies, "
            "keyframes). With a scene NAME or --mjcf FILE: that scene's squidget definition: "
            "attribute groups, rig curves and the default constraints the solve keeps (for "
            "a foreign MJCF, the ones derived from the model: joint limits, equality "
            "constraints as grips, feet resting on the floor, balance)."
        ),
    )
    p.add_argument("name", nargs="?", help="a registered scene to show in full")
    p.add_argument("--mjcf", type=Path, help="any MJCF file: show its derived definition")
    p.add_argument(
        "--sidecar",
        type=Path,
        help="with --mjcf: this sidecar instead of FILE's <stem>.squidgets.json (docs/scenes.md)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.name and args.mjcf:
        raise scenes.SceneValueError("give a scene NAME or --mjcf FILE, not both")
    if args.name or args.mjcf:
        if args.sidecar and not args.mjcf:
            raise scenes.SceneValueError("--sidecar goes with --mjcf FILE")
        scene = (
            scenes.load_mjcf(args.mjcf, sidecar=args.sidecar)
            if args.mjcf
            else scenes.load(args.name)
        )
        print(scene.summary())
        print(scenes.describe_definition(scene.definition))
        return 0
    for name in scenes.available():
        scene = scenes.load(name)
        m = scene.model
        print(
            f"{name:12s} {m.nv:3d} DoF  {m.nbody - 1:3d} bodies  "
            f"keyframes: {', '.join(scene.keyframe_names) or '-'}"
            f"   ({scene.definition.description})"
        )
    return 0
