"""Purple's and the minibiped's highest whole-body AS jumps tracked in MuJoCo reach 90 % of
their planned height (issue 24, "Closed loop"); the minibiped's reached 9 % before the
program of the highest jump pressed the soles and bounded the controls' changes
(:data:`~armswing.planning.wholebody.HIGHEST_SETTINGS`).

The plan is :func:`~armswing.planning.wholebody.highest_tracked_jump`'s two stages with the
AS program's own start only (``armswing jump --height highest`` also tries the NAS
optimum's, minutes more; ``benchmarks/highest_closed_loop.py`` runs every robot, AS and
NAS, that way): the highest apex of the tracked program's limits at the robot's nominal
distance, then the
least-work jump 1 mm below it. The closed loop is the run ``--planner wholebody`` makes.
"""

from __future__ import annotations

import pytest

from armswing.experiment.config import JumpConfig
from armswing.experiment.margins import NOMINAL_TARGETS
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


@pytest.fixture(scope="module", params=["purple", "minibiped"])
def highest(request: pytest.FixtureRequest) -> tuple[float, float, JumpOutcome]:
    name = request.param
    robot = load_robot(name)
    nominal_height_m, distance_m = NOMINAL_TARGETS[name]
    top_planner = WholeBodyPlanner(robot, without_smoothing(HIGHEST_SETTINGS))
    top = top_planner.highest_jump(distance_m, arm_swing=True)
    optimum = tracked_jump_below(WholeBodyPlanner(robot, HIGHEST_SETTINGS), top_planner, top)
    plan = WholeBodyJumpPlan(
        optimum, top_planner.model, fslip_params_from_robot(robot).leg_length_standing_m
    )
    config = JumpConfig(
        robot=name, planner="wholebody", scenario="AS", highest_jump=True, distance_m=distance_m
    )
    return float(top.apex_m), nominal_height_m, JumpRun(config, plan).run()


def test_the_tracked_plan_is_1_mm_below_the_highest_apex(
    highest: tuple[float, float, JumpOutcome],
) -> None:
    top_apex_m, nominal_height_m, outcome = highest
    planned = outcome.metadata["plan"]["apex_m"]
    assert planned == pytest.approx(top_apex_m - HIGHEST_MARGIN_M, abs=1e-6)
    assert planned > 2 * nominal_height_m  # far above the robot's nominal jump


def test_the_closed_loop_reaches_90_percent_of_the_planned_height(
    highest: tuple[float, float, JumpOutcome],
) -> None:
    _, _, outcome = highest
    result = outcome.metadata["result"]
    assert result["took_off"], result
    planned = outcome.metadata["plan"]["apex_m"]
    assert result["height_m"] >= HEIGHT_FRACTION * planned, (result["height_m"], planned)
