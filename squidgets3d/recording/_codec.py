"""Event lines of format v1: events to JSON objects and back, with every field checked.

A line is one JSON object with `t` (seconds since the start of the recording) and `type`;
the remaining fields depend on the type (see docs/recording-format.md).
"""

from __future__ import annotations

import json
from typing import Any, Final

import numpy as np

from squidgets3d import strict_json
from squidgets3d.errors import InputError
from squidgets3d.events import ActionEvent, ControllerSample, HeadSample, InputEvent, Pose
from squidgets3d.recording import _fields as F

CONTROLLER_FIELDS: Final = (
    "t",
    "type",
    "hand",
    "pos",
    "quat",
    "trigger",
    "squeeze",
    "buttons",
    "stick",
    "valid",
)
CONTROLLER_OPTIONAL: Final = ("grip_pos", "grip_quat")
HEAD_FIELDS: Final = ("t", "type", "pos", "quat", "valid")
ACTION_FIELDS: Final = ("t", "type", "action", "arg")

EVENT_TYPES: Final = {
    "action": (ACTION_FIELDS, ()),
    "controller": (CONTROLLER_FIELDS, CONTROLLER_OPTIONAL),
    "head": (HEAD_FIELDS, ()),
}
"""Event type -> (required fields, optional fields)."""

_UNIT_ROUNDING: Final = 8 * float(np.finfo(float).eps)


def encode_event(event: InputEvent) -> dict[str, Any]:
    """The JSON object of one event line (floats kept exact: `json` writes them by repr)."""
    if isinstance(event, ControllerSample):
        line: dict[str, Any] = {
            "t": event.time,
            "type": "controller",
            "hand": event.hand,
            "pos": event.pose.position.tolist(),
            "quat": event.pose.orientation.tolist(),
            "trigger": event.trigger,
            "squeeze": event.squeeze,
            "buttons": sorted(event.buttons),
            "stick": list(event.thumbstick),
            "valid": event.tracking_valid,
        }
        if event.grip_pose is not None:
            if not isinstance(event.grip_pose, Pose):  # ControllerSample does not check it
                raise F.FieldError(
                    "grip_pos",
                    "expected grip_pose to be a Pose or None, "
                    f"got {type(event.grip_pose).__name__}",
                )
            line["grip_pos"] = event.grip_pose.position.tolist()
            line["grip_quat"] = event.grip_pose.orientation.tolist()
        return line
    if isinstance(event, HeadSample):
        return {
            "t": event.time,
            "type": "head",
            "pos": event.pose.position.tolist(),
            "quat": event.pose.orientation.tolist(),
            "valid": event.tracking_valid,
        }
    if isinstance(event, ActionEvent):
        return {"t": event.time, "type": "action", "action": event.action, "arg": event.argument}
    raise F.FieldError(
        None,
        f"cannot record a {type(event).__name__}; expected ControllerSample, HeadSample or "
        "ActionEvent",
    )


def check_fields(obj: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """Validate a decoded event line; returns (type, checked and converted fields).

    Raises `FieldError` for a missing, unknown or invalid field; never builds an event.
    """
    kind = obj.get("type")
    if not isinstance(kind, str) or kind not in EVENT_TYPES:
        raise F.FieldError(
            "type",
            f"unknown event type {F.show(kind)}; known: {', '.join(sorted(EVENT_TYPES))}",
        )
    required, optional = EVENT_TYPES[kind]
    for name in obj:
        if name not in required and name not in optional:
            known = ", ".join(sorted(required + optional))
            raise F.FieldError(name, f"unknown field for a {kind} event; known: {known}")
    for name in required:
        if name not in obj:
            raise F.FieldError(name, f"missing; a {kind} event needs {', '.join(required)}")
    out: dict[str, Any] = {"t": F.time(obj["t"])}
    if kind == "controller":
        out["hand"] = F.hand(obj["hand"])
        out["pos"] = F.position(obj["pos"], "pos")
        out["quat"] = F.quaternion(obj["quat"], "quat")
        out["trigger"] = F.unit_interval(obj["trigger"], "trigger")
        out["squeeze"] = F.unit_interval(obj["squeeze"], "squeeze")
        out["buttons"] = F.buttons(obj["buttons"])
        out["stick"] = F.stick(obj["stick"])
        out["valid"] = F.boolean(obj["valid"], "valid")
        has_pos, has_quat = "grip_pos" in obj, "grip_quat" in obj
        if has_pos != has_quat:
            given, absent = ("grip_pos", "grip_quat") if has_pos else ("grip_quat", "grip_pos")
            raise F.FieldError(absent, f"missing; {given} and {absent} come together or not at all")
        if has_pos:
            out["grip_pos"] = F.position(obj["grip_pos"], "grip_pos")
            out["grip_quat"] = F.quaternion(obj["grip_quat"], "grip_quat")
    elif kind == "head":
        out["pos"] = F.position(obj["pos"], "pos")
        out["quat"] = F.quaternion(obj["quat"], "quat")
        out["valid"] = F.boolean(obj["valid"], "valid")
    else:
        out["action"] = F.action(obj["action"])
        out["arg"] = F.action_argument(out["action"], obj["arg"])
    return kind, out


def exact_pose(position: list[float], quat: list[float]) -> Pose:
    """A `Pose` through its validating constructor (which keeps unit quaternions bit for bit,
    so recorded poses replay exactly)."""
    return Pose(np.array(position, dtype=float), np.array(quat, dtype=float))


def build_event(kind: str, fields: dict[str, Any]) -> InputEvent:
    """The event for fields checked by `check_fields`, through the `squidgets3d.events`
    constructors (their `InputError` becomes a `FieldError` on the line as a whole)."""
    try:
        if kind == "controller":
            grip = None
            if "grip_pos" in fields:
                grip = exact_pose(fields["grip_pos"], fields["grip_quat"])
            return ControllerSample(
                time=fields["t"],
                hand=fields["hand"],
                pose=exact_pose(fields["pos"], fields["quat"]),
                trigger=fields["trigger"],
                squeeze=fields["squeeze"],
                buttons=fields["buttons"],
                thumbstick=(fields["stick"][0], fields["stick"][1]),
                tracking_valid=fields["valid"],
                grip_pose=grip,
            )
        if kind == "head":
            return HeadSample(
                time=fields["t"],
                pose=exact_pose(fields["pos"], fields["quat"]),
                tracking_valid=fields["valid"],
            )
        return ActionEvent(time=fields["t"], action=fields["action"], argument=fields["arg"])
    except InputError as exc:
        raise F.FieldError(None, f"invalid {kind} event: {exc}") from exc


class Truncated(Exception):
    """The line is not valid JSON (or not valid UTF-8): maybe a truncated last line."""


def parse_line(raw: bytes) -> dict[str, Any]:
    """Decode one line (bytes without its newline) into a JSON object.

    Raises `Truncated` when the bytes are not valid UTF-8 or not valid JSON (the caller
    decides whether that is a truncated last line or an error), `FieldError` otherwise.
    """
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise Truncated(f"not valid UTF-8 at byte {exc.start + 1}") from exc
    if not text.strip():
        raise F.FieldError(None, "empty line; every line must be one JSON object")
    try:
        obj = strict_json.loads(text)
    except strict_json.ConstantRefused as exc:
        raise F.FieldError(
            None, f"{exc.token} is not a valid number here; recordings hold finite numbers only"
        ) from None
    except strict_json.DuplicateKey as exc:
        raise F.FieldError(exc.key, "given twice in one line") from None
    except strict_json.InvalidJSON as exc:
        raise Truncated(f"invalid JSON: {exc.msg} at column {exc.colno}") from None
    except strict_json.NestedTooDeep:
        raise F.FieldError(None, "JSON nested too deeply") from None
    except strict_json.StrictJSONError as exc:  # e.g. an integer with thousands of digits
        raise F.FieldError(None, f"invalid JSON value: {exc}") from None
    if not isinstance(obj, dict):
        raise F.FieldError(None, f"expected a JSON object, got {F.show(obj)}")
    return obj


def dump_line(obj: dict[str, Any]) -> bytes:
    """One compact JSON line with its newline; floats by repr, so they read back bit-exact."""
    text = json.dumps(obj, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return text.encode("utf-8") + b"\n"
