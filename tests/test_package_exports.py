"""Every public name of every package imports (STYLE: `__init__` re-exports the public API)."""

from __future__ import annotations

import importlib

import pytest

PUBLIC = {
    "squidgets3d": [
        "CurveMatch", "MatchWeights", "match_curves", "SquidgetCurve", "CurveSet",
        "abstraction_curves", "rig_curves", "Session", "EditRecord", "Feedback", "History",
        "Stroke", "StrokeBuilder", "solve_curve_fit", "SolveResult", "DragSolver",
        "plausibility", "PlausibilityReport", "SelectionReport", "visible_curves",
    ],
    "scenes": ["available", "load", "load_mjcf", "Scene", "SquidgetDefinition", "SceneError",
               "describe_definition", "apply_sidecar", "read_sidecar", "sidecar_beside"],
    "squidgets3d.exporting": ["gltf_bytes", "body_poses", "pose_frames", "write_frames",
                              "write_video", "write_usd", "usd_available"],
    "squidgets3d.holding": ["holding_controls", "hold_check", "HoldCheck"],
    "vr": ["read_recording", "iter_recording", "RecordingWriter"],
    "squidgets3d.desktop": [
        "DesktopApp", "DesktopWindow", "DisplayUnavailable", "CameraController", "ViewFrame",
        "StrokeLifter", "lift_sample", "on_view_plane", "nearest_to_ray", "nearest_curve",
        "surface_hit", "view_frame", "moving_bodies", "command_for_key", "action_events",
        "help_lines", "KEYS", "EventClock", "MouseHand", "head_pose", "SceneView",
        "watch_recording",
    ],
    "squidgets3d.overlays": ["FrameContent", "StrokeShadow", "snapshot", "status_lines",
                             "add_overlay"],
}  # fmt: skip


@pytest.mark.parametrize("package", sorted(PUBLIC))
def test_public_names_import(package: str) -> None:
    module = importlib.import_module(package)
    missing = [name for name in PUBLIC[package] if not hasattr(module, name)]
    assert not missing, f"{package} lacks {missing}"


def test_import_does_not_load_openxr() -> None:
    import sys

    importlib.import_module("squidgets3d")
    importlib.import_module("vr")
    assert "xr" not in sys.modules or "vr.openxr_input" in sys.modules


def test_the_core_never_imports_vr() -> None:
    """Dependencies point one way (scenes -> constraints -> squidgets3d -> vr): the
    recording format, replay and the desktop window are core; only the CLI's vr command
    reaches into vr."""
    import subprocess
    import sys

    code = (
        "import sys, squidgets3d, squidgets3d.recording, squidgets3d.replay, "
        "squidgets3d.desktop, squidgets3d.persistence; "
        "assert not [m for m in sys.modules if m == 'vr' or m.startswith('vr.')], "
        "[m for m in sys.modules if m.startswith('vr')]"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
