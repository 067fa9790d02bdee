"""A short synthetic motion of Purple for the rendering tests: no physics, just poses."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from armswing.robot.mujoco_model import build_mujoco_model, mujoco_state_from_pin
from armswing.robot.robot import Robot

MOTION_DURATION_S = 1.0
MOTION_RATE_HZ = 100.0
LIFT_M = 0.15  # base raised by this much mid-motion, like a jump's flight
FORWARD_M = 0.1  # base moved forward (+x) by this much over the motion


@dataclass(frozen=True)
class Motion:
    """MuJoCo qpos frames (n, nq), their times (n,) [s] and the base height (n,) [m]."""

    qpos_frames: np.ndarray
    times_s: np.ndarray
    base_z_m: np.ndarray


def crouch_and_lift(robot: Robot) -> Motion:
    """Stand -> crouch -> stand while the base rises by LIFT_M and moves FORWARD_M."""
    model, imap = build_mujoco_model(robot)
    q_stand = robot.posture("standing")
    q_crouch = robot.posture("crouch")
    times_s = np.arange(0.0, MOTION_DURATION_S + 1e-9, 1.0 / MOTION_RATE_HZ)
    phase = times_s / MOTION_DURATION_S
    frames = []
    for s in phase:
        blend = 0.5 - 0.5 * np.cos(2.0 * np.pi * s)  # 0 -> 1 (crouch) -> 0
        q = (1.0 - blend) * q_stand + blend * q_crouch
        q[3:7] /= np.linalg.norm(q[3:7])
        q[0] += FORWARD_M * s
        q[2] += LIFT_M * np.sin(np.pi * s) ** 2
        qpos, _ = mujoco_state_from_pin(imap, q, np.zeros(robot.model.nv), model.nq, model.nv)
        frames.append(qpos)
    qpos_frames = np.array(frames)
    return Motion(qpos_frames, times_s, qpos_frames[:, imap.free_qpos_adr + 2].copy())


@pytest.fixture(scope="session")
def motion(purple: Robot) -> Motion:
    return crouch_and_lift(purple)
