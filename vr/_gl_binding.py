"""OpenGL contexts for the headset view and their OpenXR graphics bindings, through ctypes.

Two bindings, both under `XR_KHR_opengl_enable`:
- `EglContext`: EGL with no window and no X server (Mesa's surfaceless platform), bound with
  Monado's `XR_MNDX_egl_enable` (`XrGraphicsBindingEGLMNDX`);
- `GlxContext`: GLX on an X display (`DISPLAY`, e.g. Xvfb), a 1x1 pbuffer as the drawable,
  bound with the standard `XrGraphicsBindingOpenGLXlibKHR`, which every Linux runtime with
  OpenGL support takes.

`choose_graphics` picks one from what the runtime offers and whether there is a display.
EGL, GLX and the few GL calls are made through ctypes: pyopenxr forces PyOpenGL onto its GLX
platform when imported, so PyOpenGL's EGL cannot be used next to it, and one loader for both
keeps the two paths alike.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable, Collection
from typing import Any, Literal, Protocol

import xr

from vr.errors import VRError

Graphics = Literal["egl", "glx"]
GRAPHICS_CHOICES: tuple[Graphics | Literal["auto"], ...] = ("auto", "egl", "glx")

_VOID_P = ctypes.c_void_p
_UINT = ctypes.c_uint
_INT = ctypes.c_int
_ULONG = ctypes.c_ulong

_GL_MAJOR_VERSION = 0x821B
_GL_MINOR_VERSION = 0x821C


def choose_graphics(
    requested: str, runtime_extensions: Collection[str], display: str | None
) -> Graphics:
    """The binding to use: `requested` ("auto", "egl", "glx"), checked against the runtime.

    auto: EGL (`XR_MNDX_egl_enable`) when the runtime offers it and there is no X display,
    else GLX. Raises `VRError` naming what is missing when the choice cannot work.
    """
    if requested not in GRAPHICS_CHOICES:
        raise VRError(
            f"unknown graphics binding {requested!r}; known: {', '.join(GRAPHICS_CHOICES)}"
        )
    if xr.KHR_OPENGL_ENABLE_EXTENSION_NAME not in runtime_extensions:
        raise VRError(
            f"the OpenXR runtime does not offer {xr.KHR_OPENGL_ENABLE_EXTENSION_NAME}: no "
            "OpenGL headset view (--headless-input reads the controllers without one)"
        )
    has_mndx = xr.MNDX_EGL_ENABLE_EXTENSION_NAME in runtime_extensions
    automatic = requested == "auto"
    graphics: Graphics
    if requested == "auto":
        graphics = "egl" if has_mndx and not display else "glx"
    else:
        graphics = requested
    if graphics == "egl" and not has_mndx:
        raise VRError(
            f"--graphics egl needs {xr.MNDX_EGL_ENABLE_EXTENSION_NAME}, which this runtime does "
            "not offer (Monado does); use --graphics glx with an X display"
        )
    if graphics == "glx" and not display:
        why = f" (the runtime lacks {xr.MNDX_EGL_ENABLE_EXTENSION_NAME})" if automatic else ""
        raise VRError(
            f"the GLX binding{why} needs an X display and DISPLAY is not set (start an X "
            "server or Xvfb and set DISPLAY; with Monado, --graphics egl needs none)"
        )
    return graphics


def extensions_for(graphics: Graphics) -> list[str]:
    """The instance extensions a binding needs."""
    names = [xr.KHR_OPENGL_ENABLE_EXTENSION_NAME]
    if graphics == "egl":
        names.append(xr.MNDX_EGL_ENABLE_EXTENSION_NAME)
    return names


class GL:
    """The few OpenGL entry points the frame loop calls, from the context's GetProcAddress."""

    def __init__(self, get_proc: object) -> None:
        def load(name: str, restype: object, *argtypes: object) -> Callable[..., Any]:
            # get_proc: the context's GetProcAddress (PyOpenGL's, untyped); ctypes' CFUNCTYPE
            # stubs take no PyOpenGL type or int address
            address = get_proc(name.encode())  # type: ignore[operator]
            if not address:
                raise VRError(f"OpenGL function {name} not available")
            return ctypes.CFUNCTYPE(restype, *argtypes)(address)  # type: ignore[arg-type]

        self.gen_framebuffers = load("glGenFramebuffers", None, _INT, ctypes.POINTER(_UINT))
        self.delete_framebuffers = load("glDeleteFramebuffers", None, _INT, ctypes.POINTER(_UINT))
        self.bind_framebuffer = load("glBindFramebuffer", None, _UINT, _UINT)
        self.framebuffer_texture_2d = load(
            "glFramebufferTexture2D", None, _UINT, _UINT, _UINT, _UINT, _INT
        )
        self.check_framebuffer_status = load("glCheckFramebufferStatus", _UINT, _UINT)
        self.blit_framebuffer = load("glBlitFramebuffer", None, *([_INT] * 8), _UINT, _UINT)
        self.flush = load("glFlush", None)
        self.get_integerv = load("glGetIntegerv", None, _UINT, ctypes.POINTER(_INT))

    def version(self) -> tuple[int, int]:
        """(major, minor) of the current context."""
        major, minor = _INT(0), _INT(0)
        self.get_integerv(_GL_MAJOR_VERSION, ctypes.byref(major))
        self.get_integerv(_GL_MINOR_VERSION, ctypes.byref(minor))
        return int(major.value), int(minor.value)


class GLContext(Protocol):
    """A current OpenGL context that can be bound to an OpenXR session."""

    graphics: Graphics
    gl: GL

    def binding(self) -> ctypes.Structure: ...

    def close(self) -> None: ...


def _address(handle: object) -> int:
    """The address a ctypes handle holds; 0 for NULL."""
    # `handle`: any ctypes pointer or integer handle (PyOpenGL's); ctypes' stubs want _CData
    return int(ctypes.cast(handle, ctypes.c_void_p).value or 0)  # type: ignore[arg-type]


def _field_types(structure: type[ctypes.Structure]) -> dict[str, object]:
    """A binding struct's field types (PyOpenGL's opaque pointer types for handles)."""
    # _fields_ holds (name, type) pairs, and 3-tuples for bit fields (none in these structs)
    return dict(structure._fields_)  # type: ignore[arg-type]


def _load(name: str, hint: str) -> ctypes.CDLL:
    try:
        return ctypes.CDLL(name)
    except OSError as exc:
        raise VRError(f"{name} not available ({exc}): install {hint}") from exc


_EGL_PLATFORM_SURFACELESS_MESA = 0x31DD
_EGL_NONE = 0x3038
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


class EglContext:
    """A surfaceless EGL display and an OpenGL (compatibility) context made current."""

    graphics: Graphics = "egl"

    def __init__(self) -> None:
        egl = _load("libEGL.so.1", "libegl1 libegl-mesa0")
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
        self.gl = GL(egl.eglGetProcAddress)

    def binding(self) -> xr.GraphicsBindingEGLMNDX:
        """The OpenXR graphics binding for this context."""
        types = _field_types(xr.GraphicsBindingEGLMNDX)
        # ctypes.cast's stubs take no PyOpenGL pointer type (the fields' types) as target
        return xr.GraphicsBindingEGLMNDX(
            get_proc_address=self.get_proc_address,
            display=ctypes.cast(_VOID_P(self.display), types["display"]),  # type: ignore[arg-type]
            config=ctypes.cast(_VOID_P(_address(self.config)), types["config"]),  # type: ignore[arg-type]
            context=ctypes.cast(_VOID_P(self.context), types["context"]),  # type: ignore[arg-type]
        )

    def close(self) -> None:
        self.lib.eglMakeCurrent(self.display, None, None, None)
        self.lib.eglDestroyContext(self.display, self.context)
        self.lib.eglTerminate(self.display)


_GLX_RGBA_TYPE = 0x8014
_GLX_VISUAL_ID = 0x800B
_GLX_PBUFFER_WIDTH = 0x8041
_GLX_PBUFFER_HEIGHT = 0x8040
_GLX_FBCONFIG_ATTRIBUTES = (
    0x8012, 1,  # GLX_X_RENDERABLE: has an X visual (the binding names one)
    0x8010, 0x1 | 0x4,  # GLX_DRAWABLE_TYPE: GLX_WINDOW_BIT | GLX_PBUFFER_BIT
    0x8011, 0x1,  # GLX_RENDER_TYPE: GLX_RGBA_BIT
    8, 8,  # GLX_RED_SIZE
    9, 8,  # GLX_GREEN_SIZE
    10, 8,  # GLX_BLUE_SIZE
    12, 24,  # GLX_DEPTH_SIZE
    0,
)  # fmt: skip


class GlxContext:
    """An OpenGL (compatibility) context on the X display `display`, current on a 1x1 pbuffer."""

    graphics: Graphics = "glx"

    def __init__(self, display: str) -> None:
        x11 = _load("libX11.so.6", "libx11-6")
        glx = _load("libGL.so.1", "libgl1 libglx-mesa0")
        self.x11, self.lib = x11, glx
        x11.XInitThreads.restype = _INT
        x11.XOpenDisplay.restype = _VOID_P
        x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
        x11.XCloseDisplay.argtypes = [_VOID_P]
        x11.XDefaultScreen.argtypes = [_VOID_P]
        x11.XFree.argtypes = [_VOID_P]
        glx.glXQueryExtension.argtypes = [_VOID_P, ctypes.POINTER(_INT), ctypes.POINTER(_INT)]
        glx.glXChooseFBConfig.restype = ctypes.POINTER(_VOID_P)
        glx.glXChooseFBConfig.argtypes = [_VOID_P, _INT, ctypes.POINTER(_INT), ctypes.POINTER(_INT)]
        glx.glXGetFBConfigAttrib.argtypes = [_VOID_P, _VOID_P, _INT, ctypes.POINTER(_INT)]
        glx.glXCreatePbuffer.restype = _ULONG
        glx.glXCreatePbuffer.argtypes = [_VOID_P, _VOID_P, ctypes.POINTER(_INT)]
        glx.glXCreateNewContext.restype = _VOID_P
        glx.glXCreateNewContext.argtypes = [_VOID_P, _VOID_P, _INT, _VOID_P, _INT]
        glx.glXMakeContextCurrent.argtypes = [_VOID_P, _ULONG, _ULONG, _VOID_P]
        glx.glXDestroyContext.argtypes = [_VOID_P, _VOID_P]
        glx.glXDestroyPbuffer.argtypes = [_VOID_P, _ULONG]
        glx.glXGetProcAddressARB.restype = _VOID_P
        glx.glXGetProcAddressARB.argtypes = [ctypes.c_char_p]
        self.context: int | None = None
        self.pbuffer = 0
        # The runtime may call into Xlib from its own threads.
        x11.XInitThreads()
        self.display = x11.XOpenDisplay(display.encode())
        if not self.display:
            raise VRError(f"GLX: cannot open the X display {display!r}")
        try:
            self._create()
        except BaseException:
            self.close()
            raise
        self.gl = GL(glx.glXGetProcAddressARB)

    def _create(self) -> None:
        x11, glx = self.x11, self.lib
        error_base, event_base = _INT(), _INT()
        if not glx.glXQueryExtension(self.display, error_base, event_base):
            raise VRError("GLX: the X server has no GLX extension (Xvfb: start it with +iglx/GLX)")
        attributes = (_INT * len(_GLX_FBCONFIG_ATTRIBUTES))(*_GLX_FBCONFIG_ATTRIBUTES)
        count = _INT(0)
        configs = glx.glXChooseFBConfig(
            self.display, x11.XDefaultScreen(self.display), attributes, count
        )
        if not configs or count.value < 1:
            raise VRError("GLX: no RGB8/depth24 framebuffer config with a visual and pbuffers")
        self.fbconfig = int(configs[0] or 0)
        x11.XFree(configs)
        visual = _INT(0)
        glx.glXGetFBConfigAttrib(self.display, self.fbconfig, _GLX_VISUAL_ID, visual)
        self.visual_id = int(visual.value)
        size = (_INT * 5)(_GLX_PBUFFER_WIDTH, 1, _GLX_PBUFFER_HEIGHT, 1, 0)
        self.pbuffer = int(glx.glXCreatePbuffer(self.display, self.fbconfig, size))
        if not self.pbuffer:
            raise VRError("GLX: could not create a pbuffer")
        self.context = glx.glXCreateNewContext(self.display, self.fbconfig, _GLX_RGBA_TYPE, None, 1)
        if not self.context:
            raise VRError("GLX: could not create an OpenGL context")
        if not glx.glXMakeContextCurrent(self.display, self.pbuffer, self.pbuffer, self.context):
            raise VRError("GLX: could not make the context current")

    def binding(self) -> xr.GraphicsBindingOpenGLXlibKHR:
        """The OpenXR graphics binding for this context."""
        types = _field_types(xr.GraphicsBindingOpenGLXlibKHR)
        # ctypes.cast's stubs take no PyOpenGL pointer type (the fields' types) as target
        return xr.GraphicsBindingOpenGLXlibKHR(
            x_display=ctypes.cast(_VOID_P(self.display), types["x_display"]),  # type: ignore[arg-type]
            visualid=self.visual_id,
            glx_fbconfig=ctypes.cast(_VOID_P(self.fbconfig), types["glx_fbconfig"]),  # type: ignore[arg-type]
            glx_drawable=self.pbuffer,
            glx_context=ctypes.cast(_VOID_P(self.context), types["glx_context"]),  # type: ignore[arg-type]
        )

    def close(self) -> None:
        if self.display is None:
            return
        glx = self.lib
        glx.glXMakeContextCurrent(self.display, 0, 0, None)
        if self.context:
            glx.glXDestroyContext(self.display, self.context)
            self.context = None
        if self.pbuffer:
            glx.glXDestroyPbuffer(self.display, self.pbuffer)
            self.pbuffer = 0
        self.x11.XCloseDisplay(self.display)
        self.display = None


def create_context(graphics: Graphics, display: str | None) -> GLContext:
    """A current OpenGL context for `graphics` (GLX on `display`)."""
    if graphics == "glx":
        assert display, "choose_graphics checks the display"
        return GlxContext(display)
    return EglContext()
