"""Attitude rotation control task: the pitch centroidal angular momentum rate, eqs. (20)-(21)."""

from __future__ import annotations

import numpy as np

from armswing.wbc.state import RobotState
from armswing.wbc.tasks.base import KERNEL_CENTROIDAL_ROW, Task

PITCH_ANGULAR_ROW = 4  # row of the pitch (y) angular momentum in A_g = [linear; angular]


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
    kernel_kind = KERNEL_CENTROIDAL_ROW
    parameter_width = 5  # weight, kp, kd, hdot_d, h_d

    @property
    def rate_nm(self) -> float:
        return float(self._parameters[3])

    @property
    def momentum_nms(self) -> float:
        return float(self._parameters[4])

    def set_reference(self, rate_nm: float = 0.0, momentum_nms: float = 0.0) -> None:
        """Set hdot_d [N m] and h_d [N m s]."""
        self._parameters[3] = rate_nm
        self._parameters[4] = momentum_nms

    def kernel_flag(self) -> int:
        return PITCH_ANGULAR_ROW

    def momentum(self, state: RobotState) -> float:
        """Pitch centroidal angular momentum h_r [N m s] (eq. 20)."""
        return float(state.centroidal_momentum[PITCH_ANGULAR_ROW])

    def jacobian(self, state: RobotState) -> np.ndarray:
        return state.centroidal_momentum_matrix[PITCH_ANGULAR_ROW : PITCH_ANGULAR_ROW + 1]

    def drift(self, state: RobotState) -> np.ndarray:
        return state.centroidal_drift[PITCH_ANGULAR_ROW : PITCH_ANGULAR_ROW + 1]

    def commanded_acceleration(self, state: RobotState) -> np.ndarray:
        """``hdot_d + kd (h_d - h_r)`` [N m]; the paper's eq. (21) target is hdot_d = 0, kd = 0."""
        return np.array([self.rate_nm + self.gains.kd * (self.momentum_nms - self.momentum(state))])
