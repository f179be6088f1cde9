"""Mouse and keys to input events, and the camera controller: without a window."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import scenes
from squidgets3d.desktop import (
    KEYS,
    CameraController,
    EventClock,
    MouseHand,
    action_events,
    command_for_key,
    head_pose,
    help_lines,
)
from squidgets3d.events import ActionEvent, Pose
from squidgets3d.rendering import default_camera


def test_keys_map_to_commands_and_the_help_lists_every_one() -> None:
    assert command_for_key("z", ctrl=True) == "undo"
    assert command_for_key("z", ctrl=True, shift=True) == "redo"
    assert command_for_key("y", ctrl=True) == "redo"
    assert command_for_key("n") == "next_candidate"
    assert command_for_key("1") == "one_stroke"
    assert command_for_key("n", shift=True) == "next_candidate"  # shift alone changes nothing
    assert command_for_key("z") is None  # plain Z is not undo
    assert command_for_key("f12") is None
    (mouse, _), (keys, meaning) = help_lines()
    assert "right drag" in mouse.splitlines()
    rows = dict(zip(keys.splitlines(), meaning.splitlines(), strict=True))
    for key in KEYS:
        row = next(r for r in rows if key.label in r.split(", "))
        assert rows[row] == key.help or key.command in ("undo", "redo", "help")
    assert max(len(keys), len(meaning)) < 450  # mjr_overlay cuts text at 500 characters
    assert len({(k.name, k.ctrl, k.shift) for k in KEYS}) == len(KEYS), "a key bound twice"


def test_engine_commands_become_actions() -> None:
    assert action_events("select_drag", 1.0, workflow="one_stroke") == [
        ActionEvent(1.0, "set_workflow", "select_drag")
    ]
    assert action_events("cycle_workflow", 1.0, workflow="select_drag") == [
        ActionEvent(1.0, "set_workflow", "one_stroke")
    ]
    assert action_events("undo", 2.0, workflow="one_stroke") == [ActionEvent(2.0, "undo")]
    assert action_events("toggle_canvases", 2.0, workflow="one_stroke", canvases=["a", "b"]) == [
        ActionEvent(2.0, "toggle_canvas", "a"),
        ActionEvent(2.0, "toggle_canvas", "b"),
    ]
    events = action_events(
        "next_keyframe", 3.0, workflow="one_stroke", keyframes=["stance", "raise"], keyframe_index=3
    )
    assert events == [ActionEvent(3.0, "set_keyframe", "raise")]
    assert action_events("toggle_rig", 3.0, workflow="one_stroke") == []  # the view's own


def test_the_clock_never_repeats_a_time_per_stream() -> None:
    readings = iter([10.0, 11.0, 11.0, 11.0, 10.5, 12.0])
    clock = EventClock(lambda: next(readings))
    times = [clock.stamp("right") for _ in range(4)]
    assert times[0] == 1.0 and all(b > a for a, b in itertools.pairwise(times))
    assert clock.stamp("action", 0.5) == 0.5 and clock.stamp("action", 0.5) == 0.5


def test_the_mouse_is_a_controller_holding_the_trigger_or_the_squeeze() -> None:
    hand = MouseHand()
    pose = Pose([0.1, 0.2, 0.3])
    assert hand.move(0.0, pose) is None and hand.release(0.0) is None
    down = hand.press(0.1, pose, "stroke")
    assert (down.trigger, down.squeeze, down.hand) == (1.0, 0.0, "right")
    moved = hand.move(0.2, Pose([0.2, 0.2, 0.3]))
    assert moved is not None and moved.trigger == 1.0
    up = hand.release(0.3)
    assert up is not None and up.trigger == 0.0 and up.pose == moved.pose and not hand.held
    drag = hand.press(0.4, pose, "drag")
    assert (drag.trigger, drag.squeeze) == (0.0, 1.0)


def test_head_pose_looks_along_its_local_y_with_z_up() -> None:
    forward, up = np.array([1.0, 1.0, -0.3]), np.array([0.0, 0.0, 1.0])
    pose = head_pose([1, 2, 3], forward, up)
    w, x, y, z = pose.orientation
    rotation = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    assert np.allclose(rotation[:, 1], forward / np.linalg.norm(forward))
    assert rotation[2, 2] > 0.9 and abs(rotation[:, 0] @ [0, 0, 1]) < 1e-12  # level: no roll


def test_the_camera_orbits_pans_zooms_and_resets() -> None:
    scene = scenes.load("axe_chopper")
    home = default_camera(scene)
    camera = CameraController(scene.model, home)
    camera.move("rotate", 0.1, 0.05)
    turned = camera.spec
    assert turned.azimuth != home.azimuth and turned.elevation != home.elevation
    assert turned.lookat == pytest.approx(home.lookat) and turned.distance == home.distance
    camera.move("rotate_horizontal", 0.1, 0.05)
    assert camera.spec.elevation == pytest.approx(turned.elevation)
    camera.move("pan", 0.1, 0.0)
    assert camera.spec.lookat != pytest.approx(turned.lookat)
    camera.zoom(2)  # the wheel away from the user: back, as in MuJoCo's viewer
    assert camera.spec.distance > home.distance
    camera.zoom(-4)
    assert camera.spec.distance < home.distance
    camera.reset()
    assert camera.spec == home
