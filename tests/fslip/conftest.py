"""Fixtures of the F-SLIP tests: Purple's parameters and the paper's AS and NAS plans,
planned once per session (h = 0.15 m, d = 0.1 m)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from armswing.fslip import FslipParams, JumpPlanner, JumpTarget, Plan, fslip_params_from_robot
from armswing.fslip.model import ground_reaction_force_n, leg_geometry, stance_state_derivative
from armswing.fslip.plan import StanceTrajectory
from armswing.robot.robot import Robot

PAPER_TARGET = JumpTarget(height_m=0.15, distance_m=0.10)
TOL = 1e-6  # constraint tolerance: m, m/s, rad, rad/s; forces in units of m g


@pytest.fixture(scope="session")
def params(purple: Robot) -> FslipParams:
    return fslip_params_from_robot(purple)


@pytest.fixture(scope="session")
def planner(params: FslipParams) -> JumpPlanner:
    return JumpPlanner(params)


@pytest.fixture(scope="session")
def plan_as(planner: JumpPlanner) -> Plan:
    return planner.plan(PAPER_TARGET, arm_swing=True)


@pytest.fixture(scope="session")
def plan_nas(planner: JumpPlanner) -> Plan:
    return planner.plan(PAPER_TARGET, arm_swing=False)


@pytest.fixture(params=["AS", "NAS"])
def plan(request: pytest.FixtureRequest, plan_as: Plan, plan_nas: Plan) -> Plan:
    return plan_as if request.param == "AS" else plan_nas


def states_controls(tr: StanceTrajectory) -> tuple[np.ndarray, np.ndarray]:
    X = np.column_stack(
        [
            tr.com_position_in_world_m,
            tr.com_velocity_in_world_m_s,
            tr.flywheel_angle_rad,
            tr.flywheel_rate_rad_s,
        ]
    )
    U = np.column_stack([tr.rest_length_m, tr.flywheel_torque_nm, tr.cop_in_world_m[:, 0]])
    return X, U


def _check_stance(plan: Plan, tr: StanceTrajectory) -> None:
    """Assert every stance constraint of the transcription at every knot of ``tr``."""
    p, s = plan.params, plan.settings
    k, mg = s.spring_stiffness_n_m, p.weight_n
    X, U = states_controls(tr)
    F = np.array(
        [
            stance_state_derivative(
                list(x), list(u), p.mass_kg, p.flywheel_inertia_kg_m2, k, p.gravity_m_s2
            )
            for x, u in zip(X, U, strict=True)
        ]
    )
    dt = np.diff(tr.time_s)[:, None]
    defects = X[1:] - X[:-1] - 0.5 * dt * (F[1:] + F[:-1])  # trapezoidal collocation
    assert np.abs(defects).max() < TOL

    x_rel = X[:, 0] - U[:, 2]
    leg = leg_geometry(x_rel, X[:, 1])
    assert np.all(leg.length_m >= p.leg_length_crouch_m - TOL)
    assert np.all(leg.length_m <= p.leg_length_extended_m + TOL)
    fs = k * (U[:, 0] - leg.length_m)  # eq. (4)
    assert np.allclose(fs, tr.leg_force_n, atol=1e-9)
    assert np.all(fs / mg >= -TOL) and np.all(fs <= p.leg_force_limit_n + TOL * mg)
    fx, fz = ground_reaction_force_n(leg, fs, U[:, 1])
    assert np.all(fz / mg >= -TOL)
    assert np.all((p.friction * fz - np.abs(fx)) / mg >= -TOL)  # eq. (10)
    tan_b = math.tan(s.leg_angle_limit_rad)
    assert np.all(tan_b * X[:, 1] - np.abs(x_rel) >= -TOL)
    assert np.all(np.abs(X[:, 5]) <= p.flywheel_rate_limit_rad_s + TOL)  # eq. (8)
    thetadd = U[:, 1] / p.flywheel_inertia_kg_m2  # eq. (3)
    assert np.all(np.abs(thetadd) <= p.flywheel_torque_limit_nm / p.flywheel_inertia_kg_m2 + TOL)
    assert np.all(X[:, 4] >= p.flywheel_angle_lower_rad - TOL)
    assert np.all(X[:, 4] <= p.flywheel_angle_upper_rad + TOL)
    mid = tr.feet_midpoint_in_world_m[0]
    margin = s.sole_margin_m
    assert np.all(U[:, 2] - mid >= p.sole_x_min_m + margin - TOL)
    assert np.all(U[:, 2] - mid <= p.sole_x_max_m - margin + TOL)
    if not plan.arm_swing:
        assert np.all(U[:, 1] == 0.0)  # NAS: flywheel locked


@pytest.fixture(scope="session")
def check_stance() -> Callable[[Plan, StanceTrajectory], None]:
    return _check_stance
