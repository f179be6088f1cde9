"""The headset frame loop on Monado's null compositor: OpenGL (EGL surfaceless) swapchains.

With no X display the automatic binding is EGL (`XR_MNDX_egl_enable`); the GLX binding is
tested under Xvfb in `test_live_glx_binding.py`."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest
from headset_client import check_frames

from vr.monado import MonadoService, run_python_in_runtime

pytestmark = pytest.mark.live

CLIENT = Path(__file__).with_name("headset_client.py")


def test_headset_renders_frames_into_swapchains(monado: MonadoService, tmp_path: Path) -> None:
    out = tmp_path / "headset.json"
    try:
        done = run_python_in_runtime(
            [str(CLIENT), str(out), "24", "auto"],
            service=monado,
            extra_env={"MUJOCO_GL": "egl", "EGL_PLATFORM": "surfaceless", "DISPLAY": ""},
            timeout=60.0,
        )
    except subprocess.TimeoutExpired as exc:
        pytest.fail(f"headset client hung: {exc}\nservice log:\n{monado.log_tail()}")
    assert done.returncode == 0, f"{done.stderr}\nservice log:\n{monado.log_tail()}"
    result = json.loads(out.read_text())
    assert result["graphics"] == "egl"  # auto, no display, the runtime offers MNDX
    print(check_frames(result, 24))
