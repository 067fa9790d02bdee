"""Flight phase (paper sec. III-B): ballistic CoM, capture-point landing angle, leg swing.

Eqs. (12)-(13) as the paper writes them::

    beta^Landing = cos^-1(x_cp / r)                  (12)
    x_cp = xd^Landing sqrt(z^Landing / g)            (13)

``cos^-1`` there gives the leg's angle from the ground, while eqs. (1)-(2) take beta from
the vertical. In our convention (from the vertical, positive with the CoM ahead of the
foot) the foot lands ``x_cp`` ahead of the CoM, so::

    beta^Landing = -sin^-1(x_cp / r)                 (12, geometrically consistent form)

(docs/paper-notes.md, "Landing angle"). With the leg at its take-off length r at
touchdown, ``z^Landing = r cos beta = sqrt(r^2 - x_cp^2)``; with eq. (13) that is
``z^2 + (xd^2 / g) z - r^2 = 0`` (:func:`touchdown_com_height_m`).

In flight the CoM is ballistic, the leg keeps its length and its angle goes linearly in
time from the take-off angle to the landing angle (the paper: "interpolate"), and no
torque acts on the flywheel (the point mass has no inertia about the CoM, so the flywheel's
momentum is conserved): it coasts at its take-off rate.

Functions marked *generic* use only arithmetic and ``** 0.5`` and also take CasADi symbols.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from armswing.fslip.model import GRAVITY_M_S2, Scalar


def capture_point_m(xd_m_s: Scalar, z_m: Scalar, gravity_m_s2: Scalar = GRAVITY_M_S2) -> Scalar:
    """Eq. (13): ``x_cp = xd sqrt(z / g)`` [m], how far ahead of the CoM the foot lands. Generic."""
    return xd_m_s * (z_m / gravity_m_s2) ** 0.5


def touchdown_com_height_m(
    xd_m_s: Scalar, leg_length_m: Scalar, gravity_m_s2: Scalar = GRAVITY_M_S2
) -> Scalar:
    """CoM height at touchdown with the foot at the capture point, leg length r. Generic.

    Positive root of ``z^2 + (xd^2/g) z - r^2 = 0`` (eqs. 12-13 with ``z = r cos beta``).
    """
    a = xd_m_s * xd_m_s / gravity_m_s2
    return 0.5 * (-a + (a * a + 4.0 * leg_length_m * leg_length_m) ** 0.5)


def landing_leg_angle_rad(capture_point: float, leg_length_m: float) -> float:
    """Eq. (12) in the form consistent with eqs. (1)-(2): ``beta = -asin(x_cp / r)`` [rad]."""
    return -math.asin(capture_point / leg_length_m)


def takeoff_vertical_speed_m_s(
    apex_height_m: float, takeoff_height_m: float, gravity_m_s2: float = GRAVITY_M_S2
) -> float:
    """``zd = sqrt(2 g (z_apex - z_takeoff))`` [m/s] for a ballistic rise to ``z_apex``."""
    return math.sqrt(2.0 * gravity_m_s2 * max(apex_height_m - takeoff_height_m, 0.0))


def ballistic_flight_time_s(
    vz_m_s: float,
    takeoff_height_m: float,
    touchdown_height_m: float,
    gravity_m_s2: float = GRAVITY_M_S2,
) -> float:
    """Time [s] to fall back to ``touchdown_height`` after the apex (descending root)."""
    disc = vz_m_s * vz_m_s + 2.0 * gravity_m_s2 * (takeoff_height_m - touchdown_height_m)
    return (vz_m_s + math.sqrt(max(disc, 0.0))) / gravity_m_s2


@dataclass(frozen=True)
class FlightSolution:
    """Take-off velocity and flight that reach an apex and a landing foot position.

    Attributes:
        vx_m_s, vz_m_s: Take-off CoM velocity (the x^d, z^d of eqs. 6-7).
        duration_s: Flight time.
        touchdown_height_m: CoM height at touchdown.
    """

    vx_m_s: float
    vz_m_s: float
    duration_s: float
    touchdown_height_m: float


def solve_flight(
    takeoff_com_m: tuple[float, float],
    apex_height_m: float,
    landing_foot_x_m: float,
    leg_length_m: float,
    gravity_m_s2: float = GRAVITY_M_S2,
    iterations: int = 30,
) -> FlightSolution:
    """Take-off velocity from a take-off CoM to an apex height and a landing foot position.

    Solves (fixed point) the same relations the jumping-phase NLP holds as constraints::

        vz^2 = 2 g (z_apex - z_tf)
        z_td = z_tf + vz T - g T^2 / 2,      T after the apex
        z_td^2 + (vx^2 / g) z_td = r^2       (eqs. 12-13)
        x_foot = x_tf + vx T + vx sqrt(z_td / g)

    Used for the planner's initial guess and for the reachability checks.
    """
    x_tf, z_tf = takeoff_com_m
    vz = takeoff_vertical_speed_m_s(apex_height_m, z_tf, gravity_m_s2)
    z_td = leg_length_m
    vx = 0.0
    T = ballistic_flight_time_s(vz, z_tf, z_td, gravity_m_s2)
    for _ in range(iterations):
        T = ballistic_flight_time_s(vz, z_tf, z_td, gravity_m_s2)
        vx = (landing_foot_x_m - x_tf) / (T + math.sqrt(z_td / gravity_m_s2))
        z_td = float(touchdown_com_height_m(vx, leg_length_m, gravity_m_s2))
    return FlightSolution(vx, vz, T, z_td)


@dataclass(frozen=True)
class FlightPhase:
    """The flight phase of a plan in closed form.

    Attributes:
        start_s: Take-off time.
        duration_s: Flight time.
        takeoff_com_in_world_m: (x, z) CoM at take-off.
        takeoff_com_velocity_in_world_m_s: (xd, zd) CoM velocity at take-off.
        leg_length_m: Leg length during flight.
        takeoff_leg_angle_rad, landing_leg_angle_rad: beta at take-off and at touchdown.
        flywheel_angle_rad, flywheel_rate_rad_s: theta and thetad at take-off.
        gravity_m_s2: g.
    """

    start_s: float
    duration_s: float
    takeoff_com_in_world_m: tuple[float, float]
    takeoff_com_velocity_in_world_m_s: tuple[float, float]
    leg_length_m: float
    takeoff_leg_angle_rad: float
    landing_leg_angle_rad: float
    flywheel_angle_rad: float
    flywheel_rate_rad_s: float
    gravity_m_s2: float = GRAVITY_M_S2

    def sample(self, t_s: np.ndarray) -> dict[str, np.ndarray]:
        """Flight quantities at times ``t_s`` (absolute, shape (n,)); see :class:`Plan`."""
        s = np.asarray(t_s, dtype=float) - self.start_s
        g = self.gravity_m_s2
        x0, z0 = self.takeoff_com_in_world_m
        vx, vz = self.takeoff_com_velocity_in_world_m_s
        pos = np.stack([x0 + vx * s, z0 + vz * s - 0.5 * g * s * s], axis=-1)
        vel = np.stack([np.full_like(s, vx), vz - g * s], axis=-1)
        acc = np.stack([np.zeros_like(s), np.full_like(s, -g)], axis=-1)
        frac = np.clip(s / self.duration_s, 0.0, 1.0)
        beta = self.takeoff_leg_angle_rad + frac * (
            self.landing_leg_angle_rad - self.takeoff_leg_angle_rad
        )
        r = np.full_like(s, self.leg_length_m)
        foot = pos - np.stack([r * np.sin(beta), r * np.cos(beta)], axis=-1)
        return {
            "com_position_in_world_m": pos,
            "com_velocity_in_world_m_s": vel,
            "com_acceleration_in_world_m_s2": acc,
            "leg_length_m": r,
            "leg_angle_rad": beta,
            "flywheel_angle_rad": self.flywheel_angle_rad + self.flywheel_rate_rad_s * s,
            "flywheel_rate_rad_s": np.full_like(s, self.flywheel_rate_rad_s),
            "flywheel_torque_nm": np.zeros_like(s),
            "leg_force_n": np.zeros_like(s),
            "rest_length_m": r.copy(),
            "foot_position_in_world_m": foot,
        }

    def foot_from_com_at(self, t_s: float) -> tuple[float, float]:
        """Planned foot minus CoM (x, z) [m] at one absolute time ``t_s``, as Python floats.

        The control tick's path: the ``foot_position_in_world_m - com_position_in_world_m``
        of :meth:`sample` at that time, the same operations in the same order (the foot is
        taken from the CoM position and the CoM position from it again), so the same bits.
        """
        if self.duration_s == 0.0:  # s / 0 is numpy's inf or nan, a Python error
            values = self.sample(np.array([t_s], dtype=float))
            dx, dz = (values["foot_position_in_world_m"] - values["com_position_in_world_m"])[0]
            return float(dx), float(dz)
        s = float(t_s) - self.start_s
        g = self.gravity_m_s2
        x0, z0 = self.takeoff_com_in_world_m
        vx, vz = self.takeoff_com_velocity_in_world_m_s
        x = x0 + vx * s
        z = z0 + vz * s - 0.5 * g * s * s
        frac = min(max(s / self.duration_s, 0.0), 1.0)  # np.clip, NaN kept
        beta = self.takeoff_leg_angle_rad + frac * (
            self.landing_leg_angle_rad - self.takeoff_leg_angle_rad
        )
        r = self.leg_length_m
        foot_x = x - r * float(np.sin(beta))
        foot_z = z - r * float(np.cos(beta))
        return foot_x - x, foot_z - z
