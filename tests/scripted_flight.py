"""A flight scripted on the mock backend: the feet leave the ground at the planned take-off
and touch it again ``flight_s`` later (shared by the phase-machine, mock-jump and status
tests)."""

from __future__ import annotations

from collections.abc import Callable

from armswing.experiment.config import JumpConfig
from armswing.experiment.run import JumpRun
from armswing.planning import JumpPlan
from armswing.robot.robot import Robot
from armswing.sim.mock_backend import MockBackend

Contacts = Callable[[float], tuple[bool, bool]]


def scripted_flight(
    config: JumpConfig,
    robot: Robot,
    run_class: type[JumpRun] = JumpRun,
    flight_s: float = 0.2,
    takes_off: bool = True,
) -> tuple[JumpPlan, float, float, Contacts]:
    """The plan of ``config`` (from a probe run on the mock backend), the scripted take-off
    and touch-down times [s], and the feet's contacts over time (both feet down outside
    the flight; never airborne when ``takes_off`` is False)."""
    t_jump = config.stand_s + config.crouch_s + config.settle_s
    plan = run_class(config, backend=MockBackend(robot)).plan
    takeoff = t_jump + plan.takeoff_s
    touchdown = takeoff + flight_s

    def contacts(time_s: float) -> tuple[bool, bool]:
        airborne = takes_off and takeoff - 1e-9 <= time_s < touchdown - 1e-9
        return (not airborne, not airborne)

    return plan, takeoff, touchdown, contacts
