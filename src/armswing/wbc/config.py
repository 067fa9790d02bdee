"""Weights and gains of the whole-body controller (paper sec. IV), as frozen dataclasses.

Every gain is the same on each axis of a task (``K = k I``), as the paper gives no values.
Weights are the diagonal of the paper's weight matrices ``W`` (eqs. 22-23, 30-31, 35-36).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from armswing.errors import ConfigError


@dataclass(frozen=True)
class TaskGains:
    """Weight and PD gains of one task.

    Attributes:
        weight: Diagonal of the task's weight matrix W (dimensionless, relative).
        kp: Position gain K_P [1/s^2].
        kd: Velocity gain K_D [1/s].
    """

    weight: float = 1.0
    kp: float = 0.0
    kd: float = 0.0

    def __post_init__(self) -> None:
        if self.weight < 0.0 or self.kp < 0.0 or self.kd < 0.0:
            raise ConfigError(
                f"task gains must be non-negative, got weight={self.weight}, kp={self.kp}, "
                f"kd={self.kd}"
            )


@dataclass(frozen=True)
class TorsoBoundGains(TaskGains):
    """The push-off's torso pitch bound (the ``armswing`` profile; not in the paper).

    A torso-level task (eqs. 32-34) with the pitch at the bound as its reference, which
    weighs ``weight`` while the torso's pitch about the world y axis is beyond
    ``bound_rad`` either way and nothing within (docs/paper-notes.md, "Torso pitch bound
    in the push-off").

    Attributes:
        bound_rad: |pitch| bound [rad], in (0, pi/2).
    """

    bound_rad: float = 0.35

    def __post_init__(self) -> None:
        super().__post_init__()
        if not 0.0 < self.bound_rad < 0.5 * math.pi:
            raise ConfigError(f"torso_bound.bound_rad = {self.bound_rad} must be in (0, pi/2) rad")


@dataclass(frozen=True)
class ContactConfig:
    """Contact model of the QP.

    Attributes:
        max_normal_force_n: Upper bound of each corner's normal force [N].
        velocity_damping_1_s: Gain k of the contact condition ``J_c qdd + Jdot_c v = -k J_c v``
            [1/s]; 0 gives the paper's eq. (5) exactly.
        friction_scale: Multiplies the robot's friction coefficient in the pyramid (1 = the
            configured mu).
    """

    max_normal_force_n: float = 2000.0
    velocity_damping_1_s: float = 0.0
    friction_scale: float = 1.0


@dataclass(frozen=True)
class JointLimitConfig:
    """Joint position limits turned into acceleration bounds.

    Attributes:
        horizon_s: Look-ahead time h of ``qdd <= 2 (q_max - q - v h) / h^2`` [s].
        max_acceleration_rad_s2: Cap on the magnitude of those bounds [rad/s^2].
    """

    horizon_s: float = 0.03
    max_acceleration_rad_s2: float = 2000.0

    def __post_init__(self) -> None:
        if not (self.horizon_s > 0.0 and math.isfinite(self.horizon_s)):
            raise ConfigError(
                f"joint_limits.horizon_s = {self.horizon_s} must be a positive time [s] "
                "(the bounds divide by its square)"
            )
        if not self.max_acceleration_rad_s2 > 0.0:
            raise ConfigError(
                f"joint_limits.max_acceleration_rad_s2 = {self.max_acceleration_rad_s2} must "
                "be positive [rad/s^2]"
            )


@dataclass(frozen=True)
class JointHoldConfig:
    """Gains of the hold law of joints that do not move (NAS: the arms).

    ``qdd = K_P (q0 - q) - K_D qd``, imposed as an equality (see
    :class:`~armswing.wbc.constraints.JointHoldConstraint`); the defaults are critically
    damped (``K_D = 2 sqrt(K_P)``), a 20 rad/s hold bandwidth.

    Attributes:
        kp_1_s2: K_P [1/s^2].
        kd_1_s: K_D [1/s].
    """

    kp_1_s2: float = 400.0
    kd_1_s: float = 40.0

    def __post_init__(self) -> None:
        if not (self.kp_1_s2 >= 0.0 and self.kd_1_s >= 0.0):
            raise ConfigError(
                f"joint hold gains must be non-negative, got kp_1_s2={self.kp_1_s2}, "
                f"kd_1_s={self.kd_1_s}"
            )


@dataclass(frozen=True)
class WbcConfig:
    """Weights and gains of every task, and the QP's regularisation.

    Attributes:
        com: CoM tracking task, eqs. (17)-(19), costs (22) and (35).
        pitch_momentum: Pitch centroidal momentum rate task, eqs. (20)-(21), cost (23).
            ``kd`` is a gain on the momentum itself (``hdot_c = hdot_d + kd (h_d - h)``),
            0 by default as in the paper.
        foot: Foot trajectory task, eqs. (24)-(26), cost (30).
        foot_level: Foot level task, eqs. (27)-(29), cost (31).
        torso_level: Torso level task, eqs. (32)-(34), cost (36).
        posture: Joint posture task (not in the paper; the ``armswing`` profile's extra).
        torso_bound: The push-off's torso pitch bound (the ``armswing`` profile's extra).
        angular_momentum: Centroidal angular momentum task (not in the paper: tracking a
            whole-body plan, :mod:`armswing.wbc.tasks.trajectory`); ``kd`` corrects the
            momentum error [1/s].
        joint_trajectory: Joint trajectory task with feed-forward (tracking a whole-body
            plan's joints).
        arm_hold: Hold law of the arm joints when arm swing is off (an equality, not a task).
        force_regularisation: Weight of ``|F|^2`` [1/N^2, relative].
        torque_regularisation: Weight of ``|tau|^2`` [1/(N m)^2, relative].
        acceleration_regularisation: Weight of ``|qdd|^2`` (keeps the QP strictly convex).
        contact: Contact constraints.
        joint_limits: Joint position limits as acceleration bounds.
    """

    com: TaskGains = field(default_factory=lambda: TaskGains(weight=100.0, kp=150.0, kd=25.0))
    pitch_momentum: TaskGains = field(default_factory=lambda: TaskGains(weight=10.0, kd=0.0))
    foot: TaskGains = field(default_factory=lambda: TaskGains(weight=100.0, kp=400.0, kd=40.0))
    foot_level: TaskGains = field(default_factory=lambda: TaskGains(weight=50.0, kp=400.0, kd=40.0))
    torso_level: TaskGains = field(
        default_factory=lambda: TaskGains(weight=30.0, kp=200.0, kd=30.0)
    )
    posture: TaskGains = field(default_factory=lambda: TaskGains(weight=0.1, kp=50.0, kd=14.0))
    torso_bound: TorsoBoundGains = field(
        default_factory=lambda: TorsoBoundGains(weight=30.0, kp=200.0, kd=30.0)
    )
    angular_momentum: TaskGains = field(default_factory=lambda: TaskGains(weight=10.0, kd=20.0))
    joint_trajectory: TaskGains = field(
        default_factory=lambda: TaskGains(weight=1.0, kp=100.0, kd=20.0)
    )
    arm_hold: JointHoldConfig = field(default_factory=JointHoldConfig)
    force_regularisation: float = 1e-5
    torque_regularisation: float = 1e-5
    acceleration_regularisation: float = 1e-6
    contact: ContactConfig = field(default_factory=ContactConfig)
    joint_limits: JointLimitConfig = field(default_factory=JointLimitConfig)
