"""The remote driver's 376-byte wire record, checked without a running service."""

from __future__ import annotations

import struct

import pytest

from vr.errors import RemoteDriverError
from vr.monado_remote import (
    MAGIC,
    RECORD_FORMAT,
    RECORD_SIZE,
    RemoteController,
    RemoteDriverClient,
    RemoteHead,
    RemotePose,
    RemoteState,
    RemoteView,
    pack_state,
    unpack_state,
)

# Byte offsets of the documented layout (little-endian, no padding beyond the explicit one).
HEAD_OFFSET = 8
VIEW_SIZE = 16 + 28 + 4
CENTER_OFFSET = HEAD_OFFSET + 2 * VIEW_SIZE
LEFT_OFFSET = CENTER_OFFSET + 28 + 4
CONTROLLER_SIZE = 28 + 12 + 12 + 20 + 12 + 8 + 4 + 8 + 16
RIGHT_OFFSET = LEFT_OFFSET + CONTROLLER_SIZE


def sample_state() -> RemoteState:
    right = RemoteController(
        pose=RemotePose(orientation_xyzw=(0.0, 0.5, 0.0, 0.75), position=(0.25, 1.25, -0.5)),
        trigger=0.75,
        squeeze=0.5,
        thumbstick=(-0.25, 1.0),
        active=True,
        a_click=True,
        trackpad_touch=True,
    )
    left = RemoteController(pose=RemotePose(position=(-0.25, 1.0, -0.25)), active=False)
    fov = (-0.5, 0.5, 0.5, -0.5)
    head = RemoteHead(
        left_view=RemoteView(fov=fov, pose=RemotePose(position=(-0.03125, 0, 0))),
        right_view=RemoteView(fov=fov, pose=RemotePose(position=(0.03125, 0, 0))),
        center=RemotePose(position=(0.0, 1.5, 0.0)),
        active=True,
    )
    return RemoteState(head=head, left=left, right=right)


def test_record_is_376_bytes() -> None:
    assert struct.calcsize(RECORD_FORMAT) == RECORD_SIZE == 376
    assert len(pack_state(RemoteState())) == 376
    assert RIGHT_OFFSET + CONTROLLER_SIZE == 376


def test_layout_offsets() -> None:
    record = pack_state(sample_state())
    assert record[:8] == MAGIC == b"mndrmt3\0"
    fov_and_pose = struct.unpack_from("<4f7f", record, HEAD_OFFSET)
    assert fov_and_pose[:4] == (-0.5, 0.5, 0.5, -0.5)
    assert fov_and_pose[8] == -0.03125
    center = struct.unpack_from("<7f?", record, CENTER_OFFSET)
    assert center[:7] == (0.0, 0.0, 0.0, 1.0, 0.0, 1.5, 0.0) and center[7] is True
    # Right controller: quaternion x, y, z, w then position.
    pose = struct.unpack_from("<7f", record, RIGHT_OFFSET)
    assert pose == (0.0, 0.5, 0.0, 0.75, 0.25, 1.25, -0.5)
    trigger, squeeze, _force, sx, sy = struct.unpack_from("<5f", record, RIGHT_OFFSET + 72)
    assert (trigger, squeeze, sx, sy) == (0.75, 0.5, -0.25, 1.0)
    bools = struct.unpack_from("<16?", record, RIGHT_OFFSET + CONTROLLER_SIZE - 16)
    # hand_tracking_active, active, system click/touch, a click/touch, ... trackpad touch.
    assert bools[:6] == (False, True, False, False, True, False)
    assert bools[12] is True and bools[13:] == (False, False, False)
    left_bools = struct.unpack_from("<16?", record, LEFT_OFFSET + CONTROLLER_SIZE - 16)
    assert left_bools[1] is False


def test_round_trip() -> None:
    state = sample_state()
    assert unpack_state(pack_state(state)) == state


def test_service_records_without_magic_are_accepted() -> None:
    record = bytes(8) + pack_state(sample_state())[8:]
    assert unpack_state(record) == sample_state()


def test_malformed_records_are_rejected() -> None:
    with pytest.raises(RemoteDriverError, match="376 bytes"):
        unpack_state(b"\0" * 100)
    with pytest.raises(RemoteDriverError, match="bad magic"):
        unpack_state(b"garbage!" + pack_state(RemoteState())[8:])


def test_values_are_validated() -> None:
    with pytest.raises(RemoteDriverError, match="position"):
        RemotePose(position=(0.0, float("nan"), 0.0))
    with pytest.raises(RemoteDriverError, match="thumbstick"):
        RemoteController(thumbstick=(0.0,))
    with pytest.raises(RemoteDriverError, match="unknown hand"):
        RemoteState().with_hand("middle", RemoteController())


def test_client_only_connects_to_localhost_and_checks_the_port() -> None:
    assert RemoteDriverClient.HOST == "127.0.0.1"
    with pytest.raises(RemoteDriverError, match="port"):
        RemoteDriverClient(0)
    with pytest.raises(RemoteDriverError, match="not connected"):
        RemoteDriverClient(4242).send(RemoteState())
