"""``armswing plan``: plan one jump with the F-SLIP model (paper sec. III) and write it.

    armswing plan --arms on --height 0.15 --distance 0.1 --out DIR [--robot CONFIG]

writes ``DIR/plan.json`` (:meth:`Plan.save`) and ``DIR/plan.png`` (:func:`plot_plan`) and
prints a short summary.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from armswing.fslip.params import fslip_params_from_robot
from armswing.fslip.planner import JumpPlanner, JumpTarget
from armswing.fslip.plot import plot_plan
from armswing.outputs import add_force_argument, atomic_directory, check_output_dir
from armswing.robot.config import add_robot_argument

EXAMPLE = "example: armswing plan --arms on --height 0.15 --distance 0.1 --out runs/plan"
"""Shown under ``--help``."""


def add_target_arguments(parser: argparse.ArgumentParser) -> None:
    """The motion target's ``--height`` and ``--distance`` (the plan's, the jump's, the
    evaluation's; default: the config's, the paper's 0.15 m and 0.1 m)."""
    parser.add_argument(
        "--height",
        type=float,
        default=None,
        metavar="M",
        help="motion height h: CoM apex above its standing height [m] (default 0.15)",
    )
    parser.add_argument(
        "--distance",
        type=float,
        default=None,
        metavar="M",
        help="motion distance d: CoM travel from initial to final rest [m] (default 0.1)",
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--arms",
        choices=("on", "off"),
        default=None,
        help="arm swing: on (AS, flywheel torque free) or off (NAS, tau = 0); default on",
    )
    add_target_arguments(parser)
    parser.add_argument(
        "--out", required=True, metavar="DIR", help="output folder for plan.json and plan.png"
    )
    add_robot_argument(parser)
    parser.add_argument(
        "--config",
        default=None,
        metavar="JUMP.toml",
        help="a jump config file (as for jump and compare): its target, robot and scenario; "
        "the options above override it",
    )
    parser.add_argument("--quiet", action="store_true", help="print nothing on success")
    add_force_argument(parser, "a plan")


PLAN_OUTPUTS = ("plan.json", "plan.png")
"""The entries of a plan directory."""


def run(args: argparse.Namespace) -> int:
    from armswing.robot.robot import load_robot

    height, distance, robot, arms = args.height, args.distance, args.robot, args.arms
    settings = None
    if args.config is not None:  # the same file as jump and compare read
        from armswing.experiment.config import load_jump_config

        config = load_jump_config(args.config)
        settings = config.planner_settings
        height = config.height_m if height is None else height
        distance = config.distance_m if distance is None else distance
        robot = config.robot if robot is None else robot
        arms = ("on" if config.arm_swing else "off") if arms is None else arms
    target = JumpTarget(
        height_m=0.15 if height is None else height,
        distance_m=0.10 if distance is None else distance,
    )  # refuses nonsense
    out = Path(args.out)
    check_output_dir(out, "plan", PLAN_OUTPUTS, args.force)
    planner = JumpPlanner(fslip_params_from_robot(load_robot(robot)), settings)
    plan = planner.plan(target, arm_swing=(arms or "on") == "on")
    with atomic_directory(out) as tmp:
        plan.save(tmp / "plan.json")
        plot_plan(plan, tmp / "plan.png")
    plan_path, figure_path = out / "plan.json", out / "plan.png"
    if args.quiet:
        return 0
    vx, vz = plan.takeoff_velocity_in_world_m_s
    beta = math.degrees(plan.flight.landing_leg_angle_rad)
    print(
        f"planned {'AS' if plan.arm_swing else 'NAS'} jump h = {plan.height_m:g} m, "
        f"d = {plan.distance_m:g} m: take-off velocity ({vx:.4f}, {vz:.4f}) m/s at "
        f"t = {plan.takeoff_s:.3f} s, flight {plan.flight.duration_s:.3f} s, landing angle "
        f"{beta:.2f} deg, rest at t = {plan.duration_s:.3f} s, cost (eq. 11) {plan.cost:.5f}"
    )
    print(f"wrote {plan_path} and {figure_path}")
    return 0
