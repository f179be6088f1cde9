"""Board, Bookmark, Chain: validation, immutable edits, chain paths and parameters, curves."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import scenes
from squidgets3d.bookmarks import (
    CANVAS_RGB,
    Board,
    Bookmark,
    Canvas,
    Chain,
    arc_midpoint,
    board_curves,
    board_item,
    board_overlays,
    joint_dofs,
)
from squidgets3d.errors import InputError
from squidgets3d.rendering import COLOURS

FAST = settings(max_examples=60, deadline=None)
seeds = st.integers(0, 2**32 - 1)
NQ = 49

A = Canvas("a", [0, 0, 1], [0, -1, 0], [0, 0, 1], (0.5, 0.4), ("root",))
B = Canvas("b", [1, 0, 1], [0, -1, 0], [0, 0, 1], (0.5, 0.4), ("root",))


def mark(name: str, x: float, canvas: str = "a", qpos: float = 0.0) -> Bookmark:
    pts = np.array([[x, 0.0, 0.97], [x, 0.0, 1.0], [x, 0.0, 1.03]])
    return Bookmark(name, canvas, pts, np.full(NQ, qpos), ("root",))


def board() -> Board:
    marks = (mark("m1", -0.1), mark("m2", 0.0), mark("m3", 0.1), mark("n1", 1.0, "b"))
    return Board((A, B), marks, (Chain("c1", "a", ("m1", "m2", "m3"), 0.25),))


def test_arc_midpoint_examples() -> None:
    np.testing.assert_array_equal(arc_midpoint(np.array([[1.0, 2.0, 3.0]])), [1, 2, 3])
    pts = np.array([[0.0, 0, 0], [3.0, 0, 0], [3.0, 1.0, 0]])
    np.testing.assert_allclose(arc_midpoint(pts), [2.0, 0, 0])
    np.testing.assert_allclose(arc_midpoint(np.zeros((4, 3))), [0, 0, 0])
    with_repeats = np.array([[0.0, 0, 0], [0.0, 0, 0], [2.0, 0, 0], [2.0, 0, 0]])
    np.testing.assert_allclose(arc_midpoint(with_repeats), [1.0, 0, 0])


@FAST
@given(seeds, st.integers(2, 12))
def test_arc_midpoint_is_halfway_by_arc_length(seed: int, k: int) -> None:
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1, 1, (k, 3))
    if rng.random() < 0.3:
        pts[rng.integers(1, k)] = pts[0]  # a repeated point somewhere
    mid = arc_midpoint(pts)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    if seg.sum() == 0:
        np.testing.assert_array_equal(mid, pts[0])
        return
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    # on the polyline, at half its length (a self-crossing polyline passes a point twice)
    at = []
    for i in range(k - 1):
        ab = pts[i + 1] - pts[i]
        if seg[i] == 0:
            continue
        t = float(np.clip((mid - pts[i]) @ ab / seg[i] ** 2, 0, 1))
        if np.linalg.norm(pts[i] + t * ab - mid) < 1e-12:
            at.append(cum[i] + t * seg[i])
    assert at, "the midpoint is not on the polyline"
    assert min(abs(a - cum[-1] / 2) for a in at) < 1e-12


@FAST
@given(seeds, st.integers(2, 6))
def test_chain_point_consistent_with_bookmark_parameters(seed: int, m: int) -> None:
    rng = np.random.default_rng(seed)
    xs = rng.uniform(-0.2, 0.2, m)
    if rng.random() < 0.2:
        xs[:] = 0.0  # every midpoint in one place: the parameter splits evenly
    names = tuple(f"m{i}" for i in range(m))
    marks = tuple(mark(n, x) for n, x in zip(names, xs, strict=True))
    b = Board((A,), marks, (Chain("c", "a", names),))
    params = b.bookmark_parameters("c")
    assert params.shape == (m,) and params[0] == 0.0 and params[-1] == 1.0
    assert np.all(np.diff(params) >= 0)
    for i, p in enumerate(params):
        if np.sum(np.isclose(params, p, atol=1e-12)) > 1:
            continue  # two bookmarks at one place on the path: either is right
        point = b.chain_point("c", p)
        assert (point.first == names[i] and point.weight == pytest.approx(0.0, abs=1e-9)) or (
            point.second == names[i] and point.weight == pytest.approx(1.0, abs=1e-9)
        )
    # between two bookmarks: the weight is the share of that segment
    for i in range(m - 1):
        if params[i + 1] - params[i] < 1e-6:
            continue
        for w in (0.25, 0.5, 0.9):
            point = b.chain_point("c", params[i] + w * (params[i + 1] - params[i]))
            assert (point.first, point.second) == (names[i], names[i + 1])
            assert point.weight == pytest.approx(w, abs=1e-9)


def test_chain_point_uses_the_chain_parameter_and_validates() -> None:
    b = board()
    point = b.chain_point("c1")  # parameter 0.25 of a path -0.1, 0, 0.1
    assert (point.first, point.second) == ("m1", "m2")
    assert point.weight == pytest.approx(0.5)
    np.testing.assert_allclose(b.path("c1")[:, 0], [-0.1, 0.0, 0.1])
    with pytest.raises(InputError, match=r"parameter must be in \[0, 1\]"):
        b.chain_point("c1", 1.5)
    with pytest.raises(InputError, match="unknown chain 'nope'"):
        b.chain_point("nope")


def test_bookmark_validation() -> None:
    with pytest.raises(InputError, match="bookmark name"):
        Bookmark("", "a", np.zeros((2, 3)), np.zeros(NQ), ("root",))
    with pytest.raises(InputError, match="points"):
        Bookmark("x", "a", np.zeros((2, 2)), np.zeros(NQ), ("root",))
    with pytest.raises(InputError, match="points"):
        Bookmark("x", "a", np.zeros((0, 3)), np.zeros(NQ), ("root",))
    with pytest.raises(InputError, match="finite"):
        Bookmark("x", "a", np.full((2, 3), np.nan), np.zeros(NQ), ("root",))
    with pytest.raises(InputError, match="qpos"):
        Bookmark("x", "a", np.zeros((2, 3)), np.array([0.0, np.inf]), ("root",))
    with pytest.raises(InputError, match="joints"):
        Bookmark("x", "a", np.zeros((2, 3)), np.zeros(NQ), ())


def test_chain_validation() -> None:
    with pytest.raises(InputError, match="chain name"):
        Chain("", "a", ("m1", "m2"))
    with pytest.raises(InputError, match="at least 2 distinct"):
        Chain("c", "a", ("m1",))
    with pytest.raises(InputError, match="at least 2 distinct"):
        Chain("c", "a", ("m1", "m2", "m1"))
    for p in (-0.1, 1.1, float("nan")):
        with pytest.raises(InputError, match="parameter"):
            Chain("c", "a", ("m1", "m2"), p)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Board((A, A)), "canvas names must be unique; 'a'"),
        (lambda: Board((A,), (mark("m", 0), mark("m", 0.1))), "bookmark names.*'m'"),
        (
            lambda: Board(
                (A,),
                (mark("m1", 0), mark("m2", 0.1)),
                (Chain("c", "a", ("m1", "m2")), Chain("c", "a", ("m2", "m1"))),
            ),
            "chain names.*'c'",
        ),
        (lambda: Board((A,), (mark("m", 0, "zz"),)), "bookmark 'm': unknown canvas 'zz'"),
        (
            lambda: Board((A,), (mark("m1", 0), mark("m2", 0.1)), (Chain("c", "q", ("m1", "m2")),)),
            "chain 'c': unknown canvas 'q'",
        ),
        (
            lambda: Board((A,), (mark("m1", 0),), (Chain("c", "a", ("m1", "m9")),)),
            "chain 'c': unknown bookmark 'm9'",
        ),
        (
            lambda: Board(
                (A, B), (mark("m1", 0), mark("n1", 1, "b")), (Chain("c", "a", ("m1", "n1")),)
            ),
            "bookmark 'n1' is on canvas 'b', not 'a'",
        ),
    ],
)
def test_board_validation_names_the_problem(make, message: str) -> None:
    with pytest.raises(InputError, match=message):
        make()


def test_edits_return_new_boards_and_validate() -> None:
    b = board()
    added = b.with_bookmark(mark("m4", 0.2))
    assert [m.name for m in added.bookmarks][-1] == "m4" and len(b.bookmarks) == 4
    with pytest.raises(InputError, match="'m1' appears twice"):
        b.with_bookmark(mark("m1", 0.2))
    with pytest.raises(InputError, match="unknown canvas"):
        b.with_bookmark(mark("m4", 0.2, "zz"))
    longer = b.with_chain(Chain("c1", "a", ("m3", "m1")))
    assert longer.chain("c1").bookmarks == ("m3", "m1") and len(longer.chains) == 1
    assert b.chain("c1").bookmarks == ("m1", "m2", "m3")
    assert b.without_chain("c1").chains == () and len(b.without_chain("c1").bookmarks) == 4
    hidden = b.with_canvas(A.with_visible(False))
    assert [c.name for c in hidden.visible_canvases()] == ["b"]
    assert [
        c.name
        for c in b.with_canvas(
            Canvas("z", [0, 0, 0], [0, 0, 1], [0, 1, 0], (1, 1), ("root",))
        ).canvases
    ] == ["a", "b", "z"]
    with pytest.raises(InputError, match="unknown bookmark"):
        b.without_bookmark("zz")
    with pytest.raises(InputError, match="unknown chain"):
        b.without_chain("zz")


def test_without_bookmark_drops_it_from_chains_and_removes_short_chains() -> None:
    b = board()
    one = b.without_bookmark("m2")
    assert [m.name for m in one.bookmarks] == ["m1", "m3", "n1"]
    assert one.chain("c1").bookmarks == ("m1", "m3")
    two = one.without_bookmark("m1")
    assert two.chains == ()
    assert [m.name for m in two.bookmarks] == ["m3", "n1"]
    untouched = b.without_bookmark("n1")
    assert untouched.chains == b.chains


def test_new_name_is_the_smallest_unused() -> None:
    b = board()
    assert b.new_name("m") == "m_1"
    b2 = b.with_bookmark(mark("m_1", 0.2)).with_bookmark(mark("m_3", 0.2))
    assert b2.new_name("m") == "m_2"
    assert Board((Canvas("c_1", [0, 0, 0], [0, 0, 1], [0, 1, 0], (1, 1), ("r",)),)).new_name(
        "c"
    ) == ("c_2")


def test_equality_is_bit_exact() -> None:
    b = board()
    copy = Board(
        tuple(Canvas(c.name, c.centre.copy(), c.normal.copy(), c.up.copy(), c.size, c.attributes)
              for c in b.canvases),
        tuple(Bookmark(m.name, m.canvas, m.points.copy(), m.qpos.copy(), m.joints)
              for m in b.bookmarks),
        tuple(Chain(c.name, c.canvas, c.bookmarks, c.parameter) for c in b.chains),
    )  # fmt: skip
    assert copy == b and not (copy != b)
    m = b.bookmarks[0]
    q = m.qpos.copy()
    q[3] = np.nextafter(q[3], 1.0)
    changed = Board(
        b.canvases, (Bookmark(m.name, m.canvas, m.points, q, m.joints), *b.bookmarks[1:]), b.chains
    )
    assert changed != b
    p = m.points.copy()
    p[1, 2] = np.nextafter(p[1, 2], 2.0)
    moved = Board(
        b.canvases, (Bookmark(m.name, m.canvas, p, m.qpos, m.joints), *b.bookmarks[1:]), b.chains
    )
    assert moved != b
    c = b.chains[0]
    assert b.with_chain(Chain(c.name, c.canvas, c.bookmarks, np.nextafter(0.25, 1.0))) != b
    canvas = b.canvases[0]
    nudged = Canvas(
        canvas.name,
        np.nextafter(canvas.centre, 2.0),
        canvas.normal,
        canvas.up,
        canvas.size,
        canvas.attributes,
    )
    assert not np.array_equal(nudged.centre, canvas.centre)
    assert b.with_canvas(nudged) != b
    assert b.with_canvas(A.with_visible(False)) != b
    assert b != "board"


def test_stored_arrays_are_immutable() -> None:
    m = board().bookmarks[0]
    with pytest.raises(ValueError):
        m.points[0, 0] = 1.0
    with pytest.raises(ValueError):
        m.qpos[0] = 1.0
    source = np.zeros(NQ)
    kept = Bookmark("k", "a", np.zeros((2, 3)), source, ("root",))
    source[0] = 5.0
    assert kept.qpos[0] == 0.0  # copied, not aliased


def test_board_curves_items_and_overlays_on_the_scene_model() -> None:
    model = scenes.load("axe_chopper").model
    b = board()
    curves = board_curves(b, model)
    assert [c.name for c in curves] == [
        "bookmark:m1",
        "bookmark:m2",
        "bookmark:m3",
        "bookmark:n1",
        "chain:c1",
    ]
    np.testing.assert_array_equal(curves[0].dofs, joint_dofs(model, ("root",)))
    np.testing.assert_array_equal(curves[-1].local_points, b.path("c1"))
    assert board_item("bookmark:m1") == ("bookmark", "m1")
    assert board_item("chain:c1") == ("chain", "c1")
    assert board_item("right_arm") is None
    hidden = b.with_canvas(A.with_visible(False))
    assert [c.name for c in board_curves(hidden, model)] == ["bookmark:n1"]

    overlays = board_overlays(b, highlight="bookmark:m2")
    frames = [o for o in overlays if o.rgb == CANVAS_RGB]
    assert len(frames) == 2 and all(o.closed for o in frames)
    assert sum(o.rgb == COLOURS["selected"] for o in overlays) == 1
    assert sum(o.rgb == COLOURS["bookmark"] for o in overlays) == 4  # 3 marks + 1 path
    ring = [o for o in overlays if o.rgb == COLOURS["stroke"]]
    assert len(ring) == 1
    np.testing.assert_allclose(ring[0].points[0], [-0.05, 0.0, 1.0], atol=1e-12)
    assert len(board_overlays(hidden)) == 2  # the frame of b and its one bookmark
