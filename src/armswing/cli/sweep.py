"""``armswing sweep SPEC.toml --out DIR``: run a sweep of jumps (see :mod:`armswing.sweep`).

    armswing sweep studies/arm_swing_effect.toml --out sweeps/effect [--workers N]
                   [--scheduler ADDRESS] [--keep-runs] [--quiet] [--force]

Runs on a Dask ``LocalCluster`` (one single-threaded worker process per core) unless
``--scheduler`` names a running cluster (``--workers 0``: one after the other in this
process). Re-running the same command runs only the cells not done yet.
"""

from __future__ import annotations

import argparse
import sys

from armswing.outputs import add_force_argument

EXAMPLE = "example: armswing sweep studies/arm_swing_effect.toml --out sweeps/effect --workers 2"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("spec", metavar="SPEC.toml", help="the sweep spec (armswing.sweep.spec)")
    parser.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="sweep directory: cells/*.parquet (the dataset), results.parquet, sweep.json; "
        "an unfinished sweep of the same spec there is resumed",
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="worker processes of the local Dask cluster (default: one per core); 0 runs the "
        "cells in this process without Dask",
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="submit to a running Dask scheduler (e.g. tcp://host:8786, or one started by "
        "dask-jobqueue on SLURM/PBS) instead of a local cluster",
    )
    parser.add_argument(
        "--keep-runs",
        action="store_true",
        help="also keep each cell's run directory (log.parquet, run.json) under DIR/runs",
    )
    add_force_argument(parser, "a sweep")
    parser.add_argument("--quiet", action="store_true", help="no dashboard link, no progress")


def run(args: argparse.Namespace) -> int:
    from armswing.errors import ConfigError
    from armswing.sweep.engine import RESULTS_FILE, run_sweep
    from armswing.sweep.spec import load_sweep_spec

    if args.workers is not None and args.workers < 0:
        raise ConfigError(f"--workers must be >= 0, got {args.workers}")
    spec = load_sweep_spec(args.spec)
    summary = run_sweep(
        spec,
        args.out,
        workers=args.workers,
        scheduler=args.scheduler,
        keep_runs=args.keep_runs,
        quiet=args.quiet,
        force=args.force,
    )
    counts = ", ".join(f"{n} {s}" for s, n in sorted(summary.statuses.items()))
    print(
        f"sweep {spec.name}: {summary.cells} cells ({counts}); ran {summary.ran}, "
        f"{summary.reused} already done; {summary.wall_s:.0f} s -> "
        f"{summary.directory / RESULTS_FILE}",
        file=sys.stdout,
    )
    return 0
