"""The planner is robot-agnostic: the second biped (MJCF, 10 joints, light arms) plans too.

Its arms are small (I = 0.011 kg m^2) and their range narrow for its flywheel rate, so the
AS plan only solves because the jumping phase leaves the flywheel able to stop within its
range after touchdown (braking at the eq. 9 bound).
"""

from __future__ import annotations

import numpy as np
import pytest

from armswing.fslip import JumpPlanner, JumpTarget, fslip_params_from_robot
from armswing.robot.robot import Robot


@pytest.mark.parametrize("arm_swing", [True, False])
@pytest.mark.parametrize("height_m, distance_m", [(0.08, 0.05), (0.06, 0.0)])
def test_second_biped_plans_and_stops_its_arms(
    minibiped: Robot, arm_swing: bool, height_m: float, distance_m: float
) -> None:
    params = fslip_params_from_robot(minibiped)
    plan = JumpPlanner(params).plan(JumpTarget(height_m, distance_m), arm_swing=arm_swing)
    t = np.linspace(plan.takeoff_s, plan.touchdown_s, 501)
    z = plan.sample_many(t)["com_position_in_world_m"][:, 1]
    assert abs(z.max() - (params.com_height_standing_m + height_m)) < 1e-6
    end = plan.landing
    assert abs(end.flywheel_rate_rad_s[-1]) < 1e-6  # the arms come to rest (eq. 15)
    theta = np.concatenate([plan.jumping.flywheel_angle_rad, end.flywheel_angle_rad])
    assert theta.min() >= params.flywheel_angle_lower_rad - 1e-6
    assert theta.max() <= params.flywheel_angle_upper_rad + 1e-6
