"""The KKT check of a guessed active set of the reduced QP: the equality-constrained
solution on the guess (Cholesky), kept if it is feasible and its multipliers have the
right signs (compiled, as :mod:`armswing.wbc.solvers.reduced_qp`)."""

from __future__ import annotations

import numba
import numpy as np

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")

DUAL_TOLERANCE = 1e-10
"""A multiplier of a guessed active constraint may have the wrong sign by this much."""


@_jit
def _feasible(
    y: np.ndarray, rows: np.ndarray, upper: np.ndarray, lower: np.ndarray, tolerance: float
) -> bool:
    """Whether y satisfies its bounds and the rows (stacked as daqp reads them) within tolerance."""
    n = y.shape[0]
    for j in range(n):
        if y[j] > upper[j] + tolerance or y[j] < lower[j] - tolerance:
            return False
    for i in range(rows.shape[0]):
        s = 0.0
        for j in range(n):
            s += rows[i, j] * y[j]
        if s > upper[n + i] + tolerance or s < lower[n + i] - tolerance:
            return False
    return True


@_jit
def _cholesky(A: np.ndarray, L: np.ndarray, relative_floor: float) -> bool:
    """The lower Cholesky factor of A (n, n) into L; False when a pivot is not above
    ``relative_floor (1 + A_jj)`` (A not positive definite to that margin)."""
    n = A.shape[0]
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > relative_floor * (1.0 + A[j, j]):
            return False
        d = np.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / d
    return True


@_jit
def active_set_solution(
    H: np.ndarray,
    g: np.ndarray,
    rows: np.ndarray,
    upper: np.ndarray,
    lower: np.ndarray,
    tolerance: float,
    active: np.ndarray,
    sides: np.ndarray,
    y: np.ndarray,
) -> int:
    """Solve ``min 0.5 y'Hy + g'y`` under bounds and rows when a guess of its active set holds.

    The KKT conditions decide, as for any convex QP: with the constraints ``active`` (indices
    into ``[bounds; rows]``) held at their upper (``sides`` +1) or lower (-1) bound, the
    stationary point ``Hy + g + A'lambda = 0``, ``A y = b`` is the solution when every
    multiplier has its sign (``lambda >= 0`` at an upper bound, ``<= 0`` at a lower one) and y
    satisfies every constraint (within ``tolerance``). Tried first: the guess (the previous
    tick's active set), then no constraint at all (the unconstrained minimizer). Uses the
    Cholesky factor ``H = L L'`` and ``(Y'Y) lambda = -(b + Y'z)`` with ``Y = L^-1 A'``,
    ``z = L^-1 g``, ``y = -L^-T (z + Y lambda)``.

    Returns:
        2 when the guess holds, 1 when the unconstrained minimizer does, 0 when neither (a
        solver is needed); y is the solution for 1 and 2.
    """
    n = H.shape[0]
    L = np.empty((n, n))
    if not _cholesky(H, L, 0.0):
        return 0
    z = np.empty(n)  # L z = g
    _forward_substitute(L, g, z)
    m = active.shape[0]
    if m > 0:
        # Y = L^-1 A' (column c: the active constraint's row), b: its bound.
        Y = np.zeros((n, m))
        b = np.empty(m)
        for c in range(m):
            idx = active[c]
            a = np.zeros(n)
            if idx < n:
                a[idx] = 1.0
            else:
                a[:] = rows[idx - n]
            b[c] = upper[idx] if sides[c] > 0 else lower[idx]
            for i in range(n):
                s = a[i]
                for k in range(i):
                    s -= L[i, k] * Y[k, c]
                Y[i, c] = s / L[i, i]
        S = Y.T @ Y
        rhs = np.empty(m)
        for c in range(m):
            s = b[c]
            for i in range(n):
                s += Y[i, c] * z[i]
            rhs[c] = -s
        # Cholesky of S (positive definite when the active rows are independent).
        Ls = np.empty((m, m))
        if _cholesky(S, Ls, 1e-14):
            ok = True
            lam = np.empty(m)
            _forward_substitute(Ls, rhs, lam)
            _transpose_substitute(Ls, lam, lam)
            for c in range(m):
                if sides[c] * lam[c] < -DUAL_TOLERANCE:
                    ok = False
            if ok:
                w = z + Y @ lam
                _back_substitute(L, w, y)
                if _feasible(y, rows, upper, lower, tolerance):
                    return 2
    _back_substitute(L, z, y)
    if _feasible(y, rows, upper, lower, tolerance):
        return 1
    return 0


@_jit
def _forward_substitute(L: np.ndarray, b: np.ndarray, x: np.ndarray) -> None:
    """``x = L^-1 b`` (L lower triangular)."""
    for i in range(L.shape[0]):
        s = b[i]
        for k in range(i):
            s -= L[i, k] * x[k]
        x[i] = s / L[i, i]


@_jit
def _transpose_substitute(L: np.ndarray, b: np.ndarray, x: np.ndarray) -> None:
    """``x = L^-T b`` (L lower triangular; ``x`` may be ``b``)."""
    n = L.shape[0]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for k in range(i + 1, n):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]


@_jit
def _back_substitute(L: np.ndarray, w: np.ndarray, y: np.ndarray) -> None:
    """``y = -L^-T w`` (L lower triangular)."""
    _transpose_substitute(L, w, y)
    for i in range(L.shape[0]):
        y[i] = -y[i]
