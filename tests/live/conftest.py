"""Fixtures of the live tests: Monado installed (or installed now), one service per test.

If Monado cannot be found or installed the tests fail loudly: they never skip.
"""

from __future__ import annotations

import json
import subprocess
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from vr.errors import MonadoNotFound
from vr.monado import REPO_ROOT, MonadoInstall, MonadoService, find_monado, start_python_in_runtime

READER = Path(__file__).with_name("openxr_reader.py")
INSTALL_SCRIPT = REPO_ROOT / "scripts" / "install_monado.sh"


@pytest.fixture(scope="session")
def monado_install() -> MonadoInstall:
    """The Monado install; runs scripts/install_monado.sh once if there is none."""
    try:
        return find_monado()
    except MonadoNotFound:
        pass
    done = subprocess.run(
        ["bash", str(INSTALL_SCRIPT)], capture_output=True, text=True, timeout=900, check=False
    )
    try:
        return find_monado()
    except MonadoNotFound as exc:
        pytest.fail(
            f"live VR tests need Monado and installing it failed (exit {done.returncode}):\n"
            f"{done.stdout}\n{done.stderr}\n{exc}",
            pytrace=False,
        )


@pytest.fixture
def monado(monado_install: MonadoInstall) -> Iterator[MonadoService]:
    """A fresh monado-service (own port and runtime folder), stopped after the test."""
    service = MonadoService(monado_install)
    service.start()
    try:
        yield service
    finally:
        service.stop()


@dataclass
class ReaderProcess:
    """The OpenXR client subprocess of a live test and its files."""

    process: subprocess.Popen[str]
    out: Path

    @property
    def ready_file(self) -> Path:
        return Path(f"{self.out}.ready")

    def wait_ready(self, timeout: float = 30.0) -> None:
        deadline = time.monotonic() + timeout
        while not self.ready_file.exists():
            if self.process.poll() is not None:
                _, err = self.process.communicate()
                pytest.fail(f"OpenXR reader exited with {self.process.returncode}:\n{err}")
            if time.monotonic() > deadline:
                self.process.kill()
                _, err = self.process.communicate()
                pytest.fail(f"OpenXR reader not FOCUSED after {timeout} s:\n{err}")
            time.sleep(0.02)

    def stop(self) -> None:
        Path(f"{self.out}.stop").write_text("stop\n")

    def finish(self, timeout: float = 20.0) -> tuple[int, str, dict[str, object] | None]:
        """Wait for the reader: (exit code, stderr, what it read or None)."""
        try:
            _, err = self.process.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            _, err = self.process.communicate()
            pytest.fail(f"OpenXR reader did not finish within {timeout} s:\n{err}")
        data = json.loads(self.out.read_text()) if self.out.exists() else None
        return self.process.returncode, err, data


@pytest.fixture
def start_reader(tmp_path: Path) -> Iterator[object]:
    """Start `tests/live/openxr_reader.py` as a client of a service (through the loader)."""
    started: list[ReaderProcess] = []

    def start(
        service: MonadoService | None = None,
        *,
        install: MonadoInstall | None = None,
        args: tuple[str, ...] = (),
        extra_env: dict[str, str] | None = None,
    ) -> ReaderProcess:
        out = tmp_path / f"read{len(started)}.json"
        process = start_python_in_runtime(
            [str(READER), str(out), *args],
            service=service,
            install=install,
            extra_env=extra_env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        reader = ReaderProcess(process, out)
        started.append(reader)
        return reader

    yield start
    for reader in started:
        if reader.process.poll() is None:
            reader.process.kill()
            reader.process.communicate()
