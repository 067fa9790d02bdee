"""The compiled core of the whole-body QP: its rows, equality elimination, active-set check.

The tasks' cost terms come in from :mod:`armswing.wbc.tasks.compose` (each task's math
lives in its own module), the rows of the table of constraints from
:mod:`armswing.wbc.constraint_table` (each constraint's in its own module: the friction
pyramid, any other); here is only the linear algebra of the QP around them: the
structural rows (eq. 5's floating-base and torque rows, the stance contact, the bounds),
the table's rows taken in, the elimination of the equalities by variable reduction, the KKT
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
    joint_acceleration_bounds,
    joint_hold_bounds,
    stance_rows,
    torque_rows,
)
from armswing.wbc.contacts import corner_jacobians
from armswing.wbc.solvers.reduced.active_set import (
    DUAL_TOLERANCE,
    active_set_solution,
)
from armswing.wbc.solvers.reduced.assembly import (
    Bounds,
    ConstraintBuffers,
    CostTerms,
    FootFrames,
    QpConstants,
    assemble_qp,
)
from armswing.wbc.solvers.reduced.elimination import (
    NEAR_RANK_TOLERANCE,
    PIVOT_THRESHOLD,
    RANK_TOLERANCE,
    _bounded_basic_rows,
    _gauss_jordan,
    _matvec,
    _matvec_t,
    _reduced_rows,
    _split_basis,
    eliminate_equalities,
    expand_solution,
)

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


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


def reduced_buffers(
    nv: int, n_feet: int, n_corners: int, n_equalities: int = 0, n_inequalities: int = 0
) -> ReducedBuffers:
    """Output buffers of :func:`reduced_tick_qp` for a contact set (the largest sizes), with
    the rows of a table of constraints: ``n_equalities`` and ``n_inequalities``."""
    nf = 3 * n_feet * n_corners
    n = nv + nf
    m_eq = BASE_NV + 6 * n_feet + n_equalities
    p_max = (nv - BASE_NV) + n_inequalities + m_eq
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
    constraints: ConstraintBuffers
    """The rows of the QP's table of constraints (:mod:`armswing.wbc.constraint_table`)."""


FootFramesStruct = struct_mirror(FootFrames, globals())
CostTermsStruct = struct_mirror(CostTerms, globals())
QpConstantsStruct = struct_mirror(QpConstants, globals())
ReducedBuffersStruct = struct_mirror(ReducedBuffers, globals())
ConstraintBuffersStruct = struct_mirror(ConstraintBuffers, globals())
TickTableStruct = struct_mirror(TickTable, globals())


# The mirrors' cached makers (see armswing.numba_struct): one call builds a table's nested
# StructRefs from the plain tuples of their fields.
@_jit
def make_cost_terms(*fields):
    return CostTermsStruct(*fields)


@_jit
def _make_tick_table(feet, cost, constants, out, solution, constraints):
    return TickTableStruct(
        FootFramesStruct(*feet),
        cost,
        QpConstantsStruct(*constants),
        ReducedBuffersStruct(*out),
        solution,
        ConstraintBuffersStruct(*constraints),
    )


def tick_table_struct(
    feet: FootFrames,
    cost: CostTerms | object,
    constants: QpConstants,
    out: ReducedBuffers,
    solution: np.ndarray,
    constraints: ConstraintBuffers,
) -> object:
    """The :class:`TickTable` StructRef of these structures (their arrays shared, not
    copied); ``cost`` may already be a StructRef (:func:`make_cost_terms`), shared with the
    tasks' table."""
    if isinstance(cost, CostTerms):
        cost = make_cost_terms(*cost)
    return _make_tick_table(
        tuple(feet), cost, tuple(constants), tuple(out), solution, tuple(constraints)
    )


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
    constraints: ConstraintBuffers,
) -> tuple[int, int, float, bool]:
    """The equality-reduced QP of one tick, built straight from the robot quantities.

    The same problem as :func:`assemble_qp` followed by :func:`eliminate_equalities` (the
    full QP of :meth:`~armswing.wbc.qp.WholeBodyQp.build`), without forming the full
    Hessian: with the cost ``0.5 |S x + s|^2 + 0.5 x'Dx + d'x`` (S: the weighted task rows
    and torque rows, D: the diagonal terms), ``Hr = (SZ)'(SZ) + Z'DZ`` and
    ``gr = (SZ)'(S x0 + s) + Z'(D x0 + d)``, where ``x = x0 + Z y`` spans the equalities'
    solutions. The table's equalities (``constraints``) join the stance and floating-base
    rows before the elimination; its inequalities (the friction pyramid first) and the
    bounds are applied row by row, on their non-zero entries.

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
    m_te, m_ti = constraints.counts[0], constraints.counts[1]
    m_eq = BASE_NV + 6 * n_feet + m_te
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
    # elimination sparse), then the floating-base rows of eq. (5), then the table's.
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
    m_s = m_c + BASE_NV
    floating_base_rows(M, h, J_s, T[m_c:m_s, :n], T[m_c:m_s, n])
    for i in range(m_te):
        for j in range(n):
            T[m_s + i, j] = constraints.rows[i, j]
        T[m_s + i, n] = constraints.lower[i]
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
    # Constraints of y: its own bounds, torque rows, the table's inequalities, bounded basics.
    n_bounded_basic = 0
    for b in range(rank):
        if not free[basic[b]]:
            n_bounded_basic += 1
    p = nu + m_ti + n_bounded_basic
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
    r = _reduced_rows(
        constraints.rows[m_te : m_te + m_ti],
        constraints.lower[m_te : m_te + m_ti],
        constraints.upper[m_te : m_te + m_ti],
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
    x: np.ndarray,
    tau: np.ndarray,
) -> tuple[int, int, float, bool, int]:
    """One control tick's reduced QP from its cost terms: :func:`reduced_tick_qp`, then
    :func:`active_set_solution`, then, when that settled it, the solution's x (n,) and
    torques (nu,) into ``x`` and ``tau`` (the caller's: two arrays returned to Python would
    cost more than their allocation there).

    ``table`` is the :class:`TickTable` of the contact set (a StructRef from
    :func:`tick_table_struct`): its feet (the soles in contact),
    cost terms (the tasks', of which the first ``k`` stacked rows are this tick's;
    :mod:`armswing.wbc.tasks.compose`), constants and buffers. The torque bounds are the
    actuator model's (:class:`~armswing.robot.actuator.ActuatorModel`), the
    joint-acceleration bounds :func:`joint_acceleration_bounds`, with the held joints' fixed
    by :func:`joint_hold_bounds`.

    Returns:
        ``(nn, p, residual, same_basis, solved)``: as :func:`reduced_tick_qp` (results in
        ``table.out``); :func:`active_set_solution`'s code, 2 or 1 when the solution,
        written to ``table.solution``, was found from the guessed active set
        (``active_guess``, ``active_sides``: the last tick's) or with no constraint active,
        0 when daqp is needed; for 2 and 1 the full x and the torques
        (:func:`expand_with_torques`) are in ``x`` and ``tau``, else those are untouched.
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
        table.constraints,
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
        return nn, p, residual, same_basis, solved
    rank = out.rank[0]
    x_full, tau_full = expand_with_torques(
        y_solution[:nn],
        out.basic[:rank],
        out.nonbasic[:nn],
        out.W[: rank * nn].reshape((rank, nn)),
        out.t[:rank],
        M,
        h,
        out.corner_jacobian,
    )
    x[:] = x_full
    tau[:] = tau_full
    return nn, p, residual, same_basis, solved


__all__ = [
    "DUAL_TOLERANCE",
    "NEAR_RANK_TOLERANCE",
    "PIVOT_THRESHOLD",
    "RANK_TOLERANCE",
    "Bounds",
    "ConstraintBuffers",
    "CostTerms",
    "FootFrames",
    "QpConstants",
    "ReducedBuffers",
    "TickTable",
    "active_set_solution",
    "assemble_qp",
    "eliminate_equalities",
    "expand_solution",
    "expand_with_torques",
    "make_cost_terms",
    "reduced_buffers",
    "reduced_tick_qp",
    "tick_core",
    "tick_table_struct",
]
