"""Fuzzing every reader of input files with 10,000+ structural mutations of the real files.

The mutations and the judge are `tests/_reader_fuzz.py`'s (the default test run uses a few
hundred of them through hypothesis). Readers: scene definitions (each registered scene),
`match` STROKE.json and CURVES.json (read and matched), session files (read, checked against
the scene, `mjcf` resolved), recordings. Each outcome is counted:

- valid: an object came back, every number in it finite;
- refused: the project's own error, naming the file (and the field);
- uncaught / unnamed / non-finite: another exception, an error that does not name the file,
  a non-finite number accepted;
- segfault: the worker process died (it is restarted after the input that killed it);
- hang: one input took longer than --timeout seconds.

Inputs are read in worker processes, one after another, so a crash is caught and counted.
The read time of each input is printed as p50/p95/p99 per reader, next to a peer: a bare
`json.loads` of the same bytes (no checks).

    .venv/bin/python benchmarks/fuzz_readers.py [--examples 10000] [--seed 0]

Exit status 1 when anything but valid or refused happened.

Measured (December 2026, 2 shared cores, seed 0, 12,000 inputs, 85 s): 917 valid, 11,083
refused, 0 uncaught, 0 unnamed, 0 non-finite, 0 segfaults, 0 hangs. The same mutations on
the definition reader before issue 17 (500 axe definitions, one fork each): 180 uncaught or
unnamed errors, 7 segfaults, 2 non-finite values accepted.
"""

from __future__ import annotations

import argparse
import json
import logging
import random
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path
from types import FrameType

# the packages first: tests/ (added to the path for _reader_fuzz) has folders of their names
import constraints  # noqa: F401
import scenes  # noqa: F401
import squidgets3d  # noqa: F401
import vr  # noqa: F401

ROOT = Path(__file__).resolve().parents[1]
sys.path.append(str(ROOT / "tests"))

BAD = ("uncaught", "unnamed", "non-finite", "segfault", "hang")


class Hang(Exception):
    pass


def _alarm(signum: int, frame: FrameType | None) -> None:
    raise Hang


def _classify(error: Exception) -> str:
    text = str(error)
    if text.startswith("non-finite"):
        return "non-finite"
    if text.startswith("uncaught"):
        return "uncaught"
    return "unnamed"


def worker(first: int, count: int, seed: int, timeout: float) -> None:
    """Read inputs `first` .. `first + count - 1`; one line per input on stdout:
    "start I" before it, "done I READER OUTCOME SECONDS PEER_SECONDS DETAIL" after."""
    import _reader_fuzz as F

    logging.disable(logging.WARNING)  # the recording reader's warning per torn line
    folder = Path(tempfile.mkdtemp(prefix="fuzz_readers_"))
    readers = [
        *F.definition_readers(),
        *F.match_readers(folder / "bases" / "match"),
        F.session_reader(folder / "bases" / "session"),
        F.recording_reader(),
    ]
    signal.signal(signal.SIGALRM, _alarm)
    for i in range(first, first + count):
        reader = readers[i % len(readers)]
        rng = random.Random(f"{seed}:{i}")
        data = F.mutation_for(reader, rng)
        case = folder / "case"
        case.mkdir(exist_ok=True)
        path = case / reader.file_name
        path.write_bytes(data)
        print(f"start {i}", flush=True)
        detail = ""
        signal.setitimer(signal.ITIMER_REAL, timeout)
        start = time.perf_counter()
        try:
            outcome = reader.check(path)
        except F.Escaped as exc:
            outcome, detail = _classify(exc), str(exc)[:300]
        except Hang:
            outcome = "hang"
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        seconds = time.perf_counter() - start
        peer = time.perf_counter()
        try:
            json.loads(data)
        except ValueError:
            pass
        peer_seconds = time.perf_counter() - peer
        name = reader.name.replace(" ", "_")
        print(f"done {i} {name} {outcome} {seconds:.6f} {peer_seconds:.6f} {detail!r}", flush=True)


def _percentiles(values: list[float]) -> str:
    import numpy as np

    if not values:
        return "-"
    p50, p95, p99 = np.percentile(np.array(values) * 1e3, [50, 95, 99])
    return f"{p50:.2f}/{p95:.2f}/{p99:.2f}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--examples", type=int, default=10_000, help="inputs in all")
    parser.add_argument("--seed", type=int, default=0, help="seed of the mutations")
    parser.add_argument("--timeout", type=float, default=10.0, help="seconds per input")
    parser.add_argument("--worker", nargs=2, type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        worker(args.worker[0], args.worker[1], args.seed, args.timeout)
        return 0

    counts: dict[str, Counter[str]] = defaultdict(Counter)
    times: dict[str, list[float]] = defaultdict(list)
    peers: dict[str, list[float]] = defaultdict(list)
    details: list[str] = []
    started = time.perf_counter()
    next_input = 0
    while next_input < args.examples:
        command = [
            sys.executable,
            str(Path(__file__).resolve()),
            "--worker",
            str(next_input),
            str(args.examples - next_input),
            "--seed",
            str(args.seed),
            "--timeout",
            str(args.timeout),
        ]
        child = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, text=True)
        assert child.stdout is not None
        current = None
        for line in child.stdout:
            word, index, *rest = line.rstrip("\n").split(" ", 6)
            if word == "start":
                current = int(index)
                continue
            reader, outcome, seconds, peer, detail = rest
            counts[reader][outcome] += 1
            times[reader].append(float(seconds))
            peers[reader].append(float(peer))
            if outcome in BAD:
                details.append(f"input {index} ({reader}): {outcome} {detail}")
            next_input = int(index) + 1
            current = None
        child.wait()
        if current is not None:  # the worker died reading input `current`
            counts["(worker)"]["segfault" if child.returncode < 0 else "uncaught"] += 1
            details.append(f"input {current}: worker died with status {child.returncode}")
            next_input = current + 1
        elif child.returncode != 0:  # failed between inputs: a bug of this script
            print(f"worker failed outside any input (status {child.returncode}), at {next_input}")
            return 1
    elapsed = time.perf_counter() - started

    outcomes = ("valid", "refused", *BAD)
    header = f"{'reader':<34}" + "".join(f"{o:>11}" for o in outcomes)
    print(f"{args.examples} mutated inputs, seed {args.seed}, {elapsed:.0f} s")
    print(header + f"{'read ms p50/p95/p99':>26}{'json.loads ms':>22}")
    total: Counter[str] = Counter()
    for reader in sorted(counts):
        total.update(counts[reader])
        row = f"{reader:<34}" + "".join(f"{counts[reader][o]:>11}" for o in outcomes)
        print(row + f"{_percentiles(times[reader]):>26}{_percentiles(peers[reader]):>22}")
    print(f"{'total':<34}" + "".join(f"{total[o]:>11}" for o in outcomes))
    for line in details[:40]:
        print(line)
    return 1 if any(total[o] for o in BAD) else 0


if __name__ == "__main__":
    sys.exit(main())
