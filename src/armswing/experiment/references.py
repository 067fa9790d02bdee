"""The pieces of a tick's references (paper sec. IV) that do not depend on the planner:
the crouch's smooth CoM blend, postures between postures, the arms at a swing angle.

The references of each phase are built from them and the plan's samples in
:mod:`armswing.experiment.phase_references`; sampling a plan is the planner's
(:mod:`armswing.planning`).
"""

from __future__ import annotations

import numba
import numpy as np

from armswing.wbc import PointReference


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


def posture_blend_rad(start_rad: np.ndarray, end_rad: np.ndarray, fraction: float) -> np.ndarray:
    """Joint posture between two postures, ``fraction`` in [0, 1] (clipped):
    ``start + f (end - start)`` per joint (a new array)."""
    return _posture_blend(start_rad, end_rad, float(fraction))


def arm_reference_rad(
    posture_rad: np.ndarray, swing_mask: np.ndarray, flywheel_angle_rad: float, sign: float
) -> np.ndarray:
    """Posture with the swing joints turned by the flywheel angle theta (eq. 3).

    ``sign`` is +1 when a positive common swing-joint rotation gives positive pitch momentum
    (:func:`armswing.fslip.params.swing_joint_sign`). A new array.
    """
    return _turn_joints(
        np.asarray(posture_rad, dtype=float),
        np.asarray(swing_mask, dtype=np.bool_),
        sign * flywheel_angle_rad,
    )


@numba.njit(cache=True, nogil=True)
def _posture_blend(start_rad: np.ndarray, end_rad: np.ndarray, fraction: float) -> np.ndarray:
    """:func:`posture_blend_rad`'s values, one joint at a time (the clip keeps NaN)."""
    f = fraction
    if f < 0.0:
        f = 0.0
    if f > 1.0:
        f = 1.0
    out = np.empty(start_rad.shape[0])
    for i in range(out.shape[0]):
        out[i] = start_rad[i] + f * (end_rad[i] - start_rad[i])
    return out


@numba.njit(cache=True, nogil=True)
def _turn_joints(posture_rad: np.ndarray, mask: np.ndarray, turn_rad: float) -> np.ndarray:
    """A copy of ``posture_rad`` with ``turn_rad`` added to the joints of ``mask``."""
    out = posture_rad.copy()
    for i in range(out.shape[0]):
        if mask[i]:
            out[i] += turn_rad
    return out
