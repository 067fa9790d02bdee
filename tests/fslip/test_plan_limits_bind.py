"""Plans where a limit of the F-SLIP NLP binds, met with equality at the limit the test sets.

A conservative coefficient (mu^2 instead of mu, say) satisfies every "within bounds" check;
only a plan pushed onto the bound tells it apart. The limits are set by the test on Purple's
parameters, so the expected value is the test's own number.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from armswing.fslip import FslipParams, JumpPlanner, JumpTarget, Plan
from armswing.fslip.model import ground_reaction_force_n, leg_geometry
from armswing.fslip.plan import StanceTrajectory

TARGET = JumpTarget(height_m=0.15, distance_m=0.10)


def _friction_ratio(plan: Plan, tr: StanceTrajectory) -> float:
    """max |F_x| / F_z over the knots with a normal force above 0.1 % of the weight."""
    x_rel = tr.com_position_in_world_m[:, 0] - tr.cop_in_world_m[:, 0]
    leg = leg_geometry(x_rel, tr.com_position_in_world_m[:, 1])
    fx, fz = ground_reaction_force_n(leg, tr.leg_force_n, tr.flywheel_torque_nm)
    loaded = fz > 1e-3 * plan.params.weight_n
    return float(np.max(np.abs(fx[loaded]) / fz[loaded]))


def test_friction_binds_at_the_set_coefficient(params: FslipParams) -> None:
    """With mu = 0.1 the landing's braking needs all the friction there is (eq. 10)."""
    mu = 0.1
    plan = JumpPlanner(dataclasses.replace(params, friction=mu)).plan(TARGET, arm_swing=True)
    assert abs(_friction_ratio(plan, plan.landing) - mu) < 1e-6
    assert _friction_ratio(plan, plan.jumping) <= mu + 1e-6


def test_the_flywheel_torque_bound_of_eq_9_binds(params: FslipParams) -> None:
    """With the flywheel torque limited to 2 N m, the AS plan uses exactly that much."""
    limit = 2.0
    p = dataclasses.replace(params, flywheel_torque_limit_nm=limit)
    plan = JumpPlanner(p).plan(TARGET, arm_swing=True)
    for tr in (plan.jumping, plan.landing):
        peak = float(np.max(np.abs(tr.flywheel_torque_nm)))
        assert abs(peak - limit) < 1e-5 * limit
