"""The compiled tick's cost: the tasks' own kernels, composed into one compiled function.

:func:`evaluator` returns a compiled ``evaluate_tasks`` that calls, for every task of a
table, the kernel its class names (:data:`armswing.wbc.tasks.base.KERNELS`), and turns the
rows into the cost's terms: a row task's ``sqrt(w) J`` and ``sqrt(w) (Jdot v - a_c)`` are
stacked, a diagonal task (J a selection) adds ``w J'J`` to the diagonal and
``w J'(Jdot v - a_c)`` to the gradient. Numba cannot loop over a list of different
functions at the speed of a tick, so the call of each kernel is written out, once per set
of kernels, as a chain of ``if`` on the kernel's index; a task class made later (a test's
toy task) makes a new set, and a new function is compiled for it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numba
import numpy as np

from armswing.numba_struct import struct_mirror
from armswing.wbc.solvers.reduced_qp import CostTerms
from armswing.wbc.tasks import base
from armswing.wbc.tasks.base import WEIGHT, TaskKinematics, TaskRows, fill_centroidal_rates


class TaskArrays(NamedTuple):
    """A table of tasks as the composed function reads it, one entry per task.

    Attributes:
        kernel_index: (n,) position of the task's kernel in the composed set.
        frame_slot: (n,) the slot of the task's frame in :class:`TaskKinematics` (-1: none).
        dim: (n,) rows of the task.
        diagonal_form: (n,) whether the task's cost goes on the diagonal (J a selection).
        parameters: (n, width) the tasks' parameter rows (bound: the tasks write there).
        scratch_rows, scratch_drift, scratch_command: work rows of the largest task.
    """

    kernel_index: np.ndarray
    frame_slot: np.ndarray
    dim: np.ndarray
    diagonal_form: np.ndarray
    parameters: np.ndarray
    scratch_rows: np.ndarray
    scratch_drift: np.ndarray
    scratch_command: np.ndarray


class TaskTableArrays(NamedTuple):
    """What ``evaluate_tasks`` reads of a task table besides the tick's state.

    Attributes:
        tasks: The tasks (:class:`TaskArrays`).
        cost: The cost's terms, written (:class:`~armswing.wbc.solvers.reduced_qp.CostTerms`).
        kinematics: The tick's :class:`~armswing.wbc.tasks.base.TaskKinematics`, in the
            table's own buffers: ``evaluate_tasks`` copies the state's q, v, CoM, A_g and
            Adot_g into it and fills its centroidal rates; its frames are the table's.
    """

    tasks: TaskArrays
    cost: CostTerms
    kinematics: TaskKinematics


TaskArraysStruct = struct_mirror(TaskArrays, globals())
TaskTableArraysStruct = struct_mirror(TaskTableArrays, globals())
_jit = numba.njit(cache=True, nogil=True)


# The mirrors' cached maker (see armswing.numba_struct): the nested StructRefs in one call.
@_jit
def _make_task_table_arrays(tasks, cost, kinematics):
    return TaskTableArraysStruct(TaskArraysStruct(*tasks), cost, kinematics)


def task_table_struct(table: TaskTableArrays) -> object:
    """The StructRef of ``table`` for ``evaluate_tasks`` (its arrays shared, not copied);
    its ``cost`` may already be a StructRef."""
    return _make_task_table_arrays(tuple(table.tasks), table.cost, table.kinematics)


_SOURCE = """
def evaluate_tasks(
    q,
    v,
    com_position_in_world_m,
    centroidal_momentum_matrix,
    centroidal_momentum_matrix_derivative,
    table,
    acceleration_regularisation,
    force_regularisation,
):
    kin = table.kinematics
    kin.q[:] = q
    kin.v[:] = v
    kin.com_position_in_world_m[:] = com_position_in_world_m
    kin.centroidal_momentum_matrix[:, :] = centroidal_momentum_matrix
    kin.centroidal_momentum_matrix_derivative[:, :] = centroidal_momentum_matrix_derivative
    tasks = table.tasks
    cost = table.cost
    kernel_index, frame_slot, dim, diagonal_form = (
        tasks.kernel_index, tasks.frame_slot, tasks.dim, tasks.diagonal_form
    )
    parameters = tasks.parameters
    scratch_rows, scratch_drift, scratch_command = (
        tasks.scratch_rows, tasks.scratch_drift, tasks.scratch_command
    )
    rows, residual, sqrt_weight = cost.rows, cost.residual, cost.sqrt_weight
    diagonal, gradient = cost.diagonal, cost.gradient
    fill_centroidal_rates(kin)
    nv = kin.v.shape[0]
    for j in range(nv):
        diagonal[j] = acceleration_regularisation
    for j in range(nv, diagonal.shape[0]):
        diagonal[j] = force_regularisation
    for j in range(gradient.shape[0]):
        gradient[j] = 0.0
    row = 0
    for i in range(kernel_index.shape[0]):
        p = parameters[i]
        w = p[WEIGHT]
        if w == 0.0:
            continue
        d = dim[i]
        if diagonal_form[i]:
            J = scratch_rows[:d]
        else:
            J = rows[row : row + d]
        drift = scratch_drift[:d]
        command = scratch_command[:d]
        k = kernel_index[i]
        f = frame_slot[i]
{calls}
        if diagonal_form[i]:
            for a in range(d):
                for j in range(nv):
                    if J[a, j] != 0.0:
                        diagonal[j] += w * J[a, j] * J[a, j]
                        gradient[j] += w * J[a, j] * (drift[a] - command[a])
        else:
            s = np.sqrt(w)
            for a in range(d):
                residual[row + a] = drift[a] - command[a]
                sqrt_weight[row + a] = s
            row += d
    return row

"""


_compiled: dict[tuple[Callable[..., None], ...], Any] = {}


def evaluator(kernels: tuple[Callable[..., None], ...] | None = None) -> Any:
    """The compiled ``evaluate_tasks`` calling these kernels (default: every task class's).

    ``evaluate_tasks(q, v, com_position_in_world_m, centroidal_momentum_matrix,
    centroidal_momentum_matrix_derivative, table, acceleration_regularisation,
    force_regularisation) -> k`` (the tick's state, then the table's
    :class:`TaskTableArrays` as one StructRef, :func:`task_table_struct`) fills the
    table's centroidal rates and ``cost``
    (:class:`~armswing.wbc.solvers.reduced_qp.CostTerms`): the diagonal (the
    regularisations of qdd and F, then the diagonal tasks), the gradient, and the first
    ``k`` stacked rows (J unweighted, ``Jdot v - a_c``, ``sqrt(w)``) of the tasks of
    ``table.tasks`` (:class:`TaskArrays`) with a non-zero weight. (Composing
    :func:`~armswing.wbc.solvers.reduced_qp.tick_core` into the same compiled call saves
    about 1 us a tick and costs 6 s of compilation in every process: it is called apart.)
    """
    kernels = tuple(base.KERNELS) if kernels is None else kernels
    compiled = _compiled.get(kernels)
    if compiled is None:
        names = {f"kernel_{i}": kernel for i, kernel in enumerate(kernels)}
        calls = "\n".join(
            f"        {'if' if i == 0 else 'elif'} k == {i}:\n"
            f"            kernel_{i}(kin, p, f, TaskRows(J, drift, command))"
            for i in range(len(kernels))
        )
        namespace: dict[str, Any] = {
            "np": np,
            "WEIGHT": WEIGHT,
            "fill_centroidal_rates": fill_centroidal_rates,
            "TaskRows": TaskRows,
            **names,
        }
        exec(compile(_SOURCE.format(calls=calls), "<armswing evaluate_tasks>", "exec"), namespace)
        compiled = numba.njit(nogil=True)(namespace["evaluate_tasks"])
        _compiled[kernels] = compiled
    return compiled
