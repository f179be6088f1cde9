"""Value objects of the curve-fit solve: fit error, per-iteration trace, the result."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

SolveStatus = Literal["reached", "stationary", "max_iters", "qp_failed", "fallback"]


@dataclass(frozen=True)
class FitError:
    """Distances of the fitted curve points to their targets [m]."""

    rms: float
    max: float

    @classmethod
    def of(cls, distances: np.ndarray) -> FitError:
        d = np.asarray(distances, dtype=float).reshape(-1)
        if d.size == 0:
            return cls(0.0, 0.0)
        return cls(float(np.sqrt(d @ d / d.size)), float(d.max()))


@dataclass(frozen=True)
class IterationRecord:
    """One Gauss-Newton iteration: the pose it produced and how the step went.

    `fit_rms`/`fit_max` [m] after the step; `equality_residual` the largest equality row
    the free dofs can correct [m or rad] (when below 1e-5 and not needed by the solve, its
    upper bound, the residuals' 2-norm); `step` the largest |dq| [rad or m];
    `trust_radius` the box on |dq|; `accepted` whether the step lowered the merit
    (rejected steps shrink the box).
    """

    iteration: int
    fit_rms: float
    fit_max: float
    merit: float
    equality_residual: float
    step: float
    trust_radius: float
    accepted: bool
    qp: str  # "ok", "soft" (equalities relaxed) or "failed"


@dataclass(frozen=True)
class SolveResult:
    """Outcome of a curve-fit solve.

    q: (nq,) the pose; fit_error: curve points to targets [m]; violations: per constraint
    name, in that constraint's unit (m or rad); iterations: Gauss-Newton steps taken;
    converged: every point within `tol` of its target and every constraint satisfied;
    status: why the iterations stopped; dofs: the dof indices the solve was free to move.
    """

    q: np.ndarray
    fit_error: FitError
    violations: Mapping[str, float]
    iterations: int
    converged: bool
    status: SolveStatus
    dofs: np.ndarray
    trace: tuple[IterationRecord, ...] = field(default=(), repr=False)
    feasible: bool = True

    def __post_init__(self) -> None:
        q = np.array(self.q, dtype=float)
        q.setflags(write=False)
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "violations", dict(self.violations))
