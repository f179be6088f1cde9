"""Abstraction curves of single shapes: what a person would draw, and nothing hidden."""

from __future__ import annotations

import numpy as np
import pytest
from _mjcf import free_bodies_scene

from squidgets3d.curves import abstraction_curves

HALF = np.array([0.1, 0.15, 0.2])


def _box_edges_of(points: np.ndarray, half: np.ndarray) -> set[tuple[int, int, int]]:
    """The box edges the points lie on, as (free axis, sign, sign); asserts every point does.

    Corners (on three faces) belong to three edges and are not counted.
    """
    edges = set()
    for p in points:
        on_face = np.isclose(np.abs(p), half, atol=1e-9)
        assert on_face.sum() >= 2, f"point {p} is not on a box edge"
        if on_face.sum() == 2:
            free = int(np.flatnonzero(~on_face)[0])
            fixed = [a for a in range(3) if a != free]
            edges.add((free, *(int(np.sign(p[a])) for a in fixed)))
    return edges


def test_box_from_a_corner_is_one_closed_hexagon_and_three_creases() -> None:
    scene = free_bodies_scene(
        '<body name="box"><freejoint/><geom type="box" size="0.1 0.15 0.2"/></body>'
    )
    curves = abstraction_curves(scene, [2.0, 2.5, 3.0])
    silhouettes = [c for c in curves if c.name.startswith("silhouette:")]
    creases = [c for c in curves if c.name.startswith("crease:")]
    assert len(silhouettes) == 1 and silhouettes[0].closed
    hexagon = silhouettes[0].world_points(scene.data)
    assert len(_box_edges_of(hexagon, HALF)) == 6
    # the visible creases: the three edges meeting at the corner nearest the eye, whole
    assert len(creases) == 3
    crease_edges: set[tuple[int, int, int]] = set()
    for c in creases:
        pts = c.world_points(scene.data)
        edges = _box_edges_of(pts, HALF)
        assert len(edges) == 1
        (free, _, _) = next(iter(edges))
        assert np.ptp(pts[:, free]) == pytest.approx(2 * HALF[free])
        crease_edges |= edges
    assert crease_edges == {(0, 1, 1), (1, 1, 1), (2, 1, 1)}


def test_capsule_side_on_gives_two_long_parallel_lines() -> None:
    limb = '<geom type="capsule" fromto="-0.3 0 0 0.3 0 0" size="0.05"/>'
    scene = free_bodies_scene(f'<body name="limb"><freejoint/>{limb}</body>')
    curves = abstraction_curves(scene, [0.0, -2.0, 0.0])
    lines = sorted(curves, key=len, reverse=True)[:2]
    for c in lines:
        pts = c.world_points(scene.data)
        direction = pts[-1] - pts[0]
        assert abs(direction[0]) >= 0.58  # the whole straight side, 0.6 m
        assert np.allclose(pts[:, 2], pts[0, 2], atol=1e-3)  # straight, along x
        assert abs(abs(pts[0, 2]) - 0.05) < 2e-3  # on the outline, a radius off the axis
    z = sorted(c.world_points(scene.data)[0, 2] for c in lines)
    assert z[0] < 0 < z[1]
    others = [c for c in curves if c not in lines]
    assert all(np.ptp(c.world_points(scene.data)[:, 0]) < 0.06 for c in others)  # the end arcs


def test_a_geom_hidden_behind_another_contributes_nothing() -> None:
    wall = (
        '<body name="wall" pos="0 -0.5 0"><freejoint/><geom type="box" size="0.5 0.05 0.5"/></body>'
    )
    ball = '<body name="ball"><freejoint/><geom type="sphere" size="0.1"/></body>'
    alone = free_bodies_scene(ball)
    assert any("ball" in c.name for c in abstraction_curves(alone, [0.0, -3.0, 0.0]))
    scene = free_bodies_scene(wall + ball)
    curves = abstraction_curves(scene, [0.0, -3.0, 0.0])
    ball_id = scene.id("body", "ball")
    assert curves and all(ball_id not in c.bodies for c in curves)
    # seen from the side, the ball is visible again
    assert any(ball_id in c.bodies for c in abstraction_curves(scene, [3.0, 0.0, 0.0]))


def test_sphere_is_one_closed_circle_of_its_radius_as_seen() -> None:
    scene = free_bodies_scene(
        '<body name="ball"><freejoint/><geom type="sphere" size="0.1"/></body>'
    )
    eye = np.array([0.0, -2.0, 0.5])
    (circle,) = abstraction_curves(scene, eye)
    assert circle.closed and circle.name == "silhouette:ball:0"
    pts = circle.world_points(scene.data)
    rays = (pts - eye) / np.linalg.norm(pts - eye, axis=1, keepdims=True)
    # every contour point is where the view ray grazes the sphere: ray distance to centre = r
    dist = np.linalg.norm(np.cross(rays, -eye), axis=1)
    assert np.allclose(dist, 0.1, atol=2e-3)  # the chord error of 15 degree facets
    steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert steps.max() <= 0.0105


@pytest.mark.parametrize("bad", [[1.0, 2.0], [np.nan, 0.0, 0.0], "eye"])
def test_bad_eye_is_a_clear_input_error(bad: object) -> None:
    from squidgets3d.errors import InputError

    scene = free_bodies_scene(
        '<body name="ball"><freejoint/><geom type="sphere" size="0.1"/></body>'
    )
    with pytest.raises(InputError, match="eye"):
        abstraction_curves(scene, bad)  # type: ignore[arg-type]


def test_bad_options_are_clear_input_errors() -> None:
    from squidgets3d.errors import InputError

    scene = free_bodies_scene(
        '<body name="ball"><freejoint/><geom type="sphere" size="0.1"/></body>'
    )
    with pytest.raises(InputError, match="kinds"):
        abstraction_curves(scene, [0, -2, 0], kinds=("outline",))  # type: ignore[arg-type]
    with pytest.raises(InputError, match="spacing"):
        abstraction_curves(scene, [0, -2, 0], spacing=0.0)
    with pytest.raises(InputError, match="ray_caster"):
        abstraction_curves(scene, [0, -2, 0], ray_caster="embree")  # type: ignore[arg-type]


def test_a_crease_running_along_a_silhouette_is_one_line() -> None:
    # a 3 mm thick plate seen from above the front: the top front edge (a crease) runs 3 mm
    # from the bottom front edge (a silhouette), as the two edges of the axe's blade do
    plate = '<body name="plate"><freejoint/><geom type="box" size="0.1 0.1 0.0015"/></body>'
    scene = free_bodies_scene(plate)
    curves = abstraction_curves(scene, [0.6, -1.0, 0.3])
    # every visible crease (top front and top right edges) runs 3 mm from a silhouette (the
    # bottom edges): each pair is drawn once, as the silhouette; the box test keeps the creases
    # that run alone
    assert not [c for c in curves if c.name.startswith("crease:")]
    silhouettes = [c for c in curves if c.name.startswith("silhouette:")]
    assert len(silhouettes) == 1 and silhouettes[0].closed
