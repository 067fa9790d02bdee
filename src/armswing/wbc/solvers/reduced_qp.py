"""The compiled core of the whole-body QP: its rows, equality elimination, active-set check.

The tasks' cost terms come in from :mod:`armswing.wbc.tasks.compose` (each task's math
lives in its own module); here is only the linear algebra of the QP around them: the
constraint rows (eq. 5's floating-base and torque rows, the stance contact, the friction
pyramid, the bounds), the elimination of the equalities by variable reduction, the KKT
check of a guessed active set, and the expansion of a reduced solution. A control tick has
a fixed shape of work (a few dense products and loops over ~50 variables); written with
NumPy calls it would spend most of its time in call overhead, so each function does its
arithmetic in one compiled call (numba, ``cache=True``; no ``fastmath``, so results are
reproducible bit for bit; ``error_model="numpy"``, so a division does not test its divisor:
every divisor here is bounded away from zero, a pivot above the elimination's threshold, a
Cholesky factor's diagonal above its floor, or a validated positive constant). Tests check
them against straightforward NumPy versions and against daqp on the full QP.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from armswing.numba_struct import struct_mirror
from armswing.robot.actuator import torque_bounds_kernel
from armswing.robot.info import BASE_NQ, BASE_NV  # module-global ints: numba freezes them
from armswing.wbc.constraints import (
    floating_base_rows,
    friction_reduced_rows,
    joint_acceleration_bounds,
    joint_hold_bounds,
    stance_rows,
    torque_rows,
)
from armswing.wbc.contacts import corner_jacobians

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

DUAL_TOLERANCE = 1e-10
"""A multiplier of a guessed active constraint may have the wrong sign by this much."""


class CostTerms(NamedTuple):
    """The tasks' cost ``0.5 sum_i w_i |J_i qdd + Jdot_i v - a_i|^2 + 0.5 x'Dx + d'x``, as
    :mod:`armswing.wbc.tasks.compose` fills it (buffers: the first ``k`` rows are this tick's).

    Attributes:
        rows: Stacked task Jacobians J (k_max, nv), unweighted.
        residual: ``Jdot v - a_c`` of each row (k_max,).
        sqrt_weight: ``sqrt(w)`` of each row (k_max,).
        diagonal: D (n,): the regularisations of qdd and F and the diagonal (joint) tasks.
        gradient: d (n,).
    """

    rows: np.ndarray
    residual: np.ndarray
    sqrt_weight: np.ndarray
    diagonal: np.ndarray
    gradient: np.ndarray


class FootFrames(NamedTuple):
    """The soles in contact (Pinocchio's, world axes at the sole).

    Attributes:
        jacobians: (n_feet, 6, nv), rows [linear; angular].
        drifts: (n_feet, 6), classical acceleration at qdd = 0.
        placements: (n_feet, 4, 4) in world.
    """

    jacobians: np.ndarray
    drifts: np.ndarray
    placements: np.ndarray


class Bounds(NamedTuple):
    """This tick's box bounds: actuator torques [N m] and joint accelerations [rad/s^2] (nu,)."""

    tau_lower_nm: np.ndarray
    tau_upper_nm: np.ndarray
    qdd_lower_rad_s2: np.ndarray
    qdd_upper_rad_s2: np.ndarray


class QpConstants(NamedTuple):
    """What stays the same from tick to tick in a whole-body QP (its constraints' numbers).

    Attributes:
        corners_in_foot_m: (n_c, 3) sole corners, the contact points.
        contact_damping_1_s: k of the stance rows ``J_c qdd = -Jdot_c v - k J_c v``.
        max_normal_force_n: Upper bound of each corner's normal force.
        torque_weight: Weight of ``|tau|^2``.
        peak_torque_nm, no_load_speed_rad_s, torque_slope_span_rad_s, braking_full_torque:
            The actuator model (:class:`~armswing.robot.actuator.ActuatorModel`).
        q_lower_rad, q_upper_rad, joint_limit_horizon_s, max_acceleration_rad_s2: The joint
            limits (:func:`joint_acceleration_bounds`).
        held_joints, hold_reference_rad, hold_kp_1_s2, hold_kd_1_s: The held joints
            (:func:`joint_hold_bounds`).
        infinity: The bound meaning "no bound".
        primal_tolerance: Feasibility tolerance of the active-set check.
        friction_columns, friction_coefficients, friction_lower, friction_upper: The
            friction pyramid's rows (:meth:`~armswing.wbc.constraints.FrictionConstraint.
            inequality`) by their non-zero entries (m, k) each, and their bounds (m,).
    """

    corners_in_foot_m: np.ndarray
    contact_damping_1_s: float
    max_normal_force_n: float
    torque_weight: float
    peak_torque_nm: np.ndarray
    no_load_speed_rad_s: np.ndarray
    torque_slope_span_rad_s: np.ndarray
    braking_full_torque: bool
    q_lower_rad: np.ndarray
    q_upper_rad: np.ndarray
    joint_limit_horizon_s: float
    max_acceleration_rad_s2: float
    held_joints: np.ndarray
    hold_reference_rad: np.ndarray
    hold_kp_1_s2: float
    hold_kd_1_s: float
    infinity: float
    primal_tolerance: float
    friction_columns: np.ndarray
    friction_coefficients: np.ndarray
    friction_lower: np.ndarray
    friction_upper: np.ndarray


@_jit
def assemble_qp(
    M: np.ndarray,
    h: np.ndarray,
    v: np.ndarray,
    corner_jacobian: np.ndarray,
    foot_jacobian: np.ndarray,
    foot_drift: np.ndarray,
    contact_damping_1_s: float,
    cost: CostTerms,
    k: int,
    torque_weight: float,
    bounds: Bounds,
    H: np.ndarray,
    g: np.ndarray,
    rows: np.ndarray,
    upper: np.ndarray,
    lower: np.ndarray,
) -> None:
    """Fill the QP of :class:`~armswing.wbc.qp.WholeBodyQp` (see its ``build``) in place.

    ``x = [qdd (nv), F (nf)]``. Rows ``[dynamics (6); contact (m_c); torque (nu); ...]``
    (the friction rows after them are constant and left as they are); ``upper``/``lower``
    are ``[x bounds (n); b (6 + m_c); torque bounds (nu); ...]``. The rows are the
    constraints' own (:mod:`armswing.wbc.constraints`).

    Args:
        M, h, v: Mass matrix (nv, nv), nonlinear effects (nv,) of eq. (5), velocity (nv,).
        corner_jacobian: J_s (nf, nv).
        foot_jacobian, foot_drift: J_c (m_c, nv) and ``Jdot_c v`` (m_c,) of the feet in
            contact; contact_damping_1_s: k of ``J_c qdd = -Jdot_c v - k J_c v``.
        cost: The tasks' cost terms, of which the first ``k`` stacked rows are this tick's.
        torque_weight: Weight of ``|tau|^2`` (tau = torque rows x + h_a).
        bounds: Actuator torque and joint acceleration bounds.
        H, g, rows, upper, lower: The workspace arrays, written.
    """
    cost_rows, cost_residual = cost.rows[:k], cost.residual[:k]
    cost_sqrt_weight = cost.sqrt_weight[:k]
    diagonal_weight, diagonal_gradient = cost.diagonal, cost.gradient
    tau_lower, tau_upper = bounds.tau_lower_nm, bounds.tau_upper_nm
    qdd_lower, qdd_upper = bounds.qdd_lower_rad_s2, bounds.qdd_upper_rad_s2
    nv = M.shape[0]
    nf = corner_jacobian.shape[0]
    n = nv + nf
    nu = nv - BASE_NV
    m_c = foot_jacobian.shape[0]
    m_eq = BASE_NV + m_c
    rhs = np.empty(m_eq)
    floating_base_rows(M, h, corner_jacobian, rows[:BASE_NV], rhs[:BASE_NV])
    stance_rows(
        foot_jacobian, foot_drift, v, contact_damping_1_s, rows[BASE_NV:m_eq], rhs[BASE_NV:]
    )
    tau_offset = np.empty(nu)
    torque_rows(M, h, corner_jacobian, rows[m_eq : m_eq + nu], tau_offset)
    for i in range(m_eq):
        upper[n + i] = rhs[i]
        lower[n + i] = rhs[i]
    for i in range(nu):
        upper[n + m_eq + i] = tau_upper[i] - tau_offset[i]
        lower[n + m_eq + i] = tau_lower[i] - tau_offset[i]
        upper[BASE_NV + i] = qdd_upper[i]
        lower[BASE_NV + i] = qdd_lower[i]
    # Cost: S = [sqrt(w) J, 0; sqrt(w_tau) torque rows], t = [sqrt(w) r; sqrt(w_tau) h_a];
    # H = S^T S + diag, g = S^T t + diagonal_gradient.
    k = cost_rows.shape[0]
    n_tau = nu if torque_weight > 0.0 else 0
    S = np.zeros((k + n_tau, n))
    t = np.empty(k + n_tau)
    for i in range(k):
        s = cost_sqrt_weight[i]
        for j in range(nv):
            S[i, j] = s * cost_rows[i, j]
        t[i] = s * cost_residual[i]
    if n_tau > 0:
        s = np.sqrt(torque_weight)
        for i in range(nu):
            for j in range(n):
                S[k + i, j] = s * rows[m_eq + i, j]
            t[k + i] = s * tau_offset[i]
    H[:, :] = S.T @ S
    g[:] = S.T @ t
    for j in range(n):
        H[j, j] += diagonal_weight[j]
        g[j] += diagonal_gradient[j]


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


class ReducedBuffers(NamedTuple):
    """Output buffers of :func:`reduced_tick_qp` for a contact set (flat, the largest sizes:
    each result is at the start of its buffer)."""

    H: np.ndarray
    """Reduced Hessian Hr (nn, nn), flat."""
    g: np.ndarray
    """Reduced gradient gr (nn,)."""
    rows: np.ndarray
    """Reduced constraint rows (p, nn), flat."""
    upper: np.ndarray
    """Upper bounds (nn + p,), as daqp reads them."""
    lower: np.ndarray
    """Lower bounds (nn + p,)."""
    basic: np.ndarray
    """Basic columns (rank,); on entry the previous call's."""
    nonbasic: np.ndarray
    """Nonbasic columns (nn,)."""
    W: np.ndarray
    """x_B = t - W y, W (rank, nn), flat."""
    t: np.ndarray
    """(rank,)."""
    corner_jacobian: np.ndarray
    """Corner Jacobian J_s (nf, nv)."""
    rank: np.ndarray
    """(1,) rank of the last call."""


def reduced_buffers(nv: int, n_feet: int, n_corners: int) -> ReducedBuffers:
    """Output buffers of :func:`reduced_tick_qp` for a contact set (the largest sizes)."""
    nf = 3 * n_feet * n_corners
    n = nv + nf
    m_eq = BASE_NV + 6 * n_feet
    p_max = (nv - BASE_NV) + 4 * n_feet * n_corners + m_eq
    return ReducedBuffers(
        H=np.zeros(n * n),
        g=np.zeros(n),
        rows=np.zeros(p_max * n),
        upper=np.zeros(n + p_max),
        lower=np.zeros(n + p_max),
        basic=np.zeros(m_eq, np.int64),
        nonbasic=np.zeros(n, np.int64),
        W=np.zeros(m_eq * n),
        t=np.zeros(m_eq),
        corner_jacobian=np.zeros((nf, nv)),
        rank=np.zeros(1, np.int64),
    )


class TickTable(NamedTuple):
    """What :func:`tick_core` reads of a task table: one contact set's QP structures.

    Handed to the compiled call as one StructRef (:func:`tick_table_struct`): numba types a
    StructRef as one object, the fields of a tuple one by one.
    """

    feet: FootFrames
    cost: CostTerms
    constants: QpConstants
    out: ReducedBuffers
    solution: np.ndarray
    """The reduced problem's y (n,), written when a shortcut solves it."""


FootFramesStruct = struct_mirror(FootFrames, globals())
CostTermsStruct = struct_mirror(CostTerms, globals())
QpConstantsStruct = struct_mirror(QpConstants, globals())
ReducedBuffersStruct = struct_mirror(ReducedBuffers, globals())
TickTableStruct = struct_mirror(TickTable, globals())


# The mirrors' cached makers (see armswing.numba_struct): one call builds a table's nested
# StructRefs from the plain tuples of their fields.
@_jit
def make_cost_terms(*fields):
    return CostTermsStruct(*fields)


@_jit
def _make_tick_table(feet, cost, constants, out, solution):
    return TickTableStruct(
        FootFramesStruct(*feet),
        cost,
        QpConstantsStruct(*constants),
        ReducedBuffersStruct(*out),
        solution,
    )


def tick_table_struct(
    feet: FootFrames,
    cost: CostTerms | object,
    constants: QpConstants,
    out: ReducedBuffers,
    solution: np.ndarray,
) -> object:
    """The :class:`TickTable` StructRef of these structures (their arrays shared, not
    copied); ``cost`` may already be a StructRef (:func:`make_cost_terms`), shared with the
    tasks' table."""
    if isinstance(cost, CostTerms):
        cost = make_cost_terms(*cost)
    return _make_tick_table(tuple(feet), cost, tuple(constants), tuple(out), solution)


@_jit
def reduced_tick_qp(
    M: np.ndarray,
    h: np.ndarray,
    v: np.ndarray,
    foot_jacobians: np.ndarray,
    foot_rotations: np.ndarray,
    foot_positions: np.ndarray,
    foot_drifts: np.ndarray,
    cost: CostTerms,
    k: int,
    bounds: Bounds,
    qp: QpConstants,
    out: ReducedBuffers,
    basis_valid: bool,
) -> tuple[int, int, float, bool]:
    """The equality-reduced QP of one tick, built straight from the robot quantities.

    The same problem as :func:`assemble_qp` followed by :func:`eliminate_equalities` (the
    full QP of :meth:`~armswing.wbc.qp.WholeBodyQp.build`), without forming the full
    Hessian: with the cost ``0.5 |S x + s|^2 + 0.5 x'Dx + d'x`` (S: the weighted task rows
    and torque rows, D: the diagonal terms), ``Hr = (SZ)'(SZ) + Z'DZ`` and
    ``gr = (SZ)'(S x0 + s) + Z'(D x0 + d)``, where ``x = x0 + Z y`` spans the equalities'
    solutions. The friction pyramid and the bounds are applied row by row (they are sparse).

    The results go into the flat buffers ``out`` (:func:`reduced_buffers`): ``Hr``
    (nn, nn), ``gr``, the stacked constraints ``rows`` (p, nn), ``upper``, ``lower``
    (nn + p), ``basic`` (rank), ``nonbasic`` (nn), ``W`` (rank, nn), ``t`` (rank) and the
    corner Jacobian J_s (nf, nv), each at the start of its buffer; returning many new arrays
    to Python would cost more than the arithmetic. ``basic`` holds the previous call's basis
    on entry: when ``basis_valid``, each row keeps its previous pivot column if that is
    still acceptable under the threshold, so that the basis (and the solver's warm start)
    persists from tick to tick.

    Returns:
        ``(nn, p, residual, same_basis)``, as in :func:`eliminate_equalities`.
    """
    cost_rows, cost_residual = cost.rows[:k], cost.residual[:k]
    cost_sqrt_weight = cost.sqrt_weight[:k]
    diagonal_weight, diagonal_gradient = cost.diagonal, cost.gradient
    tau_lower, tau_upper = bounds.tau_lower_nm, bounds.tau_upper_nm
    qdd_lower, qdd_upper = bounds.qdd_lower_rad_s2, bounds.qdd_upper_rad_s2
    corners, contact_damping = qp.corners_in_foot_m, qp.contact_damping_1_s
    max_normal_force, torque_weight, infinity = qp.max_normal_force_n, qp.torque_weight, qp.infinity
    out_H, out_g, out_rows, out_upper, out_lower = out.H, out.g, out.rows, out.upper, out.lower
    out_basic, out_nonbasic, out_W, out_t = out.basic, out.nonbasic, out.W, out.t
    out_Js, out_rank = out.corner_jacobian, out.rank
    nv = M.shape[0]
    nu = nv - BASE_NV
    n_feet = foot_jacobians.shape[0]
    n_c = corners.shape[0]
    n_forces = n_feet * n_c
    nf = 3 * n_forces
    n = nv + nf
    m_eq = BASE_NV + 6 * n_feet
    # Corner Jacobians J_s and contact data.
    J_s = out_Js
    positions = np.empty((n_forces, 3))
    corner_jacobians(foot_jacobians, foot_rotations, foot_positions, corners, J_s, positions)
    # Bounds of x.
    x_lower = np.empty(n)
    x_upper = np.empty(n)
    for j in range(BASE_NV):
        x_lower[j], x_upper[j] = -infinity, infinity
    for i in range(nu):
        x_lower[BASE_NV + i], x_upper[BASE_NV + i] = qdd_lower[i], qdd_upper[i]
    for c in range(n_forces):
        col = nv + 3 * c
        x_lower[col], x_upper[col] = -infinity, infinity
        x_lower[col + 1], x_upper[col + 1] = -infinity, infinity
        x_lower[col + 2], x_upper[col + 2] = 0.0, max_normal_force
    free = np.empty(n, np.bool_)
    for j in range(n):
        free[j] = x_lower[j] <= -infinity and x_upper[j] >= infinity
    # [A | b]: stance contact rows first (they have no force columns, which keeps the
    # elimination sparse), then the floating-base rows of eq. (5).
    T = np.zeros((m_eq, n + 1))
    m_c = 6 * n_feet
    stance_rows(
        foot_jacobians.reshape((m_c, nv)),
        foot_drifts.reshape(m_c),
        v,
        contact_damping,
        T[:m_c, :n],
        T[:m_c, n],
    )
    floating_base_rows(M, h, J_s, T[m_c:, :n], T[m_c:, n])
    b_scale = 1.0
    for i in range(m_eq):
        b_scale = max(b_scale, abs(T[i, n]))
    # Gauss-Jordan elimination (see eliminate_equalities), the previous basis kept when valid.
    previous_rank = out_rank[0] if basis_valid else 0
    rank, is_basic, basic_all, pivot_row = _gauss_jordan(T, free, out_basic, previous_rank)
    nn = n - rank
    W = out_W[: rank * nn].reshape((rank, nn))
    t = out_t[:rank]
    basic = out_basic[:rank]
    nonbasic = out_nonbasic[:nn]
    residual, same_basis = _split_basis(
        T, rank, is_basic, basic_all, pivot_row, basic, nonbasic, W, t
    )
    same_basis = same_basis and basis_valid and out_rank[0] == rank
    out_rank[0] = rank
    position = np.empty(n, np.int64)  # index of column j among the basic or nonbasic ones
    for jj in range(nn):
        position[nonbasic[jj]] = jj
    for b in range(rank):
        position[basic[b]] = b
    # Cost factor rows: tasks (on qdd) and torques C_tau = [M_a, -J_a^T] (tau = C_tau x + h_a).
    k = cost_rows.shape[0]
    # G = [S; C_tau] split into its basic (G_B) and nonbasic (G_N) columns; G Z = G_N - G_B W
    # in one product. S: the weighted task rows (on qdd); C_tau = [M_a, -J_a^T], the torque
    # rows (tau = C_tau x + h_a, TorqueLimitConstraint).
    G_B = np.zeros((k + nu, rank))
    GZ = np.zeros((k + nu, nn))
    for i in range(k):
        s = cost_sqrt_weight[i]
        for b in range(rank):
            j = basic[b]
            if j < nv:
                G_B[i, b] = s * cost_rows[i, j]
        for jj in range(nn):
            j = nonbasic[jj]
            if j < nv:
                GZ[i, jj] = s * cost_rows[i, j]
    C_tau = np.empty((nu, n))
    h_a = np.empty(nu)
    torque_rows(M, h, J_s, C_tau, h_a)
    for i in range(nu):
        for b in range(rank):
            G_B[k + i, b] = C_tau[i, basic[b]]
        for jj in range(nn):
            GZ[k + i, jj] = C_tau[i, nonbasic[jj]]
    GZ -= G_B @ W
    S_B, C_B = G_B[:k], G_B[k:]
    CZ = GZ[k:]
    SZ = np.empty((k + nu, nn))
    SZ[:k] = GZ[:k]
    C_t = np.empty(nu)  # C_tau x0
    _matvec(C_B, t, C_t)
    offset = np.empty(k + nu)  # S x0 + s
    task_offset = np.empty(k)
    _matvec(S_B, t, task_offset)
    for i in range(k):
        offset[i] = task_offset[i] + cost_sqrt_weight[i] * cost_residual[i]
    s_tau = np.sqrt(torque_weight) if torque_weight > 0.0 else 0.0
    for i in range(nu):
        for jj in range(nn):
            SZ[k + i, jj] = s_tau * CZ[i, jj]
        offset[k + i] = s_tau * (C_t[i] + h_a[i])
    Hr = out_H[: nn * nn].reshape((nn, nn))
    Hr[:, :] = SZ.T @ SZ
    gr = out_g[:nn]
    _matvec_t(SZ, offset, gr)
    # Diagonal terms: Z'DZ = D_N + W' D_B W, Z'(D x0 + d) = d_N - W'(D_B t + d_B).
    DW = np.empty((rank, nn))
    v_B = np.empty(rank)
    for b in range(rank):
        j = basic[b]
        sd = np.sqrt(diagonal_weight[j])
        for jj in range(nn):
            DW[b, jj] = sd * W[b, jj]
        v_B[b] = diagonal_weight[j] * t[b] + diagonal_gradient[j]
    Hr += DW.T @ DW
    WtvB = np.empty(nn)
    _matvec_t(W, v_B, WtvB)
    gr -= WtvB
    for jj in range(nn):
        j = nonbasic[jj]
        Hr[jj, jj] += diagonal_weight[j]
        gr[jj] += diagonal_gradient[j]
    for i in range(nn):  # symmetric to rounding: make it exactly so
        for j in range(i):
            s = 0.5 * (Hr[i, j] + Hr[j, i])
            Hr[i, j] = s
            Hr[j, i] = s
    # Constraints of y: its own bounds, torque rows, friction rows, bounded basics.
    n_bounded_basic = 0
    for b in range(rank):
        if not free[basic[b]]:
            n_bounded_basic += 1
    p = nu + 4 * n_forces + n_bounded_basic
    rows = out_rows[: p * nn].reshape((p, nn))
    rows[:, :] = 0.0
    upper = out_upper[: nn + p]
    lower = out_lower[: nn + p]
    for jj in range(nn):
        upper[jj] = x_upper[nonbasic[jj]]
        lower[jj] = x_lower[nonbasic[jj]]
    for i in range(nu):
        for jj in range(nn):
            rows[i, jj] = CZ[i, jj]
        upper[nn + i] = tau_upper[i] - h_a[i] - C_t[i]
        lower[nn + i] = tau_lower[i] - h_a[i] - C_t[i]
    x0 = np.zeros(n)
    for b in range(rank):
        x0[basic[b]] = t[b]
    r = friction_reduced_rows(
        qp.friction_columns,
        qp.friction_coefficients,
        qp.friction_lower,
        qp.friction_upper,
        position,
        is_basic,
        W,
        x0,
        infinity,
        nu,
        rows,
        upper,
        lower,
    )
    _bounded_basic_rows(basic, free, W, t, x_lower, x_upper, r, rows, upper, lower)
    return nn, p, residual / b_scale, same_basis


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


@_jit
def expand_with_torques(
    y: np.ndarray,
    basic: np.ndarray,
    nonbasic: np.ndarray,
    W: np.ndarray,
    t: np.ndarray,
    M: np.ndarray,
    h: np.ndarray,
    corner_jacobian: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """``x`` from y (:func:`expand_solution`) and ``tau = M_a qdd + h_a - J_a^T F`` (eq. 5)."""
    x = expand_solution(y, basic, nonbasic, W, t)
    nv = M.shape[0]
    nf = corner_jacobian.shape[0]
    tau = np.empty(nv - BASE_NV)
    for i in range(nv - BASE_NV):
        s = h[BASE_NV + i]
        for j in range(nv):
            s += M[BASE_NV + i, j] * x[j]
        for j in range(nf):
            s -= corner_jacobian[j, BASE_NV + i] * x[nv + j]
        tau[i] = s
    return x, tau


@_jit
def tick_core(
    M: np.ndarray,
    h: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    k: int,
    basis_valid: bool,
    table: TickTable,
    active_guess: np.ndarray,
    active_sides: np.ndarray,
) -> tuple[int, int, float, bool, int, np.ndarray, np.ndarray]:
    """One control tick's reduced QP from its cost terms: :func:`reduced_tick_qp`, then
    :func:`active_set_solution`, then, when that settled it, the solution's x and torques.

    ``table`` is the :class:`TickTable` of the contact set (a StructRef from
    :func:`tick_table_struct`): its feet (the soles in contact),
    cost terms (the tasks', of which the first ``k`` stacked rows are this tick's;
    :mod:`armswing.wbc.tasks.compose`), constants and buffers. The torque bounds are the
    actuator model's (:class:`~armswing.robot.actuator.ActuatorModel`), the
    joint-acceleration bounds :func:`joint_acceleration_bounds`, with the held joints' fixed
    by :func:`joint_hold_bounds`.

    Returns:
        ``(nn, p, residual, same_basis, solved, x, tau)``: as :func:`reduced_tick_qp`
        (results in ``table.out``); :func:`active_set_solution`'s code, 2 or 1 when the
        solution, written to ``table.solution``, was found from the guessed active set
        (``active_guess``, ``active_sides``: the last tick's) or with no constraint active,
        0 when daqp is needed; for 2 and 1 the full x and the torques
        (:func:`expand_with_torques`), else two empty arrays.
    """
    feet, cost, qp, out = table.feet, table.cost, table.constants, table.out
    y_solution = table.solution
    nv = v.shape[0]
    nu = nv - BASE_NV
    tau_lower = np.empty((1, nu))
    tau_upper = np.empty((1, nu))
    speeds = np.empty((1, nu))
    speeds[0] = v[BASE_NV:]
    torque_bounds_kernel(
        qp.peak_torque_nm,
        qp.no_load_speed_rad_s,
        qp.torque_slope_span_rad_s,
        speeds,
        qp.braking_full_torque,
        tau_lower,
        tau_upper,
    )
    qdd_lower = np.empty(nu)
    qdd_upper = np.empty(nu)
    joint_acceleration_bounds(
        q[BASE_NQ:],
        v[BASE_NV:],
        qp.q_lower_rad,
        qp.q_upper_rad,
        qp.joint_limit_horizon_s,
        qp.max_acceleration_rad_s2,
        qdd_lower,
        qdd_upper,
    )
    joint_hold_bounds(
        q[BASE_NQ:],
        v[BASE_NV:],
        qp.held_joints,
        qp.hold_reference_rad,
        qp.hold_kp_1_s2,
        qp.hold_kd_1_s,
        qdd_lower,
        qdd_upper,
    )
    n_feet = feet.jacobians.shape[0]
    foot_rotations = np.empty((n_feet, 3, 3))
    foot_positions = np.empty((n_feet, 3))
    for i in range(n_feet):
        foot_rotations[i] = feet.placements[i, :3, :3]
        foot_positions[i] = feet.placements[i, :3, 3]
    bounds = Bounds(tau_lower[0], tau_upper[0], qdd_lower, qdd_upper)
    nn, p, residual, same_basis = reduced_tick_qp(
        M,
        h,
        v,
        feet.jacobians,
        foot_rotations,
        foot_positions,
        feet.drifts,
        cost,
        k,
        bounds,
        qp,
        out,
        basis_valid,
    )
    Hr = out.H[: nn * nn].reshape((nn, nn))
    rows = out.rows[: p * nn].reshape((p, nn))
    if not same_basis:
        active_guess = active_guess[:0]  # the guess refers to another basis's rows
    solved = active_set_solution(
        Hr,
        out.g[:nn],
        rows,
        out.upper[: nn + p],
        out.lower[: nn + p],
        qp.primal_tolerance,
        active_guess,
        active_sides,
        y_solution[:nn],
    )
    if solved == 0:
        return nn, p, residual, same_basis, solved, np.empty(0), np.empty(0)
    rank = out.rank[0]
    x, tau = expand_with_torques(
        y_solution[:nn],
        out.basic[:rank],
        out.nonbasic[:nn],
        out.W[: rank * nn].reshape((rank, nn)),
        out.t[:rank],
        M,
        h,
        out.corner_jacobian,
    )
    return nn, p, residual, same_basis, solved, x, tau
