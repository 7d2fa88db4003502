"""The small dense solvers of the compiled kernels (simreg_drake.core.linear_solve) against numpy."""

import numpy as np

from simreg_drake.core.linear_solve import cholesky_solve, lu_solve, lu_solve_vector


def test_lu_matches_numpy():
    """Random 6 x 6 and 18 x 18 systems, one and several right-hand sides, pivoting needed."""
    rng = np.random.default_rng(0)
    for n in (6, 18):
        A = rng.normal(size=(n, n))
        A[0, 0] = 0.0  # the first pivot must be exchanged
        B = rng.normal(size=(n, 3))
        X, ok = lu_solve(A, B)
        assert ok
        np.testing.assert_allclose(X, np.linalg.solve(A, B), rtol=1e-10, atol=1e-12)
        x, ok = lu_solve_vector(A, B[:, 0].copy())
        assert ok
        np.testing.assert_allclose(x, np.linalg.solve(A, B[:, 0]), rtol=1e-10, atol=1e-12)


def test_lu_flags_a_singular_matrix():
    """A zero column: no pivot, ok False (where LAPACK raises)."""
    A = np.eye(4)
    A[:, 2] = 0.0
    assert not lu_solve_vector(A, np.ones(4))[1]


def test_cholesky_matches_numpy():
    """A damped normal matrix J^T J + d^2 I (the IK's), and a matrix that is not positive definite."""
    rng = np.random.default_rng(1)
    J = rng.normal(size=(18, 18))
    H = J.T @ J + 1e-6 * np.eye(18)
    g = rng.normal(size=18)
    x, ok = cholesky_solve(H, g)
    assert ok
    np.testing.assert_allclose(x, np.linalg.solve(H, g), rtol=1e-8)
    assert not cholesky_solve(-np.eye(3), np.ones(3))[1]
