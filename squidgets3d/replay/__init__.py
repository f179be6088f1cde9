"""Replay of recordings through the interaction engine, with a deterministic report.

`replay(path, out=...)` feeds a recording (format v1, `vr.recording`) to a `Session` on the
recording's scene and writes report.json (docs/replay.md), timings.json, the before/after
pictures of each edit and the poses as MJCF keyframes.
"""

from __future__ import annotations

from squidgets3d.replay._keyframes import keyframes_xml as keyframes_xml
from squidgets3d.replay._keyframes import position_controls as position_controls
from squidgets3d.replay._replay import REPORT_FORMAT as REPORT_FORMAT
from squidgets3d.replay._replay import REPORT_VERSION as REPORT_VERSION
from squidgets3d.replay._replay import ReplayResult as ReplayResult
from squidgets3d.replay._replay import replay as replay
