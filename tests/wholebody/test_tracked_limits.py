"""The limits that keep a highest jump followable (issue 24), each where it binds.

At the edge of the feasible set the optimum is bang-bang: the soles unloaded in the
push-off (a free fall into a deeper crouch), the ground force and the joint torques
alternating from one interval to the next. The program the controller tracks therefore
bounds them in the program of the highest jump a run tracks
(:data:`armswing.planning.wholebody.HIGHEST_SETTINGS`): the soles pressed
with at least ``min_normal_force_fraction`` of the weight, the contact forces' and the
torques' changes between intervals of the same contacts within ``max_force_change_fraction``
(of ``m g``) and ``max_torque_change_fraction`` (of each joint's peak). Each test plans the
minibiped's highest AS jump on a short program of the closed loop's limits, with the one
limit and without the three: with it, the limit holds everywhere and is reached; without,
the plan goes past it (so it binds).
"""

from __future__ import annotations

from dataclasses import replace
from functools import cache

import numpy as np
import pytest

from armswing.planning.wholebody import (
    CLOSED_LOOP_SETTINGS,
    HIGHEST_SETTINGS,
    without_smoothing,
)
from armswing.robot.robot import load_robot
from armswing.wholebody import WholeBodyPlan, WholeBodyPlanner, WholeBodySettings
from armswing.wholebody.plan import PHASE_NAMES

INTERVALS = (8, 3, 6, 8)
DISTANCE_M = 0.05
TOL = 1e-6
STANCE = (PHASE_NAMES.index("push_flat"), PHASE_NAMES.index("push_toe"))


@cache
def _highest(**changes: float) -> tuple[WholeBodyPlan, float]:
    """The minibiped's highest AS jump under the closed loop's program (none of the three
    limits) with ``changes``, and the weight m g [N]."""
    robot = load_robot("minibiped")
    settings: WholeBodySettings = replace(
        without_smoothing(CLOSED_LOOP_SETTINGS), intervals=INTERVALS, **changes
    )  # type: ignore[arg-type]
    planner = WholeBodyPlanner(robot, settings)
    weight_n = planner.model.mass_kg * planner.model.gravity_m_s2
    return planner.highest_jump(DISTANCE_M, arm_swing=True), weight_n


def _push_off(plan: WholeBodyPlan) -> np.ndarray:
    return np.isin(plan.interval_phase, STANCE)


def _normal_force_over_weight(plan: WholeBodyPlan, weight_n: float) -> np.ndarray:
    """Each push-off interval's total normal force over the weight."""
    fz = plan.toe_force_n[:, 1] + plan.heel_force_n[:, 1]
    return fz[_push_off(plan)] / weight_n


def _force_changes_over_weight(plan: WholeBodyPlan, weight_n: float) -> np.ndarray:
    """|f_{i+1} - f_i| / m g of each point's x and z over the push-off's intervals."""
    push = _push_off(plan)
    forces = np.hstack([plan.toe_force_n, plan.heel_force_n])[push]
    return np.abs(np.diff(forces, axis=0)) / weight_n


def _torque_changes_over_peak(plan: WholeBodyPlan) -> np.ndarray:
    """|tau_{i+1} - tau_i| / tau_peak of each joint over the push-off's intervals."""
    from armswing.wholebody.model import SagittalModel

    peaks = np.array([j.peak_torque_nm for j in SagittalModel(load_robot("minibiped")).joints])
    return np.abs(np.diff(plan.tau_nm[_push_off(plan)], axis=0)) / peaks


def test_the_soles_stay_pressed_in_the_push_off() -> None:
    fraction = HIGHEST_SETTINGS.min_normal_force_fraction
    limited, weight_n = _highest(min_normal_force_fraction=fraction)
    pressed = _normal_force_over_weight(limited, weight_n)
    assert pressed.min() >= fraction - TOL
    assert pressed.min() <= fraction + 1e-3  # reached
    free, _ = _highest()
    assert _normal_force_over_weight(free, weight_n).min() < fraction - 0.05  # it binds


def test_the_forces_change_within_the_bound() -> None:
    bound = HIGHEST_SETTINGS.max_force_change_fraction
    limited, weight_n = _highest(max_force_change_fraction=bound)
    changes = _force_changes_over_weight(limited, weight_n)
    assert changes.max() <= bound + TOL
    assert changes.max() >= bound - 1e-3  # reached
    free, _ = _highest()
    assert _force_changes_over_weight(free, weight_n).max() > bound + 0.05  # it binds


def test_the_torques_change_within_the_bound() -> None:
    bound = HIGHEST_SETTINGS.max_torque_change_fraction
    limited, _ = _highest(max_torque_change_fraction=bound)
    changes = _torque_changes_over_peak(limited)
    assert changes.max() <= bound + TOL
    assert changes.max() >= bound - 1e-3  # reached
    free, _ = _highest()
    assert _torque_changes_over_peak(free).max() > bound + 0.05  # it binds


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("min_normal_force_fraction", -0.1),
        ("max_force_change_fraction", 0.0),
        ("max_torque_change_fraction", float("nan")),
    ],
)
def test_bad_limits_are_refused_by_name(name: str, value: float) -> None:
    with pytest.raises(ValueError, match=name):
        WholeBodySettings(**{name: value})  # type: ignore[arg-type]
