"""The `Editor` protocol (how an edit is applied) and an honest unconstrained stand-in.

An editor takes the scene's current pose, a curve, parameters along it and target points,
and returns a new qpos with a short report. The constrained solve (`squidgets3d.solve`)
plugs in here; until it exists, `LeastSquaresEditor` moves only the curve's attribute dofs
by unconstrained scipy least squares over the real forward kinematics (no plausibility
constraints: no balance, no grips, no joint limits).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import mujoco
import numpy as np
import numpy.typing as npt
from scipy.optimize import least_squares

from squidgets3d.curves import SquidgetCurve
from squidgets3d.errors import InputError


@dataclass(frozen=True, eq=False)
class EditOutcome:
    """What an editor returns: qpos (nq,), RMS fit error [m], convergence, violations."""

    qpos: np.ndarray = field(repr=False)
    fit_error: float
    converged: bool
    violations: tuple[tuple[str, float], ...] = ()
    solver: str = ""


class Editor(Protocol):
    """Applies one edit: make the curve's points at `params` reach `targets`."""

    def __call__(
        self,
        model: mujoco.MjModel,
        qpos: np.ndarray,
        curve: SquidgetCurve,
        params: np.ndarray,
        targets: np.ndarray,
        *,
        disabled_constraints: frozenset[str] = frozenset(),
    ) -> EditOutcome:
        """qpos: (nq,); params: (c,) [m] arc length along the curve at `qpos`;
        targets: (c, 3) [m] world frame. Returns the new pose and a report."""
        ...


def curve_point_weights(
    curve: SquidgetCurve, data: mujoco.MjData, params: npt.ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """Bind arc-length params to curve vertices: (c,) segment start index, (c,) fraction.

    A point at fraction t of segment i is (1 - t) * vertex i + t * vertex i + 1, so its
    world position follows the bodies under forward kinematics.
    """
    pts = curve.world_points(data)
    if curve.closed:
        pts = np.vstack([pts, pts[:1]])
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    s = np.clip(np.asarray(params, dtype=float) % cum[-1] if curve.closed else params, 0, cum[-1])
    idx = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(seg) - 1)
    frac = np.where(seg[idx] > 0, (s - cum[idx]) / np.where(seg[idx] > 0, seg[idx], 1.0), 0.0)
    return idx, np.clip(frac, 0.0, 1.0)


def points_at(
    curve: SquidgetCurve, data: mujoco.MjData, idx: np.ndarray, frac: np.ndarray
) -> np.ndarray:
    """(c, 3) [m] world positions of bound curve points (see `curve_point_weights`)."""
    pts = curve.world_points(data)
    nxt = (idx + 1) % len(curve) if curve.closed else idx + 1
    return (1.0 - frac)[:, None] * pts[idx] + frac[:, None] * pts[nxt]


class LeastSquaresEditor:
    """STAND-IN for the constrained solve: unconstrained least squares on the curve's dofs.

    Minimises sum |p_i(q) - target_i|^2 + regularization * |dv|^2 over the tangent step dv
    restricted to `curve.dofs` (q = integratePos(q0, dv)), with scipy's trust-region solver.
    Deterministic. Reports no violations because it checks none.
    """

    def __init__(self, *, regularization: float = 1e-4, max_nfev: int = 200) -> None:
        if not regularization >= 0.0 or max_nfev < 1:
            raise InputError(f"need regularization >= 0 and max_nfev >= 1, got {regularization}")
        self.regularization = float(regularization)
        self.max_nfev = int(max_nfev)

    def __call__(
        self,
        model: mujoco.MjModel,
        qpos: np.ndarray,
        curve: SquidgetCurve,
        params: np.ndarray,
        targets: np.ndarray,
        *,
        disabled_constraints: frozenset[str] = frozenset(),
    ) -> EditOutcome:
        """See `Editor`."""
        targets = np.asarray(targets, dtype=float)
        data = mujoco.MjData(model)
        q0 = np.array(qpos, dtype=float)
        data.qpos[:] = q0
        mujoco.mj_kinematics(model, data)
        idx, frac = curve_point_weights(curve, data, params)
        dofs = curve.dofs
        if dofs.size == 0:
            err = points_at(curve, data, idx, frac) - targets
            rms = float(np.sqrt(np.mean(np.sum(err**2, axis=1))))
            return EditOutcome(q0, rms, True, solver="least_squares_standin")
        reg = np.sqrt(self.regularization)
        dv = np.zeros(model.nv)

        def pose(x: np.ndarray) -> np.ndarray:
            dv[:] = 0.0
            dv[dofs] = x
            q = q0.copy()
            mujoco.mj_integratePos(model, q, dv, 1.0)
            return q

        def residual(x: np.ndarray) -> np.ndarray:
            data.qpos[:] = pose(x)
            mujoco.mj_kinematics(model, data)
            err = points_at(curve, data, idx, frac) - targets
            return np.concatenate([err.ravel(), reg * x])

        sol = least_squares(residual, np.zeros(dofs.size), method="trf", max_nfev=self.max_nfev)
        q = pose(sol.x)
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        err = points_at(curve, data, idx, frac) - targets
        rms = float(np.sqrt(np.mean(np.sum(err**2, axis=1))))
        return EditOutcome(q, rms, bool(sol.status > 0), solver="least_squares_standin")
