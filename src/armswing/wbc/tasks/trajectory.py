"""Tasks that track a whole-body plan: the centroidal momentum and the joints' trajectories.

Not in the paper: the paper's controller tracks an F-SLIP plan (a CoM and a flywheel), so
its tasks take a point and one momentum. A whole-body plan (:mod:`armswing.wholebody`) gives
the full centroidal momentum and every joint's trajectory; these two tasks track them with
feed-forward, so that the QP follows the optimum's arm swing rather than its own.
"""

from __future__ import annotations

import numpy as np

from armswing.errors import ConfigError
from armswing.robot.info import BASE_NQ, BASE_NV
from armswing.wbc.config import TaskGains
from armswing.wbc.state import RobotState
from armswing.wbc.tasks.base import KD, KP, REFERENCES, Task, TaskKinematics, TaskRows, task_kernel

# The centroidal momentum task's parameter row: [weight, kp, kd, hdot_d (6), h_d (6)].
MOMENTUM_RATE = REFERENCES
MOMENTUM = MOMENTUM_RATE + 6


@task_kernel
def centroidal_momentum_rows(kin: TaskKinematics, p: np.ndarray, frame: int, out: TaskRows) -> None:
    """The six rows ``hdot_g = A_g qdd + Adot_g v`` (linear [N], angular [N m] about the
    CoM, world axes) and the commanded rate ``hdot_d + kd (h_d - h_g)``."""
    Ag = kin.centroidal_momentum_matrix
    for a in range(6):
        for j in range(kin.v.shape[0]):
            out.jacobian[a, j] = Ag[a, j]
        out.drift[a] = kin.centroidal_drift[a]
        out.command[a] = p[MOMENTUM_RATE + a] + p[KD] * (
            p[MOMENTUM + a] - kin.centroidal_momentum[a]
        )


class CentroidalMomentumTask(Task):
    """Drive the centroidal momentum ``h_g = A_g v`` (linear; angular about the CoM).

    The whole-body analogue of the paper's attitude task (eqs. 20-21), over all six rows:
    ``hdot_g = A_g qdd + Adot_g v`` driven to ``hdot_d + kd (h_d - h_g)``, with ``hdot_d``
    the plan's rate of change of momentum (its net contact wrench less gravity) and ``h_d``
    its momentum.

    Attributes:
        rate: Reference rate hdot_d (6,) [N; N m].
        momentum: Reference momentum h_d (6,) [N s; N m s].
    """

    name = "centroidal_momentum"
    dim = 6
    kind = "rate"
    kernel = centroidal_momentum_rows
    parameter_width = MOMENTUM + 6

    @property
    def rate(self) -> np.ndarray:
        return self._parameters[MOMENTUM_RATE:MOMENTUM].copy()

    @property
    def momentum(self) -> np.ndarray:
        return self._parameters[MOMENTUM : MOMENTUM + 6].copy()

    def set_reference(self, rate: np.ndarray, momentum: np.ndarray) -> None:
        """Set hdot_d (6,) [N; N m] and h_d (6,) [N s; N m s], rows [linear; angular]."""
        self._parameters[MOMENTUM_RATE:MOMENTUM] = _six(rate, "rate")
        self._parameters[MOMENTUM : MOMENTUM + 6] = _six(momentum, "momentum")


def _six(values: np.ndarray, what: str) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.shape != (6,):
        raise ConfigError(
            f"centroidal momentum {what} must have shape (6,) (linear; angular), got {array.shape}"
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
            for c in range(kin.v.shape[0]):
                out.jacobian[row, c] = 0.0
            out.jacobian[row, BASE_NV + j] = 1.0
            out.drift[row] = 0.0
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
        mask = np.asarray(joint_mask, dtype=bool)
        nu = nv - BASE_NV
        if mask.shape != (nu,) or not mask.any():
            raise ConfigError(
                f"joint trajectory mask must be a non-empty boolean (nu,) = ({nu},) array, "
                f"got shape {mask.shape} with {int(mask.sum())} joints"
            )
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
