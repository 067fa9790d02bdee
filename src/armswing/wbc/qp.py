"""The whole-body QP of paper sec. IV: build it from tasks and constraints, then solve it.

Variables ``x = [qdd (nv), F (3 n_forces)]`` (corner forces of the feet in contact, world
axes); the torques follow from the actuated rows of eq. (5) (see
:mod:`armswing.wbc.constraints`). Cost: the tasks' weighted least squares (eqs. 22-23,
30-31, 35-36) plus small regularisations of qdd, F and tau. Constraints: the structure of
eq. (5), the stance contact, the torque and joint bounds, and the rows of the QP's
:attr:`WholeBodyQp.constraints` (the friction pyramid, any other
:class:`~armswing.wbc.constraints.Constraint`), taken as a table
(:mod:`armswing.wbc.constraint_table`). Building is separate from solving, so tests can
inspect :class:`QpProblem` and check a :class:`WbcSolution`'s residuals. The tick's table
of tasks and frames is :class:`~armswing.wbc.task_table.TaskTable`.
"""

from __future__ import annotations

import operator
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from armswing.robot.actuator import ActuatorModel
from armswing.robot.info import BASE_NV
from armswing.robot.robot import Robot
from armswing.wbc.config import WbcConfig
from armswing.wbc.constraint_table import ConstraintTable
from armswing.wbc.constraints import (
    INFINITY,
    Constraint,
    ContactConstraint,
    DynamicsConstraint,
    FrictionConstraint,
    JointHoldConstraint,
    JointLimitConstraint,
    TorqueLimitConstraint,
)
from armswing.wbc.contacts import ContactGeometry, ContactSet
from armswing.wbc.solvers import (
    INCONSISTENCY_TOLERANCE,
    PRIMAL_TOLERANCE,
    DaqpSolver,
    QpSolver,
    SolverResult,
    make_solver,
)
from armswing.wbc.solvers.reduced_qp import (
    Bounds,
    QpConstants,
    assemble_qp,
    expand_with_torques,
    tick_core,
)
from armswing.wbc.state import RobotState
from armswing.wbc.task_table import TaskTable
from armswing.wbc.tasks.base import Task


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


def _problem(
    state: RobotState | None,
    contact: ContactGeometry,
    contacts: ContactSet,
    H: np.ndarray,
    g: np.ndarray,
    rows: np.ndarray,
    upper: np.ndarray,
    lower: np.ndarray,
    m_eq: int,
) -> QpProblem:
    """The :class:`QpProblem` whose blocks are views into the stacked arrays."""
    n = H.shape[0]
    return QpProblem(
        state=state,  # type: ignore[arg-type]  # set before the problem is handed out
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


class _QpWorkspace:
    """Preallocated arrays of the QP of one contact set, filled in place every tick.

    Layout (``n = nv + 3 n_forces``; the table of constraints has ``m_te`` equality and
    ``m_ti`` inequality rows, the friction pyramid's ``4 n_forces`` among the latter;
    ``m_eq = 6 + 6 n_feet + m_te``, ``m_in = nu + m_ti``): ``rows = [dynamics (6); contact
    (6 n_feet); the table's equalities (m_te); torque (nu); the table's inequalities
    (m_ti)]``, (m, n); ``upper = [x_upper (n); b (m_eq); u (m_in)]`` and ``lower = [x_lower;
    b; l]``. The constant parts (the free base and tangential-force bounds, the zero force
    columns of the contact rows) are written once here.
    """

    def __init__(self, qp: WholeBodyQp, contacts: ContactSet) -> None:
        nv, nu = qp.robot.nv, qp.robot.nu
        self.contact = ContactGeometry(qp.robot, None, contacts)
        n_forces = self.contact.n_forces
        n = nv + 3 * n_forces
        self.n, self.nv, self.nu = n, nv, nu
        table = qp.constraint_table(contacts)
        self.m_eq = BASE_NV + 6 * len(self.contact.feet) + table.n_equalities
        m = self.m_eq + nu + table.n_inequalities
        self.H = np.zeros((n, n))
        self.g = np.zeros(n)
        self.rows = np.zeros((m, n))
        self.upper = np.zeros(n + m)
        self.lower = np.zeros(n + m)
        # Constant parts.
        self.lower[:BASE_NV], self.upper[:BASE_NV] = -INFINITY, INFINITY
        self.lower[nv:n], self.upper[nv:n] = qp.friction.bounds(n_forces)
        # The in-place problem: views into these arrays, its state set by every build.
        self.problem = _problem(
            None,
            self.contact,
            contacts,
            self.H,
            self.g,
            self.rows,
            self.upper,
            self.lower,
            self.m_eq,
        )


@dataclass(slots=True)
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
        residuals: The constraint residuals (:meth:`WholeBodyQp.residuals`) when the
            controller checks them (``check_residuals``), else None.
    """

    qdd: np.ndarray
    forces_in_world_n: np.ndarray
    torques_nm: np.ndarray
    contacts: ContactSet
    status: str
    solver_status: str = ""
    iterations: int = 0
    residuals: dict[str, float] | None = None

    @property
    def ok(self) -> bool:
        return self.status == "optimal"


class WholeBodyQp:
    """Assembles and solves the QP for a list of tasks and a contact set.

    Args:
        robot: The robot.
        config: Weights, gains and constraint options.
        solver: ``"daqp"`` (default: the faster accurate one on this problem, see
            docs/paper-notes.md) or ``"proxsuite"``.
        actuators: The actuator model (default: from ``robot.limits``).
        held_joints: (nu,) mask of joints held by :class:`JointHoldConstraint` (default:
            none); their posture is set with ``joint_hold.set_reference``.

    Attributes:
        constraints: The rows on ``x`` of the QP, as :class:`Constraint` objects: the
            friction pyramid, then any added (:meth:`add_constraint`).
    """

    def __init__(
        self,
        robot: Robot,
        config: WbcConfig | None = None,
        solver: str = "daqp",
        actuators: ActuatorModel | None = None,
        held_joints: np.ndarray | None = None,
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
        held = np.zeros(robot.nu, dtype=bool) if held_joints is None else held_joints
        self.joint_hold = JointHoldConstraint(held, self.config.arm_hold)
        self.constraints: list[Constraint] = [self.friction]
        self._constraint_tables: dict[ContactSet, ConstraintTable] = {}
        self._solvers: dict[ContactSet, QpSolver] = {}
        self.solver_primal_tolerance = PRIMAL_TOLERANCE
        self._workspaces: dict[ContactSet, _QpWorkspace] = {}
        self._tables: dict[tuple, TaskTable] = {}
        self._last_table: tuple[Sequence[Task], ContactSet, TaskTable, int] | None = None

    def solver_for(self, contacts: ContactSet) -> QpSolver:
        """The solver instance (and its warm start) kept for this contact set."""
        solver = self._solvers.get(contacts)
        if solver is None:
            solver = make_solver(self.solver_name)
            self._solvers[contacts] = solver
        return solver

    def _workspace(self, contacts: ContactSet) -> _QpWorkspace:
        ws = self._workspaces.get(contacts)
        if ws is None:
            ws = _QpWorkspace(self, contacts)
            self._workspaces[contacts] = ws
        return ws

    def add_constraint(self, constraint: Constraint) -> None:
        """Add a constraint's rows to the QP (both solvers, every contact set, from the
        next tick on); the tables made so far and the solvers' warm starts (whose active
        sets name the rows of the problem before) are dropped."""
        if not isinstance(constraint, Constraint):
            raise TypeError(
                f"add_constraint takes a Constraint (armswing.wbc.constraints), got "
                f"{type(constraint).__name__}"
            )
        self.constraints.append(constraint)
        self.clear_tables()
        for solver in self._solvers.values():
            solver.reset()

    def constraint_table(self, contacts: ContactSet) -> ConstraintTable:
        """The table of :attr:`constraints` for this contact set (kept until cleared)."""
        table = self._constraint_tables.get(contacts)
        if table is None:
            table = ConstraintTable(self.robot, self.constraints, contacts)
            self._constraint_tables[contacts] = table
        return table

    def task_table(self, tasks: Sequence[Task], contacts: ContactSet) -> TaskTable:
        """The compiled tick's table of these tasks for this contact set (kept while valid)."""
        last = self._last_table
        if last is not None and last[0] is tasks and last[1] == contacts and last[3] == len(tasks):
            previous = last[2]  # the same list as last tick (the usual case): check its tasks
            if previous.bound() and all(map(operator.is_, tasks, previous.tasks)):
                return previous
        key = (contacts, *map(id, tasks))
        table = self._tables.get(key)
        if table is None or not table.bound():
            table = TaskTable(self.robot, tasks, contacts, self.constraint_table(contacts))
            cfg, actuators, joint_limits = self.config, self.actuators, self.joint_limits
            table.constants = QpConstants(
                corners_in_foot_m=table.corners,
                contact_damping_1_s=self.contact_constraint.config.velocity_damping_1_s,
                max_normal_force_n=self.friction.max_normal_force_n,
                torque_weight=cfg.torque_regularisation,
                peak_torque_nm=actuators.peak_torque_nm,
                no_load_speed_rad_s=actuators.no_load_speed_rad_s,
                torque_slope_span_rad_s=actuators.slope_span_rad_s,
                braking_full_torque=actuators.config.braking_full_torque,
                q_lower_rad=joint_limits.lower_rad,
                q_upper_rad=joint_limits.upper_rad,
                joint_limit_horizon_s=joint_limits.config.horizon_s,
                max_acceleration_rad_s2=joint_limits.config.max_acceleration_rad_s2,
                held_joints=self.joint_hold.held_mask,
                hold_reference_rad=self.joint_hold.reference_rad,
                hold_kp_1_s2=self.joint_hold.config.kp_1_s2,
                hold_kd_1_s=self.joint_hold.config.kd_1_s,
                infinity=INFINITY,
                primal_tolerance=self.solver_primal_tolerance,
            )
            self._tables[key] = table
        self._last_table = (tasks, contacts, table, len(tasks))
        return table

    def clear_tables(self) -> None:
        """Forget the compiled tick's tables. A table holds the constraints' numbers (torque
        and joint limits, the hold gains, the friction pyramid, the parameters of
        :attr:`constraints`) as they were when it was built: clear the tables after
        changing them, and the next tick builds new ones."""
        self._tables.clear()
        self._last_table = None
        self._constraint_tables.clear()
        self._workspaces.clear()

    part_times_ns: list[tuple[int, ...]] | None = None
    """When a list, each compiled :meth:`solve_tick` appends its clock readings [ns] (the
    benchmark's breakdown): start, tasks prepared, frames fetched, tasks' kernels run,
    reduced QP built and checked (with a shortcut's x and torques), solved (the shortcut
    recorded, or daqp and the expansion), end (the solution object)."""

    kernel_shortcuts: bool = True
    """Take the compiled tick's solution when its KKT check holds (the last active set, or
    none); False calls daqp on every tick (the benchmark's forced replay)."""

    def solve_tick(
        self,
        state: RobotState,
        tasks: Sequence[Task],
        contacts: ContactSet,
        cold: bool = False,
    ) -> tuple[SolverResult, WbcSolution | None]:
        """Build and solve this tick's QP; the solution is None when the solver failed.

        The same QP as :meth:`build` then :meth:`solve`. With the default solver (daqp on the
        equality-reduced problem), the tasks' kernels fill the cost terms in one compiled call
        (:meth:`TaskTable.evaluate`), and the reduced problem is built from them and the robot
        quantities in another (:func:`armswing.wbc.solvers.reduced_qp.tick_core`), without
        the full matrices; its KKT conditions are checked with the last tick's active set and
        with none, and daqp is called when neither holds. With another solver this is
        :meth:`build` (in place) then :meth:`solve`.
        """
        if type(contacts) is not tuple:
            contacts = tuple(contacts)
        solver = self._solvers.get(contacts) or self.solver_for(contacts)
        if not (isinstance(solver, DaqpSolver) and solver.eliminate_equalities):
            return self.solve(self.build(state, tasks, contacts, in_place=True), cold)
        table = self.task_table(tasks, contacts)
        if cold:
            solver.reset()
        stamps = None
        if self.part_times_ns is not None:
            stamps = [time.perf_counter_ns()]
        cfg = self.config
        k = table.evaluate(state, cfg.acceleration_regularisation, cfg.force_regularisation, stamps)
        x, tau = np.empty(table.n_variables), np.empty(self.robot.nu)
        nn, p, residual, same_basis, solved = tick_core(
            state.mass_matrix,
            state.nonlinear_effects,
            state.q,
            state.v,
            k,
            solver.basis_valid,
            table.tick_struct,
            solver.active_guess,
            solver.active_sides,
            x,
            tau,
        )
        if stamps is not None:
            stamps.append(time.perf_counter_ns())
        Hr, gr, rows, upper, lower, basic, nonbasic, W, t = table.reduced_views(nn, p)
        if self.kernel_shortcuts and solved and residual <= INCONSISTENCY_TOLERANCE:
            # The KKT conditions hold with the last active set, or with none: the solution,
            # expanded and with its torques in the same compiled call.
            result = solver.kernel_solution(x, basic, same_basis, solved)
        else:
            result = solver.solve_reduced(
                Hr, gr, rows, upper, lower, basic, nonbasic, W, t, residual, same_basis
            )
            if result.x is None:
                return result, None
            M, h = state.mass_matrix, state.nonlinear_effects
            x, tau = expand_with_torques(
                result.x, basic, nonbasic, W, t, M, h, table.corner_jacobian
            )
            result.x = x
        if stamps is not None:
            stamps.append(time.perf_counter_ns())
        nv = self.robot.nv
        solution = WbcSolution(
            qdd=x[:nv],
            forces_in_world_n=x[nv:].reshape(-1, 3),
            torques_nm=tau,
            contacts=contacts,
            status="optimal",
            solver_status=result.status,
            iterations=result.iterations,
        )
        if stamps is not None:
            stamps.append(time.perf_counter_ns())
            self.part_times_ns.append(tuple(stamps))  # type: ignore[union-attr]
        return result, solution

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
        regularisation's rows ``sqrt(w_tau) [M_a, -J_a^T]``) are stacked into ``S`` and
        ``H = S^T S``, ``g = S^T r`` (``r = Jdot v - a_c`` for a task, ``h_a`` for the torques);
        joint tasks (a selection Jacobian) and the regularisations add to the diagonal. The
        arithmetic runs in :func:`armswing.wbc.solvers.reduced_qp.assemble_qp`; the tasks' terms
        come from their kernels (:meth:`TaskTable.evaluate`), as in :meth:`solve_tick`.
        """
        contacts = tuple(contacts)
        ws = self._workspace(contacts)
        contact = (
            ws.contact.update(state) if in_place else ContactGeometry(self.robot, state, contacts)
        )
        tau_lower, tau_upper = self.torque_limits.bounds_nm(state)
        qdd_lower, qdd_upper = self.joint_limits.bounds(state)
        self.joint_hold.apply(state, qdd_lower, qdd_upper)
        table = self.task_table(tasks, contacts)
        cfg = self.config
        k = table.evaluate(state, cfg.acceleration_regularisation, cfg.force_regularisation)
        # Equalities (DynamicsConstraint, ContactConstraint), torque and joint limits
        # (TorqueLimitConstraint, JointLimitConstraint), the table's rows (the friction
        # pyramid, any added Constraint) and the cost, in one compiled pass.
        assemble_qp(
            state.mass_matrix,
            state.nonlinear_effects,
            state.v,
            contact.corner_jacobian,
            contact.foot_jacobian,
            contact.foot_drift,
            self.contact_constraint.config.velocity_damping_1_s,
            table.cost,
            k,
            self.config.torque_regularisation,
            Bounds(tau_lower, tau_upper, qdd_lower, qdd_upper),
            table.constraints.buffers,
            ws.H,
            ws.g,
            ws.rows,
            ws.upper,
            ws.lower,
        )
        if in_place:
            ws.problem.state = state
            return ws.problem
        return _problem(
            state,
            contact,
            contacts,
            ws.H.copy(),
            ws.g.copy(),
            ws.rows.copy(),
            ws.upper.copy(),
            ws.lower.copy(),
            ws.m_eq,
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
        torques += problem.state.nonlinear_effects[BASE_NV:]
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
        then one per constraint of :attr:`constraints`, by its name
        (:meth:`Constraint.violation_of`: ``friction``, the largest pyramid / normal-force
        violation [N], and those added), ``torque`` (largest excess over the actuator
        bounds at the current speeds [N m]) and ``hold`` (largest |qdd - hold law| of the
        held joints [rad/s^2]); all 0 for an exact solution.
        """
        f = solution.forces_in_world_n.ravel()
        dyn = self.dynamics.residual(
            problem.state, problem.contact, solution.qdd, f, solution.torques_nm
        )
        con = self.contact_constraint.residual(problem.state, problem.contact, solution.qdd)
        lower, upper = self.torque_limits.bounds_nm(problem.state)
        tau = solution.torques_nm
        torque_excess = max(float(np.max(tau - upper)), float(np.max(lower - tau)), 0.0)
        hold = 0.0
        if self.joint_hold.active:
            held = self.joint_hold.held_mask
            law = self.joint_hold.hold_acceleration_rad_s2(problem.state)
            hold = float(np.max(np.abs(solution.qdd[BASE_NV:][held] - law)))
        x = np.concatenate((solution.qdd, f))
        return {
            "dynamics": float(np.max(np.abs(dyn))),
            "contact": float(np.max(np.abs(con))) if con.size else 0.0,
            **{
                c.name: c.violation_of(problem.state, problem.contacts, x) for c in self.constraints
            },
            "torque": torque_excess,
            "hold": hold,
        }
