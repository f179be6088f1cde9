"""`solve_problem`: constrained Gauss-Newton over the free dofs, then a final projection.

Each iteration linearises at the current pose q (MuJoCo kinematics, Jacobians and
constraint rows in dof space) and solves the QP

    min  1/2 sum_i w_i |p_i + J_i dq - t_i|^2 + 1/2 lam |d(q0, q) + dq|^2 + 1/2 mu |dq|^2
    s.t. equality rows  r + A dq = 0,   inequality rows  G dq <= h,   |dq|_inf <= radius

then moves q <- integrate(q, dq) (`mj_integratePos`, so free joints stay on SE(3)) and
corrects the trial pose back onto the constraints (a second-order correction: one or two
minimum-norm QP steps). A step is kept only if it lowers the merit (fit + pull + a
penalty on constraint residuals); a rejected step shrinks the trust box. The iterations
stop when every point is within tol/10 of its target, when the steps stall, or after
`max_iters`. The final projection (minimum-norm QP steps onto the linearised
constraints) brings equalities to 1e-6 and inequalities back to h >= 0. If the result
still violates a constraint, the start pose is projected and returned instead: never a
pose outside the constraints when the start was inside them. Joint values are clipped to
their ranges after every step, so limits hold exactly, not to the QP's tolerance.
"""

from __future__ import annotations

import functools
import logging
import weakref
from dataclasses import dataclass, replace

import mujoco
import numpy as np
from scipy.linalg import lapack

from constraints import EqualityConstraint, InequalityConstraint, JointLimits, Workspace
from squidgets3d.solve._kernels import curve_residuals
from squidgets3d.solve._problem import CurveFitProblem
from squidgets3d.solve._qp import QPStatus, solve_step
from squidgets3d.solve._result import FitError, IterationRecord, SolveResult, SolveStatus

logger = logging.getLogger(__name__)

DEFAULT_MAX_ITERS = 50
DEFAULT_TOL = 1e-3  # [m]
PENALTY = 10.0  # merit weight of constraint residuals [per m or rad]
DAMPING = 1e-6  # Levenberg-Marquardt term on |dq|^2
INITIAL_RADIUS = 0.25  # [rad or m]
MAX_RADIUS = 0.5
PROJECTION_TOL = 1e-6  # equality rows after the final projection [m or rad]
CORRECTION_TOL = 1e-5  # residuals below this are neither corrected nor penalised mid-solve
# Inequality violations below this [m or rad] are neither corrected nor penalised mid-solve
# (the final projection still takes them to 1e-9): a contact held on its clearance (the
# axe resting on the log) is violated by 1e-9 to 1e-6 after every linearised step, because
# mesh distances are not smooth; correcting and penalising those stalled drags (up to
# three rejected steps a frame, each with two projection QPs). 1 um is a hundredth of the
# clearance (non-penetration keeps 0.1 mm) and of every constraint's tolerance.
INEQUALITY_SLACK = 1e-6
PROJECTION_ITERS = 10
CORRECTION_ITERS = 2
RANK_RTOL = 1e-4
TINY_RESIDUAL = 1e-9  # [m or rad] far below every tolerance: no row reduction to judge it
CHOLESKY_RCOND = 1e-6  # Gram matrices better conditioned than this lose no rows to RANK_RTOL
STALL_RTOL = 1e-3  # a step changing the merit by less than this (relative) ends it
MODEL_RTOL = 1e-4  # an interior step whose decrease the model predicted this well ends it
MIN_STEP = 1e-5  # [rad or m] steps (or trust boxes) below this end the iterations
# A projection step moving no joint value by more than this [rad or m] ends the projection:
# at a contact the rows cannot push out (mj_geomDistance says 0 for the axe in the log at
# the strike keyframe) each of its remaining iterations was the same non-step again.
STUCK_STEP = 1e-12


@dataclass
class _Point:
    """Everything the solve needs at one pose (restricted to the free dofs)."""

    q: np.ndarray
    world: np.ndarray  # (k, 3) [m] the curve points at q
    distances: np.ndarray  # (k,) [m]
    e: np.ndarray  # (3k,) sqrt(w) (p - t)
    jf: np.ndarray  # (3k, a)
    pull: np.ndarray  # (a,) d(q0, q)
    rows: np.ndarray  # (m, a) all equality rows on the free dofs
    r: np.ndarray  # (m,) all equality residuals [m or rad]
    g: np.ndarray  # (mi, a) inequality rows other than the joint limits
    h: np.ndarray  # (mi,)
    lower: np.ndarray  # (a,) joint limits as bounds on dq: lower <= dq <= upper
    upper: np.ndarray  # (a,)
    limit_violation: float  # largest joint-limit violation [rad or m]
    penalty: float  # constraint part of the merit
    merit: float
    hint: _ReduceHint | None = None  # the linearizer's: how its last reduction went

    @functools.cached_property
    def _reduced(self) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
        return _reduce(self.rows, self.r, self.hint)  # only when a step or the residual needs it

    @property
    def a(self) -> np.ndarray:
        """(me, a) independent equality rows (orthonormal), see `_reduce`."""
        return self._reduced[0]

    @property
    def b(self) -> np.ndarray:
        """(me,) their right-hand side: a dq = b removes the residual."""
        return self._reduced[1]

    @property
    def equality_residual(self) -> float:
        """Largest equality residual the free dofs can act on [m or rad] (a tiny residual
        is reported by its 2-norm, an upper bound, without reducing the rows)."""
        if self.r.size == 0:
            return 0.0
        bound = float(np.sqrt(self.r @ self.r))
        return bound if bound <= TINY_RESIDUAL else self._reduced[2]

    @property
    def equality_bound(self) -> float:
        """An upper bound of `equality_residual` without reducing the rows: the residuals'
        2-norm (the correctable part is a projection of them)."""
        return float(np.sqrt(self.r @ self.r)) if self.r.size else 0.0

    def equalities_within(self, tol: float) -> bool:
        """`equality_residual <= tol`, reducing the rows only when the bound cannot tell."""
        return self.equality_bound <= tol or self.equality_residual <= tol

    @property
    def inequality_violation(self) -> float:
        rows = max(0.0, -float(self.h.min())) if self.h.size else 0.0
        return max(rows, self.limit_violation)

    def box(self, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Bounds (lower, upper) on dq: the trust box and the joint limits; and the rows
        the box does not already imply (|G dq| <= reach radius <= h is implied)."""
        lower = np.maximum(self.lower, -radius)
        upper = np.minimum(self.upper, radius)
        lower = np.minimum(lower, upper)  # a violated limit asking for more than the box
        if self.h.size:
            keep = self.h < np.abs(self.g).sum(axis=1) * radius
            return lower, upper, self.g[keep], self.h[keep]
        return lower, upper, self.g, self.h


@dataclass
class _ReduceHint:
    """Whether a linearizer's last reduction dropped a direction: its next pose (nearby,
    the same rows) most likely does too, so the Cholesky test is skipped for it."""

    deficient: bool = False


def _reduce(
    a: np.ndarray, r: np.ndarray, hint: _ReduceHint | None = None
) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """Independent rows for `r + a dq = 0`: (a' (k, n) orthonormal, b' (k,), correctable,
    the reducer T (k, m) with a' = T a and b' = -T r).

    Directions the free dofs barely move (singular values below RANK_RTOL of the largest)
    are dropped: two grips on a rigid handle held by arms that may not move give nearly
    dependent rows, and forcing their tiny inconsistent residual would demand huge steps.
    With a `hint` that the last reduction dropped one, the eigendecomposition comes first:
    the two ways agree (up to rounding) whenever the Cholesky test passes, since it passes
    only far below the condition at which a direction is dropped.
    """
    n = a.shape[1]
    if a.shape[0] == 0:
        return np.zeros((0, n)), np.zeros(0), 0.0, np.zeros((0, 0))
    gram = a @ a.T
    # Well conditioned (the usual case): a a' = L L', rows L^-1 a, all of them kept. The
    # LAPACK calls are a few microseconds; numpy's eigh costs several times that.
    if hint is None or not hint.deficient:
        chol, info = lapack.dpotrf(gram, lower=1, clean=1)
        if info == 0:
            rcond, info = lapack.dpocon(chol, float(np.abs(gram).sum(axis=0).max()), uplo="L")
            if info == 0 and rcond >= CHOLESKY_RCOND:
                reducer, info = lapack.dtrtri(chol, lower=1)
                if info == 0:
                    return reducer @ a, -(reducer @ r), float(np.max(np.abs(r))), reducer
    # a a' = U S^2 U' (eigh of the small Gram matrix is much cheaper than an SVD of a)
    s2, u = np.linalg.eigh(gram)
    keep = s2 > max(RANK_RTOL**2 * float(s2[-1]), 1e-24)
    if hint is not None:
        hint.deficient = not bool(keep.all())
    uk = u[:, keep]
    reducer = uk.T / np.sqrt(s2[keep])[:, None]
    ur = uk.T @ r
    correctable = float(np.max(np.abs(uk @ ur))) if ur.size else 0.0
    return reducer @ a, -(reducer @ r), correctable, reducer


_Bounds = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
_LIMIT_BOUNDS: weakref.WeakKeyDictionary[JointLimits, dict[bytes, _Bounds]]
_LIMIT_BOUNDS = weakref.WeakKeyDictionary()


def _limit_bounds(
    c: JointLimits, ws: Workspace, dofs: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(lower-margin rows, their columns among dofs, upper rows, their columns) of a
    joint-limit constraint on the free dofs; constant, so kept per (constraint, dofs)."""
    per = _LIMIT_BOUNDS.setdefault(c, {})
    key = dofs.tobytes()
    if key not in per:
        jac = c.compute_margin_jacobian(ws)[:, dofs]
        rows = np.flatnonzero(np.any(jac != 0.0, axis=1))
        cols = np.argmax(np.abs(jac[rows]), axis=1)
        signs = jac[rows, cols]
        lo, hi = signs > 0, signs < 0
        per[key] = (rows[lo], cols[lo], rows[hi], cols[hi])
    return per[key]


def _stack(blocks: list[np.ndarray], columns: int) -> np.ndarray:
    """Rows stacked (no copy for a single block); columns == 0 for vectors."""
    if len(blocks) == 1:
        return blocks[0]
    if not blocks:
        return np.zeros((0, columns)) if columns else np.zeros(0)
    return np.concatenate(blocks)


class Linearizer:
    def __init__(self, problem: CurveFitProblem) -> None:
        self.p = problem
        self.ws = problem.bound.workspace
        self.dofs = problem.dofs
        curve = problem.curve
        self.bodies = curve.bodies[problem.point_index]
        self.local = curve.local_points[problem.point_index]
        self.sqrt_w = np.sqrt(problem.weights)
        self._body_list = [int(b) for b in self.bodies]
        self.equalities = [c for c in problem.active if isinstance(c, EqualityConstraint)]
        active_limits = [c for c in problem.active if isinstance(c, JointLimits)]
        self.inequalities = [
            c
            for c in problem.active
            if isinstance(c, InequalityConstraint) and not isinstance(c, JointLimits)
        ]
        # Joint limits of the free dofs become bounds on dq (each margin row is +-1 on one
        # dof): (constraint, its lower-margin rows, their dofs, upper rows, their dofs).
        self._limit_rows: list[
            tuple[JointLimits, np.ndarray, np.ndarray, np.ndarray, np.ndarray]
        ] = [(c, *_limit_bounds(c, self.ws, self.dofs)) for c in active_limits]
        self._unbounded = (np.full(self.dofs.size, -np.inf), np.full(self.dofs.size, np.inf))
        self._jac = np.zeros((3 * len(self.bodies), self.ws.nv))  # mj_jac writes row blocks
        self.hessian = np.eye(self.dofs.size)  # the last step's Hessian
        self.metric = np.eye(self.dofs.size)  # its Cholesky factor
        self.predicted = 0.0  # the last step's model decrease
        self._row_weight = np.repeat(self.sqrt_w, 3)[:, None]
        self.limits = [c for c in problem.bound.constraints if isinstance(c, JointLimits)]
        self.hint = _ReduceHint()
        # the equality rows `residuals` took at a pose, for `at` at the same pose
        self._rows_at: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def at(self, q: np.ndarray, radius_max: float = MAX_RADIUS, *, updated: bool = False) -> _Point:
        """Everything at pose q (nq,); `updated`: the workspace is already at q."""
        ws, dofs, p = self.ws, self.dofs, self.p
        cached = self._rows_at
        self._rows_at = None
        if not updated:
            ws.update(q)
        d = ws.data
        k = self.bodies.shape[0]
        world, e, distances = np.empty((k, 3)), np.empty(3 * k), np.empty(k)
        curve_residuals(
            d.xpos, d.xmat, self.bodies, self.local, p.targets, self.sqrt_w, world, e, distances
        )
        jac = self._jac
        for i, body in enumerate(self._body_list):
            mujoco.mj_jac(ws.model, d, jac[3 * i : 3 * i + 3], None, world[i], body)
        jf = jac[:, dofs] * self._row_weight
        pull = ws.difference(p.reference, q)[dofs]
        g_rows, h_rows = [], []
        if updated and cached is not None and np.array_equal(cached[0], q):
            r, a = cached[1], cached[2]  # `residuals` just took them at this pose
        else:
            a_rows, r_rows = [], []
            for c in self.equalities:
                rows = c.compute_equality(ws)
                a_rows.append(rows.jacobian[:, dofs])
                r_rows.append(rows.residual)
            r = _stack(r_rows, 0)
            a = _stack(a_rows, dofs.size)
        penalty = float(np.maximum(np.abs(r) - CORRECTION_TOL, 0.0).sum()) if r.size else 0.0
        lower, upper, limit_violation, limit_penalty = self.limit_box()
        penalty += limit_penalty
        for ineq in self.inequalities:
            qp_rows = ineq.compute_qp_inequalities(ws)
            g_rows.append(qp_rows.G[:, dofs])
            h_rows.append(qp_rows.h)
            penalty += float(np.maximum(-qp_rows.h - INEQUALITY_SLACK, 0.0).sum())
        g = _stack(g_rows, dofs.size)
        h = _stack(h_rows, 0)
        # Rows the free dofs cannot change are dropped; so are inequalities out of reach.
        if g.shape[0]:
            reach = np.abs(g).sum(axis=1)
            keep = (reach > 0.0) & (h < reach * radius_max * 2.0)
            g, h = g[keep], h[keep]
        merit = 0.5 * float(e @ e) + 0.5 * p.regularization * float(pull @ pull) + PENALTY * penalty
        return _Point(
            q.copy(),
            world,
            distances,
            e,
            jf,
            pull,
            a,
            r,
            g,
            h,
            lower,
            upper,
            limit_violation,
            penalty,
            merit,
            self.hint,
        )

    def limit_box(self) -> tuple[np.ndarray, np.ndarray, float, float]:
        """The joint limits at the workspace's pose as bounds on dq (lower <= dq <=
        upper), their largest violation and the sum of violations (for the penalty)."""
        lower = self._unbounded[0].copy()
        upper = self._unbounded[1].copy()
        violation = penalty = 0.0
        for limits, lo_rows, lo_cols, hi_rows, hi_cols in self._limit_rows:
            margin = limits.compute_margin(self.ws)
            lo, hi = margin[lo_rows], margin[hi_rows]
            lower[lo_cols] = np.maximum(lower[lo_cols], -lo)  # q + dq >= lo
            upper[hi_cols] = np.minimum(upper[hi_cols], hi)  # q + dq <= hi
            worst = -min(float(lo.min(initial=np.inf)), float(hi.min(initial=np.inf)))
            if worst > 0.0:
                violation = max(violation, worst)
                penalty += float(np.maximum(-lo, 0.0).sum() + np.maximum(-hi, 0.0).sum())
        return lower, upper, violation, penalty

    def residuals(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """Equality residuals (m,) and rows (m, a) at q, and the worst inequality
        violation beyond the joint limits (which `integrate` clips): kinematics and
        constraint rows only, no point Jacobians."""
        ws, dofs = self.ws, self.dofs
        ws.update(q)
        rows = [c.compute_equality(ws) for c in self.equalities]
        worst = 0.0
        for c in self.inequalities:
            margin = c.compute_margin(ws)
            if margin.size:
                worst = max(worst, -float(margin.min()))
        if not rows:
            return np.zeros(0), np.zeros((0, dofs.size)), worst
        r = _stack([x.residual for x in rows], 0)
        a = _stack([x.jacobian[:, dofs] for x in rows], dofs.size)
        self._rows_at = (q.copy(), r, a)
        return r, a, worst

    def retarget(self, pt: _Point) -> _Point:
        """The same pose against the problem's current targets (no kinematics redone)."""
        diff = pt.world - self.p.targets
        e = (self.sqrt_w[:, None] * diff).reshape(-1)
        merit = (
            0.5 * float(e @ e)
            + 0.5 * self.p.regularization * float(pt.pull @ pt.pull)
            + PENALTY * pt.penalty
        )
        new = replace(pt, distances=np.linalg.norm(diff, axis=1), e=e, merit=merit)
        if "_reduced" in pt.__dict__:  # same pose, same rows: keep the reduction
            new.__dict__["_reduced"] = pt.__dict__["_reduced"]
        return new

    def step(self, pt: _Point, radius: float) -> tuple[np.ndarray | None, QPStatus]:
        lam = self.p.regularization
        hess = pt.jf.T @ pt.jf
        hess.flat[:: hess.shape[0] + 1] += lam + DAMPING
        grad = pt.jf.T @ pt.e + lam * pt.pull
        lower, upper, g, h = pt.box(radius)
        self.hessian = hess  # for `_correct`, with its Cholesky factor
        self.metric, _ = lapack.dpotrf(hess, lower=1, clean=1)
        dq, status = solve_step(hess, grad, pt.a, pt.b, g, h, lower, upper)
        # the model's decrease of fit + pull for this step
        self.predicted = -float(grad @ dq + 0.5 * dq @ hess @ dq) if dq is not None else 0.0
        return dq, status

    def projection_step(self, pt: _Point, radius: float) -> np.ndarray | None:
        n = self.dofs.size
        hess = np.eye(n)
        lower, upper, g, h = pt.box(radius)
        dq, _ = solve_step(hess, np.zeros(n), pt.a, pt.b, g, h, lower, upper)
        return dq

    def integrate(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        out = self._moved(q, dq)
        for limits in self.limits:
            limits.clip(out)
        return out

    def integrate_clipped(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, bool]:
        """`integrate`, and whether a joint limit clipped the result."""
        out = self._moved(q, dq)
        raw = out.copy()
        for limits in self.limits:
            limits.clip(out)
        return out, not np.array_equal(out, raw)

    def _moved(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """q moved by dq on the free dofs (`mj_integratePos`), not clipped."""
        full = np.zeros(self.ws.nv)
        full[self.dofs] = dq
        return self.ws.integrate(q, full)


def _solve_gram(gram: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """gram^-1 rhs for a Gram matrix (m, m): exact (Cholesky) when well conditioned, else
    regularised like `_reduce`'s rank cut (nearly dependent rows must not demand huge
    steps)."""
    chol, info = lapack.dpotrf(gram, lower=1, clean=1)
    if info == 0:
        rcond, info = lapack.dpocon(chol, float(np.abs(gram).sum(axis=0).max()), uplo="L")
        if info == 0 and rcond >= CHOLESKY_RCOND:
            solved: np.ndarray = lapack.dpotrs(chol, rhs, lower=1)[0]  # (scipy is untyped)
            return solved
    reg = gram.copy()
    reg.flat[:: gram.shape[0] + 1] += RANK_RTOL**2 * float(np.trace(gram)) + 1e-24
    return np.linalg.solve(reg, rhs)


def _min_norm(metric: np.ndarray, a: np.ndarray, r: np.ndarray) -> np.ndarray:
    """The smallest dq in the metric H = metric metric' (its Cholesky factor) with
    r + a dq = 0: H^-1 a' (a H^-1 a')^-1 (-r)."""
    x, _ = lapack.dpotrs(metric, a.T, lower=1)  # H^-1 a'
    out: np.ndarray = x @ _solve_gram(a @ x, -r)
    return out


def _within_limits(
    plain: np.ndarray,
    hessian: np.ndarray,
    a: np.ndarray,
    r: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    hint: _ReduceHint | None = None,
) -> np.ndarray:
    """The `_min_norm` step `plain` kept within lower <= dq <= upper (the joint limits):
    itself when it is inside, else the smallest step in the same metric (`hessian`) that
    closes r + a dq = 0 within them, a QP on the residual rows alone. Clipped at a limit in
    `integrate`, the plain step leaves the equalities open, and they then cost projection
    QPs at the trial, each a full linearisation."""
    if np.all(plain >= lower) and np.all(plain <= upper):
        return plain
    rows, rhs = _reduce(a, r, hint)[:2]
    none = np.zeros((0, plain.size))
    zero = np.zeros(plain.size)
    bounded, _ = solve_step(hessian, zero, rows, rhs, none, zero[:0], lower, upper)
    return plain if bounded is None else bounded


def _radius_capped(dq: np.ndarray, radius: float) -> np.ndarray:
    """dq scaled down to the trust box |dq|_inf <= radius (its direction kept)."""
    step = float(np.max(np.abs(dq))) if dq.size else 0.0
    return dq * (radius / step) if step > radius else dq


def _correct(lin: Linearizer, q: np.ndarray, radius: float) -> _Point:
    """Second-order correction of the trial pose q: the step's equality rows are only
    first-order exact, so the trial is moved back onto the equalities by (regularised)
    minimum-norm steps on the constraint rows at the trial (at most CORRECTION_ITERS),
    so the merit judges the step and not its curvature error (the Maratos effect). Each
    costs the kinematics and the constraint rows only; the corrected pose is then
    linearised once. The steps keep to the joint limits (`_within_limits`). If an
    inequality other than a joint limit is violated, or the steps did not close the
    equalities (the limits in the way, or the rows too curved), the correction continues
    with projection QPs at the trial (which keep every inequality row)."""
    updated = False  # whether the workspace is at q
    for _ in range(CORRECTION_ITERS):
        r, a, worst = lin.residuals(q)
        updated = True
        if worst > INEQUALITY_SLACK:
            return _correct_qp(lin, lin.at(q, updated=True), radius)
        if r.size == 0 or float(np.max(np.abs(r))) <= PROJECTION_TOL:  # cheap: go all the way
            break
        # smallest step in the step's own metric H (the fit's Gauss-Newton Hessian): the
        # correction moves what the fit cares least about (the arms, not the axe the
        # curve is on); if it pushes a joint past a limit, it is solved again within them
        plain = _min_norm(lin.metric, a, r)
        moved, clipped = lin.integrate_clipped(q, _radius_capped(plain, radius))
        if clipped:  # the workspace is still at q: its limits bound dq
            lower, upper = lin.limit_box()[:2]
            dq = _within_limits(plain, lin.hessian, a, r, lower, upper, lin.hint)
            moved = lin.integrate(q, _radius_capped(dq, radius))
        q = moved
        updated = False
    pt = lin.at(q, updated=updated)
    if pt.inequality_violation > INEQUALITY_SLACK or not pt.equalities_within(CORRECTION_TOL):
        pt = _correct_qp(lin, pt, radius)  # still open, or an inequality violated
    return pt


def _correct_qp(lin: Linearizer, pt: _Point, radius: float) -> _Point:
    """Correction by projection QPs at the trial itself (inequalities violated)."""
    for _ in range(CORRECTION_ITERS):
        if pt.equalities_within(CORRECTION_TOL) and pt.inequality_violation <= INEQUALITY_SLACK:
            break
        dq = lin.projection_step(pt, radius)
        if dq is None:
            break
        q = lin.integrate(pt.q, dq)
        if float(np.max(np.abs(q - pt.q))) <= STUCK_STEP:
            break  # the pose stays: so would the next step
        pt = lin.at(q)
    return pt


def _project(lin: Linearizer, pt: _Point) -> _Point:
    """Onto the constraints: minimum-norm steps `a' b'` on the equalities while no
    inequality is violated and they help, else projection QPs (which keep them)."""
    for _ in range(PROJECTION_ITERS):
        if pt.equalities_within(PROJECTION_TOL) and pt.inequality_violation <= INEQUALITY_SLACK:
            break
        if pt.inequality_violation <= INEQUALITY_SLACK and pt.a.shape[0]:
            trial = lin.at(lin.integrate(pt.q, pt.a.T @ pt.b))
            if (
                trial.inequality_violation <= INEQUALITY_SLACK
                and trial.equality_residual < pt.equality_residual
            ):
                pt = trial
                continue
        dq = lin.projection_step(pt, MAX_RADIUS)
        if dq is None:
            break
        q = lin.integrate(pt.q, dq)
        if float(np.max(np.abs(q - pt.q))) <= STUCK_STEP:
            break  # the pose stays (a contact the rows cannot push out): so would the rest
        pt = lin.at(q)
    return pt


def _reported_residual(pt: _Point) -> float:
    """The trace's equality residual: exact when the rows were reduced at `pt` or the
    bound exceeds CORRECTION_TOL, else the bound (no reduction just to report it)."""
    if "_reduced" in pt.__dict__ or pt.equality_bound > CORRECTION_TOL:
        return pt.equality_residual
    return pt.equality_bound


def _check(lin: Linearizer, pt: _Point) -> tuple[dict[str, float], bool]:
    """Violations of every bound constraint at pt, and whether all are within tolerance."""
    ws = lin.ws
    if not np.array_equal(ws.data.qpos, pt.q):
        ws.update(pt.q)
    violations = {}
    feasible = True
    for c in lin.p.bound.constraints:
        v = c.compute_violation(ws)
        violations[c.name] = v
        feasible = feasible and v <= c.tolerance
    return violations, feasible


def _finish(
    lin: Linearizer,
    pt: _Point,
    start: _Point,
    iterations: int,
    status: SolveStatus,
    trace: list[IterationRecord],
    tol: float,
) -> tuple[SolveResult, _Point]:
    pt = _project(lin, pt)
    violations, feasible = _check(lin, pt)
    if not feasible:
        logger.debug("curve fit: infeasible result %s", violations)
        back = _project(lin, lin.at(start.q))
        back_violations, back_feasible = _check(lin, back)
        if back_feasible:
            logger.info("curve fit: the result violates a constraint; returning the start pose")
            pt, status, feasible, violations = back, "fallback", True, back_violations
    fit = FitError.of(pt.distances)
    converged = feasible and fit.max <= tol and status != "fallback"
    result = SolveResult(
        q=pt.q,
        fit_error=fit,
        violations=violations,
        iterations=iterations,
        converged=converged,
        status=status,
        dofs=lin.dofs.copy(),
        trace=tuple(trace),
        feasible=feasible,
    )
    return result, pt


def solve_problem(
    problem: CurveFitProblem,
    q0: np.ndarray | None = None,
    *,
    max_iters: int = DEFAULT_MAX_ITERS,
    tol: float = DEFAULT_TOL,
) -> SolveResult:
    """Solve a built problem from `q0` (nq,) (default: its reference pose). Never raises
    for a valid problem; see the module docstring for the iteration and the projection."""
    return iterate(Linearizer(problem), q0, max_iters=max_iters, tol=tol)[0]


def iterate(
    lin: Linearizer,
    q0: np.ndarray | _Point | None,
    *,
    max_iters: int,
    tol: float,
    radius: float = INITIAL_RADIUS,
) -> tuple[SolveResult, _Point, float]:
    """The solve on a prepared linearizer (reused across frames by `DragSolver`).

    q0 may be the final point of a previous call (same pose, new targets): its kinematics
    and constraint rows are then reused. `radius` is the first trust box. Returns the
    result, its final point and the trust box the iterations ended with (a drag starts
    its next frame from it).
    """
    problem = lin.p
    if isinstance(q0, _Point):
        pt = lin.retarget(q0)
    else:
        pt = lin.at(problem.reference if q0 is None else np.asarray(q0, dtype=float))
    start = pt
    trace: list[IterationRecord] = []
    status: SolveStatus = "max_iters"
    iterations = 0
    while iterations < max_iters:
        if (
            float(pt.distances.max()) <= 0.1 * tol
            and pt.equalities_within(CORRECTION_TOL)
            and pt.inequality_violation <= INEQUALITY_SLACK
        ):
            status = "reached"
            break
        dq, qp = lin.step(pt, radius)
        iterations += 1
        if dq is None:
            status = "qp_failed"
            logger.debug("curve fit: QP failed at iteration %d", iterations)
            break
        new = _correct(lin, lin.integrate(pt.q, dq), radius)
        step = float(np.max(np.abs(dq))) if dq.size else 0.0
        trust = radius
        accepted = new.merit < pt.merit
        trace.append(
            IterationRecord(
                iteration=iterations,
                fit_rms=FitError.of(new.distances).rms,
                fit_max=float(new.distances.max()),
                merit=new.merit,
                equality_residual=_reported_residual(new),
                step=step,
                trust_radius=radius,
                accepted=accepted,
                qp=qp,
            )
        )
        if accepted:
            decrease = pt.merit - new.merit
            pt = new
            if step >= 0.9 * radius:
                radius = min(2.0 * radius, MAX_RADIUS)
            # Stationary: the step changed little, or it was an interior step the model
            # predicted to within MODEL_RTOL of the merit (the model is exact there, so
            # its minimiser, where we now are, is the optimum up to that much).
            exact = (
                qp == "ok"
                and step < 0.9 * trust
                and abs(decrease - lin.predicted) < MODEL_RTOL * pt.merit
            )
            if step < MIN_STEP or decrease < STALL_RTOL * pt.merit + 1e-14 or exact:
                status = "stationary"
                break
        else:
            radius = 0.25 * max(step, 1e-12)
            if radius < MIN_STEP or (
                step < 0.1 * trust and new.merit - pt.merit < STALL_RTOL * pt.merit
            ):
                # a short step that ties: at the optimum up to the merit's noise
                status = "stationary"
                break
    return (*_finish(lin, pt, start, iterations, status, trace, tol), radius)
