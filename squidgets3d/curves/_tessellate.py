"""Triangle meshes of MuJoCo geoms in their geom frame, with per-corner normals.

Each tessellation is a welded, consistently oriented (counter-clockwise seen from outside)
triangle mesh: vertices `(v, 3)` [m] in the geom frame, faces `(f, 3)` vertex indices and
corner normals `(f, 3, 3)` (unit, outward). A vertex shared by faces with different corner
normals there lies on a crease (a cylinder's rim, a box edge). Smooth primitives carry their
exact analytic normals, so contours interpolated inside triangles are smooth curves.

`part` labels faces by the surface part a person sees separately on a limb: 0 for a geom
with a single part, 1 for the side of a capsule or cylinder and 2/3 for its two ends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from squidgets3d.errors import InputError

AROUND = 24  # segments around an axis: 15 degrees each
CAP_RINGS = 6  # rings over a quarter circle (capsule caps): 15 degrees each
SPHERE_RINGS = 12  # rings over a half circle (sphere, ellipsoid): 15 degrees each
_T = mujoco.mjtGeom
SUPPORTED_TYPES = {
    int(_T.mjGEOM_SPHERE): "sphere",
    int(_T.mjGEOM_CAPSULE): "capsule",
    int(_T.mjGEOM_ELLIPSOID): "ellipsoid",
    int(_T.mjGEOM_CYLINDER): "cylinder",
    int(_T.mjGEOM_BOX): "box",
    int(_T.mjGEOM_MESH): "mesh",
}


Profile = list[tuple[float, float, tuple[float, float], tuple[float, float], int]]


@dataclass(frozen=True, eq=False)
class Tessellation:
    """A geom's surface: `vertices (v, 3)` [m] and `normals (f, 3, 3)` in the geom frame.

    `chord` [m] bounds how far the triangles lie inside the true surface (0 for flat faces).
    """

    vertices: np.ndarray
    faces: np.ndarray  # (f, 3) int, counter-clockwise seen from outside
    normals: np.ndarray  # (f, 3, 3) unit corner normals
    part: np.ndarray  # (f,) int8
    chord: float


def _revolve(profile: Profile, around: int = AROUND) -> Tessellation:
    """Surface of revolution about z from a profile running from bottom (z low) to top.

    Profile entries: `(r, z, normal_below, normal_above, part_above)`; each normal is
    `(n_r, n_z)` in the meridian plane, used by the band below / above that ring (they
    differ on a rim). `r == 0` is a pole (one vertex). `part_above` labels the band above.
    """
    angles = np.arange(around) * (2.0 * math.pi / around)
    cos, sin = np.cos(angles), np.sin(angles)
    ring_start: list[int] = []
    verts: list[np.ndarray] = []
    count = 0
    for r, z, _, _, _ in profile:
        ring_start.append(count)
        if r == 0.0:
            verts.append(np.array([[0.0, 0.0, z]]))
            count += 1
        else:
            verts.append(np.column_stack([r * cos, r * sin, np.full(around, z)]))
            count += around
    vertices = np.vstack(verts)
    faces: list[list[int]] = []
    normals: list[np.ndarray] = []
    parts: list[int] = []

    def normal(nrz: tuple[float, float], i: int) -> np.ndarray:
        nr, nz = nrz
        n = np.array([nr * cos[i % around], nr * sin[i % around], nz])
        unit: np.ndarray = n / np.linalg.norm(n)
        return unit

    for k in range(len(profile) - 1):
        r0, _, _, up0, part = profile[k]
        r1, _, down1, _, _ = profile[k + 1]
        s0, s1 = ring_start[k], ring_start[k + 1]
        for i in range(around):
            j = (i + 1) % around
            if r0 == 0.0 and r1 == 0.0:
                continue
            if r0 == 0.0:
                face, nrm = (
                    [s0, s1 + i, s1 + j],
                    [normal(up0, i), normal(down1, i), normal(down1, j)],
                )
                f, n = _ccw_fix(face, np.array(nrm), vertices)
                faces.append(f)
                normals.append(n)
                parts.append(part)
                continue
            if r1 == 0.0:
                face, nrm = [s0 + i, s0 + j, s1], [normal(up0, i), normal(up0, j), normal(down1, i)]
                f, n = _ccw_fix(face, np.array(nrm), vertices)
                faces.append(f)
                normals.append(n)
                parts.append(part)
                continue
            a, b, c, d = s0 + i, s0 + j, s1 + j, s1 + i
            na, nb, nc, nd = normal(up0, i), normal(up0, j), normal(down1, j), normal(down1, i)
            for face, nrm in (([a, b, c], [na, nb, nc]), ([a, c, d], [na, nc, nd])):
                f, n = _ccw_fix(face, np.array(nrm), vertices)
                faces.append(f)
                normals.append(n)
                parts.append(part)
    return Tessellation(
        vertices=vertices,
        faces=np.array(faces, dtype=np.intp),
        normals=np.array(normals),
        part=np.array(parts, dtype=np.int8),
        chord=0.0,
    )


def _ccw_fix(
    face: list[int], normals: np.ndarray, vertices: np.ndarray
) -> tuple[list[int], np.ndarray]:
    """Orient a triangle so its geometric normal agrees with its corner normals."""
    p = vertices[face]
    geometric = np.cross(p[1] - p[0], p[2] - p[0])
    if float(geometric @ normals.sum(axis=0)) < 0.0:
        return [face[0], face[2], face[1]], normals[[0, 2, 1]]
    return face, normals


def _sphere_profile(rings: int) -> Profile:
    out = []
    for k in range(rings + 1):
        phi = -math.pi / 2 + math.pi * k / rings
        r, z = (0.0 if k in (0, rings) else math.cos(phi)), math.sin(phi)
        n = (math.cos(phi), math.sin(phi))
        out.append((r, z, n, n, 0))
    return out


def _chord(radius: float, step: float) -> float:
    """How far a chord across `step` [rad] of a circle of `radius` [m] lies inside it."""
    return radius * (1.0 - math.cos(step / 2.0)) * 2.0  # over a triangle, not just an edge


def sphere(radius: float) -> Tessellation:
    profile = [
        (r * radius, z * radius, n0, n1, p) for r, z, n0, n1, p in _sphere_profile(SPHERE_RINGS)
    ]
    t = _revolve(profile)
    return _with_chord(t, _chord(radius, math.pi / SPHERE_RINGS))


def ellipsoid(radii: np.ndarray) -> Tessellation:
    unit = _revolve(_sphere_profile(SPHERE_RINGS))
    scale = np.asarray(radii, dtype=float)
    normals = unit.normals / scale
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    return Tessellation(
        unit.vertices * scale,
        unit.faces,
        normals,
        unit.part,
        _chord(float(scale.max()), math.pi / SPHERE_RINGS),
    )


def capsule(radius: float, half_length: float) -> Tessellation:
    """Cylinder side (part 1) between two hemispherical caps (parts 2 below, 3 above)."""
    profile = []
    for k in range(CAP_RINGS + 1):  # bottom cap, pole to equator
        phi = -math.pi / 2 + (math.pi / 2) * k / CAP_RINGS
        r = 0.0 if k == 0 else radius * math.cos(phi)
        n = (math.cos(phi), math.sin(phi))
        profile.append((r, -half_length + radius * math.sin(phi), n, n, 2 if k < CAP_RINGS else 1))
    for k in range(CAP_RINGS + 1):  # top cap, equator to pole
        phi = (math.pi / 2) * k / CAP_RINGS
        r = 0.0 if k == CAP_RINGS else radius * math.cos(phi)
        n = (math.cos(phi), math.sin(phi))
        profile.append((r, half_length + radius * math.sin(phi), n, n, 3))
    return _with_chord(_revolve(profile), _chord(radius, math.pi / 2 / CAP_RINGS))


def cylinder(radius: float, half_length: float) -> Tessellation:
    """Side (part 1) with flat end discs (parts 2, 3); the rims are creases."""
    down, side, up = (0.0, -1.0), (1.0, 0.0), (0.0, 1.0)
    profile = [
        (0.0, -half_length, down, down, 2),
        (radius, -half_length, down, side, 1),
        (radius, half_length, side, up, 3),
        (0.0, half_length, up, up, 3),
    ]
    return _with_chord(_revolve(profile), _chord(radius, 2 * math.pi / AROUND))


def box(half: np.ndarray) -> Tessellation:
    h = np.asarray(half, dtype=float)
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float) * h
    quads = [  # (corner indices, outward normal); index = 4*(x>0) + 2*(y>0) + (z>0)
        ((0, 1, 3, 2), (-1, 0, 0)),
        ((4, 6, 7, 5), (1, 0, 0)),
        ((0, 4, 5, 1), (0, -1, 0)),
        ((2, 3, 7, 6), (0, 1, 0)),
        ((0, 2, 6, 4), (0, 0, -1)),
        ((1, 5, 7, 3), (0, 0, 1)),
    ]
    faces, normals = [], []
    for (a, b, c, d), n in quads:
        for tri in ((a, b, c), (a, c, d)):
            f, nn = _ccw_fix(list(tri), np.tile(np.array(n, float), (3, 1)), corners)
            faces.append(f)
            normals.append(nn)
    return Tessellation(
        corners, np.array(faces, dtype=np.intp), np.array(normals), np.zeros(12, dtype=np.int8), 0.0
    )


def mesh(vertices: np.ndarray, faces: np.ndarray, crease_angle: float) -> Tessellation:
    """A mesh's own triangles, welded, with normals smoothed across edges under `crease_angle`.

    The corner normal at vertex v of face f is the angle-weighted mean of the normals of the
    faces around v that turn less than `crease_angle` [rad] from f's normal.
    """
    v = np.asarray(vertices, dtype=float)
    key = np.round(v / 1e-7).astype(np.int64)
    _, first, weld = np.unique(key, axis=0, return_index=True, return_inverse=True)
    v = v[first]
    f = weld.reshape(-1)[np.asarray(faces, dtype=np.intp)]
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    if f.shape[0] == 0:
        raise InputError("mesh: no non-degenerate triangles")
    p = v[f]
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    fn = cross / np.maximum(np.linalg.norm(cross, axis=1, keepdims=True), 1e-300)
    angle = np.empty((f.shape[0], 3))
    for k in range(3):
        e1, e2 = p[:, (k + 1) % 3] - p[:, k], p[:, (k + 2) % 3] - p[:, k]
        cosang = np.einsum("ij,ij->i", e1, e2) / np.maximum(
            np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1), 1e-300
        )
        angle[:, k] = np.arccos(np.clip(cosang, -1.0, 1.0))
    around: list[list[int]] = [[] for _ in range(v.shape[0])]
    for face, corners in enumerate(f.tolist()):
        for k, vert in enumerate(corners):
            around[vert].append(face * 3 + k)
    cos_limit = math.cos(crease_angle)
    normals = np.empty((f.shape[0], 3, 3))
    for incident in around:
        if not incident:
            continue
        inc = np.array(incident)
        inc_faces, inc_corners = inc // 3, inc % 3
        n_inc = fn[inc_faces]
        w = angle[inc_faces, inc_corners]
        similar = (n_inc @ n_inc.T) >= cos_limit
        smooth = (similar * w[None, :]) @ n_inc
        smooth /= np.maximum(np.linalg.norm(smooth, axis=1, keepdims=True), 1e-300)
        normals[inc_faces, inc_corners] = smooth
    return Tessellation(v, f, normals, np.zeros(f.shape[0], dtype=np.int8), 0.0)


def _with_chord(t: Tessellation, chord: float) -> Tessellation:
    return Tessellation(t.vertices, t.faces, t.normals, t.part, chord)


def tessellate_geom(model: mujoco.MjModel, geom: int, crease_angle: float) -> Tessellation:
    """The surface of `geom` in its own frame; raises InputError for unsupported types."""
    gtype = int(model.geom_type[geom])
    size = model.geom_size[geom]
    if gtype == _T.mjGEOM_SPHERE:
        return sphere(float(size[0]))
    if gtype == _T.mjGEOM_CAPSULE:
        return capsule(float(size[0]), float(size[1]))
    if gtype == _T.mjGEOM_ELLIPSOID:
        return ellipsoid(size[:3])
    if gtype == _T.mjGEOM_CYLINDER:
        return cylinder(float(size[0]), float(size[1]))
    if gtype == _T.mjGEOM_BOX:
        return box(size[:3])
    if gtype == _T.mjGEOM_MESH:
        mid = int(model.geom_dataid[geom])
        adr, num = int(model.mesh_vertadr[mid]), int(model.mesh_vertnum[mid])
        fadr, fnum = int(model.mesh_faceadr[mid]), int(model.mesh_facenum[mid])
        return mesh(
            model.mesh_vert[adr : adr + num], model.mesh_face[fadr : fadr + fnum], crease_angle
        )
    if gtype == _T.mjGEOM_PLANE:  # only ever an occluder: a finite square (0 = 50 m)
        hx, hy = (float(v) if v > 0 else 50.0 for v in size[:2])
        quad = np.array([[-hx, -hy, 0.0], [hx, -hy, 0.0], [hx, hy, 0.0], [-hx, hy, 0.0]])
        up = np.tile([0.0, 0.0, 1.0], (2, 3, 1))
        return Tessellation(quad, np.array([[0, 1, 2], [0, 2, 3]]), up, np.zeros(2, np.int8), 0.0)
    raise InputError(
        f"geom {geom}: type {gtype} has no surface to draw; supported: "
        f"{', '.join(SUPPORTED_TYPES.values())}"
    )
