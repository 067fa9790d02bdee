"""Constraints of the whole-body QP, apart from the tasks.

The QP variables are ``x = [qdd (nv), F (3 n_forces)]``: the torques are eliminated with the
actuated rows of eq. (5), ``tau = M_a qdd + h_a - J_a^T F`` (``_a``: the rows of the joints),
which leaves the underactuated (floating-base) rows as the dynamics equality. This is the
same problem as keeping tau as a variable (tau is an affine function of the other
variables), with 16 fewer variables and 16 fewer equalities.

Each constraint's rows are written once, here, in a compiled function that both QPs call:
the full one of :meth:`~armswing.wbc.qp.WholeBodyQp.build` and the equality-reduced one of
the tick (:mod:`armswing.wbc.solvers.reduced_qp`, which keeps only the linear algebra):
:func:`floating_base_rows` and :func:`torque_rows` (eq. 5), :func:`stance_rows`, the
friction pyramid (:meth:`FrictionConstraint.inequality`, reduced by
:func:`friction_reduced_rows`), :func:`joint_acceleration_bounds` and
:func:`joint_hold_bounds`. The classes give the same rows to Python, ``(A, b)`` for
``A x = b``, ``(C, l, u)`` for ``l <= C x <= u`` or bounds ``(lower, upper)`` on a block of
``x``, and the residuals of a solution.
"""

from __future__ import annotations

import numba
import numpy as np

from armswing.robot.actuator import ActuatorModel
from armswing.robot.info import BASE_NV
from armswing.robot.robot import Robot
from armswing.wbc.config import ContactConfig, JointHoldConfig, JointLimitConfig
from armswing.wbc.contacts import ContactGeometry
from armswing.wbc.state import RobotState

# error_model="numpy": the divisions do not test their divisor (the joint-limit horizon is
# validated positive by JointLimitConfig), as in the QP core that calls these rows.
_jit = numba.njit(cache=True, nogil=True, error_model="numpy")

INFINITY = 1e10
"""The bound used for "no bound" (finite: both solvers accept it)."""


@_jit
def floating_base_rows(
    M: np.ndarray, h: np.ndarray, corner_jacobian: np.ndarray, rows: np.ndarray, rhs: np.ndarray
) -> None:
    """The floating-base rows of eq. (5) on ``x = [qdd, F]``: ``M_u qdd - J_u^T F = -h_u``.

    Writes ``rows`` (BASE_NV, nv + nf) and ``rhs`` (BASE_NV,); ``corner_jacobian`` is J_s
    (nf, nv) of the corner forces.
    """
    nv = M.shape[0]
    for i in range(BASE_NV):
        for j in range(nv):
            rows[i, j] = M[i, j]
        for j in range(corner_jacobian.shape[0]):
            rows[i, nv + j] = -corner_jacobian[j, i]
        rhs[i] = -h[i]


@_jit
def torque_rows(
    M: np.ndarray, h: np.ndarray, corner_jacobian: np.ndarray, rows: np.ndarray, offset: np.ndarray
) -> None:
    """The actuated rows of eq. (5): ``tau = M_a qdd - J_a^T F + h_a``, as ``rows`` (nu, nv + nf)
    ``[M_a, -J_a^T]`` and ``offset`` (nu,) ``h_a``."""
    nv = M.shape[0]
    for i in range(nv - BASE_NV):
        for j in range(nv):
            rows[i, j] = M[BASE_NV + i, j]
        for j in range(corner_jacobian.shape[0]):
            rows[i, nv + j] = -corner_jacobian[j, BASE_NV + i]
        offset[i] = h[BASE_NV + i]


@_jit
def stance_rows(
    foot_jacobian: np.ndarray,
    foot_drift: np.ndarray,
    v: np.ndarray,
    damping_1_s: float,
    rows: np.ndarray,
    rhs: np.ndarray,
) -> None:
    """The stance rows of eq. (5), second line, on qdd: ``J_c qdd = -Jdot_c v - k J_c v``.

    ``foot_jacobian`` (m_c, nv) and ``foot_drift`` (m_c,) are the soles' in contact, stacked;
    writes the qdd columns of ``rows`` (m_c, ...) and ``rhs`` (m_c,).
    """
    nv = v.shape[0]
    for i in range(foot_jacobian.shape[0]):
        Jv = 0.0
        for j in range(nv):
            rows[i, j] = foot_jacobian[i, j]
            Jv += foot_jacobian[i, j] * v[j]
        rhs[i] = -foot_drift[i] - damping_1_s * Jv


@_jit
def friction_reduced_rows(
    columns: np.ndarray,
    coefficients: np.ndarray,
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
    """The friction pyramid's rows (:meth:`FrictionConstraint.inequality`, given by their
    non-zero ``columns`` and ``coefficients``, (m, k) each) in the reduced variables y of
    ``x = x0 + Z y``: ``l - C x0 <= C Z y <= u - C x0``, from row ``first`` on (``upper``,
    ``lower`` stacked as daqp reads them, the nn bounds of y first). Returns the next row.
    ``Z``'s row j is ``-W[position[j]]`` for a basic j, the unit row ``position[j]`` else.
    """
    nn = W.shape[1]
    r = first
    for i in range(columns.shape[0]):
        s = 0.0
        for c in range(columns.shape[1]):
            j = columns[i, c]
            a = coefficients[i, c]
            if is_basic[j]:
                b = position[j]
                for jj in range(nn):
                    rows[r, jj] -= a * W[b, jj]
            else:
                rows[r, position[j]] += a
            s += a * x0[j]
        upper[nn + r] = -(s - row_upper[i])
        lower[nn + r] = -infinity if row_lower[i] <= -infinity else row_lower[i] - s
        r += 1
    return r


@_jit
def joint_acceleration_bounds(
    q: np.ndarray,
    v: np.ndarray,
    q_lower: np.ndarray,
    q_upper: np.ndarray,
    horizon_s: float,
    max_acceleration: float,
    lower: np.ndarray,
    upper: np.ndarray,
) -> None:
    """``2 (q_lim - q - v h) / h^2`` capped to ``+-max_acceleration``, lower <= upper.

    See :class:`~armswing.wbc.constraints.JointLimitConstraint`; written into ``lower`` and
    ``upper`` (nu,).
    """
    hh = horizon_s * horizon_s
    for i in range(q.shape[0]):
        vh = v[i] * horizon_s
        hi = min(max(2.0 * (q_upper[i] - q[i] - vh) / hh, -max_acceleration), max_acceleration)
        lo = min(max(2.0 * (q_lower[i] - q[i] - vh) / hh, -max_acceleration), max_acceleration)
        lower[i] = min(lo, hi)
        upper[i] = hi


@_jit
def joint_hold_bounds(
    q: np.ndarray,
    v: np.ndarray,
    held: np.ndarray,
    reference: np.ndarray,
    kp: float,
    kd: float,
    lower: np.ndarray,
    upper: np.ndarray,
) -> None:
    """Fix the held joints' accelerations to ``K_P (q_0 - q) - K_D qd`` (both bounds equal).

    See :class:`~armswing.wbc.constraints.JointHoldConstraint`: the joints of ``held`` (nu,)
    get ``lower = upper`` = the hold law, an equality on their ``qdd`` that no task can move;
    the others keep ``lower`` and ``upper`` as they are.
    """
    for i in range(q.shape[0]):
        if held[i]:
            a = kp * (reference[i] - q[i]) - kd * v[i]
            lower[i] = a
            upper[i] = a


class DynamicsConstraint:
    """Floating-base rows of eq. (5): ``M_u qdd + h_u = J_u^T F`` (no actuation there)."""

    @staticmethod
    def residual(
        state: RobotState,
        contact: ContactGeometry,
        qdd: np.ndarray,
        forces: np.ndarray,
        torques_nm: np.ndarray,
    ) -> np.ndarray:
        """Full eq. (5) residual ``M qdd + h - S^T tau - J_s^T F``, (nv,)."""
        r = state.mass_matrix @ qdd + state.nonlinear_effects - contact.corner_jacobian.T @ forces
        r[BASE_NV:] -= torques_nm
        return r


class ContactConstraint:
    """Stance feet do not move: ``J_c qdd + Jdot_c v = -k J_c v`` (eq. 5, second line).

    ``k = ContactConfig.velocity_damping_1_s`` (0: the paper's condition exactly; > 0 also
    damps any residual foot velocity, a Baumgarte-type term).
    """

    def __init__(self, config: ContactConfig) -> None:
        self.config = config

    def equality(
        self, state: RobotState, contact: ContactGeometry
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(A, b)``, A (6 n_feet, nv + 3 n_forces)."""
        nv = state.robot.nv
        A = np.zeros((contact.foot_jacobian.shape[0], nv + 3 * contact.n_forces))
        b = np.empty(A.shape[0])
        stance_rows(
            contact.foot_jacobian,
            contact.foot_drift,
            state.v,
            self.config.velocity_damping_1_s,
            A,
            b,
        )
        return A, b

    def residual(self, state: RobotState, contact: ContactGeometry, qdd: np.ndarray) -> np.ndarray:
        A, b = self.equality(state, contact)
        return A[:, : state.robot.nv] @ qdd - b


class FrictionConstraint:
    """Friction (eq. 10) and unilateral, bounded normal force per corner, inscribed in the cone.

    ``+-f_x +- f_y <= mu f_z`` (four rows; world axes: the ground is the plane z = const) and
    ``0 <= f_z <= f_max``. This pyramid is the largest one with four faces inside MuJoCo's
    elliptic cone ``|f_xy| <= mu f_z`` whose edges lie on the x and y axes: every force it
    admits also sticks in the simulator, and along x (the sagittal plane of the F-SLIP plan)
    it admits exactly eq. (10)'s ``|F_x| <= mu F_z`` (docs/paper-notes.md, "One contact model").
    """

    SIGNS = ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))
    """``(s_x, s_y)`` of the four rows ``s_x f_x + s_y f_y - mu f_z <= 0``, in row order."""

    def __init__(self, friction: float, config: ContactConfig) -> None:
        self.mu = friction * config.friction_scale
        self.max_normal_force_n = config.max_normal_force_n
        self._bounds: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def inequality(self, nv: int, n_forces: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(C, l, u)``, C (4 n_forces, nv + 3 n_forces): ``s_x f_x + s_y f_y - mu f_z <= 0``."""
        C = np.zeros((4 * n_forces, nv + 3 * n_forces))
        for i in range(n_forces):
            col = nv + 3 * i
            for j, (sx, sy) in enumerate(self.SIGNS):
                C[4 * i + j, col] = sx
                C[4 * i + j, col + 1] = sy
                C[4 * i + j, col + 2] = -self.mu
        return C, np.full(4 * n_forces, -INFINITY), np.zeros(4 * n_forces)

    def sparse_rows(self, nv: int, n_forces: int) -> dict[str, np.ndarray]:
        """:meth:`inequality`'s rows by their non-zero entries, as the reduced QP reads them
        (:func:`friction_reduced_rows`): ``friction_columns``, ``friction_coefficients``
        (4 n_forces, 3) each, ``friction_lower``, ``friction_upper`` (4 n_forces,)."""
        C, lower, upper = self.inequality(nv, n_forces)
        width = 3
        columns = np.zeros((C.shape[0], width), dtype=np.int64)
        coefficients = np.zeros((C.shape[0], width))
        for i, row in enumerate(C):
            (nonzero,) = np.nonzero(row)
            columns[i, : nonzero.size] = nonzero
            coefficients[i, : nonzero.size] = row[nonzero]
        return {
            "friction_columns": columns,
            "friction_coefficients": coefficients,
            "friction_lower": lower,
            "friction_upper": upper,
        }

    def bounds(self, n_forces: int) -> tuple[np.ndarray, np.ndarray]:
        """Bounds on F (3 n_forces,): tangential free, normal in [0, f_max]."""
        cached = self._bounds.get(n_forces)
        if cached is not None:
            return cached
        lower = np.full((n_forces, 3), -INFINITY)
        upper = np.full((n_forces, 3), INFINITY)
        lower[:, 2] = 0.0
        upper[:, 2] = self.max_normal_force_n
        self._bounds[n_forces] = (lower.ravel(), upper.ravel())
        return self._bounds[n_forces]

    def violation(self, forces: np.ndarray) -> float:
        """Largest violation of ``|f_x| + |f_y| <= mu f_z`` and the normal bounds [N] (0: none)."""
        f = forces.reshape(-1, 3)
        if f.size == 0:
            return 0.0
        tangential = np.abs(f[:, :2]).sum(axis=1) - self.mu * f[:, 2]
        return float(
            max(tangential.max(), (-f[:, 2]).max(), (f[:, 2] - self.max_normal_force_n).max(), 0.0)
        )


class TorqueLimitConstraint:
    """Actuator torque bounds at the current joint speeds on ``tau = M_a qdd + h_a - J_a^T F``."""

    def __init__(self, actuators: ActuatorModel) -> None:
        self.actuators = actuators

    def bounds_nm(self, state: RobotState) -> tuple[np.ndarray, np.ndarray]:
        """Torque bounds [N m] at the state's joint speeds, each (nu,)."""
        return self.actuators.torque_bounds_nm(state.joint_velocities_rad_s)


class JointLimitConstraint:
    """Joint position limits as acceleration bounds over a horizon h.

    ``2 (q_min - q - v h) / h^2 <= qdd <= 2 (q_max - q - v h) / h^2``, capped to
    ``+-max_acceleration`` and made consistent (lower <= upper) so that the QP stays feasible
    when a joint is already past a limit.
    """

    def __init__(self, robot: Robot, config: JointLimitConfig) -> None:
        self.lower_rad = robot.position_lower_rad
        self.upper_rad = robot.position_upper_rad
        self.config = config

    def bounds(self, state: RobotState) -> tuple[np.ndarray, np.ndarray]:
        """Bounds on the joint accelerations [rad/s^2], each (nu,)."""
        lower = np.empty_like(self.lower_rad)
        upper = np.empty_like(self.upper_rad)
        joint_acceleration_bounds(
            state.joint_positions_rad,
            state.joint_velocities_rad_s,
            self.lower_rad,
            self.upper_rad,
            self.config.horizon_s,
            self.config.max_acceleration_rad_s2,
            lower,
            upper,
        )
        return lower, upper


class JointHoldConstraint:
    """Held joints: their acceleration is fixed by a stiff hold law (NAS: the arms do not swing).

    ``qdd_j = K_P (q0_j - q_j) - K_D qd_j`` for every held joint j, as an equality of the QP
    (its lower and upper bounds on ``qdd_j`` are equal), so no task can use these joints and
    they stay at their posture ``q0`` up to impacts; their torque still follows from eq. (5).
    Written into the joint-acceleration bounds after :class:`JointLimitConstraint`, by the
    same compiled function the tick calls (:func:`armswing.wbc.solvers.reduced_qp.joint_hold_bounds`).

    Args:
        held_mask: (nu,) boolean mask of the held joints (may be all False: nothing held).
        config: Hold gains.
    """

    def __init__(self, held_mask: np.ndarray, config: JointHoldConfig) -> None:
        self.held_mask = np.ascontiguousarray(held_mask, dtype=bool)
        self.reference_rad = np.zeros(self.held_mask.shape[0])
        self.config = config

    @property
    def active(self) -> bool:
        """Whether any joint is held."""
        return bool(self.held_mask.any())

    def set_reference(self, joint_positions_rad: np.ndarray) -> None:
        """The posture q0 [rad] (nu,) the held joints are held at (written in place)."""
        self.reference_rad[:] = joint_positions_rad

    def hold_acceleration_rad_s2(self, state: RobotState) -> np.ndarray:
        """The hold law's accelerations of the held joints [rad/s^2], (n_held,)."""
        q, v = state.joint_positions_rad, state.joint_velocities_rad_s
        m = self.held_mask
        return self.config.kp_1_s2 * (self.reference_rad[m] - q[m]) - self.config.kd_1_s * v[m]

    def apply(self, state: RobotState, lower: np.ndarray, upper: np.ndarray) -> None:
        """Set ``lower = upper`` = the hold law for the held joints (in place, (nu,) each)."""
        joint_hold_bounds(
            state.joint_positions_rad,
            state.joint_velocities_rad_s,
            self.held_mask,
            self.reference_rad,
            self.config.kp_1_s2,
            self.config.kd_1_s,
            lower,
            upper,
        )
