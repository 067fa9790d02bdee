"""The tasks and frames of one tick as the compiled tick reads them: :class:`TaskTable`.

A table is made per list of tasks and contact set by
:meth:`~armswing.wbc.qp.WholeBodyQp.task_table`: the tasks' parameters in the rows of one
array, the frames the tick fetches, the cost's terms the tasks' kernels fill
(:mod:`armswing.wbc.tasks.compose`), the buffers of the reduced problem and, from the QP,
its constants and its table of constraints (:mod:`armswing.wbc.constraint_table`).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from armswing.robot.robot import Robot
from armswing.wbc.constraint_table import ConstraintTable
from armswing.wbc.contacts import ContactSet
from armswing.wbc.solvers.reduced_qp import (
    CostTerms,
    FootFrames,
    QpConstants,
    make_cost_terms,
    reduced_buffers,
    tick_table_struct,
)
from armswing.wbc.state import FrameSlots, RobotState
from armswing.wbc.tasks.base import WEIGHT, Task, TaskKinematics, bindings
from armswing.wbc.tasks.compose import TaskArrays, TaskTableArrays, evaluator, task_table_struct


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
    the cost's terms, then writes the rows of the constraints that change from tick to tick
    (``constraints``, the QP's :class:`~armswing.wbc.constraint_table.ConstraintTable` of
    this contact set; none by default).
    """

    def __init__(
        self,
        robot: Robot,
        tasks: Sequence[Task],
        contacts: ContactSet,
        constraints: ConstraintTable | None = None,
    ) -> None:
        self.tasks = list(tasks)
        self.constraints = constraints or ConstraintTable(robot, (), contacts)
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
        # (n_frames, nv) each frame's supporting joints (the compiled frame Jacobians').
        self.frame_supports = np.array(
            [robot.frame_support_mask(fid) for fid in self.frame_ids], dtype=np.bool_
        ).reshape(n_frames, nv)
        self.frame_jacobians = np.zeros((n_frames, 6, nv))
        self._fills: dict[tuple[int, ...], FrameSlots] = {}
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
        self.out = reduced_buffers(
            nv,
            len(feet),
            self.corners.shape[0],
            self.constraints.n_equalities,
            self.constraints.n_inequalities,
        )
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
        self.n_variables = n
        """The QP's variable count n (qdd and the corner forces)."""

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
            self.feet, self._cost_struct, constants, self.out, self.y, self.constraints.buffers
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
        slots = self.frame_slots()
        fill = self._fills.get(tuple(slots))
        if fill is None:  # the slot arrays of this set of frames, made once
            fill = self._fills[tuple(slots)] = FrameSlots.of(self.frame_ids, slots)
        state.fill_frames(
            self.frame_ids,
            self.frame_jacobians,
            self.frame_drifts,
            self.frame_placements,
            fill,
            self.frame_supports,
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
        regularisations and the diagonal tasks. The constraints' rows that change from tick
        to tick are written after the kernels (:meth:`ConstraintTable.evaluate`).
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
        self.constraints.evaluate(state, self.feet)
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
