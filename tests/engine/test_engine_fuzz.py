"""Fuzzing the engine (issue 6, "Bad input"): hostile values at event construction, random
interleavings of controller samples, head samples and actions through a `Session`.

Every event either gives an `InputError` that leaves the session exactly as it was (records,
history, pose, workflow, disabled constraints, feedback), or is accepted, after which the
pose is finite and inside the joint limits, earlier records are untouched and, on the axe
scene, every edit holds the grips within 1 mm. Example counts are kept small: the whole
file runs in about 20 s on the shared 2-core machine.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import event as note
from hypothesis import strategies as st

import scenes
from squidgets3d.bookmarks import Canvas
from squidgets3d.engine import Session
from squidgets3d.errors import InputError
from squidgets3d.events import (
    ACTIONS,
    ACTIONS_WITH_ARGUMENT,
    BUTTONS,
    WORKFLOWS,
    ActionEvent,
    ControllerSample,
    HeadSample,
    Pose,
)

MM = 1e-3
LIMIT_TOL = 1e-6  # [rad or m] joint limits, as the solve keeps them
FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
SESSION = settings(
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

# ------------------------------------------------------------------ event construction
finite = st.floats(allow_nan=False, allow_infinity=False)
hostile_number = st.one_of(
    st.just(math.nan),
    st.just(math.inf),
    st.just(-math.inf),
    st.just(1e308),
    st.just(-1e300),
    st.just(1e400),  # inf
    st.just(2**70),
    st.just(-(2**64)),
    st.just(True),
    st.just(None),
    st.just("0.5"),
    st.just(b"1"),
    st.just(1j),
    st.just(np.float32(np.nan)),
    st.just(np.int64(2)),
    st.just(np.float64(-0.0)),
    finite,
    st.floats(),
)
# a one-element list is a wrong type for a scalar; inside a vector it makes a ragged list
hostile_scalar = st.one_of(hostile_number, st.just([0.5]))
hostile_vector = st.one_of(
    st.lists(hostile_number, min_size=0, max_size=5),
    st.lists(hostile_scalar, min_size=1, max_size=4),
    st.lists(finite, min_size=0, max_size=5),
    st.lists(st.floats(-2.0, 2.0), min_size=2, max_size=4),
    st.just(None),
    st.just("abc"),
    st.just({"x": 1.0}),
    st.just(np.zeros((2, 2))),
    st.just(np.array([1.0, 2.0, 3.0], dtype=object)),
    st.just(np.array([np.nan, 0.0, 0.0])),
    st.just([1e9, 0.0, 0.0]),
    st.just([0.0, 0.0, 0.0, 0.0]),
    st.just([2.0, 0.0, 0.0, 0.0]),
)
hostile_hand = st.one_of(
    st.sampled_from(["left", "right", "middle", "", "LEFT", None, 0, ["left"], b"left"])
)
hostile_buttons = st.one_of(
    st.frozensets(st.sampled_from(BUTTONS)),
    st.lists(st.sampled_from([*BUTTONS, "x", "", 3, None]), max_size=4),
    st.sampled_from(["a", b"a", None, 3, {"a": 1}, ("a", "a")]),
)
hostile_flag = st.sampled_from([True, False, np.True_, 1, 0, None, "true", 1.0])


def assert_clean(build: Any) -> Any:
    """Call `build()`: an InputError, or a value object (returned). Nothing else."""
    try:
        return build()
    except InputError:
        return None


def check_pose(pose: Pose) -> None:
    assert pose.position.shape == (3,) and pose.orientation.shape == (4,)
    assert np.all(np.isfinite(pose.position)) and np.all(np.abs(pose.position) <= 1000.0)
    assert abs(np.linalg.norm(pose.orientation) - 1.0) < 1e-12
    assert not pose.position.flags.writeable


@FAST
@given(position=hostile_vector, orientation=hostile_vector)
def test_pose_refuses_bad_values(position: Any, orientation: Any) -> None:
    pose = assert_clean(lambda: Pose(position, orientation))
    if pose is not None:
        check_pose(pose)


@FAST
@given(
    time=hostile_scalar,
    hand=hostile_hand,
    position=st.one_of(hostile_vector, st.just([0.1, 0.2, 1.0])),
    trigger=hostile_scalar,
    squeeze=hostile_scalar,
    buttons=hostile_buttons,
    stick=hostile_vector,
    valid=hostile_flag,
    grip=st.sampled_from([None, "pose", [0.0, 0.0, 1.0], 3]),
)
def test_controller_sample_refuses_bad_values(
    time: Any,
    hand: Any,
    position: Any,
    trigger: Any,
    squeeze: Any,
    buttons: Any,
    stick: Any,
    valid: Any,
    grip: Any,
) -> None:
    def build() -> ControllerSample:
        return ControllerSample(
            time=time,
            hand=hand,
            pose=Pose(position),
            trigger=trigger,
            squeeze=squeeze,
            buttons=buttons,
            thumbstick=stick,
            tracking_valid=valid,
            grip_pose=Pose([0.0, 0.0, 1.0]) if grip == "pose" else grip,
        )

    s = assert_clean(build)
    if s is None:
        return
    assert isinstance(s.time, float) and math.isfinite(s.time) and s.time >= 0.0
    assert s.hand in ("left", "right")
    check_pose(s.pose)
    for value in (s.trigger, s.squeeze):
        assert isinstance(value, float) and 0.0 <= value <= 1.0
    assert isinstance(s.buttons, frozenset) and s.buttons <= set(BUTTONS)
    assert all(isinstance(v, float) and -1.0 <= v <= 1.0 for v in s.thumbstick)
    assert isinstance(s.tracking_valid, bool)
    assert s.grip_pose is None or isinstance(s.grip_pose, Pose)


@FAST
@given(
    time=hostile_scalar,
    action=st.sampled_from([*ACTIONS, "jump", "", None, 3]),
    argument=st.sampled_from([None, "", "grips", "nope", *WORKFLOWS, "one stroke", 3, ["x"]]),
    head_pos=hostile_vector,
    head_valid=hostile_flag,
)
def test_action_and_head_refuse_bad_values(
    time: Any, action: Any, argument: Any, head_pos: Any, head_valid: Any
) -> None:
    a = assert_clean(lambda: ActionEvent(time=time, action=action, argument=argument))
    if a is not None:
        assert isinstance(a.time, float) and math.isfinite(a.time) and a.time >= 0.0
        assert a.action in ACTIONS
        if a.action in ACTIONS_WITH_ARGUMENT:
            assert isinstance(a.argument, str) and a.argument
        else:
            assert a.argument is None
        if a.action == "set_workflow":
            assert a.argument in WORKFLOWS
    h = assert_clean(lambda: HeadSample(time=time, pose=Pose(head_pos), tracking_valid=head_valid))
    if h is not None:
        assert math.isfinite(h.time) and h.time >= 0.0 and isinstance(h.tracking_valid, bool)
        check_pose(h.pose)


def test_ragged_position_is_an_input_error() -> None:
    with pytest.raises(InputError):
        Pose([[1.0, 2.0], [3.0]])  # type: ignore[list-item]


# ------------------------------------------------------------------ session invariants
@dataclass
class Snapshot:
    """Everything a refused event must leave as it was."""

    records: list[Any]
    history: tuple[int, bool, bool]
    qpos: np.ndarray
    workflow: str
    disabled: frozenset[str]
    feedback: Any

    @classmethod
    def of(cls, session: Session) -> Snapshot:
        h = session.history
        return cls(
            list(session.records),
            (len(h), h.can_undo, h.can_redo),
            session.qpos,
            session.workflow,
            session.disabled_constraints,
            session.feedback,
        )

    def assert_same(self, session: Session) -> None:
        assert len(session.records) == len(self.records)
        assert all(a is b for a, b in zip(session.records, self.records, strict=True))
        h = session.history
        assert (len(h), h.can_undo, h.can_redo) == self.history
        np.testing.assert_array_equal(session.qpos, self.qpos)
        assert session.workflow == self.workflow
        assert session.disabled_constraints == self.disabled
        assert session.feedback == self.feedback


def assert_pose_ok(model: mujoco.MjModel, qpos: np.ndarray, *, limits: bool = True) -> None:
    """Finite, and (with `limits`) every limited hinge/slide joint inside its range."""
    assert qpos.shape == (model.nq,) and np.all(np.isfinite(qpos)), qpos
    if not limits:
        return
    for j in range(model.njnt):
        if model.jnt_limited[j] and model.jnt_type[j] in (
            mujoco.mjtJoint.mjJNT_HINGE,
            mujoco.mjtJoint.mjJNT_SLIDE,
        ):
            lo, hi = model.jnt_range[j]
            v = qpos[model.jnt_qposadr[j]]
            assert lo - LIMIT_TOL <= v <= hi + LIMIT_TOL, (model.joint(j).name, v, lo, hi)


def feed_checked(
    session: Session, event: object, *, grips: bool = False, limits: bool = True
) -> bool:
    """Feed one event; True if accepted. Checks the invariants either way (the joint limits
    only with `limits`: a session may switch the joint_limits constraint off)."""
    before = Snapshot.of(session)
    try:
        new = session.feed(event)
    except InputError as exc:
        assert str(exc)  # a message that says something
        before.assert_same(session)
        return False
    assert session.records[: len(before.records)] == before.records
    assert session.records[len(before.records) :] == new
    assert_pose_ok(session.model, session.qpos, limits=limits)
    for record in new:
        assert_pose_ok(session.model, record.qpos_before, limits=limits)
        assert_pose_ok(session.model, record.qpos_after, limits=limits)
        if record.solve is not None:
            assert record.plausibility is not None
            assert math.isfinite(record.solve.fit_error) and math.isfinite(record.solve.fit_max)
            if grips and "grips" not in session.disabled_constraints:
                drift = record.plausibility.grip_drift
                assert drift and max(drift.values()) < 1 * MM, (record.kind, drift)
    return True


# One op of a random interleaving; `Clock` turns it into an event (or something that is not).
stroke_op = st.tuples(
    st.just("stroke"),
    st.sampled_from(["right", "left"]),
    st.sampled_from([12, 1, 40, 0, 3]),  # samples while pressed (0: press and release only)
    st.tuples(*[st.floats(-0.02, 0.02)] * 3),  # offset from the rig curve
    st.booleans(),  # a click: every sample at one point
    st.lists(st.sampled_from([True, False]), min_size=1, max_size=4),  # tracking pattern
)
op_strategy = st.one_of(
    st.tuples(
        st.just("ctrl"),
        st.sampled_from(["left", "right"]),
        st.sampled_from([0.0, 0.005, 0.011, 0.05, 0.3]),  # dt [s]; 0 repeats a time
        st.tuples(*[st.floats(-0.4, 0.4)] * 3),  # position around the curve
        st.sampled_from([0.0, 0.3, 0.4, 0.5, 0.6, 1.0]),  # trigger (hysteresis edges)
        st.sampled_from([0.0, 0.4, 0.5, 0.6, 1.0]),  # squeeze
        st.frozensets(st.sampled_from(BUTTONS), max_size=2),
        st.sampled_from([(0.0, 0.0), (0.9, 0.0), (-1.0, 0.5)]),
        st.booleans(),  # tracking valid
    ),
    stroke_op,
    st.tuples(st.just("head"), st.tuples(*[st.floats(-3.0, 3.0)] * 3), st.booleans()),
    st.tuples(
        st.just("action"),
        st.sampled_from(
            [
                ("undo", None),
                ("redo", None),
                ("next_candidate", None),
                ("deselect", None),
                *(("set_workflow", w) for w in WORKFLOWS),
                ("toggle_constraint", "joint_limits"),
                ("toggle_constraint", "grips"),
                ("toggle_constraint", "balance"),
                ("toggle_constraint", "no_such_constraint"),
                ("toggle_constraint", "Joint_Limits"),
                ("set_keyframe", "raise"),
                ("set_keyframe", "nope"),
                ("new_canvas", None),
                ("toggle_canvas", "poses"),
                ("toggle_canvas", "nope"),
                ("delete_bookmark", "bookmark_1"),
                ("delete_chain", "chain_1"),
            ]
        ),
    ),
    # a stroke on the axe scene's "poses" canvas: a tick, a line across it or a zig-zag
    st.tuples(
        st.just("canvas"),
        st.sampled_from(["tick", "across", "zigzag", "click"]),
        st.floats(-0.2, 0.2),
        st.floats(-0.15, 0.15),
    ),
    st.tuples(st.just("backwards"), st.sampled_from(["left", "right"]), st.floats(1e-6, 1.0)),
    st.tuples(st.just("junk"), st.sampled_from([None, "sample", 3, {"time": 1.0}, object()])),
)


CANVAS = Canvas.from_spec(scenes.load("axe_chopper").definition.canvases[0])


class Clock:
    """Turns ops into events with a global clock that never runs backwards (except on
    purpose), and per-hand last times."""

    def __init__(self, curve: np.ndarray) -> None:
        self.t = 0.0
        self.last: dict[str, float] = {}
        self.curve = curve

    def tick(self, dt: float) -> float:
        self.t += dt
        return self.t

    def sample(self, hand: str, t: float, pos: Any, trigger: float, **kw: Any) -> ControllerSample:
        s = ControllerSample(time=t, hand=hand, pose=Pose(pos), trigger=trigger, **kw)
        self.last[hand] = max(self.last.get(hand, 0.0), t)
        return s

    def events(self, op: tuple[Any, ...]) -> list[object]:
        kind = op[0]
        if kind == "ctrl":
            _, hand, dt, pos, trigger, squeeze, buttons, stick, valid = op
            base = self.curve[1]
            return [
                self.sample(
                    hand,
                    self.tick(dt),
                    base + np.asarray(pos),
                    trigger,
                    squeeze=squeeze,
                    buttons=buttons,
                    thumbstick=stick,
                    tracking_valid=valid,
                    grip_pose=Pose(base) if squeeze > 0.5 else None,
                )
            ]
        if kind == "stroke":
            _, hand, n, offset, click, tracking = op
            along = np.linspace(0.0, 1.0, max(n, 1))
            idx = np.clip(along * (len(self.curve) - 1), 0, len(self.curve) - 1)
            pts = np.array(
                [np.interp(idx, np.arange(len(self.curve)), self.curve[:, k]) for k in range(3)]
            ).T
            if click:
                pts = np.repeat(pts[:1], max(n, 1), axis=0)
            pts = pts + np.asarray(offset)
            out: list[object] = []
            for i in range(n):
                valid = tracking[i % len(tracking)]
                out.append(self.sample(hand, self.tick(0.011), pts[i], 1.0, tracking_valid=valid))
            if n == 0:  # pressed and released without one tracked sample
                out.append(self.sample(hand, self.tick(0.011), pts[0], 1.0, tracking_valid=False))
            out.append(self.sample(hand, self.tick(0.011), pts[-1], 0.0))
            return out
        if kind == "canvas":
            _, shape, u, v = op
            plane = {
                "tick": [[u - 0.02, v - 0.03], [u + 0.03, v + 0.04]],
                "across": [[-0.22, v], [0.22, v]],
                "zigzag": [[u + 0.03 * (-1) ** k, v - 0.04 + 0.016 * k] for k in range(6)],
                "click": [[u, v], [u, v]],
            }[shape]
            corners = np.asarray(plane, dtype=float)
            dense = np.concatenate(
                [np.linspace(a, b, 8, endpoint=False) for a, b in itertools.pairwise(corners)]
                + [corners[-1:]]
            )
            out = []
            for p in CANVAS.from_plane(dense) + 0.01 * CANVAS.normal:
                out.append(self.sample("right", self.tick(0.011), p, 1.0))
            out.append(self.sample("right", self.tick(0.011), p, 0.0))
            return out
        if kind == "head":
            _, pos, valid = op
            return [HeadSample(time=self.tick(0.011), pose=Pose(pos), tracking_valid=valid)]
        if kind == "action":
            name, arg = op[1]
            return [ActionEvent(time=self.tick(0.011), action=name, argument=arg)]
        if kind == "backwards":
            _, hand, back = op
            if hand not in self.last:
                return []
            t = max(self.last[hand] - back, 0.0)
            if t >= self.last[hand]:
                return []
            # not via self.sample: it must not move the hand's clock
            return [ControllerSample(time=t, hand=hand, pose=Pose([0.0, 0.0, 1.0]))]
        return [op[1]]


def lamp_session(hands: tuple[str, ...] = ("left", "right"), **kw: Any) -> Session:
    return Session(scenes.load("desk_lamp"), hands=hands, **kw)


@SESSION
@given(
    ops=st.lists(st.one_of(stroke_op, op_strategy), min_size=3, max_size=20),
    hands=st.sampled_from([("left", "right"), ("right",)]),
    workflow=st.sampled_from(WORKFLOWS),
)
def test_random_interleavings(
    ops: list[tuple[Any, ...]], hands: tuple[str, ...], workflow: str
) -> None:
    """On the axe scene: the desk lamp would be cheaper, but an edit there crashes in
    plausibility (see test_an_edit_on_the_desk_lamp_reports_plausibility)."""
    session = Session(
        scenes.load("axe_chopper"), hands=hands, workflow=workflow, eye=[2.0, -1.0, 1.6]
    )
    rig = next(c for c in session.curves if c.name == "rig:axe_handle")
    clock = Clock(rig.world_points(session.data))
    start, start_state = session.qpos, session.state
    limits = True  # until joint_limits is switched off
    for op in ops:
        for event in clock.events(op):
            grips = "grips" not in session.disabled_constraints
            accepted = feed_checked(session, event, limits=limits, grips=grips)
            limits = limits and "joint_limits" not in session.disabled_constraints
            if isinstance(event, ControllerSample) and event.hand not in hands:
                assert not accepted
            if op[0] in ("backwards", "junk"):
                assert not accepted
            if isinstance(event, ActionEvent) and event.action == "toggle_constraint":
                assert accepted == (event.argument in ("joint_limits", "grips", "balance"))
    for kind in sorted({r.kind for r in session.records}):
        note(f"record {kind}")
    # nothing was lost: undoing every edit gives the start pose back, bit for bit
    while session.history.can_undo:
        feed_checked(session, ActionEvent(time=clock.tick(0.01), action="undo"), limits=limits)
    np.testing.assert_array_equal(session.qpos, start)
    assert session.state.same_as(start_state)  # the board and the constraint settings too


def test_an_edit_on_the_desk_lamp_reports_plausibility() -> None:
    session = lamp_session()
    rig = next(c for c in session.curves if c.name == "rig:lamp_arm")
    pts = rig.world_points(session.data) + np.array([0.0, 0.0, 0.02])
    events: list[object] = [
        ControllerSample(time=0.01 * i, hand="right", pose=Pose(p), trigger=1.0)
        for i, p in enumerate(pts)
    ]
    events.append(ControllerSample(time=0.5, hand="right", pose=Pose(pts[-1])))
    (record,) = session.feed_all(events)
    assert record.plausibility is not None


def test_strokes_of_zero_one_and_many_samples_on_the_lamp() -> None:
    """0 tracked samples: no stroke, no record; 1 sample: a click (selects); 100 000
    samples: one stroke keeping every sample, matched from its 128-point subsample (in
    select_manipulate, so it selects)."""
    session = lamp_session(workflow="select_manipulate")
    rig = next(c for c in session.curves if c.name == "rig:lamp_arm")
    pts = rig.world_points(session.data)
    press = ControllerSample(
        time=0.0, hand="right", pose=Pose(pts[1]), trigger=1.0, tracking_valid=False
    )
    up = ControllerSample(time=0.01, hand="right", pose=Pose(pts[1]), tracking_valid=False)
    assert session.feed_all([press, up]) == [] and session.records == []
    (click,) = session.feed_all(
        [
            ControllerSample(time=0.1, hand="right", pose=Pose(pts[1]), trigger=1.0),
            ControllerSample(time=0.2, hand="right", pose=Pose(pts[1])),
        ]
    )
    assert click.kind == "select" and click.stroke is not None and click.stroke.click
    assert len(click.stroke) == 1 and click.curve is not None
    session.feed(ActionEvent(time=0.3, action="deselect"))
    n = 100_000  # at 50 kHz: 2 s of event time, 60 live-match refreshes
    along = np.linspace(0.0, 1.0, n)[:, None]
    line = pts[1] + along * (pts[2] - pts[1]) + np.array([0.0, 0.0, 0.03]) * along
    t0 = 1.0
    events = [
        ControllerSample(time=t0 + 2e-5 * i, hand="right", pose=Pose(p), trigger=1.0)
        for i, p in enumerate(line)
    ]
    events.append(ControllerSample(time=t0 + 2e-5 * n, hand="right", pose=Pose(line[-1])))
    (edit,) = session.feed_all(events)
    assert edit.stroke is not None and len(edit.stroke) == n and not edit.stroke.click
    assert edit.kind in ("select", "nothing_selected")
    np.testing.assert_array_equal(edit.stroke.points, line)
    assert_pose_ok(session.model, session.qpos)
    assert session.records[0] is click


def test_refused_events_in_the_middle_of_a_stroke_keep_it() -> None:
    """A bad event while drawing (backwards, unknown hand, junk, unknown constraint) is
    refused and the stroke in progress goes on as if it had not come."""
    runs = []
    for bad in (False, True):
        session = lamp_session(hands=("right",), workflow="select_manipulate")
        rig = next(c for c in session.curves if c.name == "rig:lamp_arm")
        pts = rig.world_points(session.data) + np.array([0.0, 0.0, 0.02])
        events: list[object] = [
            ControllerSample(time=0.01 * i, hand="right", pose=Pose(p), trigger=1.0)
            for i, p in enumerate(pts)
        ]
        if bad:
            junk = [
                ControllerSample(time=0.0, hand="right", pose=Pose(pts[0]), trigger=1.0),
                ControllerSample(time=1.0, hand="left", pose=Pose(pts[0]), trigger=1.0),
                ActionEvent(time=0.02, action="toggle_constraint", argument="nope"),
                "not an event",
            ]
            events = [*events[:2], *junk, *events[2:]]
        events.append(ControllerSample(time=0.5, hand="right", pose=Pose(pts[-1])))
        records = []
        for e in events:
            try:
                records += session.feed(e)
            except InputError:
                assert bad
        runs.append((records, session.qpos))
    (a,), (b,) = runs[0][0], runs[1][0]
    assert a.same_as(b)
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


# ------------------------------------------------------------------ the axe scene
axe_op = st.one_of(
    st.tuples(
        st.just("edit"),
        st.sampled_from(["rig:axe_handle", "rig:right_arm", "rig:line_of_action", "rig:left_leg"]),
        st.tuples(*[st.floats(-0.06, 0.06)] * 3),
        st.booleans(),  # click
    ),
    st.tuples(
        st.just("action"),
        st.sampled_from(
            [
                ("undo", None),
                ("redo", None),
                ("next_candidate", None),
                ("deselect", None),
                ("set_workflow", "select_manipulate"),
                ("set_workflow", "one_stroke"),
                ("toggle_constraint", "keep_head_level"),
                ("toggle_constraint", "balance"),
                ("toggle_constraint", "nope"),
            ]
        ),
    ),
    st.tuples(st.just("junk"), st.sampled_from(["backwards", "ghost"])),
)


@settings(
    max_examples=5,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(ops=st.lists(axe_op, min_size=2, max_size=5))
def test_axe_edits_keep_the_grips(ops: list[tuple[Any, ...]]) -> None:
    """Random strokes near real rig curves and random actions on the axe scene: after every
    accepted edit the grips hold within 1 mm and the pose stays inside the limits."""
    session = Session(scenes.load("axe_chopper"), hands=("right",), eye=[2.0, -1.0, 1.6])
    t = 0.0
    for op in ops:
        if op[0] == "edit":
            _, name, offset, click = op
            curve = next(c for c in session.curves if c.name == name)
            pts = curve.world_points(session.data)
            if click:
                pts = pts[len(pts) // 2 :][:1]
            else:
                pts = np.vstack(
                    [
                        np.linspace(pts[i], pts[i + 1], 6, endpoint=False)
                        for i in range(len(pts) - 1)
                    ]
                    + [pts[-1:]]
                )
            pts = pts + np.asarray(offset)
            events: list[object] = []
            for p in pts:
                t += 0.011
                events.append(ControllerSample(time=t, hand="right", pose=Pose(p), trigger=1.0))
            t += 0.011
            events.append(ControllerSample(time=t, hand="right", pose=Pose(pts[-1])))
        elif op[0] == "action":
            t += 0.011
            events = [ActionEvent(time=t, action=op[1][0], argument=op[1][1])]
        else:
            hand, when = ("left", t) if op[1] == "ghost" else ("right", max(t - 0.5, 0.0))
            events = [ControllerSample(time=when, hand=hand, pose=Pose([0.0, 0.0, 1.0]))]
        for event in events:
            accepted = feed_checked(session, event, grips=True)
            if op[0] == "junk" and (op[1] == "ghost" or t > 0.5):
                assert not accepted


drag_step = st.tuples(
    st.tuples(*[st.floats(-0.03, 0.03)] * 3),  # controller offset from where it grabbed
    st.sampled_from([1.0, 0.5, 0.7, 0.0]),  # squeeze (0.5: inside the hysteresis)
    st.sampled_from([True, True, False]),  # tracking valid
    st.sampled_from([None, None, "undo", "toggle_nope", "backwards", "ghost", "a"]),
)


@settings(
    max_examples=6,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(steps=st.lists(drag_step, min_size=1, max_size=12))
def test_select_drag_under_random_input_keeps_the_grips(
    steps: list[tuple[Any, float, bool, str | None]],
) -> None:
    """select_drag on the axe handle with random controller motion, squeeze, tracking loss
    and actions or refused events in between: every drag edit holds the grips within 1 mm."""
    session = Session(
        scenes.load("axe_chopper"),
        hands=("right",),
        workflow="select_drag",
        eye=[2.0, -1.0, 1.6],
    )
    handle = next(c for c in session.curves if c.name == "rig:axe_handle")
    pts = handle.world_points(session.data)
    line = np.vstack([np.linspace(pts[i], pts[i + 1], 6, endpoint=False) for i in range(3)])
    t = 0.0
    for p in [*line, pts[-1]]:
        t += 0.011
        feed_checked(session, ControllerSample(time=t, hand="right", pose=Pose(p), trigger=1.0))
    t += 0.011
    feed_checked(session, ControllerSample(time=t, hand="right", pose=Pose(pts[-1])))
    assert session.feedback.selected == "rig:axe_handle"
    grab = pts[1]
    for offset, squeeze, valid, extra in [*steps, ((0.0, 0.0, 0.0), 0.0, True, None)]:
        t += 0.011
        sample = ControllerSample(
            time=t,
            hand="right",
            pose=Pose(grab + np.asarray(offset)),
            squeeze=squeeze,
            tracking_valid=valid,
            buttons=frozenset({"a"}) if extra == "a" else frozenset(),
        )
        feed_checked(session, sample, grips=True)
        bad: object | None = {
            "undo": ActionEvent(time=t, action="undo"),
            "toggle_nope": ActionEvent(time=t, action="toggle_constraint", argument="nope"),
            "backwards": ControllerSample(time=t - 0.005, hand="right", pose=Pose(grab)),
            "ghost": ControllerSample(time=t, hand="left", pose=Pose(grab)),
        }.get(extra or "")
        if bad is not None:
            accepted = feed_checked(session, bad, grips=True)
            assert accepted == (extra == "undo")
    assert not session.feedback.dragging
    note(f"{sum(r.kind == 'drag' for r in session.records)} drag edits")
