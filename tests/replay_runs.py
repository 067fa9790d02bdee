"""A short logged run of Purple without a simulation, for the commands that read a run
directory (``replay``, ``render``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from armswing.evaluation.synthetic import SyntheticJump, make_synthetic_run
from armswing.experiment.run_log import Run, write_run
from armswing.robot.robot import Robot

SHORT_JUMP = SyntheticJump(
    stand_s=0.05, crouch_s=0.1, stance_s=0.1, flight_s=0.3, landing_s=0.2, dt_s=0.002
)


def purple_replay_run(run_dir: Path, purple: Robot) -> Path:
    """A short logged run of Purple: the synthetic jump's CoM path carried by Purple's
    standing posture (base follows the CoM), the shoulders swinging; every column a
    replay reads (docs/log-format.md)."""
    run = make_synthetic_run(SHORT_JUMP)
    columns = dict(run.columns)
    t = np.asarray(columns["time_s"])
    com = np.column_stack([columns[f"com_{a}_m"] for a in "xyz"])
    q_stand = purple.posture("standing")
    columns["base_x_m"] = q_stand[0] + com[:, 0] - com[0, 0]
    columns["base_y_m"] = np.full(len(t), q_stand[1])
    columns["base_z_m"] = q_stand[2] + com[:, 2] - com[0, 2]
    for i, name in enumerate(("base_qx", "base_qy", "base_qz", "base_qw")):
        columns[name] = np.full(len(t), q_stand[3 + i])
    swing = np.sin(np.pi * (t - t[0]) / (t[-1] - t[0]))
    for i, joint in enumerate(purple.joint_names):
        angle = np.full(len(t), q_stand[7 + i])
        if joint in purple.config.swing_joints:
            angle = angle - 1.2 * swing
        columns[f"q_{joint}_rad"] = angle
    write_run(Run(columns=columns, metadata=run.metadata), run_dir)
    return run_dir
