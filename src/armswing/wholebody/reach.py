"""``armswing robot reach --planner wholebody``: the highest whole-body jump, AS and NAS."""

from __future__ import annotations

import dataclasses

from armswing.robot.robot import Robot
from armswing.wholebody.decomposition import arm_swing_difference, takeoff_budget
from armswing.wholebody.planner import WholeBodyPlanner


def print_wholebody_reach(robot: Robot, distance_m: float) -> int:
    """Print the highest apex AS and NAS at ``distance_m`` and the AS - NAS decomposition;
    returns the exit code (0)."""
    planner = WholeBodyPlanner(robot)
    plans = {arms: planner.highest_jump(distance_m, arm_swing=arms) for arms in (True, False)}
    print(
        f"robot {robot.config.name}: highest jump the whole-body optimiser finds at distance "
        f"{distance_m:g} m (CoM apex above standing; a local optimum of a non-convex program)"
    )
    for arms, plan in plans.items():
        print(
            f"  {'AS ' if arms else 'NAS'}: {plan.apex_m:.3f} m  (solve "
            f"{plan.solver['solve_time_s']:.1f} s, {plan.solver['iterations']} iterations)"
        )
    budgets = {arms: takeoff_budget(planner.model, plan) for arms, plan in plans.items()}
    diff = arm_swing_difference(budgets[True], budgets[False])
    print("  AS - NAS:")
    for name in (f.name for f in dataclasses.fields(budgets[True])):
        print(
            f"    {name:28s} {diff[name]:+9.3f}   (AS {getattr(budgets[True], name):9.3f}, "
            f"NAS {getattr(budgets[False], name):9.3f})"
        )
    return 0
