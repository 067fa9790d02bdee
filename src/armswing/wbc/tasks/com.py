"""CoM trajectory tracking task, eqs. (17)-(19)."""

from __future__ import annotations

import numpy as np

from armswing.wbc.state import RobotState
from armswing.wbc.tasks.base import KERNEL_COM, Task


class ComTask(Task):
    """Track a CoM trajectory (paper eqs. 17-19, costs 22 and 35).

    ``pdot = J_p v`` (17), ``pddot = J_p qdd + Jdot_p v`` (18) and the commanded CoM
    acceleration ``pddot_c = pddot_d + K_D (pdot_d - pdot) + K_P (p_d - p)`` (19), all in world.

    Attributes:
        position_in_world_m, velocity_in_world_m_s, acceleration_in_world_m_s2: Reference
            p_d, pdot_d, pddot_d, each (3,).
    """

    name = "com"
    dim = 3
    kernel_kind = KERNEL_COM
    parameter_width = 12  # weight, kp, kd, p_d, pdot_d, pddot_d

    @property
    def position_in_world_m(self) -> np.ndarray:
        return self._parameters[3:6]

    @property
    def velocity_in_world_m_s(self) -> np.ndarray:
        return self._parameters[6:9]

    @property
    def acceleration_in_world_m_s2(self) -> np.ndarray:
        return self._parameters[9:12]

    def set_reference(
        self,
        position_in_world_m: np.ndarray,
        velocity_in_world_m_s: np.ndarray | None = None,
        acceleration_in_world_m_s2: np.ndarray | None = None,
    ) -> None:
        """Set p_d [m], pdot_d [m/s], pddot_d [m/s^2] (missing derivatives are zero)."""
        p = self._parameters
        p[3:6] = position_in_world_m
        p[6:9] = 0.0 if velocity_in_world_m_s is None else velocity_in_world_m_s
        p[9:12] = 0.0 if acceleration_in_world_m_s2 is None else acceleration_in_world_m_s2

    def value(self, state: RobotState) -> np.ndarray:
        return state.com_position_in_world_m

    def jacobian(self, state: RobotState) -> np.ndarray:
        """``J_p`` of eq. (17), ``pdot = J_p qdot`` [m/s]: the CoM Jacobian in world, (3, nv)."""
        return state.com_jacobian_in_world

    def drift(self, state: RobotState) -> np.ndarray:
        """``Jdot_p qdot`` of eq. (18), ``pddot = J_p qddot + Jdot_p qdot`` [m/s^2], (3,)."""
        return state.com_drift_in_world_m_s2

    def commanded_acceleration(self, state: RobotState) -> np.ndarray:
        """The commanded ``pddot_c`` of eq. (19): ``pddot_d + K_D (pdot_d - pdot) + K_P (p_d - p)``
        [m/s^2]."""
        g = self.gains
        return (
            self.acceleration_in_world_m_s2
            + g.kd * (self.velocity_in_world_m_s - state.com_velocity_in_world_m_s)
            + g.kp * (self.position_in_world_m - state.com_position_in_world_m)
        )
