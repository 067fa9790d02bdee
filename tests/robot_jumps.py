"""One jump of a built-in robot other than Purple, and the landing checks the robot tests share."""

from __future__ import annotations

from armswing.experiment.config import JumpConfig
from armswing.experiment.run import JumpOutcome, JumpRun


def robot_jump(robot: str, scenario: str, height_m: float, distance_m: float) -> JumpOutcome:
    """The jump of ``robot`` (a built-in robot's name) at a target, AS or NAS."""
    config = JumpConfig(scenario=scenario, robot=robot, height_m=height_m, distance_m=distance_m)
    return JumpRun(config).run()


def assert_lands_on_both_feet_and_rests(jump: JumpOutcome) -> None:
    """Took off, did not fall, came to rest; both feet down over 90 % of the landing and at
    the end."""
    result = jump.metadata["result"]
    assert result["took_off"] and result["end"] == "rest" and not result["fell"], result
    landing = jump.log.column("phase") == "landing"
    both = jump.log.column("contact_left") & jump.log.column("contact_right")
    assert both[landing].mean() > 0.9 and both[-1]
