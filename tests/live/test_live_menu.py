"""The in-headset menu live, through Monado's remote driver -> OpenXR -> `squidgets3d vr`:
the off hand's menu button opens the panel, the drawing hand points at rows and pulls the
trigger; planted feet off, bookmark the pose, a one-stroke edit, a new canvas at the hand,
a second bookmark, the two chained, scrubbed with the thumbstick, saved. The session file
holds all of it; the recording replays to the same board and joint values. Haptic pulses
are requested on the select and on a refused stroke, and the runtime's service logs each
request it received (IPC_LOG=trace: "Dispatching device_set_output")."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from live_session_cli import (
    VrProcess,
    axe_head_stroke,
    draw_stroke,
    near,
    put_head,
    remote_controller,
    start_vr,
    wait_for,
)

import scenes
from squidgets3d.engine import Session
from squidgets3d.events import Pose
from squidgets3d.persistence import read_session_file
from vr import read_recording
from vr.menu import MenuPanel, menu_context, menu_items
from vr.monado import MonadoInstall, MonadoService
from vr.monado_remote import RemoteDriverClient

pytestmark = pytest.mark.live

LEFT = np.array([0.25, -1.3, 1.1])  # [m] world: the off hand, upright, in front of the user
MOVE = np.array([0.12, 0.05, -0.08])  # [m] the squeeze carries the new canvas this far


def rows() -> list[str]:
    return [item.key for item in menu_items(menu_context(Session(scenes.load("axe_chopper"))))]


def panel() -> MenuPanel:
    return MenuPanel.at_hand(Pose(position=LEFT), rows=len(rows()))


def is_left(e: dict) -> bool:
    return e.get("type") == "controller" and e["hand"] == "left"


def is_right(e: dict) -> bool:
    return e.get("type") == "controller" and e["hand"] == "right"


def pointing_point(key: str) -> np.ndarray:
    """Where the drawing hand stands to point at row `key`: 30 cm in front of its centre."""
    return panel().row_centre(rows().index(key)) + 0.3 * panel().normal


def aim_before(events: list[dict], action: str) -> np.ndarray:
    """The drawing hand's last tracked aim position before the first `action` event in the
    recording: where the engine centres a `new_canvas_at` (the pick's pull, or a repeated
    pull, may stand a little aside of the pointing point)."""
    last = None
    for e in events:
        if e.get("type") == "action" and e["action"] == action:
            break
        if is_right(e) and e["valid"]:
            last = np.asarray(e["pos"], dtype=float)
    assert last is not None, f"no tracked drawing-hand sample before {action!r}"
    return last


def grab_and_move(
    remote: RemoteDriverClient, vr: VrProcess, start: np.ndarray, move: np.ndarray
) -> None:
    """Squeeze the drawing hand at `start` (on a canvas), carry it by `move` in 10 steps,
    let go; each step waits until recorded."""
    remote.send_controller("right", remote_controller(start, squeeze=0.9))
    vr.wait_recorded("the squeeze", lambda e: is_right(e) and near(e, start) and e["squeeze"] > 0.8)
    for k in range(1, 11):
        point = start + move * k / 10
        remote.send_controller("right", remote_controller(point, squeeze=0.9))
        vr.wait_recorded("the carry", lambda e, p=point: is_right(e) and near(e, p))
    end = start + move
    remote.send_controller("right", remote_controller(end))
    vr.wait_recorded("the let go", lambda e: is_right(e) and near(e, end) and e["squeeze"] < 0.1)


class Menu:
    """Scripts the menu through the remote driver, each step waiting until recorded."""

    def __init__(self, remote: RemoteDriverClient, vr: VrProcess) -> None:
        self.remote, self.vr = remote, vr
        self.presses = 0

    def toggle(self) -> None:
        """Press and release the off hand's menu button (the Index's left b).

        Each state is held until two samples of it are recorded: a poll can read a new pose
        and still the button from before the remote state changed (the actions are synced
        before the poses are located), and the recording holds no button states to wait
        for. The release is waited for after the press (the left hand rested at LEFT
        before, so an earlier sample there proves nothing)."""
        self.presses += 1
        pressed = LEFT + np.array([0.0, 0.0, 0.004 * self.presses])  # a distinct sample
        start = len(self.vr.events())
        self.remote.send_controller("left", remote_controller(pressed, b_click=True))
        self._held("the menu press", start, pressed)
        start = len(self.vr.events())
        self.remote.send_controller("left", remote_controller(LEFT))
        self._held("the menu release", start, LEFT)

    def _held(self, what: str, start: int, at: np.ndarray) -> None:
        """Until two left-hand samples at `at` are recorded after event `start`."""
        wait_for(
            what,
            lambda: sum(1 for e in self.vr.events()[start:] if is_left(e) and near(e, at)) >= 2,
        )

    def actions(self, name: str) -> int:
        return sum(1 for e in self.vr.events() if e.get("type") == "action" and e["action"] == name)

    def pick(self, key: str, action: str | None, attempts: int = 8) -> None:
        """Point the drawing hand at row `key` from 30 cm in front, pull and release; again
        while the pick gave no `action` (a row is enabled from the engine's state, which may
        lag the recording by a solve: such a pick does nothing and is recorded as nothing)."""
        target = panel().row_centre(rows().index(key))
        at = target + 0.3 * panel().normal
        before = self.actions(action) if action else 0
        for attempt in range(attempts):
            self.remote.send_controller("right", remote_controller(at))
            self.vr.wait_recorded("pointing", lambda e: is_right(e) and near(e, at))
            pulled = at + np.array([0.0015, 0.0, 0.0])  # a distinct sample, still on the row
            self.remote.send_controller("right", remote_controller(pulled, trigger=0.9))
            self.vr.wait_recorded(  # masked: the menu owns the press
                "the pull", lambda e, p=pulled: is_right(e) and near(e, p) and e["trigger"] == 0.0
            )
            if action is None:
                return  # the caller checks what the row does (scrub mode)
            deadline = time.monotonic() + 1.5
            while self.actions(action) == before and time.monotonic() < deadline:
                time.sleep(0.05)
            off = at + np.array([0.0035 + 0.002 * attempt, 0.0, 0.0])  # released, on the row
            self.remote.send_controller("right", remote_controller(off))
            self.vr.wait_recorded("the release", lambda e, o=off: is_right(e) and near(e, o))
            if self.actions(action) > before:
                return
        raise AssertionError(f"picking {key} gave no {action} in {attempts} attempts")


def test_the_menu_reaches_every_action_and_the_recording_replays(
    monado_install: MonadoInstall, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("IPC_LOG", "trace")  # the service logs every IPC call it dispatches
    service = MonadoService(monado_install).start()
    try:
        run_session(service, tmp_path)
        log = service.log_path.read_text(errors="replace")
    finally:
        service.stop()
    dispatched = log.count("Dispatching device_set_output")
    # one select pulse, two for the refused stroke (a double buzz), at least
    assert dispatched >= 3, dispatched
    print(f"live menu: the service dispatched {dispatched} haptic outputs")


def run_session(service: MonadoService, tmp_path: Path) -> None:
    stroke, silhouette = axe_head_stroke(offset=(0.0, 0.0, 0.06))
    far = np.linspace([1.6, 0.6, 0.4], [1.75, 0.7, 0.45], 12)  # nowhere near anything
    vr = start_vr(service, tmp_path, "--headless-input", "--rate", "120", env={"IPC_LOG": "warn"})
    with RemoteDriverClient(service.port) as remote:
        put_head(remote)
        remote.send_controller("left", remote_controller(LEFT))
        vr.wait_live()
        menu = Menu(remote, vr)
        menu.toggle()
        menu.pick("constraint:planted_feet", "toggle_constraint")
        menu.pick("bookmark_pose", "bookmark_pose")
        menu.toggle()  # closed: the trigger draws
        draw_stroke(remote, vr, stroke)
        menu.toggle()
        menu.pick("new_canvas_at", "new_canvas_at")
        made_at = pointing_point("new_canvas_at")  # the canvas is centred where the hand was
        grab_and_move(remote, vr, made_at, MOVE)
        menu.pick("bookmark_pose", "bookmark_pose")
        menu.pick("chain", "chain_bookmarks")
        for attempt in range(8):  # until scrub mode is on (the engine has the chain)
            menu.pick("scrub", None)
            scrub_at = np.asarray(vr.events()[-1]["pos"]) + np.array([0, 0, 0.003 * (attempt + 1)])
            remote.send_controller("right", remote_controller(scrub_at, thumbstick=(1.0, 0.0)))
            vr.wait_recorded("the stick", lambda e, at=scrub_at: is_right(e) and near(e, at))
            # scrub mode masks the stick out of the recorded samples
            if next(e for e in vr.events() if is_right(e) and near(e, scrub_at))["stick"][0] == 0.0:
                break
            remote.send_controller("right", remote_controller(scrub_at))
        time.sleep(0.6)  # full right stick
        vr.wait_recorded(
            "a scrub", lambda e: e.get("type") == "action" and e["action"] == "scrub_chain"
        )
        remote.send_controller("right", remote_controller(scrub_at + np.array([0, 0, 0.01])))
        menu.toggle()  # opens the menu, ends scrub mode
        menu.pick("save", "save")
        menu.toggle()
        draw_stroke(remote, vr, far)  # selects nothing: the refused pulse
    code, _out, err, summary = vr.finish()
    assert code == 0, err
    assert summary is not None and summary["error"] is None, summary
    kinds = [r["kind"] for r in summary["records"]]
    assert kinds[:2] == ["constraint", "bookmark"], kinds
    assert "one_stroke" in kinds and kinds.index("one_stroke") < kinds.index("canvas"), kinds
    assert kinds.count("canvas") == 2, kinds  # made at the hand, then carried (one step)
    assert kinds.count("bookmark") == 2 and "chain" in kinds and "scrub" in kinds, kinds
    assert "save" in kinds and kinds[-1] == "nothing_selected", kinds
    assert summary["menu_picks"] == [
        "constraint:planted_feet",
        "bookmark_pose",
        "new_canvas_at",
        "bookmark_pose",
        "chain",
        "scrub",
        "save",
    ]
    # haptics: the select tick, then the refusal's two pulses, every one taken by the runtime
    fired = [(h["feedback"], h["result"]) for h in summary["haptics"]]
    assert ("selected", "SUCCESS") in fired, fired
    assert fired.count(("refused", "SUCCESS")) == 2, fired
    assert "/user/hand/right/output/haptic" in summary["haptic_sources"]

    # the session file written by "save" holds every step (the autosave beside the recording)
    saved = read_session_file(vr.recording.with_name(vr.recording.stem + ".session.json"))
    assert "planted_feet" in saved.state.disabled_constraints
    board = saved.state.board
    assert [b.name for b in board.bookmarks] == ["bookmark_1", "bookmark_2"]
    assert board.chain("chain_1").bookmarks == ("bookmark_1", "bookmark_2")
    assert 0.0 < board.chain("chain_1").parameter <= 1.0
    assert len(board.canvases) == 2  # the scene's and the one made at the hand
    made = next(c for c in board.canvases if c.name != "poses")
    # made where the hand was (its last sample before the action), then carried by the
    # squeeze as far as the hand moved (float32 on the driver's wire)
    centred_at = aim_before(vr.events(), "new_canvas_at")
    assert np.linalg.norm(centred_at - made_at) < 0.005, (centred_at, made_at)
    np.testing.assert_allclose(made.centre, centred_at + MOVE, atol=1e-4)

    # the recording holds no buttons, the picks as actions; it replays to the same state
    recording = read_recording(vr.recording)
    assert all(not getattr(e, "buttons", frozenset()) for e in recording.events), (
        "buttons are recorded as actions"
    )
    session = Session(scenes.load("axe_chopper"), save_path=tmp_path / "replayed.session.json")
    replayed = session.feed_all(recording.events)
    assert [r.kind for r in replayed] == kinds
    final = np.asarray(summary["final_qpos"])
    np.testing.assert_allclose(session.qpos, final, atol=1e-9)
    replay_saved = read_session_file(tmp_path / "replayed.session.json")
    assert replay_saved.state.same_as(saved.state)
    edits = [r for r in summary["records"] if r["kind"] == "one_stroke"]
    assert edits[0]["curve"] == silhouette
    print(
        f"live menu: {len(summary['menu_picks'])} picks, records {kinds}; "
        f"{len(fired)} haptic pulses ({fired}); replay equal within 1e-9"
    )
