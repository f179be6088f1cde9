"""The drawable surfaces of a scene: every source geom tessellated once, in its body's frame.

A `Surfaces` holds all triangles of the geoms that can carry abstraction curves (visible
groups, movable bodies, a surface type), concatenated, with the edge table that feature
extraction needs. Positions and normals are in the frame of the body each geom is fixed to,
so they stay valid for every pose: only the eye has to be brought into the body frames.
"""

from __future__ import annotations

import logging
import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from scenes import Scene
from squidgets3d.curves._tessellate import SUPPORTED_TYPES, tessellate_geom
from squidgets3d.errors import InputError

logger = logging.getLogger(__name__)

VISIBILITY_MARGIN = 0.001  # [m] added to a geom's chord error when testing visibility


@dataclass(frozen=True, eq=False)
class Surfaces:
    """All source triangles of a scene; everything in the owning body's frame [m].

    Per vertex `(v,)`: `vertex_body`. Per face `(f,)`: `face_body`, `face_geom` (index into
    `geoms`), `face_part`, `face_margin` [m]; `corners (f, 3, 3)` corner positions,
    `corner_normals (f, 3, 3)`, `corner_dot (f, 3)` = normal . position, `face_normal (f, 3)`,
    `face_dot (f,)` = normal . centroid. Edges `(e, 2)` vertex pairs with `edge_faces (e, 2)`
    (-1: boundary) and `edge_smooth (e,)` (same corner normals on both sides); `face_edges
    (f, 3)`: edge k of a face runs from its corner k to corner k+1.
    """

    geoms: np.ndarray  # (g,) MuJoCo geom ids that are sources
    geom_body: np.ndarray  # (g,) body id of each source geom
    geom_radius: np.ndarray  # (g,) [m] radius of capsules/cylinders, else 0
    geom_margin: np.ndarray  # (g,) [m] how far off the surface visibility is tested
    vertices: np.ndarray
    vertex_body: np.ndarray
    faces: np.ndarray
    face_body: np.ndarray
    face_geom: np.ndarray
    face_part: np.ndarray
    face_margin: np.ndarray
    corners: np.ndarray
    corner_normals: np.ndarray
    corner_dot: np.ndarray
    face_normal: np.ndarray
    face_dot: np.ndarray
    edges: np.ndarray
    edge_faces: np.ndarray
    edge_smooth: np.ndarray
    face_edges: np.ndarray


def source_geoms(
    model: mujoco.MjModel, groups: Sequence[int], occluders: bool = False
) -> np.ndarray:
    """Geoms that carry curves: in `groups`, visible (alpha > 0), a surface type, movable.

    With `occluders`, every visible geom that can hide something: static ones and planes too.
    """
    wanted = {int(g) for g in groups}
    plane = int(mujoco.mjtGeom.mjGEOM_PLANE)
    out = []
    for g in range(model.ngeom):
        if int(model.geom_group[g]) not in wanted or model.geom_rgba[g, 3] <= 0.0:
            continue
        gtype = int(model.geom_type[g])
        if gtype not in SUPPORTED_TYPES and not (occluders and gtype == plane):
            continue
        if not occluders and int(model.body_weldid[model.geom_bodyid[g]]) == 0:
            continue  # fixed to the world: nothing a manipulation could move
        out.append(g)
    return np.array(out, dtype=np.intp)


def _quat_matrix(quat: np.ndarray) -> np.ndarray:
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    return mat.reshape(3, 3)


def build_surfaces(
    model: mujoco.MjModel, groups: Sequence[int], crease_angle: float, *, occluders: bool = False
) -> Surfaces:
    """Tessellate every source geom (or occluder) of `model` into one `Surfaces`."""
    geoms = source_geoms(model, groups, occluders)
    if geoms.size == 0:
        raise InputError(
            f"no geom can carry curves in groups {tuple(groups)}: every visible geom is fixed "
            "to the world or has no surface"
        )
    verts, faces, normals, parts, margins, fgeom, vbody = [], [], [], [], [], [], []
    radius = np.zeros(geoms.size)
    offset = 0
    for index, g in enumerate(geoms.tolist()):
        t = tessellate_geom(model, g, crease_angle)
        rot = _quat_matrix(model.geom_quat[g])
        pos = model.geom_pos[g]
        verts.append(t.vertices @ rot.T + pos)
        normals.append(t.normals @ rot.T)
        faces.append(t.faces + offset)
        parts.append(t.part)
        margins.append(np.full(t.faces.shape[0], t.chord + VISIBILITY_MARGIN))
        fgeom.append(np.full(t.faces.shape[0], index, dtype=np.intp))
        vbody.append(np.full(t.vertices.shape[0], int(model.geom_bodyid[g]), dtype=np.intp))
        if int(model.geom_type[g]) in (
            int(mujoco.mjtGeom.mjGEOM_CAPSULE),
            int(mujoco.mjtGeom.mjGEOM_CYLINDER),
        ):
            radius[index] = float(model.geom_size[g, 0])
        offset += t.vertices.shape[0]
    vertices = np.vstack(verts)
    face = np.vstack(faces)
    corner_normals = np.concatenate(normals)
    vertex_body = np.concatenate(vbody)
    corners = vertices[face]
    cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    face_normal = cross / np.maximum(np.linalg.norm(cross, axis=1, keepdims=True), 1e-300)
    edges, edge_faces, face_edges = _edge_table(face)
    edge_smooth = _smooth_edges(face, corner_normals, edges, edge_faces)
    return Surfaces(
        geoms=geoms,
        geom_body=model.geom_bodyid[geoms].astype(np.intp),
        geom_radius=radius,
        geom_margin=np.array([float(m[0]) for m in margins]),
        vertices=vertices,
        vertex_body=vertex_body,
        faces=face,
        face_body=vertex_body[face[:, 0]],
        face_geom=np.concatenate(fgeom),
        face_part=np.concatenate(parts),
        face_margin=np.concatenate(margins),
        corners=corners,
        corner_normals=corner_normals,
        corner_dot=np.einsum("fkd,fkd->fk", corner_normals, corners),
        face_normal=face_normal,
        face_dot=np.einsum("fd,fd->f", face_normal, corners.mean(axis=1)),
        edges=edges,
        edge_faces=edge_faces,
        edge_smooth=edge_smooth,
        face_edges=face_edges,
    )


def _edge_table(faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Undirected edges `(e, 2)`, their faces `(e, 2)` (-1 if none) and `face_edges (f, 3)`."""
    nf = faces.shape[0]
    half = np.stack([faces, np.roll(faces, -1, axis=1)], axis=-1).reshape(-1, 2)  # (3f, 2)
    key = np.sort(half, axis=1)
    edges, inverse = np.unique(key, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    face_edges = inverse.reshape(nf, 3)
    edge_faces = np.full((edges.shape[0], 2), -1, dtype=np.intp)
    order = np.argsort(inverse, kind="stable")
    sorted_edges = inverse[order]
    first = np.ones(order.size, dtype=bool)
    first[1:] = sorted_edges[1:] != sorted_edges[:-1]
    edge_faces[sorted_edges[first], 0] = order[first] // 3
    second = ~first
    # a third face on one edge (non-manifold) overwrites the second: treated as a crease
    edge_faces[sorted_edges[second], 1] = order[second] // 3
    counts = np.bincount(inverse, minlength=edges.shape[0])
    if np.any(counts > 2):
        logger.debug("%d non-manifold edges treated as creases", int(np.sum(counts > 2)))
    return edges, edge_faces, face_edges


def _smooth_edges(
    faces: np.ndarray, normals: np.ndarray, edges: np.ndarray, edge_faces: np.ndarray
) -> np.ndarray:
    """True where both faces of an edge have the same corner normals at its two vertices."""
    smooth = np.zeros(edges.shape[0], dtype=bool)
    inner = np.flatnonzero(edge_faces[:, 1] >= 0)
    f0, f1 = edge_faces[inner, 0], edge_faces[inner, 1]
    ok = np.ones(inner.size, dtype=bool)
    for end in (0, 1):
        v = edges[inner, end]
        k0 = np.argmax(faces[f0] == v[:, None], axis=1)
        k1 = np.argmax(faces[f1] == v[:, None], axis=1)
        n0 = normals[f0, k0]
        n1 = normals[f1, k1]
        ok &= np.einsum("ij,ij->i", n0, n1) > math.cos(math.radians(1.0))
    smooth[inner] = ok
    return smooth


# Per scene, by (sorted groups, crease angle rounded to 1e-9 rad).
_CACHE: weakref.WeakKeyDictionary[Scene, dict[tuple[tuple[int, ...], float], Surfaces]] = (
    weakref.WeakKeyDictionary()
)


def scene_surfaces(scene: Scene, groups: Sequence[int], crease_angle: float) -> Surfaces:
    """The scene's `Surfaces` for these options, built on first use and kept with the scene."""
    key = (tuple(sorted(int(g) for g in groups)), round(float(crease_angle), 9))
    per_scene = _CACHE.setdefault(scene, {})
    surfaces = per_scene.get(key)
    if surfaces is None:
        surfaces = per_scene[key] = build_surfaces(scene.model, key[0], crease_angle)
    return surfaces
