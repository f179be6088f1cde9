"""What a desktop session did: frame times, release-to-edit latencies, records, files."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from squidgets3d.engine import EditRecord


def percentiles(values: list[float], qs: tuple[float, ...] = (50, 95, 99)) -> list[float]:
    """The `qs` percentiles of `values` (nan each when there are none)."""
    if not values:
        return [math.nan for _ in qs]
    return [float(v) for v in np.percentile(np.asarray(values, dtype=float), qs)]


@dataclass
class DesktopSummary:
    """What a desktop session did: frame_times and edit_latencies [s] (button release to the
    edit applied), the records, the files written."""

    recording: Path
    session_file: Path | None = None
    events: int = 0
    frames: int = 0
    frame_times: list[float] = field(default_factory=list)
    edit_latencies: list[float] = field(default_factory=list)
    records: list[EditRecord] = field(default_factory=list)
    gl_errors: list[int] = field(default_factory=list)
    exported: list[Path] = field(default_factory=list)
    final_qpos: np.ndarray | None = None

    def to_json(self) -> dict[str, object]:
        f50, f95, f99 = percentiles(self.frame_times)
        l50, l95, l99 = percentiles(self.edit_latencies)
        return {
            "recording": str(self.recording),
            "session_file": None if self.session_file is None else str(self.session_file),
            "events": self.events,
            "frames": self.frames,
            "frame_time_p50": f50,
            "frame_time_p95": f95,
            "frame_time_p99": f99,
            "edit_latency_p50": l50,
            "edit_latency_p95": l95,
            "edit_latency_p99": l99,
            "records": [{"time": r.time, "kind": r.kind, "curve": r.curve} for r in self.records],
            "gl_errors": self.gl_errors,
            "exported": [str(p) for p in self.exported],
            "final_qpos": None if self.final_qpos is None else self.final_qpos.tolist(),
        }
