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

from armswing.robot.robot import Robot
from armswing.sim.actuator import ActuatorModel
from armswing.wbc.config import WbcConfig
from armswing.wbc.constraints import (
    BASE_DOF,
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


@dataclass
class QpProblem:
    """One tick's QP: ``min 0.5 x'Hx + g'x``, ``A x = b``, ``l <= C x <= u``, box on x."""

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

    @property
    def n_variables(self) -> int:
        return int(self.H.shape[0])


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


class WholeBodyQp:
    """Assembles and solves the QP for a list of tasks and a contact set.

    Args:
        robot: The robot.
        config: Weights, gains and constraint options.
        solver: ``"daqp"`` (default: the faster accurate one on this problem, see
            docs/notes/wbc.md) or ``"proxsuite"``.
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
        self._friction_rows: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def solver_for(self, contacts: ContactSet) -> QpSolver:
        """The solver instance (and its warm start) kept for this contact set."""
        solver = self._solvers.get(contacts)
        if solver is None:
            solver = make_solver(self.solver_name)
            self._solvers[contacts] = solver
        return solver

    def build(self, state: RobotState, tasks: Sequence[Task], contacts: ContactSet) -> QpProblem:
        """The QP of this tick."""
        nv = self.robot.nv
        cfg = self.config
        contact = ContactGeometry(self.robot, state, contacts)
        nf = 3 * contact.n_forces
        n = nv + nf
        H = np.zeros((n, n))
        g = np.zeros(n)
        H_qq = H[:nv, :nv]
        g_q = g[:nv]
        for task in tasks:
            task.add_cost(state, H_qq, g_q)
        H_qq[np.diag_indices(nv)] += cfg.acceleration_regularisation
        H[np.arange(nv, n), np.arange(nv, n)] += cfg.force_regularisation
        # Equalities: floating-base dynamics (eq. 5, first line), then stance contact (second).
        A_dyn, b_dyn = self.dynamics.equality(state, contact)
        A_con, b_con = self.contact_constraint.equality(state, contact)
        # Inequalities: torque limits, then friction pyramid.
        C_tau, l_tau, u_tau = self.torque_limits.inequality(state, contact)
        if cfg.torque_regularisation > 0.0:
            w = cfg.torque_regularisation
            H += w * (C_tau.T @ C_tau)
            g += w * (C_tau.T @ state.nonlinear_effects[BASE_DOF:])
        friction = self._friction_rows.get(contact.n_forces)
        if friction is None:
            friction = self.friction.inequality(nv, contact.n_forces)
            self._friction_rows[contact.n_forces] = friction
        C_fr, l_fr, u_fr = friction
        x_lower = np.empty(n)
        x_upper = np.empty(n)
        x_lower[:BASE_DOF] = -1e10
        x_upper[:BASE_DOF] = 1e10
        x_lower[BASE_DOF:nv], x_upper[BASE_DOF:nv] = self.joint_limits.bounds(state)
        x_lower[nv:], x_upper[nv:] = self.friction.bounds(contact.n_forces)
        return QpProblem(
            state=state,
            contact=contact,
            contacts=tuple(contacts),
            H=H,
            g=g,
            A=np.vstack((A_dyn, A_con)),
            b=np.concatenate((b_dyn, b_con)),
            C=np.vstack((C_tau, C_fr)),
            lower=np.concatenate((l_tau, l_fr)),
            upper=np.concatenate((u_tau, u_fr)),
            x_lower=x_lower,
            x_upper=x_upper,
        )

    def solve(
        self, problem: QpProblem, cold: bool = False
    ) -> tuple[SolverResult, WbcSolution | None]:
        """Solve ``problem``; the solution is None when the solver failed."""
        solver = self.solver_for(problem.contacts)
        if cold:
            solver.reset()
        p = problem
        result = solver.solve(p.H, p.g, p.A, p.b, p.C, p.lower, p.upper, p.x_lower, p.x_upper)
        if result.x is None:
            return result, None
        return result, self.solution_from_x(problem, result.x, result)

    def solution_from_x(
        self, problem: QpProblem, x: np.ndarray, result: SolverResult | None = None
    ) -> WbcSolution:
        """Split ``x`` into qdd and forces and recover the torques (eq. 5)."""
        nv = self.robot.nv
        qdd = x[:nv].copy()
        forces = x[nv:].copy()
        torques = self.dynamics.torques_nm(problem.state, problem.contact, qdd, forces)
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
