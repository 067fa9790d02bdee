"""The task base class: any task becomes a weighted least-squares cost on ``qdd``.

A task has a quantity ``y`` with ``ydot = J v`` and ``yddot = J qdd + Jdot v`` (the drift);
its PD law gives a commanded acceleration ``a_c``, and its cost is
``|J qdd + Jdot v - a_c|^2_W`` (the form of the paper's costs, eqs. 22-23, 30-31, 35-36).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar, Literal

import numpy as np

from armswing.wbc.config import TaskGains
from armswing.wbc.state import RobotState

TaskKind = Literal["vector", "rotation", "rate"]

# Kinds the compiled tick knows (armswing.wbc.kernels evaluates each as its class does).
KERNEL_PYTHON = -1
KERNEL_COM = 0
KERNEL_CENTROIDAL_ROW = 1
KERNEL_FRAME_POINT = 2
KERNEL_FRAME_ORIENTATION = 3
KERNEL_JOINTS = 4


class Task(ABC):
    """One task of the whole-body controller.

    Attributes:
        name: Short name, used in logs.
        dim: Number of rows of the task.
        gains: Weight and PD gains.
        kind: What :meth:`value` returns: ``"vector"`` (a point or joint vector, ``ydot = J v``),
            ``"rotation"`` (a (3, 3) rotation to world, world angular velocity ``= J v``) or
            ``"rate"`` (no position: the task quantity is itself ``J v``, e.g. a momentum).
    """

    name: str = "task"
    dim: int = 0
    kind: TaskKind = "vector"
    kernel_kind: ClassVar[int] = KERNEL_PYTHON
    """How the compiled tick evaluates the task (:mod:`armswing.wbc.kernels`); a task left
    at ``KERNEL_PYTHON`` is evaluated through :meth:`jacobian`, :meth:`drift` and
    :meth:`commanded_acceleration`."""
    parameter_width: int = 3  # length of the parameters (a joint task sets its own)

    def __init__(self, gains: TaskGains) -> None:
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
        self._parameters[:3] = (gains.weight, gains.kp, gains.kd)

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
        return view

    def kernel_frame_id(self) -> int:
        """The Pinocchio frame the compiled tick must provide for this task (-1: none)."""
        return -1

    def kernel_flag(self) -> int:
        """A kind-specific integer for the compiled tick (e.g. a row index)."""
        return 0

    @abstractmethod
    def jacobian(self, state: RobotState) -> np.ndarray:
        """Task Jacobian J, shape (dim, nv)."""

    @abstractmethod
    def drift(self, state: RobotState) -> np.ndarray:
        """Drift term Jdot v, shape (dim,)."""

    @abstractmethod
    def commanded_acceleration(self, state: RobotState) -> np.ndarray:
        """Commanded task acceleration a_c of the task's PD law, shape (dim,)."""

    def value(self, state: RobotState) -> np.ndarray | None:
        """Task quantity y (see :attr:`kind`); None for rate tasks."""
        return None

    def velocity(self, state: RobotState) -> np.ndarray:
        """Task velocity ``J v``, shape (dim,)."""
        return self.jacobian(state) @ state.v

    def acceleration_error(self, state: RobotState, qdd: np.ndarray) -> np.ndarray:
        """``J qdd + Jdot v - a_c``, the residual the cost weighs, shape (dim,)."""
        return self.jacobian(state) @ qdd + self.drift(state) - self.commanded_acceleration(state)

    def add_cost(self, state: RobotState, hessian: np.ndarray, gradient: np.ndarray) -> None:
        """Add ``w |J qdd + Jdot v - a_c|^2`` (halved) to a QP cost ``0.5 x'Hx + g'x`` in qdd.

        This is the form of every cost of the paper: eq. (22) and eq. (23) in the jumping
        phase, eq. (30) and eq. (31) in flight, eq. (35) and eq. (36) in the landing phase.

        Args:
            state: The robot state of this tick.
            hessian: (nv, nv) block of the QP Hessian on qdd, updated in place.
            gradient: (nv,) block of the QP gradient on qdd, updated in place.
        """
        w = self.gains.weight
        if w == 0.0:
            return
        J = self.jacobian(state)
        r = self.drift(state) - self.commanded_acceleration(state)
        hessian += w * (J.T @ J)
        gradient += w * (J.T @ r)


_KERNEL_METHODS = (
    "jacobian",
    "drift",
    "commanded_acceleration",
    "value",
    "velocity",
    "add_cost",
    "kernel_frame_id",
    "kernel_flag",
    "error_in_world_rad",  # orientation tasks
    "momentum",  # centroidal momentum tasks
)


def kernel_kind_of(task: Task) -> int:
    """The kind the compiled tick may evaluate ``task`` as, or ``KERNEL_PYTHON``.

    A subclass that changes how its kind's class computes the task (a method of
    ``_KERNEL_METHODS`` overridden below the class that declares ``kernel_kind``) is
    evaluated in Python, through its own methods.
    """
    cls = type(task)
    if cls.kernel_kind == KERNEL_PYTHON:
        return KERNEL_PYTHON
    owner = next(c for c in cls.__mro__ if "kernel_kind" in c.__dict__)
    for name in _KERNEL_METHODS:
        if getattr(cls, name, None) is not getattr(owner, name, None):
            return KERNEL_PYTHON
    return cls.kernel_kind
