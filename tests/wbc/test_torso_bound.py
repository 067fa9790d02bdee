"""The push-off's torso pitch bound (docs/paper-notes.md, "Torso pitch bound in the push-off").

A torso-level task (eqs. 32-34) that weighs nothing within the bound and pulls the pitch
back to it beyond: checked on a pitched state (weight, reference at the bound, the sign of
the commanded angular acceleration), and in closed loop (a 0.15 rad bound holds Purple's
push-off pitch well below the 0.29 rad it reaches unbounded; the default 0.35 rad never
acts on Purple's nominal jump, whose logs stay those of the phase without it).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from armswing.experiment.config import JumpConfig
from armswing.experiment.run import JumpRun
from armswing.robot.robot import Robot
from armswing.wbc.config import TorsoBoundGains, WbcConfig
from armswing.wbc.controllers import JumpingController
from armswing.wbc.state import RobotState
from armswing.wbc.tasks import TorsoPitchBoundTask
from default_jumps import DEFAULT_JUMPS_GROUP, default_jump

GAINS = TorsoBoundGains(weight=30.0, kp=200.0, kd=30.0, bound_rad=0.35)


def _pitched(robot: Robot, pitch_rad: float, rate_rad_s: float) -> RobotState:
    """Purple standing with its base turned ``pitch_rad`` about world y, turning at
    ``rate_rad_s`` (the torso is rigid on the base)."""
    q = robot.posture("standing").copy()
    q[3:7] = pin.Quaternion(pin.utils.rpyToMatrix(0.0, pitch_rad, 0.0)).coeffs()
    v = np.zeros(robot.nv)
    v[4] = rate_rad_s  # base angular velocity (local frame), about y
    return RobotState(robot, q, v)


@pytest.mark.parametrize("pitch_rad", [0.5, -0.5])
def test_beyond_the_bound_it_pulls_back_to_it(purple: Robot, pitch_rad: float) -> None:
    task = TorsoPitchBoundTask(GAINS, purple.torso_frame_id)
    rate = 2.0 * np.sign(pitch_rad)  # still pitching outwards
    state = _pitched(purple, pitch_rad, rate)
    task.update(state)
    assert task.active and task.gains.weight == 30.0 and task.active_ticks == 1
    assert TorsoPitchBoundTask.pitch_rad(task.rotation_to_world) == pytest.approx(
        np.copysign(0.35, pitch_rad), abs=1e-12
    )
    # eq. (34) about y: kp (bound - pitch) + kd (0 - rate), back towards the bound
    expected = 200.0 * (np.copysign(0.35, pitch_rad) - pitch_rad) - 30.0 * rate
    a_c = task.commanded_acceleration(state)
    assert a_c[1] == pytest.approx(expected, rel=1e-9)
    assert np.sign(a_c[1]) == -np.sign(pitch_rad)


def test_within_the_bound_it_weighs_nothing(purple: Robot) -> None:
    task = TorsoPitchBoundTask(GAINS, purple.torso_frame_id)
    task.update(_pitched(purple, 0.5, 0.0))
    task.update(_pitched(purple, 0.3, -4.0))
    assert not task.active and task.gains.weight == 0.0 and task.active_ticks == 1
    hessian, gradient = np.zeros((purple.nv, purple.nv)), np.zeros(purple.nv)
    task.add_cost(_pitched(purple, 0.3, -4.0), hessian, gradient)
    assert not hessian.any() and not gradient.any()


def test_the_armswing_push_off_holds_it_and_the_paper_does_not(purple: Robot) -> None:
    ours = JumpingController(purple)
    assert isinstance(ours.torso_bound, TorsoPitchBoundTask)
    assert ours.torso_bound.bound_rad == WbcConfig().torso_bound.bound_rad
    from armswing.wbc.profiles import ControllerProfile

    paper = JumpingController(purple, profile=ControllerProfile.named("paper"))
    assert paper.torso_bound is None and "torso_bound" not in paper.task_names


@pytest.mark.xdist_group(DEFAULT_JUMPS_GROUP)
def test_a_tight_bound_holds_the_push_off_pitch() -> None:
    nominal = default_jump("armswing", "AS")
    phase = nominal.log.column("phase")
    free_pitch = np.abs(nominal.log.column("torso_pitch_rad")[phase == "jumping"]).max()
    assert nominal.metadata["result"]["torso_bound_ticks"] == 0  # 0.35 rad: never reached
    assert 0.27 < free_pitch < 0.35
    config = JumpConfig(scenario="AS", wbc={"jumping": {"torso_bound": {"bound_rad": 0.15}}})
    bounded = JumpRun(config).run()
    phase = bounded.log.column("phase")
    pitch = np.abs(bounded.log.column("torso_pitch_rad")[phase == "jumping"]).max()
    assert bounded.metadata["result"]["torso_bound_ticks"] > 0
    assert pitch < 0.25 < free_pitch  # a soft bound: it overshoots, by about 0.06 rad
