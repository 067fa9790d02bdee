"""The highest jump a planner plans for a robot at a distance, AS or NAS.

``fslip``: the F-SLIP planner's bisection on the height (its eqs. 6-16 and limits,
:meth:`armswing.fslip.planner.JumpPlanner.max_height_m`, to 1 mm). ``wholebody``: the
whole-body optimiser's objective (a), the highest apex
(:meth:`armswing.wholebody.planner.WholeBodyPlanner.highest_jump`), a local optimum of a
non-convex program, for AS the better of its own start and the NAS optimum's. Both give the CoM apex above standing [m]; the sweep's ``reach``
option records it beside each closed-loop jump.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from armswing.errors import ConfigError
from armswing.robot.robot import Robot


def _fslip(robot: Robot, distance_m: float, arm_swing: bool) -> float:
    from armswing.fslip.params import fslip_params_from_robot
    from armswing.fslip.planner import JumpPlanner

    return JumpPlanner(fslip_params_from_robot(robot)).max_height_m(distance_m, arm_swing)


def _wholebody(robot: Robot, distance_m: float, arm_swing: bool) -> float:
    """NAS: the optimiser's highest jump. AS: the better of two starts, the AS program's own
    and the NAS optimum (:func:`armswing.wholebody.reach.best_as_plan`)."""
    from armswing.wholebody.planner import WholeBodyPlanner
    from armswing.wholebody.reach import best_as_plan

    planner = WholeBodyPlanner(robot)
    held = planner.highest_jump(distance_m, arm_swing=False)
    return float((best_as_plan(planner, held, distance_m) if arm_swing else held).apex_m)


HIGHEST_JUMP: Mapping[str, Callable[[Robot, float, bool], float]] = {
    "fslip": _fslip,
    "wholebody": _wholebody,
}
"""Each planner's highest jump, by the planner's name."""


def highest_planned_jump_m(robot: Robot, planner: str, distance_m: float, arm_swing: bool) -> float:
    """The highest jump ``planner`` plans for ``robot`` at ``distance_m`` (module doc).

    Raises:
        ConfigError: ``planner`` has no highest jump (:data:`HIGHEST_JUMP`).
    """
    if planner not in HIGHEST_JUMP:
        raise ConfigError(f"planner must be one of {list(HIGHEST_JUMP)}, got {planner!r}")
    return HIGHEST_JUMP[planner](robot, distance_m, arm_swing)


__all__ = ["HIGHEST_JUMP", "highest_planned_jump_m"]
