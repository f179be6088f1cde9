"""Feature lines of the tessellated surfaces seen from an eye: silhouettes, creases, boundaries.

Everything is computed in body frames: the eye is brought into each body's frame once, so no
vertex is transformed. Output is a set of line segments, each with the keys of its two end
nodes (shared by the segments that meet there, which is how they are chained), its two end
points and offset directions (for the visibility test), all in the body frame.

- Smooth silhouettes (occluding contours of smooth surfaces): the zero set of
  g = n . (p - eye) with g interpolated linearly from the corner normals inside each
  triangle (Hertzmann and Zorin 2000). Its nodes are the edge crossings.
- Sharp silhouettes: crease edges between a front- and a back-facing face.
- Creases: crease edges (normal discontinuities) with both faces front-facing.
- Boundaries: edges with a single face.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from squidgets3d.curves._surfaces import Surfaces

FeatureKind = str  # "silhouette" | "crease" | "boundary"


@dataclass(frozen=True, eq=False)
class Segments:
    """`n` feature segments: `keys (n, 2)` node keys, `points (n, 2, 3)` [m] and `offsets
    (n, 2, 3)` (unit directions off the surface) in the frame of body `face_body[face]`;
    `face (n,)` the face each lies on (for sharp edges: the front face)."""

    keys: np.ndarray
    points: np.ndarray
    offsets: np.ndarray
    face: np.ndarray

    @property
    def count(self) -> int:
        return int(self.keys.shape[0])


def eye_in_bodies(xpos: np.ndarray, xmat: np.ndarray, eye: np.ndarray) -> np.ndarray:
    """The eye (3,) [m, world] in every body's frame: (nbody, 3)."""
    rot = xmat.reshape(-1, 3, 3)
    eye_local: np.ndarray = np.einsum("bji,bj->bi", rot, eye[None, :] - xpos)
    return eye_local


def facing(surfaces: Surfaces, eye_local: np.ndarray) -> np.ndarray:
    """(f,) bool: the face's front (outward normal) side faces the eye."""
    e = eye_local[surfaces.face_body]
    front: np.ndarray = surfaces.face_dot - np.einsum("fd,fd->f", surfaces.face_normal, e) < 0.0
    return front


def smooth_silhouettes(surfaces: Surfaces, eye_local: np.ndarray) -> Segments:
    """Zero crossings of the interpolated g = n . (p - eye) inside each triangle."""
    e = eye_local[surfaces.face_body]
    g = surfaces.corner_dot - np.einsum("fkd,fd->fk", surfaces.corner_normals, e)
    pos = g > 0.0
    count = pos.sum(axis=1)
    faces = np.flatnonzero((count == 1) | (count == 2))
    if faces.size == 0:
        return _empty()
    gp, pp = g[faces], pos[faces]
    # edge k runs from corner k to k+1; the one edge whose ends agree is not crossed
    agree = pp == np.roll(pp, -1, axis=1)
    k_none = np.argmax(agree, axis=1)
    k1, k2 = (k_none + 1) % 3, (k_none + 2) % 3
    rows = np.arange(faces.size)
    corners = surfaces.corners[faces]
    normals = surfaces.corner_normals[faces]

    def crossing(k: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        kn = (k + 1) % 3
        ga, gb = gp[rows, k], gp[rows, kn]
        t = (ga / (ga - gb))[:, None]
        point = corners[rows, k] + t * (corners[rows, kn] - corners[rows, k])
        normal = normals[rows, k] + t * (normals[rows, kn] - normals[rows, k])
        edge = surfaces.face_edges[faces, k]
        key = np.where(surfaces.edge_smooth[edge], edge, surfaces.edges.shape[0] + 3 * faces + k)
        return key, point, normal

    key1, p1, n1 = crossing(k1)
    key2, p2, n2 = crossing(k2)
    offsets = np.stack([n1, n2], axis=1)
    offsets /= np.maximum(np.linalg.norm(offsets, axis=-1, keepdims=True), 1e-300)
    return Segments(
        keys=np.stack([key1, key2], axis=1),
        points=np.stack([p1, p2], axis=1),
        offsets=offsets,
        face=faces,
    )


def edge_features(surfaces: Surfaces, front: np.ndarray) -> dict[FeatureKind, Segments]:
    """Sharp silhouettes, visible-side creases and boundaries along mesh edges."""
    ef = surfaces.edge_faces
    inner = ef[:, 1] >= 0
    crease = inner & ~surfaces.edge_smooth
    f0, f1 = ef[:, 0], np.where(inner, ef[:, 1], ef[:, 0])
    front0, front1 = front[f0], front[f1]
    out: dict[FeatureKind, Segments] = {}
    base = surfaces.edges.shape[0] + 3 * surfaces.faces.shape[0]
    selections = {
        "silhouette": np.flatnonzero(crease & (front0 != front1)),
        "crease": np.flatnonzero(crease & front0 & front1),
        "boundary": np.flatnonzero(~inner),
    }
    for kind, edges in selections.items():
        if edges.size == 0:
            out[kind] = _empty()
            continue
        a, b = surfaces.edges[edges, 0], surfaces.edges[edges, 1]
        fa, fb = f0[edges], f1[edges]
        face = np.where(front[fa], fa, fb)
        offset = surfaces.face_normal[fa] + surfaces.face_normal[fb]
        if kind == "boundary":  # off the surface towards the side the eye sees
            offset = np.where(front[fa][:, None], 1.0, -1.0) * surfaces.face_normal[fa]
        offset /= np.maximum(np.linalg.norm(offset, axis=1, keepdims=True), 1e-300)
        out[kind] = Segments(
            keys=np.stack([base + a, base + b], axis=1),
            points=np.stack([surfaces.vertices[a], surfaces.vertices[b]], axis=1),
            offsets=np.stack([offset, offset], axis=1),
            face=face,
        )
    return out


def concatenate(parts: list[Segments]) -> Segments:
    parts = [p for p in parts if p.count]
    if not parts:
        return _empty()
    return Segments(
        keys=np.concatenate([p.keys for p in parts]),
        points=np.concatenate([p.points for p in parts]),
        offsets=np.concatenate([p.offsets for p in parts]),
        face=np.concatenate([p.face for p in parts]),
    )


def _empty() -> Segments:
    return Segments(
        keys=np.zeros((0, 2), dtype=np.intp),
        points=np.zeros((0, 2, 3)),
        offsets=np.zeros((0, 2, 3)),
        face=np.zeros(0, dtype=np.intp),
    )
