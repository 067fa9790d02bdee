"""A whole-body plan tracked in closed loop lands (issue 24, "Closed loop").

Purple's AS jump at the default target (0.15 m high, 0.1 m long) with ``--planner
wholebody``: the controller takes off, reaches the planned apex height, lands within the
landing tolerance of the target distance and comes to rest, without a fall; run.json
records the plan it tracked (the whole-body optimum, its knots).
"""

from __future__ import annotations

import pytest

from armswing.experiment.config import JumpConfig
from armswing.experiment.run import JumpOutcome
from armswing.experiment.runner import run_jump

HEIGHT_FRACTION = 0.9  # of the planned apex, the "at least 90 %"


@pytest.fixture(scope="module")
def outcome() -> JumpOutcome:
    return run_jump(JumpConfig(planner="wholebody", scenario="AS"))


def test_the_tracked_plan_is_the_whole_body_optimum(outcome: JumpOutcome) -> None:
    plan = outcome.metadata["plan"]
    assert plan["planner"] == "wholebody"
    assert plan["arm_swing"] is True
    assert len(plan["time_s"]) == len(plan["q"]) > 10


def test_the_jump_lands_on_target_and_comes_to_rest(outcome: JumpOutcome) -> None:
    result = outcome.metadata["result"]
    assert result["took_off"] and not result["fell"], result
    assert result["end"] == "rest", result
    assert result["landing_error_m"] <= result["landing_tolerance_m"], result
    planned = outcome.metadata["plan"]["apex_m"]
    assert result["height_m"] >= HEIGHT_FRACTION * planned, (result["height_m"], planned)
