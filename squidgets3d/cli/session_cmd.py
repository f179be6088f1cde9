"""`squidgets3d session info|export|render FILE`: look into a saved session, export its poses.

A session file (docs/session-format.md) is what `Session.save`, `--autosave` and `replay`
(`session.json`) write. `info` prints its scene, pose, canvases, bookmarks, chains and
history; `export` writes the current pose and every bookmark as MJCF keyframes and every
chain as a timed sequence (a keyframe file, and a standalone scene MuJoCo's viewer opens:
`python -m mujoco.viewer --mjcf FILE`); `render` draws the current pose with the board.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from squidgets3d.cli._args import image_size

if TYPE_CHECKING:  # imported where used: the CLI starts without them
    from squidgets3d.engine import Session
    from squidgets3d.persistence import SavedSession


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "session",
        help="inspect a saved session, export its poses and chains as MJCF keyframes",
        description=(
            "Work with a saved session file (docs/session-format.md): `info` summarises it, "
            "`export` writes keyframes (current pose, every bookmark, every chain as a timed "
            "sequence through the constraints), `render` draws the current pose."
        ),
    )
    verbs = p.add_subparsers(dest="verb", metavar="VERB", required=True)
    info = verbs.add_parser("info", help="scene, pose, canvases, bookmarks, chains, history")
    info.add_argument("file", type=Path, help="the session file")
    _mjcf_option(info)
    info.set_defaults(func=run_info)
    export = verbs.add_parser("export", help="poses and chains as MJCF keyframes")
    export.add_argument("file", type=Path, help="the session file")
    export.add_argument("--out", type=Path, default=Path("out/session"), help="output folder")
    _mjcf_option(export)
    export.add_argument(
        "--steps",
        type=int,
        default=4,
        help="poses per stretch between two bookmarks of a chain (default 4)",
    )
    export.add_argument(
        "--duration",
        type=float,
        default=2.0,
        metavar="SECONDS",
        help="length of each chain's timed sequence (default 2.0 s)",
    )
    export.set_defaults(func=run_export)
    render = verbs.add_parser("render", help="a picture of the current pose with the board")
    render.add_argument("file", type=Path, help="the session file")
    render.add_argument("--out", type=Path, default=Path("session.png"), help="PNG to write")
    render.add_argument("--size", type=image_size, default=(1280, 960), help="WxH pixels")
    _mjcf_option(render)
    render.set_defaults(func=run_render)


def _mjcf_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--mjcf",
        type=Path,
        default=None,
        metavar="FILE",
        help=(
            "the MJCF file of the session's scene, instead of the file's own `mjcf` (which "
            "must lie under the session file's folder or be a registered scene's)"
        ),
    )
    parser.add_argument(
        "--sidecar",
        type=Path,
        metavar="FILE",
        help="the sidecar to apply (default: the MJCF's <stem>.squidgets.json if any)",
    )


def _open(
    path: Path, mjcf: Path | None = None, sidecar: Path | None = None
) -> tuple[SavedSession, Session]:
    """The saved session's scene and a Session holding it (read and checked first)."""
    import scenes
    from squidgets3d.engine import Session
    from squidgets3d.persistence import read_session_file, resolve_mjcf

    saved = read_session_file(path)  # with the steps of an autosave journal beside it
    if saved.journal is not None:
        print(saved.journal.describe())
    source = resolve_mjcf(saved, path, override=mjcf)
    if sidecar is not None and not source:
        raise scenes.SceneValueError("--sidecar goes with --mjcf FILE (or a session of one)")
    if source:
        scene = scenes.load_mjcf(source, saved.scene, sidecar=sidecar)
    else:
        scene = scenes.load(saved.scene)
    session = Session(scene, abstraction=False)
    session.load(path)
    return saved, session


def run_info(args: argparse.Namespace) -> int:
    saved, session = _open(args.file, args.mjcf, args.sidecar)
    board = session.board
    print(f"{args.file}: scene {saved.scene}, workflow {saved.workflow}, nq {saved.nq}")
    print(
        f"  history: {len(saved.done)} edits to undo, {len(saved.undone)} to redo"
        + (f"; last: {saved.done[-1].label}" if saved.done else "")
    )
    off = sorted(session.disabled_constraints)
    print(f"  constraints off: {', '.join(off) if off else 'none'}")
    for c in board.canvases:
        marks, chains = board.on_canvas(c.name)
        print(
            f"  canvas {c.name} ({'shown' if c.visible else 'hidden'}): "
            f"{len(marks)} bookmarks, {len(chains)} chains; attributes {', '.join(c.attributes)}"
        )
    for b in board.bookmarks:
        print(
            f"    bookmark {b.name} on {b.canvas}: {len(b.joints)} joints, {len(b.points)} points"
        )
    for ch in board.chains:
        print(
            f"    chain {ch.name} on {ch.canvas}: {' -> '.join(ch.bookmarks)}, "
            f"parameter {ch.parameter:.3f}"
        )
    return 0


def run_export(args: argparse.Namespace) -> int:
    from squidgets3d.replay import write_keyframe_files

    _, session = _open(args.file, args.mjcf, args.sidecar)
    scene, board = session.scene, session.board
    poses = [("current", session.qpos), *((b.name, b.qpos) for b in board.bookmarks)]
    keys, standalone = write_keyframe_files(
        scene, poses, args.out, "poses", comment=f"poses of {args.file.name}"
    )
    print(f"poses: {keys} ({len(poses)} keys; standalone: {standalone})")
    from squidgets3d.holding import hold_check

    for name, q in poses:  # what a simulation of the key with its ctrl does
        print(f"  {name}: {hold_check(scene, q).summary()}")
    for chain in board.chains:
        sequence = session.chain_sequence(
            chain.name, per_segment=args.steps, duration=args.duration
        )
        keys, standalone = write_keyframe_files(
            scene,
            sequence,
            args.out,
            f"chain_{chain.name}",
            comment=f"chain {chain.name} of {args.file.name}",
        )
        print(
            f"chain {chain.name}: {len(sequence)} timed keys over {args.duration:g} s: {keys} "
            f"(standalone: {standalone}; python -m mujoco.viewer --mjcf {standalone})"
        )
    return 0


def run_render(args: argparse.Namespace) -> int:
    from squidgets3d.bookmarks import board_overlays
    from squidgets3d.rendering import render_image, save_png

    _, session = _open(args.file, args.mjcf, args.sidecar)
    image = render_image(session.scene, size=args.size, overlays=board_overlays(session.board))
    print(f"picture: {save_png(image, args.out)}")
    return 0
