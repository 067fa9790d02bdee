"""WBC gains and weights that scale with the robot, so one set of defaults serves any size.

The defaults of :class:`~armswing.wbc.config.WbcConfig` were tuned on Purple (39.4 kg,
standing leg 0.716 m). For another robot of mass ``m`` and standing leg length ``l`` they
are scaled by the pendulum's natural frequency ``w0 = sqrt(g / l)`` and the weight
``m g`` (docs/paper-notes.md, "A controller that scales with the robot"):

- **gains**: a task's ``kp`` times ``(w0 / w0_ref)^2 = l_ref / l`` and its ``kd`` times
  ``w0 / w0_ref`` (the same damping ratio and the same dynamics in pendulum time; the arm
  hold law alike; the joint-limit look-ahead times ``w0_ref / w0``);
- **costs**: every term of the QP's cost compared in the same units as on Purple: the
  acceleration tasks and the ``|qdd|^2`` regularisation are squared accelerations, which
  scale as ``w0^4``, so their weights are divided by ``(w0 / w0_ref)^4``; a force
  (``|F|^2``) by ``(m / m_ref)^2``; a torque or a momentum rate (``|tau|^2``, the
  pitch-momentum task) by ``(m l / (m_ref l_ref))^2``; so a small robot and Purple trade
  tracking against effort alike;
- **force bound**: the contact's largest normal force times ``m / m_ref``.

For Purple every factor is exactly 1, so its controller is unchanged. A ``[wbc]`` table's
values are taken as given, after the scaling.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TypeVar

from armswing.wbc.config import JointHoldConfig, JointLimitConfig, TaskGains, WbcConfig

G = TypeVar("G", bound=TaskGains)

REFERENCE_MASS_KG = 39.40000000000001
"""Purple's mass, on which the defaults were tuned [kg]."""
REFERENCE_LEG_LENGTH_M = 0.7157955881105141
"""Purple's standing leg length (CoM to the feet's midpoint) [m]."""


@dataclass(frozen=True)
class RobotScale:
    """The size of a robot, as the controller's scaling law sees it."""

    mass_kg: float
    leg_length_m: float

    @property
    def frequency_ratio(self) -> float:
        """``w0 / w0_ref`` with ``w0 = sqrt(g / l)`` (g cancels)."""
        return math.sqrt(REFERENCE_LEG_LENGTH_M / self.leg_length_m)

    @property
    def mass_ratio(self) -> float:
        return self.mass_kg / REFERENCE_MASS_KG

    @property
    def moment_ratio(self) -> float:
        """``m l / (m_ref l_ref)``: torques and momentum rates at the same motion."""
        return self.mass_ratio * self.leg_length_m / REFERENCE_LEG_LENGTH_M


def _gains(task: G, scale: RobotScale) -> G:
    r = scale.frequency_ratio
    return replace(task, weight=task.weight / r**4, kp=task.kp * r * r, kd=task.kd * r)


def scale_wbc(config: WbcConfig, scale: RobotScale) -> WbcConfig:
    """``config`` (Purple's defaults) scaled to a robot of ``scale`` (module docstring)."""
    r = scale.frequency_ratio
    acc = 1.0 / r**4
    moment = 1.0 / scale.moment_ratio**2
    pitch = config.pitch_momentum
    return replace(
        config,
        com=_gains(config.com, scale),
        foot=_gains(config.foot, scale),
        foot_level=_gains(config.foot_level, scale),
        torso_level=_gains(config.torso_level, scale),
        posture=_gains(config.posture, scale),
        torso_bound=_gains(config.torso_bound, scale),
        joint_trajectory=_gains(config.joint_trajectory, scale),
        angular_momentum=replace(
            config.angular_momentum,
            weight=config.angular_momentum.weight * moment,
            kp=config.angular_momentum.kp * r * r,
            kd=config.angular_momentum.kd * r,
        ),
        pitch_momentum=replace(
            pitch, weight=pitch.weight * moment, kp=pitch.kp * r * r, kd=pitch.kd * r
        ),
        arm_hold=JointHoldConfig(
            kp_1_s2=config.arm_hold.kp_1_s2 * r * r, kd_1_s=config.arm_hold.kd_1_s * r
        ),
        acceleration_regularisation=config.acceleration_regularisation * acc,
        force_regularisation=config.force_regularisation / scale.mass_ratio**2,
        torque_regularisation=config.torque_regularisation * moment,
        contact=replace(
            config.contact,
            max_normal_force_n=config.contact.max_normal_force_n * scale.mass_ratio,
        ),
        joint_limits=JointLimitConfig(
            **{**config.joint_limits.__dict__, "horizon_s": config.joint_limits.horizon_s / r}
        ),
    )


__all__ = ["REFERENCE_LEG_LENGTH_M", "REFERENCE_MASS_KG", "RobotScale", "scale_wbc"]
