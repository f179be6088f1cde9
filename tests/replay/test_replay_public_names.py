"""Every public name of the engine and replay packages imports and is what it says."""

from __future__ import annotations

import squidgets3d.engine as engine
import squidgets3d.replay as replay_pkg


def test_public_names_import() -> None:
    for module, names in (
        (
            engine,
            (
                "ConstrainedEditor",
                "DragHandle",
                "Editor",
                "EditOutcome",
                "EditRecord",
                "Feedback",
                "History",
                "HistoryEntry",
                "SolveSummary",
                "Session",
                "Stroke",
                "StrokeBuilder",
                "DEFAULT_BUTTON_ACTIONS",
                "EYE_MOVE_THRESHOLD",
                "default_eye",
                "rig_body_attributes",
                "vertex_targets",
            ),
        ),
        (
            replay_pkg,
            (
                "replay",
                "ReplayResult",
                "keyframes_xml",
                "position_controls",
                "REPORT_FORMAT",
                "REPORT_VERSION",
            ),
        ),
    ):
        for name in names:
            assert getattr(module, name) is not None, name
    assert not hasattr(engine, "LeastSquaresEditor")  # the stand-in is gone
    assert engine.EYE_MOVE_THRESHOLD == 0.10
