"""Canvas geometry: the plane frame, plane coordinates, projection, which strokes it takes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import scenes
from squidgets3d.bookmarks import Canvas, canvas_facing
from squidgets3d.bookmarks._canvas import MARGIN, NEAR_DISTANCE, ON_SHARE
from squidgets3d.errors import InputError

FAST = settings(max_examples=40, deadline=None)

coord = st.floats(-3.0, 3.0, allow_nan=False)
vec = st.tuples(coord, coord, coord)


@st.composite
def canvases(draw: st.DrawFn) -> Canvas:
    normal = np.array(draw(vec))
    up = np.array(draw(vec))
    if np.linalg.norm(normal) < 1e-2:
        normal = np.array([0.0, 0.0, 1.0])
    n = normal / np.linalg.norm(normal)
    if np.linalg.norm(up - (up @ n) * n) < 1e-2 * max(1.0, np.linalg.norm(up)):
        up = np.cross(n, [1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.cross(n, [0.0, 1.0, 0.0])
    size = (draw(st.floats(0.05, 2.0)), draw(st.floats(0.05, 2.0)))
    return Canvas("c", np.array(draw(vec)), normal, up, size, ("root",))


def test_frame_is_orthonormal_and_right_handed() -> None:
    c = Canvas("c", [0, 0, 1], [0, -2, 0], [0, 0.7, 5], (0.4, 0.3), ("root",))
    frame = np.stack([c.right, c.up, c.normal])
    np.testing.assert_allclose(frame @ frame.T, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(np.cross(c.right, c.up), c.normal, atol=1e-15)
    np.testing.assert_allclose(c.normal, [0, -1, 0])
    np.testing.assert_allclose(c.up, [0, 0, 1], atol=1e-15)  # orthogonalised against normal
    np.testing.assert_allclose(c.right, [1, 0, 0], atol=1e-15)  # viewer at -y looks along +y


@FAST
@given(canvases(), st.lists(st.tuples(coord, coord, coord), min_size=1, max_size=8))
def test_plane_coords_from_plane_round_trip(c: Canvas, pts: list) -> None:
    p = np.array(pts)
    uv, d = c.plane_coords(p)
    assert uv.shape == (len(pts), 2) and d.shape == (len(pts),)
    back = c.from_plane(uv) + d[:, None] * c.normal
    np.testing.assert_allclose(back, p, atol=1e-12)
    uv2, d2 = c.plane_coords(c.from_plane(uv))
    np.testing.assert_allclose(uv2, uv, atol=1e-12)
    np.testing.assert_allclose(d2, 0.0, atol=1e-12)


@FAST
@given(canvases(), st.lists(st.tuples(coord, coord, coord), min_size=1, max_size=8))
# found by hypothesis: an up 2e-12 off orthogonal was kept as it was (the tolerance was 1e-12)
@example(
    Canvas("c", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (2e-12, 1.0, 0.0), (1.0, 1.0), ("root",)),
    [(0.0, 1.0, 0.0)],
)
def test_project_is_idempotent_and_on_the_plane(c: Canvas, pts: list) -> None:
    p = np.array(pts)
    once = c.project(p)
    np.testing.assert_allclose(c.plane_coords(once)[1], 0.0, atol=1e-12)
    np.testing.assert_allclose(c.project(once), once, atol=1e-12)
    # orthogonal: the move is along the normal only, by the signed distance
    np.testing.assert_allclose(p - once, np.outer(c.plane_coords(p)[1], c.normal), atol=1e-12)


def _square(c: Canvas, n: int = 20, scale: float = 0.8) -> np.ndarray:
    w, h = c.size[0] / 2 * scale, c.size[1] / 2 * scale
    return np.column_stack([np.linspace(-w, w, n), np.linspace(-h, h, n)])


@FAST
@given(canvases(), st.floats(-NEAR_DISTANCE * 0.99, NEAR_DISTANCE * 0.99))
def test_takes_points_on_and_near_the_plane(c: Canvas, offset: float) -> None:
    uv = _square(c)
    assert c.takes(c.from_plane(uv))
    assert c.takes(c.from_plane(uv) + offset * c.normal)


@FAST
@given(canvases(), st.floats(NEAR_DISTANCE * 1.01, 5.0), st.sampled_from([-1.0, 1.0]))
def test_does_not_take_points_far_from_the_plane(c: Canvas, offset: float, side: float) -> None:
    assert not c.takes(c.from_plane(_square(c)) + side * offset * c.normal)


@FAST
@given(canvases(), st.floats(1.01, 4.0))
def test_does_not_take_points_outside_the_rectangle(c: Canvas, factor: float) -> None:
    w, h = c.size[0] / 2 + MARGIN, c.size[1] / 2 + MARGIN
    uv = np.column_stack([np.full(10, w * factor), np.linspace(-h, h, 10)])
    assert not c.takes(c.from_plane(uv))
    # inside the margin counts
    assert c.takes(c.from_plane(uv / factor * 0.999))


def test_takes_needs_the_share_inside() -> None:
    c = Canvas("c", [0, 0, 0], [0, 0, 1], [0, 1, 0], (0.4, 0.4), ("root",))
    n = 20
    inside = int(np.ceil(ON_SHARE * n))
    uv = np.zeros((n, 2))
    uv[inside:, 0] = 1.0  # far outside
    assert c.takes(c.from_plane(uv))
    uv[inside - 1, 0] = 1.0
    assert not c.takes(c.from_plane(uv))


def test_hidden_canvas_takes_nothing_and_compares_unequal() -> None:
    c = Canvas("c", [0, 0, 0], [0, 0, 1], [0, 1, 0], (0.4, 0.4), ("root",))
    hidden = c.with_visible(False)
    assert not hidden.takes(np.zeros((3, 3)))
    assert c.takes(np.zeros((3, 3)))
    assert hidden != c and hidden.with_visible(True) == c
    assert not c.takes(np.zeros((0, 3)))


def test_corners_counter_clockwise_from_the_front() -> None:
    c = Canvas("c", [1, 2, 3], [1, 1, 0], [0, 0, 1], (0.5, 0.2), ("root",))
    k = c.corners()
    uv, d = c.plane_coords(k)
    np.testing.assert_allclose(d, 0.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(uv), [[0.25, 0.1]] * 4, atol=1e-12)
    x, y = uv[:, 0], uv[:, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert area == pytest.approx(0.5 * 0.2)  # positive: counter-clockwise in (right, up)


def test_from_spec_of_the_axe_scene() -> None:
    spec = scenes.load("axe_chopper").definition.canvases[0]
    c = Canvas.from_spec(spec)
    assert c.name == spec.name and c.attributes == tuple(spec.attributes)
    np.testing.assert_allclose(np.linalg.norm(c.normal), 1.0)
    np.testing.assert_array_equal(c.centre, spec.centre)
    assert c == Canvas.from_spec(spec)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"name": ""}, "canvas name"),
        ({"centre": [0, 0, np.nan]}, "centre"),
        ({"centre": [0, 0]}, "centre"),
        ({"normal": [0, 0, 0]}, "normal"),
        ({"up": [0, 0, 2]}, "parallel"),
        ({"size": (0.4, 0.0)}, "size"),
        ({"size": (0.4,)}, "size"),
        ({"attributes": ()}, "attributes"),
    ],
)
def test_canvas_validation(kwargs: dict, message: str) -> None:
    args = {
        "name": "c",
        "centre": [0, 0, 0],
        "normal": [0, 0, 1],
        "up": [0, 1, 0],
        "size": (0.4, 0.3),
        "attributes": ("root",),
    }
    args.update(kwargs)
    with pytest.raises(InputError, match=message):
        Canvas(**args)


def test_canvas_arrays_are_read_only() -> None:
    c = Canvas("c", [0, 0, 0], [0, 0, 1], [0, 1, 0], (0.4, 0.3), ("root",))
    with pytest.raises(ValueError):
        c.centre[0] = 1.0


@pytest.mark.parametrize(
    ("eye", "target"),
    [([0, -2, 1.6], [0, 0, 1]), ([2, -1, 1.6], [0, 0, 1.2]), ([0.1, 0, 3], [0, 0, 0])],
)
def test_canvas_facing_faces_the_viewer_beside_the_target(eye: list, target: list) -> None:
    c = canvas_facing("new", eye, target, ("root",), distance=0.5, side=0.35)
    e, t = np.array(eye, float), np.array(target, float)
    view = (t - e) / np.linalg.norm(t - e)
    np.testing.assert_allclose(c.normal, -view, atol=1e-12)
    # right is the viewer's right: right, up, view-towards-the-eye is right-handed
    vertical = abs(view[2]) >= 0.95
    world_up = np.array([0.0, 1.0, 0.0]) if vertical else np.array([0.0, 0.0, 1.0])
    assert float(c.up @ world_up) > 0
    np.testing.assert_allclose(c.right, np.cross(view, c.up), atol=1e-12)
    offset = c.centre - e
    assert float(offset @ view) == pytest.approx(0.5)
    assert float(offset @ c.right) == pytest.approx(0.35)
    assert c.size == (0.4, 0.3)


def test_canvas_facing_rejects_eye_at_target() -> None:
    with pytest.raises(InputError, match="eye"):
        canvas_facing("new", [1, 1, 1], [1, 1, 1], ("root",))
