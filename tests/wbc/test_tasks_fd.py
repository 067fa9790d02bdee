"""Every task's Jacobian and drift term against finite differences (via pinocchio.integrate)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin
import pytest
from random_states import rng_for

from armswing.robot.robot import Robot, load_robot
from armswing.wbc.config import TaskGains
from armswing.wbc.state import RobotState
from armswing.wbc.tasks import (
    CentroidalPitchMomentumTask,
    ComTask,
    FootLevelTask,
    FootTask,
    JointTask,
    PostureTask,
    Task,
    TorsoLevelTask,
)

EPS = 1e-6
N_STATES = 4


@pytest.fixture(scope="module")
def robot() -> Robot:
    return load_robot()


def _all_tasks(robot: Robot) -> dict[str, Callable[[], Task]]:
    g = TaskGains(weight=1.0, kp=10.0, kd=2.0)
    left, right = robot.foot_frame_ids
    return {
        "com": lambda: ComTask(g),
        "pitch_momentum": lambda: CentroidalPitchMomentumTask(g),
        "foot_left_from_com": lambda: FootTask(g, left, relative_to_com=True),
        "foot_right_in_world": lambda: FootTask(g, right, relative_to_com=False),
        "foot_level_left": lambda: FootLevelTask(g, left),
        "torso_level": lambda: TorsoLevelTask(g, robot.torso_frame_id),
        "posture": lambda: PostureTask(g, robot.nv),
        "arm_joints": lambda: JointTask(g, robot.nv, robot.arm_mask),
    }


TASK_NAMES = list(_all_tasks(load_robot()))


def _random_state(
    robot: Robot, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q = robot.posture("standing")
    lo, hi = robot.position_lower_rad, robot.position_upper_rad
    q[7:] = lo + (hi - lo) * rng.uniform(0.1, 0.9, robot.nu)
    q = pin.integrate(robot.model, q, np.concatenate((rng.normal(size=6), np.zeros(robot.nu))))
    v = rng.normal(size=robot.nv)
    a = rng.normal(size=robot.nv) * 3.0
    return q, v, a


def _velocity_reference(task: Task, robot: Robot, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The task velocity computed independently of J: finite difference of the task value."""
    if task.kind == "rate":
        data = robot.model.createData()
        return np.array([pin.computeCentroidalMomentum(robot.model, data, q, v).angular[1]])
    q_plus = pin.integrate(robot.model, q, EPS * v)
    q_minus = pin.integrate(robot.model, q, -EPS * v)
    y_plus = task.value(RobotState(robot, q_plus, v))
    y_minus = task.value(RobotState(robot, q_minus, v))
    assert y_plus is not None and y_minus is not None
    if task.kind == "rotation":
        return np.asarray(pin.log3(y_plus @ y_minus.T)) / (2 * EPS)
    return (y_plus - y_minus) / (2 * EPS)


@pytest.mark.parametrize("name", TASK_NAMES)
def test_task_jacobian_and_drift_match_finite_differences(robot: Robot, name: str) -> None:
    rng = rng_for(name)
    make = _all_tasks(robot)[name]
    for _ in range(N_STATES):
        q, v, a = _random_state(robot, rng)
        task = make()
        state = RobotState(robot, q, v)
        J = task.jacobian(state)
        assert J.shape == (task.dim, robot.nv)
        # Jacobian: J v equals the rate of change of the task quantity along v.
        np.testing.assert_allclose(J @ v, _velocity_reference(task, robot, q, v), atol=1e-6)
        # Drift: d/dt (J(q) v) along q(t) = q + (v t + a t^2 / 2), v(t) = v + a t is J a + Jdot v.
        h = 1e-5
        s_plus = RobotState(
            robot, pin.integrate(robot.model, q, h * v + 0.5 * h * h * a), v + h * a
        )
        s_minus = RobotState(
            robot, pin.integrate(robot.model, q, -h * v + 0.5 * h * h * a), v - h * a
        )
        fd = (make().velocity(s_plus) - make().velocity(s_minus)) / (2 * h)
        np.testing.assert_allclose(J @ a + task.drift(state), fd, atol=2e-5, rtol=1e-6)


def test_commanded_acceleration_is_zero_at_reference(robot: Robot) -> None:
    """At the reference with zero rates the PD laws (19), (26), (29), (34) command nothing."""
    q = robot.posture("standing")
    state = RobotState(robot, q, np.zeros(robot.nv))
    com = ComTask(TaskGains(kp=10.0, kd=3.0))
    com.set_reference(state.com_position_in_world_m)
    np.testing.assert_allclose(com.commanded_acceleration(state), 0.0, atol=1e-12)
    com.set_reference(state.com_position_in_world_m + np.array([0.0, 0.0, 0.01]))
    np.testing.assert_allclose(com.commanded_acceleration(state), [0.0, 0.0, 0.1], atol=1e-12)
    torso = TorsoLevelTask(TaskGains(kp=10.0, kd=3.0), robot.torso_frame_id)
    np.testing.assert_allclose(torso.commanded_acceleration(state), 0.0, atol=1e-9)
