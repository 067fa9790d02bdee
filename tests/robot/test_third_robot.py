"""The third biped, Romeo (src/armswing/robots/romeo/, docs/adding-a-robot.md).

A robot description taken from a package (example-robot-data's Romeo, 31 joints) loads as
a built-in robot, passes every ``armswing robot check``, and MuJoCo and Pinocchio see the
same robot (tests/robot/test_engine_consistency.py checks it with the other robots:
mass matrix, bias forces, CoM and foot Jacobians at seeded random states).
"""

from __future__ import annotations

import pytest

from armswing.robot.check import check_robot_config
from armswing.robot.config import ROBOTS_DIR, builtin_robots, load_robot_config
from armswing.robot.robot import Robot, load_robot

REL_TOL = 1e-8


@pytest.fixture(scope="module")
def romeo() -> Robot:
    return load_robot("romeo")


def test_config_loads_as_a_builtin_robot() -> None:
    assert "romeo" in builtin_robots()
    config = load_robot_config("romeo")
    assert config.name == "romeo"
    assert config.model_path == ROBOTS_DIR / "romeo" / "romeo.urdf"
    assert config.foot_frames == ("l_sole_center", "r_sole_center")
    assert config.swing_joints == ("LShoulderPitch", "RShoulderPitch")


def test_robot_is_romeo(romeo: Robot) -> None:
    assert romeo.nu == 31
    assert romeo.mass_kg == pytest.approx(40.529, abs=1e-3)
    assert int(romeo.arm_mask.sum()) == 14
    # The actuator limits are the URDF's own (<limit effort velocity>).
    knee = romeo.joint_names.index("LKneePitch")
    assert (romeo.limits.torque_nm[knee], romeo.limits.speed_rad_s[knee]) == (38.17, 6.0)


def test_passes_every_robot_check() -> None:
    assert check_robot_config("romeo") == []
