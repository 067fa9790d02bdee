"""The QP's constraints as a table, as the compiled tick reads them (the tasks' counterpart:
:mod:`armswing.wbc.tasks.compose`).

A :class:`ConstraintTable` holds the :class:`~armswing.wbc.constraints.Constraint` objects
of one QP in one contact set, their rows' places (the equalities first, then the
inequalities, each in the order given) and one buffer of rows on ``x = [qdd, F]``
(:class:`~armswing.wbc.solvers.reduced.assembly.ConstraintBuffers`) that both the full
QP's assembly and the reduced tick read. Its kernels are called from one composed
compiled function, ``evaluate_constraints``, written out for the set of kernels as a
module file of its own and cached on disk like the tasks'
(:func:`armswing.wbc.tasks.compose.compose_function`): a constraint class made later (a
test's toy constraint) makes a new set, compiled once. The rows of a constant constraint
(the friction pyramid) are written when the table is made; the others every tick
(:meth:`ConstraintTable.evaluate`), after the tick's feet are fetched.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np

from armswing.robot.robot import Robot
from armswing.wbc.constraints import (
    CONSTRAINT_KERNELS,
    Constraint,
    ConstraintKinematics,
    ConstraintRows,
)
from armswing.wbc.contacts import ContactSet
from armswing.wbc.solvers.reduced.assembly import ConstraintBuffers, FootFrames
from armswing.wbc.state import RobotState
from armswing.wbc.tasks.compose import compose_function

COMPOSED_PREFIX = "evaluate_constraints_"
"""The composed modules' file names: this, the key, ``.py`` (beside the tasks')."""


class ConstraintArrays(NamedTuple):
    """A table of constraints as ``evaluate_constraints`` reads it, one entry per constraint.

    Attributes:
        kernel_index: (c,) position of the constraint's kernel in the composed set.
        first_row: (c,) its first row in :attr:`rows`.
        dim: (c,) its row count.
        equality: (c,) whether it is an equality (its upper bounds are set to its lower).
        every_tick: (c,) whether its rows are written every tick (not constant).
        parameters: (c, width) the constraints' parameter rows.
        rows, lower, upper: The table's rows and bounds (:class:`ConstraintBuffers`'s).
    """

    kernel_index: np.ndarray
    first_row: np.ndarray
    dim: np.ndarray
    equality: np.ndarray
    every_tick: np.ndarray
    parameters: np.ndarray
    rows: np.ndarray
    lower: np.ndarray
    upper: np.ndarray


_SOURCE = """
def evaluate_constraints(kin, table, all_rows):
    kernel_index, first_row, dim = table.kernel_index, table.first_row, table.dim
    for i in range(kernel_index.shape[0]):
        if not (all_rows or table.every_tick[i]):
            continue
        r0 = first_row[i]
        d = dim[i]
        rows = table.rows[r0 : r0 + d]
        lower = table.lower[r0 : r0 + d]
        upper = table.upper[r0 : r0 + d]
        rows[:, :] = 0.0
        p = table.parameters[i]
        k = kernel_index[i]
{calls}
        if table.equality[i]:
            for a in range(d):
                upper[a] = lower[a]
"""


def _calls(n_kernels: int) -> str:
    """The chain of ``if`` on the kernel's index, one call of each kernel."""
    return "\n".join(
        f"        {'if' if i == 0 else 'elif'} k == {i}:\n"
        f"            kernel_{i}(kin, p, ConstraintRows(rows, lower, upper))"
        for i in range(n_kernels)
    )


def composed_source(kernels: tuple[Callable[..., None], ...]) -> str:
    """The source of ``evaluate_constraints`` for this set of kernels."""
    return _SOURCE.format(calls=_calls(len(kernels)) if kernels else "        pass")


_compiled: dict[tuple[Callable[..., None], ...], Any] = {}


def constraint_evaluator(kernels: tuple[Callable[..., None], ...] | None = None) -> Any:
    """The compiled ``evaluate_constraints(kin, table, all_rows)`` calling these kernels
    (default: every constraint class's): for each constraint of ``table``
    (:class:`ConstraintArrays`) whose rows are due (all of them when ``all_rows``, else
    those written every tick), zero its rows, call its kernel on ``kin``
    (:class:`~armswing.wbc.constraints.ConstraintKinematics`) and its parameters, and for
    an equality set the upper bounds to the lower."""
    kernels = tuple(CONSTRAINT_KERNELS) if kernels is None else kernels
    compiled = _compiled.get(kernels)
    if compiled is None:
        namespace = {
            "ConstraintRows": ConstraintRows,
            **{f"kernel_{i}": kernel for i, kernel in enumerate(kernels)},
        }
        compiled = compose_function(
            kernels,
            composed_source(kernels),
            namespace,
            "evaluate_constraints",
            COMPOSED_PREFIX,
            "constraint kernels",
        )
        _compiled[kernels] = compiled
    return compiled


class ConstraintTable:
    """The constraints of one QP in one contact set, their rows in one buffer.

    Args:
        robot: The robot.
        constraints: The QP's constraints, in order (the equalities' rows are stacked
            first, then the inequalities', each kind in this order).
        contacts: The feet in contact.
    """

    def __init__(
        self, robot: Robot, constraints: Sequence[Constraint], contacts: ContactSet
    ) -> None:
        self.constraints = list(constraints)
        nv = robot.nv
        self.corners = np.ascontiguousarray(robot.config.corners_in_foot_m, dtype=float)
        n_feet = sum(map(bool, contacts))
        n = nv + 3 * n_feet * self.corners.shape[0]
        dims = [c.dim(robot, contacts) for c in self.constraints]
        for constraint, d in zip(self.constraints, dims, strict=True):
            if isinstance(d, bool) or not isinstance(d, int | np.integer) or d < 0:
                raise ValueError(
                    f"constraint {constraint.name!r}: dim() = {d!r}, must be a row count >= 0"
                )
        order = [i for i, c in enumerate(self.constraints) if c.kind == "equality"]
        order += [i for i, c in enumerate(self.constraints) if c.kind == "inequality"]
        first = np.zeros(len(dims), dtype=np.int64)
        row = 0
        for i in order:
            first[i] = row
            row += dims[i]
        self.slices = {
            id(c): slice(int(first[i]), int(first[i]) + dims[i])
            for i, c in enumerate(self.constraints)
        }
        m_eq = sum(d for c, d in zip(self.constraints, dims, strict=True) if c.kind == "equality")
        self.n_equalities, self.n_inequalities = m_eq, row - m_eq
        self.buffers = ConstraintBuffers(
            rows=np.zeros((row, n)),
            lower=np.zeros(row),
            upper=np.zeros(row),
            counts=np.array([self.n_equalities, self.n_inequalities], dtype=np.int64),
        )
        width = max((c.parameters.shape[0] for c in self.constraints), default=1)
        parameters = np.zeros((len(self.constraints), max(width, 1)))
        for i, c in enumerate(self.constraints):
            parameters[i, : c.parameters.shape[0]] = c.parameters
        self.arrays = ConstraintArrays(
            kernel_index=np.array([type(c).kernel_index for c in constraints], dtype=np.int64),
            first_row=first,
            dim=np.array(dims, dtype=np.int64),
            equality=np.array([c.kind == "equality" for c in constraints], dtype=np.bool_),
            every_tick=np.array([not type(c).constant for c in constraints], dtype=np.bool_),
            parameters=parameters,
            rows=self.buffers.rows,
            lower=self.buffers.lower,
            upper=self.buffers.upper,
        )
        self.every_tick = bool(self.arrays.every_tick.any())
        self._evaluate = constraint_evaluator() if self.constraints else None
        if self._evaluate is not None:  # every row once, the constant ones for good
            zeros = ConstraintKinematics(
                q=np.zeros(robot.model.nq),
                v=np.zeros(nv),
                mass_matrix=np.zeros((nv, nv)),
                nonlinear_effects=np.zeros(nv),
                foot_jacobians=np.zeros((n_feet, 6, nv)),
                foot_drifts=np.zeros((n_feet, 6)),
                foot_placements=np.zeros((n_feet, 4, 4)),
                corners_in_foot_m=self.corners,
            )
            self._evaluate(zeros, self.arrays, True)

    def evaluate(self, state: RobotState, feet: FootFrames) -> None:
        """Write the rows of the constraints that change from tick to tick, at ``state``
        with the soles in contact ``feet`` (the tick's, already fetched); nothing when all
        are constant."""
        if not self.every_tick or self._evaluate is None:
            return
        kin = ConstraintKinematics(
            q=state.q,
            v=state.v,
            mass_matrix=state.mass_matrix,
            nonlinear_effects=state.nonlinear_effects,
            foot_jacobians=feet.jacobians,
            foot_drifts=feet.drifts,
            foot_placements=feet.placements,
            corners_in_foot_m=self.corners,
        )
        self._evaluate(kin, self.arrays, False)

    def rows_of(self, constraint: Constraint) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(C, lower, upper)`` of one constraint of the table, as last written (views)."""
        s = self.slices[id(constraint)]
        return self.buffers.rows[s], self.buffers.lower[s], self.buffers.upper[s]
