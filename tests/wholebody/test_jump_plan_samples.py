"""The whole-body plan as the run loop samples it (:mod:`armswing.planning.wholebody`),
checked against the plan's own physics: the CoM's acceleration is the ground forces' over
the mass plus gravity, the angular momentum's rate the finite difference of the plan's
``L_y``, the flight soles' velocities the finite difference of their forward kinematics."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from armswing.fslip.params import fslip_params_from_robot
from armswing.planning.wholebody import WholeBodyJumpPlan
from armswing.robot.robot import Robot
from armswing.wholebody import Objective, WholeBodyPlanner, WholeBodySettings
from armswing.wholebody.model import N_BASE

SETTINGS = WholeBodySettings(intervals=(8, 3, 6, 8))


@pytest.fixture(scope="module")
def adapted(purple: Robot) -> WholeBodyJumpPlan:
    planner = WholeBodyPlanner(purple, SETTINGS)
    optimum = planner.plan(0.1, 0.1, Objective.ENERGY, arm_swing=True)
    leg = fslip_params_from_robot(purple).leg_length_standing_m
    return WholeBodyJumpPlan(optimum, planner.model, leg)


def _stance_midpoints(plan: WholeBodyJumpPlan) -> list[tuple[int, float]]:
    """(interval, its mid-time) of every push-off and landing interval."""
    o = plan.optimum
    out = []
    for j, p in enumerate(o.interval_phase):
        if o.time_s[j + 1] > o.time_s[j] and p != 2:  # 2: flight
            out.append((j, 0.5 * (o.time_s[j] + o.time_s[j + 1])))
    return out


def _sample(plan: WholeBodyJumpPlan, t_s: float):  # type: ignore[no-untyped-def]
    return plan.push_off(t_s) if t_s <= plan.takeoff_s else plan.landing(t_s)


def test_the_com_acceleration_is_the_ground_forces_over_the_mass_plus_gravity(
    adapted: WholeBodyJumpPlan,
) -> None:
    o, m = adapted.optimum, adapted.model.robot.mass_kg
    g = np.array([0.0, 0.0, -adapted.gravity_m_s2])
    for j, t in _stance_midpoints(adapted):
        f = o.toe_force_n[j] + o.heel_force_n[j]
        expected = np.array([f[0], 0.0, f[1]]) / m + g
        np.testing.assert_allclose(_sample(adapted, t).com.acceleration_m_s2, expected, atol=1e-9)
    # Past the landing's end the reference holds the rest: no acceleration.
    assert np.all(adapted.landing(adapted.end_s + 0.1).com.acceleration_m_s2 == 0.0)


def test_the_angular_momentum_rate_is_the_finite_difference_of_the_plans_momentum(
    adapted: WholeBodyJumpPlan,
) -> None:
    """Over each stance interval ``(L_y[k+1] - L_y[k]) / dt`` against the sampled rate at the
    interval's midpoint, the moment of the ground forces about the CoM (the midpoint rule's
    error: a few % of the rates' scale)."""
    o = adapted.optimum
    ly = o.centroidal_momentum[:, 2]
    scale = max(
        abs((ly[j + 1] - ly[j]) / (o.time_s[j + 1] - o.time_s[j]))
        for j, _ in _stance_midpoints(adapted)
    )
    assert scale > 1.0  # the plan turns its body: the check is not of zeros
    errors = []
    for j, t in _stance_midpoints(adapted):
        difference = (ly[j + 1] - ly[j]) / (o.time_s[j + 1] - o.time_s[j])
        sample = _sample(adapted, t)
        assert sample.pitch_momentum_rate_nm == sample.extras.centroidal_momentum_rate[4]
        errors.append(abs(sample.pitch_momentum_rate_nm - difference))
    assert max(errors) < TOLERANCE_OF_SCALE * scale, (max(errors), scale)


TOLERANCE_OF_SCALE = 0.05
FLIGHT_TOLERANCE_OF_SCALE = 0.02


def test_the_flight_soles_velocity_is_the_finite_difference_of_their_kinematics(
    adapted: WholeBodyJumpPlan,
) -> None:
    """The sampled sole velocity (relative to the CoM) against the soles' frame velocity
    from Pinocchio at the plan's configuration and velocity, minus the CoM's velocity.

    The sampler differentiates the sampled positions; between knots the base's x and z
    close on the next knot linearly (the CoM rows move them, not the trapezoidal rule:
    :meth:`~armswing.wholebody.plan.WholeBodyPlan.sample`), a rate the plan's ``v`` lacks,
    so the two agree to the discretisation's error (0.6 % of the soles' largest speed
    here; a sampler off by 5 % fails)."""
    robot, model = adapted.model.robot, adapted.model
    data = robot.model.createData()
    t0, t1 = adapted.takeoff_s, adapted.touchdown_s
    scale, error = 0.0, 0.0
    for t in np.linspace(t0, t1, 9)[1:-1]:
        sample = adapted.flight(float(t))
        s = adapted.optimum.sample(float(t))
        q3, v3 = model.to_3d(s.q), model.velocity_map(s.q) @ s.v
        pin.forwardKinematics(robot.model, data, q3, v3)
        pin.updateFramePlacements(robot.model, data)
        vc = s.com_velocity_in_world_m_s
        for side, frame in enumerate(robot.foot_frame_ids):
            vf = pin.getFrameVelocity(robot.model, data, frame, pin.LOCAL_WORLD_ALIGNED).linear
            expected = np.array([vf[0] - vc[0], 0.0, vf[2] - vc[1]])
            scale = max(scale, float(np.abs(expected).max()))
            error = max(
                error, float(np.abs(sample.feet_from_com[side].velocity_m_s - expected).max())
            )
    assert scale > 0.05  # the soles move relative to the CoM in flight
    assert error < FLIGHT_TOLERANCE_OF_SCALE * scale, (error, scale)
    assert N_BASE == 3
