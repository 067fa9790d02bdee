"""The rebound stance of a jump series: from a touch-down state to the next take-off.

It must start exactly at the given touch-down state, obey the stance dynamics (eqs. 1-4)
by its trapezoidal residuals, take off with the leg extended at the velocity whose
ballistic flight reaches the apex z_stand + h and lands the foot d ahead of the stance
feet at the capture point (eqs. 12-13), and a warm start from a neighbouring plan must
need fewer iterations than a cold one.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from armswing.fslip import FslipParams, JumpPlanner, JumpTarget, Plan
from armswing.fslip.flight import capture_point_m
from armswing.fslip.plan import StanceTrajectory

TARGET = JumpTarget(height_m=0.10, distance_m=0.10)


def touchdown_state(plan: Plan) -> np.ndarray:
    """The plan's touch-down state, x relative to its landing feet."""
    td = plan.landing.sample(np.array([plan.touchdown_s]))
    rel = td["com_position_in_world_m"][0] - np.array([plan.landing_foot_in_world_m[0], 0.0])
    return np.array(
        [
            rel[0],
            rel[1],
            *td["com_velocity_in_world_m_s"][0],
            td["flywheel_angle_rad"][0],
            td["flywheel_rate_rad_s"][0],
        ]
    )


@pytest.fixture(scope="module")
def first(planner: JumpPlanner) -> Plan:
    return planner.plan_series_start(TARGET, arm_swing=True)


@pytest.mark.parametrize("arm_swing", [True, False])
def test_a_rebound_starts_at_the_touchdown_and_reaches_the_next_target(
    planner: JumpPlanner,
    params: FslipParams,
    first: Plan,
    arm_swing: bool,
    check_stance: Callable[[Plan, StanceTrajectory], None],
) -> None:
    x0 = touchdown_state(first)
    plan = planner.plan_rebound(x0, TARGET, arm_swing=arm_swing)
    check_stance(plan, plan.jumping)  # dynamics residuals and every stance limit
    check_stance(plan, plan.landing)
    start = plan.jumping
    expected = x0.copy()
    if not arm_swing:
        expected[4:] = 0.0  # the flywheel is locked
    got = np.array(
        [
            *start.com_position_in_world_m[0],
            *start.com_velocity_in_world_m_s[0],
            start.flywheel_angle_rad[0],
            start.flywheel_rate_rad_s[0],
        ]
    )
    np.testing.assert_allclose(got, expected, atol=1e-9)
    assert start.com_velocity_in_world_m_s[0, 1] < -1.0  # it starts falling, not at rest
    g = params.gravity_m_s2
    vx, vz = plan.takeoff_velocity_in_world_m_s
    z_to = plan.flight.takeoff_com_in_world_m[1]
    apex = z_to + vz**2 / (2 * g)
    assert apex == pytest.approx(params.com_height_standing_m + TARGET.height_m, abs=1e-6)
    # The landing foot d ahead of the stance feet (x = 0), the CoM at the capture point.
    td = plan.landing.com_position_in_world_m[0]
    assert plan.landing_foot_in_world_m[0] == pytest.approx(TARGET.distance_m, abs=1e-12)
    x_cp = capture_point_m(vx, td[1], g)
    assert plan.landing_foot_in_world_m[0] - td[0] == pytest.approx(x_cp, abs=1e-6)
    if not arm_swing:
        assert np.all(plan.jumping.flywheel_torque_nm == 0.0)


def test_a_warm_rebound_needs_fewer_iterations(planner: JumpPlanner, first: Plan) -> None:
    x0 = touchdown_state(first)
    cold = planner.plan_rebound(x0, TARGET)
    nearby = x0 + np.array([0.004, -0.002, 0.03, -0.04, 0.0, 0.0])
    warm = planner.plan_rebound(nearby, TARGET, warm_start=cold)
    fresh = planner.plan_rebound(nearby, TARGET)
    assert warm.solver["warm_started"] and not fresh.solver["warm_started"]
    assert warm.solver["jumping"]["iterations"] < fresh.solver["jumping"]["iterations"]
    # Both solve the same problem: the same optimum.
    np.testing.assert_allclose(
        warm.jumping.com_position_in_world_m, fresh.jumping.com_position_in_world_m, atol=1e-5
    )


def test_a_series_first_jump_lands_d_ahead_of_its_feet(planner: JumpPlanner, first: Plan) -> None:
    single = planner.plan(TARGET, arm_swing=True)
    assert first.landing_foot_in_world_m[0] == pytest.approx(TARGET.distance_m, abs=1e-12)
    # The single jump measures d from the crouched CoM (x0 < 0 on Purple) instead.
    x0 = single.jumping.com_position_in_world_m[0, 0]
    assert single.landing_foot_in_world_m[0] == pytest.approx(x0 + TARGET.distance_m, abs=1e-12)
    assert not math.isclose(x0, 0.0, abs_tol=1e-4)
