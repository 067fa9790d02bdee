"""Frame tasks: foot trajectory (eqs. 24-26), foot level (27-29), torso level (32-34) and
the push-off's torso pitch bound (a torso-level task that acts beyond a pitch bound)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from armswing.wbc.config import TaskGains, TorsoBoundGains
from armswing.wbc.state import RobotState
from armswing.wbc.tasks.base import KD, KP, REFERENCES, Task, TaskKinematics, TaskRows, task_kernel

_IDENTITY = np.eye(3).ravel()

# A foot task's parameter row: [weight, kp, kd, p_fd, pdot_fd, pddot_fd, relative to the CoM].
POSITION = REFERENCES
VELOCITY = POSITION + 3
ACCELERATION = VELOCITY + 3
RELATIVE = ACCELERATION + 3

# An orientation task's: [weight, kp, kd, R_d (row-major), omega_d, omegadot_d, log3(R_d R')].
ROTATION = REFERENCES
ANGULAR_VELOCITY = ROTATION + 9
ANGULAR_ACCELERATION = ANGULAR_VELOCITY + 3
ERROR = ANGULAR_ACCELERATION + 3


@task_kernel
def foot_rows(kin: TaskKinematics, p: np.ndarray, frame: int, out: TaskRows) -> None:
    """A foot task's rows: ``J_f`` of eq. (24) (``pdot_f = J_f v``), ``Jdot_f v`` of eq. (25) and
    the commanded ``pddot_fc = pddot_fd + K_D (pdot_fd - pdot_f) + K_P (p_fd - p_f)`` of
    eq. (26) [m/s^2]; each minus the CoM's (``J_p``, eqs. 17-18) when the foot is taken from
    the CoM (``p[RELATIVE]``), world axes."""
    nv = kin.v.shape[0]
    relative = p[RELATIVE] != 0.0
    Jf = kin.frame_jacobians[frame]
    Ag = kin.centroidal_momentum_matrix
    m_inv = kin.inverse_mass_1_kg
    kp, kd = p[KP], p[KD]
    for a in range(3):
        velocity = 0.0
        for j in range(nv):
            out.jacobian[a, j] = Jf[a, j] - Ag[a, j] * m_inv if relative else Jf[a, j]
            velocity += Jf[a, j] * kin.v[j]
        d = kin.frame_drifts[frame, a]
        value = kin.frame_placements[frame, a, 3]
        if relative:
            velocity -= kin.centroidal_momentum[a] * m_inv
            d -= kin.centroidal_drift[a] * m_inv
            value -= kin.com_position_in_world_m[a]
        out.drift[a] = d
        out.command[a] = (
            p[ACCELERATION + a] + kd * (p[VELOCITY + a] - velocity) + kp * (p[POSITION + a] - value)
        )


@task_kernel
def orientation_rows(kin: TaskKinematics, p: np.ndarray, frame: int, out: TaskRows) -> None:
    """An orientation task's rows: the frame's angular Jacobian ``J_fw`` of eq. (27) (foot)
    or ``J_tw`` of eq. (32) (torso), its drift (eq. (28), eq. (33)) and the commanded angular
    acceleration of eq. (29) (foot) or eq. (34) (torso),
    ``thetaddot_d + K_D (thetadot_d - thetadot) + K_P log3(R_d R')`` [rad/s^2], with the
    rotation error ``log3(R_d R')`` that :meth:`OrientationTask.prepare` wrote (Pinocchio's)."""
    nv = kin.v.shape[0]
    Jf = kin.frame_jacobians[frame]
    kp, kd = p[KP], p[KD]
    for a in range(3):
        omega = 0.0
        for j in range(nv):
            out.jacobian[a, j] = Jf[3 + a, j]
            omega += Jf[3 + a, j] * kin.v[j]
        out.drift[a] = kin.frame_drifts[frame, 3 + a]
        out.command[a] = (
            p[ANGULAR_ACCELERATION + a] + kd * (p[ANGULAR_VELOCITY + a] - omega) + kp * p[ERROR + a]
        )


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
    kernel = foot_rows
    parameter_width = RELATIVE + 1

    def __init__(self, gains: TaskGains, frame_id: int, relative_to_com: bool = True) -> None:
        super().__init__(gains)
        self.frame_id = int(frame_id)
        self._parameters[RELATIVE] = float(relative_to_com)

    @property
    def relative_to_com(self) -> bool:
        return bool(self._parameters[RELATIVE])

    @property
    def position_m(self) -> np.ndarray:
        return self._parameters[POSITION : POSITION + 3]

    @property
    def velocity_m_s(self) -> np.ndarray:
        return self._parameters[VELOCITY : VELOCITY + 3]

    @property
    def acceleration_m_s2(self) -> np.ndarray:
        return self._parameters[ACCELERATION : ACCELERATION + 3]

    def set_reference(
        self,
        position_m: np.ndarray,
        velocity_m_s: np.ndarray | None = None,
        acceleration_m_s2: np.ndarray | None = None,
    ) -> None:
        """Set p_fd [m], pdot_fd [m/s], pddot_fd [m/s^2] (missing derivatives are zero)."""
        p = self._parameters
        p[POSITION : POSITION + 3] = position_m
        p[VELOCITY : VELOCITY + 3] = 0.0 if velocity_m_s is None else velocity_m_s
        p[ACCELERATION : ACCELERATION + 3] = 0.0 if acceleration_m_s2 is None else acceleration_m_s2

    def value(self, state: RobotState) -> np.ndarray:
        p = state.frame_placement_in_world(self.frame_id).translation
        return p - state.com_position_in_world_m if self.relative_to_com else np.array(p)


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
    kernel = orientation_rows
    parameter_width = ERROR + 3

    def __init__(self, gains: TaskGains, frame_id: int) -> None:
        super().__init__(gains)
        self.frame_id = int(frame_id)
        self._views()
        self.set_reference()

    @property
    def rotation_to_world(self) -> np.ndarray:
        return self._parameters[ROTATION : ROTATION + 9].reshape(3, 3)

    @property
    def angular_velocity_in_world_rad_s(self) -> np.ndarray:
        return self._parameters[ANGULAR_VELOCITY : ANGULAR_VELOCITY + 3]

    @property
    def angular_acceleration_in_world_rad_s2(self) -> np.ndarray:
        return self._parameters[ANGULAR_ACCELERATION : ANGULAR_ACCELERATION + 3]

    def set_reference(
        self,
        rotation_to_world: np.ndarray | None = None,
        angular_velocity_in_world_rad_s: np.ndarray | None = None,
        angular_acceleration_in_world_rad_s2: np.ndarray | None = None,
    ) -> None:
        """Set R_d, omega_d [rad/s], omegadot_d [rad/s^2] (defaults: level and still)."""
        p = self._parameters
        p[ROTATION : ROTATION + 9] = (
            _IDENTITY if rotation_to_world is None else np.asarray(rotation_to_world).ravel()
        )
        p[ANGULAR_VELOCITY : ANGULAR_VELOCITY + 3] = (
            0.0 if angular_velocity_in_world_rad_s is None else angular_velocity_in_world_rad_s
        )
        p[ANGULAR_ACCELERATION : ANGULAR_ACCELERATION + 3] = (
            0.0
            if angular_acceleration_in_world_rad_s2 is None
            else angular_acceleration_in_world_rad_s2
        )

    def bind_parameters(self, row: np.ndarray) -> np.ndarray:
        view = super().bind_parameters(row)
        self._views()
        return view

    def _views(self) -> None:
        """R_d (3, 3) and the error (3,) as views into the parameters (prepare's, per tick)."""
        self._reference = self._parameters[ROTATION : ROTATION + 9].reshape(3, 3)
        self._error = self._parameters[ERROR : ERROR + 3]

    def prepare(self, state: RobotState) -> None:
        """Write the rotation error ``log3(R_d R')`` (Pinocchio's) for the kernel (R read
        once per state update, shared with the tick's other readers of the frame)."""
        R = state.frame_rotation_to_world(self.frame_id)
        # ndarray.dot: np.dot's product (the same call) without its dispatch.
        self._error[:] = pin.log3(self._reference.dot(R.T))

    def value(self, state: RobotState) -> np.ndarray:
        return state.frame_placement_in_world(self.frame_id).rotation

    def error_in_world_rad(self, state: RobotState) -> np.ndarray:
        """Rotation vector ``log3(R_d R^T)`` [rad] in world axes, (3,)."""
        R = state.frame_placement_in_world(self.frame_id).rotation
        return np.asarray(pin.log3(self.rotation_to_world @ R.T))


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
        return math.atan2(float(rotation_to_world[0, 2]), float(rotation_to_world[2, 2]))

    def update(self, state: RobotState) -> None:
        """Weight ``gains.weight`` and reference ``R_y(+-bound)`` beyond the bound, else 0."""
        pitch = self.pitch_rad(state.frame_rotation_to_world(self.frame_id))
        self.active = abs(pitch) > self.bound_rad
        if self.active:
            self.active_ticks += 1
            self.gains = self._on
            bound = float(np.copysign(self.bound_rad, pitch))
            c, s = np.cos(bound), np.sin(bound)
            self.set_reference(np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]))
        elif self.gains is not self._off:
            self.gains = self._off
