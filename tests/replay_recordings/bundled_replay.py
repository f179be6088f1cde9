"""Replay of the bundled recordings for the outcome tests: the `squidgets3d replay` path.

`replay(name)` reads `scenes/axe_chopper/recordings/<name>.jsonl` with `read_recording`,
loads its scene at the recording's starting keyframe and feeds every event to a default
`Session`, exactly as the replay command does. Results are cached per test run (a replay is
deterministic), so several tests of one recording pay for one replay.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

import scenes
from constraints import ConstraintSet
from scenes import Scene
from squidgets3d.engine import ConstrainedEditor, EditRecord, Session
from squidgets3d.recording import Recording, read_recording

ROOT = Path(__file__).resolve().parents[2]
RECORDINGS = ROOT / "scenes" / "axe_chopper" / "recordings"
STANDIN_SOLVERS = ("least_squares_standin",)


@dataclass(frozen=True)
class Replay:
    """A replayed recording: its header meta, the session's records and the final scene."""

    recording: Recording
    records: tuple[EditRecord, ...]
    scene: Scene
    session: Session

    @property
    def expect(self) -> dict[str, Any]:
        """The intended outcome the generator wrote into the header."""
        return dict(self.recording.header.meta["expect"])

    @property
    def edits(self) -> list[EditRecord]:
        """Records that are not undo/redo."""
        return [r for r in self.records if r.kind not in ("undo", "redo")]

    def site(self, name: str, qpos: np.ndarray | None = None) -> np.ndarray:
        """(3,) [m] world position of a site at qpos (default: the final pose)."""
        data = mujoco.MjData(self.scene.model)
        data.qpos[:] = self.scene.data.qpos if qpos is None else qpos
        mujoco.mj_kinematics(self.scene.model, data)
        return data.site(name).xpos.copy()

    def require_constrained_solve(self) -> None:
        """Skip a physical-outcome check while the engine still edits with its stand-in."""
        solvers = {r.solve.solver for r in self.records if r.solve is not None}
        if solvers & set(STANDIN_SOLVERS):
            pytest.skip(f"engine edits with {sorted(solvers)}: no plausibility constraints yet")


def start_scene(recording: Recording) -> Scene:
    """The recording's scene at its starting keyframe."""
    scene = scenes.load(recording.header.scene)
    scene.reset(str(recording.header.meta.get("keyframe", "stance")))
    return scene


class ExtraConstraintsEditor(ConstrainedEditor):
    """The default constrained editor plus constraints the scene does not declare (locks).

    `specs` are `ConstraintSet.add` keyword sets: {"name", "type", **params}.
    """

    def __init__(self, specs: list[dict[str, Any]]) -> None:
        super().__init__()
        self.specs = [dict(s) for s in specs]

    def constraint_set(self, scene: Scene, disabled: frozenset[str]) -> ConstraintSet | None:
        """The scene's default constraints (minus `disabled`) plus `specs`."""
        cs = super().constraint_set(scene, disabled)
        assert cs is not None
        for spec in self.specs:
            params = {k: v for k, v in spec.items() if k not in ("name", "type")}
            cs.add(spec["name"], spec["type"], enabled=spec["name"] not in disabled, **params)
        return cs


def run(
    path: Path,
    *,
    extra_events: tuple[object, ...] = (),
    specs: list[dict[str, Any]] | None = None,
    drop_toggles: bool = False,
) -> Replay:
    """Replay one recording file through a fresh Session, as `squidgets3d replay` does.

    A recording whose meta.expect lists `session_constraints` (a lock the scene's default
    constraints lack) gets them added to the default editor's constraints. `extra_events`
    are fed first (e.g. a `toggle_constraint` action for a comparison); `specs` overrides
    the recording's session constraints (`[]`: none). `drop_toggles` leaves out the
    recording's `toggle_constraint` actions (the same take with its constraints as declared).
    """
    recording = read_recording(path)
    scene = start_scene(recording)
    if specs is None:
        specs = list(recording.header.meta.get("expect", {}).get("session_constraints", ()))
    session = Session(scene, editor=ExtraConstraintsEditor(specs) if specs else None)
    session.feed_all(extra_events)
    events = recording.events
    if drop_toggles:
        events = tuple(e for e in events if getattr(e, "action", None) != "toggle_constraint")
    records = tuple(session.feed_all(events))
    return Replay(recording, records, scene, session)


@functools.cache
def replay(name: str) -> Replay:
    """The (cached) replay of the bundled recording `name`."""
    return run(RECORDINGS / f"{name}.jsonl")


def check_selection(rep: Replay) -> None:
    """The records' kinds and selected curves are the intended ones, in order."""
    kinds = [r.kind for r in rep.edits]
    curves = [r.curve for r in rep.edits]
    assert kinds == list(rep.expect["kinds"]), (kinds, curves)
    assert curves == list(rep.expect["curves"]), (kinds, curves)


def check_plausible(rep: Replay, *, grips: float = 1e-3, feet: float | None = 1e-3) -> None:
    """Grips hold within `grips` [m], the feet are where they started within `feet` [m]
    (None: not checked, for a take that lets the feet go)."""
    start = start_scene(rep.recording).qpos
    for body_site in ("left_grip", "right_grip"):
        handle = "axe_grip_low" if body_site == "left_grip" else "axe_grip_high"
        drift = np.linalg.norm(rep.site(body_site) - rep.site(handle))
        assert drift < grips, f"{body_site} is {drift * 1e3:.2f} mm off the handle"
    for toe in ("left_toe", "right_toe", "left_heel", "right_heel") if feet is not None else ():
        slip = np.linalg.norm(rep.site(toe) - rep.site(toe, start))
        assert slip < feet, f"{toe} moved {slip * 1e3:.2f} mm"


def hinge_qpos(scene: Scene, groups: list[str]) -> np.ndarray:
    """qpos indices of the hinge dofs of attribute groups (or joints)."""
    dofs = scene.dofs(groups)
    return np.array([scene.model.jnt_qposadr[scene.model.dof_jntid[d]] for d in dofs])
