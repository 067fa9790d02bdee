"""Purple as built: the paper's 22 DoF, human-like mass split, and one source of truth."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pinocchio as pin

from armswing.fslip.params import (
    arms_pitch_inertia_about_com_kg_m2,
    flywheel_inertia_kg_m2,
    fslip_quantities,
    leg_angle_rad,
    leg_length_m,
)
from armswing.robot.config import DEFAULT_ROBOT
from armswing.robot.robot import Robot
from armswing.robots.purple.generate import box_inertia, urdf_text


def test_committed_urdf_is_what_the_generator_writes() -> None:
    assert (DEFAULT_ROBOT.parent / "purple.urdf").read_text() == urdf_text()


def test_degrees_of_freedom_and_mass(purple: Robot) -> None:
    assert (purple.nv, purple.nu) == (22, 16)
    assert 30.0 <= purple.mass_kg <= 45.0
    share = fslip_quantities(purple).arm_mass_kg / purple.mass_kg
    assert 0.08 <= share <= 0.12  # Winter (2009): both arms ~10 % of body mass


def test_box_inertia_closed_form() -> None:
    ixx, iyy, izz = box_inertia(12.0, (1.0, 2.0, 3.0))
    assert (ixx, iyy, izz) == (13.0, 10.0, 5.0)


def test_arm_inertia_about_com_by_parallel_axis(purple: Robot) -> None:
    """Recompute the arms' pitch inertia from link inertias expressed at the whole-body CoM."""
    q = purple.posture("standing")
    data = purple.model.createData()
    pin.forwardKinematics(purple.model, data, q)
    com = pin.centerOfMass(purple.model, data, q)
    total = 0.0
    for name in purple.config.arm_joints:
        jid = purple.model.getJointId(name)
        # Spatial inertia in world, then shifted to the CoM: its rotational part about the CoM.
        inertia_world = data.oMi[jid].act(purple.model.inertias[jid])
        at_com = pin.SE3(np.eye(3), com).actInv(inertia_world)
        total += at_com.matrix()[4, 4]
    assert abs(arms_pitch_inertia_about_com_kg_m2(purple, q) - total) < 1e-12


def test_flywheel_inertia_is_momentum_per_swing_rate(purple: Robot) -> None:
    """Finite motion: spin the swing joints at 1 rad/s, the centroidal pitch momentum is I."""
    q = purple.posture("standing")
    v = np.zeros(purple.nv)
    v[6:][purple.swing_mask] = 1.0
    data = purple.model.createData()
    h = pin.computeCentroidalMomentum(purple.model, data, q, v)
    assert abs(abs(h.angular[1]) - flywheel_inertia_kg_m2(purple, q)) < 1e-12
    # The flywheel spins about the pitch axis only: no roll or yaw momentum.
    assert np.allclose(h.angular[[0, 2]], 0.0, atol=1e-12)


def test_leg_geometry(purple: Robot) -> None:
    crouch, standing = purple.posture("crouch"), purple.posture("standing")
    assert leg_length_m(purple, crouch) < leg_length_m(purple, standing)
    # Feet flat and centred: the CoM is nearly above the foot midpoint.
    assert abs(leg_angle_rad(purple, standing)) < 0.05


def test_robot_info_command() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "armswing.cli", "robot", "info"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    assert "22 DoF (6 + 16)" in out
    assert "total mass: 39.400 kg" in out
    assert "arm mass:" in out and "% of total" in out
    assert "leg length r, standing" in out and "leg length r, crouch" in out
    assert "arms' pitch inertia about the CoM, standing" in out
    for name in ("knee", "shoulder_pitch"):
        assert any(name in line and "rad" not in line for line in out.splitlines())


def test_swing_acceleration_limit_from_joint_space_dynamics(purple: Robot) -> None:
    """Peak torque at one swing joint, all else held: qdd = tau / M_jj (armature included)."""
    from armswing.fslip.params import swing_acceleration_limit_rad_s2

    q = purple.posture("standing")
    data = purple.model.createData()
    M = pin.crba(purple.model, data, q)
    expected = min(
        purple.limits.torque_nm[i] / (M[6 + i, 6 + i]) for i in np.flatnonzero(purple.swing_mask)
    )
    assert swing_acceleration_limit_rad_s2(purple, q) == expected
    # The shoulder of Purple: 30 N m over about 0.14 kg m^2 of arm about the shoulder.
    assert 150.0 < expected < 300.0
