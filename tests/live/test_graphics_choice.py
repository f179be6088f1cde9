"""Which OpenGL binding the headset view takes (`vr._gl_binding.choose_graphics`): no runtime
needed. The bindings themselves are exercised live (`test_live_headset.py` EGL,
`test_live_glx_binding.py` GLX)."""

from __future__ import annotations

import pytest
import xr

from vr._gl_binding import choose_graphics, extensions_for
from vr.errors import VRError

GL = xr.KHR_OPENGL_ENABLE_EXTENSION_NAME
MNDX = xr.MNDX_EGL_ENABLE_EXTENSION_NAME


@pytest.mark.parametrize(
    ("requested", "offered", "display", "chosen"),
    [
        ("auto", {GL, MNDX}, None, "egl"),  # Monado, no X server
        ("auto", {GL, MNDX}, "", "egl"),
        ("auto", {GL, MNDX}, ":1", "glx"),  # a display exists
        ("auto", {GL}, ":1", "glx"),  # the runtime lacks MNDX
        ("egl", {GL, MNDX}, ":1", "egl"),
        ("glx", {GL, MNDX}, ":1", "glx"),
    ],
)
def test_choice(requested: str, offered: set[str], display: str | None, chosen: str) -> None:
    assert choose_graphics(requested, offered, display) == chosen


@pytest.mark.parametrize(
    ("requested", "offered", "display", "message"),
    [
        ("auto", {GL}, None, "needs an X display"),  # no MNDX, no display
        ("glx", {GL, MNDX}, None, "needs an X display"),
        ("egl", {GL}, ":1", MNDX),
        ("auto", {MNDX}, None, GL),
        ("vulkan", {GL, MNDX}, None, "known: auto, egl, glx"),
    ],
)
def test_impossible_choice_says_what_is_missing(
    requested: str, offered: set[str], display: str | None, message: str
) -> None:
    with pytest.raises(VRError, match=message):
        choose_graphics(requested, offered, display)


def test_extensions_per_binding() -> None:
    assert extensions_for("egl") == [GL, MNDX]
    assert extensions_for("glx") == [GL]
