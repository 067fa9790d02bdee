"""Attitude rotation control task: the pitch centroidal angular momentum rate, eqs. (20)-(21)."""

from __future__ import annotations

import numpy as np

from armswing.robot.info import ANGULAR_PITCH_ROW
from armswing.wbc.state import RobotState
from armswing.wbc.tasks.base import KD, REFERENCES, Task, TaskKinematics, TaskRows, task_kernel

# The references in the parameter row: hdot_d [N m], h_d [N m s].
RATE = REFERENCES
MOMENTUM = RATE + 1


@task_kernel
def pitch_momentum_rows(kin: TaskKinematics, p: np.ndarray, frame: int, out: TaskRows) -> None:
    """The attitude rotation task's row: ``A_r`` of eq. (20) (``h_r = A_r v``, the pitch row of
    A_g), its drift ``Adot_r v`` of eq. (21), and the commanded rate ``hdot_d + kd (h_d - h_r)``
    [N m] (the paper's eq. (21) drives ``hdot_r`` to 0: ``hdot_d = 0``, ``kd = 0``)."""
    Ag = kin.centroidal_momentum_matrix
    for j in range(kin.v.shape[0]):
        out.jacobian[0, j] = Ag[ANGULAR_PITCH_ROW, j]
    out.drift[0] = kin.centroidal_drift[ANGULAR_PITCH_ROW]
    out.command[0] = p[RATE] + p[KD] * (p[MOMENTUM] - kin.centroidal_momentum[ANGULAR_PITCH_ROW])


class CentroidalPitchMomentumTask(Task):
    """Drive the rate of the pitch centroidal angular momentum (eqs. 20-21, cost 23).

    ``h_r = A_r v`` (20) with ``A_r`` the pitch row of the centroidal momentum matrix, and
    ``hdot_r = A_r qdd + Adot_r v`` (21). The paper drives ``hdot_r`` to 0: that is the default
    reference. As an option (``WbcConfig.track_planned_momentum_rate``) the controller sets
    the reference rate to the planned F-SLIP flywheel torque (eq. 3) and momentum; with the
    gain ``kd`` the commanded rate is ``hdot_d + kd (h_d - h)``.

    Attributes:
        rate_nm: Reference rate hdot_d [N m].
        momentum_nms: Reference momentum h_d [N m s] (used only when ``kd > 0``).
    """

    name = "pitch_momentum"
    dim = 1
    kind = "rate"
    kernel = pitch_momentum_rows
    parameter_width = MOMENTUM + 1

    @property
    def rate_nm(self) -> float:
        return float(self._parameters[RATE])

    @property
    def momentum_nms(self) -> float:
        return float(self._parameters[MOMENTUM])

    def set_reference(self, rate_nm: float = 0.0, momentum_nms: float = 0.0) -> None:
        """Set hdot_d [N m] and h_d [N m s]."""
        self._parameters[RATE] = rate_nm
        self._parameters[MOMENTUM] = momentum_nms

    def momentum(self, state: RobotState) -> float:
        """Pitch centroidal angular momentum h_r [N m s] (eq. 20)."""
        return float(state.centroidal_momentum[ANGULAR_PITCH_ROW])
