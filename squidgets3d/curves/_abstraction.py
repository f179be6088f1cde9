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
import weakref
from collections.abc import Mapping, Sequence
from typing import Literal, get_args

import mujoco
import numpy as np
import numpy.typing as npt

from scenes import Scene
from squidgets3d.curves._attributes import attribute_names, body_attribute_sets, dofs_and_names
from squidgets3d.curves._features import (
    concatenate,
    edge_features,
    eye_in_bodies,
    facing,
    smooth_silhouettes,
)
from squidgets3d.curves._join import Joined, join_pieces
from squidgets3d.curves._model import SquidgetCurve
from squidgets3d.curves._pieces import Pieces, visible_pieces
from squidgets3d.curves._surfaces import Surfaces, scene_surfaces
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
    wanted = [k for k in FEATURE_KINDS if k in kinds]
    pieces = visible_pieces(
        [segments[k] for k in wanted],
        [k == "silhouette" for k in wanted],
        surfaces,
        xpos,
        xmat,
        visible,
        spacing,
        shadowed=(wanted.index("crease"), wanted.index("silhouette"))
        if {"crease", "silhouette"} <= set(wanted)
        else None,
    )
    joined = join_pieces(pieces, surfaces, model.body_parentid, tolerance=1.6 * spacing)
    return _named_curves(scene, surfaces, wanted, pieces, joined, rule, min_len)


class _Rule:
    """The attribute rule of one scene: joints per body, and dofs per set of bodies (cached)."""

    def __init__(self, scene: Scene, overrides: Mapping[str, Sequence[str]] | None) -> None:
        self.scene = scene
        self.joints = body_attribute_sets(scene, overrides)
        self._sets: dict[tuple[int, ...], tuple[np.ndarray, tuple[str, ...]]] = {}

    def attributes(self, bodies: tuple[int, ...]) -> tuple[np.ndarray, tuple[str, ...]]:
        """(dofs, joint names) a curve on `bodies` may change."""
        found = self._sets.get(bodies)
        if found is None:
            joints = sorted({j for b in bodies for j in self.joints[b]})
            dofs, names = dofs_and_names(self.scene.model, joints)
            dofs.setflags(write=False)
            found = self._sets[bodies] = (dofs, names)
        return found


_RULES: weakref.WeakKeyDictionary[Scene, _Rule] = weakref.WeakKeyDictionary()


def _attribute_sets(scene: Scene, overrides: Mapping[str, Sequence[str]] | None) -> _Rule:
    if overrides:
        return _Rule(scene, overrides)
    rule = _RULES.get(scene)
    if rule is None:
        rule = _RULES[scene] = _Rule(scene, None)
    return rule


def _named_curves(
    scene: Scene,
    surfaces: Surfaces,
    kinds: list[str],
    pieces: Pieces,
    joined: list[Joined],
    rule: _Rule,
    min_length: float,
) -> tuple[SquidgetCurve, ...]:
    """Name, bind and order the joined curves; drop those shorter than `min_length` [m]."""
    model = scene.model
    if not joined:
        return ()
    sizes = np.array([c.indices.size for c in joined])
    idx_all = np.concatenate([c.indices for c in joined])
    first = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    world = pieces.world[idx_all]
    step = np.linalg.norm(np.diff(world, axis=0), axis=1)
    starts_curve = np.zeros(idx_all.size, dtype=bool)
    starts_curve[first] = True
    keep = starts_curve.copy()
    keep[1:] |= step > 1e-9
    step = np.concatenate([[0.0], step])
    step[starts_curve] = 0.0
    step[~keep] = 0.0
    curve_of = np.repeat(np.arange(len(joined)), sizes)
    length = np.bincount(curve_of, weights=step, minlength=len(joined))
    count = np.bincount(curve_of, weights=keep, minlength=len(joined)).astype(int)
    last = first + sizes - 1
    closed = np.array([c.closed for c in joined], dtype=bool)
    length[closed] += np.linalg.norm(world[last[closed]] - world[first[closed]], axis=1)
    idx_kept = idx_all[keep]
    kept_first = np.concatenate([[0], np.cumsum(count)[:-1]])
    made: dict[
        tuple[int, str], list[tuple[float, tuple[float, ...], bool, np.ndarray, tuple[int, ...]]]
    ] = {}
    run_body = surfaces.geom_body[pieces.geom].tolist()
    for i, curve in enumerate(joined):
        if count[i] < 2 or length[i] < min_length:
            continue
        idx = idx_kept[kept_first[i] : kept_first[i] + count[i]]
        body_set = tuple(sorted({run_body[r] for r in curve.runs}))
        label = "+".join(_body_name(model, b) for b in body_set)
        made.setdefault((curve.kind, label), []).append(
            (
                float(length[i]),
                tuple(world[first[i]].round(9).tolist()),
                curve.closed,
                idx,
                body_set,
            )
        )
    out = []
    for kind, label in sorted(made, key=lambda k: (k[0], k[1])):
        entries = sorted(made[(kind, label)], key=lambda e: (-round(e[0], 9), e[1]))
        for index, (_, _, is_closed, idx, body_set) in enumerate(entries):
            bodies = pieces.body[idx]
            dofs, names = rule.attributes(body_set)
            out.append(
                SquidgetCurve(
                    name=f"{kinds[kind]}:{label}:{index}",
                    kind="abstraction",
                    bodies=bodies,
                    local_points=pieces.local[idx],
                    dofs=dofs,
                    joint_names=names,
                    closed=bool(is_closed),
                    attributes=attribute_names(scene, names),
                )
            )
    return tuple(out)


def _body_name(model: mujoco.MjModel, body: int) -> str:
    return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body) or f"body{body}"
