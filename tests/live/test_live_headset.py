"""The headset frame loop on Monado's null compositor: OpenGL (EGL surfaceless) swapchains."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from vr.monado import MonadoService, run_python_in_runtime

pytestmark = pytest.mark.live

CLIENT = Path(__file__).with_name("headset_client.py")


def test_headset_renders_frames_into_swapchains(monado: MonadoService, tmp_path: Path) -> None:
    out = tmp_path / "headset.json"
    try:
        done = run_python_in_runtime(
            [str(CLIENT), str(out), "24"],
            service=monado,
            extra_env={"MUJOCO_GL": "egl", "EGL_PLATFORM": "surfaceless"},
            timeout=60.0,
        )
    except subprocess.TimeoutExpired as exc:
        pytest.fail(f"headset client hung: {exc}\nservice log:\n{monado.log_tail()}")
    assert done.returncode == 0, f"{done.stderr}\nservice log:\n{monado.log_tail()}"
    result = json.loads(out.read_text())
    assert result["frames"] == 24
    assert result["rendered"] >= 20
    assert len(result["eyes"]) == 2
    # The red box 1 m ahead and 0.6 m below the eyes shows in both eyes, centred
    # horizontally (within the eye offset) and below the middle.
    for centroid in result["red"]:
        assert centroid is not None, result
        column, row = centroid
        assert 0.3 < column < 0.7 and row > 0.5, result
    # (Monado's remote HMD reports both views at the head centre, so there is no parallax.)
    print(
        f"headset: {result['rendered']}/{result['frames']} frames rendered, "
        f"frame time p50 {result['p50'] * 1e3:.0f} ms, p95 {result['p95'] * 1e3:.0f} ms"
    )
