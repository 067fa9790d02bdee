"""The whole-body QP of paper sec. IV: build it from tasks and constraints, then solve it.

Variables ``x = [qdd (nv), F (3 n_forces)]`` (corner forces of the feet in contact, world
axes); the torques follow from the actuated rows of eq. (5) (see
:mod:`armswing.wbc.constraints`). Cost: the tasks' weighted least squares (eqs. 22-23,
30-31, 35-36) plus small regularisations of qdd, F and tau. Building is separate from
solving, so tests can inspect :class:`QpProblem` and check a :class:`WbcSolution`'s residuals.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from armswing.robot.actuator import ActuatorModel
from armswing.robot.robot import Robot
from armswing.wbc.config import WbcConfig
from armswing.wbc.constraints import (
    BASE_DOF,
    INFINITY,
    ContactConstraint,
    DynamicsConstraint,
    FrictionConstraint,
    JointLimitConstraint,
    TorqueLimitConstraint,
)
from armswing.wbc.contacts import ContactGeometry, ContactSet
from armswing.wbc.solvers import QpSolver, SolverResult, make_solver
from armswing.wbc.state import RobotState
from armswing.wbc.tasks.base import Task
from armswing.wbc.tasks.posture import JointTask


@dataclass
class QpProblem:
    """One tick's QP: ``min 0.5 x'Hx + g'x``, ``A x = b``, ``l <= C x <= u``, box on x.

    ``stacked`` holds the same constraints in the layout daqp reads (``rows = [A; C]``,
    ``upper = [x_upper; b; upper]``, ``lower = [x_lower; b; lower]``); ``A``, ``b``, ``C``,
    ``lower``, ``upper``, ``x_lower`` and ``x_upper`` are views into it, so the solver copies
    nothing.
    """

    state: RobotState
    contact: ContactGeometry
    contacts: ContactSet
    H: np.ndarray
    g: np.ndarray
    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    x_lower: np.ndarray
    x_upper: np.ndarray
    stacked: tuple[np.ndarray, np.ndarray, np.ndarray] | None = field(default=None, repr=False)

    @property
    def n_variables(self) -> int:
        return int(self.H.shape[0])


class _QpWorkspace:
    """Preallocated arrays of the QP of one contact set, filled in place every tick.

    Layout (``n = nv + 3 n_forces``, ``m_eq = 6 + 6 n_feet``, ``m_in = nu + 4 n_forces``):
    ``rows = [dynamics (6); contact (6 n_feet); torque (nu); friction (4 n_forces)]``, (m, n);
    ``upper = [x_upper (n); b (m_eq); u (m_in)]`` and ``lower = [x_lower; b; l]``. The constant
    parts (friction rows and bounds, the free base and tangential-force bounds, the zero
    force columns of the contact rows) are written once here.
    """

    def __init__(self, qp: WholeBodyQp, n_forces: int, n_feet: int) -> None:
        nv, nu = qp.robot.nv, qp.robot.nu
        n = nv + 3 * n_forces
        self.n, self.nv, self.nu = n, nv, nu
        self.m_eq = BASE_DOF + 6 * n_feet
        m = self.m_eq + nu + 4 * n_forces
        self.H = np.zeros((n, n))
        self.g = np.zeros(n)
        self.rows = np.zeros((m, n))
        self.upper = np.zeros(n + m)
        self.lower = np.zeros(n + m)
        self.hessian_diagonal = self.H.reshape(-1)[:: n + 1]  # view on diag(H)
        # Constant parts.
        C_fr, l_fr, u_fr = qp.friction.inequality(nv, n_forces)
        self.rows[self.m_eq + nu :] = C_fr
        self.lower[n + self.m_eq + nu :] = l_fr
        self.upper[n + self.m_eq + nu :] = u_fr
        self.lower[:BASE_DOF], self.upper[:BASE_DOF] = -INFINITY, INFINITY
        self.lower[nv:n], self.upper[nv:n] = qp.friction.bounds(n_forces)
        # Views.
        t0, t1 = self.m_eq, self.m_eq + nu  # torque rows
        self.dynamics_rows = self.rows[:BASE_DOF]
        self.contact_rows = self.rows[BASE_DOF : self.m_eq, :nv]
        self.torque_rows = self.rows[t0:t1]
        self.x_lower, self.x_upper = self.lower[:n], self.upper[:n]
        self.b_lower, self.b_upper = self.lower[n : n + self.m_eq], self.upper[n : n + self.m_eq]
        self.torque_lower, self.torque_upper = (
            self.lower[n + t0 : n + t1],
            self.upper[n + t0 : n + t1],
        )
        # Stacked least-squares rows of the cost, by number of task rows.
        self._cost: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def cost_rows(self, n_rows: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(J, r, sqrt_w)`` buffers for ``n_rows`` stacked cost rows, J (n_rows, n) zeroed."""
        cached = self._cost.get(n_rows)
        if cached is None:
            cached = (np.zeros((n_rows, self.n)), np.zeros(n_rows), np.zeros(n_rows))
            self._cost[n_rows] = cached
        return cached


@dataclass
class WbcSolution:
    """Result of one tick of the controller.

    Attributes:
        qdd: Generalised acceleration (nv,).
        forces_in_world_n: Corner forces of the feet in contact (n_forces, 3), world axes.
        torques_nm: Joint torques (nu,), eq. (5).
        contacts: The contact set the QP used.
        status: ``"optimal"`` or the fallback taken (``"fallback_cold_start"``,
            ``"fallback_hold"``).
        solver_status: The solver's last message.
        iterations: Solver iterations.
    """

    qdd: np.ndarray
    forces_in_world_n: np.ndarray
    torques_nm: np.ndarray
    contacts: ContactSet
    status: str
    solver_status: str = ""
    iterations: int = 0
    residuals: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "optimal"


def _split_tasks(tasks: Sequence[Task]) -> tuple[list[Task], list[JointTask], list[Task]]:
    """Tasks by how their cost is added: stacked rows, diagonal (joint tasks), their own.

    Tasks that keep :meth:`Task.add_cost` (or :meth:`JointTask.add_cost`) and have weight 0
    add nothing, as in ``add_cost``; a task that overrides ``add_cost`` is always called.
    """
    stacked: list[Task] = []
    joints: list[JointTask] = []
    custom: list[Task] = []
    for task in tasks:
        add_cost = type(task).add_cost
        if add_cost is Task.add_cost:
            if task.gains.weight != 0.0:
                stacked.append(task)
        elif add_cost is JointTask.add_cost and isinstance(task, JointTask):
            if task.gains.weight != 0.0:
                joints.append(task)
        else:
            custom.append(task)
    return stacked, joints, custom


class WholeBodyQp:
    """Assembles and solves the QP for a list of tasks and a contact set.

    Args:
        robot: The robot.
        config: Weights, gains and constraint options.
        solver: ``"daqp"`` (default: the faster accurate one on this problem, see
            docs/paper-notes.md) or ``"proxsuite"``.
        actuators: The actuator model (default: from ``robot.limits``).
    """

    def __init__(
        self,
        robot: Robot,
        config: WbcConfig | None = None,
        solver: str = "daqp",
        actuators: ActuatorModel | None = None,
    ) -> None:
        self.robot = robot
        self.config = config or WbcConfig()
        self.solver_name = solver
        make_solver(solver)  # validate the name now
        self.actuators = actuators or ActuatorModel(robot.limits)
        self.dynamics = DynamicsConstraint()
        self.contact_constraint = ContactConstraint(self.config.contact)
        self.friction = FrictionConstraint(robot.config.friction, self.config.contact)
        self.torque_limits = TorqueLimitConstraint(self.actuators)
        self.joint_limits = JointLimitConstraint(robot, self.config.joint_limits)
        self._solvers: dict[ContactSet, QpSolver] = {}
        self._workspaces: dict[ContactSet, _QpWorkspace] = {}

    def solver_for(self, contacts: ContactSet) -> QpSolver:
        """The solver instance (and its warm start) kept for this contact set."""
        solver = self._solvers.get(contacts)
        if solver is None:
            solver = make_solver(self.solver_name)
            self._solvers[contacts] = solver
        return solver

    def _workspace(self, contacts: ContactSet, contact: ContactGeometry) -> _QpWorkspace:
        ws = self._workspaces.get(contacts)
        if ws is None:
            ws = _QpWorkspace(self, contact.n_forces, len(contact.feet))
            self._workspaces[contacts] = ws
        return ws

    def build(
        self,
        state: RobotState,
        tasks: Sequence[Task],
        contacts: ContactSet,
        in_place: bool = False,
    ) -> QpProblem:
        """The QP of this tick.

        Args:
            state: The robot state of this tick.
            tasks: The tasks whose weighted costs are summed.
            contacts: Feet in contact.
            in_place: If True the problem's arrays are views into buffers kept per contact
                set and overwritten by the next in-place build of that set (what the
                controllers do every tick: no allocation); else they are the problem's own.

        The cost is assembled with one product: the tasks' rows ``sqrt(w) J`` (and the torque
        regularisation's rows ``sqrt(w_tau) [M_a, -J_a^T]``) are stacked into ``J_all`` and
        ``H = J_all^T J_all``, ``g = J_all^T r_all`` (``r = Jdot v - a_c`` for a task, ``h_a``
        for the torques); joint tasks (a selection Jacobian) add to the diagonal directly.
        """
        contacts = tuple(contacts)
        nv, nu = self.robot.nv, self.robot.nu
        cfg = self.config
        contact = ContactGeometry(self.robot, state, contacts)
        ws = self._workspace(contacts, contact)
        n, m_eq = ws.n, ws.m_eq
        M = state.mass_matrix
        h = state.nonlinear_effects
        h_a = h[BASE_DOF:]
        J_s = contact.corner_jacobian  # (3 n_forces, nv)
        # Equalities: floating-base dynamics (eq. 5, first line), then stance contact (second);
        # see DynamicsConstraint and ContactConstraint.
        ws.dynamics_rows[:, :nv] = M[:BASE_DOF]
        np.negative(J_s[:, :BASE_DOF].T, out=ws.dynamics_rows[:, nv:])
        np.negative(h[:BASE_DOF], out=ws.b_upper[:BASE_DOF])
        ws.contact_rows[...] = contact.foot_jacobian
        b_contact = ws.b_upper[BASE_DOF:]
        np.negative(contact.foot_drift, out=b_contact)
        damping = self.contact_constraint.config.velocity_damping_1_s
        if damping != 0.0:
            b_contact -= damping * contact.foot_velocity
        ws.b_lower[...] = ws.b_upper
        # Inequalities: torque limits on tau = M_a qdd + h_a - J_a^T F (TorqueLimitConstraint),
        # then the friction pyramid (constant, in the workspace).
        ws.torque_rows[:, :nv] = M[BASE_DOF:]
        np.negative(J_s[:, BASE_DOF:].T, out=ws.torque_rows[:, nv:])
        tau_lower, tau_upper = self.torque_limits.bounds_nm(state)
        np.subtract(tau_lower, h_a, out=ws.torque_lower)
        np.subtract(tau_upper, h_a, out=ws.torque_upper)
        ws.x_lower[BASE_DOF:nv], ws.x_upper[BASE_DOF:nv] = self.joint_limits.bounds(state)
        # Cost.
        stacked, joints, custom = _split_tasks(tasks)
        jacobians = [task.jacobian(state) for task in stacked]
        n_task_rows = sum(J.shape[0] for J in jacobians)
        w_tau = cfg.torque_regularisation
        n_rows = n_task_rows + (nu if w_tau > 0.0 else 0)
        J_all, r_all, sqrt_w = ws.cost_rows(n_rows)
        row = 0
        for task, J in zip(stacked, jacobians, strict=True):
            d = J.shape[0]
            J_all[row : row + d, :nv] = J
            np.subtract(
                task.drift(state), task.commanded_acceleration(state), out=r_all[row : row + d]
            )
            sqrt_w[row : row + d] = np.sqrt(task.gains.weight)
            row += d
        if w_tau > 0.0:
            J_all[row:] = ws.torque_rows
            r_all[row:] = h_a
            sqrt_w[row:] = np.sqrt(w_tau)
        J_all *= sqrt_w[:, None]
        r_all *= sqrt_w
        H, g = ws.H, ws.g
        np.matmul(J_all.T, J_all, out=H)
        np.matmul(J_all.T, r_all, out=g)
        diagonal = ws.hessian_diagonal
        diagonal[:nv] += cfg.acceleration_regularisation
        diagonal[nv:] += cfg.force_regularisation
        for joint_task in joints:
            w = joint_task.gains.weight
            idx = joint_task.velocity_indices
            diagonal[idx] += w
            g[idx] -= w * joint_task.commanded_acceleration(state)
        for task in custom:
            task.add_cost(state, H[:nv, :nv], g[:nv])
        rows, upper, lower = ws.rows, ws.upper, ws.lower
        if not in_place:
            H, g, rows, upper, lower = H.copy(), g.copy(), rows.copy(), upper.copy(), lower.copy()
        return QpProblem(
            state=state,
            contact=contact,
            contacts=contacts,
            H=H,
            g=g,
            A=rows[:m_eq],
            b=upper[n : n + m_eq],
            C=rows[m_eq:],
            lower=lower[n + m_eq :],
            upper=upper[n + m_eq :],
            x_lower=lower[:n],
            x_upper=upper[:n],
            stacked=(rows, upper, lower),
        )

    def solve(
        self, problem: QpProblem, cold: bool = False
    ) -> tuple[SolverResult, WbcSolution | None]:
        """Solve ``problem``; the solution is None when the solver failed."""
        solver = self.solver_for(problem.contacts)
        if cold:
            solver.reset()
        p = problem
        result = solver.solve(
            p.H, p.g, p.A, p.b, p.C, p.lower, p.upper, p.x_lower, p.x_upper, stacked=p.stacked
        )
        if result.x is None:
            return result, None
        return result, self.solution_from_x(problem, result.x, result)

    def solution_from_x(
        self, problem: QpProblem, x: np.ndarray, result: SolverResult | None = None
    ) -> WbcSolution:
        """Split ``x`` into qdd and forces and recover the torques (eq. 5).

        ``tau = M_a qdd + h_a - J_a^T F``: the torque rows of ``problem.C`` are
        ``[M_a, -J_a^T]`` (see :meth:`build`), so ``tau = C_tau x + h_a``.
        """
        nv, nu = self.robot.nv, self.robot.nu
        qdd = x[:nv].copy()
        forces = x[nv:].copy()
        torques = problem.C[:nu] @ x
        torques += problem.state.nonlinear_effects[BASE_DOF:]
        return WbcSolution(
            qdd=qdd,
            forces_in_world_n=forces.reshape(-1, 3),
            torques_nm=torques,
            contacts=problem.contacts,
            status="optimal",
            solver_status=result.status if result else "",
            iterations=result.iterations if result else 0,
        )

    def residuals(self, problem: QpProblem, solution: WbcSolution) -> dict[str, float]:
        """Constraint residuals of a solution, computed from the solution itself.

        Keys: ``dynamics`` (max |eq. 5 residual|), ``contact`` (max |J_c qdd + Jdot_c v + k J_c v|),
        ``friction`` (largest pyramid / normal-force violation [N]) and ``torque`` (largest excess
        over the actuator bounds at the current speeds [N m]); all 0 for an exact solution.
        """
        f = solution.forces_in_world_n.ravel()
        dyn = self.dynamics.residual(
            problem.state, problem.contact, solution.qdd, f, solution.torques_nm
        )
        con = self.contact_constraint.residual(problem.state, problem.contact, solution.qdd)
        lower, upper = self.torque_limits.bounds_nm(problem.state)
        tau = solution.torques_nm
        torque_excess = max(float(np.max(tau - upper)), float(np.max(lower - tau)), 0.0)
        return {
            "dynamics": float(np.max(np.abs(dyn))),
            "contact": float(np.max(np.abs(con))) if con.size else 0.0,
            "friction": self.friction.violation(f),
            "torque": torque_excess,
        }
