"""Joint-space tasks: the posture task (not in the paper; an extra of the ``armswing`` profile)."""

from __future__ import annotations

import numpy as np

from armswing.errors import ConfigError
from armswing.robot.info import BASE_NQ, BASE_NV
from armswing.wbc.config import TaskGains
from armswing.wbc.state import RobotState
from armswing.wbc.tasks.base import KD, KP, REFERENCES, Task, TaskKinematics, TaskRows, task_kernel

# The parameter row: [weight, kp, kd, q_d (nu), mask (nu)].
POSITIONS = REFERENCES


def checked_joint_mask(joint_mask: np.ndarray, nv: int, what: str) -> tuple[np.ndarray, int]:
    """``(mask, nu)``: ``joint_mask`` as a boolean array, checked to be a non-empty (nu,)
    mask of a robot with ``nv`` velocities; else a one-line :class:`ConfigError`."""
    mask = np.asarray(joint_mask, dtype=bool)
    nu = nv - BASE_NV
    if mask.shape != (nu,) or not mask.any():
        raise ConfigError(
            f"{what} mask must be a non-empty boolean (nu,) = ({nu},) array, "
            f"got shape {mask.shape} with {int(mask.sum())} joints"
        )
    return mask, nu


@task_kernel
def select_joint_row(out: TaskRows, row: int, nv: int, column: int) -> None:
    """Row ``row`` of ``out`` selects the velocity ``column``: ``J`` a unit row, no drift."""
    for c in range(nv):
        out.jacobian[row, c] = 0.0
    out.jacobian[row, column] = 1.0
    out.drift[row] = 0.0


@task_kernel
def joint_rows(kin: TaskKinematics, p: np.ndarray, frame: int, out: TaskRows) -> None:
    """A joint task's rows, one per selected joint: ``J`` selects its velocity column, the
    drift is 0 and ``qddot_c = K_P (q_d - q) + K_D (0 - qdot)`` [rad/s^2]."""
    nu = kin.v.shape[0] - BASE_NV
    mask = POSITIONS + nu
    kp, kd = p[KP], p[KD]
    row = 0
    for j in range(nu):
        if p[mask + j] != 0.0:
            select_joint_row(out, row, kin.v.shape[0], BASE_NV + j)
            out.command[row] = (
                kp * (p[POSITIONS + j] - kin.q[BASE_NQ + j]) - kd * kin.v[BASE_NV + j]
            )
            row += 1


class JointTask(Task):
    """PD on a subset of joint angles: ``qddot_c = K_P (q_d - q) + K_D (0 - qdot)``.

    Not in the paper: a low-weight regularisation that makes the QP's joint-space solution
    unique (redundant DoF, e.g. the arms when no task uses them).

    Attributes:
        joint_mask: (nu,) boolean mask of the joints the task acts on.
        positions_rad: Reference angles (n_selected,).
    """

    name = "joints"
    kernel = joint_rows
    diagonal = True

    def __init__(self, gains: TaskGains, nv: int, joint_mask: np.ndarray) -> None:
        mask, nu = checked_joint_mask(joint_mask, nv, "joint task")
        self.parameter_width = POSITIONS + 2 * nu
        super().__init__(gains)
        self._nu = nu
        self._parameters[POSITIONS + nu :] = mask
        self.joint_mask = mask
        self._all_joints = bool(mask.all())
        self._joint_idx = np.flatnonzero(mask)
        self.velocity_indices = BASE_NV + self._joint_idx  # columns of J in v
        self.dim = int(mask.sum())

    @property
    def positions_rad(self) -> np.ndarray:
        """Reference angles of the selected joints (n_selected,)."""
        return self._parameters[POSITIONS : POSITIONS + self._nu][self._joint_idx]

    def set_reference(self, joint_positions_rad: np.ndarray) -> None:
        """Set the reference from a full (nu,) vector of joint angles [rad]."""
        q = np.asarray(joint_positions_rad, dtype=float)
        if self._all_joints:
            self._parameters[POSITIONS : POSITIONS + self._nu] = q
        else:
            self._parameters[POSITIONS : POSITIONS + self._nu] = np.where(self.joint_mask, q, 0.0)

    def value(self, state: RobotState) -> np.ndarray:
        return state.joint_positions_rad[self._joint_idx]


class PostureTask(JointTask):
    """Low-weight regularisation of all joints towards a reference posture."""

    name = "posture"

    def __init__(self, gains: TaskGains, nv: int) -> None:
        super().__init__(gains, nv, np.ones(nv - BASE_NV, dtype=bool))
