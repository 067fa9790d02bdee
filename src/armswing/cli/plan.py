"""``armswing plan``: plan one jump (by default with the F-SLIP model, paper sec. III) and
write it.

    armswing plan --arms on --height 0.15 --distance 0.1 --out DIR [--robot CONFIG]
                  [--planner NAME]

writes ``DIR/plan.json`` and ``DIR/plan.png`` (the plan's ``save`` and ``plot``,
:class:`~armswing.planning.interface.JumpPlan`) and prints a short summary.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from armswing.fslip.planner import JumpTarget
from armswing.outputs import add_force_argument, atomic_directory, check_output_dir
from armswing.planning import DEFAULT_PLANNER, PlanTarget, planner_named, planner_names
from armswing.robot.config import add_robot_argument

EXAMPLE = "example: armswing plan --arms on --height 0.15 --distance 0.1 --out runs/plan"
"""Shown under ``--help``."""


HIGHEST = "highest"
"""``--height highest``: the planner's highest jump at the distance."""


def height_or_highest(text: str) -> float | str:
    """``--height``'s value: a number [m], or ``"highest"`` (:data:`HIGHEST`)."""
    if text.strip().lower() == HIGHEST:
        return HIGHEST
    return float(text)


height_or_highest.__name__ = "height_or_highest"  # argparse's name in its error message


def height_overrides(height: float | str | None) -> dict[str, float | str | bool]:
    """The jump config fields of a ``--height`` value: ``height_m`` (a number: not the
    highest jump), or ``highest_jump``; None: the config's own."""
    if height is None:
        return {}
    if height == HIGHEST:
        return {"highest_jump": True}
    return {"height_m": height, "highest_jump": False}


def add_target_arguments(parser: argparse.ArgumentParser) -> None:
    """The motion target's ``--height`` and ``--distance`` (the plan's, the jump's, the
    evaluation's; default: the config's, the paper's 0.15 m and 0.1 m)."""
    parser.add_argument(
        "--height",
        type=height_or_highest,
        default=None,
        metavar="M",
        help="motion height h: CoM apex above its standing height [m] (default 0.15), or "
        "'highest': the highest jump the planner finds at the distance",
    )
    parser.add_argument(
        "--distance",
        type=float,
        default=None,
        metavar="M",
        help="motion distance d: CoM travel from initial to final rest [m] (default 0.1)",
    )


def add_planner_argument(parser: argparse.ArgumentParser) -> None:
    """``--planner NAME``: the jump planner (one of :data:`armswing.planning.PLANNERS`)."""
    parser.add_argument(
        "--planner",
        choices=planner_names(),
        default=None,
        help="the jump planner; default: the config's (fslip, the F-SLIP model)",
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--arms",
        choices=("on", "off"),
        default=None,
        help="arm swing: on (AS, flywheel torque free) or off (NAS, tau = 0); default on",
    )
    add_target_arguments(parser)
    add_planner_argument(parser)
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
    planner = args.planner
    settings = None
    highest = height == HIGHEST
    if highest:
        height = None
    if args.config is not None:  # the same file as jump and compare read
        from armswing.experiment.config import load_jump_config

        config = load_jump_config(args.config)
        settings = config.planner_settings
        height = config.height_m if height is None else height
        highest = highest or (args.height is None and config.highest_jump)
        distance = config.distance_m if distance is None else distance
        robot = config.robot if robot is None else robot
        arms = ("on" if config.arm_swing else "off") if arms is None else arms
        planner = config.planner if planner is None else planner
    target = JumpTarget(
        height_m=0.15 if height is None else height,
        distance_m=0.10 if distance is None else distance,
    )  # refuses nonsense
    out = Path(args.out)
    check_output_dir(out, "plan", PLAN_OUTPUTS, args.force)
    chosen = planner_named(planner or DEFAULT_PLANNER)
    plan = chosen.plan(
        PlanTarget(
            load_robot(robot),
            target.height_m,
            target.distance_m,
            (arms or "on") == "on",
            settings,
            highest=highest,
        )
    )
    with atomic_directory(out) as tmp:
        plan.save(tmp / "plan.json")
        plan.plot(tmp / "plan.png")
    plan_path, figure_path = out / "plan.json", out / "plan.png"
    if args.quiet:
        return 0
    print(plan.summary())
    print(f"wrote {plan_path} and {figure_path}")
    return 0
