"""F-SLIP plan -> whole-body references (paper sec. III -> sec. IV).

The plan lives in the sagittal (x, z) plane with the stance foot at x = 0 on z = 0. The
robot's references are the plan placed where the robot actually is:

- CoM (jumping, landing): ``p_com = (x_plan + dx, y_0, z_plan + dz)`` with ``(dx, dz)`` the
  measured foot midpoint minus the plan's foot at the phase's start, so a late or early
  touch-down, or one on a raised floor, is tracked from where the feet really are; past
  the planned take-off with the feet still down, the planned flight's ballistic CoM.
- Feet (flight): each sole at ``foot_plan - com_plan`` from the CoM (the leg of length r at
  angle beta, eqs. 12-13), plus its lateral offset at the crouch.
- Arms: the swing joints at the flywheel angle (``arm_reference_rad``) when the planned
  flywheel is tracked.

Pure functions of a plan sample: the phase machine in :mod:`armswing.experiment.run`
decides which one applies and at what plan time. They run once per control tick, so they
sample the plan at their one time with the plan's single-time paths
(:meth:`~armswing.fslip.plan.StanceTrajectory.sample_at`,
:meth:`~armswing.fslip.flight.FlightPhase.foot_from_com_at`) and work on Python floats: the
same arithmetic in the same order as the whole-array samples, so the same bits.
"""

from __future__ import annotations

import numpy as np

from armswing.fslip.flight import FlightPhase
from armswing.fslip.plan import Plan, StancePoint, StanceTrajectory
from armswing.wbc import PointReference

FINITE_DIFFERENCE_S = 1e-3


def _xz_to_3d(xz: np.ndarray, y: float = 0.0) -> np.ndarray:
    return np.array([xz[0], y, xz[1]])


def quintic_blend(s: float) -> tuple[float, float, float]:
    """Smooth 0 -> 1 blend ``10 s^3 - 15 s^4 + 6 s^5`` and its first two derivatives in s."""
    s = min(max(s, 0.0), 1.0)
    return (
        10 * s**3 - 15 * s**4 + 6 * s**5,
        30 * s**2 - 60 * s**3 + 30 * s**4,
        60 * s - 180 * s**2 + 120 * s**3,
    )


def blend_reference(
    start_m: np.ndarray, end_m: np.ndarray, t_s: float, duration_s: float
) -> PointReference:
    """A point moving from ``start_m`` to ``end_m`` along a quintic in ``duration_s``, at rest at both ends."""
    if duration_s <= 0.0:
        return PointReference(np.array(end_m, dtype=float))
    b, db, ddb = quintic_blend(t_s / duration_s)
    delta = np.subtract(end_m, start_m, dtype=float)
    return PointReference(
        position_m=start_m + b * delta,
        velocity_m_s=db / duration_s * delta,
        acceleration_m_s2=ddb / duration_s**2 * delta,
    )


def stance_com_reference(
    stance: StanceTrajectory, t_plan_s: float, offset_in_world_m: np.ndarray, y_m: float
) -> tuple[PointReference, StancePoint]:
    """CoM reference of a stance phase (jumping or landing) at plan time ``t_plan_s``, and the
    phase's plan sample it came from (leg, flywheel: one sample per tick serves both).

    The sample is a :class:`~armswing.fslip.plan.StancePoint`: its attributes are floats
    (``point.leg_length_m``), and ``point[name]`` is the array of ``stance.sample`` at the
    (clipped) time, ``point[name][0]`` its value.

    Args:
        stance: The phase; ``t_plan_s`` is clipped to its time span (the reference holds its
            end state after the phase ends).
        offset_in_world_m: (2,) (dx, dz) added to the plan's (x, z).
        y_m: Lateral CoM position to hold.
    """
    point = stance.sample_at(t_plan_s)
    dx, dz = offset_in_world_m
    if t_plan_s > stance.end_s:
        acc = np.zeros(3)
    else:
        acc = np.array([point.com_ax_m_s2, 0.0, point.com_az_m_s2])
    reference = PointReference(
        position_m=np.array([point.com_x_m + dx, y_m, point.com_z_m + dz]),
        velocity_m_s=np.array([point.com_vx_m_s, 0.0, point.com_vz_m_s]),
        acceleration_m_s2=acc,
    )
    return reference, point


def ballistic_com_reference(
    flight: FlightPhase, t_plan_s: float, offset_in_world_m: np.ndarray, y_m: float
) -> PointReference:
    """CoM reference past the planned take-off while the feet are still down: the planned
    flight's ballistic CoM at plan time ``t_plan_s`` (position, velocity, acceleration -g;
    docs/paper-notes.md, "Past the planned take-off"), so the push-off stops pushing.

    Args:
        flight: The plan's flight phase (its take-off state; ``t_plan_s >= flight.start_s``).
        offset_in_world_m: (2,) (dx, dz) added to the plan's (x, z), the jumping phase's.
        y_m: Lateral CoM position to hold.
    """
    s = t_plan_s - flight.start_s
    g = flight.gravity_m_s2
    x0, z0 = flight.takeoff_com_in_world_m
    vx, vz = flight.takeoff_com_velocity_in_world_m_s
    dx, dz = offset_in_world_m
    return PointReference(
        position_m=np.array([x0 + vx * s + dx, y_m, z0 + vz * s - 0.5 * g * s * s + dz]),
        velocity_m_s=np.array([vx, 0.0, vz - g * s]),
        acceleration_m_s2=np.array([0.0, 0.0, -g]),
    )


def _flight_foot_from_com(plan: Plan, t_plan_s: float) -> tuple[float, float]:
    t = min(max(t_plan_s, plan.takeoff_s), plan.touchdown_s)  # np.clip, NaN kept
    return plan.flight.foot_from_com_at(t)


def flight_foot_from_com_m(plan: Plan, t_plan_s: float) -> np.ndarray:
    """(2,) planned foot minus CoM (x, z) in flight at plan time ``t_plan_s`` (clipped)."""
    return np.array(_flight_foot_from_com(plan, t_plan_s))


def flight_feet_references(
    plan: Plan, t_plan_s: float, lateral_offsets_m: tuple[float, float]
) -> tuple[PointReference, PointReference]:
    """Both soles from the CoM in flight (eqs. 24-26): the planned leg, each foot at its y offset.

    Velocity and acceleration are central finite differences of the planned foot-from-CoM
    vector over ``FINITE_DIFFERENCE_S`` (the flight leg angle is piecewise linear in time).
    """
    h = FINITE_DIFFERENCE_S
    before_x, before_z = _flight_foot_from_com(plan, t_plan_s - h)
    now_x, now_z = _flight_foot_from_com(plan, t_plan_s)
    after_x, after_z = _flight_foot_from_com(plan, t_plan_s + h)
    vel_x = (after_x - before_x) / (2 * h)
    vel_z = (after_z - before_z) / (2 * h)
    acc_x = (after_x - 2 * now_x + before_x) / (h * h)
    acc_z = (after_z - 2 * now_z + before_z) / (h * h)
    left_y, right_y = lateral_offsets_m
    return (
        PointReference(
            np.array([now_x, left_y, now_z]),
            np.array([vel_x, 0.0, vel_z]),
            np.array([acc_x, 0.0, acc_z]),
        ),
        PointReference(
            np.array([now_x, right_y, now_z]),
            np.array([vel_x, 0.0, vel_z]),
            np.array([acc_x, 0.0, acc_z]),
        ),
    )


def posture_blend_rad(start_rad: np.ndarray, end_rad: np.ndarray, fraction: float) -> np.ndarray:
    """Joint posture between two postures, ``fraction`` in [0, 1] (clipped)."""
    f = min(max(fraction, 0.0), 1.0)
    return start_rad + f * (end_rad - start_rad)


def arm_reference_rad(
    posture_rad: np.ndarray, swing_mask: np.ndarray, flywheel_angle_rad: float, sign: float
) -> np.ndarray:
    """Posture with the swing joints turned by the flywheel angle theta (eq. 3).

    ``sign`` is +1 when a positive common swing-joint rotation gives positive pitch momentum
    (:func:`armswing.fslip.params.swing_joint_sign`).
    """
    out = np.array(posture_rad, dtype=float)
    out[swing_mask] += sign * flywheel_angle_rad
    return out
