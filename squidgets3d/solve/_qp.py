"""One constrained Gauss-Newton step as a small QP, solved by daqp (called directly).

    minimise    1/2 dq' H dq + c' dq
    subject to  A dq = b,  G dq <= h,  lower <= dq <= upper

The caller passes independent equality rows (see `_gauss_newton._reduce`). The bounds (the
trust box intersected with the joint limits) go to daqp as simple bounds, the equalities
as immutable active rows (sense 5), so nothing is converted per call (qpsolvers' dense
conversion cost as much as the solve itself). If the QP is infeasible (linearised
equalities out of reach of the trust box, or inequalities that cannot all be restored in
one step), the step is retried with the equalities as a heavy penalty and violated
inequalities and bounds only kept from worsening, which is always feasible at dq = 0.
"""

from __future__ import annotations

import logging
from typing import Literal

import daqp
import numpy as np

logger = logging.getLogger(__name__)

SOFT_EQUALITY_WEIGHT = 1e4
QPStatus = Literal["ok", "soft", "failed"]
_EQUALITY = 5  # daqp sense of an immutable active row (inequalities are 0)
_INFINITY = 1e30


def _solve(
    h_mat: np.ndarray,
    c: np.ndarray,
    g: np.ndarray,
    h: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
) -> np.ndarray | None:
    """daqp on `G dq <= h`, `A dq = b`, lower <= dq <= upper; None without a solution."""
    n, mi, me = c.shape[0], g.shape[0], a.shape[0]
    rows = np.empty((mi + me, n))
    rows[:mi] = g
    rows[mi:] = a
    bu = np.empty(n + mi + me)
    bl = np.empty(n + mi + me)
    bu[:n], bl[:n] = upper, lower
    bu[n : n + mi], bl[n : n + mi] = h, -_INFINITY
    bu[n + mi :] = bl[n + mi :] = b
    sense = np.zeros(n + mi + me, dtype=np.int32)
    sense[n + mi :] = _EQUALITY
    try:
        x, _, exitflag, _ = daqp.solve(h_mat, c, rows, bu, bl, sense)
    except Exception as exc:  # daqp raises assorted errors on degenerate input
        logger.debug("QP solver error: %s", exc)
        return None
    if exitflag <= 0 or not np.all(np.isfinite(x)):
        return None
    return np.asarray(x, dtype=float)


def solve_step(
    h_mat: np.ndarray,
    c: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    g: np.ndarray,
    h: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
) -> tuple[np.ndarray | None, QPStatus]:
    """Solve the step QP; returns (dq (n,) or None, status).

    h_mat: (n, n) positive definite; c: (n,); a: (me, n), b: (me,); g: (mi, n), h: (mi,);
    lower, upper: (n,) bounds on dq (lower <= 0 <= upper unless a bound is violated).
    """
    x = _solve(h_mat, c, g, h, a, b, lower, upper)
    if x is not None:
        return x, "ok"
    h_soft = h_mat + SOFT_EQUALITY_WEIGHT * (a.T @ a)
    c_soft = c - SOFT_EQUALITY_WEIGHT * (a.T @ b)
    empty = np.zeros((0, c.shape[0]))
    x = _solve(
        h_soft,
        c_soft,
        g,
        np.maximum(h, 0.0),
        empty,
        np.zeros(0),
        np.minimum(lower, 0.0),
        np.maximum(upper, 0.0),
    )
    if x is not None:
        return x, "soft"
    return None, "failed"
