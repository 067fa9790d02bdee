"""The end of a push-off: a stance QP daqp proves infeasible is released at once.

No start solves an infeasible problem, so when the feet may be released the controller
does not retry the stance cold; any other failure is still retried without warm start.
"""

from __future__ import annotations

import numpy as np
import pytest

import armswing.wbc.qp as qp_module
from armswing.robot.robot import Robot
from armswing.wbc import NO_FEET, JumpingController, RobotState
from armswing.wbc.controllers import CONTACT_SETS, RELEASED
from armswing.wbc.solvers import SolverResult


@pytest.mark.parametrize("infeasible", [True, False])
def test_an_infeasible_stance_is_released_without_a_cold_retry(
    purple: Robot, infeasible: bool
) -> None:
    controller = JumpingController(purple)
    state = RobotState(purple, purple.posture("standing"), np.zeros(purple.nv))
    real = controller.qp.solve_tick
    calls: list[tuple[tuple[bool, ...], bool]] = []

    def solve_tick(state, tasks, contacts, cold=False):  # type: ignore[no-untyped-def]
        calls.append((tuple(contacts), cold))
        if any(contacts):  # the stance fails: proven infeasible, or another failure
            return SolverResult(None, False, "daqp exitflag", infeasible=infeasible), None
        return real(state, tasks, contacts, cold)

    controller.qp.solve_tick = solve_tick  # type: ignore[method-assign]
    solution = controller.compute(state, contacts=(True, True), release_if_infeasible=True)
    assert solution.status == RELEASED and solution.contacts == NO_FEET
    expected = [((True, True), False)] + ([] if infeasible else [((True, True), True)])
    assert calls == [*expected, (NO_FEET, False)]


def test_a_controller_builds_every_contact_sets_table_before_its_first_tick(
    purple: Robot, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A released tick switches contact sets: its table (about 0.3 ms to build) exists by then."""
    built: list[tuple[bool, ...]] = []
    real_init = qp_module.TaskTable.__init__

    def counting_init(self, robot, tasks, contacts, *constraints):  # type: ignore[no-untyped-def]
        built.append(tuple(contacts))
        real_init(self, robot, tasks, contacts, *constraints)

    monkeypatch.setattr(qp_module.TaskTable, "__init__", counting_init)
    controller = JumpingController(purple)
    assert sorted(built) == sorted(CONTACT_SETS)
    state = RobotState(purple, purple.posture("standing"), np.zeros(purple.nv))
    for contacts in CONTACT_SETS:
        controller.compute(state, contacts=contacts)
    assert len(built) == len(CONTACT_SETS)
    controller.qp.clear_tables()  # after a change of the constraints' numbers
    controller.compute(state, contacts=(True, True))
    assert len(built) == len(CONTACT_SETS) + 1
