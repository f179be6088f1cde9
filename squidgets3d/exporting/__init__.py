"""Exports people open elsewhere: glTF of posed characters and keyframe sequences, image
sequences and mp4 videos of poses played over time, and USD through `mujoco.usd`."""

from __future__ import annotations

from squidgets3d.exporting._frames import pose_frames as pose_frames
from squidgets3d.exporting._frames import write_frames as write_frames
from squidgets3d.exporting._frames import write_video as write_video
from squidgets3d.exporting._gltf import body_poses as body_poses
from squidgets3d.exporting._gltf import gltf_bytes as gltf_bytes
from squidgets3d.exporting._usd import usd_available as usd_available
from squidgets3d.exporting._usd import write_usd as write_usd
