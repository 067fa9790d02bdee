"""The QP: flight (no contact), residuals, solvers, fallback and the mock closed loop."""

from __future__ import annotations

import numpy as np
import pytest

from armswing.errors import ConfigError
from armswing.robot.robot import Robot
from armswing.sim import MockBackend, run_closed_loop
from armswing.wbc import (
    NO_FEET,
    FlightController,
    JumpingController,
    RobotState,
    StandingController,
    TaskGains,
)
from armswing.wbc.config import JointLimitConfig
from armswing.wbc.solvers import SolverResult


def test_flight_qp_has_no_forces_and_conserves_momentum(purple: Robot) -> None:
    rng = np.random.default_rng(4)
    q = purple.posture("standing")
    q[2] += 0.3
    v = rng.normal(size=purple.nv) * 0.5
    state = RobotState(purple, q, v)
    controller = FlightController(purple, check_residuals=True)
    solution = controller.compute(state, contacts=NO_FEET)
    assert solution.ok and solution.forces_in_world_n.shape == (0, 3)
    assert max(solution.residuals.values()) < 1e-6
    # No external force but gravity: hdot = A qdd + Adot v = (0, 0, -m g, 0, 0, 0).
    hdot = state.centroidal_momentum_matrix @ solution.qdd + state.centroidal_drift
    np.testing.assert_allclose(hdot, [0, 0, -purple.mass_kg * 9.81, 0, 0, 0], atol=1e-6)


@pytest.mark.parametrize("solver", ["daqp", "daqp_full", "proxsuite"])
def test_both_solvers_agree_on_standing(purple: Robot, solver: str) -> None:
    state = RobotState(purple, purple.posture("crouch"), np.zeros(purple.nv))
    ours = StandingController(purple, solver=solver, check_residuals=True).compute(state)
    reference = StandingController(purple, solver="daqp").compute(state)
    assert max(ours.residuals.values()) < 1e-6
    np.testing.assert_allclose(ours.torques_nm, reference.torques_nm, atol=1e-4)
    # Newton on the whole robot: sum of contact forces = m (g + CoM acceleration).
    com_acc = state.com_jacobian_in_world @ ours.qdd + state.com_drift_in_world_m_s2
    expected = purple.mass_kg * (np.array([0.0, 0.0, 9.81]) + com_acc)
    np.testing.assert_allclose(ours.forces_in_world_n.sum(axis=0), expected, atol=1e-6)


def test_unknown_solver_and_bad_gains_fail_by_name(purple: Robot) -> None:
    with pytest.raises(ConfigError, match="unknown QP solver 'osqp'"):
        StandingController(purple, solver="osqp")
    with pytest.raises(ConfigError, match="task gains must be non-negative"):
        TaskGains(weight=-1.0)
    # The joint-limit bounds divide by the horizon's square (eq. of JointLimitConstraint).
    for horizon in (0.0, -0.01, float("nan")):
        with pytest.raises(ConfigError, match=r"joint_limits\.horizon_s = .* must be a positive"):
            JointLimitConfig(horizon_s=horizon)
    with pytest.raises(ConfigError, match=r"max_acceleration_rad_s2 = 0\.0 must be positive"):
        JointLimitConfig(max_acceleration_rad_s2=0.0)


def test_failed_solve_falls_back_and_is_logged(purple: Robot, monkeypatch) -> None:
    controller = StandingController(purple)
    state = RobotState(purple, purple.posture("standing"), np.zeros(purple.nv))
    first = controller.compute(state)
    solver = controller.qp.solver_for((True, True))
    for method in ("solve", "solve_reduced"):  # the full and the reduced path
        monkeypatch.setattr(solver, method, lambda *a, **k: SolverResult(None, False, "forced"))
    v = np.zeros(purple.nv)
    v[6:] = 0.5
    second = controller.compute(RobotState(purple, purple.posture("standing"), v))
    assert second.status == "fallback_hold"
    lower, upper = controller.qp.torque_limits.bounds_nm(state)
    assert np.all(second.torques_nm <= upper) and np.all(second.torques_nm >= lower)
    np.testing.assert_allclose(second.torques_nm, first.torques_nm - 2.0 * 0.5)
    assert [e.kind for e in controller.events] == ["qp_failed", "qp_failed"]


def test_planned_momentum_rate_option(purple: Robot) -> None:
    from armswing.wbc import ControllerProfile, References

    state = RobotState(purple, purple.posture("crouch"), np.zeros(purple.nv))
    paper = JumpingController(purple)
    paper.compute(state, References(pitch_momentum_rate_nm=5.0))
    assert paper.pitch_momentum.rate_nm == 0.0  # eq. (21): driven to 0
    profile = ControllerProfile().with_switches(flywheel_tracking_jumping=True)
    planned = JumpingController(purple, profile=profile)
    sol = planned.compute(state, References(pitch_momentum_rate_nm=5.0))
    assert planned.pitch_momentum.rate_nm == 5.0
    hdot_pitch = planned.pitch_momentum.jacobian(state) @ sol.qdd + planned.pitch_momentum.drift(
        state
    )
    assert hdot_pitch[0] > 1.0  # the arms produce (part of) the requested rate


def test_controller_runs_on_the_mock_backend(purple: Robot) -> None:
    sim = MockBackend(purple)
    obs = sim.reset(purple.posture("standing"))
    controller = StandingController(purple)
    state = RobotState(purple)
    log = run_closed_loop(
        sim, lambda o: controller.compute(state.update(o.q, o.v)).torques_nm, 0.02, obs
    )
    assert len(log) == 21 and len(sim.commands) == 20
    assert controller.last_solution is not None and controller.last_solution.ok
    # Standing still: the torques balance gravity (knees loaded, arms nearly free).
    assert np.abs(sim.commands[-1]).max() > 1.0
