"""Squidget curves of articulated characters: the curve model, rig and abstraction curves."""

from squidgets3d.curves._model import CURVE_KINDS as CURVE_KINDS
from squidgets3d.curves._model import CurveKind as CurveKind
from squidgets3d.curves._model import SquidgetCurve as SquidgetCurve
