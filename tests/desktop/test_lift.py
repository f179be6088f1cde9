"""Mouse samples lifted to 3D (pure functions) and MuJoCo's ray cast agreeing with them."""

from __future__ import annotations

import mujoco
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import scenes
from squidgets3d.desktop import (
    StrokeLifter,
    ViewFrame,
    lift_sample,
    moving_bodies,
    nearest_curve,
    on_view_plane,
    surface_hit,
    view_frame,
)
from squidgets3d.rendering import default_camera

coordinate = st.floats(-3.0, 3.0, allow_nan=False)
fraction = st.floats(0.02, 0.98)


@st.composite
def views(draw: st.DrawFn) -> ViewFrame:
    eye = np.array([draw(coordinate) for _ in range(3)])
    forward = np.array([draw(st.floats(-1, 1)) for _ in range(3)])
    up = np.array([draw(st.floats(-1, 1)) for _ in range(3)])
    if np.linalg.norm(forward) < 0.1 or np.linalg.norm(np.cross(forward, up)) < 0.1:
        forward, up = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
    half = draw(st.floats(0.005, 0.05))
    return ViewFrame(
        eye=eye,
        forward=forward,
        up=up,
        near=draw(st.floats(0.01, 0.1)),
        bottom=-half,
        top=half,
        aspect=draw(st.floats(0.5, 2.5)),
        center=draw(st.floats(-0.2, 0.2)) * half,
    )


@settings(max_examples=200, deadline=None)
@given(views(), fraction, fraction, st.floats(0.2, 8.0), fraction, fraction)
def test_a_point_lifted_onto_the_view_plane_is_under_the_cursor_at_the_anchor_depth(
    view: ViewFrame, relx: float, rely: float, depth: float, ax: float, ay: float
) -> None:
    origin, direction = view.ray(ax, ay)
    anchor = origin + direction * depth / float(direction @ view.forward)
    origin, direction = view.ray(relx, rely)
    point = lift_sample(origin, direction, view.forward, hit=None, anchor=anchor)
    # under the cursor: it projects back to the same viewport point
    assert np.allclose(view.project(point[None, :])[0], [relx, rely], atol=1e-9)
    # on the view-facing plane through the anchor
    assert abs((point - view.eye) @ view.forward - depth) < 1e-9 * max(1.0, depth)


@settings(max_examples=100, deadline=None)
@given(views(), fraction, fraction, st.floats(0.2, 8.0))
def test_a_surface_hit_is_the_sample(
    view: ViewFrame, relx: float, rely: float, depth: float
) -> None:
    origin, direction = view.ray(relx, rely)
    hit = origin + direction * depth
    lifter = StrokeLifter()
    got = lifter.lift(view, relx, rely, hit=hit, curves=[], fallback=view.eye + view.forward)
    assert np.array_equal(got, hit)
    # the next sample off the character lies on the plane through that hit
    after = lifter.lift(view, 0.5, 0.5, hit=None, curves=[], fallback=view.eye + view.forward)
    assert abs((after - hit) @ view.forward) < 1e-9 * max(1.0, depth)


def test_off_the_character_a_stroke_follows_the_depth_of_the_nearest_curve() -> None:
    view = ViewFrame(eye=np.zeros(3), forward=[0, 1, 0], up=[0, 0, 1], near=0.05,
                     bottom=-0.02, top=0.02, aspect=1.0)  # fmt: skip
    slanted = np.array([[-0.5, 2.0, 0.0], [0.5, 4.0, 0.0]])  # receding to the right
    slanted = np.linspace(slanted[0], slanted[1], 50)
    far = np.linspace([-0.5, 9.0, 1.0], [0.5, 9.0, 1.0], 50)  # another curve, far away
    assert nearest_curve(*view.ray(0.45, 0.5), [far, slanted]) == 1
    lifter = StrokeLifter()
    depths = []
    for relx in np.linspace(0.3, 0.6, 7):
        point = lifter.lift(view, relx, 0.5, hit=None, curves=[far, slanted], fallback=view.up)
        depths.append(point[1])
        assert np.allclose(view.project(point[None, :])[0], [relx, 0.5], atol=1e-12)
    assert np.all(np.diff(depths) > 0), "deeper to the right, as the curve"
    lifter.begin()
    point = lifter.lift(view, 0.5, 0.5, hit=None, curves=[], fallback=np.array([0, 5.0, 0]))
    assert np.allclose(point, [0, 5.0, 0])


def test_an_anchor_behind_the_eye_is_refused() -> None:
    import pytest

    from squidgets3d.errors import InputError

    with pytest.raises(InputError, match="in front of the eye"):
        on_view_plane(np.zeros(3), [0, 1, 0], [0, 1, 0], [0, -1, 0])


def test_the_rays_are_the_ones_mujoco_casts() -> None:
    """`mjv_select`'s hit point projects back to the viewport point it was asked about."""
    scene = scenes.load("axe_chopper")
    model, data = scene.model, scene.data
    spec = default_camera(scene)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = spec.lookat
    camera.distance, camera.azimuth, camera.elevation = spec.distance, 120.0, -20.0
    option, mjv = mujoco.MjvOption(), mujoco.MjvScene(model, maxgeom=2000)
    mujoco.mjv_updateScene(model, data, option, None, camera, mujoco.mjtCatBit.mjCAT_ALL, mjv)
    aspect = 16 / 9
    view = view_frame(mjv, aspect)
    accept = moving_bodies(model)
    hits = 0
    for relx in np.linspace(0.3, 0.7, 9):
        for rely in np.linspace(0.2, 0.8, 9):
            hit = surface_hit(model, data, option, mjv, aspect, relx, rely, accept)
            if hit is None:
                continue
            hits += 1
            assert np.allclose(view.project(hit[None, :])[0], [relx, rely], atol=1e-6)
    assert hits >= 5, "the character is in view"
    # the floor and the stump are no surface to draw on
    floor = surface_hit(model, data, option, mjv, aspect, 0.5, 0.02, accept)
    assert floor is None
    assert not accept[0]


@settings(max_examples=100, deadline=None)
@given(views(), st.lists(st.tuples(fraction, fraction, st.floats(0.3, 6.0)), min_size=2,
                         max_size=8))  # fmt: skip
def test_highlights_pulled_towards_the_eye_cover_the_same_pixels(
    view: ViewFrame, samples: list[tuple[float, float, float]]
) -> None:
    from squidgets3d.desktop import pulled_toward
    from squidgets3d.rendering import Overlay

    points = []
    for relx, rely, depth in samples:
        origin, direction = view.ray(relx, rely)
        points.append(origin + direction * depth)
    overlay = Overlay(np.array(points), width=0.012)
    pulled = pulled_toward(overlay, view.eye, 0.15)
    assert np.allclose(view.project(pulled.points), view.project(overlay.points), atol=1e-9)
    before = np.linalg.norm(overlay.points - view.eye, axis=1)
    after = np.linalg.norm(pulled.points - view.eye, axis=1)
    assert np.allclose(before - after, np.minimum(0.15, before / 2))
