"""`squidgets3d scenes`: list the registered scenes."""

from __future__ import annotations

import argparse

import scenes


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "scenes",
        help="list the built-in scenes",
        description="List the registered scenes, one line each: DoF, bodies, keyframes.",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    for name in scenes.available():
        scene = scenes.load(name)
        m = scene.model
        print(
            f"{name:12s} {m.nv:3d} DoF  {m.nbody - 1:3d} bodies  "
            f"keyframes: {', '.join(scene.keyframe_names) or '-'}"
            f"   ({scene.definition.description})"
        )
    return 0
