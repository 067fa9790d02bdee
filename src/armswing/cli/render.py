"""``armswing render``: the video and filmstrip of a logged jump, without simulating again.

    armswing render DIR [--slowmo K]

reads ``DIR/log.parquet`` and ``DIR/run.json`` (written by ``armswing jump`` or
``armswing compare``), maps the logged configurations to MuJoCo (as ``armswing replay``
does) and writes ``DIR/jump.mp4`` (real time; with ``--slowmo K``, ``K`` times slower,
``DIR/jump_slowmo{K}.mp4`` beside it: :func:`video_name`) and ``DIR/filmstrip.png``
(Fig. 3), each written to a temporary file and renamed into place. Needs no display
(offscreen rendering).
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

import numpy as np

from armswing.errors import ConfigError, OutputError
from armswing.experiment.run_log import add_run_dir_argument
from armswing.outputs import check_writable, writable_error

EXAMPLE = "example: armswing render out/compare/armswing/AS --slowmo 4"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_run_dir_argument(parser)
    parser.add_argument(
        "--slowmo",
        type=float,
        default=1.0,
        metavar="K",
        help="the video is K times slower than real time, written as jump_slowmoK.mp4 beside "
        "the real-time jump.mp4 (1: real time, jump.mp4)",
    )
    parser.add_argument("--no-video", action="store_true", help="only the filmstrip")
    parser.add_argument("--quiet", action="store_true", help="print nothing on success")


def video_name(slowmo: float) -> str:
    """The video's file name: ``jump.mp4`` in real time, else ``jump_slowmo{K}.mp4``
    (``K`` as ``%g``: 4 -> ``jump_slowmo4.mp4``, 2.5 -> ``jump_slowmo2.5.mp4``)."""
    return "jump.mp4" if slowmo == 1.0 else f"jump_slowmo{slowmo:g}.mp4"


def run(args: argparse.Namespace) -> int:
    from armswing.cli.replay import qpos_frames_from_log
    from armswing.experiment.key_frames import key_times_from_log
    from armswing.experiment.run_log import load_run
    from armswing.render import render_filmstrip, render_video
    from armswing.robot.mujoco_model import build_mujoco_model
    from armswing.robot.robot import load_robot

    if not (math.isfinite(args.slowmo) and args.slowmo >= 1.0):
        raise ConfigError(f"--slowmo must be a finite number >= 1, got {args.slowmo}")
    run_dir = Path(args.run_dir)
    run_log = load_run(run_dir)  # one-line errors for a missing or bad DIR
    check_writable(run_dir)  # before rendering
    robot = load_robot((run_log.metadata.get("config") or {}).get("robot"))
    model, imap = build_mujoco_model(robot)
    frames = qpos_frames_from_log(run_log.columns, robot.joint_names, imap, model.nq, model.nv)
    times_s = np.asarray(run_log.columns["time_s"], dtype=float)
    keys = key_times_from_log(times_s, run_log.columns["phase"], run_log.columns["com_z_m"])
    written = []
    try:
        outputs = [("filmstrip.png", lambda p: render_filmstrip(robot, frames, times_s, keys, p))]
        if not args.no_video:
            slow = times_s[0] + (times_s - times_s[0]) * args.slowmo
            video = video_name(args.slowmo)
            outputs.append((video, lambda p: render_video(robot, frames, slow, p)))
        for name, draw in outputs:
            final = run_dir / name
            tmp = run_dir / f".{name}.tmp{final.suffix}"
            draw(tmp)
            os.replace(tmp, final)
            written.append(final)
    except OSError as e:
        raise OutputError(writable_error(run_dir, e)) from None
    if not args.quiet:
        print("wrote " + " and ".join(str(p) for p in written))
    return 0
