"""Plausibility constraints and their linearisation for the curve-fit solve.

Each constraint reads a `Workspace` (a private copy of the scene's model, brought to a pose
by `update(qpos)`) and gives equality rows (`compute_error`, `compute_jacobian`) or
inequality rows (`compute_qp_inequalities` -> `Constraint(G, h)`: `G dq <= h`) in dof space.
A `ConstraintSet` holds a scene's constraints by name; `build` binds them at a reference pose.
"""

from __future__ import annotations

from constraints._balance import StaticBalance as StaticBalance
from constraints._balance import polygon_margin as polygon_margin
from constraints._balance import support_halfplanes as support_halfplanes
from constraints._base import EqualityConstraint as EqualityConstraint
from constraints._base import InequalityConstraint as InequalityConstraint
from constraints._base import PlausibilityConstraint as PlausibilityConstraint
from constraints._equality import MjcfEquality as MjcfEquality
from constraints._equality import carried_free_dofs as carried_free_dofs
from constraints._equality import equality_bodies as equality_bodies
from constraints._joint_limits import JointLimits as JointLimits
from constraints._kernels import warm_up as warm_up
from constraints._locks import JointLock as JointLock
from constraints._locks import RotationLock as RotationLock
from constraints._locks import TranslationLock as TranslationLock
from constraints._non_penetration import NonPenetration as NonPenetration
from constraints._planted import PlantedContact as PlantedContact
from constraints._planted import contact_points as contact_points
from constraints._planted import plane_geom as plane_geom
from constraints._rows import Constraint as Constraint
from constraints._rows import EqualityRows as EqualityRows
from constraints._set import BoundConstraints as BoundConstraints
from constraints._set import ConstraintSet as ConstraintSet
from constraints._set import build_constraints as build_constraints
from constraints._workspace import Workspace as Workspace
from constraints._workspace import workspace_for as workspace_for
from constraints.errors import ConstraintError as ConstraintError
from constraints.errors import ConstraintValueError as ConstraintValueError
from constraints.errors import UnknownConstraintError as UnknownConstraintError
