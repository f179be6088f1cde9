"""The interaction engine: input events in, strokes, selections and pose edits out.

See docs/engine.md for the workflows, the default button mapping and what a Session records.
"""

from __future__ import annotations

from squidgets3d.engine._stroke import Stroke as Stroke
from squidgets3d.engine._stroke import StrokeBuilder as StrokeBuilder
