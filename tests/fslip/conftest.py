"""Fixtures of the F-SLIP tests: Purple's parameters and the paper's AS and NAS plans,
planned once per session (h = 0.15 m, d = 0.1 m)."""

from __future__ import annotations

import pytest

from armswing.fslip import FslipParams, JumpPlanner, JumpTarget, Plan, fslip_params_from_robot
from armswing.robot.robot import Robot

PAPER_TARGET = JumpTarget(height_m=0.15, distance_m=0.10)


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
