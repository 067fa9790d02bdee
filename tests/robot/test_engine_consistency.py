"""MuJoCo and Pinocchio see the same robot (issue: one source of truth).

At seeded random states (rotated and translated base, random joint positions and
velocities) the mass matrix, the bias forces (gravity + Coriolis), the CoM and the
foot-frame Jacobians of both engines agree to 1e-8 relative, after the mapping of
``armswing.robot.mujoco_model`` (``v_pin = T v_mj``, ``f_mj = T^T f_pin``).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from armswing.robot.mujoco_model import (
    CORNER_SPHERE_RADIUS_M,
    build_mujoco_model,
    mujoco_state_from_pin,
    pin_state_from_mujoco,
    velocity_map,
)
from armswing.robot.robot import Robot, load_robot

N_STATES = 24
REL_TOL = 1e-8


def rel_err(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-12))


def random_state(robot: Robot, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    q = pin.randomConfiguration(robot.model, -np.ones(robot.nq), np.ones(robot.nq))
    q[:3] = rng.uniform(-1.0, 1.0, 3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    lo, hi = robot.position_lower_rad, robot.position_upper_rad
    q[7:] = rng.uniform(lo, hi)
    v = rng.normal(scale=1.5, size=robot.nv)
    return q, v


@pytest.fixture(params=["purple", "minibiped", "romeo", "icub", "purple-arms-x3"])
def engines(request: pytest.FixtureRequest, purple: Robot, minibiped: Robot):
    # purple-arms-x3: the arm mass factor changes both engines' models alike.
    if request.param == "purple-arms-x3":
        robot = load_robot(None, arm_mass_scale=3.0)
    elif request.param in ("romeo", "icub"):
        robot = load_robot(request.param)
    else:
        robot = {"purple": purple, "minibiped": minibiped}[request.param]
    model, imap = build_mujoco_model(robot, floor=False)
    return robot, model, imap


def test_state_maps_round_trip(engines) -> None:
    robot, model, imap = engines
    rng = np.random.default_rng(0)
    for _ in range(5):
        q, v = random_state(robot, rng)
        qpos, qvel = mujoco_state_from_pin(imap, q, v, model.nq, model.nv)
        q2, v2 = pin_state_from_mujoco(imap, qpos, qvel)
        np.testing.assert_allclose(q2, q, atol=1e-15)
        np.testing.assert_allclose(v2, v, atol=1e-14)


def test_velocity_map_matches_finite_difference(engines) -> None:
    """``v_pin = T v_mj`` is the same motion: integrate both for a small dt and compare."""
    robot, model, imap = engines
    rng = np.random.default_rng(1)
    data = mujoco.MjData(model)
    dt = 1e-7
    for _ in range(5):
        q, v = random_state(robot, rng)
        qpos, qvel = mujoco_state_from_pin(imap, q, v, model.nq, model.nv)
        qpos_next = qpos.copy()
        mujoco.mj_integratePos(model, qpos_next, qvel, dt)
        q_next, _ = pin_state_from_mujoco(imap, qpos_next, qvel)
        v_fd = pin.difference(robot.model, q, q_next) / dt
        np.testing.assert_allclose(v_fd, velocity_map(imap, q, model.nv) @ qvel, atol=1e-6)
    del data


def test_dynamics_agree(engines) -> None:
    robot, model, imap = engines
    rng = np.random.default_rng(2)
    data_mj = mujoco.MjData(model)
    data_pin = robot.model.createData()
    M_mj = np.zeros((model.nv, model.nv))
    worst = {"M": 0.0, "h": 0.0, "com": 0.0, "J": 0.0}
    for _ in range(N_STATES):
        q, v = random_state(robot, rng)
        qpos, qvel = mujoco_state_from_pin(imap, q, v, model.nq, model.nv)
        data_mj.qpos[:] = qpos
        data_mj.qvel[:] = qvel
        mujoco.mj_forward(model, data_mj)
        mujoco.mj_fullM(model, data_mj, M_mj)

        T = velocity_map(imap, q, model.nv)
        M_pin = pin.crba(robot.model, data_pin, q)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
        h_pin = pin.nonLinearEffects(robot.model, data_pin, q, v)
        omega, v_lin = v[3:6], v[0:3]
        c = np.zeros(robot.nv)
        c[0:3] = -np.cross(omega, v_lin)  # dT/dt v_mj
        worst["M"] = max(worst["M"], rel_err(M_mj, T.T @ M_pin @ T))
        worst["h"] = max(worst["h"], rel_err(data_mj.qfrc_bias, T.T @ (h_pin + M_pin @ c)))

        com_pin = pin.centerOfMass(robot.model, data_pin, q)
        worst["com"] = max(worst["com"], rel_err(data_mj.subtree_com[0], com_pin))

        pin.computeJointJacobians(robot.model, data_pin, q)
        pin.framesForwardKinematics(robot.model, data_pin, q)
        for fid, body in zip(robot.foot_frame_ids, imap.foot_body_ids, strict=True):
            J_pin = pin.getFrameJacobian(robot.model, data_pin, fid, pin.LOCAL_WORLD_ALIGNED)
            point = data_pin.oMf[fid].translation
            jacp = np.zeros((3, model.nv))
            jacr = np.zeros((3, model.nv))
            mujoco.mj_jac(model, data_mj, jacp, jacr, point, body)
            worst["J"] = max(worst["J"], rel_err(np.vstack([jacp, jacr]), J_pin @ T))
    assert max(worst.values()) < REL_TOL, worst


def test_contact_spheres_sit_at_the_config_corners(engines) -> None:
    """Each MuJoCo contact sphere is at its sole corner as Pinocchio places it."""
    robot, model, imap = engines
    rng = np.random.default_rng(3)
    data_mj = mujoco.MjData(model)
    data_pin = robot.model.createData()
    for _ in range(5):
        q, v = random_state(robot, rng)
        data_mj.qpos[:], _ = mujoco_state_from_pin(imap, q, v, model.nq, model.nv)
        mujoco.mj_kinematics(model, data_mj)
        pin.framesForwardKinematics(robot.model, data_pin, q)
        for foot, fid in enumerate(robot.foot_frame_ids):
            for c, corner in enumerate(robot.config.corners_in_foot_m):
                centre = corner + np.array([0.0, 0.0, CORNER_SPHERE_RADIUS_M])
                expected = data_pin.oMf[fid].act(centre)
                got = data_mj.geom_xpos[imap.corner_geom_ids[foot, c]]
                np.testing.assert_allclose(got, expected, atol=1e-12)
