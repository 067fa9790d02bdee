"""One tick's row of a jump's log (:class:`~armswing.experiment.log.LogWriter`), and the
torso's tilt and pitch it and the fall check read from the state."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from armswing.experiment.log import LogWriter
from armswing.robot.actuator import ActuatorModel
from armswing.robot.info import (
    ANGULAR_PITCH_ROW,
    ANGULAR_ROLL_ROW,
    ANGULAR_YAW_ROW,
    BASE_NQ,
    BASE_Q,
    JOINTS_Q,
    JOINTS_V,
)
from armswing.sim.backend import Observation
from armswing.wbc import SOLVED_STATUSES, References, RobotState


def _torso_rotation(state: RobotState) -> np.ndarray:
    """(3, 3) the torso frame's rotation to world (read from the state's frame placements)."""
    return state.frame_placement_in_world(state.robot.torso_frame_id).rotation


def torso_tilt_rad(state: RobotState) -> float:
    """Angle between the torso's z axis and the world's vertical [rad]."""
    cos_tilt = _torso_rotation(state)[2, 2]
    return float(np.arccos(min(max(cos_tilt, -1.0), 1.0)))


def torso_pitch_rad(state: RobotState) -> float:
    """Pitch of the torso about the world y axis [rad] (its z axis in the x-z plane)."""
    R = _torso_rotation(state)
    return float(np.arctan2(R[0, 2], R[2, 2]))


def log_tick(
    log: LogWriter,
    state: RobotState,
    actuators: ActuatorModel,
    foot_frame_ids: Sequence[int],
    phase: str,
    obs: Observation,
    contacts: tuple[bool, bool],
    tau_cmd: np.ndarray,
    tau_sent: np.ndarray,
    qdd_cmd: np.ndarray,
    refs: References,
    theta_ref: float,
    momentum_ref: float,
    hg_rate: float,
    status: str,
) -> None:
    """Write this tick's row: the true ``state``, the observation, the command (``tau_sent``
    through ``actuators`` gives the applied torque), the references and the solver's status."""
    row = log.row
    values = row.values
    values[row.time_s] = obs.time_s
    row.com[:3] = state.com_position_in_world_m
    row.com[3:] = state.com_velocity_in_world_m_s
    values[row.hg_pitch_n_m_s] = state.centroidal_momentum[ANGULAR_PITCH_ROW]
    values[row.hg_pitch_rate_n_m] = hg_rate
    values[row.hg_roll_n_m_s] = state.centroidal_momentum[ANGULAR_ROLL_ROW]
    values[row.hg_yaw_n_m_s] = state.centroidal_momentum[ANGULAR_YAW_ROW]
    row.base[BASE_Q] = obs.q[BASE_Q]
    row.base[BASE_NQ] = torso_pitch_rad(state)
    joints = row.joints  # per joint: q, qd, tau_cmd, tau, qdd_cmd
    joints[:, 0] = obs.q[JOINTS_Q]
    joints[:, 1] = obs.v[JOINTS_V]
    joints[:, 2] = tau_cmd
    # The applied torque of this row is what the motors give for this row's command
    # over the next step (the backend applies the actuator model at these speeds).
    joints[:, 3] = actuators.apply(tau_sent, obs.v[JOINTS_V])
    joints[:, 4] = qdd_cmd[JOINTS_V]
    feet = row.feet  # per foot: grf xyz, sole origin xyz, contact
    feet[:, :3] = obs.foot_wrenches_in_world[:, :3]
    for i, frame_id in enumerate(foot_frame_ids):
        feet[i, 3:6] = state.frame_placement_in_world(frame_id).translation
    feet[:, 6] = contacts
    com_ref = refs.com
    if com_ref is not None:
        row.refs[0] = com_ref.position_m[0]
        row.refs[1] = com_ref.position_m[2]
        row.refs[2] = com_ref.velocity_m_s[0]
        row.refs[3] = com_ref.velocity_m_s[2]
    else:
        row.refs[:4] = np.nan
    row.refs[4] = momentum_ref
    row.refs[5] = theta_ref
    values[row.fallback] = status not in SOLVED_STATUSES
    log.append_row(row, phase, "ok" if status == "optimal" else status)
