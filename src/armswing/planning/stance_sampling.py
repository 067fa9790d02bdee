"""An F-SLIP stance phase (push-off or landing) sampled at one time in one compiled pass.

The control tick samples the plan once (:meth:`~armswing.planning.fslip.FslipJumpPlan.push_off`,
``landing``). :func:`sample_stance` computes what
:meth:`~armswing.fslip.plan.StanceTrajectory.sample_at` and the F-SLIP adapter computed
from it, with the same operations in the same order (so the same bits), on knot arrays
gathered once per phase (:func:`stance_knots`):

- the time clipped to the phase's span (NaN kept), its knot interval ``j =
  bisect_right(t_k, t) - 1`` and ``i = clip(j, 0, n - 2)``;
- the CoM (x, z) and the flywheel angle and rate by the trapezoidal-collocation quadratic
  ``y_i + r_i s + (r_i+1 - r_i) s^2 / (2 h)`` (``s = t - t_i``, ``h = t_i+1 - t_i``), the
  CoM acceleration, the flywheel torque and the centre of pressure (the foot) by
  ``np.interp``'s steps (:func:`interp_at`);
- the leg length ``hypot(x_com - x_foot, z_com - z_foot)`` and the extension ``(r -
  r_crouch) / (r_extended - r_crouch)``; the pitch momentum ``I thetad`` (eq. 3);
- past the phase's end the CoM acceleration is zero, and so is the torque unless the
  caller keeps it (the push-off does).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numba
import numpy as np

from armswing.fslip.plan import StanceTrajectory
from armswing.numba_struct import struct_mirror


class StanceKnots(NamedTuple):
    """A stance phase's knot arrays (each (n,)) and the constants its samples use."""

    time_s: np.ndarray
    com_x_m: np.ndarray
    com_z_m: np.ndarray
    com_vx_m_s: np.ndarray
    com_vz_m_s: np.ndarray
    com_ax_m_s2: np.ndarray
    com_az_m_s2: np.ndarray
    flywheel_angle_rad: np.ndarray
    flywheel_rate_rad_s: np.ndarray
    flywheel_acceleration_rad_s2: np.ndarray
    flywheel_torque_nm: np.ndarray
    cop_x_m: np.ndarray
    cop_z_m: np.ndarray
    flywheel_inertia_kg_m2: float
    leg_length_crouch_m: float
    leg_length_extended_m: float


StanceKnotsStruct = struct_mirror(StanceKnots, globals())


@numba.njit(cache=True, nogil=True)
def _make_stance_knots(*fields):
    """The :class:`StanceKnots` StructRef of its fields (the mirror's cached maker)."""
    return StanceKnotsStruct(*fields)


def stance_knots(
    stance: StanceTrajectory,
    flywheel_inertia_kg_m2: float,
    leg_length_crouch_m: float,
    leg_length_extended_m: float,
) -> Any:
    """The knot arrays of ``stance`` (copies, contiguous), with the plan's flywheel inertia
    [kg m^2] for the pitch momentum and the legs' crouch and extended lengths [m] for the
    extension (the F-SLIP parameters'), as one StructRef of :class:`StanceKnots`' fields:
    numba types a NamedTuple argument field by field (about 4 us a call for these 16), a
    StructRef as one object."""

    def column(values: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(values, dtype=np.float64)

    com, vel, acc = (
        stance.com_position_in_world_m,
        stance.com_velocity_in_world_m_s,
        stance.com_acceleration_in_world_m_s2,
    )
    knots = StanceKnots(
        column(stance.time_s),
        column(com[:, 0]),
        column(com[:, 1]),
        column(vel[:, 0]),
        column(vel[:, 1]),
        column(acc[:, 0]),
        column(acc[:, 1]),
        column(stance.flywheel_angle_rad),
        column(stance.flywheel_rate_rad_s),
        # As StanceTrajectory.sample: the knot rates of thetad, tau / I, elementwise.
        column(stance.flywheel_torque_nm / stance.flywheel_inertia_kg_m2),
        column(stance.flywheel_torque_nm),
        column(stance.cop_in_world_m[:, 0]),
        column(stance.cop_in_world_m[:, 1]),
        float(flywheel_inertia_kg_m2),
        float(leg_length_crouch_m),
        float(leg_length_extended_m),
    )
    return _make_stance_knots(*knots)


@numba.njit(cache=True, nogil=True)
def quadratic_at(
    t: float, i: int, knots_s: np.ndarray, value: np.ndarray, rate: np.ndarray
) -> float:
    """The trapezoidal-collocation quadratic of ``value`` with knot ``rate`` at ``t`` in
    interval ``i``."""
    h = knots_s[i + 1] - knots_s[i]
    s = t - knots_s[i]
    return value[i] + rate[i] * s + (rate[i + 1] - rate[i]) * s * s / (2.0 * h)


@numba.njit(cache=True, nogil=True)
def interp_at(t: float, j: int, knots_s: np.ndarray, value: np.ndarray) -> float:
    """``np.interp(t, knots_s, value)`` for one ``t`` within the knots, ``j`` its interval
    (``bisect_right(knots_s, t) - 1``): numpy's own steps (``compiled_base.c``)."""
    if t != t:
        return t
    if j == knots_s.shape[0] - 1 or knots_s[j] == t:
        return value[j]
    slope = (value[j + 1] - value[j]) / (knots_s[j + 1] - knots_s[j])
    out = slope * (t - knots_s[j]) + value[j]
    if out != out:
        out = slope * (t - knots_s[j + 1]) + value[j + 1]
        if out != out and value[j] == value[j + 1]:
            out = value[j]
    return out


@numba.njit(cache=True, nogil=True)
def sample_stance(
    k: StanceKnots, t_s: float, torque_past_end: bool
) -> tuple[np.ndarray, float, float, float, float]:
    """The stance at plan time ``t_s`` [s] (see the module docstring): the CoM's position,
    velocity and acceleration (the rows of one new (3, 3) array, y = 0), the pitch momentum
    [N m s], its rate (the flywheel torque) [N m], the swing angle [rad] and the legs'
    extension. ``k`` is :func:`stance_knots`' StructRef."""
    ts = k.time_s
    start, end = ts[0], ts[ts.shape[0] - 1]
    t = t_s
    if start > t:
        t = start
    if end < t:
        t = end
    j = int(np.searchsorted(ts, t, side="right")) - 1
    i = min(max(j, 0), ts.shape[0] - 2)
    com_x = quadratic_at(t, i, ts, k.com_x_m, k.com_vx_m_s)
    com_z = quadratic_at(t, i, ts, k.com_z_m, k.com_vz_m_s)
    com_vx = quadratic_at(t, i, ts, k.com_vx_m_s, k.com_ax_m_s2)
    com_vz = quadratic_at(t, i, ts, k.com_vz_m_s, k.com_az_m_s2)
    angle = quadratic_at(t, i, ts, k.flywheel_angle_rad, k.flywheel_rate_rad_s)
    rate = quadratic_at(t, i, ts, k.flywheel_rate_rad_s, k.flywheel_acceleration_rad_s2)
    com = np.zeros((3, 3))  # one array returned: each costs its boxing
    com[0, 0], com[0, 2] = com_x, com_z
    com[1, 0], com[1, 2] = com_vx, com_vz
    if not t_s > end:
        com[2, 0] = interp_at(t, j, ts, k.com_ax_m_s2)
        com[2, 2] = interp_at(t, j, ts, k.com_az_m_s2)
    torque = 0.0
    if torque_past_end or t_s <= end:
        torque = interp_at(t, j, ts, k.flywheel_torque_nm)
    foot_x = interp_at(t, j, ts, k.cop_x_m)
    foot_z = interp_at(t, j, ts, k.cop_z_m)
    r = np.hypot(com_x - foot_x, com_z - foot_z)
    crouch = k.leg_length_crouch_m
    extension = (r - crouch) / (k.leg_length_extended_m - crouch)
    momentum = k.flywheel_inertia_kg_m2 * rate
    return com, momentum, torque, angle, extension
