"""Benchmark of autosave: does a step cost the same at the 500th edit as at the first?

A session on the axe scene autosaves 500 steps: scripted constraint toggles, keyframes,
undo and redo (the first and last 50 steps are these, so the windows compare like with
like), the recorded bookmark take after step 50 (bookmarks, a drag, a chain, scrubs, a
restore, undo, redo) and the recorded next-candidate take at steps 100-400 (real one-stroke
edits and corrections), so the history grows to hundreds of states. Each autosave is timed
three ways in the same run, at the same step, on the same disk:

- journal: `Session`'s autosave (the whole session file once, then one appended journal
  line per step, fsynced at most every 0.2 s, as recordings are);
- journal, fsync every step: the same lines through a second `AutosaveJournal` with
  `fsync_interval=0` (as durable against power loss as the peer);
- peer, full rewrite: what autosave did before the journal, `write_session_file` of the
  whole session (atomic: temporary file, fsync, rename, directory fsync).

    python3 benchmarks/bench_autosave.py [--steps 500]
"""

from __future__ import annotations

import argparse
import dataclasses
import tempfile
import time
from pathlib import Path

import numpy as np

import scenes
from squidgets3d.engine import Session
from squidgets3d.events import ActionEvent
from squidgets3d.persistence import AutosaveJournal, journal_path, write_session_file
from squidgets3d.recording import read_recording

RECORDINGS = Path(scenes.__file__).parent / "axe_chopper" / "recordings"
QUIET = 50
"""The first and the last this many steps are scripted ones only (the windows compared)."""
SCRIPT = (
    ("toggle_constraint", "balance"),
    ("set_keyframe", "raise"),
    ("toggle_constraint", "keep_head_level"),
    ("undo", None),
    ("redo", None),
    ("set_keyframe", "strike"),
    ("toggle_constraint", "planted_feet"),
    ("undo", None),
    ("set_keyframe", "stance"),
)


def percentiles(ns: list[int]) -> str:
    ms = np.array(ns) / 1e6
    p50, p95, p99 = np.percentile(ms, [50, 95, 99])
    return f"p50 {p50:7.3f} ms   p95 {p95:7.3f} ms   p99 {p99:7.3f} ms"


class TimedAutosave:
    """Wraps a session's autosave: times it, then the two other ways of saving that step."""

    def __init__(self, session: Session, folder: Path) -> None:
        self.session = session
        self.inner = session.document.autosave
        self.strict = AutosaveJournal(folder / "strict.session.json", fsync_interval=0.0)
        self.peer = folder / "peer.session.json"
        self.times: dict[str, list[int]] = {"journal": [], "strict": [], "peer": []}
        session.document.autosave = self  # type: ignore[method-assign]

    def __call__(self) -> None:
        clock, s = time.perf_counter_ns, self.session
        start = clock()
        self.inner()
        self.times["journal"].append(clock() - start)
        start = clock()
        if not self.strict.started:
            self.strict.write_session(s.saved())
        else:
            self.strict.step(
                workflow=s.workflow, state=s.state, done=s.history.done, undone=s.history.undone
            )
        self.times["strict"].append(clock() - start)
        start = clock()
        write_session_file(self.peer, s.saved())
        self.times["peer"].append(clock() - start)

    @property
    def steps(self) -> int:
        return len(self.times["journal"])


def replay(session: Session, name: str, offset: float) -> float:
    """Feed a recorded take with its times shifted by `offset`; returns its last time."""
    last = offset
    for event in read_recording(RECORDINGS / f"{name}.jsonl").events:
        shifted = dataclasses.replace(event, time=event.time + offset)  # type: ignore[type-var]
        session.feed(shifted)
        last = max(last, shifted.time)
    return last


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=500)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        path = folder / "bench.session.json"
        session = Session(scenes.load("axe_chopper"), autosave=path)
        timed = TimedAutosave(session, folder)
        t, i = 0.0, 0
        while timed.steps < args.steps:
            if i == QUIET:  # bookmarks, a drag, a chain, scrubs, a restore, undo, redo
                session.feed(ActionEvent(t + 0.01, "set_keyframe", "stance"))
                t = replay(session, "bookmark_chop", t + 1.0)
            if timed.steps % 100 == 0 and QUIET < timed.steps < args.steps - QUIET:
                # real one-stroke edits and a correction
                session.feed(ActionEvent(t + 0.01, "set_keyframe", "stance"))
                t = replay(session, "next_candidate", t + 1.0)
                session.feed(ActionEvent(t + 0.01, "toggle_constraint", "planted_feet"))
            name, argument = SCRIPT[i % len(SCRIPT)]
            t += 0.01
            session.feed(ActionEvent(t, name, argument))  # type: ignore[arg-type]
            i += 1
        kinds: dict[str, int] = {}
        for record in session.records:
            kinds[record.kind] = kinds.get(record.kind, 0) + 1
        history = len(session.history.done) + len(session.history.undone)
        journal_kb = journal_path(path).stat().st_size / 1e3
        base_kb = path.stat().st_size / 1e3
        peer_kb = timed.peer.stat().st_size / 1e3
        session.close()
        timed.strict.close()
        compacted_kb = path.stat().st_size / 1e3

    n = timed.steps
    print(
        f"autosave, axe_chopper, {n} steps ({', '.join(f'{k} {v}' for k, v in kinds.items())}); "
        f"history {history} entries"
    )
    print(
        f"files at the end: session file {base_kb:.1f} kB + journal {journal_kb:.1f} kB; "
        f"peer's full file {peer_kb:.1f} kB; compacted on close {compacted_kb:.1f} kB"
    )
    names = {
        "journal": "journal (fsync <= 0.2 s)",
        "strict": "journal, fsync every step",
        "peer": "peer: full rewrite",
    }
    windows = {
        "1-10": slice(0, 10),
        f"{n - 9}-{n}": slice(n - 10, n),
        f"1-{QUIET}": slice(0, QUIET),
        f"{n - QUIET + 1}-{n}": slice(n - QUIET, n),
    }
    for key, label in names.items():
        print(label)
        for name, window in windows.items():
            note = "   (step 1 writes the whole file)" if name.startswith("1-") else ""
            print(f"  steps {name:10s}{percentiles(timed.times[key][window])}{note}")
    early, late = list(windows.values())[0::2], list(windows.values())[1::2]
    print("p50 at the last steps / p50 at the first steps (target for the journal: within 2x):")
    print(f"  {'':28s} {'10 steps':>9s} {f'{QUIET} steps':>9s}")
    for key, label in names.items():
        ns = timed.times[key]
        ratios = [np.median(ns[b]) / np.median(ns[a]) for a, b in zip(early, late, strict=True)]
        print(f"  {label:28s} {ratios[0]:8.2f}x {ratios[1]:8.2f}x")
    last = windows[f"{n - QUIET + 1}-{n}"]
    p50 = {key: float(np.median(ns[last])) for key, ns in timed.times.items()}
    print(
        f"at the last {QUIET} steps the full rewrite costs {p50['peer'] / p50['journal']:.1f}x "
        f"the journal ({p50['peer'] / p50['strict']:.1f}x the journal fsyncing every step)"
    )


if __name__ == "__main__":
    main()
