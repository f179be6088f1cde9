"""The desktop window: pose a scene with the mouse, no headset needed (docs/desktop.md).

Strokes drawn with the mouse are lifted to 3D (the surface under the cursor, else a
view-facing plane) and fed, with the camera as the head and keys as actions, to the same
`Session` as live VR and replay; every session records itself in the recording format.
One concept per module: `_window` (GLFW window, GL context, raw input), `_camera` (orbit,
pan, zoom through `mjv_moveCamera`), `_lift` (pure: cursor rays to 3D samples), `_pick`
(`mjv_select` and the camera it casts from), `_input` (mouse and keys to input events),
`_view` (one frame drawn), `_app` (the frame loop), `_files` (keyframes, the state file),
`_summary` (what a session did), `_watch` (`replay --watch`).
"""

from __future__ import annotations

from squidgets3d.desktop._app import DesktopApp as DesktopApp
from squidgets3d.desktop._camera import CameraController as CameraController
from squidgets3d.desktop._camera import head_pose as head_pose
from squidgets3d.desktop._input import KEYS as KEYS
from squidgets3d.desktop._input import EventClock as EventClock
from squidgets3d.desktop._input import MouseHand as MouseHand
from squidgets3d.desktop._input import action_events as action_events
from squidgets3d.desktop._input import command_for_key as command_for_key
from squidgets3d.desktop._input import help_lines as help_lines
from squidgets3d.desktop._lift import StrokeLifter as StrokeLifter
from squidgets3d.desktop._lift import ViewFrame as ViewFrame
from squidgets3d.desktop._lift import lift_sample as lift_sample
from squidgets3d.desktop._lift import nearest_curve as nearest_curve
from squidgets3d.desktop._lift import nearest_to_ray as nearest_to_ray
from squidgets3d.desktop._lift import on_view_plane as on_view_plane
from squidgets3d.desktop._pick import moving_bodies as moving_bodies
from squidgets3d.desktop._pick import surface_hit as surface_hit
from squidgets3d.desktop._pick import view_frame as view_frame
from squidgets3d.desktop._summary import DesktopSummary as DesktopSummary
from squidgets3d.desktop._view import SceneView as SceneView
from squidgets3d.desktop._view import highlights_in_front as highlights_in_front
from squidgets3d.desktop._view import pulled_toward as pulled_toward
from squidgets3d.desktop._watch import WatchSummary as WatchSummary
from squidgets3d.desktop._watch import watch_recording as watch_recording
from squidgets3d.desktop._window import NO_DISPLAY_MESSAGE as NO_DISPLAY_MESSAGE
from squidgets3d.desktop._window import DesktopWindow as DesktopWindow
from squidgets3d.desktop._window import DisplayUnavailable as DisplayUnavailable
from squidgets3d.desktop._window import WindowNotOpen as WindowNotOpen
