"""F-SLIP plan -> whole-body references (paper sec. III -> sec. IV).

The plan lives in the sagittal (x, z) plane with the stance foot at x = 0 on z = 0. The
robot's references are the plan placed where the robot actually is:

- CoM (jumping, landing): ``p_com = (x_plan + dx, y_0, z_plan + dz)`` with ``(dx, dz)`` the
  measured foot midpoint minus the plan's foot at the phase's start, so a late or early
  touch-down, or one on a raised floor, is tracked from where the feet really are.
- Feet (flight): each sole at ``foot_plan - com_plan`` from the CoM (the leg of length r at
  angle beta, eqs. 12-13), plus its lateral offset at the crouch.
- Arms: the swing joints at the flywheel angle (``arm_reference_rad``) when the planned
  flywheel is tracked.

Pure functions of a plan sample: the phase machine in :mod:`armswing.experiment.run`
decides which one applies and at what plan time.
"""

from __future__ import annotations

import numpy as np

from armswing.fslip.plan import Plan, StanceTrajectory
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
    delta = np.asarray(end_m, dtype=float) - np.asarray(start_m, dtype=float)
    return PointReference(
        position_m=start_m + b * delta,
        velocity_m_s=db / duration_s * delta,
        acceleration_m_s2=ddb / duration_s**2 * delta,
    )


def stance_com_reference(
    stance: StanceTrajectory, t_plan_s: float, offset_in_world_m: np.ndarray, y_m: float
) -> tuple[PointReference, dict[str, np.ndarray]]:
    """CoM reference of a stance phase (jumping or landing) at plan time ``t_plan_s``, and the
    phase's plan sample it came from (leg, flywheel: one sample per tick serves both).

    Args:
        stance: The phase; ``t_plan_s`` is clipped to its time span (the reference holds its
            end state after the phase ends).
        offset_in_world_m: (2,) (dx, dz) added to the plan's (x, z).
        y_m: Lateral CoM position to hold.
    """
    t = float(np.clip(t_plan_s, stance.start_s, stance.end_s))
    values = stance.sample(np.array([t]))
    after_end = t_plan_s > stance.end_s
    acc = np.zeros(2) if after_end else values["com_acceleration_in_world_m_s2"][0]
    reference = PointReference(
        position_m=_xz_to_3d(values["com_position_in_world_m"][0] + offset_in_world_m, y_m),
        velocity_m_s=_xz_to_3d(values["com_velocity_in_world_m_s"][0]),
        acceleration_m_s2=_xz_to_3d(acc),
    )
    return reference, values


def flight_foot_from_com_m(plan: Plan, t_plan_s: float) -> np.ndarray:
    """(2,) planned foot minus CoM (x, z) in flight at plan time ``t_plan_s`` (clipped)."""
    t = float(np.clip(t_plan_s, plan.takeoff_s, plan.touchdown_s))
    values = plan.flight.sample(np.array([t]))
    return np.asarray(values["foot_position_in_world_m"][0] - values["com_position_in_world_m"][0])


def flight_feet_references(
    plan: Plan, t_plan_s: float, lateral_offsets_m: tuple[float, float]
) -> tuple[PointReference, PointReference]:
    """Both soles from the CoM in flight (eqs. 24-26): the planned leg, each foot at its y offset.

    Velocity and acceleration are central finite differences of the planned foot-from-CoM
    vector over ``FINITE_DIFFERENCE_S`` (the flight leg angle is piecewise linear in time).
    """
    h = FINITE_DIFFERENCE_S
    before = flight_foot_from_com_m(plan, t_plan_s - h)
    now = flight_foot_from_com_m(plan, t_plan_s)
    after = flight_foot_from_com_m(plan, t_plan_s + h)
    vel = (after - before) / (2 * h)
    acc = (after - 2 * now + before) / (h * h)
    return tuple(  # type: ignore[return-value]
        PointReference(_xz_to_3d(now, y), _xz_to_3d(vel), _xz_to_3d(acc)) for y in lateral_offsets_m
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
