"""CoM trajectory tracking task, eqs. (17)-(19)."""

from __future__ import annotations

import numpy as np

from armswing.wbc.state import RobotState
from armswing.wbc.tasks.base import KD, KP, REFERENCES, Task, TaskKinematics, TaskRows, task_kernel

# The CoM task's references in its parameter row: p_d, pdot_d, pddot_d (3 each).
POSITION = REFERENCES
VELOCITY = POSITION + 3
ACCELERATION = VELOCITY + 3


@task_kernel
def com_rows(kin: TaskKinematics, p: np.ndarray, frame: int, out: TaskRows) -> None:
    """The CoM task's rows: ``J_p = A_g[lin] / m`` of eq. (17), ``Jdot_p v = Adot_g v [lin] / m``
    of eq. (18), and the commanded acceleration of eq. (19),
    ``pddot_c = pddot_d + K_D (pdot_d - pdot) + K_P (p_d - p)`` [m/s^2] (world axes)."""
    nv = kin.v.shape[0]
    Ag = kin.centroidal_momentum_matrix
    m_inv = kin.inverse_mass_1_kg
    kp, kd = p[KP], p[KD]
    for a in range(3):
        for j in range(nv):
            out.jacobian[a, j] = Ag[a, j] * m_inv
        velocity = kin.centroidal_momentum[a] * m_inv
        out.drift[a] = kin.centroidal_drift[a] * m_inv
        out.command[a] = (
            p[ACCELERATION + a]
            + kd * (p[VELOCITY + a] - velocity)
            + kp * (p[POSITION + a] - kin.com_position_in_world_m[a])
        )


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
    kernel = com_rows
    parameter_width = ACCELERATION + 3

    @property
    def position_in_world_m(self) -> np.ndarray:
        return self._parameters[POSITION : POSITION + 3]

    @property
    def velocity_in_world_m_s(self) -> np.ndarray:
        return self._parameters[VELOCITY : VELOCITY + 3]

    @property
    def acceleration_in_world_m_s2(self) -> np.ndarray:
        return self._parameters[ACCELERATION : ACCELERATION + 3]

    def set_reference(
        self,
        position_in_world_m: np.ndarray,
        velocity_in_world_m_s: np.ndarray | None = None,
        acceleration_in_world_m_s2: np.ndarray | None = None,
    ) -> None:
        """Set p_d [m], pdot_d [m/s], pddot_d [m/s^2] (missing derivatives are zero)."""
        p = self._parameters
        p[POSITION : POSITION + 3] = position_in_world_m
        p[VELOCITY : VELOCITY + 3] = 0.0 if velocity_in_world_m_s is None else velocity_in_world_m_s
        p[ACCELERATION : ACCELERATION + 3] = (
            0.0 if acceleration_in_world_m_s2 is None else acceleration_in_world_m_s2
        )

    def value(self, state: RobotState) -> np.ndarray:
        return state.com_position_in_world_m
