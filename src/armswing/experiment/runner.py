"""Run a config: the closed loop it needs (one jump, or a jump series when it has several
targets) and the run directory it writes.

The loops live below this module (:class:`~armswing.experiment.run.JumpRun`,
:class:`~armswing.experiment.series.SeriesRun`, a run with its series hooks filled in);
this one picks between them, so that the run never imports the series.
"""

from __future__ import annotations

import json
from pathlib import Path

from armswing import __version__
from armswing.experiment.config import JumpConfig
from armswing.experiment.log import LOG_FILE, META_FILE
from armswing.experiment.run import JumpOutcome, JumpRun, Progress
from armswing.experiment.run_files import save_outcome
from armswing.experiment.series import SeriesRun


def make_run(config: JumpConfig, check_residuals: bool = False) -> JumpRun:
    """The closed loop of ``config``: one jump, or a jump series when it has several
    targets (:class:`~armswing.experiment.series.SeriesRun`)."""
    if config.is_series:
        return SeriesRun(config, check_residuals=check_residuals)
    return JumpRun(config, check_residuals=check_residuals)


def run_jump(config: JumpConfig, progress: Progress | None = None) -> JumpOutcome:
    """Plan and simulate one jump (or a jump series, :func:`make_run`)."""
    return make_run(config).run(progress)


def run_jump_to_dir(
    scenario: str,
    out_dir: Path,
    robot_config: str | None = None,
    height_m: float = 0.15,
    distance_m: float = 0.10,
    video: bool = False,
    progress: Progress | None = None,
) -> Path:
    """Run one scenario into ``out_dir``, reusing a run already there with the same config."""
    config = JumpConfig(
        scenario=scenario, height_m=height_m, distance_m=distance_m, robot=robot_config
    )
    return run_config_to_dir(config, out_dir, video, progress)[0]


def run_config_to_dir(
    config: JumpConfig, out_dir: Path, video: bool = False, progress: Progress | None = None
) -> tuple[Path, bool]:
    """Run ``config`` into ``out_dir`` unless a run with the same config is there.

    Returns:
        The directory, and whether an existing run was reused.
    """
    out_dir = Path(out_dir)
    if _reusable(out_dir, config, video):
        return out_dir, True
    outcome = run_jump(config, progress)
    save_outcome(outcome, out_dir, video=video)
    return out_dir, False


def _reusable(out_dir: Path, config: JumpConfig, video: bool) -> bool:
    run_json = out_dir / META_FILE
    if not (run_json.is_file() and (out_dir / LOG_FILE).is_file()):
        return False
    if video and not (out_dir / "jump.mp4").is_file():
        return False
    try:
        meta = json.loads(run_json.read_text())
    except (OSError, json.JSONDecodeError):
        return False
    return bool(
        meta.get("config") == config.to_dict() and meta.get("armswing_version") == __version__
    )


__all__ = [
    "make_run",
    "run_config_to_dir",
    "run_jump",
    "run_jump_to_dir",
    "save_outcome",
]
