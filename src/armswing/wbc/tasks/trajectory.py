"""Tasks that track a whole-body plan: the centroidal angular momentum and the joints'
trajectories.

Not in the paper: the paper's controller tracks an F-SLIP plan (a CoM and a flywheel), so
its tasks take a point and one momentum. A whole-body plan (:mod:`armswing.wholebody`) gives
the full centroidal momentum and every joint's trajectory; these two tasks track them with
feed-forward, so that the QP follows the optimum's arm swing rather than its own.
"""

from __future__ import annotations

import numpy as np

from armswing.errors import ConfigError
from armswing.robot.info import ANGULAR_ROWS, BASE_NQ, BASE_NV
from armswing.wbc.config import TaskGains
from armswing.wbc.state import RobotState
from armswing.wbc.tasks.base import KD, KP, REFERENCES, Task, TaskKinematics, TaskRows, task_kernel
from armswing.wbc.tasks.posture import checked_joint_mask, select_joint_row

ANGULAR = ANGULAR_ROWS.start  # first angular row of A_g

# The centroidal angular momentum task's parameter row: [weight, kp, kd, kdot_d (3), k_d (3)].
MOMENTUM_RATE = REFERENCES
MOMENTUM = MOMENTUM_RATE + 3


@task_kernel
def angular_momentum_rows(kin: TaskKinematics, p: np.ndarray, frame: int, out: TaskRows) -> None:
    """The three rows ``kdot_g = A_k qdd + Adot_k v`` (the angular rows of ``A_g``, about the
    CoM, world axes) and the commanded rate ``kdot_d + kd (k_d - k_g)`` [N m]."""
    Ag = kin.centroidal_momentum_matrix
    for a in range(3):
        for j in range(kin.v.shape[0]):
            out.jacobian[a, j] = Ag[ANGULAR + a, j]
        out.drift[a] = kin.centroidal_drift[ANGULAR + a]
        out.command[a] = p[MOMENTUM_RATE + a] + p[KD] * (
            p[MOMENTUM + a] - kin.centroidal_momentum[ANGULAR + a]
        )


class CentroidalAngularMomentumTask(Task):
    """Drive the centroidal angular momentum ``k_g`` (the angular rows of ``h_g = A_g v``).

    The whole-body analogue of the paper's attitude task (eqs. 20-21), over the three axes:
    ``kdot_g = A_k qdd + Adot_k v`` driven to ``kdot_d + kd (k_d - k_g)``, with ``kdot_d``
    the plan's rate (the moment of its contact forces about the CoM) and ``k_d`` its
    momentum (the pitch axis; roll and yaw 0 for a sagittal plan). The linear rows of the
    centroidal momentum are the CoM's (``p = m cdot``, ``pdot = m cddot``): a whole-body plan
    tracks them through the CoM task with the plan's velocity and acceleration.

    Attributes:
        rate_nm: Reference rate kdot_d (3,) [N m].
        momentum_nms: Reference momentum k_d (3,) [N m s].
    """

    name = "angular_momentum"
    dim = 3
    kind = "rate"
    kernel = angular_momentum_rows
    parameter_width = MOMENTUM + 3

    @property
    def rate_nm(self) -> np.ndarray:
        return self._parameters[MOMENTUM_RATE:MOMENTUM].copy()

    @property
    def momentum_nms(self) -> np.ndarray:
        return self._parameters[MOMENTUM : MOMENTUM + 3].copy()

    def set_reference(self, rate_nm: np.ndarray, momentum_nms: np.ndarray) -> None:
        """Set kdot_d (3,) [N m] and k_d (3,) [N m s], world axes."""
        self._parameters[MOMENTUM_RATE:MOMENTUM] = _three(rate_nm, "rate")
        self._parameters[MOMENTUM : MOMENTUM + 3] = _three(momentum_nms, "momentum")


def _three(values: np.ndarray, what: str) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.shape != (3,):
        raise ConfigError(
            f"centroidal angular momentum {what} must have shape (3,) (x, y, z), got {array.shape}"
        )
    return array


# The joint trajectory task's parameter row:
# [weight, kp, kd, q_d (nu), qdot_d (nu), qddot_d (nu), mask (nu)].
TRAJECTORY_POSITIONS = REFERENCES
N_TRAJECTORY_BLOCKS = 4


@task_kernel
def joint_trajectory_rows(kin: TaskKinematics, p: np.ndarray, frame: int, out: TaskRows) -> None:
    """One row per selected joint: ``J`` selects its velocity column, the drift is 0 and
    ``qddot_c = qddot_d + K_P (q_d - q) + K_D (qdot_d - qdot)`` [rad/s^2]."""
    nu = kin.v.shape[0] - BASE_NV
    velocities = TRAJECTORY_POSITIONS + nu
    accelerations = velocities + nu
    mask = accelerations + nu
    kp, kd = p[KP], p[KD]
    row = 0
    for j in range(nu):
        if p[mask + j] != 0.0:
            select_joint_row(out, row, kin.v.shape[0], BASE_NV + j)
            out.command[row] = (
                p[accelerations + j]
                + kp * (p[TRAJECTORY_POSITIONS + j] - kin.q[BASE_NQ + j])
                + kd * (p[velocities + j] - kin.v[BASE_NV + j])
            )
            row += 1


class JointTrajectoryTask(Task):
    """PD with feed-forward on a subset of joints:
    ``qddot_c = qddot_d + K_P (q_d - q) + K_D (qdot_d - qdot)``.

    Tracks a whole-body plan's joint trajectories (the arms' swing, or every joint as a
    posture reference that moves).

    Attributes:
        joint_mask: (nu,) boolean mask of the joints the task acts on.
    """

    name = "joint_trajectory"
    kernel = joint_trajectory_rows
    diagonal = True

    def __init__(self, gains: TaskGains, nv: int, joint_mask: np.ndarray) -> None:
        mask, nu = checked_joint_mask(joint_mask, nv, "joint trajectory")
        self.parameter_width = TRAJECTORY_POSITIONS + N_TRAJECTORY_BLOCKS * nu
        super().__init__(gains)
        self._nu = nu
        self._parameters[TRAJECTORY_POSITIONS + 3 * nu :] = mask
        self.joint_mask = mask
        self._joint_idx = np.flatnonzero(mask)
        self.velocity_indices = BASE_NV + self._joint_idx
        self.dim = int(mask.sum())

    def set_reference(
        self,
        positions_rad: np.ndarray,
        velocities_rad_s: np.ndarray | None = None,
        accelerations_rad_s2: np.ndarray | None = None,
    ) -> None:
        """Set the reference from full (nu,) vectors [rad, rad/s, rad/s^2] (missing: 0)."""
        nu = self._nu
        blocks = (positions_rad, velocities_rad_s, accelerations_rad_s2)
        for k, values in enumerate(blocks):
            start = TRAJECTORY_POSITIONS + k * nu
            if values is None:
                self._parameters[start : start + nu] = 0.0
                continue
            array = np.asarray(values, dtype=float)
            if array.shape != (nu,):
                raise ConfigError(
                    f"joint trajectory reference must have shape ({nu},), got {array.shape}"
                )
            self._parameters[start : start + nu] = np.where(self.joint_mask, array, 0.0)

    def value(self, state: RobotState) -> np.ndarray:
        return state.joint_positions_rad[self._joint_idx]
