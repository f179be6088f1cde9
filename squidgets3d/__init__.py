"""squidgets3d: pose articulated MuJoCo characters by drawing strokes in mid-air.

The public names of the core are re-exported here; every other module is private.
"""

from __future__ import annotations

import scenes as _scenes  # noqa: F401  (chooses the headless GL backend before mujoco loads)
from squidgets3d.curves import CurveSet as CurveSet
from squidgets3d.curves import SquidgetCurve as SquidgetCurve
from squidgets3d.curves import abstraction_curves as abstraction_curves
from squidgets3d.curves import rig_curves as rig_curves
from squidgets3d.engine import EditRecord as EditRecord
from squidgets3d.engine import Feedback as Feedback
from squidgets3d.engine import History as History
from squidgets3d.engine import SelectionReport as SelectionReport
from squidgets3d.engine import Session as Session
from squidgets3d.engine import Stroke as Stroke
from squidgets3d.engine import StrokeBuilder as StrokeBuilder
from squidgets3d.engine import visible_curves as visible_curves
from squidgets3d.matching import CurveMatch as CurveMatch
from squidgets3d.matching import MatchWeights as MatchWeights
from squidgets3d.matching import match_curves as match_curves
from squidgets3d.solve import DragSolver as DragSolver
from squidgets3d.solve import PlausibilityReport as PlausibilityReport
from squidgets3d.solve import SolveResult as SolveResult
from squidgets3d.solve import plausibility as plausibility
from squidgets3d.solve import solve_curve_fit as solve_curve_fit

__version__ = "0.1.0"
