"""The whole-body QP's structures (the tasks' cost terms, the soles, the bounds, the
constants, the table of constraints' rows) and its assembly: the Hessian and gradient of
the cost, the constraint rows (eq. 5's floating-base and torque rows, the stance contact,
the table's rows: the friction pyramid and any other :class:`~armswing.wbc.constraints.
Constraint`), in one compiled call (numba, as :mod:`armswing.wbc.solvers.reduced_qp`)."""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from armswing.robot.info import BASE_NV  # module-global ints: numba freezes them
from armswing.wbc.constraints import (
    floating_base_rows,
    stance_rows,
    torque_rows,
)

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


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


class ConstraintBuffers(NamedTuple):
    """The rows of a table of constraints (:mod:`armswing.wbc.constraint_table`) on
    ``x = [qdd, F]``, as the QP reads them: the equalities first, then the inequalities.

    Attributes:
        rows: (m, n) dense rows.
        lower: (m,) ``b`` of an equality, ``l`` of an inequality.
        upper: (m,) ``b`` of an equality, ``u`` of an inequality.
        counts: (2,) the equalities' and the inequalities' row counts.
    """

    rows: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    counts: np.ndarray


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
    constraints: ConstraintBuffers,
    H: np.ndarray,
    g: np.ndarray,
    rows: np.ndarray,
    upper: np.ndarray,
    lower: np.ndarray,
) -> None:
    """Fill the QP of :class:`~armswing.wbc.qp.WholeBodyQp` (see its ``build``) in place.

    ``x = [qdd (nv), F (nf)]``. Rows ``[dynamics (6); contact (m_c); the table's
    equalities (m_te); torque (nu); the table's inequalities (m_ti)]``; ``upper``/``lower``
    are ``[x bounds (n); b (6 + m_c + m_te); torque bounds (nu); the table's bounds]``.
    The rows are the constraints' own (:mod:`armswing.wbc.constraints`).

    Args:
        M, h, v: Mass matrix (nv, nv), nonlinear effects (nv,) of eq. (5), velocity (nv,).
        corner_jacobian: J_s (nf, nv).
        foot_jacobian, foot_drift: J_c (m_c, nv) and ``Jdot_c v`` (m_c,) of the feet in
            contact; contact_damping_1_s: k of ``J_c qdd = -Jdot_c v - k J_c v``.
        cost: The tasks' cost terms, of which the first ``k`` stacked rows are this tick's.
        torque_weight: Weight of ``|tau|^2`` (tau = torque rows x + h_a).
        bounds: Actuator torque and joint acceleration bounds.
        constraints: The rows of the QP's table of constraints, this tick's.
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
    m_te, m_ti = constraints.counts[0], constraints.counts[1]
    m_eq = BASE_NV + m_c + m_te
    rhs = np.empty(m_eq)
    floating_base_rows(M, h, corner_jacobian, rows[:BASE_NV], rhs[:BASE_NV])
    stance_rows(
        foot_jacobian,
        foot_drift,
        v,
        contact_damping_1_s,
        rows[BASE_NV : BASE_NV + m_c],
        rhs[BASE_NV : BASE_NV + m_c],
    )
    for i in range(m_te):
        r = BASE_NV + m_c + i
        for j in range(n):
            rows[r, j] = constraints.rows[i, j]
        rhs[r] = constraints.lower[i]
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
    for i in range(m_ti):
        r = m_eq + nu + i
        for j in range(n):
            rows[r, j] = constraints.rows[m_te + i, j]
        upper[n + r] = constraints.upper[m_te + i]
        lower[n + r] = constraints.lower[m_te + i]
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
