"""The headset view through the standard GLX binding (`XrGraphicsBindingOpenGLXlibKHR`) on an
Xvfb display, against Monado's null compositor: the binding any Linux runtime takes.

Xvfb runs on the host (its GLX is the host's Mesa); the OpenXR client runs through Monado's
loader with the sysroot's Mesa and renders client-side (direct software rendering).
`scripts/setup.sh` installs `xvfb`; without it these tests fail, they never skip.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import live_session_cli as cli
import pytest
from headset_client import check_frames

from vr import read_recording
from vr.monado import MonadoService, run_python_in_runtime
from vr.monado_remote import RemoteDriverClient

pytestmark = pytest.mark.live

CLIENT = Path(__file__).with_name("headset_client.py")


@pytest.fixture
def xvfb(tmp_path: Path) -> Iterator[str]:
    """A fresh Xvfb server on a free display number; yields its DISPLAY (":N")."""
    if shutil.which("Xvfb") is None:
        pytest.fail(
            "Xvfb not found: the GLX headset tests need it (scripts/setup.sh installs the "
            "Debian package xvfb)",
            pytrace=False,
        )
    read_end, write_end = os.pipe()
    log = (tmp_path / "xvfb.log").open("w")
    process = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write_end), "-screen", "0", "320x240x24", "-nolisten", "tcp"],
        pass_fds=(write_end,),
        stdin=subprocess.DEVNULL,
        stdout=log,
        stderr=log,
    )
    os.close(write_end)
    try:
        number = b""
        deadline = time.monotonic() + 30.0
        while not number.endswith(b"\n") and time.monotonic() < deadline:
            chunk = os.read(read_end, 16)  # Xvfb writes "N\n" once it accepts clients
            if not chunk:
                break
            number += chunk
        if not number.strip():
            process.kill()
            process.wait()
            log.close()
            pytest.fail(f"Xvfb did not start:\n{(tmp_path / 'xvfb.log').read_text()}")
        yield f":{number.decode().strip()}"
    finally:
        os.close(read_end)
        if process.poll() is None:
            process.terminate()
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        log.close()


def test_headset_renders_frames_through_glx_on_xvfb(
    monado: MonadoService, xvfb: str, tmp_path: Path
) -> None:
    out = tmp_path / "headset.json"
    try:
        done = run_python_in_runtime(
            [str(CLIENT), str(out), "24", "glx"],
            service=monado,
            extra_env={"DISPLAY": xvfb},
            timeout=120.0,
        )
    except subprocess.TimeoutExpired as exc:
        pytest.fail(f"headset client hung: {exc}\nservice log:\n{monado.log_tail()}")
    assert done.returncode == 0, f"{done.stderr}\nservice log:\n{monado.log_tail()}"
    result = json.loads(out.read_text())
    assert result["graphics"] == "glx"
    print(check_frames(result, 24), f"on Xvfb {xvfb}")


def test_live_session_with_a_display_runs_the_headset_loop_through_glx(
    monado: MonadoService, xvfb: str, tmp_path: Path
) -> None:
    frames = 30
    vr = cli.start_vr(monado, tmp_path, "--frames", str(frames), "--eye-size", "96", display=xvfb)
    with RemoteDriverClient(monado.port) as remote:
        cli.put_head(remote)
        vr.wait_live(timeout=120.0)
        for point in cli.axe_handle_stroke(offset=(0.0, 0.0, 0.1), n=10):  # a stroke in progress
            remote.send_controller("right", cli.remote_controller(point, trigger=0.9))
            time.sleep(0.05)
        code, out, err, summary = vr.wait(timeout=300.0)
    assert code == 0, err
    assert summary is not None and summary["error"] is None
    assert summary["graphics"] == "glx"  # --graphics auto with DISPLAY set
    assert summary["frames"] == frames
    assert summary["rendered"] >= 20, summary["rendered"]
    assert min(summary["overlays_per_frame"]) > 0
    assert "OpenGL through GLX" in out
    recording = read_recording(vr.recording)
    assert recording.header.meta["graphics"] == "glx"
    assert any(getattr(e, "trigger", 0.0) > 0.8 for e in recording.events)
    print(f"live session (GLX on Xvfb {xvfb}): {cli.headset_report(summary)}")
