"""The whole-body program on Purple: each constraint where it binds, the re-integration.

Small knot counts keep it fast; the checks are physics against the robot's config (the
actuator model, the friction coefficient, the sole's corners), not the program's rows.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from armswing.errors import InfeasibleJumpError
from armswing.robot.actuator import ActuatorModel
from armswing.robot.robot import Robot
from armswing.wholebody import (
    InvalidWholeBodyTargetError,
    Objective,
    WholeBodyPlan,
    WholeBodyPlanner,
    WholeBodySettings,
)
from armswing.wholebody.decomposition import (
    arm_swing_difference,
    joint_work_split,
    takeoff_budget,
)
from armswing.wholebody.model import N_BASE
from armswing.wholebody.reintegrate import reintegrated_com_m
from armswing.wholebody.transcription import WholeBodyNlp

SETTINGS = WholeBodySettings(intervals=(8, 3, 6, 8))
ACTIVE_TOL = 1e-6


@pytest.fixture(scope="module")
def planner(purple: Robot) -> WholeBodyPlanner:
    return WholeBodyPlanner(purple, SETTINGS)


@pytest.fixture(scope="module")
def highest_as(planner: WholeBodyPlanner) -> WholeBodyPlan:
    return planner.highest_jump(0.1, arm_swing=True)


@pytest.fixture(scope="module")
def highest_nas(planner: WholeBodyPlanner) -> WholeBodyPlan:
    return planner.highest_jump(0.1, arm_swing=False)


def _active(nlp: WholeBodyNlp, plan: WholeBodyPlan, label: str) -> list[tuple[int, float]]:
    """Rows of the blocks starting with ``label`` at their bound with a multiplier."""
    g, lam = (
        nlp.row_values(plan.warm_start["w"], np.array([0.0, plan.distance_m])),
        plan.warm_start["lam_g"],
    )
    out = []
    for row in nlp.find_rows(label):
        for r in range(row.start, row.stop):
            if abs(g[r] - nlp.lbg[r]) < ACTIVE_TOL and abs(lam[r]) > ACTIVE_TOL:
                out.append((r, float(lam[r])))
    return out


def test_energy_plan_reaches_its_target_and_reintegrates_within_1_mm(
    planner: WholeBodyPlanner,
) -> None:
    plan = planner.plan(0.1, 0.15, Objective.ENERGY, arm_swing=True)
    assert plan.apex_m == pytest.approx(0.15, abs=1e-6)
    model = planner.model
    toe0 = np.array(model.toe_fn(planner.q_start)).ravel()
    np.testing.assert_allclose(
        plan.toe_position_in_world_m[-1], toe0 + np.array([0.1, 0.0]), atol=1e-6
    )
    np.testing.assert_allclose(plan.v[-1], 0.0, atol=1e-12)
    # The apex from the take-off CoM state, by the ballistic flight.
    k_to = int(np.searchsorted(plan.time_s, plan.takeoff_s - 1e-12))
    z, vz = plan.com_position_in_world_m[k_to, 1], plan.com_velocity_in_world_m_s[k_to, 1]
    z_stand = float(np.array(model.com_fn(model.q_standing)).ravel()[1])
    assert z + vz**2 / (2 * model.gravity_m_s2) - z_stand == pytest.approx(plan.apex_m, abs=1e-9)
    integrated, planned = reintegrated_com_m(model, plan)
    assert len(planned) == sum(SETTINGS.intervals[:2]) + 1
    assert np.abs(integrated - planned).max() < 1e-3
    # The sampling is continuous: just before a knot it reaches the knot's state.
    for k in (3, 10, 20):
        before = plan.sample(float(plan.time_s[k]) - 1e-9)
        np.testing.assert_allclose(before.q, plan.q[k], atol=1e-7)
        np.testing.assert_allclose(before.v, plan.v[k], atol=1e-6)
    # The sampling interpolates the knots exactly at the knots.
    mid = plan.sample(float(plan.time_s[5]))
    np.testing.assert_allclose(mid.q, plan.q[5], atol=1e-12)
    np.testing.assert_allclose(
        mid.com_position_in_world_m, plan.com_position_in_world_m[5], atol=1e-12
    )


def test_the_torque_speed_curve_binds_at_the_highest_jump(
    planner: WholeBodyPlanner, highest_as: WholeBodyPlan
) -> None:
    """Somewhere the torque is the actuator model's bound at its speed, beyond the knee of
    the curve (not the flat peak), for a merged joint: twice one side's available torque."""
    nlp = planner.nlp(Objective.APEX, True)
    assert _active(nlp, highest_as, "torque-speed curve")
    robot = planner.robot
    actuator = ActuatorModel(robot.limits)
    found = False
    for j in range(len(highest_as.tau_nm)):
        for end in (j, j + 1):
            for c, joint in enumerate(planner.model.joints):
                w = highest_as.v[end, N_BASE + c]
                tau = highest_as.tau_nm[j, c]
                speed = np.zeros(robot.nu)
                speed[joint.joint_index] = w
                lower, upper = actuator.torque_bounds_nm(speed)
                bound = (upper if tau > 0 else lower)[joint.joint_index] * 2.0
                bound *= SETTINGS.torque_fraction  # the plan's margin below the curve
                assert abs(tau) <= abs(bound) + 1e-5
                beyond_knee = abs(w) > robot.limits.torque_speed_knee * joint.no_load_speed_rad_s
                if beyond_knee and abs(abs(tau) - abs(bound)) < 1e-4 * joint.peak_torque_nm:
                    found = True
    assert found


def test_the_friction_cone_binds_with_little_friction(purple: Robot) -> None:
    mu = 0.15
    planner = WholeBodyPlanner(purple, dataclasses.replace(SETTINGS, friction=mu))
    plan = planner.plan(0.3, 0.1, Objective.ENERGY, arm_swing=True)
    assert _active(planner.nlp(Objective.ENERGY, True), plan, "friction cone")
    forces = np.concatenate([plan.toe_force_n, plan.heel_force_n])
    tol_n = 1e-6 * planner.model.mass_kg * planner.model.gravity_m_s2  # the solver's, in N
    assert np.all(np.abs(forces[:, 0]) <= mu * forces[:, 1] + tol_n)
    at_cone = np.abs(np.abs(forces[:, 0]) - mu * forces[:, 1]) < tol_n
    assert np.any(at_cone & (forces[:, 1] > 1.0))


def test_the_heel_lifts_and_the_cop_stays_within_the_sole(
    planner: WholeBodyPlanner, highest_as: WholeBodyPlan
) -> None:
    """The CoP (the force-weighted mean of toe and heel) lies between heel and toe; at the
    highest jump it reaches the toe (the heel's force at its bound 0) and the heel lifts."""
    corners = np.asarray(planner.robot.config.corners_in_foot_m)
    toe_x, heel_x = corners[:, 0].max(), corners[:, 0].min()
    assert np.all(highest_as.toe_force_n[:, 1] >= -1e-9)
    assert np.all(highest_as.heel_force_n[:, 1] >= -1e-9)
    stance = highest_as.interval_phase != 2
    fz = highest_as.toe_force_n[stance, 1] + highest_as.heel_force_n[stance, 1]
    loaded = fz > 1.0
    # CoP in the sole frame: toe at toe_x, heel at heel_x (the soles are flat in stance).
    cop = (toe_x * highest_as.toe_force_n[stance, 1] + heel_x * highest_as.heel_force_n[stance, 1])[
        loaded
    ] / fz[loaded]
    assert np.all((cop >= heel_x - 1e-9) & (cop <= toe_x + 1e-9))
    assert np.any(np.isclose(cop, toe_x, atol=1e-6))
    heel_z = highest_as.heel_position_in_world_m[highest_as.knots_of("push_toe"), 1]
    assert heel_z.max() > 1e-3
    assert heel_z.min() >= -1e-8
    flight = highest_as.knots_of("flight")
    assert highest_as.toe_position_in_world_m[flight, 1].min() >= -1e-8
    assert highest_as.heel_position_in_world_m[flight, 1].min() >= -1e-8


def test_nas_holds_the_arm_joints_and_jumps_lower(
    planner: WholeBodyPlanner, highest_as: WholeBodyPlan, highest_nas: WholeBodyPlan
) -> None:
    arms = [N_BASE + c for c, j in enumerate(planner.model.joints) if j.is_arm]
    assert arms  # Purple has sagittal arm joints
    held = np.broadcast_to(planner.q_start[arms], highest_nas.q[:, arms].shape)
    np.testing.assert_allclose(highest_nas.q[:, arms], held, atol=1e-8)
    assert _active(planner.nlp(Objective.APEX, False), highest_nas, "arm held")
    assert highest_as.apex_m > highest_nas.apex_m
    arm_travel = np.ptp(highest_as.q[:, arms], axis=0)
    assert arm_travel.max() > 0.1


def test_bad_targets_fail_by_name(planner: WholeBodyPlanner) -> None:
    with pytest.raises(
        InvalidWholeBodyTargetError, match=r"jump distance_m = nan must be a finite number"
    ):
        planner.plan(float("nan"), 0.1)
    with pytest.raises(
        InvalidWholeBodyTargetError, match="the energy objective needs a target height_m"
    ):
        planner.plan(0.1, None, Objective.ENERGY)
    with pytest.raises(InvalidWholeBodyTargetError, match=r"jump height_m = -0.1 must be > 0"):
        planner.plan(0.1, -0.1, Objective.WORK)


def test_an_unreachable_target_raises_one_line(purple: Robot) -> None:
    planner = WholeBodyPlanner(purple, dataclasses.replace(SETTINGS, ipopt_max_iter=150))
    with pytest.raises(
        InfeasibleJumpError,
        match=r"^no whole-body jump for height 30 m, distance 0.1 m \(AS, purple\) within the limits: ",
    ) as err:
        planner.plan(0.1, 30.0, Objective.ENERGY)
    assert "\n" not in str(err.value)


def test_the_take_off_budget_balances_and_splits_the_difference(
    planner: WholeBodyPlanner, highest_as: WholeBodyPlan, highest_nas: WholeBodyPlan
) -> None:
    """Work-energy theorem over the push-off: the joints' and gravity's work is the take-off
    kinetic energy (to the discretisation's residual); the apex is the take-off height plus
    the speed's height; NAS arms do no work; the difference is term by term."""
    model = planner.model
    budgets = {}
    for plan in (highest_as, highest_nas):
        b = takeoff_budget(model, plan)
        assert b.apex_m == pytest.approx(plan.apex_m, abs=1e-9)
        assert b.takeoff_height_m + b.speed_height_m == pytest.approx(b.apex_m, abs=1e-12)
        # The midpoint rule's energy error: measured 5 % at these 11 push-off intervals.
        assert abs(b.work_residual_j) < 0.1 * b.takeoff_kinetic_energy_j
        # Kinetic energy from the CoM speed alone is a lower bound (Koenig's theorem).
        k_to = int(np.flatnonzero(plan.interval_phase <= 1)[-1]) + 1
        vc = plan.com_velocity_in_world_m_s[k_to]
        assert b.takeoff_kinetic_energy_j >= 0.5 * model.mass_kg * float(vc @ vc) - 1e-9
        budgets[plan.arm_swing] = b
    assert budgets[False].work_arms_j == pytest.approx(0.0, abs=1e-9)
    diff = arm_swing_difference(budgets[True], budgets[False])
    assert diff["apex_m"] == pytest.approx(highest_as.apex_m - highest_nas.apex_m, abs=1e-9)
    split = joint_work_split(model, highest_nas)
    assert split["positive_work_arms_j"] == pytest.approx(0.0, abs=1e-9)
    assert split["positive_work_j"] == pytest.approx(highest_nas.positive_work_j, rel=1e-12)
