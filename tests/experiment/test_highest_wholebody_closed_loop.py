"""Purple's highest whole-body AS jump tracked in MuJoCo reaches 90 % of its planned
height (issue 24, "Closed loop").

The plan is :func:`~armswing.planning.wholebody.highest_tracked_jump`'s two stages with the
AS program's own start only (``armswing jump --height highest`` also tries the NAS
optimum's, minutes more; ``benchmarks/highest_closed_loop.py`` runs every robot, AS and
NAS, that way): the highest apex of the tracked program's limits at d = 0.1 m, then the
least-work jump 1 mm below it. The closed loop is the run ``--planner wholebody`` makes.
"""

from __future__ import annotations

import pytest

from armswing.experiment.config import JumpConfig
from armswing.experiment.run import JumpOutcome, JumpRun
from armswing.fslip.params import fslip_params_from_robot
from armswing.planning.wholebody import (
    HIGHEST_MARGIN_M,
    HIGHEST_SETTINGS,
    WholeBodyJumpPlan,
    tracked_jump_below,
    without_smoothing,
)
from armswing.robot.robot import load_robot
from armswing.wholebody import WholeBodyPlanner

HEIGHT_FRACTION = 0.9  # of the planned apex, the "at least 90 %"
DISTANCE_M = 0.1


@pytest.fixture(scope="module")
def highest() -> tuple[float, JumpOutcome]:
    robot = load_robot("purple")
    top_planner = WholeBodyPlanner(robot, without_smoothing(HIGHEST_SETTINGS))
    top = top_planner.highest_jump(DISTANCE_M, arm_swing=True)
    optimum = tracked_jump_below(WholeBodyPlanner(robot, HIGHEST_SETTINGS), top_planner, top)
    plan = WholeBodyJumpPlan(
        optimum, top_planner.model, fslip_params_from_robot(robot).leg_length_standing_m
    )
    config = JumpConfig(
        planner="wholebody", scenario="AS", highest_jump=True, distance_m=DISTANCE_M
    )
    return float(top.apex_m), JumpRun(config, plan).run()


def test_the_tracked_plan_is_1_mm_below_the_highest_apex(
    highest: tuple[float, JumpOutcome],
) -> None:
    top_apex_m, outcome = highest
    planned = outcome.metadata["plan"]["apex_m"]
    assert planned == pytest.approx(top_apex_m - HIGHEST_MARGIN_M, abs=1e-6)
    assert planned > 2 * 0.15  # far above the paper's jump


def test_the_closed_loop_reaches_90_percent_of_the_planned_height(
    highest: tuple[float, JumpOutcome],
) -> None:
    _, outcome = highest
    result = outcome.metadata["result"]
    assert result["took_off"], result
    planned = outcome.metadata["plan"]["apex_m"]
    assert result["height_m"] >= HEIGHT_FRACTION * planned, (result["height_m"], planned)
