"""Compile the controller's kernels ahead of the first run: ``python -m armswing.wbc.warmup``.

The compiled tick (the tasks' kernels and :mod:`armswing.wbc.solvers.reduced_qp`, numba
with an on-disk cache) is compiled on
its first call, about 20 s in a fresh environment. ``make setup`` runs this once, so that a
jump or the test suite starts from the cache. One tick of every controller on Purple, in
every contact set, meets every kernel and every type it is called with.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from armswing.robot.actuator import ActuatorModel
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
    ActuatorModel(robot.limits).apply(np.zeros(robot.nu), np.ones(robot.nu))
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


COMPILE_NOTICE_S = 3.0  # a warm-up longer than this compiled something: say so


def kernels_cached() -> bool:
    """Whether the compiled tick's on-disk cache exists (it may still be stale)."""
    from armswing.wbc.solvers import reduced_qp

    cache = Path(reduced_qp.__file__).parent / "__pycache__"
    return any(cache.glob("reduced_qp.tick_core-*.nbi"))


def ensure_compiled(say: Callable[[str], None] | None = None) -> float:
    """Compile (or load) the controller's kernels now, telling ``say`` when that takes long.

    Returns:
        The seconds it took.
    """
    if say is not None and not kernels_cached():
        say("armswing: compiling the controller's kernels (once, about 25 s) ...")
    seconds = warm_up()
    if say is not None and seconds > COMPILE_NOTICE_S:
        say(f"armswing: compiled the controller's kernels in {seconds:.1f} s (cached from now on)")
    return seconds


if __name__ == "__main__":
    print(f"armswing: controller kernels compiled and cached in {warm_up():.1f} s")
