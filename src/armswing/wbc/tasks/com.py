"""CoM trajectory tracking task, eqs. (17)-(19)."""

from __future__ import annotations

import numpy as np

from armswing.wbc.config import TaskGains
from armswing.wbc.state import RobotState
from armswing.wbc.tasks.base import Task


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

    def __init__(self, gains: TaskGains) -> None:
        super().__init__(gains)
        self.position_in_world_m = np.zeros(3)
        self.velocity_in_world_m_s = np.zeros(3)
        self.acceleration_in_world_m_s2 = np.zeros(3)

    def set_reference(
        self,
        position_in_world_m: np.ndarray,
        velocity_in_world_m_s: np.ndarray | None = None,
        acceleration_in_world_m_s2: np.ndarray | None = None,
    ) -> None:
        """Set p_d [m], pdot_d [m/s], pddot_d [m/s^2] (missing derivatives are zero)."""
        self.position_in_world_m = np.asarray(position_in_world_m, dtype=float)
        self.velocity_in_world_m_s = (
            np.zeros(3) if velocity_in_world_m_s is None else np.asarray(velocity_in_world_m_s)
        )
        self.acceleration_in_world_m_s2 = (
            np.zeros(3)
            if acceleration_in_world_m_s2 is None
            else np.asarray(acceleration_in_world_m_s2)
        )

    def value(self, state: RobotState) -> np.ndarray:
        return state.com_position_in_world_m

    def jacobian(self, state: RobotState) -> np.ndarray:
        return state.com_jacobian_in_world

    def drift(self, state: RobotState) -> np.ndarray:
        return state.com_drift_in_world_m_s2

    def commanded_acceleration(self, state: RobotState) -> np.ndarray:
        """Eq. (19): ``pddot_d + K_D (pdot_d - pdot) + K_P (p_d - p)`` [m/s^2]."""
        g = self.gains
        return (
            self.acceleration_in_world_m_s2
            + g.kd * (self.velocity_in_world_m_s - state.com_velocity_in_world_m_s)
            + g.kp * (self.position_in_world_m - state.com_position_in_world_m)
        )
