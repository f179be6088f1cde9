"""One constrained Gauss-Newton step as a small QP, solved by daqp through qpsolvers.

    minimise    1/2 dq' H dq + c' dq
    subject to  A dq = b,  G dq <= h,  -radius <= dq <= radius

The caller passes independent equality rows (see `_gauss_newton._reduce`). If the QP is
infeasible (linearised equalities out of reach of the trust box, or inequalities that
cannot all be restored in one step), the step is retried with the equalities as a heavy
penalty and violated inequalities only kept from worsening, which is always feasible at
dq = 0.
"""

from __future__ import annotations

import logging
from typing import Literal

import numpy as np
import qpsolvers

logger = logging.getLogger(__name__)

SOLVER = "daqp"
SOFT_EQUALITY_WEIGHT = 1e4
QPStatus = Literal["ok", "soft", "failed"]


def _solve(
    h_mat: np.ndarray,
    c: np.ndarray,
    g: np.ndarray | None,
    h: np.ndarray | None,
    a: np.ndarray | None,
    b: np.ndarray | None,
    lb: np.ndarray,
    ub: np.ndarray,
) -> np.ndarray | None:
    try:
        x = qpsolvers.solve_qp(h_mat, c, g, h, a, b, lb, ub, solver=SOLVER)
    except Exception as exc:  # qpsolvers/daqp raise assorted errors on degenerate input
        logger.debug("QP solver error: %s", exc)
        return None
    if x is None or not np.all(np.isfinite(x)):
        return None
    return np.asarray(x, dtype=float)


def solve_step(
    h_mat: np.ndarray,
    c: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    g: np.ndarray,
    h: np.ndarray,
    radius: float,
) -> tuple[np.ndarray | None, QPStatus]:
    """Solve the step QP with the box |dq| <= radius; returns (dq (n,) or None, status).

    h_mat: (n, n) positive definite; c: (n,); a: (me, n), b: (me,); g: (mi, n), h: (mi,).
    """
    n = c.shape[0]
    lb, ub = np.full(n, -radius), np.full(n, radius)
    gg = g if g.shape[0] else None
    hh = h if g.shape[0] else None
    aa = a if a.shape[0] else None
    bb = b if a.shape[0] else None
    x = _solve(h_mat, c, gg, hh, aa, bb, lb, ub)
    if x is not None:
        return x, "ok"
    h_soft = h_mat + SOFT_EQUALITY_WEIGHT * (a.T @ a)
    c_soft = c - SOFT_EQUALITY_WEIGHT * (a.T @ b)
    h_relaxed = np.maximum(h, 0.0) if hh is not None else None
    x = _solve(h_soft, c_soft, gg, h_relaxed, None, None, lb, ub)
    if x is not None:
        return x, "soft"
    return None, "failed"
