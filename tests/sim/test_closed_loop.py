"""The WBC in closed loop with MuJoCo: standing, push, CoM sinusoid, drop and landing.

At every tick of every run the QP solution itself is checked: eq. (5) dynamics, stance
contact and friction to 1e-6 and torques within the actuator bounds.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from armswing.robot.robot import Robot
from armswing.sim import MujocoBackend, Observation, Push, run_closed_loop, standing_on_ground
from armswing.wbc import (
    BOTH_FEET,
    FlightController,
    LandingController,
    PhaseController,
    PointReference,
    References,
    RobotState,
    StandingController,
)

TOL = 1e-6


class CheckedLoop:
    """A policy: state update, controller, residual checks of every tick's solution."""

    def __init__(self, robot: Robot, controller: PhaseController) -> None:
        self.robot = robot
        self.controller = controller
        self.state = RobotState(robot)
        self.references = References()
        self.contacts = BOTH_FEET
        self.worst = {"dynamics": 0.0, "contact": 0.0, "friction": 0.0, "torque": 0.0, "hold": 0.0}
        self.ticks = 0
        self.states: list[RobotState] = []

    def __call__(self, obs: Observation) -> np.ndarray:
        self.state.update(obs.q, obs.v)
        solution = self.controller.compute(self.state, self.references, self.contacts)
        assert solution.status == "optimal", (self.ticks, solution.solver_status)
        for key, value in self.controller.qp.residuals(
            self.controller.last_problem,
            solution,  # type: ignore[arg-type]
        ).items():
            self.worst[key] = max(self.worst[key], value)
        self.ticks += 1
        return solution.torques_nm

    def assert_constraints_held(self) -> None:
        assert self.ticks > 0
        for key, value in self.worst.items():
            assert value <= TOL, f"{key} residual {value:.3e} over {self.ticks} ticks"


def _feet_in_world(robot: Robot, obs: Observation) -> np.ndarray:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, obs.q)
    return np.array([data.oMf[f].homogeneous for f in robot.foot_frame_ids])  # (2, 4, 4)


def _sole_tilt_rad(feet: np.ndarray) -> float:
    return float(np.max(np.arccos(np.clip(feet[:, 2, 2], -1.0, 1.0))))


@pytest.fixture()
def standing_sim(purple: Robot) -> tuple[MujocoBackend, Observation]:
    sim = MujocoBackend(purple)
    obs = sim.reset(standing_on_ground(purple.posture("standing")))
    return sim, obs


def test_standing_10_s_without_drift_or_slip(purple: Robot, standing_sim) -> None:
    sim, obs0 = standing_sim
    loop = CheckedLoop(purple, StandingController(purple))
    log = run_closed_loop(sim, loop, 10.0, obs0)
    loop.assert_constraints_held()
    base_drift_m = np.linalg.norm(log[-1].q[:3] - obs0.q[:3])
    assert base_drift_m < 1e-3
    feet0, feet1 = _feet_in_world(purple, log[1]), _feet_in_world(purple, log[-1])
    slip_m = np.linalg.norm(feet1[:, :2, 3] - feet0[:, :2, 3], axis=1).max()
    assert slip_m < 1e-4
    assert all(o.corner_contacts.all() for o in log[1:])
    weight_n = purple.mass_kg * 9.81
    assert abs(log[-1].foot_wrenches_in_world[:, 2].sum() - weight_n) < 1e-3 * weight_n


def test_the_second_biped_stands_with_the_same_controller(minibiped: Robot) -> None:
    """The controller is robot-agnostic: the MJCF biped stands 2 s, every tick checked."""
    sim = MujocoBackend(minibiped)
    obs0 = sim.reset(standing_on_ground(minibiped.posture("standing")))
    loop = CheckedLoop(minibiped, StandingController(minibiped))
    log = run_closed_loop(sim, loop, 2.0, obs0)
    loop.assert_constraints_held()
    assert np.linalg.norm(log[-1].q[:3] - obs0.q[:3]) < 1e-3
    weight_n = minibiped.mass_kg * 9.81
    assert abs(log[-1].foot_wrenches_in_world[:, 2].sum() - weight_n) < 1e-3 * weight_n


def test_forward_push_of_5_ns_is_recovered_without_stepping(purple: Robot, standing_sim) -> None:
    sim, obs0 = standing_sim
    force_n, duration_s = 50.0, 0.1  # 5 N s
    sim.add_push(Push(np.array([force_n, 0.0, 0.0]), start_s=0.2, duration_s=duration_s))
    loop = CheckedLoop(purple, StandingController(purple))
    log = run_closed_loop(sim, loop, 3.0, obs0)
    loop.assert_constraints_held()
    com0 = RobotState(purple, obs0.q, obs0.v).com_position_in_world_m
    states = [RobotState(purple, o.q, o.v) for o in log[::20]]
    com_x = np.array([s.com_position_in_world_m[0] for s in states]) - com0[0]
    assert com_x.max() > 2e-3  # the push did move the CoM forward
    final = states[-1]
    assert np.linalg.norm(final.com_position_in_world_m - com0) < 2e-3
    assert np.linalg.norm(final.com_velocity_in_world_m_s) < 1e-2
    feet0, feet1 = _feet_in_world(purple, log[1]), _feet_in_world(purple, log[-1])
    assert np.linalg.norm(feet1[:, :3, 3] - feet0[:, :3, 3], axis=1).max() < 1e-3  # no step
    assert all(o.foot_contacts == (True, True) for o in log[1:])


def test_vertical_com_sinusoid_is_tracked(purple: Robot, standing_sim) -> None:
    sim, obs0 = standing_sim
    controller = StandingController(purple)
    loop = CheckedLoop(purple, controller)
    com0 = RobotState(purple, obs0.q, obs0.v).com_position_in_world_m
    amplitude_m, omega_rad_s = 0.03, 2 * np.pi * 1.0
    errors: list[float] = []
    tilts: list[float] = []

    def policy(obs: Observation) -> np.ndarray:
        t = obs.time_s
        ez = np.array([0.0, 0.0, 1.0])
        # z_d = z_0 + A sin(w t): amplitude A about the standing height (the ready stance,
        # knees at 0.8 rad, leaves room to rise 3 cm).
        loop.references = References(
            com=PointReference(
                com0 + amplitude_m * np.sin(omega_rad_s * t) * ez,
                amplitude_m * omega_rad_s * np.cos(omega_rad_s * t) * ez,
                -amplitude_m * omega_rad_s**2 * np.sin(omega_rad_s * t) * ez,
            )
        )
        tau = loop(obs)
        ref = loop.references.com
        assert ref is not None
        errors.append(float(np.linalg.norm(loop.state.com_position_in_world_m - ref.position_m)))
        tilts.append(_sole_tilt_rad(_feet_in_world(purple, obs)))
        assert obs.time_s == 0.0 or obs.corner_contacts.all()
        return tau

    run_closed_loop(sim, policy, 3.0, obs0)
    loop.assert_constraints_held()
    rms_m = float(np.sqrt(np.mean(np.square(errors))))
    assert rms_m < 5e-3
    assert max(errors) > 1e-5  # the reference did move away from the state
    assert max(tilts) < 5e-3  # feet flat


def test_drop_flight_then_landing_comes_to_rest(purple: Robot) -> None:
    sim = MujocoBackend(purple)
    drop_m = 0.1
    q0 = standing_on_ground(purple.posture("standing"), drop_m)
    obs = sim.reset(q0)
    standing = RobotState(purple, purple.posture("standing"), np.zeros(purple.nv))
    flight = CheckedLoop(purple, FlightController(purple))
    flight.contacts = (False, False)
    landing = CheckedLoop(purple, LandingController(purple))
    tilts: list[float] = []
    touchdown: list[float] = []

    def policy(o: Observation) -> np.ndarray:
        feet = _feet_in_world(purple, o)
        if not touchdown and any(o.foot_contacts):
            touchdown.append(o.time_s)
            # Land towards the standing CoM above where the feet are.
            mid = 0.5 * (feet[0, :3, 3] + feet[1, :3, 3])
            offset = standing.com_position_in_world_m - 0.5 * sum(
                standing.frame_placement_in_world(f).translation for f in purple.foot_frame_ids
            )
            landing.references = References(com=PointReference(mid + offset))
        if not touchdown:
            tilts.append(_sole_tilt_rad(feet))
            return flight(o)
        landing.contacts = BOTH_FEET
        return landing(o)

    log = run_closed_loop(sim, policy, 2.5, obs)
    flight.assert_constraints_held()
    landing.assert_constraints_held()
    assert touchdown and touchdown[0] > 0.1  # it fell ~0.1 m before touching down
    assert max(tilts) < 2e-3  # the flight controller kept the feet level
    final = RobotState(purple, log[-1].q, log[-1].v)
    assert np.linalg.norm(final.com_velocity_in_world_m_s) < 1e-2
    assert log[-1].corner_contacts.all()
    torso_z = final.frame_placement_in_world(purple.torso_frame_id).rotation[:, 2]
    assert torso_z[2] > np.cos(0.02)  # upright
    height = final.com_position_in_world_m[2] - _feet_in_world(purple, log[-1])[:, 2, 3].mean()
    standing_height = standing.com_position_in_world_m[2]
    assert abs(height - standing_height) < 5e-3
