"""``armswing hop``: a series of jumps, each replanned from the measured landing.

    armswing hop --count 5 --height 0.15 --distance 0.1 [--arms on|off]
                 [--controller paper|armswing] [--replan deterministic|realtime] --out DIR

The options of ``armswing jump``, plus ``--count`` and ``--replan``; per-jump targets come
from a config file's ``[[series.jump]]`` tables (``--config``). Writes the run directory
of a jump (log.parquet with a ``jump_index`` column, run.json with a ``series`` record of
every jump, and with ``--video`` the video and filmstrip of the series) and prints one
line per jump (:mod:`armswing.experiment.series`).
"""

from __future__ import annotations

import argparse
import textwrap

from armswing.cli import jump as jump_command
from armswing.experiment.config import REPLAN_MODES

EXAMPLE = (
    "example: armswing hop --count 5 --height 0.15 --distance 0.1 --arms off --out runs/hop"
    "\n\n"
    + textwrap.fill(f"{jump_command.EXIT_TEXT}; a series' target is the sum of its distances", 88)
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--count",
        type=int,
        default=None,
        metavar="N",
        help="jumps in the series (default 3, or the config's [[series.jump]] list)",
    )
    parser.add_argument(
        "--replan",
        choices=REPLAN_MODES,
        default=None,
        help="deterministic: the replan's wall time is logged but does not change the run "
        "(bit-identical runs); realtime: a replan over its budget is dropped and the robot "
        "lands to rest (default: the config's, deterministic)",
    )
    jump_command.add_arguments(parser)


def run(args: argparse.Namespace) -> int:
    if args.count is None and args.config is None:
        args.count = DEFAULT_COUNT
    if args.count is not None and args.count < 1:
        from armswing.errors import ConfigError

        raise ConfigError(f"--count must be >= 1, got {args.count}")
    return jump_command.run(args)


DEFAULT_COUNT = 3
"""Jumps of ``armswing hop`` without ``--count`` or a config."""
