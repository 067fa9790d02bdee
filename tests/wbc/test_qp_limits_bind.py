"""States where each limit of the WBC's QP binds, checked against the robot config itself.

A limit that never binds in a test cannot catch a wrong coefficient: here the QP is pushed
until friction (eq. 10) and a torque limit are active, and the bound is met with equality
by the solution, with the expected value built from the robot config (never from the
constraint objects under test).
"""

from __future__ import annotations

import numpy as np

from armswing.robot.robot import Robot
from armswing.wbc import (
    PhaseController,
    PhaseWbc,
    PointReference,
    References,
    RobotState,
    StandingController,
    WbcConfig,
)


def _standing_state(robot: Robot) -> RobotState:
    return RobotState(robot, robot.posture("standing"), np.zeros(robot.nv))


def test_friction_binds_at_the_configured_coefficient(purple: Robot) -> None:
    """A CoM pushed at (10, 10) m/s^2 needs more than mu m g: friction binds at every corner."""
    only_com = PhaseWbc("stand", ("com",), WbcConfig())
    controller = PhaseController(purple, only_com, check_residuals=True)
    state = _standing_state(purple)
    com = state.com_position_in_world_m
    solution = controller.compute(
        state, References(com=PointReference(com, acceleration_m_s2=np.array([10.0, 10.0, 0.0])))
    )
    assert solution.ok
    f = solution.forces_in_world_n
    loaded = f[:, 2] > 1.0
    ratio = (np.abs(f[loaded, 0]) + np.abs(f[loaded, 1])) / f[loaded, 2]
    mu = purple.config.friction  # 0.8 in purple.toml
    assert loaded.sum() == 8 and np.all(np.abs(ratio - mu) < 1e-6)
    # and the force MuJoCo's elliptic cone sees is inside it: |f_xy| <= mu f_z
    assert np.all(np.hypot(f[loaded, 0], f[loaded, 1]) <= mu * f[loaded, 2] + 1e-6)
    assert solution.residuals is not None and max(solution.residuals.values()) < 1e-6


def test_a_torque_limit_binds_at_the_configured_peak_torque(purple: Robot) -> None:
    """At rest the bound is the peak torque of the robot config; a hard squat reaches it."""
    controller = StandingController(purple, check_residuals=True)
    state = _standing_state(purple)
    com = state.com_position_in_world_m
    solution = controller.compute(
        state, References(com=PointReference(com, acceleration_m_s2=np.array([0.0, 0.0, 60.0])))
    )
    assert solution.ok
    peak = np.array([purple.limits.torque_nm[i] for i in range(purple.nu)])  # from the config
    usage = np.abs(solution.torques_nm) / peak
    assert abs(usage.max() - 1.0) < 1e-6
    assert solution.residuals is not None and max(solution.residuals.values()) < 1e-6
