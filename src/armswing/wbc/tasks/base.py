"""The task base class: any task becomes a weighted least-squares cost on ``qdd``.

A task has a quantity ``y`` with ``ydot = J v`` and ``yddot = J qdd + Jdot v`` (the drift);
its PD law gives a commanded acceleration ``a_c``, and its cost is
``|J qdd + Jdot v - a_c|^2_W`` (the form of the paper's costs, eqs. 22-23, 30-31, 35-36).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Literal

import numpy as np

from armswing.wbc.config import TaskGains
from armswing.wbc.state import RobotState

TaskKind = Literal["vector", "rotation", "rate"]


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

    def __init__(self, gains: TaskGains) -> None:
        self.gains = gains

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
