"""The whole-body QP of paper sec. IV: build it from tasks and constraints, then solve it.

Variables ``x = [qdd (nv), F (3 n_forces)]`` (corner forces of the feet in contact, world
axes); the torques follow from the actuated rows of eq. (5) (see
:mod:`armswing.wbc.constraints`). Cost: the tasks' weighted least squares (eqs. 22-23,
30-31, 35-36) plus small regularisations of qdd, F and tau. Building is separate from
solving, so tests can inspect :class:`QpProblem` and check a :class:`WbcSolution`'s residuals.
"""

from __future__ import annotations

import operator
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from armswing.robot.actuator import ActuatorModel
from armswing.robot.info import BASE_NV
from armswing.robot.robot import Robot
from armswing.wbc.config import WbcConfig
from armswing.wbc.constraints import (
    INFINITY,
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
    CostTerms,
    FootFrames,
    QpConstants,
    assemble_qp,
    expand_with_torques,
    make_cost_terms,
    reduced_buffers,
    tick_core,
    tick_table_struct,
)
from armswing.wbc.state import RobotState
from armswing.wbc.tasks.base import WEIGHT, Task, TaskKinematics, bindings
from armswing.wbc.tasks.compose import TaskArrays, TaskTableArrays, evaluator, task_table_struct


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


def _bound_rows(tasks: Sequence[Task]) -> np.ndarray | None:
    """The array whose rows the tasks' parameters are, in order (bound by a table of the same
    tasks, for another contact set), or None."""
    if not tasks:
        return None
    base = tasks[0].parameters.base
    if not isinstance(base, np.ndarray) or base.ndim != 2 or base.shape[0] != len(tasks):
        return None
    start = base.__array_interface__["data"][0]
    for i, task in enumerate(tasks):
        p = task.parameters
        if p.base is not base or p.__array_interface__["data"][0] != start + i * base.strides[0]:
            return None
    return base


class TaskTable:
    """The tasks and frames of one tick, as the compiled tick reads them.

    The tasks move their parameters into the rows of one array (``Task.bind_parameters``),
    so that a reference set between ticks is read in place; the tables of the same tasks in
    other contact sets share that array (a push-off's released tick switches sets and back
    without binding anew). The frames are the feet in
    contact, then the frames the tasks use; their Jacobians, drifts and placements
    (Pinocchio's) are written each tick into the arrays of :attr:`kinematics`'s frames.
    :meth:`evaluate` composes the tasks' kernels (:mod:`armswing.wbc.tasks.compose`) into
    the cost's terms.
    """

    def __init__(self, robot: Robot, tasks: Sequence[Task], contacts: ContactSet) -> None:
        self.tasks = list(tasks)
        nv = robot.nv
        shared = _bound_rows(tasks)
        if shared is None:
            width = max((t.parameters.shape[0] for t in tasks), default=3)
            self.parameters = np.zeros((len(tasks), width))
            self._bindings = [
                (t, t.bind_parameters(self.parameters[i])) for i, t in enumerate(tasks)
            ]
        else:  # the same tasks' table of another contact set: share its parameters
            self.parameters = shared
            self._bindings = [(t, t.parameters) for t in tasks]
        self._bound_at = -1  # the bindings() count when bound() last held
        self.prepared = [t for t in tasks if type(t).prepare is not Task.prepare]
        feet = [robot.foot_frame_ids[k] for k, c in enumerate(contacts) if c]
        self.n_feet = len(feet)
        self.frame_ids: list[int] = list(feet)
        for task in tasks:
            if task.frame_id >= 0 and task.frame_id not in self.frame_ids:
                self.frame_ids.append(task.frame_id)
        slot = {fid: i for i, fid in enumerate(self.frame_ids)}
        # The frames beyond the feet, each with the tasks that read it: a frame is fetched
        # only in a tick where one of them weighs something.
        self._feet_slots = list(range(self.n_feet))
        weight = self.parameters[:, WEIGHT]  # a view: the tasks write their weights there
        task_rows = {id(t): i for i, t in enumerate(tasks)}
        self._task_frames = [
            (slot, weight, [task_rows[id(t)] for t in tasks if t.frame_id == fid])
            for slot, fid in enumerate(self.frame_ids)
            if slot >= self.n_feet
        ]
        self.evaluate_tasks = evaluator()
        n_frames = len(self.frame_ids)
        self.frame_jacobians = np.zeros((n_frames, 6, nv))
        self.frame_drifts = np.zeros((n_frames, 6))
        self.frame_placements = np.zeros((n_frames, 4, 4))
        self.centroidal_momentum = np.zeros(6)
        self.centroidal_drift = np.zeros(6)
        self.inverse_mass = 1.0 / robot.mass_kg
        self.corners = np.ascontiguousarray(robot.config.corners_in_foot_m, dtype=float)
        self.n_forces = len(feet) * self.corners.shape[0]
        n = nv + 3 * self.n_forces
        k_max = int(sum(t.dim for t in tasks if not type(t).diagonal))
        d_max = max((t.dim for t in tasks), default=0)
        self.rows = np.zeros((k_max, nv))
        self.residual = np.zeros(k_max)
        self.sqrt_weight = np.zeros(k_max)
        self.diagonal = np.zeros(n)
        self.gradient = np.zeros(n)
        self.arrays = TaskArrays(
            kernel_index=np.array([type(t).kernel_index for t in tasks], dtype=np.int64),
            frame_slot=np.array([slot.get(t.frame_id, -1) for t in tasks], dtype=np.int64),
            dim=np.array([t.dim for t in tasks], dtype=np.int64),
            diagonal_form=np.array([type(t).diagonal for t in tasks], dtype=np.bool_),
            parameters=self.parameters,
            scratch_rows=np.zeros((d_max, nv)),
            scratch_drift=np.zeros(d_max),
            scratch_command=np.zeros(d_max),
        )
        self.cost = CostTerms(
            self.rows, self.residual, self.sqrt_weight, self.diagonal, self.gradient
        )
        feet_slots = slice(0, self.n_feet)
        self.feet = FootFrames(
            self.frame_jacobians[feet_slots],
            self.frame_drifts[feet_slots],
            self.frame_placements[feet_slots],
        )
        self.out = reduced_buffers(nv, len(feet), self.corners.shape[0])
        self.y = np.zeros(n)
        # The structures as the compiled functions take them: one StructRef per call.
        self._cost_struct = make_cost_terms(*self.cost)
        self.task_struct = task_table_struct(
            TaskTableArrays(
                self.arrays,
                self._cost_struct,  # its StructRef: the same arrays
                TaskKinematics(  # the tick's state is copied in by evaluate_tasks
                    np.zeros(robot.model.nq),
                    np.zeros(nv),
                    np.zeros(3),
                    np.zeros((6, nv)),
                    np.zeros((6, nv)),
                    self.centroidal_momentum,
                    self.centroidal_drift,
                    self.inverse_mass,
                    self.frame_jacobians,
                    self.frame_drifts,
                    self.frame_placements,
                ),
            )
        )
        self._constants: QpConstants | None = None
        self.tick_struct: Any = None
        self.corner_jacobian = self.out.corner_jacobian
        self._views: dict[tuple[int, int], tuple[np.ndarray, ...]] = {}
        self._nv_nf = (nv, n - nv)

    @property
    def constants(self) -> QpConstants:
        """The QP's constants (set by the :class:`WholeBodyQp` that made the table)."""
        if self._constants is None:
            raise RuntimeError("the table has no QP constants: make it with WholeBodyQp.task_table")
        return self._constants

    @constants.setter
    def constants(self, constants: QpConstants) -> None:
        self._constants = constants
        self.tick_struct = tick_table_struct(
            self.feet, self._cost_struct, constants, self.out, self.y
        )

    def prepare(self, state: RobotState) -> None:
        """Run the tasks' :meth:`Task.prepare` (those that have one and weigh something)."""
        for task in self.prepared:
            if task.parameters[WEIGHT] != 0.0:
                task.prepare(state)

    def frame_slots(self) -> list[int]:
        """The slots of :attr:`frame_ids` that this tick fills: the feet in contact and the
        frames of the tasks that weigh something (no kernel reads the others)."""
        slots = list(self._feet_slots)
        for slot, weight, rows in self._task_frames:
            for row in rows:
                if weight[row] != 0.0:
                    slots.append(slot)
                    break
        return slots

    def fill_frames(self, state: RobotState) -> None:
        """Fill the table's frames of :meth:`frame_slots` from ``state`` (Pinocchio's
        Jacobians, drifts and placements); the others keep their last values."""
        state.fill_frames(
            self.frame_ids,
            self.frame_jacobians,
            self.frame_drifts,
            self.frame_placements,
            self.frame_slots(),
        )

    def evaluate(
        self,
        state: RobotState,
        acceleration_regularisation: float,
        force_regularisation: float,
        stamps: list[int] | None = None,
    ) -> int:
        """Fill the cost's terms for ``state``; returns the stacked row count k (``stamps``:
        the clock [ns] is appended after the tasks' prepare, the frames and the kernels).

        ``rows[:k]``, ``residual[:k]`` and ``sqrt_weight[:k]`` are the row tasks' J,
        ``Jdot v - a_c`` and ``sqrt(w)``; ``diagonal`` and ``gradient`` (n,) the
        regularisations and the diagonal tasks.
        """
        self.prepare(state)
        if stamps is not None:
            stamps.append(time.perf_counter_ns())
        self.fill_frames(state)
        if stamps is not None:
            stamps.append(time.perf_counter_ns())
        k = self.evaluate_tasks(
            state.q,
            state.v,
            state.com_position_in_world_m,
            state.centroidal_momentum_matrix,
            state.centroidal_momentum_matrix_derivative,
            self.task_struct,
            acceleration_regularisation,
            force_regularisation,
        )
        if stamps is not None:
            stamps.append(time.perf_counter_ns())
        return int(k)

    def reduced_views(self, nn: int, p: int) -> tuple[np.ndarray, ...]:
        """The reduced problem in ``out`` as arrays of its sizes (views, kept per size)."""
        views = self._views.get((nn, p))
        if views is None:
            out = self.out
            H, g, rows, upper, lower = out.H, out.g, out.rows, out.upper, out.lower
            basic, nonbasic, W, t = out.basic, out.nonbasic, out.W, out.t
            rank = sum(self._nv_nf) - nn
            views = (
                H[: nn * nn].reshape(nn, nn),
                g[:nn],
                rows[: p * nn].reshape(p, nn),
                upper[: nn + p],
                lower[: nn + p],
                basic[:rank],
                nonbasic[:nn],
                W[: rank * nn].reshape(rank, nn),
                t[:rank],
            )
            self._views[(nn, p)] = views
        return views

    def bound(self) -> bool:
        """Whether every task still writes into this table (not rebound elsewhere)."""
        count = bindings()
        if count == self._bound_at:  # no task was rebound since the last check held
            return True
        for task, view in self._bindings:
            if task.parameters is not view:
                return False
        self._bound_at = count
        return True


class _QpWorkspace:
    """Preallocated arrays of the QP of one contact set, filled in place every tick.

    Layout (``n = nv + 3 n_forces``, ``m_eq = 6 + 6 n_feet``, ``m_in = nu + 4 n_forces``):
    ``rows = [dynamics (6); contact (6 n_feet); torque (nu); friction (4 n_forces)]``, (m, n);
    ``upper = [x_upper (n); b (m_eq); u (m_in)]`` and ``lower = [x_lower; b; l]``. The constant
    parts (friction rows and bounds, the free base and tangential-force bounds, the zero
    force columns of the contact rows) are written once here.
    """

    def __init__(self, qp: WholeBodyQp, contacts: ContactSet) -> None:
        nv, nu = qp.robot.nv, qp.robot.nu
        self.contact = ContactGeometry(qp.robot, None, contacts)
        n_forces, n_feet = self.contact.n_forces, len(self.contact.feet)
        n = nv + 3 * n_forces
        self.n, self.nv, self.nu = n, nv, nu
        self.m_eq = BASE_NV + 6 * n_feet
        m = self.m_eq + nu + 4 * n_forces
        self.H = np.zeros((n, n))
        self.g = np.zeros(n)
        self.rows = np.zeros((m, n))
        self.upper = np.zeros(n + m)
        self.lower = np.zeros(n + m)
        # Constant parts.
        C_fr, l_fr, u_fr = qp.friction.inequality(nv, n_forces)
        self.rows[self.m_eq + nu :] = C_fr
        self.lower[n + self.m_eq + nu :] = l_fr
        self.upper[n + self.m_eq + nu :] = u_fr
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
            table = TaskTable(self.robot, tasks, contacts)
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
                **self.friction.sparse_rows(self.robot.nv, table.n_forces),
            )
            self._tables[key] = table
        self._last_table = (tasks, contacts, table, len(tasks))
        return table

    def clear_tables(self) -> None:
        """Forget the compiled tick's tables. A table holds the constraints' numbers (torque
        and joint limits, the hold gains, the friction pyramid) as they were when it was
        built: clear the tables after changing them, and the next tick builds new ones."""
        self._tables.clear()
        self._last_table = None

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
        nn, p, residual, same_basis, solved, x, tau = tick_core(
            state.mass_matrix,
            state.nonlinear_effects,
            state.q,
            state.v,
            k,
            solver.basis_valid,
            table.tick_struct,
            solver.active_guess,
            solver.active_sides,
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
        # (TorqueLimitConstraint, JointLimitConstraint) and the cost, in one compiled pass.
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
        ``friction`` (largest pyramid / normal-force violation [N]) and ``torque`` (largest excess
        over the actuator bounds at the current speeds [N m]) and ``hold`` (largest
        |qdd - hold law| of the held joints [rad/s^2]); all 0 for an exact solution.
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
        return {
            "dynamics": float(np.max(np.abs(dyn))),
            "contact": float(np.max(np.abs(con))) if con.size else 0.0,
            "friction": self.friction.violation(f),
            "torque": torque_excess,
            "hold": hold,
        }
