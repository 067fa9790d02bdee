"""The highest jump a planner plans for a robot at a distance, AS or NAS.

``fslip``: the F-SLIP planner's bisection on the height (its eqs. 6-16 and limits,
:meth:`armswing.fslip.planner.JumpPlanner.max_height_m`, to 1 mm). ``wholebody``: the
whole-body optimiser's objective (a), the highest apex
(:meth:`armswing.wholebody.planner.WholeBodyPlanner.highest_jump`), a local optimum of a
non-convex program, for AS the better of its own start and the NAS optimum's. Both give the CoM apex above standing [m]; the sweep's ``reach``
option records it beside each closed-loop jump.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

from armswing.errors import ArmswingError, ConfigError
from armswing.robot.robot import Robot


def _fslip(robot: Robot, distance_m: float, arm_swing: bool) -> float:
    from armswing.fslip.params import fslip_params_from_robot
    from armswing.fslip.planner import JumpPlanner

    return JumpPlanner(fslip_params_from_robot(robot)).max_height_m(distance_m, arm_swing)


def _wholebody(robot: Robot, distance_m: float, arm_swing: bool) -> float:
    """NAS: the optimiser's highest jump. AS: the better of two starts, the AS program's own
    and the NAS optimum (feasible for AS: AS frees the arm joints NAS holds), so that a
    local optimum below NAS's is not taken for what arm swing can do."""
    from armswing.wholebody.planner import WholeBodyPlanner

    planner = WholeBodyPlanner(robot)
    held = planner.highest_jump(distance_m, arm_swing=False)
    if not arm_swing:
        return float(held.apex_m)
    return best_of_starts(
        [
            lambda: float(planner.highest_jump(distance_m, arm_swing=True).apex_m),
            lambda: float(planner.highest_jump_from(held, distance_m).apex_m),
        ]
    )


def best_of_starts(starts: Sequence[Callable[[], float]]) -> float:
    """The highest of the starts' results; a start whose program finds no jump
    (:class:`~armswing.errors.ArmswingError`) is left out; all failing raises the last one."""
    best, error = -math.inf, None
    for start in starts:
        try:
            best = max(best, start())
        except ArmswingError as e:
            error = e
    if best == -math.inf and error is not None:
        raise error
    return best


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


__all__ = ["HIGHEST_JUMP", "best_of_starts", "highest_planned_jump_m"]
