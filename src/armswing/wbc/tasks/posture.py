"""Joint-space tasks: the posture task (not in the paper; an extra of the ``armswing`` profile)."""

from __future__ import annotations

import numpy as np

from armswing.errors import ConfigError
from armswing.robot.info import BASE_NV
from armswing.wbc.config import TaskGains
from armswing.wbc.state import RobotState
from armswing.wbc.tasks.base import KERNEL_JOINTS, Task


class JointTask(Task):
    """PD on a subset of joint angles: ``qddot_c = K_P (q_d - q) + K_D (0 - qdot)``.

    Not in the paper: a low-weight regularisation that makes the QP's joint-space solution
    unique (redundant DoF, e.g. the arms when no task uses them).

    Attributes:
        joint_mask: (nu,) boolean mask of the joints the task acts on.
        positions_rad: Reference angles (n_selected,).
    """

    name = "joints"
    kernel_kind = KERNEL_JOINTS

    def __init__(self, gains: TaskGains, nv: int, joint_mask: np.ndarray) -> None:
        mask = np.asarray(joint_mask, dtype=bool)
        nu = nv - BASE_NV
        if mask.shape != (nu,) or not mask.any():
            raise ConfigError(
                f"joint task mask must be a non-empty boolean (nu,) = ({nu},) array, "
                f"got shape {mask.shape} with {int(mask.sum())} joints"
            )
        self.parameter_width = 3 + 2 * nu  # weight, kp, kd, q_d (nu), mask (nu)
        super().__init__(gains)
        self._nu = nu
        self._parameters[3 + nu :] = mask
        self.joint_mask = mask
        self._joint_idx = np.flatnonzero(mask)
        self.velocity_indices = BASE_NV + self._joint_idx  # columns of J in v
        self.dim = int(mask.sum())
        self._J = np.zeros((self.dim, nv))
        self._J[np.arange(self.dim), BASE_NV + self._joint_idx] = 1.0
        self._drift = np.zeros(self.dim)

    @property
    def positions_rad(self) -> np.ndarray:
        """Reference angles of the selected joints (n_selected,)."""
        return self._parameters[3 : 3 + self._nu][self._joint_idx]

    def set_reference(self, joint_positions_rad: np.ndarray) -> None:
        """Set the reference from a full (nu,) vector of joint angles [rad]."""
        q = np.asarray(joint_positions_rad, dtype=float)
        self._parameters[3 : 3 + self._nu] = np.where(self.joint_mask, q, 0.0)

    def value(self, state: RobotState) -> np.ndarray:
        return state.joint_positions_rad[self._joint_idx]

    def jacobian(self, state: RobotState) -> np.ndarray:
        return self._J

    def drift(self, state: RobotState) -> np.ndarray:
        return self._drift

    def commanded_acceleration(self, state: RobotState) -> np.ndarray:
        g = self.gains
        return (
            g.kp * (self.positions_rad - self.value(state)) - g.kd * state.v[self.velocity_indices]
        )

    def add_cost(self, state: RobotState, hessian: np.ndarray, gradient: np.ndarray) -> None:
        """As :meth:`Task.add_cost`, exploiting that J is a selection matrix."""
        w = self.gains.weight
        if w == 0.0:
            return
        idx = self.velocity_indices
        hessian[idx, idx] += w
        gradient[idx] -= w * self.commanded_acceleration(state)


class PostureTask(JointTask):
    """Low-weight regularisation of all joints towards a reference posture."""

    name = "posture"

    def __init__(self, gains: TaskGains, nv: int) -> None:
        super().__init__(gains, nv, np.ones(nv - BASE_NV, dtype=bool))
