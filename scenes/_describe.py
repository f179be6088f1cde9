"""A readable listing of a scene's squidget definition: groups, rig curves, constraints."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from scenes._definition import ConstraintSpec, SquidgetDefinition


def _params(params: Mapping[str, Any]) -> str:
    parts = []
    for key, value in params.items():
        text = ", ".join(map(str, value)) if isinstance(value, list | tuple) else str(value)
        parts.append(f"{key}: {text}")
    return "; ".join(parts)


def constraint_line(spec: ConstraintSpec) -> str:
    """`name (type[, off]): params` for one constraint."""
    state = "" if spec.enabled else ", off"
    params = _params(spec.params)
    return f"{spec.name} ({spec.type}{state})" + (f": {params}" if params else "")


def describe_definition(definition: SquidgetDefinition) -> str:
    """Every group (its joints), rig curve (first and last body, point count, what it
    moves), default constraint (type, parameters, on or off) and canvas, one per line."""
    lines = []
    if definition.description:
        lines.append(f"description: {definition.description}")
    lines.append(f"character root: {definition.character_root}")
    lines.append(f"attribute groups ({len(definition.attribute_groups)}):")
    for name, group in definition.attribute_groups.items():
        lines.append(f"  {name}: {', '.join(group.joints)}")
    lines.append(f"rig curves ({len(definition.rig_curves)}):")
    for curve in definition.rig_curves:
        ends = f"{curve.points[0].body} -> {curve.points[-1].body}"
        lines.append(
            f"  {curve.name}: {ends}, {len(curve.points)} points; moves "
            f"{', '.join(curve.attributes)}"
        )
    lines.append(f"default constraints ({len(definition.default_constraints)}):")
    for spec in definition.default_constraints:
        lines.append(f"  {constraint_line(spec)}")
    if definition.canvases:
        lines.append(f"canvases ({len(definition.canvases)}):")
        for canvas in definition.canvases:
            lines.append(f"  {canvas.name}: stores {', '.join(canvas.attributes)}")
    return "\n".join(lines)
