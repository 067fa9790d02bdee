"""The ``armswing`` command line: parse, load config, call one function, print.

Every :class:`~armswing.errors.ArmswingError` is printed as one line
``armswing: error: ...`` on stderr with exit code 2, without a traceback; so is a bad
option or value (``armswing jump: --height: 'abc' is not a number; ...``,
:class:`OneLineParser`), without argparse's usage.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NoReturn

from armswing import __version__
from armswing.errors import ArmswingError
from armswing.outputs import writable_error
from armswing.robot.config import add_robot_argument, add_robot_config_argument

# Subcommands of the package's layers: (name, module, layer, help). Each module (here, in
# armswing.cli) has ``add_arguments(parser)`` and ``run(args) -> int``; a subcommand whose
# layer is not part of this build is left out.
SUBCOMMANDS: tuple[tuple[str, str, str, str], ...] = (
    (
        "plan",
        "armswing.cli.plan",
        "armswing.fslip",
        "plan a jump with the F-SLIP model (paper sec. III)",
    ),
    ("jump", "armswing.cli.jump", "armswing.experiment", "simulate one jump: plan, track, land"),
    (
        "hop",
        "armswing.cli.hop",
        "armswing.experiment",
        "a series of jumps, each replanned from the landing",
    ),
    (
        "replay",
        "armswing.cli.replay",
        "armswing.experiment",
        "replay a logged jump in MuJoCo's viewer",
    ),
    (
        "render",
        "armswing.cli.render",
        "armswing.experiment",
        "video and filmstrip of a logged jump",
    ),
    (
        "compare",
        "armswing.cli.compare",
        "armswing.evaluation",
        "run AS and NAS under both controller profiles and write the report",
    ),
    (
        "series-report",
        "armswing.cli.series_report",
        "armswing.evaluation",
        "AS and NAS jump series side by side, jump by jump",
    ),
    (
        "sweep",
        "armswing.cli.sweep",
        "armswing.sweep",
        "run a sweep of jumps over factors (Dask, resumable)",
    ),
    (
        "sweep-report",
        "armswing.cli.sweep_report",
        "armswing.sweep",
        "effect maps of a sweep: AS minus NAS over its factors",
    ),
)


class DefaultsHelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Help that shows each option's default, unless it has none or its text gives it."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if (
            "default" in text
            or default is None
            or default is argparse.SUPPRESS
            or isinstance(default, bool)
            or action.option_strings == []
        ):
            return text
        return f"{text} (default: %(default)s)"


BAD_VALUE = re.compile(r"argument (?P<option>[^:]+): invalid (?P<type>\w+) value: (?P<value>.*)")
"""argparse's message for a value its ``type`` refused."""
TYPE_NOUNS = {
    "float": "a number",
    "int": "a whole number",
    "height_or_highest": "a number or 'highest'",
}
UNITS = {
    "[m]": "in metres",
    "[s]": "in seconds",
    "[rad]": "in radians",
    "[rad/s]": "in rad/s",
    "[N s]": "in N s",
}
EXAMPLE_DEFAULT = re.compile(r"\(default:? (-?[0-9][0-9.e+-]*)\)")


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr (exit code 2), without the
    usage: what was wrong and what would be right. ``--help`` is argparse's own."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: {self.explain(message)}\n")

    def explain(self, message: str) -> str:
        """argparse's ``message``, for a refused value with what to give instead; else
        with a pointer to ``--help``."""
        match = BAD_VALUE.fullmatch(message)
        action = self._option_string_actions.get(match["option"]) if match else None
        if match is None or action is None:
            return f"{message.removeprefix('argument ')}; see '{self.prog} --help'"
        option, value = match["option"], match["value"]
        noun = TYPE_NOUNS.get(match["type"])
        if noun is None:
            return f"{option}: {value} is not valid; see '{self.prog} --help'"
        help_text = action.help or ""
        unit = next((f" {name}" for key, name in UNITS.items() if key in help_text), "")
        example = _example_value(action, help_text)
        if example is not None:
            return f"{option}: {value} is not {noun}; give {noun}{unit}, e.g. {option} {example}"
        what = re.split(r" [\[(]|;", help_text, maxsplit=1)[0]
        return f"{option}: {value} is not {noun}; give {noun}{unit} ({what})"


def _example_value(action: argparse.Action, help_text: str) -> str | None:
    """An example value of an option: its default, or the one its help names."""
    default = action.default
    if isinstance(default, int | float) and not isinstance(default, bool):
        return f"{default:g}"
    found = EXAMPLE_DEFAULT.search(help_text)
    return found.group(1) if found else None


def _robot_info(args: argparse.Namespace) -> int:
    from armswing.cli.describe import describe_robot
    from armswing.robot.robot import load_robot

    print(describe_robot(load_robot(args.robot)))
    return 0


def _robot_reach(args: argparse.Namespace) -> int:
    from armswing.fslip.params import fslip_params_from_robot
    from armswing.fslip.planner import JumpPlanner, reachable_range
    from armswing.robot.robot import load_robot

    robot = load_robot(args.robot)
    if args.planner == "wholebody":
        from armswing.planning.wholebody import HIGHEST_SETTINGS, without_smoothing
        from armswing.wholebody import WholeBodySettings
        from armswing.wholebody.reach import print_wholebody_reach

        programs = {
            "the free program (the heels may lift, the controls unsmoothed)": (WholeBodySettings()),
            "the limits of the program the controller tracks (the soles flat and pressed to "
            "take-off, the controls' changes bounded, the final CoM over the soles, the "
            "torso's pitch bound; jump --planner wholebody --height highest plans 1 mm "
            "below)": without_smoothing(HIGHEST_SETTINGS),
        }
        return print_wholebody_reach(robot, args.distance, programs)
    planner = JumpPlanner(fslip_params_from_robot(robot))
    bound = reachable_range(planner.params, planner.settings, 1e-3).height_max_m
    print(
        f"robot {robot.config.name}: highest jump the planner plans at distance "
        f"{args.distance:g} m (CoM apex above standing, to 1 mm); force bound {bound:.3f} m"
    )
    for arms in (True, False):
        height = planner.max_height_m(args.distance, arm_swing=arms)
        print(f"  {'AS ' if arms else 'NAS'}: {height:.3f} m")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="armswing",
        description="Swing arms for highly dynamic biped jumps: F-SLIP planning, QP whole-body "
        "control, MuJoCo simulation and the paper's evaluation (agility, stability, energy).",
    )
    parser.add_argument("--version", action="version", version=f"armswing {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    robot = sub.add_parser("robot", help="inspect a robot model")
    robot_sub = robot.add_subparsers(dest="robot_command", metavar="ROBOT_COMMAND")
    info = robot_sub.add_parser(
        "info", help="degrees of freedom, masses, limits, F-SLIP quantities"
    )
    add_robot_argument(info)
    info.set_defaults(handler=_robot_info)
    reach = robot_sub.add_parser(
        "reach",
        help="the highest jump the planner plans within the robot's limits (AS and NAS)",
        description="Bisect the jump height at a distance: the highest CoM apex above standing "
        "that the planner plans within every limit (leg force, joint speeds and torque-speed "
        "curves, friction, arm limits), with and without arm swing.",
    )
    add_robot_argument(reach)
    reach.add_argument(
        "--distance", type=float, default=0.0, metavar="M", help="jump distance d [m]"
    )
    reach.add_argument(
        "--planner",
        choices=("fslip", "wholebody"),
        default="fslip",
        help="fslip: bisect the F-SLIP planner's height; wholebody: the whole-body "
        "optimiser's highest apex under its free program and under the program the "
        "controller tracks (minutes: a NAS program climbs slowly), with the AS - NAS "
        "decomposition",
    )
    reach.set_defaults(handler=_robot_reach)
    check = robot_sub.add_parser(
        "check",
        help="every problem a jump would hit with a robot config (exit 2 if any)",
        description="Check a robot config and its model before a jump: meshes, sole frames and "
        "corners, swing-joint axes, actuator limits, postures. Prints 'CONFIG: ok (N checks)' "
        "or one line per problem naming the config field; exit code 0 or 2.",
    )
    add_robot_config_argument(check)

    def robot_check(args: argparse.Namespace) -> int:
        from armswing.robot.check import run_robot_check

        return run_robot_check(args)

    check.set_defaults(handler=robot_check)
    from armswing.viewer.server import add_web_arguments

    show = robot_sub.add_parser(
        "show",
        help="the robot in its postures, in a browser (3D, no display needed)",
        description="Serve a 3D view of a robot config in the browser (viser): the model in "
        "its postures (selectable in the page's panel) with the foot frames, sole corners, "
        "torso frame, CoM and swing-joint axes. Prints the URL and serves until Ctrl-C; "
        "with --screenshot, saves a PNG of the page (headless Chromium) and exits.",
        formatter_class=DefaultsHelpFormatter,
    )
    add_robot_config_argument(show)
    add_web_arguments(show)
    show.add_argument(
        "--posture",
        default=None,
        metavar="NAME",
        help="posture shown first (default: standing)",
    )

    def robot_show(args: argparse.Namespace) -> int:
        from armswing.robot.robot import load_robot
        from armswing.viewer.show import show_robot

        show_robot(
            load_robot(args.config),
            host=args.host,
            port=args.port,
            screenshot=args.screenshot,
            posture=args.posture,
        )
        return 0

    show.set_defaults(handler=robot_show)
    for name, module_name, layer, help_text in SUBCOMMANDS:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as e:
            if e.name is not None and (module_name.startswith(e.name) or layer.startswith(e.name)):
                continue  # that layer is not part of this build
            raise
        p = sub.add_parser(
            name,
            help=help_text,
            description=help_text,
            epilog=getattr(module, "EXAMPLE", None),
            formatter_class=DefaultsHelpFormatter,
        )
        module.add_arguments(p)
        p.set_defaults(handler=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    handler: Callable[[argparse.Namespace], int] | None = getattr(args, "handler", None)
    if handler is None:
        parser.print_help()
        return 0 if args.command is None else 2
    try:
        return handler(args)
    except ArmswingError as e:
        print(f"armswing: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:  # an output or input path the system refused
        print(f"armswing: error: {writable_error(Path(e.filename or '.'), e)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("armswing: interrupted", file=sys.stderr)
        return 130
