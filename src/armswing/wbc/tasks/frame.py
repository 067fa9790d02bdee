"""Frame tasks: foot trajectory (eqs. 24-26), foot level (27-29), torso level (32-34) and
the push-off's torso pitch bound (a torso-level task that acts beyond a pitch bound)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from armswing.wbc.config import TaskGains, TorsoBoundGains
from armswing.wbc.state import RobotState
from armswing.wbc.tasks.base import KERNEL_FRAME_ORIENTATION, KERNEL_FRAME_POINT, Task

_IDENTITY = np.eye(3).ravel()


class FootTask(Task):
    """Track a foot (sole frame origin) trajectory (eqs. 24-26, cost 30).

    ``pdot_f = J_f v`` (24), ``pddot_f = J_f qdd + Jdot_f v`` (25) and
    ``pddot_fc = pddot_fd + K_D (pdot_fd - pdot_f) + K_P (p_fd - p_f)`` (26), in world axes.
    With ``relative_to_com`` (the default) ``p_f`` is the foot position from the CoM,
    ``p_sole - p_com``: the flight trajectory of the paper is a leg angle and length, i.e. a
    foot placement relative to the CoM, which is ballistic in flight (docs/paper-notes.md).

    Attributes:
        frame_id: Pinocchio frame of the sole.
        relative_to_com: Whether the task quantity is ``p_sole - p_com`` (else ``p_sole``).
        position_m, velocity_m_s, acceleration_m_s2: Reference p_fd, pdot_fd, pddot_fd (3,),
            world axes, from the CoM if ``relative_to_com``.
    """

    name = "foot"
    dim = 3
    kernel_kind = KERNEL_FRAME_POINT
    parameter_width = 12  # weight, kp, kd, p_fd, pdot_fd, pddot_fd

    def __init__(self, gains: TaskGains, frame_id: int, relative_to_com: bool = True) -> None:
        super().__init__(gains)
        self.frame_id = int(frame_id)
        self.relative_to_com = relative_to_com

    @property
    def position_m(self) -> np.ndarray:
        return self._parameters[3:6]

    @property
    def velocity_m_s(self) -> np.ndarray:
        return self._parameters[6:9]

    @property
    def acceleration_m_s2(self) -> np.ndarray:
        return self._parameters[9:12]

    def set_reference(
        self,
        position_m: np.ndarray,
        velocity_m_s: np.ndarray | None = None,
        acceleration_m_s2: np.ndarray | None = None,
    ) -> None:
        """Set p_fd [m], pdot_fd [m/s], pddot_fd [m/s^2] (missing derivatives are zero)."""
        p = self._parameters
        p[3:6] = position_m
        p[6:9] = 0.0 if velocity_m_s is None else velocity_m_s
        p[9:12] = 0.0 if acceleration_m_s2 is None else acceleration_m_s2

    def kernel_frame_id(self) -> int:
        return self.frame_id

    def kernel_flag(self) -> int:
        return int(self.relative_to_com)

    def value(self, state: RobotState) -> np.ndarray:
        p = state.frame_placement_in_world(self.frame_id).translation
        return p - state.com_position_in_world_m if self.relative_to_com else np.array(p)

    def jacobian(self, state: RobotState) -> np.ndarray:
        """``J_f`` of eq. (24), ``pdot_f = J_f qdot`` (minus the CoM's when relative), (3, nv)."""
        J = state.frame_jacobian_in_world(self.frame_id)[:3]
        return J - state.com_jacobian_in_world if self.relative_to_com else J

    def drift(self, state: RobotState) -> np.ndarray:
        """``Jdot_f qdot`` of eq. (25), ``pddot_f = J_f qddot + Jdot_f qdot`` [m/s^2], (3,)."""
        d = state.frame_drift_in_world(self.frame_id)[:3]
        return d - state.com_drift_in_world_m_s2 if self.relative_to_com else d

    def velocity(self, state: RobotState) -> np.ndarray:
        vel = state.frame_velocity_in_world(self.frame_id)[:3]
        return vel - state.com_velocity_in_world_m_s if self.relative_to_com else vel

    def commanded_acceleration(self, state: RobotState) -> np.ndarray:
        """The commanded ``pddot_fc`` of eq. (26): ``pddot_fd + K_D (pdot_fd - pdot_f) +
        K_P (p_fd - p_f)`` [m/s^2]."""
        g = self.gains
        return (
            self.acceleration_m_s2
            + g.kd * (self.velocity_m_s - self.velocity(state))
            + g.kp * (self.position_m - self.value(state))
        )


class OrientationTask(Task):
    """Track the orientation of a frame: the common form of eqs. (27)-(29) and (32)-(34).

    ``thetadot = J_w v``, ``thetaddot = J_w qdd + Jdot_w v`` and
    ``thetaddot_c = thetaddot_d + K_D (thetadot_d - thetadot) + K_P log3(R_d R^T)``, all in
    world axes; the orientation error ``theta_d - theta`` of the paper is the rotation vector
    ``log3(R_d R^T)`` that takes the frame to its reference.

    Attributes:
        frame_id: Pinocchio frame.
        rotation_to_world: Reference R_d (3, 3); identity = level (and yaw 0).
        angular_velocity_in_world_rad_s, angular_acceleration_in_world_rad_s2: (3,) each.
    """

    dim = 3
    kind = "rotation"
    kernel_kind = KERNEL_FRAME_ORIENTATION
    parameter_width = 18  # weight, kp, kd, R_d (row-major), omega_d, omegadot_d

    def __init__(self, gains: TaskGains, frame_id: int) -> None:
        super().__init__(gains)
        self.frame_id = int(frame_id)
        self.set_reference()

    @property
    def rotation_to_world(self) -> np.ndarray:
        return self._parameters[3:12].reshape(3, 3)

    @property
    def angular_velocity_in_world_rad_s(self) -> np.ndarray:
        return self._parameters[12:15]

    @property
    def angular_acceleration_in_world_rad_s2(self) -> np.ndarray:
        return self._parameters[15:18]

    def set_reference(
        self,
        rotation_to_world: np.ndarray | None = None,
        angular_velocity_in_world_rad_s: np.ndarray | None = None,
        angular_acceleration_in_world_rad_s2: np.ndarray | None = None,
    ) -> None:
        """Set R_d, omega_d [rad/s], omegadot_d [rad/s^2] (defaults: level and still)."""
        p = self._parameters
        p[3:12] = _IDENTITY if rotation_to_world is None else np.asarray(rotation_to_world).ravel()
        p[12:15] = (
            0.0 if angular_velocity_in_world_rad_s is None else angular_velocity_in_world_rad_s
        )
        p[15:18] = (
            0.0
            if angular_acceleration_in_world_rad_s2 is None
            else angular_acceleration_in_world_rad_s2
        )

    def kernel_frame_id(self) -> int:
        return self.frame_id

    def value(self, state: RobotState) -> np.ndarray:
        return state.frame_placement_in_world(self.frame_id).rotation

    def error_in_world_rad(self, state: RobotState) -> np.ndarray:
        """Rotation vector ``log3(R_d R^T)`` [rad] in world axes, (3,)."""
        R = state.frame_placement_in_world(self.frame_id).rotation
        return np.asarray(pin.log3(self.rotation_to_world @ R.T))

    def jacobian(self, state: RobotState) -> np.ndarray:
        """``J_fw`` of eq. (27) (foot) or ``J_tw`` of eq. (32) (torso), ``thetadot = J qdot``:
        the frame's angular Jacobian in world, (3, nv)."""
        return state.frame_jacobian_in_world(self.frame_id)[3:]

    def drift(self, state: RobotState) -> np.ndarray:
        """``Jdot qdot`` of eq. (28) (foot) or eq. (33) (torso) [rad/s^2], (3,)."""
        return state.frame_drift_in_world(self.frame_id)[3:]

    def velocity(self, state: RobotState) -> np.ndarray:
        return state.frame_velocity_in_world(self.frame_id)[3:]

    def commanded_acceleration(self, state: RobotState) -> np.ndarray:
        """The commanded angular acceleration of eq. (29) (foot) or eq. (34) (torso):
        ``thetaddot_d + K_D (thetadot_d - thetadot) + K_P log3(R_d R^T)`` [rad/s^2]."""
        g = self.gains
        return (
            self.angular_acceleration_in_world_rad_s2
            + g.kd * (self.angular_velocity_in_world_rad_s - self.velocity(state))
            + g.kp * self.error_in_world_rad(state)
        )


class FootLevelTask(OrientationTask):
    """Keep a foot level (eqs. 27-29, cost 31): ``thetadot_f = J_fw v``, reference level."""

    name = "foot_level"


class TorsoLevelTask(OrientationTask):
    """Keep the torso level (eqs. 32-34, cost 36): reference posture and rates 0 (identity)."""

    name = "torso_level"


class TorsoPitchBoundTask(TorsoLevelTask):
    """Keep the torso's pitch within a bound (not in the paper; the ``armswing`` profile's
    push-off): the torso-level task of eqs. (32)-(34), weighted only while the pitch about
    world y is beyond ``bound_rad``, with the rotation at the bound as reference and zero
    rate (docs/paper-notes.md, "Torso pitch bound in the push-off").

    Within the bound its weight is 0, so the QP is that of the phase without it (its rows
    weigh nothing). :meth:`update` sets the weight and reference from the state, once per
    tick, before the solve.

    Attributes:
        bound_rad: The |pitch| bound [rad].
        active: Whether the last :meth:`update` found the pitch beyond the bound.
        active_ticks: Ticks with the bound active since the task was made.
    """

    name = "torso_bound"

    def __init__(self, gains: TorsoBoundGains, frame_id: int) -> None:
        super().__init__(gains, frame_id)
        self.bound_rad = float(gains.bound_rad)
        self._on = TaskGains(gains.weight, gains.kp, gains.kd)
        self._off = TaskGains(0.0, gains.kp, gains.kd)
        self.gains = self._off
        self.active = False
        self.active_ticks = 0

    @staticmethod
    def pitch_rad(rotation_to_world: np.ndarray) -> float:
        """Pitch [rad] about world y of a frame: the angle of its z axis in the x-z plane."""
        return float(np.arctan2(rotation_to_world[0, 2], rotation_to_world[2, 2]))

    def update(self, state: RobotState) -> None:
        """Weight ``gains.weight`` and reference ``R_y(+-bound)`` beyond the bound, else 0."""
        pitch = self.pitch_rad(state.frame_placement_in_world(self.frame_id).rotation)
        self.active = abs(pitch) > self.bound_rad
        if self.active:
            self.active_ticks += 1
            self.gains = self._on
            bound = float(np.copysign(self.bound_rad, pitch))
            c, s = np.cos(bound), np.sin(bound)
            self.set_reference(np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]))
        else:
            self.gains = self._off
