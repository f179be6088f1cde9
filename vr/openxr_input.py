"""Live controller and head input from an OpenXR runtime, headless (no graphics binding).

`OpenXRInput` creates an instance with `XR_MND_headless` and `XR_KHR_convert_timespec_time`,
a session without a graphics binding, and one action set: aim and grip poses, trigger and
squeeze values, the thumbstick, the face/menu/system buttons and the thumbstick click, for
both hands, and a haptic output (`vibrate`), with suggested bindings for Valve Index, Oculus
Touch, HTC Vive, Windows Mixed Reality and the Khronos simple controller from the bindings
table (`vr.bindings`, `vr/bindings.json`). Each `poll()` syncs the actions and locates every
pose in STAGE space at the current time, checks the position and orientation valid bits, copies
the values out of the ctypes structs and converts them to the scene's world frame (one call
of `vr.coordinates.openxr_pose_to_world`). It returns `ControllerSample`s (one per hand) and
a `HeadSample` (the VIEW space), exactly the input events a recording holds.

Errors:
- no runtime installed, or the runtime's service not running: `vr.errors.RuntimeUnavailable`
  with one message saying what to install or start (and that replay works without a headset);
- the session never becomes FOCUSED: `vr.errors.SessionNotFocused`;
- the runtime goes away mid-session (service killed, instance or session lost, the runtime
  asks the session to exit): `poll()` raises `vr.errors.RuntimeLost`; `stream()` catches it
  and simply ends, leaving the reason in `OpenXRInput.lost_reason`.

Headless sessions have no `xrWaitFrame`, so times come from `xrConvertTimespecTimeToTimeKHR`
(CLOCK_MONOTONIC), called through the function pointer from `xrGetInstanceProcAddr`. Sample
times are XrTime in seconds (runtime clock, strictly increasing).
"""

from __future__ import annotations

import ctypes
import logging
import math
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from types import TracebackType
from typing import Any

import xr

from squidgets3d.events import HANDS, ControllerSample, Hand, HeadSample, Pose
from vr._xr_session import SessionStatus, describe, quietly
from vr.bindings import DEFAULT_BINDINGS, Bindings
from vr.coordinates import StagePlacement, openxr_pose_to_world
from vr.errors import RuntimeLost, RuntimeUnavailable, SessionNotFocused, VRError

logger = logging.getLogger(__name__)

REPLAY_HINT = "Without a headset, `squidgets3d replay RECORDING` replays a recorded session."
NO_RUNTIME_MESSAGE = (
    "No OpenXR runtime found ({detail}). Install one and make it the active runtime (Monado, "
    "started with `monado-service`, or SteamVR), or point XR_RUNTIME_JSON at a runtime "
    "manifest (`vr.runtime_advice` says how on this machine). " + REPLAY_HINT
)
NOT_RUNNING_MESSAGE = (
    "The OpenXR runtime is installed but not answering ({detail}). Start it (Monado: run "
    "`monado-service`; SteamVR: start SteamVR) and try again. " + REPLAY_HINT
)

_POSE_VALID = xr.SpaceLocationFlags.POSITION_VALID_BIT | xr.SpaceLocationFlags.ORIENTATION_VALID_BIT
# Errors that mean the runtime is gone once the session is running.
_LOST_ERRORS: tuple[type[Exception], ...] = (
    xr.exception.InstanceLostError,
    xr.exception.SessionLostError,
    xr.exception.RuntimeFailureError,
    xr.exception.SessionLossPending,
)


@dataclass(frozen=True)
class ActionSpec:
    """One OpenXR action: `name`, its type, and the event button it reports (if any)."""

    name: str
    kind: xr.ActionType
    button: str | None = None


ACTIONS: tuple[ActionSpec, ...] = (
    ActionSpec("aim_pose", xr.ActionType.POSE_INPUT),
    ActionSpec("grip_pose", xr.ActionType.POSE_INPUT),
    ActionSpec("trigger", xr.ActionType.FLOAT_INPUT),
    ActionSpec("squeeze", xr.ActionType.FLOAT_INPUT),
    ActionSpec("thumbstick", xr.ActionType.VECTOR2F_INPUT),
    ActionSpec("button_a", xr.ActionType.BOOLEAN_INPUT, "a"),
    ActionSpec("button_b", xr.ActionType.BOOLEAN_INPUT, "b"),
    ActionSpec("menu", xr.ActionType.BOOLEAN_INPUT, "menu"),
    ActionSpec("system", xr.ActionType.BOOLEAN_INPUT, "system"),
    ActionSpec("thumbstick_click", xr.ActionType.BOOLEAN_INPUT, "thumbstick"),
    ActionSpec("haptic", xr.ActionType.VIBRATION_OUTPUT),
)

# Interaction profile -> action name -> (left, right) input component (None: that hand has
# no such input), derived from the bindings table `vr/bindings.json` (`vr.bindings`).
PROFILE_BINDINGS: dict[str, dict[str, tuple[str | None, str | None]]] = {
    profile: dict(table) for profile, table in DEFAULT_BINDINGS.profiles.items()
}


def suggested_binding_paths(
    bindings: Bindings = DEFAULT_BINDINGS,
) -> dict[str, list[tuple[str, str]]]:
    """Profile -> [(action name, full binding path)], as suggested to the runtime."""
    return bindings.binding_paths()


def _clamp(value: float, low: float, high: float) -> float:
    return min(max(value, low), high) if math.isfinite(value) else 0.0


class OpenXRInput:
    """A headless OpenXR session reading both controllers and the head.

    placement: where the user's stage sits in the scene (default: world origin, scale 1).
    focus_timeout [s]: how long `open()` waits for the session to become FOCUSED.
    """

    def __init__(
        self,
        placement: StagePlacement | None = None,
        *,
        application_name: str = "squidgets3d",
        focus_timeout: float = 5.0,
        bindings: Bindings = DEFAULT_BINDINGS,
    ) -> None:
        self.bindings = bindings
        self.placement = placement if placement is not None else StagePlacement()
        self.application_name = application_name
        self.focus_timeout = focus_timeout
        self.lost_reason: str | None = None
        self.runtime_name = ""
        self.interaction_profiles: dict[str, str] = {}
        self._instance: xr.Instance | None = None
        self._session: xr.Session | None = None
        self._status = SessionStatus()
        self._actions: dict[str, xr.Action] = {}
        self._action_set: xr.ActionSet | None = None
        self._hand_paths: dict[str, xr.Path] = {}
        self._spaces: list[xr.Space] = []
        self._aim: dict[str, xr.Space] = {}
        self._grip: dict[str, xr.Space] = {}
        self._base: xr.Space | None = None
        self._view: xr.Space | None = None
        self._convert_time: Any = None  # a ctypes function pointer, once resolved
        self._last_pose: dict[str, Pose] = {}
        self._last_time = -math.inf

    # -- setup ---------------------------------------------------------------------
    def open(self) -> OpenXRInput:
        """Create instance, session, actions and spaces; wait until FOCUSED."""
        try:
            self._create_instance()
            self._create_session()
            self._create_actions()
            self._create_spaces()
        except VRError:
            self.close()
            raise
        except xr.exception.XrException as exc:
            self.close()
            raise RuntimeUnavailable(NOT_RUNNING_MESSAGE.format(detail=describe(exc))) from exc
        self._wait_until_focused()
        return self

    def _create_instance(self) -> None:
        extensions = [xr.MND_HEADLESS_EXTENSION_NAME, xr.KHR_CONVERT_TIMESPEC_TIME_EXTENSION_NAME]
        try:
            available = {
                (
                    e.extension_name.decode()
                    if isinstance(e.extension_name, bytes)
                    else e.extension_name
                )
                for e in xr.enumerate_instance_extension_properties()
            }
        except xr.exception.RuntimeUnavailableError as exc:
            raise RuntimeUnavailable(NO_RUNTIME_MESSAGE.format(detail=describe(exc))) from exc
        except xr.exception.XrException as exc:
            raise RuntimeUnavailable(NOT_RUNNING_MESSAGE.format(detail=describe(exc))) from exc
        missing = [name for name in extensions if name not in available]
        if missing:
            raise RuntimeUnavailable(
                f"The active OpenXR runtime lacks {', '.join(missing)}, needed for live input "
                "without the headset view (Monado has them). " + REPLAY_HINT
            )
        try:
            self._instance = xr.create_instance(
                xr.InstanceCreateInfo(
                    application_info=xr.ApplicationInfo(
                        application_name=self.application_name,
                        engine_name="squidgets3d",
                    ),
                    enabled_extension_names=extensions,
                )
            )
        except xr.exception.RuntimeUnavailableError as exc:
            raise RuntimeUnavailable(NO_RUNTIME_MESSAGE.format(detail=describe(exc))) from exc
        except xr.exception.XrException as exc:
            raise RuntimeUnavailable(NOT_RUNNING_MESSAGE.format(detail=describe(exc))) from exc
        name = xr.get_instance_properties(self._instance).runtime_name
        self.runtime_name = name.decode() if isinstance(name, bytes) else str(name)
        logger.info("OpenXR runtime: %s", self.runtime_name)
        pointer = xr.get_instance_proc_addr(self._instance, "xrConvertTimespecTimeToTimeKHR")
        self._convert_time = ctypes.cast(pointer, xr.PFN_xrConvertTimespecTimeToTimeKHR)

    def _create_session(self) -> None:
        assert self._instance is not None
        try:
            system = xr.get_system(
                self._instance, xr.SystemGetInfo(form_factor=xr.FormFactor.HEAD_MOUNTED_DISPLAY)
            )
        except xr.exception.FormFactorUnavailableError as exc:
            raise RuntimeUnavailable(
                f"The OpenXR runtime {self.runtime_name} sees no headset ({describe(exc)}): "
                "connect and switch on the headset. " + REPLAY_HINT
            ) from exc
        # Headless: no graphics binding in `next`.
        self._session = xr.create_session(self._instance, xr.SessionCreateInfo(system_id=system))

    def _path(self, text: str) -> xr.Path:
        assert self._instance is not None
        return xr.string_to_path(self._instance, text)

    def _create_actions(self) -> None:
        assert self._instance is not None and self._session is not None
        self._hand_paths = {hand: self._path(f"/user/hand/{hand}") for hand in HANDS}
        subactions = [self._hand_paths[hand] for hand in HANDS]
        self._action_set = xr.create_action_set(
            self._instance,
            xr.ActionSetCreateInfo(
                action_set_name="squidgets3d",
                localized_action_set_name="squidgets3d posing",
                priority=0,
            ),
        )
        for spec in ACTIONS:
            self._actions[spec.name] = xr.create_action(
                self._action_set,
                xr.ActionCreateInfo(
                    action_type=spec.kind,
                    action_name=spec.name,
                    localized_action_name=spec.name.replace("_", " "),
                    count_subaction_paths=len(subactions),
                    subaction_paths=subactions,
                ),
            )
        for profile, pairs in self.bindings.binding_paths().items():
            bindings = [
                xr.ActionSuggestedBinding(action=self._actions[name], binding=self._path(path))
                for name, path in pairs
            ]
            try:
                xr.suggest_interaction_profile_bindings(
                    self._instance,
                    xr.InteractionProfileSuggestedBinding(
                        interaction_profile=self._path(profile),
                        count_suggested_bindings=len(bindings),
                        suggested_bindings=bindings,
                    ),
                )
            except (xr.exception.PathUnsupportedError, xr.exception.PathFormatInvalidError):
                logger.warning(
                    "the runtime rejected the suggested bindings for %s (a component it does "
                    "not know?); that profile is skipped: %s",
                    profile,
                    ", ".join(path for _, path in pairs),
                )
        xr.attach_session_action_sets(
            self._session, xr.SessionActionSetsAttachInfo(action_sets=[self._action_set])
        )

    def _create_spaces(self) -> None:
        assert self._session is not None
        available = set(xr.enumerate_reference_spaces(self._session))
        if xr.ReferenceSpaceType.STAGE not in available:
            raise RuntimeUnavailable(
                f"The OpenXR runtime {self.runtime_name} offers no STAGE space (room-scale "
                "tracking): set up the play area in the runtime. " + REPLAY_HINT
            )
        self._base = self._reference_space(xr.ReferenceSpaceType.STAGE)
        self._view = self._reference_space(xr.ReferenceSpaceType.VIEW)
        for hand in HANDS:
            for name, table in (("aim_pose", self._aim), ("grip_pose", self._grip)):
                space = xr.create_action_space(
                    self._session,
                    xr.ActionSpaceCreateInfo(
                        action=self._actions[name],
                        subaction_path=self._hand_paths[hand],
                        pose_in_action_space=xr.Posef(),
                    ),
                )
                self._spaces.append(space)
                table[hand] = space

    def _reference_space(self, kind: xr.ReferenceSpaceType) -> xr.Space:
        assert self._session is not None
        space = xr.create_reference_space(
            self._session,
            xr.ReferenceSpaceCreateInfo(
                reference_space_type=kind, pose_in_reference_space=xr.Posef()
            ),
        )
        self._spaces.append(space)
        return space

    # -- session state ---------------------------------------------------------------
    def _process_events(self) -> None:
        assert self._instance is not None and self._session is not None
        self._status.pump(
            self._instance, self._session, on_profile_changed=self._read_interaction_profiles
        )

    @property
    def last_time(self) -> float:
        """[s] the time of the last poll's samples (runtime clock; -inf before the first)."""
        return self._last_time

    @property
    def session_state(self) -> xr.SessionState:
        return self._status.state

    def _read_interaction_profiles(self) -> None:
        assert self._instance is not None and self._session is not None
        for hand, path in self._hand_paths.items():
            state = xr.get_current_interaction_profile(self._session, path)
            profile = state.interaction_profile
            profile = int(getattr(profile, "value", profile))
            name = xr.path_to_string(self._instance, profile) if profile else "(none)"
            self.interaction_profiles[hand] = name
            logger.info("%s hand interaction profile: %s", hand, name)

    def _wait_until_focused(self) -> None:
        deadline = time.monotonic() + self.focus_timeout
        while self.session_state != xr.SessionState.FOCUSED:
            try:
                self._process_events()
            except RuntimeLost:
                self.close()
                raise
            except _LOST_ERRORS as exc:
                self.close()
                raise RuntimeUnavailable(NOT_RUNNING_MESSAGE.format(detail=describe(exc))) from exc
            if time.monotonic() > deadline:
                state = self.session_state.name
                self.close()
                raise SessionNotFocused(
                    f"the OpenXR session reached {state} but not FOCUSED within "
                    f"{self.focus_timeout:.0f} s, so the controllers deliver no input. Put the "
                    "headset on (its proximity sensor), close other VR applications or the "
                    "runtime's dashboard, and check the runtime's window is not minimised."
                )
            time.sleep(0.005)

    # -- reading -----------------------------------------------------------------------
    def now(self) -> int:
        """The runtime's current XrTime [ns], from CLOCK_MONOTONIC."""
        if self._convert_time is None or self._instance is None:
            raise VRError("OpenXRInput is not open")
        ns = time.clock_gettime_ns(time.CLOCK_MONOTONIC)
        spec = xr.timespec(ns // 1_000_000_000, ns % 1_000_000_000)
        out = xr.Time(0)
        result = self._convert_time(self._instance, ctypes.byref(spec), ctypes.byref(out))
        exc = xr.exception.check_result(xr.Result(result))
        if exc.is_exception():
            raise exc
        return int(out.value)

    def poll(self) -> list[ControllerSample | HeadSample]:
        """Sync and read everything once: [left, right, head] samples in the world frame.

        Raises `RuntimeLost` when the runtime went away.
        """
        if self._session is None:
            raise VRError("OpenXRInput is not open (call open() or use it in a with block)")
        try:
            self._process_events()
            focused = self._sync()
            xr_time = self.now()
            seconds = xr_time * 1e-9
            if seconds <= self._last_time:
                seconds = math.nextafter(self._last_time, math.inf)
            self._last_time = seconds
            samples: list[ControllerSample | HeadSample] = [
                self._controller_sample(hand, xr_time, seconds, focused) for hand in HANDS
            ]
            samples.append(self._head_sample(xr_time, seconds))
        except RuntimeLost as exc:
            self.lost_reason = str(exc)
            raise
        except _LOST_ERRORS as exc:
            self.lost_reason = f"the OpenXR runtime went away: {describe(exc)}"
            raise RuntimeLost(self.lost_reason) from exc
        return samples

    def _sync(self) -> bool:
        assert self._session is not None and self._action_set is not None
        if self.session_state != xr.SessionState.FOCUSED:
            return False
        try:
            xr.sync_actions(
                self._session,
                xr.ActionsSyncInfo(
                    active_action_sets=[xr.ActiveActionSet(action_set=self._action_set)]
                ),
            )
        except xr.exception.SessionNotFocused:
            return False
        return True

    def _state(self, name: str, hand: str, getter: Callable[..., Any]) -> Any:
        assert self._session is not None
        info = xr.ActionStateGetInfo(
            action=self._actions[name], subaction_path=self._hand_paths[hand]
        )
        return getter(self._session, info)  # an xr.get_action_state_* (pyopenxr: untyped)

    def _locate(
        self, space: xr.Space, xr_time: int
    ) -> tuple[tuple[float, ...], tuple[float, ...], bool]:
        """(position (3,), orientation x,y,z,w (4,), valid) of `space` in the stage, copied."""
        assert self._base is not None
        location = xr.locate_space(space, self._base, xr_time)
        flags = int(location.location_flags)
        valid = (flags & int(_POSE_VALID)) == int(_POSE_VALID)
        p, q = location.pose.position, location.pose.orientation
        return (
            (float(p.x), float(p.y), float(p.z)),
            (float(q.x), float(q.y), float(q.z), float(q.w)),
            valid,
        )

    def _world_pose(
        self, position: tuple[float, ...], orientation: tuple[float, ...]
    ) -> Pose | None:
        if sum(v * v for v in orientation) < 0.5 or not all(map(math.isfinite, position)):
            return None
        return openxr_pose_to_world(position, orientation, self.placement)

    def _controller_sample(
        self, hand: Hand, xr_time: int, seconds: float, focused: bool
    ) -> ControllerSample:
        trigger = squeeze = 0.0
        stick = (0.0, 0.0)
        buttons: set[str] = set()
        active = False
        if focused:
            active = bool(self._state("aim_pose", hand, xr.get_action_state_pose).is_active)
            trigger = _clamp(
                float(self._state("trigger", hand, xr.get_action_state_float).current_state),
                0.0,
                1.0,
            )
            squeeze = _clamp(
                float(self._state("squeeze", hand, xr.get_action_state_float).current_state),
                0.0,
                1.0,
            )
            vec = self._state("thumbstick", hand, xr.get_action_state_vector2f).current_state
            stick = (_clamp(float(vec.x), -1.0, 1.0), _clamp(float(vec.y), -1.0, 1.0))
            for spec in ACTIONS:
                if spec.button is not None and spec.kind == xr.ActionType.BOOLEAN_INPUT:
                    state = self._state(spec.name, hand, xr.get_action_state_boolean)
                    if state.is_active and state.current_state:
                        buttons.add(spec.button)
        position, orientation, valid = self._locate(self._aim[hand], xr_time)
        pose = self._world_pose(position, orientation) if valid else None
        if pose is not None:
            self._last_pose[hand] = pose
        grip_position, grip_orientation, grip_valid = self._locate(self._grip[hand], xr_time)
        grip = self._world_pose(grip_position, grip_orientation) if grip_valid else None
        fallback = self._last_pose.get(hand, Pose(position=self.placement.translation))
        return ControllerSample(
            time=seconds,
            hand=hand,
            pose=pose if pose is not None else fallback,
            trigger=trigger,
            squeeze=squeeze,
            buttons=frozenset(buttons),
            thumbstick=stick,
            tracking_valid=bool(active and pose is not None),
            grip_pose=grip,
        )

    def _head_sample(self, xr_time: int, seconds: float) -> HeadSample:
        assert self._view is not None
        position, orientation, valid = self._locate(self._view, xr_time)
        pose = self._world_pose(position, orientation) if valid else None
        if pose is not None:
            self._last_pose["head"] = pose
        fallback = self._last_pose.get("head", Pose(position=self.placement.translation))
        return HeadSample(time=seconds, pose=pose or fallback, tracking_valid=pose is not None)

    def stream(
        self, *, rate_hz: float = 90.0, duration: float | None = None, max_polls: int | None = None
    ) -> Iterator[ControllerSample | HeadSample]:
        """Poll at `rate_hz` and yield every sample; ends after `duration` [s] or `max_polls`.

        If the runtime goes away the stream ends (no exception); `lost_reason` says why.
        """
        if rate_hz <= 0:
            raise VRError(f"rate_hz must be > 0, got {rate_hz}")
        period = 1.0 / rate_hz
        start = time.monotonic()
        polls = 0
        next_poll = start
        while (duration is None or time.monotonic() - start < duration) and (
            max_polls is None or polls < max_polls
        ):
            try:
                samples = self.poll()
            except RuntimeLost as exc:
                logger.warning("live input ended: %s", exc)
                return
            polls += 1
            yield from samples
            next_poll += period
            delay = next_poll - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            else:
                next_poll = time.monotonic()

    # -- haptics -----------------------------------------------------------------------
    def vibrate(self, hand: str, duration: float, amplitude: float, frequency: float = 0.0) -> str:
        """Ask the runtime for a haptic pulse on `hand`: `duration` [s], `amplitude` in [0, 1],
        `frequency` [Hz] (0: the runtime's choice). Returns the XrResult's name
        ("SUCCESS"; "SESSION_NOT_FOCUSED" when the runtime dropped it). Raises `RuntimeLost`
        when the runtime went away, `VRError` on any other failure."""
        if self._session is None or "haptic" not in self._actions:
            raise VRError("OpenXRInput is not open")
        vibration = xr.HapticVibration(
            duration=int(max(duration, 0.0) * 1e9),
            frequency=float(frequency) if frequency > 0 else xr.FREQUENCY_UNSPECIFIED,
            amplitude=_clamp(float(amplitude), 0.0, 1.0),
        )
        info = xr.HapticActionInfo(
            action=self._actions["haptic"], subaction_path=self._hand_paths[hand]
        )
        # the raw call, for the result code: pyopenxr's wrapper drops qualified successes
        result = xr.raw_functions.xrApplyHapticFeedback(
            self._session,
            ctypes.byref(info),
            ctypes.cast(ctypes.byref(vibration), ctypes.POINTER(xr.HapticBaseHeader)),
        )
        code = xr.Result(result)
        name: str = code.name  # pyopenxr is untyped: an enum member's name
        if code == xr.Result.SESSION_NOT_FOCUSED:  # a success: the runtime drops the pulse
            return name
        exc = xr.exception.check_result(code)
        if exc.is_exception():
            if isinstance(exc, _LOST_ERRORS):
                raise RuntimeLost(f"the OpenXR runtime went away: {describe(exc)}") from exc
            raise VRError(f"xrApplyHapticFeedback failed: {describe(exc)}")
        return name

    def haptic_sources(self) -> list[str]:
        """The input sources the runtime bound the haptic action to (its own report, from
        `xrEnumerateBoundSourcesForAction`), e.g. "/user/hand/right/output/haptic"."""
        if self._session is None or self._instance is None or "haptic" not in self._actions:
            raise VRError("OpenXRInput is not open")
        paths = xr.enumerate_bound_sources_for_action(
            self._session,
            xr.BoundSourcesForActionEnumerateInfo(action=self._actions["haptic"]),
        )
        return [xr.path_to_string(self._instance, p) for p in paths]

    # -- teardown ------------------------------------------------------------------------
    def close(self) -> None:
        """End the session and destroy everything; safe to call twice or after a loss.

        After a lost runtime only the instance is destroyed (the rest died with the runtime).
        """
        lost = self.lost_reason is not None
        if not lost:
            for space in self._spaces:
                quietly(xr.destroy_space, space)
            if self._session is not None:
                self._status.end(self._instance, self._session)
            if self._session is not None:
                quietly(xr.destroy_session, self._session)
            for action in self._actions.values():
                quietly(xr.destroy_action, action)
            if self._action_set is not None:
                quietly(xr.destroy_action_set, self._action_set)
        self._spaces.clear()
        self._aim.clear()
        self._grip.clear()
        self._base = self._view = None
        self._session = None
        self._status.running = False
        self._actions.clear()
        self._action_set = None
        if self._instance is not None:
            quietly(xr.destroy_instance, self._instance)
            self._instance = None
        self._convert_time = None

    def __enter__(self) -> OpenXRInput:
        return self.open()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
