"""The OpenXR session life cycle shared by the input reader and the headset view.

The runtime drives a session through its event queue: READY means "call xrBeginSession",
STOPPING means "call xrEndSession", EXITING/LOSS_PENDING and instance loss mean the runtime
is gone. `SessionStatus.pump` follows those events; `SessionStatus.end` asks the runtime to
stop and waits for it, as `xrEndSession` only works once the session is STOPPING.
"""

from __future__ import annotations

import ctypes
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass

import xr

from vr.errors import RuntimeLost

logger = logging.getLogger(__name__)


def describe(exc: BaseException) -> str:
    """`TypeName: message` of an exception, for one-line errors."""
    text = str(exc).strip()
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def quietly(function: Callable[..., object], *args: object) -> None:
    """Call an OpenXR teardown function; after a lost runtime failures are expected."""
    try:
        function(*args)
    except Exception as exc:
        logger.debug("ignored during OpenXR teardown: %s", describe(exc))


@dataclass
class SessionStatus:
    """Where one session is in its life cycle, kept current by `pump`."""

    state: xr.SessionState = xr.SessionState.UNKNOWN
    running: bool = False  # between xrBeginSession and xrEndSession
    closing: bool = False  # we asked the runtime to stop the session

    def pump(
        self,
        instance: xr.Instance,
        session: xr.Session,
        *,
        on_profile_changed: Callable[[], None] | None = None,
    ) -> None:
        """Handle every queued event. Raises `RuntimeLost` when the runtime goes away or
        stops the session without being asked."""
        while True:
            try:
                event = xr.poll_event(instance)
            except xr.exception.EventUnavailable:  # pyopenxr's way of saying "queue empty"
                return
            kind = xr.StructureType(event.type)
            if kind == xr.StructureType.EVENT_DATA_INSTANCE_LOSS_PENDING:
                raise RuntimeLost("the OpenXR runtime is shutting down (instance loss pending)")
            if kind == xr.StructureType.EVENT_DATA_INTERACTION_PROFILE_CHANGED:
                if on_profile_changed is not None:
                    on_profile_changed()
            if kind != xr.StructureType.EVENT_DATA_SESSION_STATE_CHANGED:
                continue
            changed = ctypes.cast(
                ctypes.byref(event), ctypes.POINTER(xr.EventDataSessionStateChanged)
            ).contents
            self.state = xr.SessionState(changed.state)
            logger.info("OpenXR session state: %s", self.state.name)
            if self.state == xr.SessionState.READY:
                view = xr.ViewConfigurationType.PRIMARY_STEREO
                xr.begin_session(session, xr.SessionBeginInfo(primary_view_configuration_type=view))
                self.running = True
            elif self.state == xr.SessionState.STOPPING:
                xr.end_session(session)
                self.running = False
                if not self.closing:
                    raise RuntimeLost("the OpenXR runtime stopped the session")
            elif self.state in (xr.SessionState.EXITING, xr.SessionState.LOSS_PENDING):
                raise RuntimeLost(f"the OpenXR session is {self.state.name}")

    def end(self, instance: xr.Instance, session: xr.Session, timeout: float = 1.0) -> None:
        """Ask the runtime to stop the session, wait for STOPPING (ending it), up to `timeout`."""
        self.closing = True
        if not self.running:
            return
        quietly(xr.request_exit_session, session)
        deadline = time.monotonic() + timeout
        while self.running and time.monotonic() < deadline:
            try:
                self.pump(instance, session)
            except (RuntimeLost, xr.exception.XrException):
                break
            time.sleep(0.005)
        if self.running:
            quietly(xr.end_session, session)
            self.running = False
