"""`squidgets3d match`: which curve of a file a stroke selects, as JSON.

Input formats (see docs/matching.md):
  STROKE.json  {"points": [[x, y, z], ...], "times": [t, ...]}       ("times" optional, [s])
  CURVES.json  {"curves": [{"name": str, "points": [[x, y, z], ...], "closed": bool}, ...]}
Without CURVES.json the curves are a scene's (`--scene`, `--mjcf FILE`, `--keyframe`): its
rig curves and the abstraction curves seen from `--eye` (default: the default camera's).
Output: {"matches": [{"name", "index", "energy", "coverage", "transform"}, ...]}, best first.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from scenes import json_fields as fields
from squidgets3d import strict_json
from squidgets3d.cli._args import add_scene_arguments, scene_from_args, vector3
from squidgets3d.errors import MatchInputError
from squidgets3d.matching import PRESETS, MatchWeights, match_curves


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "match",
        help="match a stroke against curves, print the matches as JSON",
        description=(
            "Match a 3D stroke against curves with the perceptual curve matcher and print "
            '{"matches": [{"name", "index", "energy", "coverage", "transform"}]} best first. '
            'STROKE.json holds {"points": [[x, y, z], ...]} (metres, optional "times" in '
            'seconds); CURVES.json holds {"curves": [{"name", "points", "closed"}, ...]}.'
        ),
    )
    p.add_argument("stroke", type=Path, metavar="STROKE.json", help="the stroke")
    p.add_argument(
        "curves",
        type=Path,
        nargs="?",
        metavar="CURVES.json",
        help="the curves (default: the curves of --scene / --mjcf at --keyframe)",
    )
    add_scene_arguments(p)
    p.add_argument(
        "--preset",
        choices=PRESETS,
        default="one_stroke",
        help="workflow weights (default: one_stroke)",
    )
    p.add_argument(
        "--device",
        choices=("controller", "pen", "mouse"),
        default="controller",
        help="input device adjustment (default: controller)",
    )
    p.add_argument(
        "--top-k",
        type=_positive_int,
        default=None,
        metavar="K",
        help="print only the best K matches",
    )
    p.add_argument(
        "--eye",
        type=vector3,
        default=None,
        metavar="X,Y,Z",
        help="viewer eye position [m]: depth error then weighs less",
    )
    p.add_argument(
        "--all", action="store_true", help="keep matches above the rejection threshold too"
    )
    p.set_defaults(func=run)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return value


MAX_TIME = 1e9
"""Largest absolute stroke time [s] accepted."""


def _read_json(path: Path) -> Any:
    """The JSON value of `path`, read strictly (UTF-8, no NaN/Infinity, no duplicate keys)."""
    try:
        return strict_json.read_file(path)
    except strict_json.StrictJSONError as exc:
        raise MatchInputError(f"{path}: {strict_json.describe(exc)}") from None


def load_stroke(path: Path) -> list[tuple[float, float, float]]:
    """The stroke's points from STROKE.json, each within +-1000 m; ``times``, when present,
    must be one finite time per point [s], strictly increasing.

    Raises:
        MatchInputError: naming the file and the field (``points[3]``), what was received and
            what is valid.
    """
    data = _read_json(path)
    try:
        obj = fields.expect_object(data, "", required=("points",), optional=("times",))
        points = fields.points(obj["points"], "points")
        if "times" in obj:
            times = fields.array(obj["times"], "times", what="times [s]")
            if len(times) != len(points):
                raise fields.FieldError(
                    "times", f"expected one time per point ({len(points)}), got {len(times)}"
                )
            previous = -math.inf
            for i, t in enumerate(times):
                time = fields.number(t, f"times[{i}]", -MAX_TIME, MAX_TIME, what="a time [s]")
                if time <= previous:
                    raise fields.FieldError(
                        f"times[{i}]",
                        f"times must increase strictly; got {time!r} after {previous!r}",
                    )
                previous = time
    except fields.FieldError as exc:
        raise MatchInputError(f"{path}: {exc}") from None
    return points


def load_curves(path: Path) -> tuple[list[str], list[Any], list[bool]]:
    """Names, points (each within +-1000 m) and closed flags from CURVES.json.

    Raises:
        MatchInputError: naming the file and the field (``curves[2].points[0]``).
    """
    data = _read_json(path)
    names, points, closed = [], [], []
    try:
        obj = fields.expect_object(data, "", required=("curves",))
        entries = fields.array(obj["curves"], "curves", min_items=1, what="curves")
        for i, entry in enumerate(entries):
            where = f"curves[{i}]"
            item = fields.expect_object(
                entry, where, required=("points",), optional=("name", "closed")
            )
            names.append(fields.text(item.get("name", f"curve{i}"), f"{where}.name"))
            points.append(fields.points(item["points"], f"{where}.points", min_items=2))
            closed.append(fields.boolean(item.get("closed", False), f"{where}.closed"))
    except fields.FieldError as exc:
        raise MatchInputError(f"{path}: {exc}") from None
    return names, points, closed


def scene_curves(args: argparse.Namespace) -> tuple[list[str], list[Any], list[bool]]:
    """Names, world points and closed flags of the scene's rig and abstraction curves."""
    import numpy as np

    from squidgets3d.curves import abstraction_curves, rig_curves
    from squidgets3d.rendering import default_camera

    scene = scene_from_args(args)
    eye = args.eye if args.eye is not None else default_camera(scene).eye
    curves = [*rig_curves(scene), *abstraction_curves(scene, np.asarray(eye, dtype=float))]
    return (
        [c.name for c in curves],
        [c.world_points(scene.data) for c in curves],
        [bool(c.closed) for c in curves],
    )


def run(args: argparse.Namespace) -> int:
    stroke = load_stroke(args.stroke)
    if args.curves is not None:
        if args.mjcf is not None or args.keyframe is not None or args.sidecar is not None:
            raise MatchInputError(
                "give CURVES.json or a scene's curves (--mjcf, --keyframe), not both"
            )
        names, curves, closed = load_curves(args.curves)
    else:
        names, curves, closed = scene_curves(args)
    weights = MatchWeights.preset(args.preset, args.device)
    try:
        matches = match_curves(
            stroke,
            curves,
            closed=closed,
            weights=weights,
            eye=args.eye,
            top_k=args.top_k,
            max_energy=math.inf if args.all else None,
        )
    except MatchInputError as exc:  # e.g. a zero-length curve: name the file it came from
        files = {"stroke": args.stroke, "curves": args.curves}
        where = next((f for key, f in files.items() if str(exc).startswith(key)), None)
        if where is None:  # an option (--eye)
            raise
        raise MatchInputError(f"{where}: {exc}") from None
    out = {
        "matches": [
            {
                "name": names[m.index],
                "index": m.index,
                "energy": round(m.energy, 6),
                "coverage": round(m.coverage, 6),
                "transform": [[round(v, 9) for v in row] for row in m.transform.tolist()],
            }
            for m in matches
        ]
    }
    print(json.dumps(out, indent=2))
    return 0
