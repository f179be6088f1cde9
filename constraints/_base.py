"""The interface every plausibility constraint implements (after mink's tasks and limits).

An equality constraint gives `compute_error` (m,) and `compute_jacobian` (m, nv): the solve
keeps `error + J dq = 0`. An inequality constraint gives a margin `g(q)` (m,) that must stay
>= 0 and its Jacobian; `compute_qp_inequalities` turns them into `Constraint(G=-J, h=g)`.
Everything is read from a `Workspace` that `update(qpos)` has brought to the current pose.
Each constraint also reports one violation number in its `unit` ("m" or "rad"), and the
`tolerance` below which it counts as satisfied.
"""

from __future__ import annotations

import abc
from typing import ClassVar, Literal

import numpy as np

from constraints._rows import Constraint, EqualityRows
from constraints._workspace import Workspace

Unit = Literal["m", "rad"]


class PlausibilityConstraint(abc.ABC):
    """Base of every constraint: a `name`, a `unit`, a `tolerance`, a violation."""

    kind: ClassVar[Literal["equality", "inequality"]]
    name: str
    unit: Unit = "m"
    tolerance: float = 1e-4

    @abc.abstractmethod
    def compute_violation(self, ws: Workspace) -> float:
        """How far the current pose is from satisfying the constraint (>= 0) [unit]."""

    def satisfied(self, ws: Workspace) -> bool:
        return self.compute_violation(ws) <= self.tolerance

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"


class EqualityConstraint(PlausibilityConstraint):
    kind = "equality"

    @abc.abstractmethod
    def compute_error(self, ws: Workspace) -> np.ndarray:
        """Residual (m,) [unit]; zero when the constraint holds."""

    @abc.abstractmethod
    def compute_jacobian(self, ws: Workspace) -> np.ndarray:
        """d residual / d dq: (m, nv)."""

    def compute_equality(self, ws: Workspace) -> EqualityRows:
        return EqualityRows(self.compute_error(ws), self.compute_jacobian(ws))

    def compute_violation(self, ws: Workspace) -> float:
        err = self.compute_error(ws)
        return float(np.max(np.abs(err))) if err.size else 0.0


class InequalityConstraint(PlausibilityConstraint):
    kind = "inequality"

    @abc.abstractmethod
    def compute_margin(self, ws: Workspace) -> np.ndarray:
        """Margins g (m,) [unit]: the constraint holds where every g >= 0."""

    @abc.abstractmethod
    def compute_margin_jacobian(self, ws: Workspace) -> np.ndarray:
        """dg / d dq: (m, nv)."""

    def compute_qp_inequalities(self, ws: Workspace) -> Constraint:
        """`G dq <= h` with G = -dg/ddq and h = g: first-order `g(q + dq) >= 0`."""
        return Constraint(-self.compute_margin_jacobian(ws), self.compute_margin(ws))

    def compute_violation(self, ws: Workspace) -> float:
        g = self.compute_margin(ws)
        return float(max(0.0, -float(np.min(g)))) if g.size else 0.0
