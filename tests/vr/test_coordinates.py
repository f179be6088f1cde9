"""The OpenXR stage -> world conversion: known axes, placement, round trips, properties."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from squidgets3d.events import Pose
from vr.coordinates import (
    PlacementError,
    StagePlacement,
    openxr_pose_to_world,
    world_pose_to_openxr,
)

IDENTITY_XYZW = (0.0, 0.0, 0.0, 1.0)


def xyzw_about(axis: tuple[float, float, float], degrees: float) -> np.ndarray:
    return Rotation.from_rotvec(np.radians(degrees) * np.asarray(axis)).as_quat()  # x,y,z,w


def world_matrix(pose: Pose) -> np.ndarray:
    w, x, y, z = pose.orientation
    return Rotation.from_quat([x, y, z, w]).as_matrix()


@pytest.mark.parametrize(
    ("openxr", "world"),
    [
        ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),  # up
        ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),  # forward
        ((1.0, 0.0, 0.0), (1.0, 0.0, 0.0)),  # right
    ],
)
def test_known_axes_with_default_placement(openxr: tuple, world: tuple) -> None:
    pose = openxr_pose_to_world(openxr, IDENTITY_XYZW)
    np.testing.assert_allclose(pose.position, world, atol=1e-12)


def test_identity_orientation_stays_identity() -> None:
    pose = openxr_pose_to_world((0.1, 1.2, -0.3), IDENTITY_XYZW)
    np.testing.assert_allclose(pose.orientation, (1.0, 0.0, 0.0, 0.0), atol=1e-12)


def test_pointing_direction_follows_the_axis_map() -> None:
    # Turned 90 degrees to the left about OpenXR's up axis: OpenXR -z (pointing) becomes -x.
    q = xyzw_about((0.0, 1.0, 0.0), 90.0)
    pointing_openxr = Rotation.from_quat(q).apply((0.0, 0.0, -1.0))
    np.testing.assert_allclose(pointing_openxr, (-1.0, 0.0, 0.0), atol=1e-12)
    pose = openxr_pose_to_world((0.0, 0.0, 0.0), q)
    # The body's local +y is its pointing direction in the world frame.
    np.testing.assert_allclose(world_matrix(pose) @ (0.0, 1.0, 0.0), (-1.0, 0.0, 0.0), atol=1e-12)
    # Turning left about the up axis is a positive rotation about world +z.
    np.testing.assert_allclose(pose.orientation, (math.sqrt(0.5), 0, 0, math.sqrt(0.5)), atol=1e-12)


def test_placement_yaw_translation_and_scale() -> None:
    placement = StagePlacement(x=1.0, y=2.0, z=0.5, yaw=math.pi / 2, scale=2.0)
    # Stage forward (-z) 1 m: world +y turned 90 degrees about z is world -x; scaled by 2.
    pose = openxr_pose_to_world((0.0, 0.0, -1.0), IDENTITY_XYZW, placement)
    np.testing.assert_allclose(pose.position, (1.0 - 2.0, 2.0, 0.5), atol=1e-12)
    # Standing upright at the stage origin: yawed by the placement.
    pose = openxr_pose_to_world((0.0, 1.6, 0.0), IDENTITY_XYZW, placement)
    np.testing.assert_allclose(pose.position, (1.0, 2.0, 0.5 + 3.2), atol=1e-12)
    np.testing.assert_allclose(
        pose.orientation, (math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)), atol=1e-12
    )


def test_orientation_is_normalised_and_canonical() -> None:
    pose = openxr_pose_to_world((0, 0, 0), (0.0, 0.0, 0.0, -2.0))
    np.testing.assert_allclose(pose.orientation, (1.0, 0.0, 0.0, 0.0), atol=1e-12)


def test_bad_input_is_rejected() -> None:
    with pytest.raises(PlacementError, match="scale"):
        StagePlacement(scale=0.0)
    with pytest.raises(PlacementError, match="finite"):
        StagePlacement(x=float("nan"))
    with pytest.raises(Exception, match="zero quaternion"):
        openxr_pose_to_world((0, 0, 0), (0, 0, 0, 0))
    with pytest.raises(Exception, match="3 finite numbers"):
        openxr_pose_to_world((0, 0), IDENTITY_XYZW)


def test_parse_cli_form() -> None:
    placement = StagePlacement.parse("0.5, -1, 0, 90")
    assert placement == StagePlacement(x=0.5, y=-1.0, z=0.0, yaw=math.radians(90.0))
    with pytest.raises(PlacementError, match="x,y,z,yaw"):
        StagePlacement.parse("1,2,3")
    with pytest.raises(PlacementError, match="four numbers"):
        StagePlacement.parse("a,b,c,d")


finite = st.floats(min_value=-10.0, max_value=10.0, allow_nan=False)
placements = st.builds(
    StagePlacement,
    x=finite,
    y=finite,
    z=finite,
    yaw=st.floats(min_value=-math.pi, max_value=math.pi),
    scale=st.floats(min_value=0.1, max_value=10.0),
)
quaternions = (
    st.tuples(*[st.floats(min_value=-1.0, max_value=1.0)] * 4)
    .filter(lambda q: np.linalg.norm(q) > 0.1)
    .map(lambda q: np.asarray(q) / np.linalg.norm(q))
)
vectors = st.tuples(finite, finite, finite).map(np.asarray)


@settings(max_examples=200, deadline=None)
@given(placement=placements, position=vectors, q=quaternions)
def test_round_trip(placement: StagePlacement, position: np.ndarray, q: np.ndarray) -> None:
    pose = openxr_pose_to_world(position, q, placement)
    back_position, back_q = world_pose_to_openxr(pose, placement)
    np.testing.assert_allclose(back_position, position, atol=1e-9)
    # q and -q are the same rotation.
    assert abs(abs(float(np.dot(back_q, q))) - 1.0) < 1e-9
    again = openxr_pose_to_world(back_position, back_q, placement)
    np.testing.assert_allclose(again.position, pose.position, atol=1e-9)
    np.testing.assert_allclose(again.orientation, pose.orientation, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(placement=placements, position=vectors, q=quaternions, local=vectors)
def test_body_points_map_consistently(
    placement: StagePlacement, position: np.ndarray, q: np.ndarray, local: np.ndarray
) -> None:
    """A point fixed on the controller lands in the same world place either way."""
    r_xr = Rotation.from_quat(q).as_matrix()
    point_xr = r_xr @ local + position
    m = placement.rotation_matrix()
    expected = placement.scale * (m @ point_xr) + placement.translation
    pose = openxr_pose_to_world(position, q, placement)
    local_world_axes = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]]) @ local
    got = pose.position + placement.scale * (world_matrix(pose) @ local_world_axes)
    np.testing.assert_allclose(got, expected, atol=1e-8)


@settings(max_examples=100, deadline=None)
@given(placement=placements)
def test_up_is_world_up_for_every_placement(placement: StagePlacement) -> None:
    base = openxr_pose_to_world((0, 0, 0), IDENTITY_XYZW, placement).position
    up = openxr_pose_to_world((0, 1, 0), IDENTITY_XYZW, placement).position
    np.testing.assert_allclose(up - base, (0.0, 0.0, placement.scale), atol=1e-9)
