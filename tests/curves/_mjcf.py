"""Small inline MJCF scenes for the curve tests: every body is free, so it carries curves."""

from __future__ import annotations

import tempfile
from pathlib import Path

import scenes


def free_bodies_scene(bodies: str, name: str = "shapes") -> scenes.Scene:
    """A scene of `<body>` elements (each with a free joint) and one hinge to be articulated."""
    xml = f"""
<mujoco model="{name}">
  <worldbody>
    {bodies}
    <body name="hinged" pos="0 0 -50">
      <joint name="hinge" type="hinge" axis="0 0 1"/>
      <geom type="sphere" size="0.01" rgba="1 1 1 0"/>
    </body>
  </worldbody>
</mujoco>
"""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{name}.xml"
        path.write_text(xml)
        return scenes.load_mjcf(path)
