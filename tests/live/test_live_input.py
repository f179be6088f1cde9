"""Live input end to end: Monado's remote driver -> OpenXR (pyopenxr) -> world-frame samples.

Each test starts its own monado-service (null compositor, remote driver, own port and runtime
folder) and an OpenXR client subprocess through Monado's loader (`openxr_reader.py`).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from squidgets3d.events import Pose
from vr.coordinates import StagePlacement, world_pose_to_openxr
from vr.monado import MonadoInstall, MonadoService, write_runtime_manifest
from vr.monado_remote import RemoteController, RemoteDriverClient, RemotePose

pytestmark = pytest.mark.live

STAGE = "0.5,-1.0,0.0,30"  # the user's stage in the scene: moved and turned 30 degrees
PLACEMENT = StagePlacement.parse(STAGE)
HOLD = 0.06  # [s] per point: long enough that a loaded machine reads every one
TOLERANCE = 1e-3  # [m]


def stroke_in_world(n: int = 40) -> list[Pose]:
    """A known right-hand path in the world frame: an arc in front of the user, twisting."""
    poses = []
    for i in range(n):
        s = i / (n - 1)
        angle = math.radians(-40.0 + 80.0 * s)
        position = (0.5 + 0.3 * math.sin(angle), -0.6 + 0.1 * math.cos(angle), 1.1 + 0.2 * s)
        half = 0.5 * math.radians(60.0 * s)
        orientation = (math.cos(half), 0.0, math.sin(half), 0.0)  # rolling about world y
        poses.append(Pose(position=position, orientation=orientation))
    return poses


def controller_at(pose: Pose, trigger: float, **buttons: bool) -> RemoteController:
    position, orientation_xyzw = world_pose_to_openxr(pose, PLACEMENT)
    return RemoteController(
        pose=RemotePose(orientation_xyzw=tuple(orientation_xyzw), position=tuple(position)),
        trigger=trigger,
        trigger_click=trigger > 0.5,
        active=True,
        **buttons,
    )


def right_samples(data: dict) -> list[dict]:
    return [s for s in data["samples"] if s["kind"] == "controller" and s["hand"] == "right"]


def test_scripted_stroke_reads_back_through_openxr(monado: MonadoService, start_reader) -> None:
    reader = start_reader(monado, args=("--stage", STAGE))
    reader.wait_ready()
    path = stroke_in_world()
    head_world = Pose(position=(0.5, -1.0, 1.65))
    with RemoteDriverClient(monado.port) as remote:
        head_xr, _ = world_pose_to_openxr(head_world, PLACEMENT)
        head = replace(remote.state.head, center=RemotePose(position=tuple(head_xr)), active=True)
        remote.send(replace(remote.state, head=head))
        remote.send_controller("right", controller_at(path[0], 0.0))
        time.sleep(0.2)
        remote.send_controller("right", controller_at(path[0], 0.9))  # trigger down
        time.sleep(0.1)  # hold it: a loaded machine must still read the first point pressed
        for pose in path:
            remote.send_controller("right", controller_at(pose, 0.9))
            time.sleep(HOLD)
        remote.send_controller("right", controller_at(path[-1], 0.0, a_click=True))  # up
        time.sleep(0.2)
        # Tracking lost: the controller goes inactive.
        inactive = controller_at(path[-1], 0.0)
        remote.send_controller("right", RemoteController(pose=inactive.pose, active=False))
        time.sleep(0.2)
    reader.stop()
    code, err, data = reader.finish()
    assert code == 0, err
    assert data is not None and "Monado" in data["runtime"]
    assert data["profiles"]["right"] == "/interaction_profiles/valve/index_controller"

    samples = right_samples(data)
    times = [s["time"] for s in samples]
    assert np.all(np.diff(times) > 0), "times strictly increase"
    pressed = [s for s in samples if s["trigger"] > 0.5]
    assert pressed, "trigger press never read"
    # Press and release in order: one pressed run, released before and after it.
    flags = [s["trigger"] > 0.5 for s in samples]
    edges = [i for i in range(1, len(flags)) if flags[i] != flags[i - 1]]
    assert len(edges) == 2 and flags[edges[0]] and not flags[edges[1]], edges

    expected = np.array([p.position for p in path])
    read = np.array([s["position"] for s in pressed])
    # Every sent point was read back, in order, within 1 mm (after the stage -> world map).
    distance = np.linalg.norm(read[:, None, :] - expected[None, :, :], axis=2)
    nearest_read = distance.min(axis=0)
    assert nearest_read.max() < TOLERANCE, nearest_read.max()
    # Nothing read while pressed is off the path.
    assert distance.min(axis=1).max() < TOLERANCE
    order = distance.argmin(axis=1)
    assert np.all(np.diff(order) >= 0), "points read back out of order"
    # Orientation: the last pressed sample carries the final roll.
    final = np.array(pressed[-1]["orientation"])
    assert abs(abs(float(final @ path[-1].orientation)) - 1.0) < 1e-5
    assert all(s["valid"] for s in pressed)
    # Buttons: "a" arrives with the release.
    assert any("a" in s["buttons"] for s in samples[edges[1] :])
    # Inactive controller -> tracking not valid, last valid pose kept.
    assert not samples[-1]["valid"]
    np.testing.assert_allclose(samples[-1]["position"], expected[-1], atol=TOLERANCE)
    # The head, from the VIEW space, is where it was put.
    heads = [s for s in data["samples"] if s["kind"] == "head"]
    assert heads[-1]["valid"]
    np.testing.assert_allclose(heads[-1]["position"], head_world.position, atol=TOLERANCE)
    print(
        f"live stroke: {len(path)} sent, {len(pressed)} pressed samples read, "
        f"max error {nearest_read.max():.2e} m, {len(samples)} right-hand samples"
    )


def test_no_runtime_gives_one_clear_message(
    monado_install: MonadoInstall, start_reader, tmp_path: Path
) -> None:
    empty = tmp_path / "no-runtime"
    empty.mkdir()
    reader = start_reader(
        install=monado_install,
        extra_env={
            "XDG_CONFIG_HOME": str(empty),
            "XDG_CONFIG_DIRS": str(empty),
            "XDG_RUNTIME_DIR": str(empty),
        },
    )
    code, err, data = reader.finish()
    assert code == 2 and data is None
    assert "Traceback" not in err
    message = [line for line in err.splitlines() if line.startswith("squidgets3d:")]
    assert len(message) == 1, err
    assert "No OpenXR runtime" in message[0]
    assert "monado-service" in message[0] and "squidgets3d replay" in message[0]


def test_service_not_running_gives_the_start_message(
    monado_install: MonadoInstall, start_reader
) -> None:
    service = MonadoService(monado_install)  # manifest written, service never started
    try:
        service.runtime_dir.mkdir(mode=0o700)
        write_runtime_manifest(service.manifest_path, monado_install)
        reader = start_reader(service)
        code, err, data = reader.finish()
    finally:
        service.stop()
    assert code == 2 and data is None
    assert "Traceback" not in err
    message = [line for line in err.splitlines() if line.startswith("squidgets3d:")]
    assert len(message) == 1, err
    assert "not answering" in message[0] and "Start it" in message[0]
    assert "squidgets3d replay" in message[0]


def test_service_killed_mid_session_ends_cleanly(monado: MonadoService, start_reader) -> None:
    reader = start_reader(monado)
    reader.wait_ready()
    with RemoteDriverClient(monado.port) as remote:
        for i in range(10):
            pose = Pose(position=(0.1 * i, 0.0, 1.0))
            remote.send_controller("right", controller_at(pose, 0.9))
            time.sleep(HOLD)
    killed = time.monotonic()
    monado.kill()
    code, err, data = reader.finish(timeout=15.0)
    ended_after = time.monotonic() - killed
    assert code == 3, err
    assert "Traceback" not in err
    assert data is not None and data["lost_reason"]
    assert "went away" in data["lost_reason"] or "loss" in data["lost_reason"]
    assert len(right_samples(data)) > 10
    assert ended_after < 10.0
