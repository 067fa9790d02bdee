"""AS against NAS for the paper's target (h = 0.15 m, d = 0.1 m)."""

from __future__ import annotations

import numpy as np

from armswing.fslip import Plan


def test_as_flywheel_moves_within_its_bounds(plan_as: Plan) -> None:
    p = plan_as.params
    for tr in (plan_as.jumping, plan_as.landing):
        tau = tr.flywheel_torque_nm
        assert np.abs(tau).max() > 1.0  # the arms are used
        assert np.abs(tau).max() <= p.flywheel_torque_limit_nm + 1e-6
    theta = np.concatenate([plan_as.jumping.flywheel_angle_rad, plan_as.landing.flywheel_angle_rad])
    assert np.ptp(theta) > 0.1


def test_nas_flywheel_stays_locked(plan_nas: Plan) -> None:
    for tr in (plan_nas.jumping, plan_nas.landing):
        assert np.all(tr.flywheel_torque_nm == 0.0)
        assert np.abs(tr.flywheel_rate_rad_s).max() < 1e-12  # rounding only
    assert abs(plan_nas.flight.flywheel_rate_rad_s) < 1e-12


def test_as_cost_is_lower_than_nas(plan_as: Plan, plan_nas: Plan) -> None:
    """Same target, same limits: the arms lower eq. (11) in each stance phase."""
    assert plan_as.cost_jumping < plan_nas.cost_jumping
    assert plan_as.cost_landing < plan_nas.cost_landing
    assert plan_as.cost < plan_nas.cost


def test_both_reach_the_same_apex(plan_as: Plan, plan_nas: Plan) -> None:
    for plan in (plan_as, plan_nas):
        t = np.linspace(plan.takeoff_s, plan.touchdown_s, 2001)
        z = plan.sample_many(t)["com_position_in_world_m"][:, 1]
        apex = plan.params.com_height_standing_m + plan.height_m
        assert abs(z.max() - apex) < 1e-6
