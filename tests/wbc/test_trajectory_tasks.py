"""The whole-body plan's tracking tasks (armswing.wbc.tasks.trajectory) against Pinocchio.

The centroidal angular momentum task's rows are ``kdot_g = A_k qdd + Adot_k v``: ``J v``
must be Pinocchio's centroidal angular momentum, and ``J a + Jdot v`` the finite difference
of it along a trajectory with acceleration ``a``. The joint trajectory task commands
``qddot_d + kp (q_d - q) + kd (qdot_d - qdot)``; in a QP where it is the only task on a
joint, that joint's acceleration is the command.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from random_states import rng_for

from armswing.robot.info import BASE_NQ, BASE_NV
from armswing.robot.robot import Robot, load_robot
from armswing.wbc.config import TaskGains
from armswing.wbc.controllers import PhaseController, References
from armswing.wbc.profiles import ControllerProfile, whole_body_tracking
from armswing.wbc.state import RobotState
from armswing.wbc.tasks.trajectory import CentroidalAngularMomentumTask, JointTrajectoryTask


def _momentum(robot: Robot, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Pinocchio's centroidal angular momentum (3,) about the CoM, world axes."""
    data = robot.model.createData()
    return np.array(pin.computeCentroidalMomentum(robot.model, data, q, v).angular)


def _random(robot: Robot, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q = robot.posture("standing")
    lo, hi = robot.position_lower_rad, robot.position_upper_rad
    q[BASE_NQ:] = lo + (hi - lo) * rng.uniform(0.1, 0.9, robot.nu)
    q = pin.integrate(robot.model, q, np.concatenate((rng.normal(size=6), np.zeros(robot.nu))))
    return q, rng.normal(size=robot.nv), 3.0 * rng.normal(size=robot.nv)


def test_centroidal_momentum_rows_match_pinocchio_and_finite_differences() -> None:
    robot = load_robot()
    rng = rng_for("centroidal_momentum")
    for _ in range(4):
        q, v, a = _random(robot, rng)
        task = CentroidalAngularMomentumTask(TaskGains(weight=1.0, kd=5.0))
        state = RobotState(robot, q, v)
        J, drift, _ = task.rows(state)
        np.testing.assert_allclose(J @ v, _momentum(robot, q, v), rtol=1e-10, atol=1e-10)
        h = 1e-5
        plus = pin.integrate(robot.model, q, h * v + 0.5 * h * h * a)
        minus = pin.integrate(robot.model, q, -h * v + 0.5 * h * h * a)
        fd = (_momentum(robot, plus, v + h * a) - _momentum(robot, minus, v - h * a)) / (2 * h)
        np.testing.assert_allclose(J @ a + drift, fd, rtol=1e-6, atol=2e-5)


def test_centroidal_momentum_command_is_the_rate_plus_damped_error() -> None:
    robot = load_robot()
    q, v, _ = _random(robot, rng_for("centroidal_command"))
    state = RobotState(robot, q, v)
    h_now = _momentum(robot, q, v)
    rate = np.array([-1.5, 2.0, 0.5])
    offset = np.array([0.3, -0.1, 0.2])
    task = CentroidalAngularMomentumTask(TaskGains(weight=1.0, kd=4.0))
    task.set_reference(rate, h_now + offset)
    np.testing.assert_allclose(task.commanded_acceleration(state), rate + 4.0 * offset, atol=1e-9)


def test_joint_trajectory_command_is_feed_forward_plus_pd() -> None:
    robot = load_robot()
    q, v, _ = _random(robot, rng_for("joint_trajectory"))
    state = RobotState(robot, q, v)
    mask = np.zeros(robot.nu, dtype=bool)
    mask[robot.arm_mask] = True
    gains = TaskGains(weight=1.0, kp=100.0, kd=20.0)
    task = JointTrajectoryTask(gains, robot.nv, mask)
    q_d = q[BASE_NQ:] + 0.1
    v_d = v[BASE_NV:] - 0.5
    a_d = np.linspace(-3.0, 3.0, robot.nu)
    task.set_reference(q_d, v_d, a_d)
    J, drift, command = task.rows(state)
    idx = np.flatnonzero(mask)
    assert J.shape == (idx.size, robot.nv)
    np.testing.assert_array_equal(J[:, BASE_NV + idx], np.eye(idx.size))
    np.testing.assert_array_equal(drift, 0.0)
    expected = a_d + 100.0 * (q_d - q[BASE_NQ:]) + 20.0 * (v_d - v[BASE_NV:])
    np.testing.assert_allclose(command, expected[idx], rtol=1e-12, atol=1e-12)


def test_whole_body_tracking_swaps_the_flywheel_and_posture_tasks_and_takes_references() -> None:
    """The push-off tracking a whole-body plan: the angular momentum and joint trajectory
    tasks take the place of the pitch momentum and posture tasks, and the tick's references
    reach them (the plan's momentum, joints and their velocities)."""
    robot = load_robot()
    profile = ControllerProfile.named("armswing")
    jumping = whole_body_tracking(profile.phase("jumping"))
    assert "pitch_momentum" not in jumping.tasks and "posture" not in jumping.tasks
    assert {"com", "angular_momentum", "joint_trajectory"} <= set(jumping.tasks)
    assert whole_body_tracking(profile.phase("flight")).tasks[-1] == "joint_trajectory"
    assert whole_body_tracking(profile.phase("stand")) == profile.phase("stand")
    # the landing keeps the paper's landing controller (CoM, torso level, posture)
    assert whole_body_tracking(profile.phase("landing")) == profile.phase("landing")
    controller = PhaseController(robot, jumping)
    q, v, _ = _random(robot, rng_for("whole_body_tracking"))
    posture = q[BASE_NQ:] + 0.05
    velocity = np.linspace(-1.0, 1.0, robot.nu)
    momentum = np.array([0.1, -2.0, 0.3])
    refs = References(
        posture_rad=posture,
        joint_velocity_rad_s=velocity,
        angular_momentum_nms=momentum,
        angular_momentum_rate_nm=np.array([0.0, 5.0, 0.0]),
    )
    controller.compute(RobotState(robot, q, v), refs)
    assert controller.angular_momentum is not None and controller.joint_trajectory is not None
    np.testing.assert_array_equal(controller.angular_momentum.momentum_nms, momentum)
    state = RobotState(robot, q, v)
    gains = controller.joint_trajectory.gains
    expected = gains.kp * (posture - q[BASE_NQ:]) + gains.kd * (velocity - v[BASE_NV:])
    np.testing.assert_allclose(
        controller.joint_trajectory.commanded_acceleration(state), expected, atol=1e-9
    )
