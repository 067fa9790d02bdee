"""The program of a jump the controller tracks
(:data:`armswing.planning.wholebody.CLOSED_LOOP_SETTINGS`), each of its settings where it
binds: both soles flat until take-off (the heel's point on the ground, its force free,
through ``push_toe``); the final rest's CoM above the soles' midpoint, the torso upright;
the base's pitch inside its bound, and iCub's torso frame above its trunk joint; the
controls' changes between intervals penalised (the
forces alternate less than without)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from armswing.planning.wholebody import CLOSED_LOOP_SETTINGS, JUMP_OBJECTIVE
from armswing.robot.robot import Robot
from armswing.wholebody import WholeBodyPlan, WholeBodyPlanner
from armswing.wholebody.model import N_BASE
from armswing.wholebody.plan import PHASE_NAMES

INTERVALS = (8, 3, 6, 8)
TARGET_M = (0.1, 0.1)  # distance, height
NAS = False  # the arms held: the plan leans its torso (the pitch bound binds)


def _plan(robot: Robot, **changes: object) -> tuple[WholeBodyPlanner, WholeBodyPlan]:
    settings = replace(CLOSED_LOOP_SETTINGS, intervals=INTERVALS, **changes)  # type: ignore[arg-type]
    planner = WholeBodyPlanner(robot, settings)
    d, h = TARGET_M
    return planner, planner.plan(d, h, JUMP_OBJECTIVE, arm_swing=NAS)


@pytest.fixture(scope="module")
def closed_loop(purple: Robot) -> tuple[WholeBodyPlanner, WholeBodyPlan]:
    return _plan(purple)


def test_the_soles_stay_flat_until_take_off(
    closed_loop: tuple[WholeBodyPlanner, WholeBodyPlan],
) -> None:
    _, plan = closed_loop
    knots = plan.knots_of("push_toe")
    np.testing.assert_allclose(plan.heel_position_in_world_m[knots, 1], 0.0, atol=1e-7)
    np.testing.assert_allclose(plan.toe_position_in_world_m[knots, 1], 0.0, atol=1e-7)
    toe_phase = plan.interval_phase == PHASE_NAMES.index("push_toe")
    assert np.all(plan.heel_force_n[toe_phase, 1] >= -1e-6)
    assert plan.heel_force_n[toe_phase, 1].max() > 1.0  # the heel still carries load


def test_the_rest_is_upright_above_the_soles_midpoint(
    closed_loop: tuple[WholeBodyPlanner, WholeBodyPlan],
) -> None:
    _, plan = closed_loop
    mid = 0.5 * (plan.toe_position_in_world_m[-1, 0] + plan.heel_position_in_world_m[-1, 0])
    assert plan.com_position_in_world_m[-1, 0] == pytest.approx(mid, abs=1e-6)
    assert plan.q[-1, N_BASE - 1] == pytest.approx(0.0, abs=1e-9)  # the torso upright
    # so the hold's CoP is mid-sole: the toe and the heel share the weight
    toe, heel = plan.hold_toe_force_n[1], plan.hold_heel_force_n[1]
    assert min(toe, heel) > 0.2 * (toe + heel)


def test_the_base_pitch_stays_in_its_bound(
    closed_loop: tuple[WholeBodyPlanner, WholeBodyPlan],
) -> None:
    _, plan = closed_loop
    pitch = plan.q[:, N_BASE - 1]
    bound = CLOSED_LOOP_SETTINGS.pitch_bound_rad
    assert np.all(np.abs(pitch) <= bound + 1e-7)


def _alternation(plan: WholeBodyPlan) -> float:
    """``sum |f_{i+1} - f_i|^2`` of the total ground force over the push-off [N^2]."""
    push = plan.interval_phase <= PHASE_NAMES.index("push_toe")
    f = (plan.toe_force_n + plan.heel_force_n)[push]
    return float(np.sum(np.diff(f, axis=0) ** 2))


def test_the_rate_regularisation_smooths_the_forces(
    purple: Robot, closed_loop: tuple[WholeBodyPlanner, WholeBodyPlan]
) -> None:
    _, smooth = closed_loop
    _, free = _plan(purple, rate_regularization=0.0)
    assert _alternation(smooth) < 0.5 * _alternation(free)


def test_the_torso_frame_above_a_trunk_joint_stays_in_the_bound() -> None:
    """iCub's torso frame (its chest, above the trunk's pitch joint) is the frame whose pitch
    the push-off controller bounds: the plan keeps it, measured by Pinocchio on the plan's
    configurations, within the bound, and the bound binds at iCub's own jump."""
    import pinocchio as pin

    from armswing.robot.robot import load_robot
    from armswing.wbc.tasks.frame import TorsoPitchBoundTask

    robot = load_robot("icub")
    planner = WholeBodyPlanner(robot, CLOSED_LOOP_SETTINGS)
    plan = planner.plan(0.033, 0.05, JUMP_OBJECTIVE, arm_swing=True)
    data = robot.model.createData()
    pitches = []
    for q in plan.q:
        pin.framesForwardKinematics(robot.model, data, planner.model.to_3d(q))
        pitches.append(TorsoPitchBoundTask.pitch_rad(data.oMf[robot.torso_frame_id].rotation))
    bound = CLOSED_LOOP_SETTINGS.pitch_bound_rad
    assert max(np.abs(pitches)) <= bound + 1e-7
    assert max(np.abs(pitches)) >= bound - 1e-4  # binds
