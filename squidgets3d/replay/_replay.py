"""`replay`: run a recording through a `Session` and report what it did (docs/replay.md).

The report holds only what the recording and the engine determine (no wall-clock times,
dates or absolute paths), so two replays of one recording on one machine give byte-identical
`report.json` files; wall-clock timings go to `timings.json`.
"""

from __future__ import annotations

import json
import logging
import math
import os
import sys
import time
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

import scenes
from squidgets3d.atomic_write import atomic_write_text
from squidgets3d.curves import SquidgetCurve
from squidgets3d.engine import EditRecord, SelectionReport, Session
from squidgets3d.errors import InputError
from squidgets3d.events import WORKFLOWS, ControllerSample
from squidgets3d.keyframes import keyframes_xml, write_keyframe_files
from squidgets3d.recording import Recording, read_recording

log = logging.getLogger(__name__)

REPORT_FORMAT = "squidgets3d-replay-report"
REPORT_VERSION = 1
EDIT_KINDS = ("one_stroke", "manipulate", "drag", "correction", "restore", "scrub")
CHAIN_STEPS = 4  # poses per stretch between two bookmarks of a chain (sheet and keyframes)
CHAIN_DURATION = 2.0  # [s] of a chain's timed keyframe sequence
PROGRESS_MIN_EVENTS = 2000  # auto progress bar only for recordings at least this long
SESSION_FILE = "session.json"  # in `out`: the save action's file, rewritten at the end


@dataclass(frozen=True, eq=False)
class ReplayResult:
    """What a replay produced.

    report: the JSON-ready report (docs/replay.md); timings: wall-clock numbers [s, ms];
    records: every `EditRecord`; final_qpos: (nq,) the pose at the end; files: names of
    the files written into `out` (empty when nothing was written).
    """

    report: Mapping[str, Any]
    timings: Mapping[str, Any]
    records: tuple[EditRecord, ...] = field(repr=False)
    final_qpos: np.ndarray = field(repr=False)
    out: Path | None = None
    files: tuple[str, ...] = ()

    def summary(self) -> str:
        """A few lines for a person: what was selected and edited, and where the files are."""
        r = self.report
        s = r["summary"]
        kinds = ", ".join(f"{n} {k}" for k, n in s["by_kind"].items()) or "nothing"
        lines = [
            f"replayed {r['recording']['file']} on {r['recording']['scene']}: "
            f"{r['recording']['events']} events, {s['records']} records ({kinds})",
            f"  edits: {s['edits']}, converged {s['converged']}, plausible {s['plausible']}"
            + (f"; {len(r['input_errors'])} bad events skipped" if r["input_errors"] else ""),
        ]
        if r["recording"]["truncated"]:
            lines.append(
                f"  dropped a torn last line ({r['recording']['dropped_bytes']} bytes without a "
                "newline: the recorder stopped mid-write)"
            )
        holds = r.get("holds") or []
        if holds:
            bad = [h for h in holds if not h["held"]]
            lines.append(
                f"  hold {holds[0]['seconds']:g} s under mj_step with the keyframes' ctrl: "
                f"{len(holds) - len(bad)} of {len(holds)} poses held within "
                f"{holds[0]['tolerance'] * 100:g} cm"
            )
            for h in bad:
                drift = "unstable" if h["max_drift"] is None else f"{h['max_drift'] * 100:.1f} cm"
                lines.append(
                    f"  pose {h['pose']} cannot be held: drift {drift} ({h['worst_body']})"
                )
        for e in r["edits"]:
            if e["kind"] not in EDIT_KINDS and e["kind"] not in ("select", "nothing_selected"):
                lines.append(f"  t={e['time']:.2f}s {e['kind']:<16} {e['subject'] or '-'}")
            else:
                fit = (
                    f" fit {e['solve']['fit_max'] * 1e3:.2f} mm"
                    f"{'' if e['solve']['converged'] else ' (not converged)'}"
                    if e["solve"]
                    else ""
                )
                energy = f" energy {e['energy']:.3f}" if e["energy"] is not None else ""
                lines.append(
                    f"  t={e['time']:.2f}s {e['kind']:<16} {e['curve'] or '-'}{energy}{fit}"
                )
                sel = e.get("selection")
                if e["kind"] == "nothing_selected" and sel and sel["blocked_by"]:
                    held = ", ".join(sel["blocked_by"])
                    lines.append(
                        f"    the nearest edit ({sel['curve']}) is held by {held}: "
                        f"switch {'it' if len(sel['blocked_by']) == 1 else 'one'} off to move it"
                    )
        if self.out is not None:
            lines.append(f"report: {self.out / 'report.json'}")
            pics = [f for f in self.files if f.endswith(".png")]
            if pics:
                lines.append(f"pictures: {len(pics)} PNGs in {self.out}/ (edit_*_before/after)")
            lines.append(f"final pose(s): {self.out / 'keyframes.xml'} (MJCF <keyframe>)")
            lines.append(
                f"session: {self.out / 'session.json'} (squidgets3d session info|export|render)"
            )
            for c in self.report["chains"]:
                sheet = f", contact sheet {self.out / c['sheet']}" if c["sheet"] else ""
                lines.append(
                    f"chain {c['name']} ({' -> '.join(c['bookmarks'])}): timed keyframes "
                    f"{self.out / c['scene']}{sheet}"
                )
        return "\n".join(lines)


def _finite(value: Any) -> Any:
    """JSON-safe copy: non-finite floats become None, tuples lists, numpy scalars floats."""
    if isinstance(value, Mapping):
        return {str(k): _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    if isinstance(value, np.ndarray):
        return [_finite(v) for v in value.tolist()]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    return value


def _edit_entry(index: int, record: EditRecord, curve: SquidgetCurve | None) -> dict[str, Any]:
    stroke = record.stroke
    solve = record.solve
    return {
        "index": index,
        "time": record.time,
        "workflow": record.workflow,
        "kind": record.kind,
        "hand": stroke.hand if stroke is not None else None,
        "stroke": None
        if stroke is None
        else {"samples": len(stroke), "click": stroke.click, "end": stroke.end},
        "curve": record.curve,
        "curve_kind": curve.kind if curve is not None else None,
        "subject": record.subject,
        "energy": record.energy,
        "alternates": [{"curve": a.curve, "energy": a.energy} for a in record.alternates],
        "solve": None
        if solve is None
        else {
            "solver": solve.solver,
            "converged": solve.converged,
            "status": solve.status,
            "iterations": solve.iterations,
            "points": solve.points,
            "fit_rms": solve.fit_error,
            "fit_max": solve.fit_max,
            "violations": dict(solve.violations),
        },
        "plausibility": record.plausibility.to_dict() if record.plausibility else None,
        "moved": not np.array_equal(record.qpos_before, record.qpos_after),
        "selection": None if record.selection is None else _selection_entry(record.selection),
    }


def _selection_entry(sel: SelectionReport) -> dict[str, Any]:
    """How a one-stroke edit chose its curve (or, selecting nothing, what held it back)."""
    return {
        "curve": sel.curve,
        "attributes": list(sel.attributes),
        "hypothesis": sel.hypothesis,
        "score": sel.score,
        "coverage": sel.coverage,
        "motion": sel.motion,
        "rank": sel.rank,
        "alternatives": [
            {"curve": a.curve, "score": a.score, "motion": a.motion, "rank": a.rank}
            for a in sel.alternatives
        ],
        "blocked_by": list(sel.blocked_by),
    }


def _holds(scene: scenes.Scene, poses: list[tuple[str, np.ndarray]]) -> list[dict[str, Any]]:
    from squidgets3d.holding import hold_check

    return [{"pose": name, **hold_check(scene, q).to_dict()} for name, q in poses]


def recording_scene(
    rec: Recording,
    mjcf: str | os.PathLike[str] | None,
    sidecar: str | os.PathLike[str] | None,
) -> scenes.Scene:
    """The scene to replay `rec` on: `mjcf` (with `sidecar`), else the header meta's
    `mjcf` (and `sidecar`), else the registered scene the header names."""
    if mjcf is None and sidecar is not None:
        raise InputError("sidecar: goes with mjcf (an MJCF file to replay on)")
    meta = rec.header.meta
    if mjcf is None and isinstance(meta.get("mjcf"), str):
        mjcf = str(meta["mjcf"])
        side = meta.get("sidecar")
        sidecar = str(side) if isinstance(side, str) else None
    if mjcf is not None:
        return scenes.load_mjcf(mjcf, rec.header.scene, sidecar=sidecar)
    return scenes.load(rec.header.scene)


def replay(
    recording: str | os.PathLike[str] | Recording,
    *,
    out: str | os.PathLike[str] | None = None,
    workflow: str | None = None,
    pictures: bool = True,
    hold_seconds: float = 0.0,
    progress: bool | None = None,
    name: str | None = None,
    mjcf: str | os.PathLike[str] | None = None,
    sidecar: str | os.PathLike[str] | None = None,
    hold_check: bool = False,
) -> ReplayResult:
    """Replay a recording (a path, or a `Recording` already read) through a `Session`.

    out: folder for report.json, timings.json, keyframes.xml and (with `pictures`) the
    before/after PNGs of each edit; None writes nothing. workflow: the session's starting
    workflow (default one_stroke; `set_workflow` actions in the recording still apply).
    hold_seconds: [s] simulated hold in each plausibility report (0: none). progress: a
    tqdm bar on stderr (None: only when stderr is a terminal and the recording has at least
    `PROGRESS_MIN_EVENTS` events). name: the recording's name in the report (default: the
    file's base name). mjcf / sidecar: replay on this MJCF file (and sidecar) instead of the
    header's registered scene; by default a recording whose header `meta` names an `mjcf`
    (what `squidgets3d vr --mjcf` records) is replayed on that file (and its `sidecar`).
    hold_check: run `squidgets3d.holding.hold_check` (2 s of `mj_step` with the holding
    controls `keyframes.xml` carries) on every pose `keyframes.xml` holds, into the
    report's `holds` (and the summary names each pose that does not hold, with its drift).
    The scene starts at the header's `meta["keyframe"]` when that is a
    string, else at its default keyframe. Raises `RecordingError` for a bad recording,
    `SceneError` for an unknown scene or keyframe and `InputError` for bad options; events
    the engine rejects are skipped and listed in the report's `input_errors`.
    """
    if workflow is not None and workflow not in WORKFLOWS:
        raise InputError(f"unknown workflow {workflow!r}; known: {list(WORKFLOWS)}")
    started = time.perf_counter()
    if isinstance(recording, Recording):
        rec, file_name = recording, name or "recording"
    else:
        rec, file_name = read_recording(recording), name or Path(recording).name
    read_s = time.perf_counter() - started
    keyframe = rec.header.meta.get("keyframe")
    scene = recording_scene(rec, mjcf, sidecar)
    if isinstance(keyframe, str):
        scene.reset(keyframe)  # an unknown keyframe raises SceneError, listing the known ones
    folder = Path(out) if out is not None else None
    session = Session(  # a `save` or `export_keyframes` in the recording writes into `out`
        scene,
        workflow=workflow or "one_stroke",
        hold_seconds=hold_seconds,
        save_path=folder / SESSION_FILE if folder is not None else None,
    )
    painter = recording_scene(rec, mjcf, sidecar) if folder is not None and pictures else None
    start = scene.qpos
    edits: list[dict[str, Any]] = []
    poses: list[tuple[str, np.ndarray]] = []
    errors: list[dict[str, Any]] = []
    files: list[str] = []
    feed_ms: list[float] = []
    sample_ms: list[float] = []
    record_ms: list[dict[str, Any]] = []
    picture_s = 0.0
    show = (
        progress
        if progress is not None
        else sys.stderr.isatty() and len(rec.events) >= PROGRESS_MIN_EVENTS
    )
    bar = tqdm(total=len(rec.events), disable=not show, file=sys.stderr, unit="event", leave=False)
    try:
        for number, event in enumerate(rec.events, start=1):
            t0 = time.perf_counter()
            try:
                records = session.feed(event)
            except InputError as exc:
                errors.append({"event": number, "time": event.time, "error": str(exc)})
                records = []
            elapsed = (time.perf_counter() - t0) * 1e3
            feed_ms.append(elapsed)
            if isinstance(event, ControllerSample) and not records:
                sample_ms.append(elapsed)
            for record in records:
                index = len(edits) + 1
                curve = next((c for c in session.curves if c.name == record.curve), None)
                entry = _edit_entry(index, record, curve)
                if entry["selection"] is not None and record.kind == "one_stroke":
                    # asked now, while the constraints the edit was solved with are on
                    fits = session.fit_without(record)
                    entry["selection"]["fit_without"] = {name: fit for name, fit in fits}
                record_ms.append({"index": index, "kind": record.kind, "feed_ms": elapsed})
                entry["keyframe"] = None
                entry["pictures"] = None
                if entry["moved"]:
                    entry["keyframe"] = f"edit_{index:03d}"
                    poses.append((entry["keyframe"], record.qpos_after))
                if painter is not None and folder is not None and record.kind in EDIT_KINDS:
                    p0 = time.perf_counter()
                    from squidgets3d.replay._pictures import edit_pictures

                    before, after = edit_pictures(
                        painter, record, curve, folder, f"edit_{index:03d}", board=session.board
                    )
                    entry["pictures"] = {"before": before, "after": after}
                    files += [before, after]
                    picture_s += time.perf_counter() - p0
                edits.append(entry)
            bar.update(1)
    finally:
        bar.close()
    final = session.qpos
    poses = [("start", start), *poses, ("final", final)]
    chains = []
    for chain in session.board.chains:
        sequence = session.chain_sequence(
            chain.name, per_segment=CHAIN_STEPS, duration=CHAIN_DURATION
        )
        entry = {
            "name": chain.name,
            "bookmarks": list(chain.bookmarks),
            "parameter": chain.parameter,
            "samples": [{"key": n, "time": t} for n, _, t in sequence],
            "keyframes": f"chain_{chain.name}_keyframes.xml",
            "scene": f"chain_{chain.name}_scene.xml",
            "sheet": None,
        }
        if folder is not None:
            write_keyframe_files(
                scene,
                sequence,
                folder,
                f"chain_{chain.name}",
                comment=f"chain {chain.name} of {file_name}",
            )
            files += [entry["keyframes"], entry["scene"]]
            if painter is not None:
                from squidgets3d.replay._pictures import chain_sheet

                p0 = time.perf_counter()
                entry["sheet"] = chain_sheet(painter, session.board, chain.name, sequence, folder)
                files.append(entry["sheet"])
                picture_s += time.perf_counter() - p0
        chains.append(entry)
    by_kind = Counter(e["kind"] for e in edits)
    changed = [e for e in edits if e["solve"] is not None]
    report = _finite(
        {
            "format": REPORT_FORMAT,
            "version": REPORT_VERSION,
            "recording": {
                "file": file_name,
                "scene": rec.header.scene,
                "device": rec.header.device,
                "profile": rec.header.profile,
                "events": len(rec.events),
                "truncated": rec.truncated,
                "dropped_bytes": rec.dropped_bytes,
                "keyframe": keyframe if isinstance(keyframe, str) else None,
            },
            "options": {
                "workflow": workflow or "one_stroke",
                "pictures": bool(pictures and folder is not None),
                "hold_seconds": hold_seconds,
                "editor": type(session.editor).__name__,
                "eye_threshold": session.eye_threshold,
            },
            "summary": {
                "records": len(edits),
                "by_kind": {k: by_kind[k] for k in sorted(by_kind)},
                "edits": len(changed),
                "converged": sum(bool(e["solve"]["converged"]) for e in changed),
                "plausible": sum(
                    bool(e["plausibility"] and e["plausibility"]["plausible"]) for e in changed
                ),
                "abstraction_updates": session.curve_updates,
                "final_workflow": session.workflow,
                "disabled_constraints": sorted(session.disabled_constraints),
            },
            "edits": edits,
            "board": _board_summary(session),
            "chains": chains,
            "input_errors": errors,
            "final": {"keyframe": "final", "file": "keyframes.xml", "qpos": final},
        }
    )
    if hold_check:
        report["holds"] = _finite(_holds(scene, poses))
        by_pose = {h["pose"]: h for h in report["holds"]}
        for entry in report["edits"]:  # each edit's record says whether its pose holds
            entry["hold"] = by_pose.get(entry.get("keyframe") or "")
    total_s = time.perf_counter() - started
    timings = {
        "read_s": read_s,
        "total_s": total_s,
        "pictures_s": picture_s,
        "events": len(rec.events),
        "per_event_ms": _percentiles(feed_ms),
        "per_drawing_sample_ms": _percentiles(sample_ms),
        "records": record_ms,
    }
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        text = json.dumps(report, indent=1, sort_keys=True, allow_nan=False) + "\n"
        atomic_write_text(folder / "report.json", text)
        atomic_write_text(
            folder / "timings.json", json.dumps(_finite(timings), indent=1, sort_keys=True) + "\n"
        )
        atomic_write_text(
            folder / "keyframes.xml",
            keyframes_xml(
                scene.model,
                poses,
                comment=f"poses replayed from {file_name} on {scene.name}",
                scene=scene,
            ),
        )
        session.save(folder / SESSION_FILE)
        files = ["report.json", "timings.json", "keyframes.xml", SESSION_FILE, *files]
    return ReplayResult(
        report=report,
        timings=timings,
        records=tuple(session.records),
        final_qpos=final,
        out=folder,
        files=tuple(files),
    )


def _board_summary(session: Session) -> dict[str, Any]:
    """The canvases, bookmarks and chains at the end of the replay."""
    board = session.board
    return {
        "canvases": [{"name": c.name, "visible": c.visible} for c in board.canvases],
        "bookmarks": [{"name": b.name, "canvas": b.canvas} for b in board.bookmarks],
        "chains": [
            {"name": c.name, "bookmarks": list(c.bookmarks), "parameter": c.parameter}
            for c in board.chains
        ],
    }


def _percentiles(values: list[float]) -> dict[str, float | int]:
    if not values:
        return {"n": 0}
    a = np.asarray(values)
    return {
        "n": int(a.size),
        "p50": float(np.percentile(a, 50)),
        "p95": float(np.percentile(a, 95)),
        "p99": float(np.percentile(a, 99)),
        "max": float(a.max()),
    }
