"""The simulation backends and the actuator model."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from armswing.errors import SimulationError
from armswing.robot.actuator import ActuatorConfig, ActuatorModel
from armswing.robot.robot import Robot
from armswing.sim import (
    MockBackend,
    MujocoBackend,
    Push,
    SimConfig,
    run_closed_loop,
    standing_on_ground,
)
from armswing.wbc import RobotState, StandingController


def test_actuator_torque_speed_limit(purple: Robot) -> None:
    model = ActuatorModel(purple.limits)
    peak, w0, knee = (
        purple.limits.torque_nm,
        purple.limits.speed_rad_s,
        purple.limits.torque_speed_knee,
    )
    np.testing.assert_allclose(model.available_torque_nm(np.zeros(purple.nu)), peak)
    np.testing.assert_allclose(model.available_torque_nm(knee * w0), peak)
    half_way = 0.5 * (knee + 1.0) * w0
    np.testing.assert_allclose(model.available_torque_nm(half_way), 0.5 * peak)
    np.testing.assert_allclose(model.available_torque_nm(-1.5 * w0), 0.0)
    lower, upper = model.torque_bounds_nm(half_way)
    np.testing.assert_allclose(upper, 0.5 * peak)  # motoring: limited
    np.testing.assert_allclose(lower, -peak)  # braking: full torque
    lower, upper = ActuatorModel(purple.limits, ActuatorConfig(False)).torque_bounds_nm(half_way)
    np.testing.assert_allclose(lower, -0.5 * peak)
    np.testing.assert_allclose(model.apply(2.0 * peak, half_way), 0.5 * peak)
    # The compiled one-command path gives exactly the clip of the command to the bounds,
    # both braking rules, at random speeds and at the knee, the no-load speed and 0.
    rng = np.random.default_rng(3)
    speeds = [rng.normal(scale=w0) for _ in range(200)] + [knee * w0, -w0, w0, np.zeros(purple.nu)]
    for braking in (True, False):
        m = ActuatorModel(purple.limits, ActuatorConfig(braking))
        for w in speeds:
            tau = rng.normal(scale=2.0 * peak)
            np.testing.assert_array_equal(m.apply(tau, w), np.clip(tau, *m.torque_bounds_nm(w)))


def test_mock_backend_integrates_kinematically_and_records(purple: Robot) -> None:
    sim = MockBackend(purple, foot_contacts=(True, False))
    v = np.zeros(purple.nv)
    v[0] = 0.5  # forward base velocity in the base frame
    obs = sim.reset(purple.posture("standing"), v)
    for _ in range(10):
        obs = sim.step(np.full(purple.nu, 1e6))
    assert obs.time_s == pytest.approx(0.01)
    assert obs.q[0] - purple.posture("standing")[0] == pytest.approx(0.005)
    assert obs.foot_contacts == (True, False)
    np.testing.assert_allclose(sim.commands[-1], purple.limits.torque_nm)


def test_mujoco_observation_matches_the_state_it_was_reset_to(purple: Robot) -> None:
    sim = MujocoBackend(purple)
    rng = np.random.default_rng(1)
    q = standing_on_ground(purple.posture("standing"), 0.3)
    v = rng.normal(size=purple.nv)
    obs = sim.reset(q, v)
    np.testing.assert_allclose(obs.q, q, atol=1e-12)
    np.testing.assert_allclose(obs.v, v, atol=1e-12)
    assert not obs.corner_contacts.any()
    with pytest.raises(SimulationError, match="torque command must be"):
        sim.step(np.zeros(3))


def test_ground_offset_and_contact_wrenches(purple: Robot) -> None:
    height_m = 0.04
    sim = MujocoBackend(purple, SimConfig(ground_height_m=height_m))
    sim.reset(standing_on_ground(purple.posture("standing"), height_m))
    controller = StandingController(purple)
    state = RobotState(purple)
    obs = run_closed_loop(
        sim, lambda o: controller.compute(state.update(o.q, o.v)).torques_nm, 0.2
    )[-1]
    assert obs.corner_contacts.all()  # standing on the raised floor
    weight_n = purple.mass_kg * 9.81
    total = obs.foot_wrenches_in_world.sum(axis=0)
    assert total[2] == pytest.approx(weight_n, rel=0.05)
    assert sim.data.geom_xpos[sim.imap.floor_geom_id, 2] == height_m


def test_push_gives_its_impulse(purple: Robot) -> None:
    sim = MujocoBackend(purple, SimConfig())
    model = sim.model
    model.opt.gravity[:] = 0.0
    sim.reset(standing_on_ground(purple.posture("standing"), 1.0))
    sim.add_push(Push(np.array([50.0, 0.0, 0.0]), start_s=0.01, duration_s=0.1))
    obs = sim.observe()
    for _ in range(150):
        obs = sim.step(np.zeros(purple.nu))
    momentum = RobotState(purple, obs.q, obs.v).centroidal_momentum[:3]
    assert momentum[0] == pytest.approx(5.0, rel=1e-2)
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "world") == 0


def test_ground_moves_during_a_run(purple: Robot) -> None:
    """``set_ground_height`` moves the floor under a falling robot: it lands at the new height."""
    sim = MujocoBackend(purple, SimConfig())
    sim.reset(standing_on_ground(purple.posture("standing"), 0.3))
    sim.set_ground_height(0.25)
    obs = sim.observe()
    for _ in range(200):  # free fall of 5 cm takes about 0.1 s
        if obs.corner_contacts.any():
            break
        obs = sim.step(np.zeros(purple.nu))
    assert obs.corner_contacts.any()
    assert sim.data.geom_xpos[sim.imap.floor_geom_id, 2] == 0.25
    lowest = min(
        sim.data.geom_xpos[g, 2] - sim.model.geom_size[g, 0]
        for g in sim.imap.corner_geom_ids.ravel()
    )
    assert lowest == pytest.approx(0.25, abs=2e-3)
