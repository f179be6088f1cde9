"""Pick a headless OpenGL backend for MuJoCo before mujoco is imported.

MuJoCo reads `MUJOCO_GL` once, when `mujoco` is first imported, so this module must not
import mujoco and must run first (`scenes/__init__.py` imports it before anything else).
"""

from __future__ import annotations

import ctypes.util
import os
import sys

# Debian packages that provide each backend on this machine kind.
INSTALL_HINT = {
    "egl": "apt-get install libegl1 libgl1-mesa-dri libegl-mesa0",
    "osmesa": "apt-get install libosmesa6",
}


def choose_gl_backend() -> str | None:
    """Set `MUJOCO_GL` to a backend that can work here; return it (None: nothing found).

    A value the user set is kept. With a display, MuJoCo's default (GLFW) is left alone.
    Headless, EGL is preferred (hardware or Mesa's software rasteriser), then OSMesa.
    """
    chosen = os.environ.get("MUJOCO_GL")
    if chosen:
        return chosen
    if "mujoco" in sys.modules:  # too late to choose; rendering may still work
        return None
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return None
    for backend, library in (("egl", "EGL"), ("osmesa", "OSMesa")):
        if ctypes.util.find_library(library):
            os.environ["MUJOCO_GL"] = backend
            if backend == "osmesa":
                os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")
            return backend
    return None


def missing_backend_message() -> str:
    return (
        "no headless OpenGL backend for MuJoCo rendering: install EGL "
        f"({INSTALL_HINT['egl']}) or OSMesa ({INSTALL_HINT['osmesa']}), "
        "or set MUJOCO_GL to a backend that works here"
    )


def ensure_headless_context() -> None:
    """Late fallback when mujoco was imported before us without `MUJOCO_GL`, headless.

    MuJoCo then picked GLFW, which cannot work without a display. Point MuJoCo's renderer at
    the EGL (or OSMesa) context class instead; both set up PyOpenGL's platform on import.
    """
    if os.environ.get("MUJOCO_GL") not in (None, "", "egl", "osmesa"):
        return  # the user chose a backend: keep it
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return
    from mujoco.rendering.classic import gl_context  # mujoco is imported by now

    current = getattr(gl_context, "GLContext", None)
    if current is not None and current.__module__ not in ("mujoco.glfw",):
        return
    backend = os.environ.get("MUJOCO_GL") or next(
        (b for b, lib in (("egl", "EGL"), ("osmesa", "OSMesa")) if ctypes.util.find_library(lib)),
        None,
    )
    if backend == "egl":
        from mujoco.egl import GLContext
    elif backend == "osmesa":
        from mujoco.osmesa import GLContext
    else:
        return
    os.environ["MUJOCO_GL"] = backend
    gl_context.GLContext = GLContext
