"""One tick's row of a jump's log (:class:`~armswing.experiment.log.LogWriter`), and the
torso's tilt and pitch it and the fall check read from the state."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np

from armswing.experiment.log import LogWriter
from armswing.robot.actuator import ActuatorModel, torque_bounds_at
from armswing.robot.info import BASE_NQ, BASE_NV
from armswing.sim.backend import Observation
from armswing.wbc import SOLVED_STATUSES, References, RobotState

_NAN3 = np.full(3, math.nan)
"""The CoM reference's entries logged when a tick has none."""


def _torso_rotation(state: RobotState) -> np.ndarray:
    """(3, 3) the torso frame's rotation to world (read from the state's frame placements)."""
    return state.frame_rotation_to_world(state.robot.torso_frame_id)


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
    through ``actuators`` gives the applied torque), the references and the solver's status.

    The values go straight into the log's preallocated column ``log.n`` in one compiled
    pass (:func:`write_tick_row`; the row's layout is :class:`~armswing.experiment.log.LogRow`'s),
    which reads the soles' positions from the state's placements and the CoM reference's
    components from its arrays; only the torso pitch and the two strings are read here.
    """
    com_ref = refs.com
    com_ref_m, com_ref_m_s = (
        (com_ref.position_m, com_ref.velocity_m_s) if com_ref is not None else (_NAN3, _NAN3)
    )
    left, right = foot_frame_ids
    R = state.frame_rotation_to_world(state.robot.torso_frame_id)  # torso_pitch_rad's
    write_tick_row(
        log.numeric_columns,
        log.next_index(),
        log.row_layout,
        obs.time_s,
        state.com_position_in_world_m,
        state.centroidal_momentum,
        state.inverse_mass_1_kg,
        hg_rate,
        obs.q,
        obs.v,
        tau_cmd,
        tau_sent,
        actuators.peak_torque_nm,
        actuators.no_load_speed_rad_s,
        actuators.slope_span_rad_s,
        actuators.config.braking_full_torque,
        qdd_cmd,
        float(np.arctan2(R[0, 2], R[2, 2])),
        obs.foot_wrenches_in_world,
        state.frame_placement_rows,
        left,
        right,
        contacts[0],
        contacts[1],
        com_ref_m,
        com_ref_m_s,
        momentum_ref,
        theta_ref,
        status not in SOLVED_STATUSES,
    )
    log.append_strings(phase, "ok" if status == "optimal" else status)


@numba.njit(cache=True, nogil=True)
def write_tick_row(
    numeric: np.ndarray,
    i: int,
    layout: np.ndarray,
    time_s: float,
    com_m: np.ndarray,
    momentum: np.ndarray,
    inverse_mass_1_kg: float,
    hg_rate: float,
    q: np.ndarray,
    v: np.ndarray,
    tau_cmd: np.ndarray,
    tau_sent: np.ndarray,
    peak: np.ndarray,
    no_load: np.ndarray,
    slope_span: np.ndarray,
    braking_full_torque: bool,
    qdd_cmd: np.ndarray,
    torso_pitch: float,
    wrenches: np.ndarray,
    placement_rows: np.ndarray,
    left_frame: int,
    right_frame: int,
    contact_left: bool,
    contact_right: bool,
    ref_com_m: np.ndarray,
    ref_com_m_s: np.ndarray,
    ref_momentum: float,
    ref_theta: float,
    fallback: bool,
) -> None:
    """One tick's float and bool columns into column ``i`` of ``numeric`` (n_columns, capacity),
    at the rows ``layout`` gives (:attr:`~armswing.experiment.log.LogWriter.row_layout`):
    the values :func:`log_tick` logs, and the applied torque, the actuator model
    (:meth:`~armswing.robot.actuator.ActuatorModel.apply`) of ``tau_sent`` at the joint
    speeds ``v[6:]``. The CoM velocity is the linear momentum times the inverse mass, the
    product :attr:`~armswing.wbc.state.RobotState.com_velocity_in_world_m_s` makes (the
    log needs no array of it). The soles' positions are the translations of the frames
    ``left_frame`` and ``right_frame`` in ``placement_rows``
    (:attr:`~armswing.wbc.state.RobotState.frame_placement_rows`), the CoM reference's x
    and z (position, velocity) entries 0 and 2 of ``ref_com_m`` and ``ref_com_m_s``."""
    numeric[layout[0], i] = time_s
    com = layout[1]
    for k in range(3):
        numeric[com + k, i] = com_m[k]
        numeric[com + 3 + k, i] = momentum[k] * inverse_mass_1_kg  # the state's CoM velocity
    numeric[layout[2], i] = momentum[4]  # pitch
    numeric[layout[3], i] = hg_rate
    numeric[layout[4], i] = momentum[3]  # roll
    numeric[layout[5], i] = momentum[5]  # yaw
    base = layout[6]
    for k in range(BASE_NQ):
        numeric[base + k, i] = q[k]
    numeric[base + BASE_NQ, i] = torso_pitch
    joints = layout[7]
    for j in range(peak.shape[0]):
        row = joints + 5 * j
        w = v[BASE_NV + j]
        numeric[row, i] = q[BASE_NQ + j]
        numeric[row + 1, i] = w
        numeric[row + 2, i] = tau_cmd[j]
        lower, upper = torque_bounds_at(w, peak[j], no_load[j], slope_span[j], braking_full_torque)
        numeric[row + 3, i] = min(max(tau_sent[j], lower), upper)
        numeric[row + 4, i] = qdd_cmd[BASE_NV + j]
    feet = layout[8]
    for k in range(3):
        numeric[feet + k, i] = wrenches[0, k]
        numeric[feet + 3 + k, i] = placement_rows[left_frame, 9 + k]
        numeric[feet + 7 + k, i] = wrenches[1, k]
        numeric[feet + 10 + k, i] = placement_rows[right_frame, 9 + k]
    numeric[feet + 6, i] = 1.0 if contact_left else 0.0
    numeric[feet + 13, i] = 1.0 if contact_right else 0.0
    refs = layout[9]
    numeric[refs, i] = ref_com_m[0]
    numeric[refs + 1, i] = ref_com_m[2]
    numeric[refs + 2, i] = ref_com_m_s[0]
    numeric[refs + 3, i] = ref_com_m_s[2]
    numeric[refs + 4, i] = ref_momentum
    numeric[refs + 5, i] = ref_theta
    numeric[layout[10], i] = 1.0 if fallback else 0.0
