"""A run's directory: ``log.parquet``, ``run.json``, ``timing.json`` (and ``jump.mp4``,
``filmstrip.png``), written atomically from a :class:`~armswing.experiment.run.JumpOutcome`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from armswing.experiment.log import LOG_FILE, META_FILE, dumps_json, write_log_files
from armswing.experiment.run import JumpOutcome
from armswing.outputs import atomic_directory
from armswing.robot.robot import load_robot


def save_outcome(outcome: JumpOutcome, out_dir: Path, video: bool = False) -> Path:
    """Write ``log.parquet``, ``run.json`` (and ``jump.mp4``, ``filmstrip.png``) atomically."""
    out_dir = Path(out_dir)
    with atomic_directory(out_dir) as tmp:
        metadata = dict(outcome.metadata)
        # Wall-clock figures are not part of the reproducible record.
        write_log_files(tmp, outcome.log.to_table(), _without_timing(metadata))
        (tmp / "timing.json").write_text(dumps_json(_timing(metadata)))
        if video:
            _render(outcome, tmp)
    return out_dir


TIMING_KEYS = ("wall_s", "real_time_factor")
RUN_OUTPUTS = (
    LOG_FILE,
    META_FILE,
    "timing.json",
    "jump.mp4",
    "jump_slowmo*.mp4",  # armswing render --slowmo K
    "filmstrip.png",
)
"""The entries of a run directory (what ``--out`` of ``armswing jump`` may already hold)."""


def _without_timing(metadata: dict[str, Any]) -> dict[str, Any]:
    """``metadata`` without wall-clock figures (they go to ``timing.json``), so that the same
    config gives the same ``run.json`` byte for byte."""
    out = dict(metadata)
    out["result"] = {k: v for k, v in metadata["result"].items() if k not in TIMING_KEYS}
    plan = dict(metadata["plan"])
    plan["solver"] = {
        phase: {k: v for k, v in stats.items() if k not in TIMING_KEYS}
        if isinstance(stats, dict)
        else stats
        for phase, stats in plan.get("solver", {}).items()
    }
    out["plan"] = plan
    return out


def _timing(metadata: dict[str, Any]) -> dict[str, Any]:
    planner = {
        phase: stats.get("wall_s")
        for phase, stats in metadata["plan"].get("solver", {}).items()
        if isinstance(stats, dict)
    }
    return {**{k: metadata["result"][k] for k in TIMING_KEYS}, "planner_wall_s": planner}


def _render(outcome: JumpOutcome, directory: Path) -> None:
    from armswing.experiment.key_frames import key_times_from_log
    from armswing.render import render_filmstrip, render_video

    robot = load_robot(outcome.metadata["config"]["robot"])
    times = outcome.times_s
    render_video(robot, outcome.qpos_frames, times, directory / "jump.mp4")
    keys = key_times_from_log(times, outcome.log.column("phase"), outcome.log.column("com_z_m"))
    render_filmstrip(robot, outcome.qpos_frames, times, keys, directory / "filmstrip.png")


__all__ = ["RUN_OUTPUTS", "save_outcome"]
