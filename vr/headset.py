"""The headset frame loop: a MuJoCo scene rendered once per eye into OpenXR swapchains.

OpenGL under `XR_KHR_opengl_enable`, with one of two bindings (`vr._gl_binding`): EGL with no
window and no X server (`XR_MNDX_egl_enable`, Mesa's surfaceless platform; Monado) or GLX on
an X display (`XrGraphicsBindingOpenGLXlibKHR`, any Linux runtime), chosen from what the
runtime offers and whether `DISPLAY` is set. Every frame: wait frame, begin frame, locate the
views in STAGE space, convert each eye pose to the world frame (`vr.coordinates`), render the
scene with MuJoCo's renderer into its offscreen framebuffer with that eye's pose and
asymmetric field of view, blit it into the eye's swapchain image, end the frame with one
projection layer.

Subclasses draw more through small hooks: `_instance_extensions` (extra extensions),
`_decorate_scene` (geoms added once per frame), `_draw_eye_overlay` (2D drawing per eye).
"""

from __future__ import annotations

import ctypes
import logging
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from types import TracebackType

import mujoco
import numpy as np
import xr

from vr._gl_binding import GLContext, Graphics, choose_graphics, create_context, extensions_for
from vr._xr_session import SessionStatus, describe, quietly
from vr.coordinates import StagePlacement, openxr_pose_to_world
from vr.errors import RuntimeLost, RuntimeUnavailable, VRError
from vr.openxr_input import NO_RUNTIME_MESSAGE, NOT_RUNNING_MESSAGE

logger = logging.getLogger(__name__)

_GL_RGBA8 = 0x8058
_GL_SRGB8_ALPHA8 = 0x8C43
_GL_FRAMEBUFFER = 0x8D40
_GL_READ_FRAMEBUFFER = 0x8CA8
_GL_DRAW_FRAMEBUFFER = 0x8CA9
_GL_COLOR_ATTACHMENT0 = 0x8CE0
_GL_TEXTURE_2D = 0x0DE1
_GL_COLOR_BUFFER_BIT = 0x4000
_GL_NEAREST = 0x2600
_GL_FRAMEBUFFER_COMPLETE = 0x8CD5
_LOST_ERRORS: tuple[type[Exception], ...] = (
    xr.exception.InstanceLostError,
    xr.exception.SessionLostError,
    xr.exception.RuntimeFailureError,
    xr.exception.SessionLossPending,
)


@dataclass(frozen=True)
class FrameStats:
    """What a run of the frame loop did: frames submitted, rendered, and frame times [s]."""

    frames: int
    rendered: int
    frame_times: tuple[float, ...]

    def percentile(self, q: float) -> float:
        """The q-th percentile (0..100) of the frame times [s]; nan with no frames."""
        return float(np.percentile(self.frame_times, q)) if self.frame_times else math.nan


def _runtime_extensions() -> set[str]:
    """The instance extensions the active runtime offers (raises the loader's errors)."""
    names = (e.extension_name for e in xr.enumerate_instance_extension_properties())
    return {n.decode() if isinstance(n, bytes) else str(n) for n in names}


def _check_opengl_requirements(
    instance: xr.Instance, system: xr.SystemId, context_version: tuple[int, int]
) -> tuple[tuple[int, int], tuple[int, int]]:
    """`xrGetOpenGLGraphicsRequirementsKHR`, which the spec requires before `xrCreateSession`
    with an OpenGL binding, and the check that the context's version is at least the minimum
    it names (the maximum is only the newest the runtime was tested with). Returns the
    runtime's (minimum, maximum) (major, minor)."""
    requirements = xr.get_opengl_graphics_requirements_khr(instance, system)
    low, high = requirements.min_api_version_supported, requirements.max_api_version_supported
    logger.info(
        "OpenGL %d.%d; the runtime supports %d.%d to %d.%d",
        *context_version, low.major, low.minor, high.major, high.minor,
    )  # fmt: skip
    if context_version < (low.major, low.minor):
        raise VRError(
            f"the OpenGL context is version {context_version[0]}.{context_version[1]}; the "
            f"OpenXR runtime needs at least {low.major}.{low.minor}"
        )
    return (int(low.major), int(low.minor)), (int(high.major), int(high.minor))


@dataclass
class _Eye:
    swapchain: xr.Swapchain
    images: tuple[int, ...]
    width: int
    height: int


class HeadsetView:
    """Render `model`/`data` into the headset, one frame per `frame()` call.

    placement: the user's stage in the scene. max_eye_size [px]: caps the per-eye resolution
    (software rendering in CI cannot afford the recommended size). graphics: the OpenGL
    binding, "egl", "glx" or "auto" (`vr._gl_binding.choose_graphics`; `graphics` holds the
    one chosen once open). display: the X display for GLX (default `DISPLAY`). keep_images:
    read each eye's rendered pixels back into `last_images` ((height, width, 3) uint8, bottom
    row first), slow, for tests. on_profile_changed: called (on the frame thread) when the
    runtime reports an interaction profile change. Use as a context manager.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        placement: StagePlacement | None = None,
        *,
        max_eye_size: int = 2048,
        focus_timeout: float = 10.0,
        keep_images: bool = False,
        graphics: str = "auto",
        display: str | None = None,
    ) -> None:
        self.model = model
        self.data = data
        self.placement = placement if placement is not None else StagePlacement()
        self.max_eye_size = max_eye_size
        self.focus_timeout = focus_timeout
        self.keep_images = keep_images
        self.requested_graphics = graphics
        self.display = display if display is not None else os.environ.get("DISPLAY")
        self.graphics: Graphics | None = None
        self.opengl_version: tuple[int, int] | None = None  # (major, minor) of the context
        # (minimum, maximum) OpenGL versions from xrGetOpenGLGraphicsRequirementsKHR
        self.opengl_supported: tuple[tuple[int, int], tuple[int, int]] | None = None
        self.on_profile_changed: Callable[[], None] | None = None
        self.last_images: list[np.ndarray] = []
        self._status = SessionStatus()
        self._gl: GLContext | None = None
        self._instance: xr.Instance | None = None
        self._session: xr.Session | None = None
        self._space: xr.Space | None = None
        self._eyes: list[_Eye] = []
        self._mjr: mujoco.MjrContext | None = None
        self._scene: mujoco.MjvScene | None = None
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._fbo = 0

    # -- hooks for subclasses ----------------------------------------------------------------
    def _instance_extensions(self) -> list[str]:
        """Instance extensions beyond the graphics binding's (all must be offered)."""
        return []

    def _decorate_scene(self, scene: mujoco.MjvScene) -> None:
        """Change this frame's scene (add geoms, set flags) after `mjv_updateScene`, once per
        frame: both eyes see the same geoms."""

    def _draw_eye_overlay(self, viewport: mujoco.MjrRect) -> None:
        """Draw over one eye's rendered image (2D, MuJoCo's `mjr_*` calls on `self._mjr`)."""

    # -- setup -----------------------------------------------------------------------
    def open(self) -> HeadsetView:
        """Create GL context, OpenXR instance/session/swapchains and MuJoCo's renderer."""
        try:
            available = _runtime_extensions()
            self.graphics = choose_graphics(self.requested_graphics, available, self.display)
            extensions = extensions_for(self.graphics) + self._instance_extensions()
            missing = [name for name in extensions if name not in available]
            if missing:
                raise VRError(f"the OpenXR runtime does not offer {', '.join(missing)}")
            logger.info("headset view: OpenGL through %s", self.graphics.upper())
            self._gl = create_context(self.graphics, self.display)
            self._create_session(extensions)
            self._create_swapchains()
            self._create_renderer()
            self._wait_until_running()
        except xr.exception.RuntimeUnavailableError as exc:  # no runtime at all
            self.close()
            raise RuntimeUnavailable(NO_RUNTIME_MESSAGE.format(detail=describe(exc))) from exc
        except xr.exception.XrException as exc:
            self.close()
            raise RuntimeUnavailable(NOT_RUNNING_MESSAGE.format(detail=describe(exc))) from exc
        except BaseException:
            self.close()
            raise
        return self

    def _create_session(self, extensions: list[str]) -> None:
        assert self._gl is not None
        self._instance = xr.create_instance(
            xr.InstanceCreateInfo(
                application_info=xr.ApplicationInfo(
                    application_name="squidgets3d", engine_name="squidgets3d"
                ),
                enabled_extension_names=extensions,
            )
        )
        system = xr.get_system(
            self._instance, xr.SystemGetInfo(form_factor=xr.FormFactor.HEAD_MOUNTED_DISPLAY)
        )
        self.opengl_version = self._gl.gl.version()
        self.opengl_supported = _check_opengl_requirements(
            self._instance, system, self.opengl_version
        )
        binding = self._gl.binding()
        self._binding = binding  # keep alive while the session exists
        self._session = xr.create_session(
            self._instance,
            xr.SessionCreateInfo(
                system_id=system, next=ctypes.cast(ctypes.pointer(binding), ctypes.c_void_p)
            ),
        )
        self._space = xr.create_reference_space(
            self._session,
            xr.ReferenceSpaceCreateInfo(
                reference_space_type=xr.ReferenceSpaceType.STAGE, pose_in_reference_space=xr.Posef()
            ),
        )
        self._system = system

    @property
    def instance(self) -> xr.Instance:
        if self._instance is None:
            raise VRError("the headset view is not open")
        return self._instance

    @property
    def session(self) -> xr.Session:
        if self._session is None:
            raise VRError("the headset view is not open")
        return self._session

    def _create_swapchains(self) -> None:
        assert self._instance is not None and self._session is not None
        views = xr.enumerate_view_configuration_views(
            self._instance, self._system, xr.ViewConfigurationType.PRIMARY_STEREO
        )
        formats = list(xr.enumerate_swapchain_formats(self._session))
        chosen = next((f for f in (_GL_SRGB8_ALPHA8, _GL_RGBA8) if f in formats), formats[0])
        for view in views:
            width = int(min(view.recommended_image_rect_width, self.max_eye_size))
            height = int(min(view.recommended_image_rect_height, self.max_eye_size))
            swapchain = xr.create_swapchain(
                self._session,
                xr.SwapchainCreateInfo(
                    usage_flags=xr.SwapchainUsageFlags.COLOR_ATTACHMENT_BIT
                    | xr.SwapchainUsageFlags.TRANSFER_DST_BIT,
                    format=chosen,
                    sample_count=1,
                    width=width,
                    height=height,
                    face_count=1,
                    array_size=1,
                    mip_count=1,
                ),
            )
            images = xr.enumerate_swapchain_images(swapchain, xr.SwapchainImageOpenGLKHR)
            self._eyes.append(
                _Eye(swapchain, tuple(int(image.image) for image in images), width, height)
            )
        logger.info(
            "headset swapchains: %s, format 0x%x",
            [(eye.width, eye.height) for eye in self._eyes],
            chosen,
        )

    def _create_renderer(self) -> None:
        assert self._gl is not None
        width = max(eye.width for eye in self._eyes)
        height = max(eye.height for eye in self._eyes)
        self.model.vis.global_.offwidth = max(self.model.vis.global_.offwidth, width)
        self.model.vis.global_.offheight = max(self.model.vis.global_.offheight, height)
        self._scene = mujoco.MjvScene(self.model, maxgeom=10000)
        self._mjr = mujoco.MjrContext(self.model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._mjr)
        fbo = ctypes.c_uint(0)
        self._gl.gl.gen_framebuffers(1, ctypes.byref(fbo))
        self._fbo = int(fbo.value)

    # -- session state --------------------------------------------------------------------
    def _process_events(self) -> None:
        assert self._instance is not None and self._session is not None
        self._status.pump(self._instance, self._session, on_profile_changed=self.on_profile_changed)

    @property
    def session_state(self) -> xr.SessionState:
        return self._status.state

    @property
    def _running(self) -> bool:
        return self._status.running

    def _wait_until_running(self) -> None:
        deadline = time.monotonic() + self.focus_timeout
        while not self._running:
            self._process_events()
            if time.monotonic() > deadline:
                raise VRError(
                    f"the OpenXR session stayed {self.session_state.name} for "
                    f"{self.focus_timeout:.0f} s and never became READY"
                )
            time.sleep(0.005)

    # -- frames -----------------------------------------------------------------------------
    def frame(self) -> bool:
        """Wait for, render and submit one frame; True if the eyes were rendered.

        Raises `RuntimeLost` when the runtime went away.
        """
        assert self._session is not None
        try:
            self._process_events()
            if not self._running:
                return False
            state = xr.wait_frame(self._session, xr.FrameWaitInfo())
            xr.begin_frame(self._session, xr.FrameBeginInfo())
            layers = []
            rendered = False
            if state.should_render:
                projection = self._render_views(state.predicted_display_time)
                if projection is not None:
                    layers.append(ctypes.byref(projection))
                    rendered = True
            xr.end_frame(
                self._session,
                xr.FrameEndInfo(
                    display_time=state.predicted_display_time,
                    environment_blend_mode=xr.EnvironmentBlendMode.OPAQUE,
                    layers=layers,
                ),
            )
        except _LOST_ERRORS as exc:
            raise RuntimeLost(f"the OpenXR runtime went away: {describe(exc)}") from exc
        return rendered

    def _render_views(self, display_time: int) -> xr.CompositionLayerProjection | None:
        assert self._gl is not None
        gl = self._gl.gl
        assert self._session is not None and self._space is not None
        assert self._mjr is not None and self._scene is not None
        view_state, views = xr.locate_views(
            self._session,
            xr.ViewLocateInfo(
                view_configuration_type=xr.ViewConfigurationType.PRIMARY_STEREO,
                display_time=display_time,
                space=self._space,
            ),
        )
        valid = xr.ViewStateFlags.POSITION_VALID_BIT | xr.ViewStateFlags.ORIENTATION_VALID_BIT
        if int(view_state.view_state_flags) & int(valid) != int(valid):
            return None
        mujoco.mjv_updateScene(
            self.model, self.data, self._option, None, self._camera,
            mujoco.mjtCatBit.mjCAT_ALL, self._scene,
        )  # fmt: skip
        self._decorate_scene(self._scene)
        projection_views = []
        images: list[np.ndarray] = []
        for eye, view in zip(self._eyes, views, strict=False):
            p, q, f = view.pose.position, view.pose.orientation, view.fov
            position = (float(p.x), float(p.y), float(p.z))
            orientation = (float(q.x), float(q.y), float(q.z), float(q.w))
            fov = (
                float(f.angle_left),
                float(f.angle_right),
                float(f.angle_up),
                float(f.angle_down),
            )
            index = xr.acquire_swapchain_image(eye.swapchain, xr.SwapchainImageAcquireInfo())
            xr.wait_swapchain_image(
                eye.swapchain, xr.SwapchainImageWaitInfo(timeout=xr.INFINITE_DURATION)
            )
            self._render_eye(position, orientation, fov, eye.width, eye.height)
            if self.keep_images:
                rgb = np.zeros((eye.height, eye.width, 3), dtype=np.uint8)
                mujoco.mjr_readPixels(
                    rgb, None, mujoco.MjrRect(0, 0, eye.width, eye.height), self._mjr
                )
                images.append(rgb)
            gl.bind_framebuffer(_GL_READ_FRAMEBUFFER, self._mjr.offFBO)
            gl.bind_framebuffer(_GL_DRAW_FRAMEBUFFER, self._fbo)
            gl.framebuffer_texture_2d(
                _GL_DRAW_FRAMEBUFFER, _GL_COLOR_ATTACHMENT0, _GL_TEXTURE_2D, eye.images[index], 0
            )
            status = gl.check_framebuffer_status(_GL_DRAW_FRAMEBUFFER)
            if status != _GL_FRAMEBUFFER_COMPLETE:
                raise VRError(f"swapchain image framebuffer incomplete (0x{status:x})")
            gl.blit_framebuffer(
                0, 0, eye.width, eye.height, 0, 0, eye.width, eye.height,
                _GL_COLOR_BUFFER_BIT, _GL_NEAREST,
            )  # fmt: skip
            gl.bind_framebuffer(_GL_FRAMEBUFFER, 0)
            xr.release_swapchain_image(eye.swapchain, xr.SwapchainImageReleaseInfo())
            projection_views.append(
                xr.CompositionLayerProjectionView(
                    pose=view.pose,
                    fov=view.fov,
                    sub_image=xr.SwapchainSubImage(
                        swapchain=eye.swapchain,
                        image_rect=xr.Rect2Di(extent=xr.Extent2Di(eye.width, eye.height)),
                    ),
                )
            )
        gl.flush()
        if self.keep_images:
            self.last_images = images
        self._projection = xr.CompositionLayerProjection(space=self._space, views=projection_views)
        return self._projection

    def _render_eye(
        self,
        position: tuple[float, float, float],
        orientation_xyzw: tuple[float, float, float, float],
        fov: tuple[float, float, float, float],
        width: int,
        height: int,
    ) -> None:
        """Render this frame's scene from one eye (OpenXR stage pose, fov angles [rad])
        offscreen, then `_draw_eye_overlay`."""
        assert self._mjr is not None and self._scene is not None
        eye = openxr_pose_to_world(position, orientation_xyzw, self.placement)
        flat = np.empty(9)
        mujoco.mju_quat2Mat(flat, np.asarray(eye.orientation, dtype=float))
        rotation = flat.reshape(3, 3)
        forward, up = rotation @ (0.0, 1.0, 0.0), rotation @ (0.0, 0.0, 1.0)
        near = float(self.model.vis.map.znear * self.model.stat.extent)
        far = float(self.model.vis.map.zfar * self.model.stat.extent)
        left, right, top, bottom = (near * math.tan(a) for a in fov)
        self._scene.stereo = mujoco.mjtStereo.mjSTEREO_NONE
        for camera in self._scene.camera:  # mono rendering averages both cameras
            camera.pos[:] = eye.position
            camera.forward[:] = forward
            camera.up[:] = up
            camera.frustum_near = near
            camera.frustum_far = far
            camera.frustum_center = 0.5 * (left + right)
            camera.frustum_width = 0.5 * (right - left)
            camera.frustum_bottom = bottom
            camera.frustum_top = top
            camera.orthographic = 0
        viewport = mujoco.MjrRect(0, 0, width, height)
        mujoco.mjr_render(viewport, self._scene, self._mjr)
        self._draw_eye_overlay(viewport)

    def run(self, frames: int) -> FrameStats:
        """Run `frames` frames; returns counts and per-frame wall times [s]."""
        times: list[float] = []
        rendered = 0
        submitted = 0
        deadline = time.monotonic() + max(10.0, frames * 1.0)
        while submitted < frames and time.monotonic() < deadline:
            start = time.perf_counter()
            if not self._running:
                self._process_events()
                time.sleep(0.005)
                continue
            rendered += int(self.frame())
            submitted += 1
            times.append(time.perf_counter() - start)
        return FrameStats(frames=submitted, rendered=rendered, frame_times=tuple(times))

    # -- teardown -------------------------------------------------------------------------
    def close(self) -> None:
        """Destroy swapchains, session, instance, renderer and GL context."""
        for eye in self._eyes:
            quietly(xr.destroy_swapchain, eye.swapchain)
        self._eyes.clear()
        if self._space is not None:
            quietly(xr.destroy_space, self._space)
            self._space = None
        if self._session is not None:
            if self._instance is not None:
                self._status.end(self._instance, self._session)
            quietly(xr.destroy_session, self._session)
            self._session = None
        if self._instance is not None:
            quietly(xr.destroy_instance, self._instance)
            self._instance = None
        if self._mjr is not None:
            self._mjr.free()
            self._mjr = None
        if self._gl is not None:
            self._gl.close()
            self._gl = None

    def __enter__(self) -> HeadsetView:
        return self.open()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
