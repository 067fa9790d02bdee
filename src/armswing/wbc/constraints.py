"""Constraints of the whole-body QP, apart from the tasks.

The QP variables are ``x = [qdd (nv), F (3 n_forces)]``: the torques are eliminated with the
actuated rows of eq. (5), ``tau = M_a qdd + h_a - J_a^T F`` (``_a``: the rows of the joints),
which leaves the underactuated (floating-base) rows as the dynamics equality. This is the
same problem as keeping tau as a variable (tau is an affine function of the other
variables), with 16 fewer variables and 16 fewer equalities.

Two kinds of constraint:

- the structure of the problem, written once here in compiled functions that both QPs
  call (the full one of :meth:`~armswing.wbc.qp.WholeBodyQp.build` and the
  equality-reduced one of the tick, :mod:`armswing.wbc.solvers.reduced_qp`):
  :func:`floating_base_rows` and :func:`torque_rows` (eq. 5), :func:`stance_rows`,
  :func:`joint_acceleration_bounds` and :func:`joint_hold_bounds` (bounds on qdd);
- rows on ``x`` given by a :class:`Constraint`: a small class naming its compiled
  ``kernel`` (the rows, their bounds), its dimension for a robot and contact set, and
  whether it is an equality or an inequality. The QP takes them as a table
  (:class:`armswing.wbc.constraint_table.ConstraintTable`, the way it takes the tasks) and
  both solvers read that table; the friction pyramid (:class:`FrictionConstraint`) is one.
  A new constraint is one module (docs/adding-a-constraint.md).

The classes give the same rows to Python, ``(A, b)`` for ``A x = b``, ``(C, l, u)`` for
``l <= C x <= u`` or bounds ``(lower, upper)`` on a block of ``x``, and the residuals of a
solution.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import ClassVar, Literal, NamedTuple

import numba
import numpy as np

from armswing.robot.actuator import ActuatorModel
from armswing.robot.info import BASE_NV
from armswing.robot.robot import Robot
from armswing.wbc.config import ContactConfig, JointHoldConfig, JointLimitConfig
from armswing.wbc.contacts import ContactGeometry, ContactSet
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


# ------------------------------------------------------------------ the constraint protocol
ConstraintKind = Literal["equality", "inequality"]

constraint_kernel = numba.njit(cache=True, nogil=True)
"""The decorator of a constraint kernel (compiled, cached on disk, reproducible: no fastmath)."""


class ConstraintKinematics(NamedTuple):
    """What a constraint kernel reads: the robot quantities of one tick, in world axes.

    Attributes:
        q: Configuration (nq,).
        v: Generalised velocity (nv,).
        mass_matrix: M (nv, nv) of eq. (5).
        nonlinear_effects: h (nv,) of eq. (5).
        foot_jacobians: (n_feet, 6, nv) of the soles in contact (rows [linear; angular]).
        foot_drifts: (n_feet, 6), their classical acceleration at qdd = 0.
        foot_placements: (n_feet, 4, 4), in world.
        corners_in_foot_m: (n_c, 3) the sole corners: the forces' columns of ``x`` are
            ``nv + 3 (n_c foot + corner) + axis`` (world axes).
    """

    q: np.ndarray
    v: np.ndarray
    mass_matrix: np.ndarray
    nonlinear_effects: np.ndarray
    foot_jacobians: np.ndarray
    foot_drifts: np.ndarray
    foot_placements: np.ndarray
    corners_in_foot_m: np.ndarray


class ConstraintRows(NamedTuple):
    """What a constraint kernel writes, on ``x = [qdd (nv), F (3 n_forces)]``.

    Attributes:
        rows: C (dim, nv + 3 n_forces), zero on entry: write the non-zero entries.
        lower: (dim,) ``l`` of ``l <= C x <= u``; for an equality, its ``b`` of ``C x = b``.
        upper: (dim,) ``u`` (:data:`INFINITY` for none); an equality's is set to ``b``.
    """

    rows: np.ndarray
    lower: np.ndarray
    upper: np.ndarray


ConstraintKernel = Callable[..., None]
"""``kernel(kin, p, out)``: the rows of a constraint (see :class:`Constraint`)."""

CONSTRAINT_KERNELS: list[ConstraintKernel] = []
"""Every constraint kernel, in the order the classes defining them were made (the QP's
table of constraints is composed of these; :mod:`armswing.wbc.constraint_table`)."""


class Constraint(ABC):
    """One constraint of the whole-body QP: rows on ``x = [qdd, F]`` written by a kernel.

    A subclass sets :attr:`name`, :attr:`kind` and its compiled ``kernel``, with the
    signature ``kernel(kin, p, out)``: from ``kin`` (:class:`ConstraintKinematics`) and its
    parameter row ``p`` (:attr:`parameters`) it writes its rows into ``out``
    (:class:`ConstraintRows`); and it gives its row count for a robot and contact set
    (:meth:`dim`). The class registers its kernel when it is made; the QP composes the
    registered kernels into one compiled call, as it does the tasks'.

    Attributes:
        name: Short name, the key of its residual (:meth:`WholeBodyQp.residuals`).
        kind: ``"equality"`` (``C x = b``) or ``"inequality"`` (``l <= C x <= u``).
        constant: Whether the rows depend on nothing of the tick (the friction pyramid):
            they are written once, when the QP's table is made, not every tick.
    """

    name: ClassVar[str] = "constraint"
    kind: ClassVar[ConstraintKind] = "inequality"
    constant: ClassVar[bool] = False
    kernel: ClassVar[ConstraintKernel]
    kernel_index: ClassVar[int]
    """Position of :attr:`kernel` in :data:`CONSTRAINT_KERNELS` (set when the class is made)."""

    def __init_subclass__(cls, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        if cls.kind not in ("equality", "inequality"):
            raise TypeError(
                f"{cls.__name__}.kind = {cls.kind!r}: a constraint is an 'equality' or an "
                "'inequality'"
            )
        if "kernel" in cls.__dict__:
            kernel = cls.__dict__["kernel"]
            kernel = kernel.__func__ if isinstance(kernel, staticmethod) else kernel
            cls.kernel = staticmethod(kernel)
            if kernel not in CONSTRAINT_KERNELS:
                CONSTRAINT_KERNELS.append(kernel)
            cls.kernel_index = CONSTRAINT_KERNELS.index(kernel)

    def __init__(self, parameters: np.ndarray) -> None:
        if not hasattr(type(self), "kernel"):
            raise TypeError(
                f"{type(self).__name__} names no kernel: set `kernel = <compiled function>` "
                "(see armswing.wbc.constraints.Constraint)"
            )
        self.parameters = np.ascontiguousarray(parameters, dtype=float)
        """The kernel's parameter row ``p`` (read when the QP's table is made: clear the
        QP's tables after changing it, :meth:`WholeBodyQp.clear_tables`)."""

    @abstractmethod
    def dim(self, robot: Robot, contacts: ContactSet) -> int:
        """The constraint's row count for this robot in this contact set (0: none)."""

    def rows(
        self, state: RobotState, contacts: ContactSet
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(C (dim, nv + 3 n_forces), lower (dim,), upper (dim,))``: the kernel at
        ``state`` (the Python API; the QP's table calls the same kernel)."""
        robot = state.robot
        kin = constraint_kinematics(state, contacts)
        n_forces = kin.foot_jacobians.shape[0] * kin.corners_in_foot_m.shape[0]
        d = self.dim(robot, contacts)
        out = ConstraintRows(np.zeros((d, robot.nv + 3 * n_forces)), np.zeros(d), np.zeros(d))
        type(self).kernel(kin, self.parameters, out)
        if self.kind == "equality":
            out.upper[:] = out.lower
        return out

    def violation_of(self, state: RobotState, contacts: ContactSet, x: np.ndarray) -> float:
        """The largest violation of the rows at ``x`` (0: satisfied): ``|C x - b|`` for an
        equality, the excess over ``[l, u]`` for an inequality."""
        C, lower, upper = self.rows(state, contacts)
        if C.shape[0] == 0:
            return 0.0
        value = C @ x
        return float(max(np.max(value - upper), np.max(lower - value), 0.0))


def constraint_kinematics(state: RobotState, contacts: ContactSet) -> ConstraintKinematics:
    """The :class:`ConstraintKinematics` of ``state`` with these feet in contact (new arrays)."""
    robot = state.robot
    feet = [robot.foot_frame_ids[k] for k, c in enumerate(contacts) if c]
    n, nv = len(feet), robot.nv
    kin = ConstraintKinematics(
        q=state.q,
        v=state.v,
        mass_matrix=state.mass_matrix,
        nonlinear_effects=state.nonlinear_effects,
        foot_jacobians=np.empty((n, 6, nv)),
        foot_drifts=np.empty((n, 6)),
        foot_placements=np.empty((n, 4, 4)),
        corners_in_foot_m=np.ascontiguousarray(robot.config.corners_in_foot_m, dtype=float),
    )
    state.fill_frames(feet, kin.foot_jacobians, kin.foot_drifts, kin.foot_placements)
    return kin


MU = 0
"""Index of the friction coefficient in :class:`FrictionConstraint`'s parameter row."""


@constraint_kernel
def friction_pyramid_rows(kin: ConstraintKinematics, p: np.ndarray, out: ConstraintRows) -> None:
    """The pyramid of eq. (10) per corner: ``s_x f_x + s_y f_y - mu f_z <= 0`` for the four
    signs ``(s_x, s_y)`` of :attr:`FrictionConstraint.SIGNS`, in that order."""
    nv = kin.v.shape[0]
    n_forces = kin.foot_jacobians.shape[0] * kin.corners_in_foot_m.shape[0]
    for i in range(n_forces):
        col = nv + 3 * i
        for j in range(4):
            r = 4 * i + j
            out.rows[r, col] = 1.0 if j < 2 else -1.0
            out.rows[r, col + 1] = 1.0 if j % 2 == 0 else -1.0
            out.rows[r, col + 2] = -p[MU]
            out.lower[r] = -INFINITY
            out.upper[r] = 0.0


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


class FrictionConstraint(Constraint):
    """Friction (eq. 10) and unilateral, bounded normal force per corner, inscribed in the cone.

    ``+-f_x +- f_y <= mu f_z`` (four rows; world axes: the ground is the plane z = const) and
    ``0 <= f_z <= f_max``. This pyramid is the largest one with four faces inside MuJoCo's
    elliptic cone ``|f_xy| <= mu f_z`` whose edges lie on the x and y axes: every force it
    admits also sticks in the simulator, and along x (the sagittal plane of the F-SLIP plan)
    it admits exactly eq. (10)'s ``|F_x| <= mu F_z`` (docs/paper-notes.md, "One contact model").
    The pyramid's rows are a :class:`Constraint` (:func:`friction_pyramid_rows`); the normal
    force's bounds are bounds on ``x`` (:meth:`bounds`).
    """

    name = "friction"
    kind = "inequality"
    constant = True
    kernel = friction_pyramid_rows

    SIGNS = ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0))
    """``(s_x, s_y)`` of the four rows ``s_x f_x + s_y f_y - mu f_z <= 0``, in row order."""

    def __init__(self, friction: float, config: ContactConfig) -> None:
        self.mu = friction * config.friction_scale
        super().__init__(np.array([self.mu]))
        self.max_normal_force_n = config.max_normal_force_n
        self._bounds: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def dim(self, robot: Robot, contacts: ContactSet) -> int:
        """Four rows per corner in contact."""
        return 4 * robot.config.corners_in_foot_m.shape[0] * sum(map(bool, contacts))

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

    def violation_of(self, state: RobotState, contacts: ContactSet, x: np.ndarray) -> float:
        """:meth:`violation` of the forces of ``x`` (the pyramid and the normal bounds)."""
        return self.violation(x[state.robot.nv :])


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
    same compiled function the tick calls (:func:`joint_hold_bounds`).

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
