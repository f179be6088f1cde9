"""Curves built directly from sites of the axe chopper (until rig curves are wired in)."""

from __future__ import annotations

from collections.abc import Sequence

import scenes
from squidgets3d.curves import SquidgetCurve

AXE_SITES = ("axe_knob_end", "axe_grip_low", "axe_grip_high", "axe_head_centre")
AXE_ATTRIBUTES = ("right_arm", "left_arm", "spine", "axe")
LINE_OF_ACTION_SITES = ("pelvis_centre", "lumbar", "chest", "head_centre", "head_top")


def site_curve(
    scene: scenes.Scene, name: str, sites: Sequence[str], attributes: Sequence[str]
) -> SquidgetCurve:
    m = scene.model
    ids = [scene.id("site", s) for s in sites]
    return SquidgetCurve(
        name, "rig", m.site_bodyid[ids], m.site_pos[ids], scene.dofs(attributes), tuple(attributes)
    )


def axe_curve(scene: scenes.Scene) -> SquidgetCurve:
    return site_curve(scene, "axe_handle", AXE_SITES, AXE_ATTRIBUTES)


def line_of_action(scene: scenes.Scene) -> SquidgetCurve:
    return site_curve(scene, "line_of_action", LINE_OF_ACTION_SITES, ("spine", "head"))
