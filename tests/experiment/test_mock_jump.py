"""A whole jump's phase machine on the physics-free mock backend (no MuJoCo).

The mock's feet leave the ground at a scripted take-off time and touch it again at a
scripted touch-down time; the robot does not move (the mock integrates no dynamics), so
it is at rest as soon as it lands. The run must still go through every phase in order,
switch at the scripted contacts, hand each phase its controller's tasks, and end at rest.
"""

from __future__ import annotations

import numpy as np
import pytest

from armswing.experiment.config import JumpConfig
from armswing.experiment.run import JumpRun
from armswing.robot.robot import Robot
from armswing.sim.mock_backend import MockBackend
from scripted_flight import scripted_flight

CONFIG = JumpConfig(stand_s=0.02, crouch_s=0.05, settle_s=0.02, rest_dwell_s=0.02)


def test_a_scripted_jump_runs_every_phase_on_the_mock_backend(purple: Robot) -> None:
    plan, takeoff, touchdown, contacts = scripted_flight(CONFIG, purple)
    backend = MockBackend(purple, foot_contacts=contacts)
    outcome = JumpRun(CONFIG, plan=plan, backend=backend).run()
    phase = list(outcome.log.column("phase"))
    order = [p for k, p in enumerate(phase) if k == 0 or p != phase[k - 1]]
    assert order == ["stand", "crouch", "jumping", "flight", "landing"]
    switches = outcome.metadata["result"]["phase_switch_times_s"]
    assert switches["flight"] == pytest.approx(takeoff, abs=1e-9)
    assert switches["landing"] == pytest.approx(touchdown, abs=1e-9)
    assert outcome.metadata["result"]["end"] == "rest"
    assert outcome.metadata["result"]["took_off"] and not outcome.metadata["result"]["fell"]
    # Each phase's QP ran: the flight had no stance rows, so its torques differ from the
    # push-off's; and every torque command reached the backend (through the actuators).
    tau = np.stack([outcome.log.column(f"tau_{j}_nm") for j in purple.joint_names], axis=1)
    assert len(backend.commands) == len(phase) - 1
    np.testing.assert_array_equal(np.array(backend.commands), tau[:-1])
    # The flight controller (feet tasks, no CoM task) runs once the take-off is confirmed,
    # takeoff_debounce_s after the first airborne tick (those first rows are relabelled).
    t = outcome.log.column("time_s")
    flight = np.array([p == "flight" for p in phase])
    confirmed = flight & (t >= takeoff + CONFIG.takeoff_debounce_s - 1e-9)
    ref_x = outcome.log.column("ref_com_x_m")
    assert confirmed.sum() > 100 and np.isnan(ref_x[confirmed]).all()
    assert np.isfinite(ref_x[~flight]).all()
