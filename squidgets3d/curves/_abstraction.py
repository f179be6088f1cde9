"""`abstraction_curves(scene, eye)`: the silhouettes, creases and boundaries a person sees.

Steps (each in its own module): the scene's drawable geoms are tessellated once, in body
frames (`_surfaces`); for the eye, feature segments are found (`_features`), chained,
resampled and tested for visibility by ray casting (`_pieces`), joined into the curves a
person would draw (`_join`) and bound to bodies with their attribute sets (`_attributes`).
Names are `<feature>:<body>[+<body>...]:<index>`, bodies in model order, the index counting
curves with the same feature and bodies, longest first.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Literal, get_args

import numpy as np
import numpy.typing as npt

from scenes import Scene
from squidgets3d.curves._attributes import body_attribute_sets, dofs_and_names
from squidgets3d.curves._features import (
    concatenate,
    edge_features,
    eye_in_bodies,
    facing,
    smooth_silhouettes,
)
from squidgets3d.curves._join import Joined, join_pieces
from squidgets3d.curves._model import SquidgetCurve
from squidgets3d.curves._pieces import visible_pieces
from squidgets3d.curves._surfaces import scene_surfaces
from squidgets3d.curves._visibility import RAY_CASTERS, Open3dOccluders, RayCaster, visible_mujoco
from squidgets3d.errors import InputError

FeatureKind = Literal["silhouette", "crease", "boundary"]
FEATURE_KINDS: tuple[str, ...] = get_args(FeatureKind)
DEFAULT_GROUPS = (0, 1, 2)  # the geom groups MuJoCo's viewer shows by default
_OPEN3D: dict[tuple[int, tuple[int, ...], float], Open3dOccluders] = {}


def _eye_position(eye: npt.ArrayLike) -> np.ndarray:
    """The eye position (3,) [m]: from a point, a (7,) pose (position, quaternion) or (4, 4)."""
    try:
        array = np.asarray(eye, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"eye: expected a position (3,) [m], got {eye!r}") from None
    if array.shape == (4, 4):
        array = array[:3, 3]
    elif array.shape == (7,):
        array = array[:3]
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise InputError(
            f"eye: expected a finite position (3,) [m], a pose (7,) or (4, 4); got {np.shape(eye)}"
        )
    return array


def abstraction_curves(
    scene: Scene,
    eye: npt.ArrayLike,
    *,
    kinds: Sequence[FeatureKind] = ("silhouette", "crease", "boundary"),
    spacing: float = 0.01,
    groups: Sequence[int] = DEFAULT_GROUPS,
    crease_angle: float = 40.0,
    min_length: float | None = None,
    attributes: Mapping[str, Sequence[str]] | None = None,
    ray_caster: RayCaster = "mujoco",
) -> tuple[SquidgetCurve, ...]:
    """The abstraction curves of `scene` in its current pose, seen from `eye` [m, world].

    Args:
        eye: the eye position (3,) [m]; a head pose (7,) (position, w x y z) or (4, 4) is
            accepted and only its position used (occluding contours depend on nothing else).
        kinds: which features: occluding contours, creases, open-mesh boundaries.
        spacing: about this far apart [m] are the points of each curve.
        groups: MuJoCo geom groups that are drawn (and occlude); geoms fixed to the world
            occlude but carry no curves (nothing could move them).
        crease_angle: [deg] mesh edges turning more than this are creases (primitives have
            exact creases: box edges, cylinder rims).
        min_length: shorter curves are dropped [m]; default 3 * spacing.
        attributes: per-body overrides of the attribute rule (`body -> group/joint names`).
        ray_caster: `mujoco` (`mj_multiRay`, exact geoms) or `open3d` (tessellation).

    Returns the curves (kind `abstraction`), silhouettes first, each pasted on its bodies.
    """
    position = _eye_position(eye)
    unknown = [k for k in kinds if k not in FEATURE_KINDS]
    if unknown:
        raise InputError(f"kinds: unknown {unknown}; known: {', '.join(FEATURE_KINDS)}")
    if not math.isfinite(spacing) or spacing <= 0.0:
        raise InputError(f"spacing: expected a positive length [m], got {spacing}")
    if not 0.0 < crease_angle < 180.0:
        raise InputError(f"crease_angle: expected degrees in (0, 180), got {crease_angle}")
    if ray_caster not in RAY_CASTERS:
        raise InputError(f"ray_caster: unknown {ray_caster!r}; known: {', '.join(RAY_CASTERS)}")
    groups = tuple(sorted({int(g) for g in groups}))
    min_len = 3.0 * spacing if min_length is None else float(min_length)
    surfaces = scene_surfaces(scene, groups, math.radians(crease_angle))
    model, data = scene.model, scene.data
    xpos, xmat = data.xpos, data.xmat
    eye_local = eye_in_bodies(xpos, xmat, position)
    front = facing(surfaces, eye_local)
    sharp = edge_features(surfaces, front)
    segments = {
        "silhouette": concatenate([smooth_silhouettes(surfaces, eye_local), sharp["silhouette"]]),
        "crease": sharp["crease"],
        "boundary": sharp["boundary"],
    }
    if ray_caster == "mujoco":

        def visible(targets: np.ndarray) -> np.ndarray:
            return visible_mujoco(model, data, position, targets, groups)
    else:
        key = (id(model), groups, round(crease_angle, 9))
        occluders = _OPEN3D.get(key)
        if occluders is None or occluders.model is not model:
            occluders = _OPEN3D[key] = Open3dOccluders(model, groups, math.radians(crease_angle))

        def visible(targets: np.ndarray) -> np.ndarray:
            return occluders.visible(data, position, targets)

    rule = _attribute_sets(scene, attributes)
    parent = model.body_parentid
    curves: list[SquidgetCurve] = []
    for kind in FEATURE_KINDS:
        if kind not in kinds:
            continue
        pieces = visible_pieces(kind, segments[kind], surfaces, xpos, xmat, visible, spacing)
        joined = join_pieces(pieces, surfaces, parent, tolerance=1.6 * spacing)
        curves.extend(_named_curves(scene, kind, joined, rule, min_len))
    return tuple(curves)


_RULES: dict[int, tuple[Scene, dict[int, tuple[int, ...]]]] = {}


def _attribute_sets(
    scene: Scene, overrides: Mapping[str, Sequence[str]] | None
) -> dict[int, tuple[int, ...]]:
    if overrides:
        return body_attribute_sets(scene, overrides)
    cached = _RULES.get(id(scene))
    if cached is None or cached[0] is not scene:
        cached = _RULES[id(scene)] = (scene, body_attribute_sets(scene))
    return cached[1]


def _named_curves(
    scene: Scene,
    kind: str,
    joined: list[Joined],
    rule: Mapping[int, tuple[int, ...]],
    min_length: float,
) -> list[SquidgetCurve]:
    model = scene.model
    made: dict[str, list[tuple[float, tuple[float, ...], Joined, np.ndarray, np.ndarray]]] = {}
    for curve in joined:
        world = curve.stacked("world")
        local = curve.stacked("local")
        bodies = curve.bodies()
        keep = np.ones(world.shape[0], dtype=bool)
        keep[1:] = np.linalg.norm(np.diff(world, axis=0), axis=1) > 1e-9
        world, local, bodies = world[keep], local[keep], bodies[keep]
        steps = np.linalg.norm(np.diff(world, axis=0), axis=1)
        length = float(steps.sum())
        if curve.closed:
            length += float(np.linalg.norm(world[-1] - world[0]))
        if world.shape[0] < 2 or length < min_length:
            continue
        label = "+".join(scene.model.body(int(b)).name or f"body{b}" for b in np.unique(bodies))
        made.setdefault(f"{kind}:{label}", []).append(
            (length, tuple(world[0].round(9)), curve, local, bodies)
        )
    out = []
    for label in sorted(made):
        entries = sorted(made[label], key=lambda e: (-round(e[0], 9), e[1]))
        for index, (_, _, curve, local, bodies) in enumerate(entries):
            joints = sorted({j for b in np.unique(bodies).tolist() for j in rule[b]})
            dofs, names = dofs_and_names(model, joints)
            out.append(
                SquidgetCurve(
                    name=f"{label}:{index}",
                    kind="abstraction",
                    bodies=bodies,
                    local_points=local,
                    dofs=dofs,
                    joint_names=names,
                    closed=curve.closed,
                )
            )
    return out
