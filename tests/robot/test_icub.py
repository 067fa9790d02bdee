"""The fourth biped, iCub (src/armswing/robots/icub/, docs/adding-a-robot.md), jumps.

A robot nobody tuned the controller for: example-robot-data's iCub (28.3 kg, 29 joints),
its config written by following the guide. It passes every ``armswing robot check``, and
its AS and NAS jumps at h = 0.05 m, d = 0.033 m (35 % of its planner's force bound, the
paper's d/h = 2/3; the guide's step 10 says why) reach the height within 10 % and the
distance within 0.02 m, land on both feet and come to rest. MuJoCo and Pinocchio see the
same iCub (tests/robot/test_engine_consistency.py).
"""

from __future__ import annotations

import pytest

from armswing.experiment.run import JumpOutcome
from armswing.robot.check import check_robot_config
from armswing.robot.config import builtin_robots
from armswing.robot.robot import load_robot
from robot_jumps import assert_lands_on_both_feet_and_rests, robot_jump

HEIGHT_M, DISTANCE_M = 0.05, 0.033


def test_is_a_builtin_robot_that_passes_every_check() -> None:
    assert "icub" in builtin_robots()
    assert check_robot_config("icub") == []
    icub = load_robot("icub")
    assert icub.nu == 29 and icub.mass_kg == pytest.approx(28.35, abs=0.01)
    knee = icub.joint_names.index("l_knee")
    assert icub.limits.torque_nm[knee] == 30.0  # the URDF's effort


@pytest.fixture(scope="module", params=["AS", "NAS"])
def jump(request: pytest.FixtureRequest) -> JumpOutcome:
    return robot_jump("icub", request.param, HEIGHT_M, DISTANCE_M)


def test_reaches_its_target(jump: JumpOutcome) -> None:
    result = jump.metadata["result"]
    assert abs(result["height_m"] - HEIGHT_M) <= 0.1 * HEIGHT_M, result
    assert abs(result["distance_m"] - DISTANCE_M) <= 0.02, result


def test_lands_on_both_feet_and_rests(jump: JumpOutcome) -> None:
    assert_lands_on_both_feet_and_rests(jump)
