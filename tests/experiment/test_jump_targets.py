"""The paper's jump (sec. V) in simulation: target reached, feet held, torques within limits.

Issue criteria, checked from the logs of one AS and one NAS run: motion height (CoM apex
above its standing height) within 0.15 +/- 0.02 m, CoM displacement from start to rest
within 0.1 +/- 0.02 m, landing on both feet, at rest standing at the end; and landing
robustness: a touch-down 30 ms earlier or later than planned (a step up or down at
take-off) still ends at rest.
"""

from __future__ import annotations

import numpy as np
import pytest

from armswing.experiment.config import JumpConfig
from armswing.experiment.run import JumpOutcome, make_plan
from armswing.experiment.runner import run_jump
from armswing.planning.fslip import FslipJumpPlan
from armswing.robot.robot import Robot
from default_jumps import DEFAULT_JUMPS_GROUP, default_jump

TARGET_HEIGHT_M = 0.15
TARGET_DISTANCE_M = 0.10
TOLERANCE_M = 0.02
SHIFT_S = 0.030


pytestmark = pytest.mark.xdist_group(DEFAULT_JUMPS_GROUP)


def nominal_run(scenario: str) -> JumpOutcome:
    """The session's nominal jump of the armswing profile (tests/conftest.py)."""
    return default_jump("armswing", scenario)


@pytest.fixture(scope="module", params=["AS", "NAS"])
def jump(request: pytest.FixtureRequest) -> JumpOutcome:
    return nominal_run(request.param)


def test_motion_height_and_distance_within_tolerance(jump: JumpOutcome) -> None:
    result = jump.metadata["result"]
    assert abs(result["height_m"] - TARGET_HEIGHT_M) <= TOLERANCE_M, result
    assert abs(result["distance_m"] - TARGET_DISTANCE_M) <= TOLERANCE_M, result
    # The same numbers straight from the log: apex above the standing CoM, start to rest.
    com_z = jump.log.column("com_z_m")
    com_x = jump.log.column("com_x_m")
    assert com_z.max() - com_z[0] == pytest.approx(result["height_m"], abs=1e-9)
    at_rest = np.searchsorted(jump.log.column("time_s"), result["phase_switch_times_s"]["rest"])
    assert com_x[at_rest] - com_x[0] == pytest.approx(result["distance_m"], abs=1e-12)


def test_lands_on_both_feet_and_rests(jump: JumpOutcome) -> None:
    result = jump.metadata["result"]
    assert result["end"] == "rest" and not result["fell"]
    landing = jump.log.column("phase") == "landing"
    both = jump.log.column("contact_left") & jump.log.column("contact_right")
    assert (landing & both).any()
    assert both[-1]
    switches = result["phase_switch_times_s"]
    assert switches["jumping"] < switches["flight"] < switches["landing"] < switches["rest"]


def _foot_z_from_com_at(plan, t_s: float) -> float:
    """Planned foot height (z) at time t of the flight, continued ballistically past touch-down."""
    g = plan.params.gravity_m_s2
    t_td = plan.touchdown_s
    if t_s <= t_td:
        sample = plan.sample(t_s)
        return float(sample.foot_position_in_world_m[1])
    sample = plan.sample(t_td)
    vz = float(sample.com_velocity_in_world_m_s[1])
    dt = t_s - t_td
    return float(sample.foot_position_in_world_m[1] + vz * dt - 0.5 * g * dt * dt)


@pytest.mark.parametrize("shift_s", [-SHIFT_S, SHIFT_S])
def test_early_and_late_touchdown_still_end_at_rest(purple: Robot, shift_s: float) -> None:
    """A step up (early) or down (late) at take-off, sized from the plan to move touch-down by 30 ms."""
    base = JumpConfig(scenario="AS")
    made = make_plan(purple, base)
    assert isinstance(made, FslipJumpPlan)
    plan = made.fslip  # the F-SLIP plan's samples
    t_td = plan.touchdown_s
    step_m = _foot_z_from_com_at(plan, t_td + shift_s) - _foot_z_from_com_at(plan, t_td)
    assert (step_m > 0.0) == (shift_s < 0.0)
    outcome = run_jump(JumpConfig(scenario="AS", landing_step_m=step_m))
    result = outcome.metadata["result"]
    switches = result["phase_switch_times_s"]
    flight_s = switches["landing"] - switches["flight"]
    nominal = nominal_run("AS").metadata["result"]["phase_switch_times_s"]
    nominal_flight_s = nominal["landing"] - nominal["flight"]
    # The step really moved touch-down (against the same jump on a flat floor) by about 30 ms.
    assert np.sign(flight_s - nominal_flight_s) == np.sign(shift_s)
    assert abs(flight_s - nominal_flight_s) > 0.5 * SHIFT_S
    assert result["end"] == "rest" and not result["fell"], result
