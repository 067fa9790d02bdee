"""The task base class: any task becomes a weighted least-squares cost on ``qdd``.

A task has a quantity ``y`` with ``ydot = J v`` and ``yddot = J qdd + Jdot v`` (the drift);
its PD law gives a commanded acceleration ``a_c``, and its cost is
``|J qdd + Jdot v - a_c|^2_W`` (the form of the paper's costs, eqs. 22-23, 30-31, 35-36).

Each task's math lives once, in the compiled function its class names as ``kernel``: it
writes the task's rows ``J``, ``Jdot v`` and ``a_c`` from the tick's
:class:`TaskKinematics` and the task's parameter row. The class's Python API
(:meth:`Task.jacobian`, :meth:`Task.drift`, :meth:`Task.commanded_acceleration`) calls that
function, and the compiled tick (:mod:`armswing.wbc.tasks.compose`) composes the same
functions; a new task is one module with its kernel and class, nothing else to edit.
"""

from __future__ import annotations

from abc import ABC
from collections.abc import Callable
from typing import ClassVar, Literal, NamedTuple

import numba
import numpy as np

from armswing.wbc.config import TaskGains
from armswing.wbc.state import RobotState

TaskKind = Literal["vector", "rotation", "rate"]

task_kernel = numba.njit(cache=True, nogil=True)
"""The decorator of a task kernel (compiled, cached on disk, reproducible: no fastmath)."""

# The parameter row every task starts with: [weight, kp, kd, references...].
WEIGHT, KP, KD = 0, 1, 2
REFERENCES = 3
"""Index of a task's first reference in its parameter row (each task module names the rest)."""


_BINDINGS = [0]
"""How many times any task has moved its parameters (:meth:`Task.bind_parameters`)."""


def bindings() -> int:
    """The count of parameter moves so far: a table whose tasks were all bound when the
    count was c is still bound while the count is c."""
    return _BINDINGS[0]


class TaskKinematics(NamedTuple):
    """What a task kernel reads: the robot quantities of one tick, in world axes.

    Every frame quantity is Pinocchio's (``getFrameJacobian``,
    ``getFrameClassicalAcceleration`` with ``LOCAL_WORLD_ALIGNED``, ``oMf``), for the frames
    of the tick's table, in the order of its slots (the feet in contact first).

    Attributes:
        q: Configuration (nq,).
        v: Generalised velocity (nv,).
        com_position_in_world_m: CoM (3,) [m].
        centroidal_momentum_matrix: A_g (6, nv), rows [linear; angular] about the CoM.
        centroidal_momentum_matrix_derivative: Adot_g (6, nv).
        centroidal_momentum: h_g = A_g v (6,), written by :func:`fill_centroidal_rates`.
        centroidal_drift: Adot_g v (6,), written by :func:`fill_centroidal_rates`.
        inverse_mass_1_kg: 1 / m [1/kg].
        frame_jacobians: (n_frames, 6, nv), rows [linear velocity of the origin; angular].
        frame_drifts: (n_frames, 6), classical acceleration of the origin at qdd = 0.
        frame_placements: (n_frames, 4, 4), placements in world.
    """

    q: np.ndarray
    v: np.ndarray
    com_position_in_world_m: np.ndarray
    centroidal_momentum_matrix: np.ndarray
    centroidal_momentum_matrix_derivative: np.ndarray
    centroidal_momentum: np.ndarray
    centroidal_drift: np.ndarray
    inverse_mass_1_kg: float
    frame_jacobians: np.ndarray
    frame_drifts: np.ndarray
    frame_placements: np.ndarray


class TaskRows(NamedTuple):
    """What a task kernel writes: its rows, unweighted, each (dim, ...).

    Attributes:
        jacobian: J (dim, nv), every entry written.
        drift: ``Jdot v`` (dim,).
        command: The commanded task acceleration ``a_c`` of the task's PD law (dim,).
    """

    jacobian: np.ndarray
    drift: np.ndarray
    command: np.ndarray


@task_kernel
def fill_centroidal_rates(kin: TaskKinematics) -> None:
    """``h_g = A_g v`` and ``Adot_g v`` into ``kin`` (eq. 20's momentum, eq. 21's drift)."""
    Ag = kin.centroidal_momentum_matrix
    dAg = kin.centroidal_momentum_matrix_derivative
    v = kin.v
    for a in range(6):
        s = 0.0
        d = 0.0
        for j in range(v.shape[0]):
            s += Ag[a, j] * v[j]
            d += dAg[a, j] * v[j]
        kin.centroidal_momentum[a] = s
        kin.centroidal_drift[a] = d


def state_kinematics(state: RobotState, frame_ids: list[int]) -> TaskKinematics:
    """The :class:`TaskKinematics` of ``state`` for these frames (new arrays)."""
    n = len(frame_ids)
    nv = state.robot.nv
    kin = TaskKinematics(
        q=state.q,
        v=state.v,
        com_position_in_world_m=state.com_position_in_world_m,
        centroidal_momentum_matrix=state.centroidal_momentum_matrix,
        centroidal_momentum_matrix_derivative=state.centroidal_momentum_matrix_derivative,
        centroidal_momentum=np.empty(6),
        centroidal_drift=np.empty(6),
        inverse_mass_1_kg=1.0 / state.robot.mass_kg,
        frame_jacobians=np.empty((n, 6, nv)),
        frame_drifts=np.empty((n, 6)),
        frame_placements=np.empty((n, 4, 4)),
    )
    state.fill_frames(frame_ids, kin.frame_jacobians, kin.frame_drifts, kin.frame_placements)
    fill_centroidal_rates(kin)
    return kin


KernelFunction = Callable[..., None]
"""``kernel(kin, p, frame, out)``: writes the task's rows into ``out`` (see :class:`Task`)."""

KERNELS: list[KernelFunction] = []
"""Every task kernel, in the order the task classes defining them were made (the compiled
tick is composed of these; :func:`armswing.wbc.tasks.compose.evaluator`)."""


class Task(ABC):
    """One task of the whole-body controller.

    A subclass names its compiled ``kernel``, with the signature
    ``kernel(kin, p, frame, out)``: from ``kin`` (:class:`TaskKinematics`), its parameter
    row ``p`` (:attr:`parameters`) and its frame's slot ``frame`` in ``kin`` (-1: none), it
    writes every entry of ``out`` (:class:`TaskRows`: J, ``Jdot v`` and ``a_c``). Work the kernel cannot do compiled (Pinocchio's ``log3``)
    goes in :meth:`prepare`, which writes into ``p``.

    Attributes:
        name: Short name, used in logs.
        dim: Number of rows of the task.
        gains: Weight and PD gains.
        kind: What :meth:`value` returns: ``"vector"`` (a point or joint vector, ``ydot = J v``),
            ``"rotation"`` (a (3, 3) rotation to world, world angular velocity ``= J v``) or
            ``"rate"`` (no position: the task quantity is itself ``J v``, e.g. a momentum).
        frame_id: The Pinocchio frame the kernel reads (-1: none).
        diagonal: Whether J is a selection of velocity columns, so that ``J'WJ`` is diagonal
            and the tick adds the cost to the QP's diagonal instead of stacking rows.
    """

    name: str = "task"
    dim: int = 0
    kind: TaskKind = "vector"
    frame_id: int = -1
    diagonal: ClassVar[bool] = False
    kernel: ClassVar[KernelFunction]
    kernel_index: ClassVar[int]
    """Position of :attr:`kernel` in :data:`KERNELS` (set when the class is made)."""
    parameter_width: int = REFERENCES  # length of the parameters (a joint task sets its own)

    def __init_subclass__(cls, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        if "kernel" in cls.__dict__:
            kernel = cls.__dict__["kernel"]
            kernel = kernel.__func__ if isinstance(kernel, staticmethod) else kernel
            cls.kernel = staticmethod(kernel)
            if kernel not in KERNELS:
                KERNELS.append(kernel)
            cls.kernel_index = KERNELS.index(kernel)

    def __init__(self, gains: TaskGains) -> None:
        if not hasattr(type(self), "kernel"):
            raise TypeError(
                f"{type(self).__name__} names no kernel: set `kernel = <compiled function>` "
                "(see armswing.wbc.tasks.base.Task)"
            )
        # [weight, kp, kd, references...]: the task's numbers in one array, which the
        # compiled tick reads in place (see bind_parameters).
        self._parameters = np.zeros(self.parameter_width)
        self.gains = gains

    @property
    def gains(self) -> TaskGains:
        """Weight and PD gains."""
        return self._gains

    @gains.setter
    def gains(self, gains: TaskGains) -> None:
        self._gains = gains
        self._parameters[WEIGHT] = gains.weight
        self._parameters[KP] = gains.kp
        self._parameters[KD] = gains.kd

    @property
    def parameters(self) -> np.ndarray:
        """``[weight, kp, kd, references...]`` (see each task's ``set_reference``)."""
        return self._parameters

    def bind_parameters(self, row: np.ndarray) -> np.ndarray:
        """Move the parameters into ``row`` (a view the caller keeps) and return the view.

        From then on the task writes its references there, so a table of tasks is read by
        the compiled tick without any copy per tick.
        """
        view = row[: self._parameters.shape[0]]
        view[:] = self._parameters
        self._parameters = view
        _BINDINGS[0] += 1
        return view

    def prepare(self, state: RobotState) -> None:  # noqa: B027 (a hook: most tasks need none)
        """Write into the parameters what the kernel needs and cannot compute compiled.

        Called once per tick before the kernel, only for classes that override it; it must
        depend on the state alone (calling it twice changes nothing).
        """

    def rows(self, state: RobotState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(J (dim, nv), Jdot v (dim,), a_c (dim,))``: the task's kernel at ``state``."""
        self.prepare(state)
        frames = [self.frame_id] if self.frame_id >= 0 else []
        kin = state_kinematics(state, frames)
        out = TaskRows(np.zeros((self.dim, state.robot.nv)), np.empty(self.dim), np.empty(self.dim))
        type(self).kernel(kin, self._parameters, 0 if frames else -1, out)
        return out.jacobian, out.drift, out.command

    def jacobian(self, state: RobotState) -> np.ndarray:
        """Task Jacobian J, shape (dim, nv)."""
        return self.rows(state)[0]

    def drift(self, state: RobotState) -> np.ndarray:
        """Drift term Jdot v, shape (dim,)."""
        return self.rows(state)[1]

    def commanded_acceleration(self, state: RobotState) -> np.ndarray:
        """Commanded task acceleration a_c of the task's PD law, shape (dim,)."""
        return self.rows(state)[2]

    def value(self, state: RobotState) -> np.ndarray | None:
        """Task quantity y (see :attr:`kind`); None for rate tasks."""
        return None

    def velocity(self, state: RobotState) -> np.ndarray:
        """Task velocity ``J v``, shape (dim,)."""
        return self.jacobian(state) @ state.v

    def acceleration_error(self, state: RobotState, qdd: np.ndarray) -> np.ndarray:
        """``J qdd + Jdot v - a_c``, the residual the cost weighs, shape (dim,)."""
        J, drift, command = self.rows(state)
        return J @ qdd + drift - command

    def add_cost(self, state: RobotState, hessian: np.ndarray, gradient: np.ndarray) -> None:
        """Add ``w |J qdd + Jdot v - a_c|^2`` (halved) to a QP cost ``0.5 x'Hx + g'x`` in qdd.

        This is the form of every cost of the paper: eq. (22) and eq. (23) in the jumping
        phase, eq. (30) and eq. (31) in flight, eq. (35) and eq. (36) in the landing phase.
        The compiled tick adds the same cost (:mod:`armswing.wbc.tasks.compose`).

        Args:
            state: The robot state of this tick.
            hessian: (nv, nv) block of the QP Hessian on qdd, updated in place.
            gradient: (nv,) block of the QP gradient on qdd, updated in place.
        """
        w = self.gains.weight
        if w == 0.0:
            return
        J, drift, command = self.rows(state)
        hessian += w * (J.T @ J)
        gradient += w * (J.T @ (drift - command))
