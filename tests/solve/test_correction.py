"""The second-order correction's step keeps to the joint limits: of the steps that close the
equality rows within the bounds, it is the smallest in the fit's metric."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import lapack

from squidgets3d.solve._gauss_newton import _min_norm, _within_limits


def _problem(seed: int, n: int, m: int) -> tuple[np.ndarray, ...]:
    """A positive definite H (n, n), rows a (m, n), a box lower <= 0 <= upper and a step
    inside it that closes the rows (r = -a dq_inside)."""
    rng = np.random.default_rng(seed)
    jac = rng.normal(size=(n + 2, n))
    hessian = jac.T @ jac + 1e-3 * np.eye(n)
    a = rng.normal(size=(m, n))
    lower = -rng.uniform(0.0, 0.3, size=n)
    upper = rng.uniform(0.0, 0.3, size=n)
    lower[rng.random(n) < 0.3] = -np.inf  # dofs without a limit on that side
    inside = rng.uniform(np.maximum(lower, -0.3), upper)
    return hessian, a, -a @ inside, lower, upper, inside


def _metric(hessian: np.ndarray) -> np.ndarray:
    chol, info = lapack.dpotrf(hessian, lower=1, clean=1)
    assert info == 0
    return np.asarray(chol)


@settings(max_examples=200, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(3, 12),
    m=st.integers(1, 4),
)
def test_the_step_closes_the_rows_within_the_bounds_and_is_the_smallest(
    seed: int, n: int, m: int
) -> None:
    m = min(m, n - 1)
    hessian, a, r, lower, upper, inside = _problem(seed, n, m)
    dq = _within_limits(_min_norm(_metric(hessian), a, r), hessian, a, r, lower, upper)
    # daqp's tolerances: rows and bounds to 1e-9, the objective no larger than a
    # feasible step's (the given one) beyond rounding
    np.testing.assert_allclose(a @ dq, -r, atol=1e-9)
    assert np.all(dq >= lower - 1e-9) and np.all(dq <= upper + 1e-9)
    assert dq @ hessian @ dq <= inside @ hessian @ inside * (1.0 + 1e-9) + 1e-12


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(3, 12))
def test_a_step_inside_the_bounds_is_the_plain_minimum_norm_step(seed: int, n: int) -> None:
    hessian, a, r, _, _, _ = _problem(seed, n, 1)
    metric = _metric(hessian)
    unbounded = np.full(n, np.inf)
    plain = _min_norm(metric, a, r)
    np.testing.assert_array_equal(
        _within_limits(plain, hessian, a, r, -unbounded, unbounded), plain
    )
    # the plain step is the H-smallest that closes the row: H dq lies in the row space
    np.testing.assert_allclose(a @ plain, -r, atol=1e-10)
    coeff = np.linalg.lstsq(a.T, hessian @ plain, rcond=None)[0]
    np.testing.assert_allclose(a.T @ coeff, hessian @ plain, atol=1e-9)


def test_a_dof_the_plain_step_pushes_past_its_limit_is_held_at_it() -> None:
    # two dofs move one row, dq0 + dq1 = 0.4; the metric prefers dof 0 (cheaper), but it
    # may move only 0.1 before its limit: the rest goes to dof 1
    hessian = np.diag([1.0, 4.0])
    a = np.array([[1.0, 1.0]])
    r = np.array([-0.4])
    lower = np.array([-np.inf, -np.inf])
    upper = np.array([0.1, np.inf])
    plain = _min_norm(_metric(hessian), a, r)
    assert plain[0] > upper[0]  # the plain step crosses the limit
    dq = _within_limits(plain, hessian, a, r, lower, upper)
    np.testing.assert_allclose(dq, [0.1, 0.3], atol=1e-9)
