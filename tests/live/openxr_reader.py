"""Live-test client: read OpenXR input through `vr.openxr_input` and write it to a JSON file.

Run by the live tests as a subprocess through Monado's loader (`vr.monado`):

    python openxr_reader.py OUT.json [--stage x,y,z,yaw] [--rate HZ] [--timeout S]

Writes `OUT.json.ready` once the session is FOCUSED, reads until `OUT.json.stop` exists, the
timeout passes or the runtime goes away, then writes OUT.json. Like the product's CLI, an
OpenXR problem is one line on stderr and a non-zero exit, never a traceback:
exit 2 = no usable runtime, 3 = runtime lost mid-session.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from squidgets3d.events import ControllerSample, HeadSample
from vr.coordinates import StagePlacement
from vr.errors import VRError
from vr.openxr_input import OpenXRInput


def sample_record(sample: ControllerSample | HeadSample) -> dict[str, object]:
    record: dict[str, object] = {
        "kind": "controller" if isinstance(sample, ControllerSample) else "head",
        "time": sample.time,
        "position": sample.pose.position.tolist(),
        "orientation": sample.pose.orientation.tolist(),
        "valid": sample.tracking_valid,
    }
    if isinstance(sample, ControllerSample):
        record.update(
            hand=sample.hand,
            trigger=sample.trigger,
            squeeze=sample.squeeze,
            buttons=sorted(sample.buttons),
            thumbstick=list(sample.thumbstick),
            grip=None if sample.grip_pose is None else sample.grip_pose.position.tolist(),
        )
    return record


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("out", type=Path)
    parser.add_argument("--stage", default="0,0,0,0", help="x,y,z,yaw (m, m, m, degrees)")
    parser.add_argument("--rate", type=float, default=250.0, help="polls per second")
    parser.add_argument("--timeout", type=float, default=30.0, help="seconds to read at most")
    args = parser.parse_args()
    ready, stop = Path(f"{args.out}.ready"), Path(f"{args.out}.stop")
    result: dict[str, object] = {"samples": [], "lost_reason": None}
    samples: list[dict[str, object]] = []
    try:
        with OpenXRInput(StagePlacement.parse(args.stage)) as reader:
            result["runtime"] = reader.runtime_name
            ready.write_text("focused\n")
            started = time.monotonic()
            for count, sample in enumerate(reader.stream(rate_hz=args.rate)):
                samples.append(sample_record(sample))
                if count % 3 == 0 and (stop.exists() or time.monotonic() - started > args.timeout):
                    break
            result["profiles"] = reader.interaction_profiles
            result["lost_reason"] = reader.lost_reason
    except VRError as exc:
        print(f"squidgets3d: {exc}", file=sys.stderr)
        return 2
    result["samples"] = samples
    args.out.write_text(json.dumps(result))
    if result["lost_reason"] is not None:
        print(f"squidgets3d: live input ended: {result['lost_reason']}", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
