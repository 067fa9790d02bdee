"""``armswing plan``: plan one jump with the F-SLIP model (paper sec. III) and write it.

    armswing plan --arms on --height 0.15 --distance 0.1 --out DIR [--robot CONFIG]

writes ``DIR/plan.json`` (:meth:`Plan.save`) and ``DIR/plan.png`` (:func:`plot_plan`) and
prints a short summary.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from armswing.errors import ConfigError
from armswing.fslip.params import fslip_params_from_robot
from armswing.fslip.planner import JumpPlanner, JumpTarget
from armswing.fslip.plot import plot_plan


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--arms",
        choices=("on", "off"),
        default="on",
        help="arm swing: on (AS, flywheel torque free) or off (NAS, tau = 0)",
    )
    parser.add_argument(
        "--height",
        type=float,
        default=0.15,
        metavar="M",
        help="motion height h: CoM apex above its standing height [m]",
    )
    parser.add_argument(
        "--distance",
        type=float,
        default=0.10,
        metavar="M",
        help="motion distance d: CoM travel from initial to final rest [m]",
    )
    parser.add_argument(
        "--out", required=True, metavar="DIR", help="output folder for plan.json and plan.png"
    )
    parser.add_argument(
        "--robot", default=None, metavar="CONFIG", help="robot config TOML (default: Purple)"
    )


def run(args: argparse.Namespace) -> int:
    from armswing.robot.robot import load_robot

    target = JumpTarget(height_m=args.height, distance_m=args.distance)  # refuses nonsense
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out '{out}' is a file; expected a folder to write plan.json into")
    planner = JumpPlanner(fslip_params_from_robot(load_robot(args.robot)))
    plan = planner.plan(target, arm_swing=args.arms == "on")
    plan_path = plan.save(out / "plan.json")
    figure_path = plot_plan(plan, out / "plan.png")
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
