"""The interaction engine: input events in, strokes, selections and pose edits out.

See docs/engine.md for the workflows, the default button mapping and what a Session records.
"""

from __future__ import annotations

from squidgets3d.document import History as History
from squidgets3d.document import HistoryEntry as HistoryEntry
from squidgets3d.document import SessionState as SessionState
from squidgets3d.engine._editor import ConstrainedEditor as ConstrainedEditor
from squidgets3d.engine._editor import DragHandle as DragHandle
from squidgets3d.engine._editor import Editor as Editor
from squidgets3d.engine._editor import EditOutcome as EditOutcome
from squidgets3d.engine._records import EDIT_KINDS as EDIT_KINDS
from squidgets3d.engine._records import AlternateEdit as AlternateEdit
from squidgets3d.engine._records import AlternateMatch as AlternateMatch
from squidgets3d.engine._records import EditKind as EditKind
from squidgets3d.engine._records import EditRecord as EditRecord
from squidgets3d.engine._records import Feedback as Feedback
from squidgets3d.engine._records import SelectionReport as SelectionReport
from squidgets3d.engine._records import SolveSummary as SolveSummary
from squidgets3d.engine._session import DEFAULT_BUTTON_ACTIONS as DEFAULT_BUTTON_ACTIONS
from squidgets3d.engine._session import Session as Session
from squidgets3d.engine._shown_curves import EYE_MOVE_THRESHOLD as EYE_MOVE_THRESHOLD
from squidgets3d.engine._shown_curves import ShownCurves as ShownCurves
from squidgets3d.engine._shown_curves import default_eye as default_eye
from squidgets3d.engine._shown_curves import rig_body_attributes as rig_body_attributes
from squidgets3d.engine._shown_curves import visible_curves as visible_curves
from squidgets3d.engine._stroke import Stroke as Stroke
from squidgets3d.engine._stroke import StrokeBuilder as StrokeBuilder
from squidgets3d.engine._targets import vertex_targets as vertex_targets
from squidgets3d.engine._warm_up import warm_up as warm_up
