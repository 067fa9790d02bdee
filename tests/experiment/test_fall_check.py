"""The fall check (armswing.experiment.phase_events.fall_record): its shortcut for a clearly
upright, high robot decides as the full check (the torso tilt's arccos and the CoM height)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pinocchio as pin

from armswing.experiment.config import JumpConfig
from armswing.experiment.phase_events import FELL_COM_FRACTION, FELL_TILT_RAD, fall_record
from armswing.experiment.tick_log import torso_tilt_rad
from armswing.robot.robot import Robot
from armswing.wbc import RobotState


def test_fall_record_is_the_full_check_around_its_thresholds(purple: Robot) -> None:
    standing = purple.posture("standing")
    state = RobotState(purple).update(standing, np.zeros(purple.nv))
    standing_com = state.com_position_in_world_m.copy()
    ctx = SimpleNamespace(config=JumpConfig(), state=state, standing_com_m=standing_com)
    lowest = FELL_COM_FRACTION * standing_com[2]
    tilts = [*np.linspace(0.0, 1.5, 31), *(FELL_TILT_RAD + np.linspace(-2e-3, 2e-3, 81))]
    drops = [0.0, standing_com[2] - lowest - 1e-6, standing_com[2] - lowest + 1e-6]
    decided = {True: 0, False: 0}
    for tilt in tilts:
        for drop in drops:
            q = standing.copy()
            q[2] -= drop
            q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.0, tilt, 0.0)).coeffs()
            state.update(q, np.zeros(purple.nv))
            height = state.com_position_in_world_m[2]
            fell = torso_tilt_rad(state) > FELL_TILT_RAD or height < lowest
            record = fall_record(ctx, 1.0, "landing")  # type: ignore[arg-type]
            assert (record is not None) == fell, (tilt, drop)
            decided[fell] += 1
            if record is not None:
                assert record["torso_tilt_rad"] == torso_tilt_rad(state)
    assert decided[True] > 0 and decided[False] > 0
