"""``armswing robot reach --planner wholebody``: the highest whole-body jump, AS and NAS."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from armswing.errors import InfeasibleJumpError
from armswing.robot.robot import Robot
from armswing.wholebody.decomposition import arm_swing_difference, takeoff_budget
from armswing.wholebody.plan import WholeBodyPlan
from armswing.wholebody.planner import WholeBodyPlanner
from armswing.wholebody.transcription import WholeBodySettings


def best_as_plan(
    planner: WholeBodyPlanner, held: WholeBodyPlan, distance_m: float
) -> WholeBodyPlan:
    """The higher AS highest jump of two starts: the AS program's own and the NAS optimum
    ``held`` (feasible for AS, which frees the arm joints NAS holds); a start that finds no
    jump is left out."""
    found: list[WholeBodyPlan] = []
    error: InfeasibleJumpError | None = None
    for start in (
        lambda: planner.highest_jump(distance_m, arm_swing=True),
        lambda: planner.highest_jump_from(held, distance_m),
    ):
        try:
            found.append(start())
        except InfeasibleJumpError as e:
            error = e
    if not found and error is not None:
        raise error
    return max(found, key=lambda plan: plan.apex_m)


def print_wholebody_reach(
    robot: Robot, distance_m: float, programs: Mapping[str, WholeBodySettings]
) -> int:
    """Print, for each program (a label and its settings), the highest apex AS and NAS at
    ``distance_m`` and the AS - NAS decomposition; returns the exit code (0)."""
    print(
        f"robot {robot.config.name}: highest jump the whole-body optimiser finds at distance "
        f"{distance_m:g} m (CoM apex above standing; a local optimum of a non-convex program)"
    )
    for label, settings in programs.items():
        planner = WholeBodyPlanner(robot, settings)
        held = planner.highest_jump(distance_m, arm_swing=False)
        plans = {True: best_as_plan(planner, held, distance_m), False: held}
        print(f" {label}:")
        for arms, plan in plans.items():
            print(
                f"  {'AS ' if arms else 'NAS'}: {plan.apex_m:.3f} m  (solve "
                f"{plan.solver['solve_time_s']:.1f} s, {plan.solver['iterations']} iterations)"
            )
        print(f"  AS / NAS: {plans[True].apex_m / plans[False].apex_m:.3f}")
        budgets = {arms: takeoff_budget(planner.model, plan) for arms, plan in plans.items()}
        diff = arm_swing_difference(budgets[True], budgets[False])
        print("  AS - NAS:")
        for name in (f.name for f in dataclasses.fields(budgets[True])):
            print(
                f"    {name:28s} {diff[name]:+9.3f}   (AS {getattr(budgets[True], name):9.3f}, "
                f"NAS {getattr(budgets[False], name):9.3f})"
            )
    return 0
