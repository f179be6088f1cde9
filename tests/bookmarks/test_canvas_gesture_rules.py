"""What a stroke on a canvas means (engine/_canvas_gesture.py), on the axe scene's canvas.

Bookmarks are short vertical ticks on the scene's canvas, 10 cm apart; strokes are drawn
in the canvas plane, exactly or with mid-air noise (about 1 cm along the view, 1 mm of
lateral tremor, seeded).
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

import scenes
from squidgets3d.bookmarks import Board, Bookmark, Canvas, Chain
from squidgets3d.engine._canvas_gesture import canvas_gesture
from squidgets3d.matching import MatchWeights

TICK_U = {"a": -0.1, "b": 0.0, "c": 0.1}
SEEDS = [1, 2, 3, 4, 5]


@cache
def scene():
    return scenes.load("axe_chopper")


@cache
def canvas() -> Canvas:
    return Canvas.from_spec(scene().definition.canvases[0])


def eye() -> np.ndarray:
    return canvas().centre + 1.2 * canvas().normal


def tick(u: float, v: float = 0.0, height: float = 0.06, n: int = 7) -> np.ndarray:
    return np.column_stack([np.full(n, u), np.linspace(v - height / 2, v + height / 2, n)])


def line(a: list[float], b: list[float], n: int = 40) -> np.ndarray:
    return np.linspace(a, b, n)


def zigzag(centre: list[float], across: int, half: float, extent: float, k: int = 5):
    """Back and forth k times across a line through `centre`: across=0 swings in u (over a
    vertical tick), across=1 in v (over a horizontal path)."""
    corners = []
    for i in range(k + 1):
        swing = -half if i % 2 == 0 else half
        along = -extent / 2 + extent * i / k
        p = [along, swing] if across == 1 else [swing, along]
        corners.append([centre[0] + p[0], centre[1] + p[1]])
    return np.concatenate([line(corners[i], corners[i + 1], 6) for i in range(k)])


@cache
def board(chained: bool = False) -> Board:
    poses = ("stance", "raise", "strike")
    b = Board.from_canvases([canvas()])
    for (name, u), pose in zip(TICK_U.items(), poses, strict=True):
        pts = canvas().from_plane(tick(u))
        b = b.with_bookmark(
            Bookmark(name, canvas().name, pts, scene().keyframe_qpos(pose), ("root",))
        )
    if chained:
        b = b.with_chain(Chain("ch", canvas().name, ("a", "b", "c")))
    return b


def world(uv: np.ndarray, seed: int | None = None) -> np.ndarray:
    """Plane coordinates to world points; with a seed, mid-air noise."""
    if seed is None:
        return canvas().from_plane(uv)
    rng = np.random.default_rng(seed)
    pts = canvas().from_plane(uv + rng.normal(0.0, 0.001, uv.shape))
    return pts + rng.normal(0.0, 0.01, (uv.shape[0], 1)) * canvas().normal


def gesture(uv: np.ndarray, *, chained: bool = False, click: bool = False, seed=None):
    return canvas_gesture(
        board(chained),
        canvas(),
        world(uv, seed),
        click=click,
        model=scene().model,
        eye=eye(),
        weights=MatchWeights.preset("select"),
    )


@pytest.mark.parametrize("seed", [None, *SEEDS])
@pytest.mark.parametrize(
    ("start", "end", "names"),
    [
        ([-0.15, 0.005], [0.05, -0.005], ("a", "b")),
        ([0.05, 0.01], [-0.15, 0.0], ("b", "a")),
        ([-0.15, -0.01], [0.15, 0.012], ("a", "b", "c")),
        ([0.16, 0.0], [-0.16, 0.01], ("c", "b", "a")),
        ([0.15, -0.02], [-0.05, 0.02], ("c", "b")),
    ],
)
def test_crossing_ticks_chains_them_in_crossing_order(start, end, names, seed) -> None:
    g = gesture(line(start, end), seed=seed)
    assert g is not None and g.kind == "chain"
    assert g.names == names


@pytest.mark.parametrize("seed", [None, *SEEDS])
@pytest.mark.parametrize(("name", "half"), [("a", 0.02), ("b", 0.02), ("c", 0.008)])
def test_zigzag_over_a_tick_deletes_it(name: str, half: float, seed) -> None:
    g = gesture(zigzag([TICK_U[name], 0.0], 0, half, 0.05), seed=seed)
    assert g is not None and (g.kind, g.names) == ("delete_bookmark", (name,))


@pytest.mark.parametrize("seed", [None, *SEEDS])
@pytest.mark.parametrize("u", [-0.05, 0.05])
def test_zigzag_over_a_chain_path_away_from_ticks_deletes_the_chain(u: float, seed) -> None:
    g = gesture(zigzag([u, 0.0], 1, 0.02, 0.03), chained=True, seed=seed)
    assert g is not None and (g.kind, g.names) == ("delete_chain", ("ch",))


@pytest.mark.parametrize("seed", [None, *SEEDS])
@pytest.mark.parametrize("name", ["a", "b", "c"])
def test_retracing_a_tick_restores_it(name: str, seed) -> None:
    # down the tick again, a little longer and sampled more densely than it was drawn
    uv = tick(TICK_U[name], 0.002, height=0.058, n=25)[::-1]
    for chained in (False, True):
        g = gesture(uv, chained=chained, seed=seed)
        assert g is not None and (g.kind, g.names) == ("restore", (name,))
        assert g.energy is not None and np.isfinite(g.energy)


@pytest.mark.parametrize("seed", [None, *SEEDS])
@pytest.mark.parametrize("name", ["a", "b", "c"])
def test_click_on_a_tick_restores_it(name: str, seed) -> None:
    uv = (
        np.array([[TICK_U[name] + 0.002, 0.01]] * 4)
        + np.array([[0.0, 0.0005]]) * np.arange(4)[:, None]
    )
    g = gesture(uv, click=True, seed=seed)
    assert g is not None and (g.kind, g.names) == ("restore", (name,))


@pytest.mark.parametrize("seed", [None, *SEEDS])
@pytest.mark.parametrize(("u", "parameter"), [(-0.05, 0.25), (0.05, 0.75), (0.062, 0.81)])
def test_tick_crossing_a_chain_path_scrubs_where_it_crosses(u, parameter, seed) -> None:
    g = gesture(tick(u, 0.0, height=0.04, n=9), chained=True, seed=seed)
    assert g is not None and (g.kind, g.names) == ("scrub", ("ch",))
    tolerance = 1e-9 if seed is None else 0.02
    assert g.parameter == pytest.approx(parameter, abs=tolerance)


@pytest.mark.parametrize("seed", [None, *SEEDS])
def test_slanted_tick_crossing_a_chain_path_scrubs_near_where_it_crosses(seed) -> None:
    # drawn up and to the right (53 degrees across the path), crossing it at u = -0.05
    # (parameter 0.25) and ending above u = -0.035 (0.325): a tick across the path, so the
    # parameter is where it crosses, not where it ends (which a stroke along the path sets)
    uv = line([-0.065, -0.02], [-0.035, 0.02], 9)
    g = gesture(uv, chained=True, seed=seed)
    assert g is not None and (g.kind, g.names) == ("scrub", ("ch",))
    assert g.parameter == pytest.approx(0.25, abs=1e-9 if seed is None else 0.02)


@pytest.mark.parametrize("seed", [None, *SEEDS])
@pytest.mark.parametrize("where", [[0.0, 0.14], [-0.18, -0.12], [0.2, 0.1]])
def test_new_tick_in_empty_space_is_a_bookmark_on_the_plane(where, seed) -> None:
    uv = tick(*where, n=10)
    for chained in (False, True):
        g = gesture(uv, chained=chained, seed=seed)
        assert g is not None and g.kind == "bookmark" and g.names == ()
        assert g.points is not None and g.points.shape == (10, 3)
        got, depth = canvas().plane_coords(g.points)
        np.testing.assert_allclose(depth, 0.0, atol=1e-12)
        want = canvas().plane_coords(world(uv, seed))[0]
        np.testing.assert_allclose(got, want, atol=1e-12)


@pytest.mark.parametrize("seed", [None, *SEEDS])
@pytest.mark.parametrize("where", [[0.0, 0.14], [0.05, 0.1], [-0.2, -0.15]])
def test_click_on_empty_canvas_does_nothing(where, seed) -> None:
    for chained in (False, True):
        assert gesture(np.array([where] * 3), chained=chained, click=True, seed=seed) is None


def test_gestures_only_see_their_own_canvas() -> None:
    other = Canvas("other", canvas().centre, canvas().normal, canvas().up, (0.5, 0.4), ("root",))
    b = board(True).with_canvas(other)
    g = canvas_gesture(
        b,
        other,
        world(line([-0.15, 0.0], [0.15, 0.0])),
        click=False,
        model=scene().model,
        eye=eye(),
        weights=MatchWeights.preset("select"),
    )
    assert g is not None and g.kind == "bookmark"


@pytest.mark.parametrize("seed", [None, *SEEDS])
@pytest.mark.parametrize("name", ["a", "b", "c"])
def test_zigzag_over_a_chained_tick_deletes_the_tick_not_the_chain(name: str, seed) -> None:
    g = gesture(zigzag([TICK_U[name], 0.0], 0, 0.02, 0.05), chained=True, seed=seed)
    assert g is not None and (g.kind, g.names) == ("delete_bookmark", (name,))


@pytest.mark.parametrize("seed", [None, *SEEDS])
@pytest.mark.parametrize(("u", "parameter"), [(-0.05, 0.25), (0.045, 0.725)])
def test_click_on_a_chain_path_between_ticks_scrubs_there(u, parameter, seed) -> None:
    g = gesture(np.array([[u, 0.002]] * 3), chained=True, click=True, seed=seed)
    assert g is not None and (g.kind, g.names) == ("scrub", ("ch",))
    tolerance = 1e-9 if seed is None else 0.02
    assert g.parameter == pytest.approx(parameter, abs=tolerance)
