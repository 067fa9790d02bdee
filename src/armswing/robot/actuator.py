"""The actuator model of the robot: peak torque and a torque-speed limit.

Each joint's motor gives its peak torque up to ``knee * no_load_speed``; above, the torque it
can give *in the direction of motion* falls linearly to zero at the no-load speed. Braking
(torque against the motion, the motor as a generator) keeps the full peak torque by default
(docs/paper-notes.md, "Torque-speed limit when braking"); ``braking_full_torque=False`` limits
both directions alike.

It belongs to the robot: the controller (its torque-limit constraint) and the simulation
(what reaches ``d.ctrl``) use the same model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from armswing.errors import ConfigError
from armswing.robot.robot import ActuatorLimits


@dataclass(frozen=True)
class ActuatorConfig:
    """Options of the actuator model.

    Attributes:
        braking_full_torque: Peak torque is available against the motion at any speed.
    """

    braking_full_torque: bool = True


class ActuatorModel:
    """Torque bounds of every actuated joint at its current speed.

    Attributes:
        peak_torque_nm: (nu,) peak torques.
        no_load_speed_rad_s: (nu,) no-load speeds.
        knee: Fraction of the no-load speed up to which the peak torque is available.
        slope_span_rad_s: (nu,) ``no_load_speed - knee * no_load_speed``: the speed range
            over which the available torque falls to zero.
    """

    def __init__(self, limits: ActuatorLimits, config: ActuatorConfig | None = None) -> None:
        self.config = config or ActuatorConfig()
        self.peak_torque_nm = np.asarray(limits.torque_nm, dtype=float)
        self.no_load_speed_rad_s = np.asarray(limits.speed_rad_s, dtype=float)
        self.knee = float(limits.torque_speed_knee)
        if not 0.0 <= self.knee <= 1.0:
            raise ConfigError(f"torque_speed_knee = {self.knee} must be within [0, 1]")
        self._knee_speed = self.knee * self.no_load_speed_rad_s
        self.slope_span_rad_s = np.maximum(self.no_load_speed_rad_s - self._knee_speed, 1e-12)

    def available_torque_nm(self, joint_velocity_rad_s: np.ndarray) -> np.ndarray:
        """Torque magnitude available in the direction of motion at each speed [N m], (nu,).

        ``tau_peak`` for ``|w| <= knee w0``, ``tau_peak (w0 - |w|) / (w0 - knee w0)`` above,
        0 at and beyond the no-load speed ``w0``.
        """
        speed = np.abs(joint_velocity_rad_s)
        fraction = np.clip((self.no_load_speed_rad_s - speed) / self.slope_span_rad_s, 0.0, 1.0)
        return self.peak_torque_nm * fraction

    def torque_bounds_nm(self, joint_velocity_rad_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper torque bounds [N m] at the joint speeds, each (nu,).

        The same values as :meth:`available_torque_nm` with the braking rule of the class
        doc, computed in one compiled pass (this is called every control tick).
        """
        velocity = np.asarray(joint_velocity_rad_s, dtype=float)
        speeds = np.ascontiguousarray(velocity).reshape(-1, self.peak_torque_nm.shape[0])
        lower = np.empty_like(speeds)
        upper = np.empty_like(speeds)
        torque_bounds_kernel(
            self.peak_torque_nm,
            self.no_load_speed_rad_s,
            self.slope_span_rad_s,
            speeds,
            self.config.braking_full_torque,
            lower,
            upper,
        )
        return lower.reshape(velocity.shape), upper.reshape(velocity.shape)

    def apply(self, torque_nm: np.ndarray, joint_velocity_rad_s: np.ndarray) -> np.ndarray:
        """The torque the motors give for a command: the command clipped to the bounds, (nu,).

        One compiled pass for a single (nu,) command (every control tick); the same values
        as ``np.clip(torque, *torque_bounds_nm(velocity))``, which other shapes use.
        """
        torque = np.asarray(torque_nm, dtype=float)
        velocity = np.asarray(joint_velocity_rad_s, dtype=float)
        nu = self.peak_torque_nm.shape[0]
        if torque.shape == (nu,) and velocity.shape == (nu,):
            out = np.empty(nu)
            apply_kernel(
                self.peak_torque_nm,
                self.no_load_speed_rad_s,
                self.slope_span_rad_s,
                np.ascontiguousarray(velocity),
                self.config.braking_full_torque,
                np.ascontiguousarray(torque),
                out,
            )
            return out
        lower, upper = self.torque_bounds_nm(velocity)
        return np.clip(torque, lower, upper)


@numba.njit(cache=True, nogil=True)
def torque_bounds_at(
    w: float, peak: float, no_load: float, slope_span: float, braking_full_torque: bool
) -> tuple[float, float]:
    """One joint's (lower, upper) torque bound [N m] at speed ``w`` [rad/s]: the peak torque
    up to the knee of the torque-speed curve, then linear to 0 at the no-load speed; with
    ``braking_full_torque`` the full peak against the motion (the compiled form of
    ``ActuatorModel.torque_bounds_nm``, shared by every compiled caller)."""
    fraction = min(max((no_load - abs(w)) / slope_span, 0.0), 1.0)
    available = peak * fraction
    if not braking_full_torque:
        return -available, available
    upper = available if w > 0.0 else peak
    lower = -available if w < 0.0 else -peak
    return lower, upper


@numba.njit(cache=True, nogil=True)
def torque_bounds_kernel(
    peak: np.ndarray,
    no_load: np.ndarray,
    slope_span: np.ndarray,
    velocity: np.ndarray,
    braking_full_torque: bool,
    lower: np.ndarray,
    upper: np.ndarray,
) -> None:
    """``ActuatorModel.torque_bounds_nm`` for each row of ``velocity`` (n, nu), into ``lower``/``upper``."""
    for k in range(velocity.shape[0]):
        for i in range(peak.shape[0]):
            lower[k, i], upper[k, i] = torque_bounds_at(
                velocity[k, i], peak[i], no_load[i], slope_span[i], braking_full_torque
            )


@numba.njit(cache=True, nogil=True)
def apply_kernel(
    peak: np.ndarray,
    no_load: np.ndarray,
    slope_span: np.ndarray,
    velocity: np.ndarray,
    braking_full_torque: bool,
    torque: np.ndarray,
    out: np.ndarray,
) -> None:
    """``ActuatorModel.apply`` for one (nu,) command: the bounds of
    :func:`torque_bounds_kernel` at ``velocity``, and the command clipped to them."""
    for i in range(peak.shape[0]):
        lower, upper = torque_bounds_at(
            velocity[i], peak[i], no_load[i], slope_span[i], braking_full_torque
        )
        out[i] = min(max(torque[i], lower), upper)
