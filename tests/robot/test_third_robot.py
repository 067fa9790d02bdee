"""The third biped, Romeo (src/armswing/robots/romeo/, docs/adding-a-robot.md).

A robot description taken from a package (example-robot-data's Romeo, 31 joints) loads as
a built-in robot, passes every ``armswing robot check``, and MuJoCo and Pinocchio see the
same robot (mass matrix, bias forces, CoM at seeded random states, as
tests/robot/test_engine_consistency.py does for Purple and minibiped).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from armswing.robot.check import check_robot_config
from armswing.robot.config import ROBOTS_DIR, builtin_robots, load_robot_config
from armswing.robot.mujoco_model import build_mujoco_model, mujoco_state_from_pin, velocity_map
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


def test_mujoco_and_pinocchio_agree(romeo: Robot) -> None:
    model, imap = build_mujoco_model(romeo, floor=False)
    data_mj = mujoco.MjData(model)
    data_pin = romeo.model.createData()
    rng = np.random.default_rng(7)
    M_mj = np.zeros((model.nv, model.nv))
    for _ in range(4):
        q = pin.neutral(romeo.model)
        q[:3] = rng.uniform(-1.0, 1.0, 3)
        quat = rng.normal(size=4)
        q[3:7] = quat / np.linalg.norm(quat)
        q[7:] = rng.uniform(romeo.position_lower_rad, romeo.position_upper_rad)
        v = rng.normal(scale=1.5, size=romeo.nv)
        data_mj.qpos[:], data_mj.qvel[:] = mujoco_state_from_pin(imap, q, v, model.nq, model.nv)
        mujoco.mj_forward(model, data_mj)
        mujoco.mj_fullM(model, data_mj, M_mj)
        T = velocity_map(imap, q, model.nv)
        M_pin = pin.crba(romeo.model, data_pin, q)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
        h_pin = pin.nonLinearEffects(romeo.model, data_pin, q, v)
        c = np.zeros(romeo.nv)
        c[0:3] = -np.cross(v[3:6], v[0:3])
        expected_M = T.T @ M_pin @ T
        expected_h = T.T @ (h_pin + M_pin @ c)
        assert np.linalg.norm(M_mj - expected_M) <= REL_TOL * np.linalg.norm(expected_M)
        assert np.linalg.norm(data_mj.qfrc_bias - expected_h) <= REL_TOL * np.linalg.norm(
            expected_h
        )
        com = pin.centerOfMass(romeo.model, data_pin, q)
        np.testing.assert_allclose(data_mj.subtree_com[0], com, atol=1e-10)
