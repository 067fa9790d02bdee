"""Every constraint of the planned jump holds at every knot, recomputed from the Plan's own
arrays with NumPy (not read from IPOPT's status). Tolerance 1e-6 in the units the
constraints are written in: m, m/s, rad, rad/s, and forces in units of the weight m g
(the stance checks are the ``check_stance`` fixture of conftest.py)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from armswing.fslip import FslipParams, Plan
from armswing.fslip.plan import StanceTrajectory

TOL = 1e-6  # as in conftest.py


def test_stance_constraints_hold_at_every_knot(
    plan: Plan, check_stance: Callable[[Plan, StanceTrajectory], None]
) -> None:
    check_stance(plan, plan.jumping)
    check_stance(plan, plan.landing)


def test_jumping_phase_starts_at_crouched_rest(plan: Plan, params: FslipParams) -> None:
    x0 = plan.jumping.com_position_in_world_m[0]
    r, b = params.leg_length_crouch_m, params.leg_angle_crouch_rad
    assert np.allclose(x0, [r * math.sin(b), r * math.cos(b)], atol=1e-12)
    assert np.all(plan.jumping.com_velocity_in_world_m_s[0] == 0.0)
    assert plan.jumping.flywheel_rate_rad_s[0] == 0.0
    assert np.allclose(plan.stance_foot_in_world_m, [0.0, 0.0])


def test_takeoff_reaches_the_apex_and_lands_at_the_capture_point(plan: Plan) -> None:
    """Eqs. (6)-(7) with the ballistic flight to h, and eqs. (12)-(13) at touchdown."""
    p, g = plan.params, plan.params.gravity_m_s2
    tr = plan.jumping
    x_tf, z_tf = tr.com_position_in_world_m[-1]
    vx, vz = plan.takeoff_velocity_in_world_m_s
    cop_tf = tr.cop_in_world_m[-1, 0]
    assert abs(math.hypot(x_tf - cop_tf, z_tf) - p.leg_length_extended_m) < TOL  # leg extended
    assert abs(z_tf + vz**2 / (2 * g) - (p.com_height_standing_m + plan.height_m)) < TOL  # apex
    # touchdown state: the end of the ballistic flight is the first landing knot
    t = plan.flight.duration_s
    x_td, z_td = x_tf + vx * t, z_tf + vz * t - 0.5 * g * t * t
    assert np.allclose(plan.landing.com_position_in_world_m[0], [x_td, z_td], atol=TOL)
    assert np.allclose(plan.landing.com_velocity_in_world_m_s[0], [vx, vz - g * t], atol=TOL)
    x_cp = vx * math.sqrt(z_td / g)  # eq. (13)
    foot_x = plan.landing_foot_in_world_m[0]
    assert abs((foot_x - x_td) - x_cp) < TOL
    beta = -math.asin(x_cp / p.leg_length_extended_m)  # eq. (12), consistent form
    assert abs(plan.flight.landing_leg_angle_rad - beta) < 1e-12
    assert abs(math.hypot(foot_x - x_td, z_td) - p.leg_length_extended_m) < TOL
    theta_td = plan.landing.flywheel_angle_rad[0]
    assert p.flywheel_angle_lower_rad - TOL <= theta_td <= p.flywheel_angle_upper_rad + TOL


def test_landing_ends_in_the_static_configuration(plan: Plan) -> None:
    """Eqs. (14)-(16), plus tau_N = 0 and the CoP at the feet's midpoint."""
    p, tr = plan.params, plan.landing
    foot_x = plan.landing_foot_in_world_m[0]
    x_N, z_N = tr.com_position_in_world_m[-1]
    assert abs(z_N - p.com_height_standing_m) < TOL  # eq. (14)
    assert abs(x_N - foot_x) < TOL and np.all(np.abs(tr.com_velocity_in_world_m_s[-1]) < TOL)
    assert abs(tr.flywheel_rate_rad_s[-1]) < TOL  # eq. (15)
    assert abs(tr.leg_force_n[-1] / p.weight_n - 1.0) < TOL  # eq. (16)
    assert tr.flywheel_torque_nm[-1] == 0.0 and abs(tr.cop_in_world_m[-1, 0] - foot_x) < TOL


def test_motion_distance_is_the_rest_to_rest_com_travel(plan: Plan) -> None:
    start = plan.jumping.com_position_in_world_m[0, 0]
    end = plan.landing.com_position_in_world_m[-1, 0]
    assert abs((end - start) - plan.distance_m) < TOL


def test_cost_is_eq_11(plan: Plan) -> None:
    """Recompute sum (c1 rdd^2 + c2 tau^2) dT (+ the CoP-rate term) from the knots."""
    s = plan.settings
    for tr, cost in ((plan.jumping, plan.cost_jumping), (plan.landing, plan.cost_landing)):
        rel = tr.com_position_in_world_m - tr.cop_in_world_m
        v, a = tr.com_velocity_in_world_m_s, tr.com_acceleration_in_world_m_s2
        r = np.hypot(rel[:, 0], rel[:, 1])
        rd = np.sum(rel * v, axis=1) / r
        rdd = (np.sum(v * v, axis=1) + np.sum(rel * a, axis=1) - rd**2) / r
        dt = tr.time_s[1] - tr.time_s[0]
        eq11 = np.sum(s.c1 * rdd**2 + s.c2 * tr.flywheel_torque_nm**2) * dt
        cop_term = s.cop_rate_weight * np.sum((np.diff(tr.cop_in_world_m[:, 0]) / dt) ** 2) * dt
        assert abs(eq11 + cop_term - cost) < 1e-6 * max(1.0, cost)
