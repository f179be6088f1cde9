"""The two row shapes every constraint speaks: equality rows and `G dq <= h` inequalities.

Both live in the model's dof (velocity) space: `dq` is a tangent displacement of shape (nv,)
that `mj_integratePos` applies to `qpos`, so free and ball joints stay on their manifold.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class EqualityRows(NamedTuple):
    """Linearised equalities `residual + jacobian @ dq = 0`.

    residual: (m,) in the constraint's unit [m or rad]; jacobian: (m, nv).
    """

    residual: np.ndarray
    jacobian: np.ndarray

    @property
    def size(self) -> int:
        return int(self.residual.shape[0])


class Constraint(NamedTuple):
    """Linearised inequalities `G @ dq <= h`; G: (m, nv), h: (m,); dq = 0 satisfies h >= 0."""

    G: np.ndarray
    h: np.ndarray

    @property
    def size(self) -> int:
        return int(self.h.shape[0])


def empty_equality(nv: int) -> EqualityRows:
    return EqualityRows(np.zeros(0), np.zeros((0, nv)))


def empty_inequality(nv: int) -> Constraint:
    return Constraint(np.zeros((0, nv)), np.zeros(0))
