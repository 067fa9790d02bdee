"""The equalities of the QP removed by variable reduction (Gauss-Jordan with threshold
pivoting, the basic rows' bounds carried to the reduced variables) and a reduced solution
expanded back (compiled, as :mod:`armswing.wbc.solvers.reduced_qp`)."""

from __future__ import annotations

import numba
import numpy as np

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")

PIVOT_THRESHOLD = 0.1
"""A pivot may be taken on any column whose entry is at least this fraction of the row's largest."""

RANK_TOLERANCE = 1e-12
"""A row of the equalities whose entries are all below this (after elimination) is redundant."""

NEAR_RANK_TOLERANCE = 1e-3
"""A row whose entries after elimination are all below this fraction of its largest entry
before elimination is nearly dependent on the rows before it, and is dropped whole (its
right-hand side too). The stance rows of two planted feet are dependent where the legs
cannot move the feet independently in some direction (a leg without hip yaw cannot yaw its
foot: both feet's yaw rows are the base's) and nearly dependent a hair away from there
(1e-4 rad of hip roll); pivoting on such a row's remnant would turn the hair into
accelerations of 1e4 times it. Dropped, the direction is held by the ground, as by the
exactly dependent row (docs/paper-notes.md, "Nearly dependent stance rows")."""


@_jit
def _gauss_jordan(
    T: np.ndarray, free: np.ndarray, previous_basic: np.ndarray, previous_rank: int
) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """Gauss-Jordan elimination of ``T = [A | b]`` in place, pivoting within each row.

    A row's pivot may be any column whose entry is at least :data:`PIVOT_THRESHOLD` of the
    row's largest; the previous call's pivot for that position is kept when it passes
    (``previous_rank`` > 0), else columns without bounds (``free``) come first, then the
    largest entry. A row under :data:`RANK_TOLERANCE` after elimination is redundant (its
    right-hand side is left to the consistency check); one under :data:`NEAR_RANK_TOLERANCE`
    of its own size before elimination is nearly dependent and dropped whole.
    Row operations touch only the pivot row's nonzero columns.

    Returns:
        ``(rank, is_basic (n,), basic columns (rank used), pivot rows (rank used))``.
    """
    m_eq = T.shape[0]
    n = T.shape[1] - 1
    is_basic = np.zeros(n, np.bool_)
    basic = np.empty(m_eq, np.int64)
    pivot_row = np.empty(m_eq, np.int64)
    nonzero = np.empty(n + 1, np.int64)
    scale = np.zeros(m_eq)  # each row's largest entry before elimination
    for r in range(m_eq):
        for j in range(n):
            scale[r] = max(scale[r], abs(T[r, j]))
    rank = 0
    for r in range(m_eq):
        amax = 0.0
        for j in range(n):
            if not is_basic[j]:
                a = abs(T[r, j])
                if a > amax:
                    amax = a
        if amax < RANK_TOLERANCE:
            continue
        if amax < NEAR_RANK_TOLERANCE * scale[r]:
            for c in range(n + 1):
                T[r, c] = 0.0
            continue
        threshold = PIVOT_THRESHOLD * amax
        pj, pv, pfree = -1, 0.0, False
        # Keep the previous call's pivot when it is still acceptable: the same basis keeps
        # the reduced problem's rows, and so the solver's warm start.
        if rank < previous_rank:
            j = previous_basic[rank]
            if 0 <= j < n and not is_basic[j] and abs(T[r, j]) >= threshold:
                pj = j
        if pj < 0:
            for j in range(n):
                if is_basic[j]:
                    continue
                a = abs(T[r, j])
                if a < threshold:
                    continue
                if (free[j] and not pfree) or (free[j] == pfree and a > pv):
                    pj, pv, pfree = j, a, free[j]
        inv = 1.0 / T[r, pj]
        n_nonzero = 0
        for c in range(n + 1):
            if T[r, c] != 0.0:
                T[r, c] *= inv
                nonzero[n_nonzero] = c
                n_nonzero += 1
        T[r, pj] = 1.0
        for i in range(m_eq):
            if i != r:
                fct = T[i, pj]
                if fct != 0.0:
                    for kk in range(n_nonzero):
                        c = nonzero[kk]
                        T[i, c] -= fct * T[r, c]
                    T[i, pj] = 0.0
        is_basic[pj] = True
        basic[rank] = pj
        pivot_row[rank] = r
        rank += 1
    return rank, is_basic, basic, pivot_row


@_jit
def _split_basis(
    T: np.ndarray,
    rank: int,
    is_basic: np.ndarray,
    basic_all: np.ndarray,
    pivot_row: np.ndarray,
    basic: np.ndarray,
    nonbasic: np.ndarray,
    W: np.ndarray,
    t: np.ndarray,
) -> tuple[float, bool]:
    """``x_B = t - W y`` from the eliminated ``T``, into ``basic``, ``nonbasic``, ``W``, ``t``.

    ``basic`` holds the previous basis on entry. Returns the largest right-hand side left
    in the redundant rows (0 for a consistent system) and whether the basis is unchanged.
    """
    m_eq = T.shape[0]
    n = T.shape[1] - 1
    used = np.zeros(m_eq, np.bool_)
    for i in range(rank):
        used[pivot_row[i]] = True
    residual = 0.0
    for i in range(m_eq):
        if not used[i]:
            residual = max(residual, abs(T[i, n]))
    same_basis = True
    for i in range(rank):
        if basic[i] != basic_all[i]:
            same_basis = False
        basic[i] = basic_all[i]
    c = 0
    for j in range(n):
        if not is_basic[j]:
            nonbasic[c] = j
            c += 1
    for b in range(rank):
        pr = pivot_row[b]
        t[b] = T[pr, n]
        for jj in range(nonbasic.shape[0]):
            W[b, jj] = T[pr, nonbasic[jj]]
    return residual, same_basis


@_jit
def _bounded_basic_rows(
    basic: np.ndarray,
    free: np.ndarray,
    W: np.ndarray,
    t: np.ndarray,
    x_lower: np.ndarray,
    x_upper: np.ndarray,
    first: int,
    rows: np.ndarray,
    upper: np.ndarray,
    lower: np.ndarray,
) -> None:
    """The bounds of the basic variables ``x_B = t - W y`` that have bounds, as rows of y.

    From row ``first`` on: ``x_lower_j - t_b <= -W_b y <= x_upper_j - t_b`` for each basic
    ``j = basic[b]`` that is not free; ``upper``/``lower`` are stacked as daqp reads them
    (the nn bounds of y first).
    """
    nn = W.shape[1]
    r = first
    for b in range(basic.shape[0]):
        j = basic[b]
        if free[j]:
            continue
        for jj in range(nn):
            rows[r, jj] = -W[b, jj]
        upper[nn + r] = x_upper[j] - t[b]
        lower[nn + r] = x_lower[j] - t[b]
        r += 1


@_jit
def _reduced_rows(
    C: np.ndarray,
    row_lower: np.ndarray,
    row_upper: np.ndarray,
    position: np.ndarray,
    is_basic: np.ndarray,
    W: np.ndarray,
    x0: np.ndarray,
    infinity: float,
    first: int,
    rows: np.ndarray,
    upper: np.ndarray,
    lower: np.ndarray,
) -> int:
    """Rows ``l <= C x <= u`` (C (m, n) dense) in the reduced variables y of
    ``x = x0 + Z y``: ``l - C x0 <= C Z y <= u - C x0``, from row ``first`` on (``upper``,
    ``lower`` stacked as daqp reads them, the nn bounds of y first; an infinite bound
    stays infinite). Returns the next row. ``Z``'s row j is ``-W[position[j]]`` for a
    basic j, the unit row ``position[j]`` else; only C's non-zero entries are visited,
    in column order.
    """
    nn = W.shape[1]
    r = first
    for i in range(C.shape[0]):
        s = 0.0
        for j in range(C.shape[1]):
            a = C[i, j]
            if a == 0.0:
                continue
            if is_basic[j]:
                b = position[j]
                for jj in range(nn):
                    rows[r, jj] -= a * W[b, jj]
            else:
                rows[r, position[j]] += a
            s += a * x0[j]
        upper[nn + r] = infinity if row_upper[i] >= infinity else -(s - row_upper[i])
        lower[nn + r] = -infinity if row_lower[i] <= -infinity else row_lower[i] - s
        r += 1
    return r


@_jit
def eliminate_equalities(
    H: np.ndarray,
    g: np.ndarray,
    rows: np.ndarray,
    upper: np.ndarray,
    lower: np.ndarray,
    m_eq: int,
    infinity: float,
    previous_basic: np.ndarray,
) -> tuple[
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    np.ndarray,
    float,
    bool,
]:
    """Remove ``A x = b`` from ``min 0.5 x'Hx + g'x`` by variable reduction.

    The problem comes stacked as daqp reads it: ``rows = [A (m_eq); C]``, ``upper =
    [x_upper (n); b; C upper]``, ``lower`` alike. Gauss-Jordan elimination on ``[A | b]``,
    pivoting within each row (threshold :data:`PIVOT_THRESHOLD`, preferring columns without
    bounds), splits x into basic variables ``x_B`` and the rest ``y = x_N`` with
    ``x_B = t - W y``. The reduced problem in y is

    ``min 0.5 y' Hr y + gr' y``, ``Hr = Z'HZ``, ``gr = Z'(H x0 + g)``, with
    ``Z = P[-W; I]`` and ``x0 = P[t; 0]``; its constraints are ``C Z y`` within the C bounds
    shifted by ``C x0``, plus the bounds of the bounded basic variables as rows ``-W y``,
    and y keeps its own bounds.

    Args:
        previous_basic: The basic columns of the previous call (any int array), compared
            with this call's so that a warm start is kept only for the same basis.

    Returns:
        ``(Hr, gr, reduced_rows, reduced_upper, reduced_lower, basic, nonbasic, W, t,
        residual, same_basis)`` with the reduced constraints stacked as the input (bounds on
        y first), ``basic``/``nonbasic`` the column indices, ``residual`` the largest
        right-hand side left in redundant rows relative to ``max(1, |b|)`` (0 for a
        consistent system) and ``same_basis`` whether ``basic`` equals ``previous_basic``.
    """
    n = H.shape[0]
    m_in = rows.shape[0] - m_eq
    T = np.empty((m_eq, n + 1))
    for i in range(m_eq):
        for j in range(n):
            T[i, j] = rows[i, j]
        T[i, n] = upper[n + i]
    free = np.empty(n, np.bool_)
    for j in range(n):
        free[j] = lower[j] <= -infinity and upper[j] >= infinity
    rank, is_basic, basic_all, pivot_row = _gauss_jordan(
        T, free, previous_basic, previous_basic.shape[0]
    )
    b_scale = 1.0
    for i in range(m_eq):
        b_scale = max(b_scale, abs(upper[n + i]))
    nn = n - rank
    basic = np.full(rank, -1, np.int64)
    if previous_basic.shape[0] == rank:
        basic[:] = previous_basic
    nonbasic = np.empty(nn, np.int64)
    W = np.empty((rank, nn))
    t = np.empty(rank)
    residual, same_basis = _split_basis(
        T, rank, is_basic, basic_all, pivot_row, basic, nonbasic, W, t
    )
    same_basis = same_basis and previous_basic.shape[0] == rank
    residual /= b_scale
    # Reduced cost: Hr = H_NN - H_NB W - W'H_BN + W'H_BB W, gr = g_N + H_NB t - W'(g_B + H_BB t).
    HBB = np.empty((rank, rank))
    HBN = np.empty((rank, nn))
    Hr = np.empty((nn, nn))
    for i in range(rank):
        bi = basic[i]
        for j in range(rank):
            HBB[i, j] = H[bi, basic[j]]
        for j in range(nn):
            HBN[i, j] = H[bi, nonbasic[j]]
    for i in range(nn):
        ni = nonbasic[i]
        for j in range(nn):
            Hr[i, j] = H[ni, nonbasic[j]]
    X = HBN - HBB @ W  # (rank, nn)
    Hr -= HBN.T @ W
    Hr -= W.T @ X
    for i in range(nn):  # symmetric to rounding: make it exactly so
        for j in range(i):
            s = 0.5 * (Hr[i, j] + Hr[j, i])
            Hr[i, j] = s
            Hr[j, i] = s
    gB = np.empty(rank)
    for i in range(rank):
        gB[i] = g[basic[i]]
    gN = np.empty(nn)
    for i in range(nn):
        gN[i] = g[nonbasic[i]]
    gr = gN + HBN.T @ t - W.T @ (gB + HBB @ t)
    # Inequalities: C Z = C_N - C_B W, shifted by C_B t (C is sparse in its basic columns).
    n_bounded_basic = 0
    for i in range(rank):
        if not free[basic[i]]:
            n_bounded_basic += 1
    p = m_in + n_bounded_basic
    reduced_rows = np.empty((p, nn))
    reduced_upper = np.empty(nn + p)
    reduced_lower = np.empty(nn + p)
    for j in range(nn):
        reduced_upper[j] = upper[nonbasic[j]]
        reduced_lower[j] = lower[nonbasic[j]]
    for i in range(m_in):
        src = m_eq + i
        for jj in range(nn):
            reduced_rows[i, jj] = rows[src, nonbasic[jj]]
        shift = 0.0
        for b in range(rank):
            a = rows[src, basic[b]]
            if a != 0.0:
                shift += a * t[b]
                for jj in range(nn):
                    reduced_rows[i, jj] -= a * W[b, jj]
        reduced_upper[nn + i] = upper[n + src] - shift
        reduced_lower[nn + i] = lower[n + src] - shift
    _bounded_basic_rows(
        basic, free, W, t, lower, upper, m_in, reduced_rows, reduced_upper, reduced_lower
    )
    return (
        Hr,
        gr,
        reduced_rows,
        reduced_upper,
        reduced_lower,
        basic,
        nonbasic,
        W,
        t,
        residual,
        same_basis,
    )


@_jit
def expand_solution(
    y: np.ndarray, basic: np.ndarray, nonbasic: np.ndarray, W: np.ndarray, t: np.ndarray
) -> np.ndarray:
    """x of the full problem from y of the reduced one: ``x_B = t - W y``, ``x_N = y``."""
    n = basic.shape[0] + nonbasic.shape[0]
    x = np.empty(n)
    x_basic = t - W @ y
    for i in range(basic.shape[0]):
        x[basic[i]] = x_basic[i]
    for j in range(nonbasic.shape[0]):
        x[nonbasic[j]] = y[j]
    return x


@_jit
def _matvec(A: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
    """``out = A x`` for the small products of a tick (a loop: cheaper than a BLAS call)."""
    for i in range(A.shape[0]):
        s = 0.0
        for j in range(A.shape[1]):
            s += A[i, j] * x[j]
        out[i] = s


@_jit
def _matvec_t(A: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
    """``out = A' x``."""
    for j in range(A.shape[1]):
        out[j] = 0.0
    for i in range(A.shape[0]):
        xi = x[i]
        for j in range(A.shape[1]):
            out[j] += A[i, j] * xi
