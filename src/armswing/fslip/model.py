"""The F-SLIP model of the paper (sec. II-A, eqs. 1-4), as pure functions.

A point mass ``m`` (the whole-body CoM) sits on a massless leg of length ``r`` at angle
``beta`` from the vertical (positive with the CoM ahead, +x, of the foot); a flywheel of
inertia ``I`` (the swing arms) is driven by a torque ``tau``:

    m xdd = -(tau / r) cos(beta) + Fs sin(beta)          (1)
    m zdd = -m g + (tau / r) sin(beta) + Fs cos(beta)    (2)
    I thetadd = tau                                      (3)
    Fs = k (r0 - r)                                      (4)

The leg injects energy through its rest length: ``r0(t)`` is the actuated control and
``k`` a series compliance (docs/paper-notes.md, "Energy injection"). The leg's foot is the
centre of pressure (CoP), which the planner may move within the sole (``cop_x_m``, the
third control; docs/paper-notes.md, "Foot = centre of pressure"). The flywheel angle
``theta`` is measured about the world +y axis (x forward, z up), the sense in which
the total angular momentum about the foot ``m (z xd - x zd) + I thetad`` changes only by
gravity's moment ``m g x``: the reaction ``-tau`` on the body is carried by the ground as
a force ``tau / r`` perpendicular to the leg.

Every function here uses only ``+ - * /`` and ``** 0.5`` (no trigonometry: ``sin beta``
and ``cos beta`` are ``x / r`` and ``z / r``), so the same code takes NumPy arrays or
floats (numeric) and CasADi ``SX``/``MX`` expressions (symbolic). Positions are relative
to the foot (the CoP): ``x_rel_m = x_com - x_cop``, ``z_m = z_com`` (ground at z = 0).
"""

from __future__ import annotations

from typing import Any, NamedTuple

GRAVITY_M_S2 = 9.81

# Order of the state and control vectors used by the transcription and the re-integration.
STATE_NAMES = ("x_rel_m", "z_m", "xd_m_s", "zd_m_s", "theta_rad", "thetad_rad_s")
CONTROL_NAMES = ("rest_length_m", "flywheel_torque_nm", "cop_x_m")
NX = len(STATE_NAMES)
NU = len(CONTROL_NAMES)

Scalar = Any  # float, numpy array or CasADi expression


class LegGeometry(NamedTuple):
    """Leg length ``r`` [m] and ``(sin beta, cos beta)`` of the leg from foot to CoM."""

    length_m: Scalar
    sin_beta: Scalar
    cos_beta: Scalar


class FslipDerivatives(NamedTuple):
    """Accelerations of eqs. (1)-(3): ``xdd`` [m/s^2], ``zdd`` [m/s^2], ``thetadd`` [rad/s^2]."""

    xdd_m_s2: Scalar
    zdd_m_s2: Scalar
    thetadd_rad_s2: Scalar


def leg_geometry(x_rel_m: Scalar, z_m: Scalar) -> LegGeometry:
    """Leg length and angle of the CoM at ``(x_rel, z)`` relative to the foot.

    ``r = sqrt(x_rel^2 + z^2)``, ``sin beta = x_rel / r``, ``cos beta = z / r``: beta from
    the vertical, positive with the CoM ahead of the foot (the beta of eqs. 1-2).
    """
    r = (x_rel_m * x_rel_m + z_m * z_m) ** 0.5
    return LegGeometry(r, x_rel_m / r, z_m / r)


def spring_force_n(stiffness_n_m: Scalar, rest_length_m: Scalar, leg_length_m: Scalar) -> Scalar:
    """Leg force ``Fs = k (r0 - r)`` [N], eq. (4); positive pushes the CoM away from the foot."""
    return stiffness_n_m * (rest_length_m - leg_length_m)


def fslip_accelerations(
    mass_kg: Scalar,
    inertia_kg_m2: Scalar,
    leg: LegGeometry,
    leg_force_n: Scalar,
    flywheel_torque_nm: Scalar,
    gravity_m_s2: Scalar = GRAVITY_M_S2,
) -> FslipDerivatives:
    """CoM and flywheel accelerations in stance, eqs. (1)-(3).

    Args:
        mass_kg: Total mass m [kg].
        inertia_kg_m2: Flywheel inertia I [kg m^2].
        leg: Leg length and angle (:func:`leg_geometry`).
        leg_force_n: Leg (spring) force Fs [N], eq. (4).
        flywheel_torque_nm: Torque tau [N m] on the flywheel.
        gravity_m_s2: g [m/s^2].
    """
    tangential = flywheel_torque_nm / leg.length_m  # [N]
    xdd = (-tangential * leg.cos_beta + leg_force_n * leg.sin_beta) / mass_kg  # eq. (1)
    zdd = -gravity_m_s2 + (tangential * leg.sin_beta + leg_force_n * leg.cos_beta) / mass_kg  # (2)
    thetadd = flywheel_torque_nm / inertia_kg_m2  # eq. (3)
    return FslipDerivatives(xdd, zdd, thetadd)


def ground_reaction_force_n(
    leg: LegGeometry, leg_force_n: Scalar, flywheel_torque_nm: Scalar
) -> tuple[Scalar, Scalar]:
    """Ground reaction force ``(Fx, Fz)`` [N] on the foot: the right-hand sides of eq. (1) and eq. (2)
    without gravity, ``Fx = -(tau/r) cos beta + Fs sin beta``, ``Fz = (tau/r) sin beta + Fs cos beta``.

    These are the forces of the friction cone, eq. (10).
    """
    tangential = flywheel_torque_nm / leg.length_m
    fx = -tangential * leg.cos_beta + leg_force_n * leg.sin_beta
    fz = tangential * leg.sin_beta + leg_force_n * leg.cos_beta
    return fx, fz


def leg_length_rate_m_s(x_rel_m: Scalar, z_m: Scalar, xd_m_s: Scalar, zd_m_s: Scalar) -> Scalar:
    """``rd = (x xd + z zd) / r`` [m/s]."""
    r = (x_rel_m * x_rel_m + z_m * z_m) ** 0.5
    return (x_rel_m * xd_m_s + z_m * zd_m_s) / r


def leg_length_acceleration_m_s2(
    x_rel_m: Scalar, z_m: Scalar, xd_m_s: Scalar, zd_m_s: Scalar, xdd_m_s2: Scalar, zdd_m_s2: Scalar
) -> Scalar:
    """``rdd`` [m/s^2], the leg-length acceleration of the cost eq. (11).

    From ``r^2 = x^2 + z^2``: ``rdd = (xd^2 + zd^2 + x xdd + z zdd - rd^2) / r``.
    """
    r = (x_rel_m * x_rel_m + z_m * z_m) ** 0.5
    rd = (x_rel_m * xd_m_s + z_m * zd_m_s) / r
    return (xd_m_s * xd_m_s + zd_m_s * zd_m_s + x_rel_m * xdd_m_s2 + z_m * zdd_m_s2 - rd * rd) / r


def stance_state_derivative(
    state: tuple[Scalar, ...] | list[Scalar],
    control: tuple[Scalar, ...] | list[Scalar],
    mass_kg: Scalar,
    inertia_kg_m2: Scalar,
    stiffness_n_m: Scalar,
    gravity_m_s2: Scalar = GRAVITY_M_S2,
) -> list[Scalar]:
    """Time derivative of the stance state ``(x, z, xd, zd, theta, thetad)``, eqs. (1)-(4).

    ``x`` is the CoM's horizontal position in the phase frame; ``control = (r0, tau, x_cop)``:
    leg rest length [m], flywheel torque [N m] and the foot (CoP) position in the same frame [m].
    """
    x, z, xd, zd, _theta, thetad = state
    r0, tau, cop = control
    leg = leg_geometry(x - cop, z)
    fs = spring_force_n(stiffness_n_m, r0, leg.length_m)
    acc = fslip_accelerations(mass_kg, inertia_kg_m2, leg, fs, tau, gravity_m_s2)
    return [xd, zd, acc.xdd_m_s2, acc.zdd_m_s2, thetad, acc.thetadd_rad_s2]
