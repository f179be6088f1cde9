"""monado-service life cycle: unique port, private runtime folder, readiness, clean stop."""

from __future__ import annotations

import json
import stat
import sys

import pytest

from vr.errors import MonadoStartError
from vr.monado import MonadoInstall, MonadoService, listening_tcp_ports, run_python_in_runtime

pytestmark = pytest.mark.live


def test_two_services_side_by_side(monado_install: MonadoInstall) -> None:
    with MonadoService(monado_install) as first, MonadoService(monado_install) as second:
        assert first.port != second.port
        assert first.runtime_dir != second.runtime_dir
        ports = listening_tcp_ports()
        assert first.port in ports and second.port in ports
        for service in (first, second):
            mode = stat.S_IMODE(service.runtime_dir.stat().st_mode)
            assert mode == 0o700
            assert (service.runtime_dir / "monado_comp_ipc").exists()
            config = json.loads((service.config_home / "monado" / "config_v0.json").read_text())
            assert config["remote"] == {"version": 0, "port": service.port, "view_count": 2}
            manifest = json.loads(service.manifest_path.read_text())
            assert manifest["runtime"]["library_path"] == str(monado_install.runtime_library)
            env = service.client_environment()
            assert env["XR_RUNTIME_JSON"] == str(service.manifest_path)
            assert env["XDG_RUNTIME_DIR"] == str(service.runtime_dir)
        workdir = first.workdir
    assert not workdir.exists()
    assert not first.is_running() and first.port not in listening_tcp_ports()


def test_port_in_use_is_reported(monado_install: MonadoInstall) -> None:
    with MonadoService(monado_install) as running:
        clash = MonadoService(monado_install, port=running.port, ready_timeout=1.5)
        with pytest.raises(MonadoStartError, match="monado-service"):
            clash.start()
        clash.stop()


def test_runtime_clients_run_in_this_python_environment(monado_install: MonadoInstall) -> None:
    # A child through the sysroot's loader must see the packages of this (virtual)
    # environment, not the base interpreter's: it once ran the base one and found no numba.
    done = run_python_in_runtime(
        ["-c", "import sys, numba; print(sys.prefix)"], install=monado_install, timeout=60.0
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == sys.prefix
