"""The highest jump as a run's target (``--height highest``, ``jump.highest_jump``).

The config and the command line: the choice is recorded, refused for a series and for a
value that is not true or false, and a number given to ``--height`` turns it off. The
F-SLIP planner's highest jump is the bisection's last feasible plan: a jump 2 mm higher
does not plan (the bisection's tolerance is 1 mm).
"""

from __future__ import annotations

import pytest

from armswing.cli import build_parser
from armswing.cli.jump import config_from_args
from armswing.errors import ConfigError, InfeasibleJumpError
from armswing.experiment.config import JumpConfig, jump_config_from_table
from armswing.fslip.params import fslip_params_from_robot
from armswing.fslip.planner import JumpPlanner, JumpTarget
from armswing.planning import PlanTarget, planner_named
from armswing.robot.robot import load_robot


def _config(argv: list[str]) -> JumpConfig:
    return config_from_args(build_parser().parse_args(["jump", *argv, "--out", "x"]))


def test_height_highest_sets_the_highest_jump() -> None:
    config = _config(["--height", "highest", "--planner", "wholebody"])
    assert config.highest_jump is True
    assert config.planner == "wholebody"
    assert _config([]).highest_jump is False


def test_a_number_after_a_highest_config_turns_it_off(tmp_path) -> None:  # type: ignore[no-untyped-def]
    toml = tmp_path / "jump.toml"
    toml.write_text("[jump]\nhighest_jump = true\n")
    assert _config(["--config", str(toml)]).highest_jump is True
    config = _config(["--config", str(toml), "--height", "0.2"])
    assert config.highest_jump is False
    assert config.height_m == 0.2


def test_a_series_to_its_highest_is_refused() -> None:
    with pytest.raises(ConfigError, match=r"highest_jump .* single jump"):
        JumpConfig(highest_jump=True, jump_count=2)


def test_highest_jump_must_be_true_or_false() -> None:
    with pytest.raises(ConfigError, match=r"'jump\.highest_jump' must be true or false"):
        jump_config_from_table({"highest_jump": "yes"})


def test_the_fslip_highest_jump_is_the_edge_of_the_feasible_set() -> None:
    robot = load_robot("purple")
    target = PlanTarget(robot, 0.15, 0.1, arm_swing=True, highest=True)
    plan = planner_named("fslip").plan(target)
    planner = JumpPlanner(fslip_params_from_robot(robot))
    assert plan.height_m > 0.15  # the paper's jump is well inside Purple's limits
    assert plan.distance_m == pytest.approx(0.1)
    with pytest.raises(InfeasibleJumpError):
        planner.plan(JumpTarget(plan.height_m + 2e-3, 0.1), arm_swing=True)


def test_the_report_states_a_highest_jumps_target_as_its_plan() -> None:
    from armswing.evaluation.report import target_height_text

    fixed = {"config": {"height_m": 0.15, "highest_jump": False}, "plan": {"apex_m": 0.2}}
    assert target_height_text(fixed) == "0.15 m"
    highest = {"config": {"height_m": 0.15, "highest_jump": True}, "plan": {"apex_m": 0.9819}}
    assert target_height_text(highest) == "the planner's highest (0.9819 m planned)"
    fslip = {"config": {"highest_jump": True}, "plan": {"height_m": 0.3244}}
    assert target_height_text(fslip) == "the planner's highest (0.3244 m planned)"
