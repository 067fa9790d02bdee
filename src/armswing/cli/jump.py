"""``armswing jump``: simulate one jump (paper sec. V) and write its run directory.

    armswing jump --arms on|off --height 0.15 --distance 0.1 --out DIR
                  [--robot CONFIG] [--config JUMP.toml] [--ground-height M]
                  [--landing-step M]
                  [--video] [--viewer] [--quiet]

The :class:`~armswing.experiment.config.JumpConfig` comes from the ``[jump]`` table of
``--config`` (or the defaults), then the options given on the command line override it
(``--arms on`` is scenario AS, ``--arms off`` NAS). The run writes, all or nothing
(:func:`~armswing.experiment.run_files.save_outcome`):

- ``DIR/log.parquet``: one row per control tick (docs/log-format.md);
- ``DIR/run.json``: the config, the plan, the package version and, under ``result``, the
  motion height, distance, time to rest, whether it fell and the phase switch times;
- ``DIR/timing.json``: wall time and real-time factor (not part of the reproducible record);
- with ``--video``: ``DIR/jump.mp4`` and ``DIR/filmstrip.png`` (headless rendering).

and prints one summary line. ``--viewer`` shows the simulation live in MuJoCo's passive
viewer; it needs a display and is refused before anything is simulated without one.
"""

from __future__ import annotations

import argparse
import os
import sys
import textwrap
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from armswing.cli.plan import add_planner_argument, add_target_arguments, height_overrides
from armswing.errors import ConfigError, SimulationError
from armswing.experiment.config import JumpConfig, load_jump_config
from armswing.experiment.perturbations import Perturbations
from armswing.experiment.status import (
    EXIT_CODES,
    FELL,
    NOT_AT_REST,
    OFF_TARGET,
    status_message,
    status_of,
)
from armswing.outputs import add_force_argument, check_output_dir
from armswing.robot.config import add_robot_argument
from armswing.sim.mujoco_backend import MujocoBackend
from armswing.wbc.profiles import EXTRA_TASKS, PROFILES

if TYPE_CHECKING:
    from armswing.experiment.progress import ProgressBar
    from armswing.experiment.run import JumpOutcome, JumpRun

DISPLAY_VARIABLES = ("DISPLAY", "WAYLAND_DISPLAY")
ARMS_TO_SCENARIO = {"on": "AS", "off": "NAS"}
VIEWER_IDLE_S = 0.05  # viewer refresh period once the run has ended [s]


def has_display() -> bool:
    """Whether a graphical display is available (``DISPLAY`` or ``WAYLAND_DISPLAY`` set)."""
    return any(os.environ.get(name) for name in DISPLAY_VARIABLES)


def require_display(option: str, alternative: str) -> None:
    """Raise a one-line :class:`SimulationError` when there is no display for ``option``."""
    if not has_display():
        raise SimulationError(
            f"{option} needs a display, but neither DISPLAY nor WAYLAND_DISPLAY is set; "
            f"{alternative}"
        )


EXAMPLE = "example: armswing jump --arms off --controller paper --out runs/nas-paper --video"
"""Shown under ``--help``."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--arms",
        choices=tuple(ARMS_TO_SCENARIO),
        default=None,
        help="arm swing: on (AS, the WBC moves the arms) or off (NAS, arms held); "
        "default: the config's scenario (AS)",
    )
    add_target_arguments(parser)
    add_planner_argument(parser)
    parser.add_argument(
        "--controller",
        choices=PROFILES,
        default=None,
        help="controller profile: 'paper' (the paper's tasks per phase, as written) or "
        "'armswing' (with this project's extra tasks); default: the config's (armswing)",
    )
    parser.add_argument(
        "--extra",
        action="append",
        default=None,
        metavar="NAME=on|off",
        help="switch one extra task of the profile on or off (repeatable); names: "
        + ", ".join(EXTRA_TASKS),
    )
    parser.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="run directory to write (log.parquet, run.json, ...); a previous run there is "
        "replaced, a directory with other files is refused (see --force)",
    )
    add_robot_argument(parser)
    parser.add_argument(
        "--config",
        default=None,
        metavar="JUMP.toml",
        help="TOML file with a [jump] table and a [wbc] table (profile, extra-task switches, "
        "gains and weights); the options above override it",
    )
    parser.add_argument(
        "--ground-height",
        type=float,
        default=None,
        metavar="M",
        help="height of the floor [m] (start and landing alike)",
    )
    parser.add_argument(
        "--landing-step",
        type=float,
        default=None,
        metavar="M",
        help="the floor rises by M [m] at take-off (negative: it drops), so the robot lands "
        "earlier or later than planned",
    )
    parser.add_argument(
        "--video", action="store_true", help="also write DIR/jump.mp4 and DIR/filmstrip.png"
    )
    parser.add_argument(
        "--viewer",
        action="store_true",
        help="show the simulation live in MuJoCo's viewer (needs a display)",
    )
    add_force_argument(parser, "a jump")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    add_perturbation_arguments(parser)


PERTURBATION_OPTIONS: dict[str, tuple[str, str]] = {
    # option dest: (Perturbations path, help); all default to the config's (off).
    "mass_scale": ("model.mass_scale", "simulated bodies' mass and inertia times this"),
    "inertia_scale": ("model.inertia_scale", "simulated bodies' rotational inertia times this"),
    "sim_friction": ("model.friction", "simulated friction coefficient (the controller keeps its)"),
    "delay_ticks": ("delay_ticks", "actuation delay in control ticks"),
    "delay_s": ("delay_s", "actuation delay in seconds (whole control periods)"),
    "noise_q": ("noise.joint_position_rad", "joint position noise, std [rad]"),
    "noise_qd": ("noise.joint_velocity_rad_s", "joint velocity noise, std [rad/s]"),
    "noise_orientation": ("noise.base_orientation_rad", "base orientation noise, std [rad]"),
    "noise_omega": (
        "noise.base_angular_velocity_rad_s",
        "base angular velocity noise, std [rad/s]",
    ),
    "noise_seed": ("noise.seed", "seed of the measurement noise"),
    "push_at": ("push.at", "push trigger: takeoff, apex, touchdown or a time [s]"),
    "push_offset": ("push.offset_s", "delay from the trigger to the push [s]"),
    "push_impulse": ("push.impulse_n_s", "push impulse on the torso [N s]"),
    "push_duration": ("push.duration_s", "push duration [s]"),
    "push_direction": ("push.direction", "push direction X,Y,Z in the world (default -1,0,0)"),
}
"""The perturbation flags of ``armswing jump``: each sets one field of the run's
:class:`~armswing.experiment.perturbations.Perturbations` (the ``[perturbation]`` table)."""


def _number_or_event(text: str) -> str | float:
    try:
        return float(text)
    except ValueError:
        return text


def _vector3(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z numbers, got {text!r}") from None
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"expected three numbers X,Y,Z, got {text!r}")
    return values


def add_perturbation_arguments(parser: argparse.ArgumentParser) -> None:
    """The robot-model factor and the perturbations (all off unless given)."""
    group = parser.add_argument_group(
        "robot model and perturbations (off by default; the controller keeps the nominal model)"
    )
    group.add_argument(
        "--arm-mass-scale",
        type=float,
        default=None,
        metavar="K",
        help="arms K times heavier, mass taken from the torso, arm torque limits times K "
        "(planner, controller and simulator alike)",
    )
    kinds: dict[str, Any] = {
        "delay_ticks": int,
        "noise_seed": int,
        "push_at": _number_or_event,
        "push_direction": _vector3,
    }
    for dest, (_, text) in PERTURBATION_OPTIONS.items():
        group.add_argument(
            "--" + dest.replace("_", "-"),
            dest=dest,
            type=kinds.get(dest, float),
            default=None,
            metavar="V",
            help=text,
        )


def perturbation_from_args(base: Perturbations, args: argparse.Namespace) -> Perturbations:
    """``base`` with the perturbation flags given on the command line."""
    table = base.to_dict()
    changed = False
    for dest, (path, _) in PERTURBATION_OPTIONS.items():
        value = getattr(args, dest, None)
        if value is None:
            continue
        changed = True
        *parents, key = path.split(".")
        node = table
        for parent in parents:
            node = node[parent]
        node[key] = list(value) if isinstance(value, tuple) else value
    return Perturbations.from_table(table, "command line") if changed else base


def config_from_args(args: argparse.Namespace) -> JumpConfig:
    """The run's config: ``--config`` (or the defaults), then the command-line overrides.

    Raises:
        ConfigError: The file is missing or malformed, or a value is out of range (for
            instance a negative or non-finite height), named in one line.
    """
    base = load_jump_config(args.config) if args.config is not None else JumpConfig()
    overrides: dict[str, Any] = {
        "scenario": ARMS_TO_SCENARIO[args.arms] if args.arms is not None else None,
        **height_overrides(args.height),
        "distance_m": args.distance,
        "robot": args.robot,
        "ground_height_m": args.ground_height,
        "landing_step_m": args.landing_step,
        "controller": args.controller,
        "planner": args.planner,
        "arm_mass_scale": getattr(args, "arm_mass_scale", None),
        "perturbation": perturbation_from_args(base.perturbation, args),
        "jump_count": getattr(args, "count", None),
        "replan_mode": getattr(args, "replan", None),
    }
    if args.extra:
        overrides["controller_switches"] = {
            **base.controller_switches,
            **parse_switches(args.extra),
        }
    return base.with_overrides(**overrides)  # JumpConfig checks every value


def parse_switches(items: list[str]) -> dict[str, bool]:
    """``["flight_posture=off", ...]`` -> ``{"flight_posture": False, ...}``, checked by name."""
    out: dict[str, bool] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or value not in ("on", "off"):
            raise ConfigError(f"--extra expects NAME=on or NAME=off, got {item!r}")
        if name not in EXTRA_TASKS:
            raise ConfigError(
                f"--extra: unknown extra task {name!r}; known ones are {', '.join(EXTRA_TASKS)}"
            )
        out[name] = value == "on"
    return out


def check_out_dir(out: Path, force: bool = False) -> None:
    """Refuse an ``--out`` that is a file, or a directory holding what a jump did not write."""
    from armswing.experiment.run_files import RUN_OUTPUTS

    check_output_dir(out, "jump", RUN_OUTPUTS, force)


def summary_line(metadata: dict[str, Any], out: Path) -> str:
    """The one-line summary of a finished run, from its ``run.json`` metadata."""
    result = metadata["result"]
    rest = result["time_to_rest_s"]
    rest_text = f"rest {rest:.3f} s after touch-down" if rest is not None else "not at rest"
    rtf = result.get("real_time_factor")
    rtf_text = f"{rtf:.2f}" if rtf is not None else "n/a"
    return (
        f"{metadata['scenario']} jump: height {result['height_m']:.4f} m, "
        f"distance {result['distance_m']:.4f} m, {rest_text}, "
        f"fell {'yes' if result['fell'] else 'no'} (end: {result['end']}), "
        f"status {status_of(result)}, "
        f"real-time factor {rtf_text} -> {out}"
    )


def replan_text(replan: dict[str, Any], mode: str) -> str:
    """``replan W ms of B ms (STATUS)``; a replan past its budget says so, and in
    ``deterministic`` mode that the budget was not enforced (the plan was used)."""
    wall_ms, budget_ms = replan["wall_s"] * 1e3, replan["budget_s"] * 1e3
    text = f"replan {wall_ms:.0f} ms of {budget_ms:.0f} ms"
    over = replan["wall_s"] > replan["budget_s"]
    if replan["status"] == "failed" or not over:
        return f"{text} ({replan['status']})"
    if mode == "deterministic":
        return f"{text}: over budget (not enforced: deterministic mode)"
    return f"{text}: over budget (the robot landed to rest)"


def series_lines(metadata: dict[str, Any]) -> list[str]:
    """One line per jump of a series (empty for a single jump)."""
    series = metadata.get("series")
    if not series:
        return []
    mode = (metadata.get("config") or {}).get("replan_mode", "deterministic")
    lines = []
    for j in series["jumps"]:
        replan = j.get("replan")
        plan_text = f", {replan_text(replan, mode)}" if replan else ""
        lines.append(
            f"  jump {j['jump']}: height {j['height_m']:.3f} m (target {j.get('target_height_m', float('nan')):.3f}), "
            f"distance {j['distance_m']:.3f} m (target {j.get('target_distance_m', float('nan')):.3f}), "
            f"HDMA {j['hdma_m_per_s']:.3f} m/s{plan_text}"
        )
    if series["fallback"]:
        lines.append("  a replan gave no plan: the robot landed to rest on the current plan")
    return lines


def run(args: argparse.Namespace) -> int:
    from armswing.experiment import runner as jump_run
    from armswing.experiment.progress import ProgressBar
    from armswing.wbc.warmup import ensure_compiled

    config = config_from_args(args)
    out = Path(args.out)
    check_out_dir(out, args.force)
    if args.viewer:
        require_display("--viewer", "use --video for a headless recording instead")
    if not args.quiet:
        ensure_compiled(lambda line: print(line, file=sys.stderr, flush=True))
    runner = jump_run.make_run(config)
    bar = ProgressBar(f"jump {config.scenario}", quiet=args.quiet)
    try:
        outcome = _run_with_viewer(runner, bar) if args.viewer else runner.run(bar)
    finally:
        bar.close()
    jump_run.save_outcome(outcome, out, video=args.video)
    print(summary_line(outcome.metadata, out))
    for line in series_lines(outcome.metadata):
        print(line)
    failure = failure_line(outcome.metadata)
    if failure is not None:
        print(f"armswing {getattr(args, 'command', 'jump')}: {failure}", file=sys.stderr)
        return exit_code(outcome.metadata)
    return 0


EXIT_FAILED_JUMP = EXIT_CODES[FELL]
"""Exit code of a jump whose robot fell or never took off (its outputs are written)."""
EXIT_NOT_AT_REST = EXIT_CODES[NOT_AT_REST]
"""Exit code of a jump that did not come to rest before its time-out."""
EXIT_OFF_TARGET = EXIT_CODES[OFF_TARGET]
"""Exit code of a jump that came to rest farther than ``landing_tolerance_m`` from its target."""

EXIT_TEXT = (
    "exit codes: 0 the jump is ok; 2 bad input (nothing simulated); and, with the outputs "
    "written and one line naming the status on stderr: 3 fell or no take-off, 4 not at "
    "rest before the time-out, 5 at rest but off target (farther than landing_tolerance_m); "
    "run.json's result.status says which (precedence fell > no_takeoff > not_at_rest > "
    "off_target > ok)"
)
"""The exit codes of ``armswing jump`` and ``armswing hop`` (their ``--help`` epilog)."""
EXAMPLE = f"{EXAMPLE}\n\n{textwrap.fill(EXIT_TEXT, 88)}"


def exit_code(metadata: dict[str, Any]) -> int:
    """The exit code of a finished run, from its status (:data:`EXIT_CODES`)."""
    return EXIT_CODES[status_of(metadata["result"])]


def failure_line(metadata: dict[str, Any]) -> str | None:
    """One line naming a failed run's status and why (fell, no take-off, not at rest, off
    target), None for a jump that worked."""
    return status_message(metadata["result"])


def _run_with_viewer(runner: JumpRun, bar: ProgressBar) -> JumpOutcome:
    """Run with MuJoCo's passive viewer synchronised at each progress call (every 50 ticks)."""
    import mujoco.viewer

    sim = runner.sim
    if not isinstance(sim, MujocoBackend):
        raise SimulationError("the live viewer needs the MuJoCo backend")
    model, data = sim.model, sim.data
    with mujoco.viewer.launch_passive(model, data) as viewer:

        def progress(time_s: float, expected_end_s: float, phase: str) -> None:
            bar(time_s, expected_end_s, phase)
            if viewer.is_running():
                viewer.sync()

        outcome = runner.run(progress)
        print("jump finished; close the viewer window to go on", file=sys.stderr)
        while viewer.is_running():
            viewer.sync()
            time.sleep(VIEWER_IDLE_S)
    return outcome
