"""``armswing replay``: play a logged jump in MuJoCo's viewer, without re-simulating.

    armswing replay DIR [--speed 1.0]
    armswing replay DIR --web [--port 8080] [--screenshot PNG] [--at S]

reads ``DIR/log.parquet`` and ``DIR/run.json`` (written by ``armswing jump``), rebuilds the
MuJoCo model of the run's robot (its floor at the run's height, raised by the landing step
at take-off) and shows the logged configurations at ``--speed`` times real time. The log
stores the configuration in Pinocchio's convention (base position, base quaternion x, y, z, w, joint angles by name);
:func:`qpos_frames_from_log` maps it to MuJoCo ``qpos``. Needs a display.

With ``--web`` it needs none: the run plays in the browser instead
(:func:`armswing.viewer.show.show_replay`: a time slider, a play button and the robot's
frames and CoM), served on ``--port`` until Ctrl-C, or saved once as ``--screenshot``.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path

import mujoco
import numpy as np

from armswing.errors import ConfigError
from armswing.experiment.run_log import add_run_dir_argument
from armswing.robot.info import BASE_NV
from armswing.robot.mujoco_model import IndexMap, mujoco_state_from_pin

VIEWER_FRAME_S = 1.0 / 60.0  # wall-clock period of the viewer's redraws [s]
BASE_COLUMNS = (
    "base_x_m",
    "base_y_m",
    "base_z_m",
    "base_qx",
    "base_qy",
    "base_qz",
    "base_qw",
)  # Pinocchio q[0:7]: base position in world [m], base orientation quaternion (x, y, z, w)


EXAMPLE = "example: armswing replay runs/nas-paper --speed 0.25"
"""Shown under ``--help``."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_run_dir_argument(parser)
    parser.add_argument(
        "--speed",
        type=float,
        default=1.0,
        metavar="X",
        help="playback speed, a multiple of real time (default 1.0)",
    )
    from armswing.viewer.server import add_web_arguments

    web = parser.add_argument_group("in the browser (no display needed)")
    web.add_argument(
        "--web",
        action="store_true",
        help="play the run in the browser (viser) instead of MuJoCo's viewer: prints the URL "
        "and serves until Ctrl-C",
    )
    add_web_arguments(web)
    web.add_argument(
        "--at",
        type=float,
        default=None,
        metavar="S",
        help="with --web: start at this time of the log [s] (default: its first tick)",
    )


def configurations_from_log(
    columns: Mapping[str, np.ndarray], joint_names: Sequence[str]
) -> np.ndarray:
    """The logged Pinocchio configurations ``q`` per tick, (n, 7 + nu).

    ``q = [base_x_m, base_y_m, base_z_m, base_qx, base_qy, base_qz, base_qw, q_<joint>_rad...]``
    with the joints in the order of ``joint_names`` (the robot's ``joint_names``).

    Raises:
        ConfigError: A column is missing.
    """
    names = list(BASE_COLUMNS) + [f"q_{j}_rad" for j in joint_names]
    missing = [c for c in names if c not in columns]
    if missing:
        raise ConfigError(f"the log lacks the configuration column(s) {missing}")
    return np.column_stack([np.asarray(columns[c], dtype=float) for c in names])


def qpos_frames_from_log(
    columns: Mapping[str, np.ndarray],
    joint_names: Sequence[str],
    imap: IndexMap,
    nq_mj: int,
    nv_mj: int,
) -> np.ndarray:
    """MuJoCo ``qpos`` per logged tick, (n, nq_mj), from the log's configuration columns.

    Each row is :func:`~armswing.robot.mujoco_model.mujoco_state_from_pin` of the logged
    ``q`` (:func:`configurations_from_log`); velocities are not needed for a replay.

    Args:
        columns: Log columns by name (each (n,)).
        joint_names: The robot's joint names, in its order.
        imap: Index map of the MuJoCo model the frames are for.
        nq_mj: ``model.nq`` of that model.
        nv_mj: ``model.nv`` of that model.
    """
    q = configurations_from_log(columns, joint_names)
    v = np.zeros(BASE_NV + len(joint_names))
    frames = np.empty((q.shape[0], nq_mj))
    for i, q_i in enumerate(q):
        frames[i], _ = mujoco_state_from_pin(imap, q_i, v, nq_mj, nv_mj)
    return frames


def check_speed(speed: float) -> None:
    if not (math.isfinite(speed) and speed > 0.0):
        raise ConfigError(f"--speed must be a positive finite number, got {speed}")


def run(args: argparse.Namespace) -> int:
    from armswing.cli.jump import require_display
    from armswing.experiment.run_log import load_run
    from armswing.robot.mujoco_model import build_mujoco_model
    from armswing.robot.robot import load_robot

    check_speed(args.speed)
    web = bool(getattr(args, "web", False))
    if not web:
        given = [
            option
            for option, value in (
                ("--screenshot", getattr(args, "screenshot", None)),
                ("--at", getattr(args, "at", None)),
            )
            if value is not None
        ]
        if given:
            raise ConfigError(f"{' and '.join(given)} need{'s' if len(given) == 1 else ''} --web")
    if web and args.at is not None and not math.isfinite(args.at):
        raise ConfigError(f"--at must be a finite time [s], got {args.at}")
    run_log = load_run(Path(args.run_dir))  # one-line errors for a missing or bad DIR
    if not web:
        require_display(
            "replay", f"play it in the browser with 'armswing replay {args.run_dir} --web' instead"
        )
    meta = run_log.metadata
    config = meta.get("config", {})
    robot = load_robot(config.get("robot"))
    times_s = np.asarray(run_log.columns["time_s"], dtype=float)
    takeoff_s = meta.get("result", {}).get("phase_switch_times_s", {}).get("flight")
    floor_m = floor_heights_m(
        times_s,
        float(config.get("ground_height_m", 0.0)),
        float(config.get("landing_step_m", 0.0)),
        takeoff_s,
    )
    if web:
        from armswing.viewer.show import ReplayFrames, show_replay

        frames_web = ReplayFrames(
            q=configurations_from_log(run_log.columns, robot.joint_names),
            times_s=times_s,
            floor_m=floor_m,
            phases=[str(p) for p in run_log.columns.get("phase", [""] * len(times_s))],
        )
        title = f"{meta.get('scenario', 'run')} {Path(args.run_dir).name}"
        show_replay(
            robot,
            frames_web,
            title,
            speed=args.speed,
            host=args.host,
            port=args.port,
            screenshot=args.screenshot,
            at_s=args.at,
        )
        return 0
    model, imap = build_mujoco_model(robot)
    frames = qpos_frames_from_log(run_log.columns, robot.joint_names, imap, model.nq, model.nv)
    data = mujoco.MjData(model)
    _play(model, data, frames, times_s, floor_m, imap.floor_mocap_id, args.speed)
    return 0


def floor_heights_m(
    times_s: np.ndarray, ground_height_m: float, landing_step_m: float, takeoff_s: float | None
) -> np.ndarray:
    """Height of the floor at each tick [m]: it rises by ``landing_step_m`` at take-off."""
    heights = np.full(len(times_s), ground_height_m)
    if takeoff_s is not None:
        heights[times_s >= takeoff_s] += landing_step_m
    return heights


def _play(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    frames: np.ndarray,
    times_s: np.ndarray,
    floor_m: np.ndarray,
    floor_mocap_id: int,
    speed: float,
) -> None:
    """Show ``frames`` at ``speed`` times real time, then hold the last until the window closes."""
    import mujoco.viewer

    elapsed_sim_s = times_s - times_s[0]
    with mujoco.viewer.launch_passive(model, data) as viewer:
        start = time.perf_counter()
        while viewer.is_running():
            target_s = (time.perf_counter() - start) * speed
            index = min(int(np.searchsorted(elapsed_sim_s, target_s)), len(frames) - 1)
            data.qpos[:] = frames[index]
            if floor_mocap_id >= 0:
                data.mocap_pos[floor_mocap_id, 2] = floor_m[index]
            mujoco.mj_forward(model, data)
            viewer.sync()
            time.sleep(VIEWER_FRAME_S)
