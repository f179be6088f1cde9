"""Exports other tools open, each read back by a reader that is not ours: glTF by pygltflib,
PNG frames by Pillow, mp4 by ffmpeg (imageio-ffmpeg), USD by pxr (when usd-core is there)."""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from PIL import Image

import scenes
from squidgets3d.cli import main
from squidgets3d.exporting import gltf_bytes, usd_available

pygltflib = pytest.importorskip("pygltflib")


def _accessor(gltf: object, index: int, blob: bytes) -> np.ndarray:
    acc = gltf.accessors[index]  # type: ignore[attr-defined]
    view = gltf.bufferViews[acc.bufferView]  # type: ignore[attr-defined]
    dtype = np.float32 if acc.componentType == 5126 else np.uint32
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[acc.type]
    raw = blob[view.byteOffset : view.byteOffset + view.byteLength]
    return np.frombuffer(raw, dtype=dtype).reshape(acc.count, width)


def _rotate(xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    x, y, z, w = xyzw
    r = np.zeros(9)
    mujoco.mju_quat2Mat(r, np.array([w, x, y, z], dtype=float))
    return v @ r.reshape(3, 3).T


def test_gltf_of_the_keyframes_reads_back_with_the_bodies_in_place(tmp_path: Path) -> None:
    scene = scenes.load("axe_chopper")
    poses = [scene.keyframe_qpos(k) for k in scene.keyframe_names]
    path = tmp_path / "axe.glb"
    path.write_bytes(gltf_bytes(scene, poses, [0.0, 1.0, 2.5]))
    gltf = pygltflib.GLTF2().load(str(path))
    blob = gltf.binary_blob()
    nodes = {n.name: n for n in gltf.nodes}
    root = gltf.nodes[gltf.scenes[0].nodes[0]]
    assert np.allclose(root.rotation, [-math.sqrt(0.5), 0, 0, math.sqrt(0.5)])  # z up -> y up
    # the left foot's box, read back from the file, lies where MuJoCo puts it at the stance
    scene.reset("stance")
    d = scene.data
    foot = nodes["left_foot"]
    local = _accessor(gltf, gltf.meshes[foot.mesh].primitives[0].attributes.POSITION, blob)
    world = _rotate(np.array(foot.rotation), local.astype(float)) + np.array(foot.translation)
    geom = next(
        g
        for g in range(scene.model.ngeom)
        if scene.model.geom_bodyid[g] == scene.id("body", "left_foot")
    )
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    expected = (
        d.geom_xpos[geom]
        + (corners * scene.model.geom_size[geom]) @ d.geom_xmat[geom].reshape(3, 3).T
    )
    assert int(scene.model.geom_type[geom]) == int(mujoco.mjtGeom.mjGEOM_BOX)
    gaps = np.linalg.norm(world[:, None] - expected[None], axis=2).min(axis=1)
    assert gaps.max() < 1e-5  # every vertex is a box corner, to float32 precision
    assert np.linalg.norm(world.mean(axis=0) - d.geom_xpos[geom]) < 1e-5
    # the animation: at each key's time the right hand is where MuJoCo puts it
    (anim,) = gltf.animations
    hand = list(nodes).index("right_hand")
    channel = next(
        c for c in anim.channels if c.target.node == hand and c.target.path == "translation"
    )
    sampler = anim.samplers[channel.sampler]
    assert _accessor(gltf, sampler.input, blob).ravel().tolist() == [0.0, 1.0, 2.5]
    values = _accessor(gltf, sampler.output, blob)
    for i, key in enumerate(scene.keyframe_names):
        scene.reset(key)
        assert np.linalg.norm(values[i] - scene.data.xpos[scene.id("body", "right_hand")]) < 1e-6


def test_cli_export_gltf_frames_and_video_of_a_replays_keyframes(tmp_path: Path) -> None:
    recording = Path(scenes.__file__).parent / "axe_chopper" / "recordings" / "demo_chop.jsonl"
    out = tmp_path / "replay"
    assert (
        main(["replay", str(recording), "--out", str(out), "--no-pictures", "--no-hold-check"]) == 0
    )
    keys = out / "keyframes.xml"
    glb = tmp_path / "demo.glb"
    args = ["export", "--keyframes", str(keys), "--gltf", str(glb), "--size", "96x64"]
    assert main([*args, "--frames", str(tmp_path / "frames"), "--fps", "4"]) == 0
    gltf = pygltflib.GLTF2().load(str(glb))
    n_keys = open(keys).read().count("<key ")
    assert gltf.accessors[gltf.animations[0].samplers[0].input].count == n_keys
    frames = sorted((tmp_path / "frames").glob("frame_*.png"))
    assert len(frames) == (n_keys - 1) * 4 + 1  # untimed keys 1 s apart, at 4 fps
    first, last = (np.asarray(Image.open(f)) for f in (frames[0], frames[-1]))
    assert first.shape == (64, 96, 3) and np.abs(first.astype(int) - last).max() > 0
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    video = tmp_path / "demo.mp4"
    assert (
        main(
            [
                "export",
                "--keyframes",
                str(keys),
                "--video",
                str(video),
                "--size",
                "96x64",
                "--fps",
                "4",
            ]
        )
        == 0
    )
    reader = imageio_ffmpeg.read_frames(str(video))
    meta = next(reader)
    assert tuple(meta["size"]) == (96, 64)
    assert sum(1 for _ in reader) == len(frames)


def test_usd_through_mujoco_usd(tmp_path: Path) -> None:
    if not usd_available():
        from squidgets3d.errors import InputError

        with pytest.raises(InputError, match=r"pip install 'squidgets3d\[usd\]'"):
            main(["--debug", "export", "--usd", str(tmp_path)])
        pytest.skip("usd-core (pxr) is not installed: the error says how to get it")
    from pxr import Usd

    args = ["export", "--keyframe", "stance", "--keyframe", "raise", "--usd", str(tmp_path)]
    assert main(args) == 0
    (path,) = sorted(tmp_path.rglob("*.usda"))
    stage = Usd.Stage.Open(str(path))
    assert stage.GetEndTimeCode() == 2.0  # one time sample per pose
    names = {prim.GetName() for prim in stage.Traverse()}
    for geom in ("left_foot", "axe_head", "axe_handle"):
        assert any(n.startswith(f"Mesh_{geom}_id") for n in names), geom
