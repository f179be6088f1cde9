"""USD export through MuJoCo's own `mujoco.usd` exporter, where its `pxr` (usd-core) is
installed (`pip install 'squidgets3d[usd]'`): the scene at each pose as a time sample."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import mujoco
import numpy as np

from scenes import Scene
from squidgets3d.errors import InputError


def usd_available() -> bool:
    """Whether `mujoco.usd` can run here (it needs the `pxr` module of usd-core)."""
    try:
        import mujoco.usd.exporter  # noqa: F401
        import pxr  # noqa: F401
    except ImportError:
        return False
    return True


def write_usd(
    scene: Scene, qposes: Sequence[np.ndarray], folder: str | os.PathLike[str], name: str
) -> Path:
    """Write `folder/<name>/frames/frame_<n>.usda` (what `mujoco.usd.exporter.USDExporter`
    makes, with its assets beside it) with one time sample per pose; returns its path."""
    if not usd_available():
        raise InputError("USD export needs usd-core for mujoco.usd: pip install 'squidgets3d[usd]'")
    from mujoco.usd.exporter import USDExporter

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    exporter = USDExporter(
        model=scene.model, output_directory=name, output_directory_root=str(out), verbose=False
    )
    data = mujoco.MjData(scene.model)
    for q in qposes:
        data.qpos[:] = q
        mujoco.mj_forward(scene.model, data)
        exporter.update_scene(data=data)
    exporter.save_scene(filetype="usda")
    found = sorted((out / name).rglob("*.usda"))
    if not found:
        raise InputError(f"USD export: mujoco.usd wrote no .usda under {out / name}")
    return found[0]
