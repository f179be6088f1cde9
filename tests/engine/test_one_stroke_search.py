"""The one-stroke search's rule for rejecting a stroke (engine/_one_stroke.py): a stroke is
rejected only once every candidate's edit has been solved and none reaches it."""

from __future__ import annotations

import math
from dataclasses import replace

import mujoco
import numpy as np

import scenes
from squidgets3d.engine import Session
from squidgets3d.engine._one_stroke import OneStrokeSearch, chosen_first, rank
from squidgets3d.engine._synthesis import MOTION_COST, REACH_FLOOR, REACH_SHARE, reaches
from squidgets3d.polyline import polyline_length
from squidgets3d.solve import solve_curve_fit

EYE = np.array([2.0, -1.0, 1.6])
MM = 1e-3


def lifted_handle() -> tuple[Session, np.ndarray]:
    """A session on the axe scene (rig curves only) and the axe handle's curve at a pose
    the constraints allow with the axe lifted 20 cm: the stroke."""
    scene = scenes.load("axe_chopper")
    session = Session(scene, abstraction=False, eye=EYE)
    handle = next(c for c in session.curves if c.name == "rig:axe_handle")
    lift = np.array([0.0, 0.0, 0.2])
    result = solve_curve_fit(scene, handle, handle.world_points(scene.data) + lift)
    assert result.converged
    moved = mujoco.MjData(scene.model)
    moved.qpos[:] = result.q
    mujoco.mj_kinematics(scene.model, moved)
    return session, handle.world_points(moved)


def search_of(session: Session, candidates: int) -> OneStrokeSearch:
    ws = session.ws
    return OneStrokeSearch(
        ws.scene,
        ws.curves,
        ws.editor,
        disabled=frozenset(),
        eye=EYE,
        scratch=ws.scratch,
        candidates=candidates,
    )


def test_a_stroke_no_candidate_reaches_is_tried_on_the_rest_of_the_pool() -> None:
    """The stroke resembles the right leg's curve most (the pool says so, and only one
    candidate is solved): that edit cannot reach it, so before rejecting the stroke the
    search solves the other matches, and the axe handle's edit lands on it."""
    session, stroke = lifted_handle()
    ws = session.ws
    pool = ws.match(stroke, "one_stroke", top_k=12, max_energy=math.inf)
    names = [ws.curves[m.index].name for m in pool]
    leg = pool[names.index("rig:right_leg")]
    pool = [leg, *(m for m in pool if m is not leg)]
    before = ws.scene.data.qpos.copy()

    trials = search_of(session, candidates=1).trials(stroke, pool)

    best = trials[0]
    assert ws.curves[best.match.index].name == "rig:axe_handle"
    assert reaches(best.score, stroke) and best.score < 5 * MM
    legs = [t for t in trials if ws.curves[t.match.index].name == "rig:right_leg"]
    assert legs and all(not reaches(t.score, stroke) for t in legs)
    assert np.array_equal(ws.scene.data.qpos, before)  # the search never moves the scene


def test_curves_the_pool_left_out_are_solved_before_the_stroke_is_rejected() -> None:
    """A long move can leave the curve meant out of the pool (curves nearer the stroke
    match better). Here the pool holds only the legs' curves, whose edits cannot reach the
    lifted handle's stroke: before rejecting it the search matches the curves left out,
    and the handle's edit lands on it."""
    session, stroke = lifted_handle()
    ws = session.ws
    pool = ws.match(stroke, "one_stroke", top_k=12, max_energy=math.inf)
    legs = [m for m in pool if ws.curves[m.index].name in ("rig:left_leg", "rig:right_leg")]
    assert len(legs) == 2

    trials = search_of(session, candidates=1).trials(stroke, legs)

    best = trials[0]
    assert ws.curves[best.match.index].name == "rig:axe_handle"
    assert reaches(best.score, stroke) and best.score < 5 * MM
    tried = {ws.curves[t.match.index].name for t in trials}
    assert {"rig:left_leg", "rig:right_leg", "rig:axe_handle"} <= tried
    assert all(
        not reaches(t.score, stroke) for t in trials if "leg" in ws.curves[t.match.index].name
    )


def test_an_edit_that_reaches_the_stroke_is_chosen_over_one_that_moves_less() -> None:
    """The rank charges for moving the scene, so an edit that stops short of the stroke
    but barely moves anything can outrank one that lands on it. The stroke is rejected only
    when no edit reaches it: the one that reaches comes first."""
    session, stroke = lifted_handle()
    ws = session.ws
    pool = ws.match(stroke, "one_stroke", top_k=12, max_energy=math.inf)
    trials = search_of(session, candidates=2).trials(stroke, pool)
    lands, short = trials[0], trials[1]
    assert reaches(lands.score, stroke)
    # the second edit stopped 1 cm beyond reach and moved nothing: it ranks first
    threshold = max(REACH_SHARE * polyline_length(stroke), REACH_FLOOR)
    short = replace(short, score=threshold + 10 * MM, motion=0.0)
    lands = replace(lands, motion=(short.score - lands.score) / MOTION_COST + 1.0)
    assert rank(short) < rank(lands) and not reaches(short.score, stroke)

    assert chosen_first([short, lands], stroke) == [lands, short]
    # two that reach (or two that do not) keep the rank's order
    near = replace(short, score=lands.score)
    assert chosen_first([lands, near], stroke) == [near, lands]


def test_when_nothing_reaches_every_match_has_been_solved() -> None:
    """A stroke 1 m beside the character: every editable match of the pool was solved
    (each appears among the trials) before the search gives up."""
    session, stroke = lifted_handle()
    ws = session.ws
    far = stroke + np.array([0.0, 1.0, 0.0])
    pool = ws.match(far, "one_stroke", top_k=12, max_energy=math.inf)

    trials = search_of(session, candidates=1).trials(far, pool)

    assert trials and not reaches(trials[0].score, far)
    assert {t.match.index for t in trials} == {m.index for m in pool}
    assert all(t.outcome.status != "max_iters" for t in trials)


def test_each_trial_knows_how_much_of_the_scene_its_edit_moves() -> None:
    """A trial's motion is the RMS displacement of the bodies not welded to the world
    (the stump and the log stay out of it) between the pose before the stroke and the
    trial's solved pose, as MuJoCo's kinematics place them; the lifted handle's edit moves
    the axe 20 cm and the arms with it."""
    session, stroke = lifted_handle()
    ws = session.ws
    model = ws.scene.model
    pool = ws.match(stroke, "one_stroke", top_k=12, max_energy=math.inf)
    trials = search_of(session, candidates=3).trials(stroke, pool)

    movable = [b for b in range(model.nbody) if model.body_weldid[b] != 0]
    assert {model.body(b).name for b in range(1, model.nbody)} - {
        model.body(b).name for b in movable
    } == {"stump", "log"}
    data = mujoco.MjData(model)
    data.qpos[:] = ws.scene.data.qpos
    mujoco.mj_kinematics(model, data)
    before = data.xpos[movable].copy()
    for t in trials:
        data.qpos[:] = t.outcome.qpos
        mujoco.mj_kinematics(model, data)
        shift = np.linalg.norm(data.xpos[movable] - before, axis=1)
        assert math.isclose(t.motion, math.sqrt(float(np.mean(shift**2))), rel_tol=1e-9)
    best = trials[0]
    assert ws.curves[best.match.index].name == "rig:axe_handle"
    axe = model.body("axe").id
    data.qpos[:] = best.outcome.qpos
    mujoco.mj_kinematics(model, data)
    assert np.linalg.norm(data.xpos[axe] - ws.scene.data.xpos[axe]) > 0.15
    assert 0.05 < best.motion < 0.2
