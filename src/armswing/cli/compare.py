"""``armswing compare``: run the AS and NAS jumps of both controller profiles and report.

For each profile (``paper``, ``armswing``) and scenario it calls
:func:`armswing.experiment.runner.run_config_to_dir` (which reuses ``DIR/<profile>/<scenario>``
when its ``run.json`` has the same config); with ``--ablation`` (the default) also the
``armswing`` profile with each extra-task switch flipped, into ``DIR/ablation/<switch>/``.
With ``--seeds N`` (default 5) each profile's AS and NAS also run once per noise seed
0..N-1 under joint position noise ``--noise-q`` (default 1e-4 rad), on the sweep engine,
into the sweep directory ``DIR/seeds/`` (:mod:`armswing.sweep.seeds`); every metric and AS - NAS
difference then has its median and 95 % interval (:mod:`armswing.evaluation.intervals`)
beside the nominal (noise-free) value. Then :func:`armswing.evaluation.report.write_report` writes ``metrics.json``,
``tables.md``, the CSVs, ``figures/<profile>/`` and ``report.html`` into ``DIR``.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from dataclasses import replace
from pathlib import Path

from armswing.cli.plan import add_planner_argument, add_target_arguments, height_overrides
from armswing.errors import ConfigError, OutputError
from armswing.evaluation.report import METRICS_FILE, REPORT_FILE, write_report
from armswing.evaluation.spread import ProfileSpread
from armswing.evaluation.summary import EvaluationConfig
from armswing.experiment.run_log import SCENARIOS
from armswing.outputs import check_output_dir, writable_error
from armswing.robot.config import add_robot_argument
from armswing.sweep.seeds import (
    DEFAULT_NOISE_Q_RAD,
    DEFAULT_SEEDS,
    SEEDS_DIR,
    SeedsOptions,
    run_seeds,
    seeds_setup,
)

#: Notes read into the report when ``--notes`` is not given: docs/paper-notes.md, shipped
#: inside the package, so the report does not depend on the working directory.
DEFAULT_NOTES: tuple[Path, ...] = (Path(__file__).resolve().parent.parent / "paper-notes.md",)

HEADLINE_FILE = "headline.md"
"""The headline table of a compare, as the terminal summary and the README show it."""

COMPARE_OUTPUTS = (
    "metrics.json",
    HEADLINE_FILE,
    "tables.md",
    "report.html",
    "figures",
    "paper",
    "armswing",
    "ablation",
    "table*.csv",
    "claims*.csv",
    "takeoff_budget*.csv",
    "ablation.csv",
    "seeds",
    "seeds*.csv",
)
"""The entries of a compare directory (what ``--out`` may already hold)."""


EXAMPLE = "example: armswing compare --out out/compare --ablation flight_torso_level"
"""Shown under ``--help``."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``armswing compare``."""
    parser.add_argument(
        "--out",
        required=True,
        type=Path,
        metavar="DIR",
        help="output folder: DIR/AS, DIR/NAS runs, metrics.json, tables.md, figures/, report.html",
    )
    add_robot_argument(parser)
    add_target_arguments(parser)
    add_planner_argument(parser)
    parser.add_argument(
        "--config",
        type=Path,
        default=None,
        metavar="JUMP.toml",
        help="the jump config every run starts from ([jump] and the [wbc] settings; its "
        "profile and extra-task switches are set by compare itself)",
    )
    parser.add_argument(
        "--video",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="render the video and filmstrip of each run (default: yes)",
    )
    parser.add_argument(
        "--notes",
        type=Path,
        action="append",
        default=None,
        metavar="MD",
        help="Markdown file of interpretation choices to include in the "
        "report (repeatable; default: the package's copy of docs/paper-notes.md)",
    )
    parser.add_argument(
        "--force",
        action="store_true",
        help="write into --out even if it holds files compare did not write (they may be lost)",
    )
    parser.add_argument(
        "--ablation",
        default="all",
        metavar="SWITCHES",
        help="the extra-task switches to flip one at a time in the armswing profile, for the "
        "table 'What each extra task does': 'all' (default: two more runs per switch, no "
        "video), 'none', "
        "or names separated by commas, e.g. flight_torso_level,landing_posture",
    )
    parser.add_argument(
        "--no-ablation",
        dest="ablation",
        action="store_const",
        const="none",
        help="the same as --ablation none",
    )
    parser.add_argument(
        "--seeds",
        type=int,
        default=DEFAULT_SEEDS,
        metavar="N",
        help="also run each profile's AS and NAS under measurement noise with seeds 0..N-1 "
        "(on the sweep engine, into DIR/seeds/) and give every metric its median "
        f"and 95 %% interval; 0: the nominal runs only (default: {DEFAULT_SEEDS})",
    )
    parser.add_argument(
        "--noise-q",
        type=float,
        default=DEFAULT_NOISE_Q_RAD,
        metavar="RAD",
        help="joint position noise of the seeds' runs, standard deviation [rad] (default: "
        f"{DEFAULT_NOISE_Q_RAD:g}, about an encoder's resolution; the other noise fields as in "
        "--config, zero by default)",
    )
    parser.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="worker processes of the seeds' local Dask cluster (default: one per core); 0 "
        "runs them in this process",
    )
    parser.add_argument(
        "--profiles",
        default="all",
        metavar="NAMES",
        help="the controller profiles to run: 'all' (default) or names separated by commas",
    )
    parser.add_argument(
        "--quiet", action="store_true", help="print only the report's path (and errors)"
    )
    parser.add_argument(
        "--dwell",
        type=float,
        default=EvaluationConfig.dwell_s,
        metavar="S",
        help="time each signal must stay in its rest band [s] "
        f"(default: {EvaluationConfig.dwell_s})",
    )


def _headline(out: Path) -> str:
    """The headline table (:mod:`armswing.evaluation.headline`) of ``out``'s metrics.json,
    written to ``out/headline.md``: what the terminal summary prints."""
    from armswing.evaluation.headline import headline_markdown

    table = headline_markdown(json.loads((out / METRICS_FILE).read_text(encoding="utf-8")))
    (out / HEADLINE_FILE).write_text(table, encoding="utf-8")
    return table


def ablation_switches(value: str) -> tuple[str, ...]:
    """The switches of ``--ablation``: 'all', 'none' or names separated by commas."""
    from armswing.wbc.profiles import EXTRA_TASKS

    if value == "all":
        return tuple(EXTRA_TASKS)
    if value == "none":
        return ()
    names = tuple(n.strip() for n in value.split(",") if n.strip())
    unknown = [n for n in names if n not in EXTRA_TASKS]
    if unknown or not names:
        raise ConfigError(
            f"--ablation: unknown switch {unknown[0] if unknown else value!r}; expected 'all', "
            f"'none' or names from {', '.join(EXTRA_TASKS)}"
        )
    return names


def profile_names(value: str) -> tuple[str, ...]:
    """The profiles of ``--profiles``: 'all' or names separated by commas."""
    from armswing.wbc.profiles import PROFILES

    if value == "all":
        return tuple(PROFILES)
    names = tuple(n.strip() for n in value.split(",") if n.strip())
    unknown = [n for n in names if n not in PROFILES]
    if unknown or not names:
        raise ConfigError(
            f"--profiles: unknown profile {unknown[0] if unknown else value!r}; expected 'all' "
            f"or names from {', '.join(PROFILES)}"
        )
    return tuple(dict.fromkeys(names))


def run(args: argparse.Namespace) -> int:
    """Run both profiles' scenarios (or reuse them) and write the report; 0 on success."""
    from armswing.experiment.config import JumpConfig, load_jump_config
    from armswing.experiment.runner import run_config_to_dir  # the simulation layer, loaded late
    from armswing.wbc.profiles import ControllerProfile
    from armswing.wbc.warmup import ensure_compiled

    if isinstance(args.height, float) and not args.height > 0.0:
        raise ConfigError(f"--height must be positive, got {args.height}")
    if args.distance is not None and not math.isfinite(args.distance):
        raise ConfigError(f"--distance must be a finite number, got {args.distance}")
    if not args.dwell >= 0.0:
        raise ConfigError(f"--dwell must be >= 0, got {args.dwell}")
    switches = ablation_switches(args.ablation)
    profiles = profile_names(args.profiles)
    if switches and "armswing" not in profiles:
        raise ConfigError(
            "--ablation flips switches of the armswing profile: add it to --profiles, or give "
            "--no-ablation"
        )
    seeds = SeedsOptions(args.seeds, args.noise_q, args.workers)
    out: Path = args.out
    check_output_dir(out, "compare", COMPARE_OUTPUTS, args.force)
    notes = list(args.notes) if args.notes is not None else list(DEFAULT_NOTES)
    missing = [str(p) for p in notes if not Path(p).is_file()]
    if missing:
        raise ConfigError(f"--notes: no such file {missing[0]!r}; give an existing Markdown file")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(writable_error(out, e)) from None

    say = (lambda line: None) if args.quiet else (lambda line: print(line, flush=True))
    if not args.quiet:
        ensure_compiled(say)
    runs_total = len(profiles) * len(SCENARIOS) + len(switches) * len(SCENARIOS)
    done = [0]

    def one(label: str, config: JumpConfig, where: Path, video: bool) -> Path:
        started = time.perf_counter()
        directory, reused = run_config_to_dir(config, where, video)
        done[0] += 1
        how = (
            "reused the run already there"
            if reused
            else f"ran in {time.perf_counter() - started:.1f} s"
        )
        say(f"armswing compare [{done[0]}/{runs_total}] {label}: {how}")
        return directory

    start = load_jump_config(args.config) if args.config is not None else JumpConfig()
    start = start.with_overrides(
        **height_overrides(args.height),
        distance_m=args.distance,
        robot=args.robot,
        planner=args.planner,
    )

    def config(scenario: str, profile: str, switches: dict[str, bool] | None = None) -> JumpConfig:
        return replace(
            start, scenario=scenario, controller=profile, controller_switches=switches or {}
        )

    run_dirs: dict[str, dict[str, Path]] = {}
    for profile in profiles:
        run_dirs[profile] = {
            s: one(
                f"{profile} {s}",
                config(s, profile),
                out / profile / s,
                args.video,
            )
            for s in SCENARIOS
        }
    ablation: dict[str, dict[str, Path]] = {}
    defaults = ControllerProfile.named("armswing").switches()
    for switch in switches:
        flipped = {switch: not defaults[switch]}
        ablation[switch] = {
            s: one(
                f"armswing, {switch} {'on' if flipped[switch] else 'off'}, {s}",
                config(s, "armswing", flipped),
                out / "ablation" / switch / s,
                False,
            )
            for s in SCENARIOS
        }
    spread: dict[str, ProfileSpread] = {}
    if seeds.n_seeds:
        say(
            f"armswing compare: {len(profiles)} profile(s) x {len(SCENARIOS)} scenarios x "
            f"{seeds.n_seeds} noise seeds at {seeds.noise_q_rad:g} rad joint position noise"
        )
        base = replace(start, controller_switches={})
        spread = run_seeds(base, profiles, seeds, out / SEEDS_DIR, say, args.quiet)
    write_report(
        run_dirs,
        out,
        [Path(p) for p in notes],
        EvaluationConfig(dwell_s=args.dwell),
        ablation or None,
        spread or None,
        seeds_setup(start, seeds) if spread else None,
    )
    say(_headline(out))
    print(f"report: {out / REPORT_FILE}")
    return 0
