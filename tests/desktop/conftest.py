"""A fresh Xvfb per test (a free display number, `-displayfd`) and xdotool to drive it."""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import pytest


@pytest.fixture
def xdisplay(tmp_path: Path) -> Iterator[str]:
    """The display (":N") of an Xvfb started for this test; fails (never skips) without it."""
    for tool in ("Xvfb", "xdotool"):
        if shutil.which(tool) is None:
            pytest.fail(f"{tool} is not installed: run scripts/setup.sh", pytrace=False)
    read_end, write_end = os.pipe()
    log = (tmp_path / "xvfb.log").open("w")
    process = subprocess.Popen(
        ["Xvfb", "-displayfd", str(write_end), "-screen", "0", "1600x900x24", "-nolisten", "tcp"],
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
