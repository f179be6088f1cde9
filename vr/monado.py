"""Monado, the open-source OpenXR runtime, run headless for tests and development.

`find_monado` locates an install: the private sysroot `scripts/install_monado.sh` unpacks on
Debian 12 (`<repo>/.cache/monado/sysroot`), or the system's packages on Debian 13. A sysroot
install holds trixie binaries that need trixie's glibc, so every program that loads them
(`monado-service`, and any Python process that loads the runtime library through OpenXR) runs
through the sysroot's own dynamic loader: `MonadoInstall.loader_command` builds that command
line (`ld-linux-x86-64.so.2 --library-path ... PROGRAM ARGS`); for a system install it is the
plain command.

`MonadoService` starts `monado-service` with the null compositor (no window; Vulkan through
lavapipe) and the scriptable "remote" controller driver on a unique TCP port, in a fresh
per-instance runtime folder (mode 700), and waits until it is ready by reading
`/proc/net/tcp` (connecting to the remote port would take its only client slot). Use it as a
context manager. `run_python_in_runtime` runs a Python subprocess with the client
environment (`XR_RUNTIME_JSON`, `XDG_RUNTIME_DIR`) through the same loader.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO, Literal

from squidgets3d.atomic_write import atomic_write_text
from vr.errors import MonadoNotFound, MonadoStartError

logger = logging.getLogger(__name__)

REPO_ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CACHE_DIR = REPO_ROOT / ".cache" / "monado"
INSTALL_HINT = (
    "install it with `scripts/install_monado.sh` (Debian 12: unpacks trixie's Monado into "
    ".cache/monado/sysroot; Debian 13: `apt-get install monado-service libopenxr1-monado "
    "mesa-vulkan-drivers`)"
)
_LIB_TRIPLET = "x86_64-linux-gnu"
_LOADER_NAME = "ld-linux-x86-64.so.2"
_RUNTIME_LIBRARY = "libopenxr_monado.so"
_IPC_SOCKET = "monado_comp_ipc"
_SOCKET_PATH_MAX = 107  # sizeof(sockaddr_un.sun_path) - 1 on Linux
_TCP_LISTEN = "0A"


@dataclass(frozen=True)
class MonadoInstall:
    """Where Monado is installed.

    `kind` is "sysroot" (trixie packages unpacked under `sysroot`, run through its loader)
    or "system" (the distribution's packages, run directly).
    """

    kind: Literal["sysroot", "system"]
    service: Path
    runtime_library: Path
    vulkan_icd: Path | None
    sysroot: Path | None = None

    def __post_init__(self) -> None:
        if self.kind == "sysroot" and self.sysroot is None:
            raise ValueError("a sysroot install needs its sysroot folder")

    @property
    def library_path(self) -> tuple[Path, ...]:
        """The folders the sysroot's loader searches (empty for a system install).

        Includes the subfolders that libraries find through an absolute RUNPATH or through
        update-alternatives links (pulseaudio, BLAS, LAPACK): those point at the host's /usr.
        """
        if self.sysroot is None:
            return ()
        lib = self.sysroot / "usr" / "lib" / _LIB_TRIPLET
        return (lib, lib / "pulseaudio", lib / "blas", lib / "lapack", self.sysroot / "usr" / "lib")

    @property
    def loader(self) -> Path | None:
        """The sysroot's dynamic loader, or None for a system install."""
        if self.sysroot is None:
            return None
        return self.sysroot / "usr" / "lib" / _LIB_TRIPLET / _LOADER_NAME

    def loader_command(self, program: str | os.PathLike[str], *args: str) -> list[str]:
        """The command line that runs `program args` with this install's libraries."""
        if self.loader is None:
            return [os.fspath(program), *args]
        return [
            os.fspath(self.loader),
            "--library-path",
            ":".join(os.fspath(p) for p in self.library_path),
            os.fspath(program),
            *args,
        ]

    def library_environment(self) -> dict[str, str]:
        """Variables that point Vulkan, GL and EGL at this install's drivers, not the host's."""
        env: dict[str, str] = {}
        if self.vulkan_icd is not None:
            env["VK_DRIVER_FILES"] = os.fspath(self.vulkan_icd)
            env["VK_ICD_FILENAMES"] = os.fspath(self.vulkan_icd)
        if self.sysroot is not None:
            lib = self.sysroot / "usr" / "lib" / _LIB_TRIPLET
            env["LIBGL_DRIVERS_PATH"] = os.fspath(lib / "dri")
            env["GBM_BACKENDS_PATH"] = os.fspath(lib / "gbm")
            env["__EGL_VENDOR_LIBRARY_DIRS"] = os.fspath(
                self.sysroot / "usr" / "share" / "glvnd" / "egl_vendor.d"
            )
        return env


def _find_vulkan_icd(share: Path) -> Path | None:
    icds = sorted((share / "vulkan" / "icd.d").glob("lvp_icd*.json"))
    return icds[0] if icds else None


def find_monado(cache_dir: str | os.PathLike[str] | None = None) -> MonadoInstall:
    """Locate Monado: the sysroot under `cache_dir` first, then the system's packages.

    `cache_dir` defaults to `$SQUIDGETS3D_MONADO_CACHE` or `<repo>/.cache/monado`.
    Raises `MonadoNotFound` saying how to install it.
    """
    if cache_dir is None:
        cache_dir = os.environ.get("SQUIDGETS3D_MONADO_CACHE", DEFAULT_CACHE_DIR)
    sysroot = Path(cache_dir) / "sysroot"
    service = sysroot / "usr" / "bin" / "monado-service"
    library = sysroot / "usr" / "lib" / _LIB_TRIPLET / _RUNTIME_LIBRARY
    if (Path(cache_dir) / "sysroot.done").is_file() and service.is_file() and library.is_file():
        return MonadoInstall(
            kind="sysroot",
            service=service,
            runtime_library=library,
            vulkan_icd=_find_vulkan_icd(sysroot / "usr" / "share"),
            sysroot=sysroot,
        )
    system_service = shutil.which("monado-service")
    system_library = Path("/usr/lib") / _LIB_TRIPLET / _RUNTIME_LIBRARY
    if system_service is not None and system_library.is_file():
        return MonadoInstall(
            kind="system",
            service=Path(system_service),
            runtime_library=system_library,
            vulkan_icd=_find_vulkan_icd(Path("/usr/share")),
        )
    raise MonadoNotFound(
        f"Monado not found (no finished sysroot in {sysroot}, no monado-service and "
        f"{system_library} on this system): {INSTALL_HINT}"
    )


def listening_tcp_ports() -> dict[int, set[int]]:
    """TCP ports in LISTEN state on this machine, from /proc/net/tcp{,6}: port -> socket inodes."""
    ports: dict[int, set[int]] = {}
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            if len(fields) < 10 or fields[3] != _TCP_LISTEN:
                continue
            port = int(fields[1].rsplit(":", 1)[1], 16)
            ports.setdefault(port, set()).add(int(fields[9]))
    return ports


def _socket_inodes(pid: int) -> set[int]:
    inodes: set[int] = set()
    fd_dir = Path(f"/proc/{pid}/fd")
    try:
        entries = list(fd_dir.iterdir())
    except OSError:
        return inodes
    for entry in entries:
        try:
            target = os.readlink(entry)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(int(target[8:-1]))
    return inodes


def pick_free_port() -> int:
    """A TCP port nothing listens on now (the kernel picks it; another process may still race)."""
    listening = listening_tcp_ports()
    for _ in range(20):
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
            sock.bind(("0.0.0.0", 0))
            port = int(sock.getsockname()[1])
        if port not in listening:
            return port
    raise MonadoStartError("could not find a free TCP port for Monado's remote driver")


def write_runtime_manifest(path: str | os.PathLike[str], install: MonadoInstall) -> Path:
    """Write an OpenXR runtime manifest (the file `XR_RUNTIME_JSON` names) for `install`."""
    manifest = {
        "file_format_version": "1.0.0",
        "runtime": {"name": "Monado", "library_path": os.fspath(install.runtime_library)},
    }
    out = Path(path)
    atomic_write_text(out, json.dumps(manifest, indent=2) + "\n")
    return out


def write_monado_config(config_home: str | os.PathLike[str], port: int) -> Path:
    """Write `<config_home>/monado/config_v0.json` selecting the remote driver on `port`.

    All three remote fields are needed: without them Monado falls back to port 4242.
    """
    if not 0 < port < 65536:
        raise ValueError(f"port must be in 1..65535, got {port}")
    folder = Path(config_home) / "monado"
    folder.mkdir(parents=True, exist_ok=True)
    config = {"active": "remote", "remote": {"version": 0, "port": port, "view_count": 2}}
    out = folder / "config_v0.json"
    atomic_write_text(out, json.dumps(config, indent=2) + "\n")
    return out


class MonadoService:
    """One headless `monado-service` (null compositor, remote driver), owned by this object.

    Everything lives in a fresh folder (`workdir`): the runtime folder holding the IPC socket
    (mode 700, `XDG_RUNTIME_DIR`), the config folder, the runtime manifest and the service
    log. Clients get their environment from `client_environment()`. The folder is removed
    on `stop()` unless `keep_files` is set.
    """

    def __init__(
        self,
        install: MonadoInstall | None = None,
        *,
        port: int | None = None,
        keep_files: bool = False,
        ready_timeout: float = 15.0,
    ) -> None:
        self.install = install if install is not None else find_monado()
        self._requested_port = port
        self.keep_files = keep_files
        self.ready_timeout = ready_timeout
        self.port: int = 0
        # Under /tmp rather than a test's tmp_path: the IPC socket path must stay short.
        self.workdir = Path(tempfile.mkdtemp(prefix="sq3d-monado-"))
        self.runtime_dir = self.workdir / "run"
        self.config_home = self.workdir / "config"
        self.manifest_path = self.workdir / "openxr_monado.json"
        self.log_path = self.workdir / "monado-service.log"
        self._process: subprocess.Popen[bytes] | None = None
        self._log_file: IO[bytes] | None = None
        if len(os.fspath(self.runtime_dir / _IPC_SOCKET)) > _SOCKET_PATH_MAX:
            raise MonadoStartError(f"runtime folder path too long for a socket: {self.runtime_dir}")

    # -- environment -------------------------------------------------------------------
    def service_environment(self) -> dict[str, str]:
        """The environment `monado-service` runs with."""
        env = {k: v for k, v in os.environ.items() if k not in ("LD_LIBRARY_PATH", "LD_PRELOAD")}
        env.update(self.install.library_environment())
        env.update(
            {
                "XRT_COMPOSITOR_NULL": "1",
                "XRT_NO_STDIN": "1",
                "P_OVERRIDE_ACTIVE_CONFIG": "remote",
                "XDG_RUNTIME_DIR": os.fspath(self.runtime_dir),
                "XDG_CONFIG_HOME": os.fspath(self.config_home),
            }
        )
        return env

    def client_environment(self) -> dict[str, str]:
        """Variables an OpenXR client needs to reach this service (merge into os.environ)."""
        env = self.install.library_environment()
        env["XR_RUNTIME_JSON"] = os.fspath(self.manifest_path)
        env["XDG_RUNTIME_DIR"] = os.fspath(self.runtime_dir)
        env.setdefault("XRT_LOG", "warning")
        return env

    # -- life cycle --------------------------------------------------------------------
    @property
    def pid(self) -> int | None:
        """The service's process id while it runs."""
        return None if self._process is None else self._process.pid

    def is_running(self) -> bool:
        """True while the service process is alive."""
        return self._process is not None and self._process.poll() is None

    def start(self) -> MonadoService:
        """Start the service and wait until it is ready; raises `MonadoStartError`."""
        if self._process is not None:
            raise MonadoStartError("this MonadoService was already started")
        self.runtime_dir.mkdir(mode=0o700)
        os.chmod(self.runtime_dir, 0o700)
        write_runtime_manifest(self.manifest_path, self.install)
        attempts = 1 if self._requested_port is not None else 3
        for attempt in range(attempts):
            self.port = self._requested_port or pick_free_port()
            write_monado_config(self.config_home, self.port)
            try:
                self._launch_and_wait()
                return self
            except MonadoStartError:
                self._terminate()
                if attempt + 1 == attempts:
                    raise
                logger.warning("monado-service failed on port %d; retrying", self.port)
        return self  # unreachable

    def _launch_and_wait(self) -> None:
        command = self.install.loader_command(self.install.service)
        started = time.monotonic()
        log = open(self.log_path, "ab")  # closed in _terminate
        self._log_file = log
        self._process = subprocess.Popen(
            command,
            env=self.service_environment(),
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=subprocess.STDOUT,
            cwd=self.workdir,
            start_new_session=True,
        )
        socket_path = self.runtime_dir / _IPC_SOCKET
        deadline = started + self.ready_timeout
        while True:
            if self._process.poll() is not None:
                raise MonadoStartError(
                    f"monado-service exited with code {self._process.returncode} before it "
                    f"was ready; log {self.log_path}:\n{self.log_tail()}"
                )
            if socket_path.exists() and self._owns_listening_port():
                break
            if time.monotonic() > deadline:
                raise MonadoStartError(
                    f"monado-service not ready after {self.ready_timeout:.0f} s (port "
                    f"{self.port} not listening or no {socket_path}); log {self.log_path}:\n"
                    f"{self.log_tail()}"
                )
            time.sleep(0.02)
        logger.info(
            "monado-service pid %d ready in %.2f s: remote port %d, runtime dir %s",
            self._process.pid,
            time.monotonic() - started,
            self.port,
            self.runtime_dir,
        )

    def _owns_listening_port(self) -> bool:
        inodes = listening_tcp_ports().get(self.port)
        if not inodes or self._process is None:
            return False
        return bool(inodes & _socket_inodes(self._process.pid))

    def log_tail(self, lines: int = 30) -> str:
        """The last `lines` lines of the service log."""
        try:
            text = self.log_path.read_text(errors="replace")
        except OSError:
            return "(no log)"
        return "\n".join(text.splitlines()[-lines:])

    def kill(self) -> None:
        """Kill the service at once (SIGKILL), as a crash would; files stay until `stop()`."""
        if self.is_running() and self._process is not None:
            self._process.send_signal(signal.SIGKILL)
            self._process.wait(timeout=10)

    def _terminate(self) -> None:
        process, self._process = self._process, None
        if process is not None and process.poll() is None:
            process.send_signal(signal.SIGTERM)
            try:
                process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                logger.warning("monado-service pid %d ignored SIGTERM; killing it", process.pid)
                process.kill()
                process.wait(timeout=5)
        log = self._log_file
        self._log_file = None
        if log is not None:
            log.close()

    def stop(self) -> None:
        """Stop the service (SIGTERM, then SIGKILL after 5 s) and remove its folder."""
        self._terminate()
        if not self.keep_files:
            shutil.rmtree(self.workdir, ignore_errors=True)

    def __enter__(self) -> MonadoService:
        return self.start()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()


def python_command(install: MonadoInstall, args: Sequence[str]) -> list[str]:
    """The command running `python args` with this interpreter, through `install`'s loader."""
    # The path it was started by, not its real path: a virtual environment's python is a
    # link to the base interpreter, and only through the link does it find the environment's
    # packages (the base interpreter has its own, or none).
    return install.loader_command(os.path.abspath(sys.executable), *args)


def _runtime_env(
    install: MonadoInstall, client_env: Mapping[str, str], extra_env: Mapping[str, str] | None
) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("LD_LIBRARY_PATH", "LD_PRELOAD")}
    env.pop("XR_RUNTIME_JSON", None)
    env.update(client_env)
    env.setdefault("PYTHONPATH", os.fspath(REPO_ROOT))
    if extra_env:
        env.update(extra_env)
    return env


def start_python_in_runtime(
    args: Sequence[str],
    *,
    service: MonadoService | None = None,
    install: MonadoInstall | None = None,
    extra_env: Mapping[str, str] | None = None,
    **popen_kwargs: object,
) -> subprocess.Popen[bytes]:
    """Start `python args` as an OpenXR client of `service` (or of no runtime).

    With `service`, the child gets its client environment; without, it gets the loader of
    `install` (default: `find_monado()`) but no runtime manifest. `extra_env` is applied
    last. Other keyword arguments go to `subprocess.Popen`.
    """
    if service is not None:
        install = service.install
        client_env = service.client_environment()
    else:
        install = install if install is not None else find_monado()
        client_env = install.library_environment()
    env = _runtime_env(install, client_env, extra_env)
    # Popen's overloads cannot be chosen from **popen_kwargs (text or bytes unknown)
    return subprocess.Popen(python_command(install, args), env=env, **popen_kwargs)  # type: ignore[call-overload,no-any-return]


def run_python_in_runtime(
    args: Sequence[str],
    *,
    service: MonadoService | None = None,
    install: MonadoInstall | None = None,
    extra_env: Mapping[str, str] | None = None,
    timeout: float = 60.0,
) -> subprocess.CompletedProcess[str]:
    """Run `python args` to completion as an OpenXR client (see `start_python_in_runtime`).

    Returns the completed process with text stdout and stderr captured.
    """
    if service is not None:
        install = service.install
        client_env = service.client_environment()
    else:
        install = install if install is not None else find_monado()
        client_env = install.library_environment()
    env = _runtime_env(install, client_env, extra_env)
    return subprocess.run(
        python_command(install, args),
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )
