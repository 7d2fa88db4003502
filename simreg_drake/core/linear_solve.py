"""Small dense linear solves for the compiled kernels (numba).

The IK and the feed-forward solve 6 x 6 to 18 x 18 systems every tick;
LAPACK through numba costs more in copies, checks and workspace than the
elimination itself at this size, and raises on a singular matrix where the
kernels want a flag.  Both solvers here are plain Gaussian elimination.
"""

import numpy as np
from numba import njit


@njit(cache=True)
def lu_solve(A, B):
    """(X, ok): the solution of A X = B (A (n, n), B (n, k)) by LU with partial pivoting; A and B unchanged.

    ``ok`` False (X undefined) when a pivot is exactly zero or not finite:
    A is singular to working precision.
    """
    n = A.shape[0]
    k = B.shape[1]
    M = A.copy()
    X = B.copy()
    for c in range(n):
        piv = c
        best = abs(M[c, c])
        for r in range(c + 1, n):
            if abs(M[r, c]) > best:
                best, piv = abs(M[r, c]), r
        if not (best > 0.0 and np.isfinite(best)):
            return X, False
        if piv != c:
            for j in range(n):
                M[c, j], M[piv, j] = M[piv, j], M[c, j]
            for j in range(k):
                X[c, j], X[piv, j] = X[piv, j], X[c, j]
        d = M[c, c]
        for r in range(c + 1, n):
            f = M[r, c] / d
            if f != 0.0:
                for j in range(c + 1, n):
                    M[r, j] -= f * M[c, j]
                for j in range(k):
                    X[r, j] -= f * X[c, j]
    for c in range(n - 1, -1, -1):
        for j in range(k):
            s = X[c, j]
            for i in range(c + 1, n):
                s -= M[c, i] * X[i, j]
            X[c, j] = s / M[c, c]
    return X, True


@njit(cache=True)
def lu_solve_vector(A, b):
    """(x, ok): :func:`lu_solve` for one right-hand side b (n,)."""
    X, ok = lu_solve(A, b.reshape((b.shape[0], 1)))
    return X[:, 0].copy(), ok


@njit(cache=True)
def cholesky_solve(H, g):
    """(x, ok): the solution of H x = g for a symmetric positive definite H (n, n) (Cholesky, H unchanged).

    ``ok`` False when H is not positive definite to working precision.
    """
    n = H.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        s = H[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not (s > 0.0):
            return np.zeros(n), False
        d = np.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, n):
            t = H[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / d
    y = np.empty(n)
    for i in range(n):
        s = g[i]
        for k in range(i):
            s -= L[i, k] * y[k]
        y[i] = s / L[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]
    return x, True
