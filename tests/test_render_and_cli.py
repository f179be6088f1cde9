"""Headless rendering and the foundation CLI commands, run as a user would."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
from PIL import Image

import scenes
from squidgets3d.cli import main
from squidgets3d.rendering import (
    COLOURS,
    FRAME_MARGIN,
    CameraSpec,
    Overlay,
    camera_framing,
    framing_camera,
    geom_box_corners,
    render_geom_ids,
    render_image,
    scene_geoms,
)

SKY_AND_GROUND = 0.5  # the character and props cover well under half of a framed picture


def _character_share(image: np.ndarray, scene: scenes.Scene) -> float:
    """Share of pixels that differ from a render with the character hidden."""
    m = scene.model
    saved = m.geom_rgba.copy()
    moving = m.body_weldid[m.geom_bodyid] != 0
    m.geom_rgba[moving, 3] = 0.0
    try:
        empty = render_image(scene, size=(image.shape[1], image.shape[0]))
    finally:
        m.geom_rgba[:] = saved
    return float(np.mean(np.any(np.abs(image.astype(int) - empty.astype(int)) > 24, axis=-1)))


@pytest.mark.parametrize("key", ["stance", "raise", "strike"])
def test_render_shows_the_character(key: str) -> None:
    scene = scenes.load("axe_chopper")
    scene.reset(key)
    image = render_image(scene, size=(320, 240))
    assert image.shape == (240, 320, 3) and image.dtype == np.uint8
    share = _character_share(image, scene)
    assert 0.03 < share < SKY_AND_GROUND, share


def test_overlay_is_drawn_in_its_colour() -> None:
    scene = scenes.load("axe_chopper")
    line = np.array([[0.3, -0.6, 1.0], [0.3, 0.6, 1.0]])
    image = render_image(scene, size=(320, 240), overlays=[Overlay(line, COLOURS["stroke"], 0.03)])
    plain = render_image(scene, size=(320, 240))
    changed = np.any(image != plain, axis=-1)
    assert changed.mean() > 0.002
    mean = image[changed].mean(0)
    assert mean[0] > mean[2] + 60  # orange: much more red than blue


def test_cli_render_writes_png_of_the_requested_size(tmp_path: Path) -> None:
    out = tmp_path / "raise.png"
    assert main(["render", "--scene", "axe_chopper", "--keyframe", "raise", "--camera", "front",
                 "--size", "400x300", "--out", str(out)]) == 0  # fmt: skip
    assert Image.open(out).size == (400, 300)


def test_cli_errors_are_one_line(tmp_path: Path) -> None:
    command = [sys.executable, "-m", "squidgets3d", "render", "--keyframe", "swing"]
    command += ["--out", str(tmp_path / "x.png")]
    result = subprocess.run(command, capture_output=True, text=True, check=False)
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0
    assert "unknown keyframe 'swing'; known: stance, raise, strike" in result.stderr
    assert "Traceback" not in result.stderr


def test_cli_scenes_lists_every_scene(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenes"]) == 0
    out = capsys.readouterr().out
    for name in scenes.available():
        assert name in out
    assert "47 DoF" in out


def test_cli_demo_writes_pictures(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The demo replays a recording (here a one-stroke edit over the axe handle, written by
    the test; by default the bundled one) and says where the pictures and report are."""
    import json

    from squidgets3d.curves import rig_curves
    from squidgets3d.events import ControllerSample, Pose
    from squidgets3d.recording import Recording, RecordingHeader
    from vr import write_recording

    scene = scenes.load("axe_chopper")
    handle = next(c for c in rig_curves(scene) if c.name == "rig:axe_handle")
    ends = handle.world_points(scene.data) + np.array([0.0, 0.0, 0.03])
    points = np.vstack([np.linspace(ends[i], ends[i + 1], 12) for i in range(len(ends) - 1)])
    events = [
        ControllerSample(time=0.01 * (i + 1), hand="right", pose=Pose(p), trigger=1.0)
        for i, p in enumerate(points)
    ]
    events.append(
        ControllerSample(time=0.01 * (len(points) + 1), hand="right", pose=Pose(points[-1]))
    )
    recording = tmp_path / "demo.jsonl"
    header = RecordingHeader(scene="axe_chopper")
    write_recording(recording, Recording(header=header, events=tuple(events)))
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--recording", str(recording)]) == 0
    printed = capsys.readouterr().out
    assert f"pictures: {out / 'edits.png'}" in printed and str(out / "report.json") in printed
    assert (out / "edits.png").stat().st_size > 10_000
    (edit,) = json.loads((out / "report.json").read_text())["edits"]
    assert edit["kind"] == "one_stroke" and edit["curve"] == "rig:axe_handle"
    assert (out / edit["pictures"]["after"]).stat().st_size > 10_000


def _two_poses(name: str) -> tuple[scenes.Scene, np.ndarray, np.ndarray]:
    """The axe scene at stance and raise (the axe goes overhead), or the gymnasium humanoid
    (an MJCF nobody here wrote) at rest and with its right arm raised and left hip bent."""
    if name == "axe_chopper":
        scene = scenes.load("axe_chopper")
        scene.reset("stance")
        before = scene.qpos
        scene.reset("raise")
        return scene, before, scene.qpos
    import os

    import gymnasium

    path = Path(os.path.dirname(gymnasium.__file__)) / "envs" / "mujoco" / "assets"
    scene = scenes.load_mjcf(path / "humanoid.xml")
    before = scene.qpos
    after = before.copy()
    m = scene.model
    for joint, value in (
        ("right_shoulder1", -1.4),
        ("right_shoulder2", -1.2),
        ("left_hip_y", -1.5),
    ):
        after[m.jnt_qposadr[m.joint(joint).id]] = value
    return scene, before, after


def _projected(scene: scenes.Scene, camera: CameraSpec, size: tuple[int, int]) -> np.ndarray:
    """(n, 3) every framed geom's bounding-box corners through MuJoCo's own camera for
    `camera` (mjv_updateScene: its position, axes and frustum): x, y in [-1, 1] across the
    image, and the depth [m] in front of the camera."""
    m, d = scene.model, scene.data
    free = mujoco.MjvCamera()
    free.type = mujoco.mjtCamera.mjCAMERA_FREE
    free.lookat[:] = camera.lookat
    free.distance, free.azimuth, free.elevation = camera.distance, camera.azimuth, camera.elevation
    scn = mujoco.MjvScene(m, maxgeom=1000)
    mujoco.mjv_updateScene(
        m, d, mujoco.MjvOption(), None, free, int(mujoco.mjtCatBit.mjCAT_ALL), scn
    )
    gl = scn.camera[0]
    forward, up = np.array(gl.forward), np.array(gl.up)
    right = np.cross(forward, up)
    half_y = (gl.frustum_top - gl.frustum_bottom) / 2 / gl.frustum_near
    half_x = half_y * size[0] / size[1]
    rel = geom_box_corners(m, d, scene_geoms(m)) - np.array(gl.pos)
    depth = rel @ forward
    return np.column_stack([(rel @ right) / depth / half_x, (rel @ up) / depth / half_y, depth])


@pytest.mark.parametrize("name", ["axe_chopper", "humanoid"])
def test_framing_shows_every_geom_whole_before_and_after(name: str) -> None:
    """One camera for two poses, fitted to MuJoCo's geom extents: every geom of the character
    and its props projects inside the image at both poses (MuJoCo's camera), and no pixel of
    them touches the image's border (MuJoCo's segmentation rendering)."""
    scene, before, after = _two_poses(name)
    size = (640, 480)
    camera = framing_camera(scene, [before, after], size=size)
    framed = scene_geoms(scene.model)
    assert framed.size >= 10
    for q in (before, after):
        scene.set_qpos(q)
        corners = _projected(scene, camera, size)
        assert np.all(np.abs(corners[:, :2]) <= 1.0), np.abs(corners[:, :2]).max()
        assert corners[:, 2].min() > scene.model.vis.map.znear * scene.model.stat.extent
        ids = render_geom_ids(scene, camera=camera, size=size)
        on_geom = np.isin(ids, framed)
        border = np.concatenate([on_geom[0], on_geom[-1], on_geom[:, 0], on_geom[:, -1]])
        assert not border.any(), f"{name}: {int(border.sum())} border pixels on the character"
        seen = np.intersect1d(np.unique(ids), framed)
        assert seen.size >= 0.8 * framed.size  # mostly not hidden behind one another
        rows = np.flatnonzero(on_geom.any(axis=1))  # and it fills the picture's height
        assert rows.max() - rows.min() > 0.6 * size[1]


def test_framing_fits_the_tightest_side_with_the_margin() -> None:
    """The points' projection spans the image up to the margin on the tightest side: the
    camera is as close as it may be, not just far enough."""
    points = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.8], [0.3, 0.2, 0.9], [-0.3, -0.2, 0.9]])
    camera = framing_camera_points(points)
    az, el = np.radians(camera.azimuth), np.radians(camera.elevation)
    forward = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    rel = points - camera.eye
    depth = rel @ forward
    y = (rel @ up) / depth / np.tan(np.radians(45.0) / 2)
    assert y.max() == pytest.approx(1 - FRAME_MARGIN, abs=1e-3)
    assert y.min() == pytest.approx(-(1 - FRAME_MARGIN), abs=1e-3)  # centred


def framing_camera_points(points: np.ndarray) -> CameraSpec:
    return camera_framing(points, azimuth=150.0, elevation=-15.0, fovy=45.0, aspect=4 / 3)


def test_demo_pictures_keep_the_camera_and_say_why_an_edit_did_not_converge(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The bundled take's three edits: each picture pair shares its camera (the unmoved
    floor and stump are the same pixels before and after), each non-converged edit gets one
    `why not converged:` line under its summary line, and the labels name the curve, energy
    and outcome."""
    import json

    from squidgets3d.cli.demo_cmd import bundled_recording, edit_label, why_not_converged

    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--recording", str(bundled_recording())]) == 0
    printed = capsys.readouterr().out.splitlines()
    edits = json.loads((out / "report.json").read_text())["edits"]
    stuck = [e for e in edits if e["solve"] is not None and not e["solve"]["converged"]]
    assert stuck, "the bundled take has edits that do not converge"
    whys = [i for i, line in enumerate(printed) if line.startswith("    why not converged: ")]
    assert len(whys) == len(stuck)
    for i, entry in zip(whys, stuck, strict=True):
        assert (
            printed[i - 1].startswith(f"  t={entry['time']:.2f}s ")
            and entry["curve"] in (printed[i - 1])
        )
        assert printed[i] == f"    why not converged: {why_not_converged(entry)}"
        assert "mm from the stroke" in printed[i]
    assert sum(line.startswith("pictures: ") for line in printed) == 1
    for entry in edits:
        label = edit_label(entry)
        assert entry["curve"] in label and "energy" in label
        assert ("NOT converged" in label) == (entry in stuck)
        before = np.asarray(Image.open(out / entry["pictures"]["before"]))
        after = np.asarray(Image.open(out / entry["pictures"]["after"]))
        same = np.all(before == after, axis=-1).mean()
        assert same > 0.5, f"edit {entry['index']}: only {same:.0%} of the pixels unchanged"


def test_why_not_converged_names_what_the_record_holds() -> None:
    """Each cause the record can hold gives its own line: constraints found holding the curve
    (`blocked_by`), a joint at its limit, the iteration limit; converged edits get none."""
    from squidgets3d.cli.demo_cmd import why_not_converged

    solve = {"converged": False, "fit_max": 0.0123, "status": "stationary", "iterations": 7}
    entry = {
        "solve": solve,
        "selection": {"blocked_by": [], "attributes": ["right_arm"]},
        "plausibility": {"joint_limit_margin": 0.2, "tightest_joint": "right_elbow"},
    }
    assert "12.3 mm from the stroke" in (why_not_converged(entry) or "")
    assert "right_arm" in (why_not_converged(entry) or "")
    held = {**entry, "selection": {"blocked_by": ["planted_feet"], "attributes": []}}
    assert (why_not_converged(held) or "").startswith("held by planted_feet 12.3 mm")
    # switched off alone, grips gets the curve to 3.1 mm, balance to 12.0 (no closer)
    fits = {"blocked_by": [], "attributes": ["right_arm"], "fit_without": {"grips": 0.0031}}
    fits["fit_without"]["balance"] = 0.0120
    line = why_not_converged({**entry, "selection": fits}) or ""
    assert "grips holds it back (grips off: 3.1 mm); beyond that, moving right_arm" in line
    assert "balance" not in line
    fits["fit_without"]["grips"] = 0.0004  # within the solve's tolerance: it converges
    line = why_not_converged({**entry, "selection": fits}) or ""
    assert line.startswith("held by grips 12.3 mm") and "the solve converges" in line
    limit = {**entry, "plausibility": {"joint_limit_margin": 0.001, "tightest_joint": "knee"}}
    assert (why_not_converged(limit) or "").startswith("knee is at its joint limit")
    out_of_iterations = {**entry, "solve": {**solve, "status": "max_iters"}}
    assert (why_not_converged(out_of_iterations) or "").startswith("out of iterations (7)")
    assert why_not_converged({**entry, "solve": {**solve, "converged": True}}) is None
    assert why_not_converged({**entry, "solve": None}) is None
