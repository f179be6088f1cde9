"""The headset frame loop: a MuJoCo scene rendered once per eye into OpenXR swapchains.

Groundwork for the live view: OpenGL through EGL with no window and no X server
(`XR_MNDX_egl_enable` + `XR_KHR_opengl_enable`, Mesa's surfaceless platform), which works
against Monado's null compositor. Every frame: wait frame, begin frame, locate the views in
STAGE space, convert each eye pose to the world frame (`vr.coordinates`), render the scene
with MuJoCo's renderer into its offscreen framebuffer with that eye's pose and asymmetric
field of view, blit it into the eye's swapchain image, end the frame with one projection layer.

EGL and the few GL calls are made through ctypes: pyopenxr forces PyOpenGL onto its GLX
platform when imported, so PyOpenGL's EGL cannot be used next to it. Overlays (strokes,
curves, status) are not drawn yet.
"""

from __future__ import annotations

import ctypes
import logging
import math
import time
from dataclasses import dataclass
from types import TracebackType

import mujoco
import numpy as np
import xr

from vr._xr_session import SessionStatus, describe, quietly
from vr.coordinates import StagePlacement, openxr_pose_to_world
from vr.errors import RuntimeLost, RuntimeUnavailable, VRError
from vr.openxr_input import NOT_RUNNING_MESSAGE

logger = logging.getLogger(__name__)

_EGL_PLATFORM_SURFACELESS_MESA = 0x31DD
_GL_RGBA8 = 0x8058
_GL_SRGB8_ALPHA8 = 0x8C43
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


# EGL and GL through ctypes, not PyOpenGL: importing pyopenxr forces PyOpenGL's platform to
# GLX (xr/platform/linux.py overrides the auto-selection), which breaks PyOpenGL's EGL.
_EGL_NONE = 0x3038
_EGL_DEFAULT_DISPLAY = None
_EGL_OPENGL_API = 0x30A2
_EGL_OPENGL_BIT = 0x0008
_EGL_PBUFFER_BIT = 0x0001
_EGL_CONFIG_ATTRIBUTES = (
    0x3024, 8,  # EGL_RED_SIZE
    0x3023, 8,  # EGL_GREEN_SIZE
    0x3022, 8,  # EGL_BLUE_SIZE
    0x3025, 24,  # EGL_DEPTH_SIZE
    0x3040, _EGL_OPENGL_BIT,  # EGL_RENDERABLE_TYPE
    0x3033, _EGL_PBUFFER_BIT,  # EGL_SURFACE_TYPE
    _EGL_NONE,
)  # fmt: skip
_GL_FRAMEBUFFER = 0x8D40
_GL_READ_FRAMEBUFFER = 0x8CA8
_GL_DRAW_FRAMEBUFFER = 0x8CA9
_GL_COLOR_ATTACHMENT0 = 0x8CE0
_GL_TEXTURE_2D = 0x0DE1
_GL_COLOR_BUFFER_BIT = 0x4000
_GL_NEAREST = 0x2600
_GL_FRAMEBUFFER_COMPLETE = 0x8CD5

_VOID_P = ctypes.c_void_p
_UINT = ctypes.c_uint
_INT = ctypes.c_int


class _GL:
    """The few OpenGL entry points the frame loop calls, from eglGetProcAddress."""

    def __init__(self, get_proc: object) -> None:
        def load(name: str, restype: object, *argtypes: object) -> object:
            address = get_proc(name.encode())  # type: ignore[operator]
            if not address:
                raise VRError(f"OpenGL function {name} not available")
            return ctypes.CFUNCTYPE(restype, *argtypes)(address)

        self.gen_framebuffers = load("glGenFramebuffers", None, _INT, ctypes.POINTER(_UINT))
        self.delete_framebuffers = load("glDeleteFramebuffers", None, _INT, ctypes.POINTER(_UINT))
        self.bind_framebuffer = load("glBindFramebuffer", None, _UINT, _UINT)
        self.framebuffer_texture_2d = load(
            "glFramebufferTexture2D", None, _UINT, _UINT, _UINT, _UINT, _INT
        )
        self.check_framebuffer_status = load("glCheckFramebufferStatus", _UINT, _UINT)
        self.blit_framebuffer = load("glBlitFramebuffer", None, *([_INT] * 8), _UINT, _UINT)
        self.flush = load("glFlush", None)


def _address(handle: object) -> int:
    """The address a ctypes handle holds; 0 for NULL."""
    return int(ctypes.cast(handle, ctypes.c_void_p).value or 0)


class _EglContext:
    """A surfaceless EGL display and an OpenGL (compatibility) context made current."""

    def __init__(self) -> None:
        try:
            egl = ctypes.CDLL("libEGL.so.1")
        except OSError as exc:
            raise VRError(f"EGL not available ({exc}): install libegl1 libegl-mesa0") from exc
        self.lib = egl
        egl.eglGetProcAddress.restype = _VOID_P
        egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
        egl.eglGetPlatformDisplay.restype = _VOID_P
        egl.eglGetPlatformDisplay.argtypes = [_UINT, _VOID_P, _VOID_P]
        egl.eglInitialize.argtypes = [_VOID_P, ctypes.POINTER(_INT), ctypes.POINTER(_INT)]
        egl.eglChooseConfig.argtypes = [
            _VOID_P,
            ctypes.POINTER(_INT),
            ctypes.POINTER(_VOID_P),
            _INT,
            ctypes.POINTER(_INT),
        ]
        egl.eglBindAPI.argtypes = [_UINT]
        egl.eglCreateContext.restype = _VOID_P
        egl.eglCreateContext.argtypes = [_VOID_P, _VOID_P, _VOID_P, _VOID_P]
        egl.eglMakeCurrent.argtypes = [_VOID_P, _VOID_P, _VOID_P, _VOID_P]
        egl.eglDestroyContext.argtypes = [_VOID_P, _VOID_P]
        egl.eglTerminate.argtypes = [_VOID_P]
        egl.eglGetError.restype = _INT
        self.display = egl.eglGetPlatformDisplay(_EGL_PLATFORM_SURFACELESS_MESA, None, None)
        major, minor = _INT(), _INT()
        if not self.display or not egl.eglInitialize(self.display, major, minor):
            raise VRError(
                f"EGL: no surfaceless display (error 0x{egl.eglGetError():x}; Mesa's "
                "EGL_MESA_platform_surfaceless is needed)"
            )
        attributes = (_INT * len(_EGL_CONFIG_ATTRIBUTES))(*_EGL_CONFIG_ATTRIBUTES)
        config, count = _VOID_P(), _INT()
        if not egl.eglChooseConfig(self.display, attributes, config, 1, count) or not count.value:
            raise VRError("EGL: no RGB8/depth24 OpenGL config")
        self.config = config
        egl.eglBindAPI(_EGL_OPENGL_API)
        self.context = egl.eglCreateContext(self.display, config, None, None)
        if not self.context:
            raise VRError(f"EGL: could not create an OpenGL context (0x{egl.eglGetError():x})")
        if not egl.eglMakeCurrent(self.display, None, None, self.context):
            raise VRError("EGL: could not make the context current (surfaceless)")
        self.get_proc_address = ctypes.cast(egl.eglGetProcAddress, xr.PFN_xrEglGetProcAddressMNDX)
        self.gl = _GL(egl.eglGetProcAddress)

    def binding(self) -> xr.GraphicsBindingEGLMNDX:
        """The OpenXR graphics binding for this context."""
        types = dict(xr.GraphicsBindingEGLMNDX._fields_)  # PyOpenGL's opaque pointer types
        return xr.GraphicsBindingEGLMNDX(
            get_proc_address=self.get_proc_address,
            display=ctypes.cast(_VOID_P(self.display), types["display"]),
            config=ctypes.cast(_VOID_P(_address(self.config)), types["config"]),
            context=ctypes.cast(_VOID_P(self.context), types["context"]),
        )

    def close(self) -> None:
        self.lib.eglMakeCurrent(self.display, None, None, None)
        self.lib.eglDestroyContext(self.display, self.context)
        self.lib.eglTerminate(self.display)


@dataclass
class _Eye:
    swapchain: xr.Swapchain
    images: tuple[int, ...]
    width: int
    height: int


class HeadsetView:
    """Render `model`/`data` into the headset, one frame per `frame()` call.

    placement: the user's stage in the scene. max_eye_size [px]: caps the per-eye resolution
    (software rendering in CI cannot afford the recommended size). keep_images: read each
    eye's rendered pixels back into `last_images` ((height, width, 3) uint8, bottom row
    first), slow, for tests. Use as a context manager.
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
    ) -> None:
        self.model = model
        self.data = data
        self.placement = placement if placement is not None else StagePlacement()
        self.max_eye_size = max_eye_size
        self.focus_timeout = focus_timeout
        self.keep_images = keep_images
        self.last_images: list[np.ndarray] = []
        self._status = SessionStatus()
        self._gl: _EglContext | None = None
        self._instance: xr.Instance | None = None
        self._session: xr.Session | None = None
        self._space: xr.Space | None = None
        self._eyes: list[_Eye] = []
        self._mjr: mujoco.MjrContext | None = None
        self._scene: mujoco.MjvScene | None = None
        self._option = mujoco.MjvOption()
        self._camera = mujoco.MjvCamera()
        self._fbo = 0

    # -- setup -----------------------------------------------------------------------
    def open(self) -> HeadsetView:
        """Create GL context, OpenXR instance/session/swapchains and MuJoCo's renderer."""
        try:
            self._gl = _EglContext()
            self._create_session()
            self._create_swapchains()
            self._create_renderer()
            self._wait_until_running()
        except xr.exception.RuntimeUnavailableError as exc:
            self.close()
            raise RuntimeUnavailable(NOT_RUNNING_MESSAGE.format(detail=describe(exc))) from exc
        except xr.exception.XrException as exc:
            self.close()
            raise RuntimeUnavailable(NOT_RUNNING_MESSAGE.format(detail=describe(exc))) from exc
        except BaseException:
            self.close()
            raise
        return self

    def _create_session(self) -> None:
        assert self._gl is not None
        self._instance = xr.create_instance(
            xr.InstanceCreateInfo(
                application_info=xr.ApplicationInfo(
                    application_name="squidgets3d", engine_name="squidgets3d"
                ),
                enabled_extension_names=[
                    xr.KHR_OPENGL_ENABLE_EXTENSION_NAME,
                    xr.MNDX_EGL_ENABLE_EXTENSION_NAME,
                ],
            )
        )
        system = xr.get_system(
            self._instance, xr.SystemGetInfo(form_factor=xr.FormFactor.HEAD_MOUNTED_DISPLAY)
        )
        # Required before creating an OpenGL session.
        xr.get_opengl_graphics_requirements_khr(self._instance, system)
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
        fbo = _UINT(0)
        self._gl.gl.gen_framebuffers(1, ctypes.byref(fbo))
        self._fbo = int(fbo.value)

    # -- session state --------------------------------------------------------------------
    def _process_events(self) -> None:
        assert self._instance is not None and self._session is not None
        self._status.pump(self._instance, self._session)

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
        """Render the scene from one eye (OpenXR stage pose, fov angles [rad]) offscreen."""
        assert self._mjr is not None and self._scene is not None
        eye = openxr_pose_to_world(position, orientation_xyzw, self.placement)
        w, x, y, z = eye.orientation
        rotation = np.empty(9)
        mujoco.mju_quat2Mat(rotation, np.array([w, x, y, z]))
        rotation = rotation.reshape(3, 3)
        forward, up = rotation @ (0.0, 1.0, 0.0), rotation @ (0.0, 0.0, 1.0)
        mujoco.mjv_updateScene(
            self.model, self.data, self._option, None, self._camera,
            mujoco.mjtCatBit.mjCAT_ALL, self._scene,
        )  # fmt: skip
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
        mujoco.mjr_render(mujoco.MjrRect(0, 0, width, height), self._scene, self._mjr)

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
