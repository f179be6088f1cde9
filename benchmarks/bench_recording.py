"""Benchmark of recording format v1: write latency per sample, read throughput.

Peers in the same run: a bare `json.dumps` + write + flush of the same line for writing,
and a bare `json.loads` of the same lines for reading (no validation, no events built).

    python3 benchmarks/bench_recording.py [--samples 50000]
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from squidgets3d.events import ControllerSample, InputEvent, Pose
from squidgets3d.recording._codec import encode_event
from vr import RecordingHeader, RecordingWriter, iter_recording, read_recording


def synthetic_samples(count: int, seed: int = 0) -> list[InputEvent]:
    """Two controllers at 90 Hz each drawing a noisy circle, with grip poses."""
    rng = np.random.default_rng(seed)
    events: list[InputEvent] = []
    for i in range(count):
        t = (i // 2) / 90
        angle = t * 2.0
        pos = np.array([0.3 * math.cos(angle), -0.8, 1.2 + 0.3 * math.sin(angle)])
        pos += rng.normal(0, 1e-3, 3)
        quat = rng.normal(size=4)
        pose = Pose(pos, quat / np.linalg.norm(quat))
        events.append(
            ControllerSample(
                time=t,
                hand="right" if i % 2 == 0 else "left",
                pose=pose,
                trigger=float(rng.uniform()),
                squeeze=float(rng.uniform()),
                buttons=frozenset({"a"}) if i % 7 == 0 else frozenset(),
                thumbstick=(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1))),
                grip_pose=pose,
            )
        )
    return events


def percentiles(ns: list[int]) -> str:
    us = np.array(ns) / 1e3
    p50, p95, p99 = np.percentile(us, [50, 95, 99])
    return f"p50 {p50:7.2f} us   p95 {p95:7.2f} us   p99 {p99:7.2f} us"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=50_000)
    args = parser.parse_args()
    events = synthetic_samples(args.samples)
    header = RecordingHeader(scene="axe_chopper")

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp, "bench.jsonl")
        write_ns: list[int] = []
        clock = time.perf_counter_ns
        with RecordingWriter(path, header) as writer:
            for event in events:
                start = clock()
                writer.write(event)
                write_ns.append(clock() - start)

        dicts = [encode_event(e) for e in events]
        peer_ns: list[int] = []
        with open(Path(tmp, "peer.jsonl"), "w", encoding="utf-8") as f:
            for d in dicts:
                start = clock()
                f.write(json.dumps(d) + "\n")
                f.flush()
                peer_ns.append(clock() - start)

        lines = path.read_text(encoding="utf-8").splitlines()[1:]
        start = time.perf_counter()
        rec = read_recording(path)
        read_s = time.perf_counter() - start
        assert len(rec.events) == len(events)
        start = time.perf_counter()
        count = sum(1 for _ in iter_recording(path))
        stream_s = time.perf_counter() - start
        assert count == len(events)
        start = time.perf_counter()
        with open(path, encoding="utf-8") as f:
            next(f)
            parsed = [json.loads(line) for line in f]
        peer_read_s = time.perf_counter() - start
        assert len(parsed) == len(lines)
        size_mb = path.stat().st_size / 1e6

    n = len(events)
    print(f"recording format v1, {n} controller samples (with grip pose), {size_mb:.1f} MB")
    print(f"write one sample   RecordingWriter.write     {percentiles(write_ns)}")
    print(f"  peer             json.dumps+write+flush    {percentiles(peer_ns)}")
    print(
        f"read               read_recording            {n / read_s:10,.0f} samples/s"
        f"  ({read_s / n * 1e6:6.2f} us/sample)"
    )
    print(
        f"                   iter_recording            {n / stream_s:10,.0f} samples/s"
        f"  ({stream_s / n * 1e6:6.2f} us/sample)"
    )
    print(
        f"  peer             json.loads per line       {n / peer_read_s:10,.0f} samples/s"
        f"  ({peer_read_s / n * 1e6:6.2f} us/sample)"
    )
    print(f"read cost vs bare json.loads: {read_s / peer_read_s:.1f}x")


if __name__ == "__main__":
    main()
