"""`--mjcf FILE` (and `--sidecar`) on every command that loads a scene, on a character
nobody here wrote (the gymnasium humanoid), run as a user would."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation

import scenes
from squidgets3d.cli import build_parser, main
from squidgets3d.curves import rig_curves
from squidgets3d.events import ControllerSample, HeadSample, Pose
from squidgets3d.recording import RecordingHeader
from vr import RecordingWriter

HUMANOID = Path(os.path.dirname(gymnasium.__file__)) / "envs" / "mujoco" / "assets" / "humanoid.xml"
SIDECAR = {
    "format": "squidgets3d-sidecar",
    "version": 1,
    "rename_groups": {"right_upper_arm": "right_arm"},
}


@pytest.fixture
def model(tmp_path: Path) -> Path:
    """The humanoid beside a sidecar naming its right arm `right_arm`."""
    path = tmp_path / "humanoid.xml"
    shutil.copy(HUMANOID, path)
    (tmp_path / "humanoid.squidgets.json").write_text(json.dumps(SIDECAR))
    return path


def _elbow_stroke(degrees: float = 40.0) -> np.ndarray:
    """Points of the right arm's rig curve with the forearm turned about the elbow."""
    scene = scenes.load_mjcf(HUMANOID)
    p = next(c for c in rig_curves(scene) if c.name == "rig:right_upper_arm").world_points(
        scene.data
    )
    k = int(
        np.argmin(np.linalg.norm(p - scene.data.xpos[scene.id("body", "right_lower_arm")], axis=1))
    )
    axis = np.cross(p[k] - p[0], p[-1] - p[k])
    turn = Rotation.from_rotvec(np.radians(degrees) * axis / np.linalg.norm(axis))
    out = p.copy()
    out[k:] = p[k] + turn.apply(p[k:] - p[k])
    return out


def _recording(path: Path, meta: dict[str, object]) -> Path:
    stroke = _elbow_stroke(10.0)
    with RecordingWriter(path, RecordingHeader(scene="humanoid", meta=meta)) as writer:
        writer.write(HeadSample(time=0.0, pose=Pose([3.0, -0.5, 1.4])))
        for i, x in enumerate(stroke):
            writer.write(
                ControllerSample(time=1 + 0.01 * i, hand="right", pose=Pose(x), trigger=1.0)
            )
        writer.write(ControllerSample(time=2.0, hand="right", pose=Pose(stroke[-1]), trigger=0.0))
    return path


def test_render_and_curves_take_mjcf_and_sidecar(model: Path, tmp_path: Path) -> None:
    png = tmp_path / "h.png"
    assert main(["render", "--mjcf", str(model), "--size", "160x120", "--out", str(png)]) == 0
    assert Image.open(png).size == (160, 120)
    out = tmp_path / "c.json"
    args = ["curves", "--mjcf", str(model), "--kinds", "silhouette", "--size", "160x120"]
    assert main([*args, "--out", str(tmp_path / "c.png"), "--json", str(out)]) == 0
    names = [c["name"] for c in json.loads(out.read_text())["curves"]]
    assert "rig:right_arm" in names and "rig:right_upper_arm" not in names  # the sidecar's
    other = tmp_path / "other.json"
    other.write_text(json.dumps({**SIDECAR, "rename_groups": {"right_upper_arm": "arm_r"}}))
    args += ["--sidecar", str(other), "--no-rig"]
    assert main([*args, "--out", str(tmp_path / "d.png"), "--json", str(out)]) == 0


def test_match_without_a_curves_file_uses_the_scenes_curves(
    model: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    stroke = tmp_path / "stroke.json"
    stroke.write_text(json.dumps({"points": _elbow_stroke(10.0).tolist()}))
    assert main(["match", str(stroke), "--mjcf", str(model), "--top-k", "1"]) == 0
    assert json.loads(capsys.readouterr().out)["matches"][0]["name"] == "rig:right_arm"
    assert main(["match", str(stroke), str(stroke), "--mjcf", str(model)]) == 2  # both


def test_replay_demo_and_session_export_on_an_mjcf(model: Path, tmp_path: Path) -> None:
    bare = _recording(tmp_path / "bare.jsonl", {})
    out = tmp_path / "replay"
    assert (
        main(["replay", str(bare), "--mjcf", str(model), "--out", str(out), "--no-pictures"]) == 0
    )
    report = json.loads((out / "report.json").read_text())
    assert [(e["kind"], e["curve"]) for e in report["edits"]] == [("one_stroke", "rig:right_arm")]
    # the humanoid's motors cannot hold the edited pose with constant controls: it says so
    (edit,) = report["edits"]
    assert edit["hold"]["held"] is False and edit["hold"]["max_drift"] > 0.5
    # a recording `vr --mjcf` made names its file: replay needs no --mjcf
    named = _recording(tmp_path / "named.jsonl", {"mjcf": str(model)})
    again = tmp_path / "again"
    assert main(["replay", str(named), "--out", str(again), "--no-pictures"]) == 0
    assert json.loads((again / "report.json").read_text())["edits"] == report["edits"]
    demo = tmp_path / "demo"
    args = ["demo", "--mjcf", str(model), "--recording", str(bare), "--out", str(demo)]
    assert main([*args, "--no-pictures"]) == 0
    assert (demo / "report.json").is_file()
    session = out / "session.json"
    keys = tmp_path / "keys"
    # the session names a model outside its folder: refused unless given on the command line
    assert main(["session", "export", str(session), "--out", str(keys)]) == 2
    args = ["session", "export", str(session), "--mjcf", str(model), "--out", str(keys)]
    assert main([*args, "--sidecar", str(model.with_name("humanoid.squidgets.json"))]) == 0
    # the standalone file holds exactly the exported key (the humanoid's <size nkey="5"> goes)
    assert (keys / "poses_keyframes.xml").read_text().count("<key ") == 1
    assert scenes.load_mjcf(keys / "poses_scene.xml").model.nkey == 1


def test_vr_takes_mjcf_and_records_it(model: Path) -> None:
    from squidgets3d.cli.vr_cmd import scene_meta

    args = build_parser().parse_args(["vr", "--mjcf", str(model), "--sidecar", str(model)])
    assert scene_meta(args) == {"mjcf": str(model.resolve()), "sidecar": str(model.resolve())}
    assert scene_meta(build_parser().parse_args(["vr"])) == {}
    with pytest.raises(SystemExit):
        build_parser().parse_args(["vr", "--scene", "desk_lamp", "--mjcf", str(model)])
