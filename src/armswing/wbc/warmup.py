"""Compile the controller's kernels ahead of the first run: ``python -m armswing.wbc.warmup``.

The compiled tick (:mod:`armswing.wbc.kernels`, numba with an on-disk cache) is compiled on
its first call, about 20 s in a fresh environment. ``make setup`` runs this once, so that a
jump or the test suite starts from the cache. One tick of every controller on Purple, in
every contact set, meets every kernel and every type it is called with.
"""

from __future__ import annotations

import time

import numpy as np

from armswing.robot.robot import Robot, load_robot
from armswing.wbc.controllers import (
    FlightController,
    JumpingController,
    LandingController,
    StandingController,
)
from armswing.wbc.state import RobotState


def warm_up(robot: Robot | None = None) -> float:
    """Run one tick of each controller in each contact set; returns the seconds it took."""
    start = time.perf_counter()
    robot = robot or load_robot()
    state = RobotState(robot, robot.posture("standing"), np.zeros(robot.nv))
    for controller in (
        StandingController(robot),
        JumpingController(robot),
        FlightController(robot),
        LandingController(robot, arm_swing=False),
    ):
        for contacts in ((True, True), (True, False), (False, False)):
            controller.compute(state, contacts=contacts)
            controller.qp.build(state, controller.tasks, contacts)
            controller.qp.solve(controller.qp.build(state, controller.tasks, contacts))
    return time.perf_counter() - start


if __name__ == "__main__":
    print(f"armswing: controller kernels compiled and cached in {warm_up():.1f} s")
